"""Load test of `texfilter serve`, bounded and loopback only: starts its own server on
127.0.0.1 (free port, 1 MiB upload cap), runs N clients for S seconds that mix valid
renders (new views, 64 to 512 pixels, every filter), metrics and reference requests,
oversized requests (huge sizes and sample counts, uploads over the cap) and malformed ones
(bad encodings, unknown parameters, garbage request lines, truncated uploads), then stops
by itself. Reports the answers by status, the server's peak resident memory, and whether
it still answers and stops cleanly on SIGINT. Fails (exit 1) on a 5xx other than 503, a
dead server or an unclean stop.

Usage: python3 bench/serve/load.py [--clients 50] [--seconds 60] [TEXFILTER_BINARY]
"""

import argparse
import collections
import http.client
import os
import random
import socket
import sys
import threading
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
sys.path.insert(0, os.path.join(ROOT, "scripts", "browser"))
from webdriver import Server, texfilter_binary  # noqa: E402

FILTERS = ["nearest", "bilinear", "trilinear", "aniso4", "aniso16", "ewa", "ewa-pbrt",
           "feline8", "nearest-mip-nearest"]


def rss_kib(pid, field="VmRSS"):
    with open(f"/proc/{pid}/status") as f:
        for line in f:
            if line.startswith(field + ":"):
                return int(line.split()[1])
    return 0


def valid(rng):
    size = rng.choice([64, 128, 256, 512])
    q = (f"/api/render?size={size}x{size}&filter={rng.choice(FILTERS)}"
         f"&fov={rng.uniform(30, 80):.3f}")
    if rng.random() < 0.5:  # half as the page sends them: a client id, its sequence number
        rng.seq += 1
        q += f"&client=load{rng.client}&seq={rng.seq}"
    return "valid", "GET", q, None, None


def reference_or_metrics(rng):
    kind = rng.choice(["reference", "metrics"])
    return kind, "GET", f"/api/{kind}?size=64x64&ref_spp=16&fov={rng.uniform(30, 80):.2f}", None, None


def oversized(rng):
    choice = rng.randrange(3)
    if choice == 0:
        return "oversized", "GET", "/api/render?size=16384x16384", None, None
    if choice == 1:
        return "oversized", "GET", "/api/render?spp=100000&ref_spp=100000", None, None
    boundary = "b0undary"
    body = (f"--{boundary}\r\nContent-Disposition: form-data; name=\"file\"; filename=\"x.png\"\r\n\r\n"
            .encode() + os.urandom(2 * 1024 * 1024) + f"\r\n--{boundary}--\r\n".encode())
    return "oversized", "POST", "/api/upload", body, f"multipart/form-data; boundary={boundary}"


def malformed(rng):
    choice = rng.randrange(5)
    if choice == 0:
        return "malformed", "GET", "/api/render?filter=%zz%", None, None
    if choice == 1:
        return "malformed", "GET", "/api/render?nonsense=1&view=sepia", None, None
    if choice == 2:
        return "malformed", "RAW", b"\x00\x01GARBAGE / HTTP/9.9\r\n\r\n", None, None
    if choice == 3:
        body = b"--b\r\nContent-Disposition: form-data; name=\"file\"; filename=\"t.obj\"\r\n\r\nv 1 2"
        return "malformed", "POST", "/api/upload", body, "multipart/form-data; boundary=b"
    return "malformed", "POST", "/api/render", b"{}", "application/json"


def one(host, port, rng):
    kind, method, target, body, ctype = rng.choices(
        [valid, reference_or_metrics, oversized, malformed], weights=[55, 10, 15, 20])[0](rng)
    if method == "RAW":
        with socket.create_connection((host, port), timeout=30) as s:
            s.sendall(target)
            data = s.recv(64)
        status = int(data.split()[1]) if data.startswith(b"HTTP/") else 0
        return kind, status
    conn = http.client.HTTPConnection(host, port, timeout=120)
    try:
        headers = {"Content-Type": ctype} if ctype else {}
        conn.request(method, target, body=body, headers=headers)
        r = conn.getresponse()
        r.read()
        return kind, r.status
    finally:
        conn.close()


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--clients", type=int, default=50)
    ap.add_argument("--seconds", type=float, default=60)
    ap.add_argument("binary", nargs="?", default=texfilter_binary(ROOT))
    a = ap.parse_args()
    server = Server(a.binary, "--max-upload-mb", "1")
    hostport = server.url.removeprefix("http://").rstrip("/")
    host, port = hostport.rsplit(":", 1)
    assert host == "127.0.0.1", "loopback only"
    port = int(port)
    counts = collections.Counter()
    errors = collections.Counter()
    lock = threading.Lock()
    stop = time.time() + a.seconds
    peak = [0]

    def client(i):
        rng = random.Random(i)
        rng.client, rng.seq = i, 0
        while time.time() < stop:
            try:
                kind, status = one(host, port, rng)
                with lock:
                    counts[(kind, status)] += 1
            except (OSError, http.client.HTTPException) as e:
                with lock:
                    errors[type(e).__name__] += 1

    def sample():
        while time.time() < stop:
            peak[0] = max(peak[0], rss_kib(server.proc.pid))
            time.sleep(0.25)

    threads = [threading.Thread(target=client, args=(i,)) for i in range(a.clients)]
    threads.append(threading.Thread(target=sample))
    start = time.time()
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    elapsed = time.time() - start
    hwm = rss_kib(server.proc.pid, "VmHWM")
    probe = random.Random(0)
    probe.client, probe.seq = -1, 0
    alive = one(host, port, probe)  # any answer at all
    conn = http.client.HTTPConnection(host, port, timeout=30)
    conn.request("GET", "/api/info")
    info_status = conn.getresponse().status
    conn.close()
    code = server.stop()

    total = sum(counts.values())
    print(f"load test: {a.clients} clients, {elapsed:.0f} s, {total} answers "
          f"({total / elapsed:.0f}/s), loopback {hostport}")
    by_status = collections.Counter()
    for (kind, status), n in sorted(counts.items()):
        by_status[status] += n
        print(f"  {kind:<10} {status:>4}: {n}")
    print("  by status: " + ", ".join(f"{s}: {n}" for s, n in sorted(by_status.items())))
    if errors:
        print("  client-side errors: " + ", ".join(f"{k}: {n}" for k, n in errors.items()))
    print(f"  server resident memory: peak sampled {peak[0] / 1024:.0f} MiB, "
          f"high-water mark {hwm / 1024:.0f} MiB")
    print(f"  after the load: /api/info {info_status}, last probe {alive}, SIGINT exit {code}")
    bad = {s: n for s, n in by_status.items() if s >= 500 and s != 503}
    ok = not bad and info_status == 200 and code == 0
    print("PASS" if ok else f"FAIL: 5xx other than 503: {bad}")
    sys.exit(0 if ok else 1)


if __name__ == "__main__":
    main()
