#!/usr/bin/env python3
"""Bit identity of two texfilter builds: the same renders from both, compared byte for byte.

A speed change must not change a picture (issue 14: "outputs are bit-identical to before in
the default mode, for any thread count"). This renders every case of a matrix with both
binaries and compares the files:

- scenes: the four built-in scenes, a 64x64 tessellated plane, and the spider of
  bench/mesa/spider.toml when its mesh is installed (bench/mesa/setup.sh), which has
  overdraw and partly covered quads;
- every filter, and the views color, mip-level, mip-level-continuous and cost;
- three option sets: sRGB on all cores; linear colour on one thread; analytic derivatives
  at 4 samples per pixel with the tent filter;
- each case as OpenEXR (`render -o *.exr`: the float image exactly, and the cost view's
  texel counts), and the colour view also as PNG (the 8-bit encoding).

The EXR is what catches a change of the float image's last bits, which the 8-bit PNG
rounds away (round fifteen's binning bug changed only those). A build from before
`render -o *.exr` existed writes PNG bytes into a `.exr` name; give `--png-only` to compare
against one (then only that 8-bit check is made).

    cargo build --release && cp target/release/texfilter /tmp/texfilter-old
    # ... change, rebuild ...
    bench/bitcheck.py /tmp/texfilter-old target/release/texfilter

Exit status: 0 when every file is identical, 1 when some differ (they are listed, and
kept under --out), 2 when a render fails or the arguments are wrong.
"""

import argparse
import concurrent.futures
import filecmp
import os
import shutil
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
SPIDER = os.path.join(HERE, "mesa", "spider.toml")
SPIDER_MESH = "/usr/share/assimp/models/OBJ/spider.obj"
SCENES = ["grazing-plane", "rotated-plane", "tunnel", "homework", "tessellated-plane:64"]
FILTERS = [
    "nearest", "bilinear", "nearest-mip-nearest", "bilinear-mip-nearest",
    "nearest-mip-linear", "trilinear", "aniso4", "aniso16", "ewa", "ewa-pbrt",
    "feline4", "feline16",
]
VIEWS = ["color", "mip-level", "mip-level-continuous", "cost"]
OPTION_SETS = {
    "srgb": [],
    "linear-1t": ["--color", "linear", "--threads", "1"],
    "analytic-4spp-tent": ["--derivatives", "analytic", "--spp", "4", "--pixel-filter", "tent",
                           "--color", "linear"],
}
PNG_MAGIC = b"\x89PNG"


def cases(scenes, filters, views, png_only):
    """(name, render args) of every case: EXR of each, PNG of the colour view."""
    for scene in scenes:
        label = os.path.splitext(os.path.basename(scene))[0].replace(":", "-")
        for filt in filters:
            for view in views:
                for opt, flags in OPTION_SETS.items():
                    args = ["--scene", scene, "--filter", filt, "--view", view, *flags]
                    stem = f"{label}-{filt}-{view}-{opt}"
                    if not png_only:
                        yield f"{stem}.exr", args
                    if view == "color":
                        yield f"{stem}.png", args


def render(binary, args, path, extra):
    """One `render`; None when it worked, else what went wrong."""
    cmd = [binary, "render", *args, *extra, "-o", path]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as e:
        return f"cannot run {binary}: {e}"
    if done.returncode != 0:
        return f"{' '.join(cmd)} exited {done.returncode}: {done.stderr.strip()}"
    return None


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("old", help="the baseline texfilter binary")
    p.add_argument("new", help="the texfilter binary to check against it")
    p.add_argument("--out", help="keep the renders here (OUT/old, OUT/new); default: a "
                   "temporary folder, removed when every file is identical")
    p.add_argument("--scenes", help=f"comma-separated scenes (default: {','.join(SCENES)}, "
                   "and bench/mesa/spider.toml when its mesh is installed)")
    p.add_argument("--filters", help="comma-separated filters (default: all twelve)")
    p.add_argument("--views", help=f"comma-separated views (default: {','.join(VIEWS)})")
    p.add_argument("--size", help="render every scene at WxH instead of its own size")
    p.add_argument("--png-only", action="store_true",
                   help="compare only the 8-bit PNGs (for a baseline without EXR output)")
    p.add_argument("--jobs", type=int, default=os.cpu_count() or 1,
                   help="renders at a time (default: the cores)")
    a = p.parse_args()
    if a.jobs < 1:
        p.error("--jobs must be at least 1")
    for b in (a.old, a.new):
        if not (os.path.isfile(b) and os.access(b, os.X_OK)):
            p.error(f"{b}: not an executable file")
    split = lambda s, default: s.split(",") if s else default
    default_scenes = SCENES + ([SPIDER] if os.path.exists(SPIDER_MESH) else [])
    scenes = split(a.scenes, default_scenes)
    todo = list(cases(scenes, split(a.filters, FILTERS), split(a.views, VIEWS), a.png_only))
    extra = ["--size", a.size] if a.size else []

    out = a.out or tempfile.mkdtemp(prefix="texfilter-bitcheck-")
    dirs = {side: os.path.join(out, side) for side in ("old", "new")}
    for d in dirs.values():
        os.makedirs(d, exist_ok=True)
    jobs = [(binary, args, os.path.join(dirs[side], name))
            for name, args in todo for side, binary in (("old", a.old), ("new", a.new))]
    failures = []
    with concurrent.futures.ThreadPoolExecutor(a.jobs) as pool:
        futures = [pool.submit(render, b, args, path, extra) for b, args, path in jobs]
        for k, f in enumerate(concurrent.futures.as_completed(futures), 1):
            if (err := f.result()) is not None:
                failures.append(err)
            if k % 50 == 0 or k == len(futures):
                print(f"{k}/{len(futures)} renders", file=sys.stderr)
    if failures:
        print(f"bitcheck.py: {len(failures)} renders failed; the first:\n{failures[0]}",
              file=sys.stderr)
        sys.exit(2)

    different = []
    for name, _ in todo:
        old, new = (os.path.join(dirs[s], name) for s in ("old", "new"))
        if name.endswith(".exr"):
            with open(old, "rb") as f:
                if f.read(4) == PNG_MAGIC:
                    print(f"bitcheck.py: {a.old} writes PNG, not OpenEXR, for -o *.exr (a "
                          "build from before EXR output): compare with --png-only",
                          file=sys.stderr)
                    sys.exit(2)
        if not filecmp.cmp(old, new, shallow=False):
            different.append(name)
    for name in different:
        print(f"DIFFERENT {name}")
    print(f"{len(todo) - len(different)} identical, {len(different)} different "
          f"({len(todo)} cases: {len(scenes)} scenes)")
    if different:
        print(f"the renders are kept in {out}", file=sys.stderr)
        sys.exit(1)
    if not a.out:
        shutil.rmtree(out)


if __name__ == "__main__":
    main()
