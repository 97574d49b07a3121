"""Takes the explorer's screenshot for the README and docs/explorer.md
(docs/images/explorer.png): the grazing plane at 512x512, trilinear | EWA in split view,
the magnifier over the distance, metrics after the reference.

Usage: python3 scripts/browser/readme_screenshot.py [TEXFILTER_BINARY] (release build first).
"""

import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
from webdriver import Browser, Server, texfilter_binary  # noqa: E402


def main():
    binary = sys.argv[1] if len(sys.argv) > 1 else texfilter_binary(ROOT)
    server = Server(binary)
    browser = Browser(width=1180, height=800)
    try:
        browser.get(server.url + "?size=512x512&filter=trilinear&split=1&filter_b=ewa"
                    "&magnifier=1&zoom=8&ref_spp=256")
        browser.wait("explorer.metricsReady && explorer.metrics.b", timeout=300, what="metrics")
        time.sleep(0.5)
        browser.hover("#view-a", 0, 110)
        browser.wait("getComputedStyle(document.getElementById('lens')).display === 'block'")
        out = os.path.join(ROOT, "docs", "images", "explorer.png")
        browser.screenshot(out)
        print(f"wrote {out}")
    finally:
        browser.quit()
        server.stop()


if __name__ == "__main__":
    main()
