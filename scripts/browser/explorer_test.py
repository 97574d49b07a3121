"""The explorer in a real browser: headless chromium driven through chromedriver.

Each check drives the page as a user would (clicks, keys, pointer drags, file uploads) and
reads what is on screen: the pixels of the images (drawn into a canvas), the lens, the
numbers, the URL. Screenshots go to target/browser-screenshots/ (git-ignored).

Run by scripts/tests.d/30-browser.sh; usage: explorer_test.py [TEXFILTER_BINARY].
"""

import os
import struct
import sys
import tempfile
import time
import traceback
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))
sys.path.insert(0, HERE)
from webdriver import Browser, Server, texfilter_binary  # noqa: E402

SHOTS = os.path.join(ROOT, "target", "browser-screenshots")

# Pixels of an <img> as the page shows them: size, a hash, the number of distinct colours.
IMAGE_SUMMARY = """
const img = document.getElementById(arguments[0]);
if (!img.naturalWidth) return null;
const c = document.createElement('canvas');
c.width = img.naturalWidth; c.height = img.naturalHeight;
const x = c.getContext('2d'); x.drawImage(img, 0, 0);
const d = x.getImageData(0, 0, c.width, c.height).data;
let h = 2166136261 >>> 0; const colours = new Set();
for (let i = 0; i < d.length; i += 4) {
  const v = (d[i] << 16) | (d[i + 1] << 8) | d[i + 2];
  colours.add(v); h = Math.imul(h ^ v, 16777619) >>> 0;
}
return {w: c.width, h: c.height, hash: h, colours: colours.size};
"""

# Whether every colour in the lens is a colour of the image under it (no smoothing).
LENS_CHECK = """
const lens = document.getElementById('lens');
const side = explorer.lensShown && explorer.lensShown.right ? 'view-b' : 'view-a';
const img = document.getElementById(side);
const c = document.createElement('canvas');
c.width = img.naturalWidth; c.height = img.naturalHeight;
const x = c.getContext('2d'); x.drawImage(img, 0, 0);
const d = x.getImageData(0, 0, c.width, c.height).data;
const source = new Set();
for (let i = 0; i < d.length; i += 4) source.add((d[i] << 16) | (d[i + 1] << 8) | d[i + 2]);
const l = lens.getContext('2d').getImageData(0, 0, lens.width, lens.height).data;
const seen = new Set(); let foreign = 0;
for (let i = 0; i < l.length; i += 4) {
  const v = (l[i] << 16) | (l[i + 1] << 8) | l[i + 2];
  seen.add(v); if (!source.has(v) && v !== 0) foreign++;
}
return {display: getComputedStyle(lens).display, colours: seen.size, foreign: foreign,
        sourceColours: source.size};
"""


def png_bytes(w, h, pixel):
    """A PNG of `w` x `h` RGB pixels from pixel(x, y) -> (r, g, b), standard library only."""
    raw = b"".join(b"\0" + b"".join(bytes(pixel(x, y)) for x in range(w)) for y in range(h))

    def chunk(kind, data):
        return (struct.pack(">I", len(data)) + kind + data
                + struct.pack(">I", zlib.crc32(kind + data) & 0xFFFFFFFF))

    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0))
            + chunk(b"IDAT", zlib.compress(raw)) + chunk(b"IEND", b""))


