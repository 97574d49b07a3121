"""A small W3C WebDriver client (Python standard library only) for Debian's chromium and
chromium-driver, and a helper that starts `texfilter serve` on a free port.

Used by the explorer's browser tests (scripts/browser/explorer_test.py) and its round-trip
benchmark (bench/serve/roundtrip.py). Only what those need: sessions, navigation, script
execution, elements, keyboard and pointer actions, screenshots.
"""

import base64
import json
import os
import shutil
import socket
import subprocess
import time
import urllib.error
import urllib.request

ELEMENT = "element-6066-11e4-a52e-4f735466cecf"


def free_port():
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


def find_chromium():
    for name in ("chromium", "chromium-browser"):
        path = shutil.which(name)
        if path:
            return path
    raise SystemExit("chromium not found (apt-get install chromium chromium-driver)")


class WebDriverError(RuntimeError):
    pass


class Browser:
    """One headless chromium session through chromedriver."""

    def __init__(self, width=1400, height=1000, downloads=None):
        port = free_port()
        self.driver = subprocess.Popen(
            ["chromedriver", f"--port={port}"],
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
        )
        self.base = f"http://127.0.0.1:{port}"
        deadline = time.time() + 30
        while True:
            try:
                self._call("GET", "/status")
                break
            except (OSError, WebDriverError):
                if time.time() > deadline:
                    raise
                time.sleep(0.1)
        options = {
            "binary": find_chromium(),
            "args": [
                "--headless=new",
                "--no-sandbox",
                "--disable-gpu",
                "--disable-dev-shm-usage",
                f"--window-size={width},{height}",
            ],
        }
        if downloads:
            options["prefs"] = {
                "download.default_directory": downloads,
                "download.prompt_for_download": False,
            }
        caps = {"capabilities": {"alwaysMatch": {
            "browserName": "chrome", "goog:chromeOptions": options}}}
        self.session = self._call("POST", "/session", caps)["sessionId"]

    def _call(self, method, path, body=None):
        data = json.dumps(body).encode() if body is not None else None
        req = urllib.request.Request(self.base + path, data=data, method=method,
                                     headers={"Content-Type": "application/json"})
        try:
            with urllib.request.urlopen(req, timeout=120) as r:
                return json.loads(r.read() or b"{}").get("value")
        except urllib.error.HTTPError as e:
            raise WebDriverError(f"{method} {path}: {e.read().decode(errors='replace')}") from None

    def cmd(self, method, path, body=None):
        return self._call(method, f"/session/{self.session}{path}", body)

    def get(self, url):
        self.cmd("POST", "/url", {"url": url})

    def js(self, script, *args):
        """Runs `script` (a function body; `arguments` are `args`) and returns its value."""
        return self.cmd("POST", "/execute/sync", {"script": script, "args": list(args)})

    def js_async(self, script, *args):
        """Runs `script`; its last argument is the callback that returns the value."""
        return self.cmd("POST", "/execute/async", {"script": script, "args": list(args)})

    def wait(self, condition, timeout=60, what="condition"):
        """Polls the JavaScript expression `condition` until it is truthy."""
        deadline = time.time() + timeout
        while time.time() < deadline:
            value = self.js(f"return ({condition});")
            if value:
                return value
            time.sleep(0.05)
        raise AssertionError(f"timed out after {timeout} s waiting for {what}: {condition}")

    def wait_in_page(self, condition, timeout=60, what="condition"):
        """As `wait`, but the page polls `condition` itself (every 5 ms, inside one
        asynchronous script) instead of one WebDriver round trip per poll: for timing, where
        the polling through chromedriver would share the cores with what is timed."""
        self.cmd("POST", "/timeouts", {"script": int((timeout + 10) * 1000)})
        script = ("const done = arguments[arguments.length - 1];"
                  "const end = performance.now() + arguments[0];"
                  "(function check() {"
                  f"  let v = false; try {{ v = ({condition}); }} catch (e) {{}}"
                  "  if (v) done(true);"
                  "  else if (performance.now() > end) done(false);"
                  "  else setTimeout(check, 5);"
                  "})();")
        if not self.js_async(script, timeout * 1000):
            raise AssertionError(f"timed out after {timeout} s waiting for {what}: {condition}")

    def element(self, css):
        return self.cmd("POST", "/element", {"using": "css selector", "value": css})[ELEMENT]

    def click(self, css):
        self.cmd("POST", f"/element/{self.element(css)}/click", {})

    def send_keys(self, css, text):
        self.cmd("POST", f"/element/{self.element(css)}/value", {"text": text})

    def select(self, css, value):
        """Chooses the option `value` of the <select> `css` as a user would (a click on it)."""
        i = self.js("return [...document.querySelector(arguments[0]).options]"
                    ".findIndex(o => o.value === arguments[1]);", css, value)
        if i < 0:
            raise WebDriverError(f"{css} has no option {value!r}")
        self.click(f"{css} option:nth-of-type({i + 1})")

    def actions(self, *sources):
        self.cmd("POST", "/actions", {"actions": list(sources)})
        self.cmd("DELETE", "/actions")

    def key(self, key):
        self.actions({"type": "key", "id": "kbd", "actions": [
            {"type": "keyDown", "value": key}, {"type": "keyUp", "value": key}]})

    def centre(self, css):
        """The centre of `css` in viewport coordinates."""
        r = self.js("const r = document.querySelector(arguments[0]).getBoundingClientRect();"
                    "return [r.left + r.width / 2, r.top + r.height / 2];", css)
        return round(r[0]), round(r[1])

    def drag(self, css, x0, y0, dx, dy, steps=8, pause_ms=30):
        """Drags from (x0, y0) relative to the centre of `css` by (dx, dy) (in viewport
        coordinates, so an element that moves with the drag does not move the path)."""
        cx, cy = self.centre(css)
        x0, y0 = cx + x0, cy + y0
        moves = [{"type": "pointerMove", "origin": "viewport", "x": x0, "y": y0, "duration": 0},
                 {"type": "pointerDown", "button": 0}]
        for i in range(1, steps + 1):
            moves.append({"type": "pointerMove", "origin": "viewport", "x": x0 + dx * i // steps,
                          "y": y0 + dy * i // steps, "duration": pause_ms})
        moves.append({"type": "pointerUp", "button": 0})
        self.actions({"type": "pointer", "id": "mouse",
                      "parameters": {"pointerType": "mouse"}, "actions": moves})

    def hover(self, css, x, y):
        el = {ELEMENT: self.element(css)}
        self.actions({"type": "pointer", "id": "mouse", "parameters": {"pointerType": "mouse"},
                      "actions": [{"type": "pointerMove", "origin": el, "x": x, "y": y,
                                   "duration": 0}]})

    def wheel(self, css, delta_y):
        el = {ELEMENT: self.element(css)}
        self.actions({"type": "wheel", "id": "wheel", "actions": [
            {"type": "scroll", "origin": el, "x": 0, "y": 0, "deltaX": 0, "deltaY": delta_y,
             "duration": 0}]})

    def screenshot(self, path):
        data = self.cmd("GET", "/screenshot")
        with open(path, "wb") as f:
            f.write(base64.b64decode(data))

    def quit(self):
        try:
            self.cmd("DELETE", "")
        except (OSError, WebDriverError):
            pass
        self.driver.terminate()
        self.driver.wait(timeout=10)


class Server:
    """`texfilter serve --port 0 ARGS`: its URL read from the first line it prints."""

    def __init__(self, binary, *args):
        self.proc = subprocess.Popen([binary, "serve", "--port", "0", *args],
                                     stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
        line = self.proc.stdout.readline()
        urls = [w for w in line.split() if w.startswith("http://")]
        if not urls:
            self.proc.kill()
            raise SystemExit(f"texfilter serve printed no URL: {line!r} {self.proc.stderr.read()}")
        self.url = urls[0]

    def stop(self):
        self.proc.send_signal(2)  # SIGINT, as Ctrl-C
        try:
            return self.proc.wait(timeout=15)
        except subprocess.TimeoutExpired:
            self.proc.kill()
            return self.proc.wait()


def texfilter_binary(root):
    """The release binary (built by the caller), or $TEXFILTER_BIN."""
    return os.environ.get("TEXFILTER_BIN") or os.path.join(root, "target", "release", "texfilter")
