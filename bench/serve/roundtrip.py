"""Round trip of the explorer in the browser: a key press (orbit by one step, always the same
way, so every frame is a view not rendered before) to the new
frame on screen, measured by the page itself (keydown to the animation frame after the new
image has loaded), at 512x512 for trilinear and ewa, in alternating blocks within one run.
Prints medians, the ratio, and the server's own render time. Not a test: numbers only.

The reference renders in the background after the view rests; each block waits for it so
that it does not share the cores with the frames measured (the page asks for it only when
no input came for half a second, so it never runs during a burst of key presses).

Usage: python3 bench/serve/roundtrip.py [--presses 25] [--rounds 2] [TEXFILTER_BINARY]
(build first: cargo build --release -p texfilter-cli).
"""

import argparse
import os
import statistics
import sys
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts", "browser"))
from webdriver import Browser, Server, texfilter_binary  # noqa: E402

FILTERS = ["trilinear", "ewa"]
SIZE = "512x512"


def block(browser, server, filt, presses):
    browser.get(f"{server.url}?size={SIZE}&filter={filt}&ref_spp=64")
    browser.wait("window.explorer && explorer.ready && explorer.frames >= 1", what="first frame")
    browser.wait("explorer.reference && explorer.reference.state === 'ready'", timeout=300,
                 what="reference")
    time.sleep(0.5)
    browser.click("#viewport")
    out = []
    for i in range(presses + 2):
        n = browser.js("return explorer.frames;")
        browser.key("\ue012")  # ArrowLeft: a new view every time (no cached frame)
        # Waited for inside the page: polling through WebDriver every 50 ms cost the
        # server's ewa render 150 ms against 123 ms with no browser (2 cores shared).
        browser.wait_in_page(f"explorer.frames > {n}", what="frame after key press")
        last = browser.js("return explorer.roundTrips[explorer.roundTrips.length - 1];")
        assert last["filter"] == filt and last["size"] == SIZE and last["kind"] == "full", last
        if i >= 2:  # the first two warm the caches
            out.append((last["ms"], last["renderMs"], last["receivedMs"], last["loadedMs"]))
        time.sleep(0.05)
    return out


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--presses", type=int, default=25)
    ap.add_argument("--rounds", type=int, default=2)
    ap.add_argument("binary", nargs="?", default=texfilter_binary(ROOT))
    a = ap.parse_args()
    server = Server(a.binary)
    browser = Browser()
    samples = {f: [] for f in FILTERS}
    try:
        for _ in range(a.rounds):
            for f in FILTERS:
                samples[f] += block(browser, server, f, a.presses)
    finally:
        browser.quit()
        server.stop()
    print(f"explorer round trip, key press to frame on screen, {SIZE}, {os.cpu_count()} cores")
    print(f"{'filter':<10} {'n':>4} {'median ms':>10} {'p90 ms':>8} {'render':>8} "
          f"{'response':>9} {'decoded':>8}")
    med = {}
    for f in FILTERS:
        rt = sorted(s[0] for s in samples[f])
        render, received, loaded = (statistics.median(s[k] for s in samples[f]) for k in (1, 2, 3))
        med[f] = statistics.median(rt)
        p90 = rt[int(0.9 * (len(rt) - 1))]
        print(f"{f:<10} {len(rt):>4} {med[f]:>10.1f} {p90:>8.1f} {render:>8.1f} "
              f"{received:>9.1f} {loaded:>8.1f}")
    print("(medians, ms: render = the server's render alone; response = input to the PNG "
          "received; decoded = input to the image decoded; then the next animation frame)")
    print(f"ratio ewa / trilinear (medians): {med['ewa'] / med['trilinear']:.2f}")
    print("targets (issue 13): trilinear <= 50 ms, ewa <= 150 ms")


if __name__ == "__main__":
    main()