class Checks:
    def __init__(self, browser, server, tmp):
        self.b = browser
        self.url = server.url
        self.tmp = tmp

    def open(self, query=""):
        self.b.get(self.url + query)
        self.b.wait("window.explorer && explorer.ready && explorer.frames >= 1", what="first frame")
        self.settle()

    def settle(self):
        """Waits until no render is in flight or pending (the image on screen is final)."""
        self.b.wait("explorer.frames > 0 && !document.querySelector('#status').textContent"
                    ".includes('uploading')", what="page idle")
        time.sleep(0.3)
        frames = None
        while frames != self.b.js("return explorer.frames;"):
            frames = self.b.js("return explorer.frames;")
            time.sleep(0.4)

    def image(self, pane="view-a"):
        return self.b.js(IMAGE_SUMMARY, pane)

    def shot(self, name):
        self.b.screenshot(os.path.join(SHOTS, f"{name}.png"))

    # ---- checks ----

    def page_loads_and_shows_a_render(self):
        self.open("?size=256x256")
        img = self.image()
        assert img and (img["w"], img["h"]) == (256, 256), img
        assert img["colours"] > 20, f"a flat image: {img}"
        assert self.b.js("return document.getElementById('error').hidden;")
        self.shot("01-loaded")

    def switching_filter_changes_the_image(self):
        self.open("?size=256x256")
        before = self.image()
        self.b.select("#family", "nearest")
        self.b.wait("new URLSearchParams(location.search).get('filter') === 'nearest'",
                    what="filter in the URL")
        self.settle()
        after = self.image()
        assert after["hash"] != before["hash"], "nearest looks like trilinear"
        assert after["colours"] < before["colours"], (before, after)
        # The clamp of a family: aniso with clamp 4 is the CLI's aniso4.
        self.b.select("#family", "aniso")
        self.b.select("#clamp", "4")
        self.b.wait("explorer.state.filter === 'aniso4'", what="aniso4")
        self.settle()
        assert self.image()["hash"] not in (before["hash"], after["hash"])
        self.shot("02-filter")

    def views_change_the_image(self):
        self.open("?size=128x128")
        hashes = {self.image()["hash"]}
        for view in ["mip-level", "mip-level-continuous", "cost"]:
            self.b.select("#view", view)
            self.b.wait(f"explorer.state.view === '{view}'", what=view)
            self.settle()
            h = self.image()["hash"]
            assert h not in hashes, f"view {view} shows the same image"
            hashes.add(h)
        self.shot("03-view-cost")

    def controls_change_the_image(self):
        self.open("?size=128x128&filter=trilinear")
        seen = {self.image()["hash"]}
        for css, value in [("#derivatives", "analytic"), ("#lod-formula", "max-abs"),
                           ("#color", "linear"), ("#spp", "4"), ("#pixel-filter", "gaussian")]:
            self.b.select(css, value)
            self.settle()
            h = self.image()["hash"]
            assert h not in seen, f"{css}={value} did not change the image"
            seen.add(h)
        # LOD bias through its slider (keys move it by one step).
        for _ in range(4):
            self.b.send_keys("#lod-bias", "\ue012")  # ArrowLeft
        self.b.wait("explorer.state.lod_bias === '-1'", what="lod bias -1")
        self.settle()
        assert self.image()["hash"] not in seen

    def split_view_and_divider(self):
        self.open("?size=256x256&filter=nearest")
        self.b.click("#split")
        self.b.wait("document.getElementById('view-b').naturalWidth > 0 && explorer.state.split === '1'",
                    what="right pane")
        self.settle()
        a, b = self.image("view-a"), self.image("view-b")
        assert a["hash"] != b["hash"], "both panes show the same filter"
        shown = self.b.js("return getComputedStyle(document.getElementById('view-b')).display;")
        assert shown == "block"
        # Drag the divider from the middle 64 px to the left.
        self.b.drag("#divider", 0, 0, -64, 0)
        d = float(self.b.js("return explorer.state.divider;"))
        assert 0.15 < d < 0.4, f"divider at {d}"
        clip = self.b.js("return document.getElementById('view-b').style.clipPath;")
        inset = float(clip.rstrip("%)").split()[-1])
        assert abs(inset - d * 100) < 0.01, (clip, d)
        assert "divider=" in self.b.js("return location.search;")
        self.shot("04-split")

    def magnifier_shows_pixels_without_smoothing(self):
        self.open("?size=256x256&filter=nearest&magnifier=1&zoom=8")
        self.b.hover("#view-a", 10, 40)
        self.b.wait("getComputedStyle(document.getElementById('lens')).display === 'block'",
                    what="lens")
        r = self.b.js(LENS_CHECK)
        assert r["display"] == "block"
        assert r["colours"] >= 2, f"the lens shows one colour: {r}"
        assert r["foreign"] == 0, f"smoothed: {r['foreign']} lens pixels in colours not in the image"
        self.shot("05-magnifier")

    def camera_drag_wheel_keys(self):
        self.open("?size=256x256")
        eye0 = self.b.js("return explorer.state.eye;")
        h0 = self.image()["hash"]
        self.b.drag("#viewport", 0, 0, 60, 40)
        self.b.wait("explorer.roundTrips.some(r => r.kind === 'preview')", what="preview frames")
        self.settle()
        eye1 = self.b.js("return explorer.state.eye;")
        assert eye1 and eye1 != eye0, (eye0, eye1)
        last = self.b.js("return explorer.roundTrips[explorer.roundTrips.length - 1];")
        assert last["kind"] == "full" and last["size"] == "256x256", last
        h1 = self.image()["hash"]
        assert h1 != h0
        self.b.wheel("#viewport", 300)
        self.b.wait(f"explorer.state.eye !== '{eye1}'", what="dolly")
        self.settle()
        eye2 = self.b.js("return explorer.state.eye;")
        self.b.click("#viewport")
        self.b.key("\ue012")  # ArrowLeft
        self.b.wait(f"explorer.state.eye !== '{eye2}'", what="orbit by key")
        self.settle()
        # The URL follows the camera once it rests (written after a pause, not per step).
        eye3 = self.b.js("return explorer.state.eye;")
        self.b.wait(f"new URLSearchParams(location.search).get('eye') === '{eye3}'",
                    what="the URL holding the camera after a key")
        self.b.key("r")
        self.b.wait("explorer.state.eye === ''", what="reset")
        self.settle()
        assert self.image()["hash"] == h0, "reset did not bring back the first view"

    def url_state_round_trip(self):
        self.open("?size=128x128")
        self.b.select("#family", "ewa")
        self.b.select("#clamp", "8")
        self.b.select("#view", "mip-level-continuous")
        self.b.click("#split")
        self.b.drag("#viewport", 0, 0, 30, 20)
        self.settle()
        link = self.b.js("return location.href;")
        state = self.b.js("return JSON.stringify(explorer.state);")
        a, b = self.image("view-a"), self.image("view-b")
        self.b.get("about:blank")
        self.open(link[len(self.url):])
        assert self.b.js("return JSON.stringify(explorer.state);") == state
        assert self.b.js("return document.getElementById('family').value;") == "ewa"
        assert self.b.js("return document.getElementById('clamp').value;") == "8"
        assert self.image("view-a")["hash"] == a["hash"], "the link shows another image"
        assert self.image("view-b")["hash"] == b["hash"]

    def texture_upload_changes_the_image(self):
        self.open("?size=128x128")
        before = self.image()["hash"]
        path = os.path.join(self.tmp, "stripes.png")
        with open(path, "wb") as f:
            f.write(png_bytes(64, 64, lambda x, y: (255, 40, 40) if (x // 4) % 2 else (20, 20, 200)))
        self.b.send_keys("#upload-texture", path)
        self.b.wait("explorer.state.texture.startsWith('texture-')", what="texture uploaded")
        self.settle()
        assert self.image()["hash"] != before
        assert self.b.js("return document.getElementById('error').hidden;")
        self.shot("06-texture-upload")

    def mesh_upload_becomes_the_scene(self):
        self.open("?size=128x128")
        before = self.image()["hash"]
        scenes = os.path.join(ROOT, "examples", "scenes")
        paths = "\n".join(os.path.join(scenes, n) for n in ("quad.obj", "quad.mtl", "tiles.png"))
        self.b.send_keys("#upload-mesh", paths)
        self.b.wait("explorer.state.scene.startsWith('upload-')", what="mesh uploaded")
        self.settle()
        assert self.image()["hash"] != before
        label = self.b.js("const s = document.getElementById('scene');"
                          "return s.options[s.selectedIndex].textContent;")
        assert "2 triangles" in label, label
        assert self.b.js("return document.getElementById('error').hidden;")
        self.shot("06b-mesh-upload")

    def error_view_waits_for_the_reference(self):
        self.open("?size=96x96&ref_spp=32&view=error&fov=47")
        self.b.wait("explorer.roundTrips.some(r => r.view === 'error' && r.kind === 'full')",
                    timeout=120, what="error view after the reference")
        assert self.b.js("return explorer.reference.state;") == "ready"
        self.settle()
        img = self.image()
        assert (img["w"], img["h"]) == (96, 96) and img["colours"] > 3, img

    def bad_uploads_show_their_error(self):
        self.open("?size=128x128")
        big = os.path.join(self.tmp, "big.png")
        with open(big, "wb") as f:
            f.write(os.urandom(1536 * 1024))
        self.b.send_keys("#upload-texture", big)
        self.b.wait("!document.getElementById('error').hidden", what="error shown")
        text = self.b.js("return document.getElementById('error').textContent;")
        assert "too large" in text and "1 MiB" in text, text
        self.shot("07-upload-too-large")
        broken = os.path.join(self.tmp, "broken.png")
        with open(broken, "wb") as f:
            f.write(b"\x89PNG but not really")
        self.b.send_keys("#upload-texture", broken)
        self.b.wait("document.getElementById('error').textContent.includes('broken.png')",
                    what="server's error naming the file")
        wide = os.path.join(self.tmp, "wide.png")
        with open(wide, "wb") as f:
            f.write(png_bytes(8192, 1, lambda x, y: (x % 256, 0, 0)))
        self.b.send_keys("#upload-texture", wide)
        self.b.wait("document.getElementById('error').textContent.includes('wide.png')",
                    what="texture side error")
        text = self.b.js("return document.getElementById('error').textContent;")
        assert "4096" in text, text

    def metrics_appear_after_the_reference(self):
        self.open("?size=128x128&ref_spp=64&split=1&filter=nearest&filter_b=ewa")
        self.b.wait("explorer.metricsReady && explorer.metrics.a && explorer.metrics.b",
                    timeout=120, what="metrics")
        psnr_a = float(self.b.js("return document.getElementById('psnr-a').textContent;"))
        psnr_b = float(self.b.js("return document.getElementById('psnr-b').textContent;"))
        flip_a = float(self.b.js("return document.getElementById('flip-a').textContent;"))
        assert 0 < psnr_a < psnr_b < 100, (psnr_a, psnr_b)
        assert 0 < flip_a < 1
        assert self.b.js("return document.getElementById('reference-progress').value;") == 1
        self.b.select("#view", "flip")
        self.settle()
        img = self.image()
        assert img["w"] == 128 and img["colours"] > 5, img
        self.shot("08-metrics-flip")

    def preset_sets_up_a_figure(self):
        self.open("?size=128x128")
        self.b.select("#preset", "4")  # Mipmap level, rounded
        self.b.wait("explorer.state.view === 'mip-level'", what="preset")
        self.settle()
        self.shot("09-preset")

    def camera_path_plays(self):
        self.open("?size=128x128")
        frames = self.b.js("return explorer.frames;")
        self.b.click("#play")
        self.b.wait("document.getElementById('play').disabled", what="playing", timeout=10)
        self.b.wait("!document.getElementById('play').disabled", what="path done", timeout=120)
        assert self.b.js("return explorer.frames;") >= frames + 48

    def downloads(self):
        self.open("?size=128x128")
        self.b.click("#download-image")
        self.b.click("#download-metrics")
        deadline = time.time() + 20
        names = []
        while time.time() < deadline:
            names = [n for n in os.listdir(self.tmp) if n.startswith("texfilter-")
                     and not n.endswith(".crdownload")]
            if len(names) >= 2:
                break
            time.sleep(0.2)
        assert any(n.endswith(".png") for n in names), names
        js = [n for n in names if n.endswith(".json")]
        assert js, names
        import json
        with open(os.path.join(self.tmp, js[0])) as f:
            record = json.load(f)
        assert record["settings"]["filter"] == "trilinear" and "link" in record


def main():
    binary = sys.argv[1] if len(sys.argv) > 1 else texfilter_binary(ROOT)
    os.makedirs(SHOTS, exist_ok=True)
    tmp = tempfile.mkdtemp(prefix="texfilter-browser-")
    server = Server(binary, "--max-upload-mb", "1")
    browser = Browser(downloads=tmp)
    checks = Checks(browser, server, tmp)
    names = [n for n in Checks.__dict__ if not n.startswith("_") and n not in
             ("open", "settle", "image", "shot")]
    failed = []
    try:
        for name in names:
            start = time.time()
            try:
                getattr(checks, name)()
                print(f"ok     {name} ({time.time() - start:.1f} s)", flush=True)
            except Exception:  # noqa: BLE001 - every failure is reported, then the next check runs
                failed.append(name)
                print(f"FAILED {name}", flush=True)
                traceback.print_exc()
                try:
                    checks.shot(f"failed-{name}")
                except Exception:  # noqa: BLE001
                    pass
    finally:
        browser.quit()
        code = server.stop()
    if code != 0:
        print(f"FAILED texfilter serve exited with {code} on SIGINT")
        failed.append("clean-stop")
    print(f"screenshots in {SHOTS}")
    if failed:
        print(f"{len(failed)} browser check(s) failed: {', '.join(failed)}")
        sys.exit(1)
    print(f"all {len(names)} browser checks passed")


if __name__ == "__main__":
    main()
