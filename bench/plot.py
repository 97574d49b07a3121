#!/usr/bin/env python3
"""Frame time against image size, texture size, triangle count and threads, as SVG plots,
and the peak resident memory of a big frame.

Runs `texfilter bench --json` on the grazing plane over a range of image sizes (default
texture), then over a range of checker texture sizes (fixed image size; the checkers are
written here as PNG, 8x8-texel squares like the default texture, so a bigger texture means
finer checks on the same plane: more minification, a bigger pyramid, colder caches), then
on `tessellated-plane:N` (the same plane cut into N x N quads, 2 N^2 triangles) at a fixed
image size, each at every thread count of --threads, and draws one line per filter and
thread count on log-log axes. Writes OUT/time_vs_image_size.svg (also per pixel:
OUT/time_per_pixel_vs_image_size.svg), OUT/time_vs_texture_size.svg,
OUT/time_vs_triangles.svg and OUT/sizes.json. Last, one 4096x4096 nearest frame of an
8192x8192 checker in its own process, whose peak resident set size (wait4's ru_maxrss) is
set against the bytes of the pyramid plus the frame (--memory-image, --memory-texture; 0
skips it).

Standard library only (the SVG is written by hand).

Usage: python3 bench/plot.py [--texfilter target/release/texfilter] [--out bench/results]
       [--filters bilinear,trilinear,aniso16,ewa] [--image-sizes 256,512,1024,2048,4096]
       [--texture-sizes 256,1024,4096,8192] [--texture-image-size 512]
       [--tessellations 1,10,100,300,1000] [--triangle-image-size 1024] [--threads 1,2]
       [--memory-image 4096] [--memory-texture 8192] [--frames 5]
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


def bench(a, size, texture=None, scene="grazing-plane"):
    cmd = [a.texfilter, "bench", "--scene", scene, "--size", f"{size}x{size}", "--filters", a.filters,
           "--frames", str(a.frames), "--warmup", "1", "--threads", a.threads, "--json"]
    if texture:
        cmd += ["--texture", texture]
    p = subprocess.run(cmd, capture_output=True, text=True)
    if p.returncode != 0:
        fail(f"{' '.join(cmd)} failed:\n{p.stderr}")
    return json.loads(p.stdout)


def peak_rss(a, image, texture_png):
    """Peak resident bytes of one `bench` process rendering one image x image nearest frame of
    the texture (the rusage of that child alone), with its JSON result."""
    cmd = [a.texfilter, "bench", "--scene", "grazing-plane", "--size", f"{image}x{image}", "--texture",
           texture_png, "--filters", "nearest", "--frames", "1", "--warmup", "0", "--warmup-ms", "0", "--threads", "1",
           "--json"]
    with tempfile.TemporaryFile() as err:
        p = subprocess.Popen(cmd, stdout=subprocess.PIPE, stderr=err)
        out = p.stdout.read()
        # wait4, not wait: the rusage of this child alone.
        _, status, usage = os.wait4(p.pid, 0)
        p.returncode = os.waitstatus_to_exitcode(status)
        if p.returncode != 0:
            err.seek(0)
            fail(f"{' '.join(cmd)} failed:\n{err.read().decode()}")
    return usage.ru_maxrss * 1024, json.loads(out)[0]


def svg_plot(title, xlabel, series, path, ylabel="median ms per frame"):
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
               f'transform="rotate(-90 16 {(T + H - B) / 2})">{ylabel}</text>')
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
    p.add_argument("--image-sizes", default="256,512,1024,2048,4096")
    p.add_argument("--texture-sizes", default="256,1024,4096,8192")
    p.add_argument("--texture-image-size", type=int, default=512)
    p.add_argument("--tessellations", default="1,10,100,300,1000",
                   help="N of tessellated-plane:N (2 N^2 triangles)")
    p.add_argument("--triangle-image-size", type=int, default=1024)
    p.add_argument("--threads", default="1,2", help="thread counts, comma-separated")
    p.add_argument("--memory-image", type=int, default=4096)
    p.add_argument("--memory-texture", type=int, default=8192)
    p.add_argument("--frames", type=int, default=5)
    a = p.parse_args()
    if a.frames < 1:
        fail("--frames must be >= 1")
    os.makedirs(a.out, exist_ok=True)
    results = {"image": {}, "texture": {}, "triangles": {}}
    for s in sizes(a.image_sizes):
        print(f"image {s}x{s} ...", file=sys.stderr)
        results["image"][s] = bench(a, s)
    for n in sizes(a.tessellations):
        print(f"tessellated-plane:{n} ...", file=sys.stderr)
        results["triangles"][2 * n * n] = bench(a, a.triangle_image_size, scene=f"tessellated-plane:{n}")
    with tempfile.TemporaryDirectory() as tmp:
        for t in sizes(a.texture_sizes):
            print(f"texture {t}x{t} ...", file=sys.stderr)
            png = os.path.join(tmp, f"checker{t}.png")
            write_atomic(png, checker_png(t))
            results["texture"][t] = bench(a, a.texture_image_size, png)
        if a.memory_image > 0 and a.memory_texture > 0:
            print(f"peak memory, {a.memory_image}^2 frame of a {a.memory_texture}^2 texture ...", file=sys.stderr)
            png = os.path.join(tmp, f"checker{a.memory_texture}.png")
            write_atomic(png, checker_png(a.memory_texture))
            rss, r = peak_rss(a, a.memory_image, png)
            frame = a.memory_image ** 2 * 4  # the RGBA8 target bench renders into
            results["memory"] = {"image": a.memory_image, "texture": a.memory_texture, "peak_rss_bytes": rss,
                                 "pyramid_bytes": r["pyramid_bytes"], "frame_bytes": frame,
                                 "ratio": rss / (r["pyramid_bytes"] + frame)}
    write_atomic(os.path.join(a.out, "sizes.json"), json.dumps(results, indent=1).encode())
    plots = [
        ("image", "time_vs_image_size", "image side (pixels), default 512x512 checker",
         "grazing plane: frame time against image size", False),
        ("image", "time_per_pixel_vs_image_size", "image side (pixels), default 512x512 checker",
         "grazing plane: frame time per pixel", True),
        ("texture", "time_vs_texture_size", f"texture side (texels), image {a.texture_image_size}x{a.texture_image_size}",
         "grazing plane: frame time against texture size", False),
        ("triangles", "time_vs_triangles", f"triangles (tessellated-plane:N), image {a.triangle_image_size}^2",
         "tessellated plane: frame time against triangle count", False),
    ]
    for kind, name, xlabel, title, per_pixel in plots:
        series = {}
        for x, entries in results[kind].items():
            for e in entries:
                y = e["median_ms"]
                if per_pixel:
                    y = y * 1e6 / (e["width"] * e["height"])
                series.setdefault(f"{e['filter']}, {e['threads']} thr", []).append((x, y))
        path = os.path.join(a.out, f"{name}.svg")
        svg_plot(title, xlabel, series, path, "ns per pixel" if per_pixel else "median ms per frame")
        print(f"wrote {path}", file=sys.stderr)
    print("median ms per frame (filter/threads)")
    for kind in ("image", "texture", "triangles"):
        for x, entries in results[kind].items():
            print(f"{kind} {x}: " + ", ".join(f"{e['filter']}/{e['threads']} {e['median_ms']:.2f}" for e in entries))
    if "memory" in results:
        m = results["memory"]
        print(f"peak RSS {m['peak_rss_bytes'] / 2**20:.0f} MiB for a {m['image']}^2 frame of a {m['texture']}^2 "
              f"texture: {m['ratio']:.2f}x (pyramid {m['pyramid_bytes'] / 2**20:.0f} MiB + frame "
              f"{m['frame_bytes'] / 2**20:.0f} MiB)")


if __name__ == "__main__":
    main()
