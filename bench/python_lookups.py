#!/usr/bin/env python3
"""Batched texture lookups per second from Python, side by side in one run with:

- the Rust criterion kernel (`cargo bench -p texfilter --bench sampling`: one thread,
  `texfilter::sampler::sample` in a loop) over the same 352 footprints;
- the binding with one thread (`RAYON_NUM_THREADS=1`, a subprocess), the fair match for
  criterion's single-threaded loop, and with all cores;
- a per-point Python loop over the binding (one `sample` call per lookup);
- a per-point Python loop over OpenImageIO's `TextureSystem.texture` (Debian's
  python3-openimageio, for the system Python), when it is installed.

The footprints are the criterion bench's (`crates/texfilter/benches/sampling.rs`): its
LCG and its mix (32 magnified, 64 isotropic 1-32 texels, 4 x 64 anisotropic of ratio 2, 4,
8, 16 at random angles over the 512x512 checker), recomputed here with the same integer
steps and float32 arithmetic (sines may differ from Rust's in the last bit). The batch
repeats the 352 footprints to `--batch` lookups. Every rate is the median of `--repeats`.

Run from the repository root, in the venv where the package is installed:

    target/py-venv/bin/python bench/python_lookups.py [--filters trilinear,aniso16,ewa]
        [--batch 180224] [--repeats 7] [--no-rust] [--no-oiio]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import statistics
import subprocess
import sys
import tempfile
import time

import numpy as np

SIDE = np.float32(512.0)


class Lcg:
    """The bench's generator: Knuth's 64-bit LCG, 24 bits of each state as a float32."""

    def __init__(self, seed: int) -> None:
        self.state = seed

    def next(self) -> np.float32:
        self.state = (self.state * 6364136223846793005 + 1442695040888963407) % (1 << 64)
        return np.float32(self.state >> 40) / np.float32(1 << 24)


def bench_footprints():
    """The criterion bench's 352 footprints as (uv, duv_dx, duv_dy) float32 arrays."""
    rng = Lcg(0x7E5F_11E7)
    tau = np.float32(2 * np.pi)
    out = []

    def uv():
        return (rng.next() * np.float32(4) - np.float32(2), rng.next() * np.float32(4) - np.float32(2))

    def footprint(p, major, minor, angle):
        d = (np.cos(angle, dtype=np.float32), np.sin(angle, dtype=np.float32))
        perp = (-d[1], d[0])
        out.append((p, (d[0] * major / SIDE, d[1] * major / SIDE), (perp[0] * minor / SIDE, perp[1] * minor / SIDE)))

    for _ in range(32):
        size = np.float32(0.1) + np.float32(0.8) * rng.next()
        p = uv()
        footprint(p, size, size, rng.next() * tau)
    for _ in range(64):
        size = np.float32(2) ** (rng.next() * np.float32(5))
        p = uv()
        footprint(p, size, size, rng.next() * tau)
    for ratio in (2.0, 4.0, 8.0, 16.0):
        for _ in range(64):
            minor = np.float32(0.5) + np.float32(3.5) * rng.next()
            p = uv()
            footprint(p, minor * np.float32(ratio), minor, rng.next() * tau)
    a = np.array(out, dtype=np.float32)  # (352, 3, 2)
    return a[:, 0], a[:, 1], a[:, 2]


def median_rate(f, n, repeats):
    times = []
    for _ in range(repeats):
        t = time.perf_counter()
        f()
        times.append(time.perf_counter() - t)
    return n / statistics.median(times)


