#!/usr/bin/env python3
"""Bit identity of two texfilter builds: the same renders from both, compared byte for byte.

A speed change must not change a picture (issue 14: "outputs are bit-identical to before in
the default mode, for any thread count"). This renders every case of a matrix with both
binaries and compares the files:

- scenes: the four built-in scenes, a 64x64 tessellated plane, and the spider of
  bench/mesa/spider.toml when its mesh is installed (bench/mesa/setup.sh), which has
  overdraw and partly covered quads;
- twelve filters (each family, at 4x and 16x for the anisotropic ones), and the views
  color, mip-level, mip-level-continuous and cost;
- three option sets: sRGB on all cores; linear colour on one thread; analytic derivatives
  at 4 samples per pixel with the tent filter, in linear colour;
- each case as OpenEXR (`render -o *.exr`: the float image exactly, and the cost view's
  texel counts), and the colour view also as PNG (the 8-bit encoding).

The EXR is what catches a change of the float image's last bits, which the 8-bit PNG
rounds away (round fifteen's binning bug changed only those). A build from before
`render -o *.exr` existed writes PNG bytes into a `.exr` name (a first render of each
binary checks); give `--png-only` to compare against one (then only the 8-bit check is
made). The EXR bytes are a function of the floats for one version of the `exr` crate
(crates/texfilter-cli/src/exr_file.rs): builds with different versions of it may differ in
bytes where the floats do not.

    cargo build --release && cp target/release/texfilter /tmp/texfilter-old
    # ... change, rebuild ...
    bench/bitcheck.py /tmp/texfilter-old target/release/texfilter

The whole matrix writes about 4.7 GB (the spider's EXR files are 15 MB each), under --out
or a temporary folder that is removed unless some files differ.

Exit status: 0 when every file is identical, 1 when some differ (they are listed, and the
folder holding them named), 2 when a render fails or the arguments are wrong.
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
EXR_MAGIC = b"\x76\x2f\x31\x01"


def label(scene):
    """The start of a scene's file names: `tessellated-plane-64`, `spider` (for spider.toml)."""
    return os.path.splitext(os.path.basename(scene))[0].replace(":", "-")


def cases(scenes, filters, views, png_only):
    """(name, render args) of every case: EXR of each, PNG of the colour view."""
    for scene in scenes:
        for filt in filters:
            for view in views:
                for opt, flags in OPTION_SETS.items():
                    args = ["--scene", scene, "--filter", filt, "--view", view, *flags]
                    stem = f"{label(scene)}-{filt}-{view}-{opt}"
                    if not png_only:
                        yield f"{stem}.exr", args
                    if view == "color":
                        yield f"{stem}.png", args


def render(binary, args, path, extra):
    """One `render` into `path` (a file left there by an earlier run is removed first, so
    it cannot be compared); None when it worked, else what went wrong."""
    if os.path.exists(path):
        os.remove(path)
    cmd = [binary, "render", *args, *extra, "-o", path]
    try:
        done = subprocess.run(cmd, capture_output=True, text=True)
    except OSError as e:
        return f"cannot run {binary}: {e}"
    if done.returncode != 0:
        return f"{' '.join(cmd)} exited {done.returncode}: {done.stderr.strip()}"
    if not os.path.isfile(path):
        return f"{' '.join(cmd)} exited 0 but wrote no {path}"
    return None


def writes_exr(binary, folder):
    """Whether `binary` writes OpenEXR for `-o *.exr` (a build from before it writes PNG):
    None when it does, else what went wrong."""
    path = os.path.join(folder, "probe.exr")
    err = render(binary, ["--size", "8x8"], path, [])
    if err is not None:
        return err
    with open(path, "rb") as f:
        magic = f.read(4)
    os.remove(path)
    if magic != EXR_MAGIC:
        return (f"{binary} writes no OpenEXR for -o *.exr (a build from before EXR output): "
                "compare with --png-only")
    return None


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("old", help="the baseline texfilter binary")
    p.add_argument("new", help="the texfilter binary to check against it")
    p.add_argument("--out", help="keep the renders here (OUT/old, OUT/new); default: a "
                   "temporary folder, removed when every file is identical")
    p.add_argument("--scenes", help=f"comma-separated scenes (default: {','.join(SCENES)}, "
                   "and bench/mesa/spider.toml when its mesh is installed)")
    p.add_argument("--filters", help=f"comma-separated filters (default: {','.join(FILTERS)})")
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
    if len({label(s) for s in scenes}) != len(scenes):
        p.error(f"scenes whose file names are alike would share output files: {', '.join(scenes)}")
    todo = list(cases(scenes, split(a.filters, FILTERS), split(a.views, VIEWS), a.png_only))
    if not todo:
        p.error("no case to compare (--png-only compares the color view only)")
    extra = ["--size", a.size] if a.size else []

    out = a.out or tempfile.mkdtemp(prefix="texfilter-bitcheck-")
    different = 0
    try:
        different = compare(a, scenes, todo, extra, out)
    finally:
        # The files are kept to look at when some differ; a temporary folder is removed
        # otherwise, also when a render fails.
        if not a.out and not different:
            shutil.rmtree(out, ignore_errors=True)
    if different:
        print(f"the renders are kept in {out}", file=sys.stderr)
        sys.exit(1)


def fail(message):
    print(f"bitcheck.py: {message}", file=sys.stderr)
    sys.exit(2)


def compare(a, scenes, todo, extra, out):
    """Renders and compares every case under `out` (exits 2 when a render fails): how many
    cases differ."""
    dirs = {side: os.path.join(out, side) for side in ("old", "new")}
    for d in dirs.values():
        os.makedirs(d, exist_ok=True)
    if not a.png_only:
        for side, binary in (("old", a.old), ("new", a.new)):
            if (err := writes_exr(binary, dirs[side])) is not None:
                fail(err)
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
        fail(f"{len(failures)} renders failed; the first:\n{failures[0]}")

    different = [name for name, _ in todo
                 if not filecmp.cmp(*(os.path.join(dirs[s], name) for s in ("old", "new")),
                                    shallow=False)]
    for name in different:
        print(f"DIFFERENT {name}")
    print(f"{len(todo) - len(different)} identical, {len(different)} different "
          f"({len(todo)} cases: {len(scenes)} scenes)")
    return len(different)


if __name__ == "__main__":
    main()
