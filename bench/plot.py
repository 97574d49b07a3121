#!/usr/bin/env python3
"""Frame time against image size and against texture size, as SVG plots.

Runs `texfilter bench --json` on the grazing plane over a range of image sizes (default
texture), then over a range of checker texture sizes (fixed image size; the checkers are
written here as PNG, 8x8-texel squares like the default texture, so a bigger texture means
finer checks on the same plane: more minification, a bigger pyramid, colder caches), and
draws one line per filter on log-log axes. Writes OUT/time_vs_image_size.svg,
OUT/time_vs_texture_size.svg and OUT/sizes.json.

Standard library only (the SVG is written by hand).

Usage: python3 bench/plot.py [--texfilter target/release/texfilter] [--out bench/results]
       [--filters bilinear,trilinear,aniso16,ewa] [--image-sizes 128,256,512,1024,2048]
       [--texture-sizes 64,256,1024,4096] [--texture-image-size 512] [--frames 5]
"""

import argparse
import json
import math
import os
import struct
import subprocess
import sys
import tempfile
import zlib

COLORS = ["#1f77b4", "#d62728", "#2ca02c", "#9467bd", "#ff7f0e", "#8c564b", "#e377c2", "#17becf"]


def fail(msg):
    print(f"plot.py: {msg}", file=sys.stderr)
    sys.exit(2)


def write_atomic(path, data):
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "wb") as f:
        f.write(data)
    os.replace(tmp, path)


def checker_png(side):
    """A side x side 8-bit grey PNG: white where ((x>>3)+(y>>3)) is even (docs/design.md's checker)."""
    rows = []
    for y in range(side):
        row = bytes(255 if ((x >> 3) + (y >> 3)) % 2 == 0 else 0 for x in range(min(side, 16)))
        row = (row * (side // len(row) + 1))[:side]  # the pattern repeats every 16 texels
        rows.append(b"\x00" + row)

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))

    ihdr = struct.pack(">IIBBBBB", side, side, 8, 0, 0, 0, 0)
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", ihdr) + chunk(b"IDAT", zlib.compress(b"".join(rows), 6))
            + chunk(b"IEND", b""))


def bench(a, size, texture=None):
    cmd = [a.texfilter, "bench", "--scene", "grazing-plane", "--size", f"{size}x{size}", "--filters", a.filters,
           "--frames", str(a.frames), "--warmup", "1", "--json"]
    if texture:
        cmd += ["--texture", texture]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        fail(f"{' '.join(cmd)} failed:\n{p.stderr}")
    return json.loads(p.stdout)