def python_rates(filters, batch, repeats):
    """{filter: (batched lookups/s, per-point loop lookups/s)} in this process."""
    import texfilter as tf

    uv, dx, dy = bench_footprints()
    reps = -(-batch // len(uv))
    buv, bdx, bdy = (np.tile(a, (reps, 1))[:batch] for a in (uv, dx, dy))
    tex = tf.Texture.checker()
    out = {}
    for name in filters:
        s = tf.Sampler(name)
        tex.sample(s, buv, bdx, bdy)  # warm-up
        batched = median_rate(lambda: tex.sample(s, buv, bdx, bdy), batch, repeats)
        loop_n = min(batch, 5000)
        rows = [(buv[i : i + 1], bdx[i : i + 1], bdy[i : i + 1]) for i in range(loop_n)]

        def loop():
            for a, b, c in rows:
                tex.sample(s, a, b, c)

        out[name] = (batched, median_rate(loop, loop_n, max(1, repeats // 2)))
    return out, tf.threads()


def rust_rates(filters):
    """{filter: lookups/s} from the criterion bench (its median 'thrpt' estimate)."""
    pattern = "^sample/(" + "|".join(re.escape(f) for f in filters) + ")$"
    cmd = ["cargo", "bench", "-q", "-p", "texfilter", "--bench", "sampling", "--", "--noplot", pattern]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        raise SystemExit(f"cargo bench failed:\n{p.stderr[-2000:]}")
    rates = {}
    current = None
    units = {"elem/s": 1.0, "Kelem/s": 1e3, "Melem/s": 1e6, "Gelem/s": 1e9}
    for line in p.stdout.splitlines():
        m = re.match(r"^sample/(\S+)", line.strip())
        if m:
            current = m.group(1)
        t = re.search(r"thrpt:\s*\[\s*\S+ \S+\s+(\S+) (\S+)\s+\S+ \S+\s*\]", line)
        if t and current:
            rates[current] = float(t.group(1)) * units[t.group(2)]
    return rates


OIIO_LOOP = r"""
import array, sys, time, statistics
import OpenImageIO as oiio
path, data, n, mode, repeats, out = sys.argv[1], sys.argv[2], int(sys.argv[3]), sys.argv[4], int(sys.argv[5]), sys.argv[6]
v = array.array("f"); v.frombytes(open(data, "rb").read())
ts = oiio.TextureSystem()
ts.attribute("automip", 1)
opt = oiio.TextureOpt()
opt.swrap = opt.twrap = oiio.Wrap.Periodic
opt.mipmode = {"trilinear": oiio.MipMode.Trilinear, "aniso16": oiio.MipMode.Aniso, "ewa": oiio.MipMode.Aniso}[mode]
opt.interpmode = oiio.InterpMode.Bilinear
opt.anisotropic = 1 if mode == "trilinear" else 16
rows = [v[i * 6:(i + 1) * 6] for i in range(n)]
def loop():
    for u, w, dxu, dxv, dyu, dyv in rows:
        ts.texture(path, opt, u, w, dxu, dxv, dyu, dyv, 4)
colors = array.array("f")
for u, w, dxu, dxv, dyu, dyv in rows:
    colors.extend(ts.texture(path, opt, u, w, dxu, dxv, dyu, dyv, 4))
if ts.geterror():
    raise SystemExit(ts.geterror())
open(out, "wb").write(colors.tobytes())
times = []
for _ in range(repeats):
    t = time.perf_counter(); loop(); times.append(time.perf_counter() - t)
print(n / statistics.median(times))
"""


def oiio_rates(filters, repeats):
    """{filter: (lookups/s, mean |OIIO - texfilter| over the colours)} of a per-point loop
    over OIIO's TextureSystem (system Python), or None when python3-openimageio is not
    installed. OIIO has no EWA: "ewa" is measured as its anisotropic mode, the nearest it
    offers. The colour difference shows both did the same work (OIIO's own pyramid and
    probes differ a little from texfilter's)."""
    sys_python = "/usr/bin/python3"
    if not os.path.exists(sys_python):
        return None
    probe = subprocess.run([sys_python, "-c", "import OpenImageIO"], capture_output=True)
    if probe.returncode != 0:
        return None
    import texfilter as tf

    uv, dx, dy = bench_footprints()
    n = 3520
    reps = n // len(uv)
    data = np.concatenate([np.tile(a, (reps, 1)) for a in (uv, dx, dy)], axis=1).astype(np.float32)
    with tempfile.TemporaryDirectory() as d:
        png = os.path.join(d, "checker.png")
        with open(png, "wb") as f:
            f.write(tf.Texture.checker()._repr_png_())
        raw = os.path.join(d, "footprints.f32")
        data.tofile(raw)
        out = {}
        for name in filters:
            if name not in ("trilinear", "aniso16", "ewa"):
                continue
            colors = os.path.join(d, "colors.f32")
            p = subprocess.run(
                [sys_python, "-c", OIIO_LOOP, png, raw, str(n), name, str(repeats), colors],
                capture_output=True, text=True, cwd=d,
            )
            if p.returncode != 0:
                print(f"OIIO loop failed for {name}: {p.stderr[-500:]}", file=sys.stderr)
                continue
            theirs = np.fromfile(colors, dtype=np.float32).reshape(n, 4)
            ours = tf.Texture.checker().sample(tf.Sampler(name), data[:, 0:2], data[:, 2:4], data[:, 4:6])
            out[name] = (float(p.stdout.strip()), float(np.abs(theirs - ours).mean()))
    return out


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--filters", default="trilinear,aniso16,ewa")
    ap.add_argument("--batch", type=int, default=352 * 512)
    ap.add_argument("--repeats", type=int, default=7)
    ap.add_argument("--no-rust", action="store_true")
    ap.add_argument("--no-oiio", action="store_true")
    ap.add_argument("--python-only", action="store_true", help=argparse.SUPPRESS)
    a = ap.parse_args()
    filters = [f.strip() for f in a.filters.split(",") if f.strip()]
    if a.python_only:
        rates, threads = python_rates(filters, a.batch, a.repeats)
        print(json.dumps({"threads": threads, "rates": rates}))
        return

    one = subprocess.run(
        [sys.executable, __file__, "--python-only", "--filters", a.filters, "--batch", str(a.batch), "--repeats", str(a.repeats)],
        capture_output=True, text=True, env={**os.environ, "RAYON_NUM_THREADS": "1"},
    )
    if one.returncode != 0:
        raise SystemExit(one.stderr)
    single = json.loads(one.stdout)["rates"]
    multi, threads = python_rates(filters, a.batch, a.repeats)
    rust = {} if a.no_rust or not shutil.which("cargo") else rust_rates(filters)
    oiio = None if a.no_oiio else oiio_rates(filters, max(1, a.repeats // 2))

    def m(v):
        return f"{v / 1e6:10.2f}" if v else f"{'-':>10}"

    print(f"texture lookups, 512x512 checker, the criterion bench's 352 footprints; batch {a.batch}; "
          f"median of {a.repeats}; millions of lookups per second")
    head = f"{'filter':<10} {'rust 1t':>10} {'py 1t':>10} {'py/rust':>8} {f'py {threads}t':>10} {'py loop':>10} {'oiio loop':>10} {'batch/oiio':>11} {'|oiio-tf|':>10}"
    print(head)
    for f in filters:
        r = rust.get(f)
        p1 = single[f][0]
        pn, loop = multi[f]
        o, diff = (oiio or {}).get(f, (None, None))
        ratio = f"{p1 / r:8.2f}" if r else f"{'-':>8}"
        vs = f"{pn / o:11.0f}" if o else f"{'-':>11}"
        d = f"{diff:10.4f}" if diff is not None else f"{'-':>10}"
        print(f"{f:<10} {m(r)} {m(p1)} {ratio} {m(pn)} {m(loop)} {m(o)} {vs} {d}")
    if oiio is None and not a.no_oiio:
        print("(OpenImageIO not found: apt-get install python3-openimageio for the OIIO column)")
    print("rust 1t: criterion's single-threaded kernel; py 1t: the binding with RAYON_NUM_THREADS=1; "
          "py/rust: their ratio; py loop: one binding call per lookup; oiio loop: one "
          "TextureSystem.texture call per lookup (OIIO has no EWA: its anisotropic mode); "
          "|oiio-tf|: mean absolute colour difference between the two over the OIIO footprints.")


if __name__ == "__main__":
    main()