def svg_plot(title, xlabel, series, path):
    """Log-log line plot of {name: [(x, ms)]}."""
    W, H, L, R, T, B = 640, 420, 70, 150, 40, 50
    xs = [x for pts in series.values() for x, _ in pts]
    ys = [y for pts in series.values() for _, y in pts]
    x0, x1 = math.log2(min(xs)), math.log2(max(xs))
    y0, y1 = math.floor(math.log10(min(ys))), math.ceil(math.log10(max(ys)))
    x1 = x1 if x1 > x0 else x0 + 1
    y1 = y1 if y1 > y0 else y0 + 1
    px = lambda x: L + (math.log2(x) - x0) / (x1 - x0) * (W - L - R)
    py = lambda y: H - B - (math.log10(y) - y0) / (y1 - y0) * (H - T - B)
    out = [f'<svg xmlns="http://www.w3.org/2000/svg" width="{W}" height="{H}" font-family="sans-serif" '
           f'font-size="12"><rect width="{W}" height="{H}" fill="white"/>',
           f'<text x="{W / 2}" y="22" text-anchor="middle" font-size="15">{title}</text>']
    for e in range(y0, y1 + 1):
        y = py(10 ** e)
        out.append(f'<line x1="{L}" x2="{W - R}" y1="{y:.1f}" y2="{y:.1f}" stroke="#ddd"/>'
                   f'<text x="{L - 6}" y="{y + 4:.1f}" text-anchor="end">{10 ** e:g}</text>')
    for x in sorted(set(xs)):
        out.append(f'<line x1="{px(x):.1f}" x2="{px(x):.1f}" y1="{T}" y2="{H - B}" stroke="#eee"/>'
                   f'<text x="{px(x):.1f}" y="{H - B + 16}" text-anchor="middle">{x}</text>')
    out.append(f'<rect x="{L}" y="{T}" width="{W - L - R}" height="{H - T - B}" fill="none" stroke="black"/>')
    out.append(f'<text x="{(L + W - R) / 2}" y="{H - 12}" text-anchor="middle">{xlabel}</text>')
    out.append(f'<text x="16" y="{(T + H - B) / 2}" text-anchor="middle" '
               f'transform="rotate(-90 16 {(T + H - B) / 2})">median ms per frame</text>')
    for i, (name, pts) in enumerate(series.items()):
        c = COLORS[i % len(COLORS)]
        d = " ".join(f"{px(x):.1f},{py(y):.1f}" for x, y in pts)
        out.append(f'<polyline points="{d}" fill="none" stroke="{c}" stroke-width="2"/>')
        out += [f'<circle cx="{px(x):.1f}" cy="{py(y):.1f}" r="3" fill="{c}"/>' for x, y in pts]
        ly = T + 16 + 18 * i
        out.append(f'<line x1="{W - R + 12}" x2="{W - R + 32}" y1="{ly - 4}" y2="{ly - 4}" stroke="{c}" '
                   f'stroke-width="2"/><text x="{W - R + 38}" y="{ly}">{name}</text>')
    out.append("</svg>\n")
    write_atomic(path, "\n".join(out).encode())


def sizes(s):
    try:
        v = [int(t) for t in s.split(",") if t.strip()]
    except ValueError:
        fail(f"'{s}' is not a comma-separated list of sizes")
    if not v or min(v) < 1:
        fail(f"'{s}' is not a list of positive sizes")
    return v


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--texfilter", default="target/release/texfilter")
    p.add_argument("--out", default="bench/results")
    p.add_argument("--filters", default="bilinear,trilinear,aniso16,ewa")
    p.add_argument("--image-sizes", default="128,256,512,1024,2048")
    p.add_argument("--texture-sizes", default="64,256,1024,4096")
    p.add_argument("--texture-image-size", type=int, default=512)
    p.add_argument("--frames", type=int, default=5)
    a = p.parse_args()
    if a.frames < 1:
        fail("--frames must be >= 1")
    os.makedirs(a.out, exist_ok=True)
    results = {"image": {}, "texture": {}}
    for s in sizes(a.image_sizes):
        print(f"image {s}x{s} ...", file=sys.stderr)
        results["image"][s] = bench(a, s)
    with tempfile.TemporaryDirectory() as tmp:
        for t in sizes(a.texture_sizes):
            print(f"texture {t}x{t} ...", file=sys.stderr)
            png = os.path.join(tmp, f"checker{t}.png")
            write_atomic(png, checker_png(t))
            results["texture"][t] = bench(a, a.texture_image_size, png)
    write_atomic(os.path.join(a.out, "sizes.json"), json.dumps(results, indent=1).encode())
    for kind, xlabel, title in [
        ("image", "image side (pixels), default 512x512 checker",
         "grazing plane: frame time against image size"),
        ("texture", f"texture side (texels), image {a.texture_image_size}x{a.texture_image_size}",
         "grazing plane: frame time against texture size"),
    ]:
        series = {}
        for x, entries in results[kind].items():
            for e in entries:
                series.setdefault(e["filter"], []).append((x, e["median_ms"]))
        path = os.path.join(a.out, f"time_vs_{kind}_size.svg")
        svg_plot(title, xlabel, series, path)
        print(f"wrote {path}", file=sys.stderr)
    threads = next(iter(results["image"].values()))[0]["threads"]
    print(f"{threads} threads; median ms per frame")
    for kind in ("image", "texture"):
        for x, entries in results[kind].items():
            print(f"{kind} {x}: " + ", ".join(f"{e['filter']} {e['median_ms']:.2f}" for e in entries))


if __name__ == "__main__":
    main()
