#!/usr/bin/env python3
"""texfilter against Mesa (llvmpipe and softpipe) on the grazing plane, in one run.

For every GL filter mode, and interleaved so that a change of machine load hits both
sides alike: `texfilter bench --json --color linear` for the matching filter, then
`glbench` (our OpenGL program) under GALLIUM_DRIVER=llvmpipe, run by run for `--rounds`
rounds (texfilter, llvmpipe, texfilter, llvmpipe, ...); softpipe, slow, once per mode.
Each side's figure is the median over the rounds of each run's median frame, beside the
fastest frame of any round (the minimum: the least disturbed by load). Then
`texfilter render --color linear` of each filter, and `imgdiff` of each texfilter image
against Mesa's. Prints one Markdown table (texfilter and Mesa side by side per mode, the
ratios, the image differences) and the targets of issues 14 and 5 with their ratios; writes the same
to OUT/table.md and every number to OUT/results.json, the images to OUT/*.png.

The real-mesh row draws bench/mesa/spider.toml (or --mesh-scene): `texfilter export` writes
its triangles, matrix and texture to OUT/mesh-draw first, texfilter times the scene itself and
glbench times `--draw OUT/mesh-draw`, the same triangles. `--only KEY,...` runs only the named
rows and measurements (keys: see --help), e.g. `--only trilinear,mesh`.

Ratios are texfilter's median frame time over Mesa's: below 1 means texfilter is faster.
Colour is linear on both sides (GL's RGBA8 texture is plain numbers; its mipmaps are box
averages of the stored values, as texfilter's are in linear mode).

Run through run.sh, which installs Mesa, builds glbench/imgdiff and texfilter first.
Standard library only.
"""

import argparse
import datetime
import json
import os
import platform
import subprocess
import sys
import tempfile

import hostload  # bench/mesa/hostload.py: the rest of the host's load over the run

# (key for --only, GL mode for glbench, texfilter filter, label[, scene]). EWA has no GL
# mode: it is set against GL's best, 16x anisotropic. The scene is grazing-plane unless a
# fifth element names another: the tessellated plane draws the same picture from 2 million
# triangles; MESH is the real mesh (--mesh-scene), which glbench draws from its export.
TESSELLATED = "tessellated-plane"
MESH = "mesh"
MODES = [
    ("nearest", "nearest", "nearest", "GL_NEAREST"),
    ("bilinear", "linear", "bilinear", "GL_LINEAR"),
    ("bilinear-mip-nearest", "linear_mipmap_nearest", "bilinear-mip-nearest", "GL_LINEAR_MIPMAP_NEAREST"),
    ("trilinear", "linear_mipmap_linear", "trilinear", "GL_LINEAR_MIPMAP_LINEAR"),
    ("aniso16", "aniso16", "aniso16", "GL_LINEAR_MIPMAP_LINEAR + MAX_ANISOTROPY 16"),
    ("ewa", "aniso16", "ewa", "(EWA vs GL's 16x anisotropic)"),
    ("ewa-pbrt", "aniso16", "ewa-pbrt", "(pbrt's EWA vs GL's 16x anisotropic)"),
    ("feline16", "aniso16", "feline16", "(Feline 16 vs GL's 16x anisotropic)"),
    ("tessellated", "linear_mipmap_linear", "trilinear", "GL_LINEAR_MIPMAP_LINEAR, 2M triangles", TESSELLATED),
    ("mesh", "linear_mipmap_linear", "trilinear", "GL_LINEAR_MIPMAP_LINEAR, real mesh", MESH),
]
# Measurements after the table, also selectable with --only.
EXTRAS = ["reference", "memory", "scaling"]
DRIVERS = ["llvmpipe", "softpipe"]
HERE = os.path.dirname(os.path.abspath(__file__))


def fail(msg):
    print(f"compare.py: {msg}", file=sys.stderr)
    sys.exit(2)


def run_json(cmd, env=None):
    """Runs `cmd`, returns its stdout parsed as JSON; exits with the command's stderr on failure."""
    p = subprocess.run(cmd, capture_output=True, text=True, env=env)
    if p.returncode != 0:
        fail(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stderr}")
    try:
        return json.loads(p.stdout)
    except json.JSONDecodeError:
        fail(f"{' '.join(cmd)} printed no JSON:\n{p.stdout}")


def texfilter_bench(a, filt, scene):
    cmd = [a.texfilter, "bench", "--scene", scene, "--size", a.size, "--color", "linear",
           "--filters", filt, "--frames", str(a.frames), "--warmup", str(a.warmup),
           "--warmup-ms", str(a.warmup_ms), "--json"]
    if a.threads:
        cmd += ["--threads", str(a.threads)]
    return run_json(cmd)[0]


def glbench(a, driver, args):
    """glbench with `args` on Mesa's `driver` (--threads as LP_NUM_THREADS), checking that
    GL_RENDERER is that driver."""
    env = dict(os.environ, GALLIUM_DRIVER=driver)
    if a.threads:
        env["LP_NUM_THREADS"] = str(a.threads)
    r = run_json([a.glbench, *args], env)
    if driver not in r["renderer"]:
        fail(f"asked Mesa for {driver} but GL_RENDERER is '{r['renderer']}'")
    return r


def mesa_bench(a, mode, driver, out_png, scene, draw=None):
    """glbench on `driver`: the built-in `scene`, or with `draw` the directory `texfilter
    export` wrote (glbench checks that --size is the draw's)."""
    # softpipe's frames take seconds: one untimed frame warms it.
    frames, warmup, warmup_ms = ((a.frames, a.warmup, a.warmup_ms) if driver == "llvmpipe"
                                 else (a.softpipe_frames, 1, 0))
    what = ["--draw", draw] if draw else ["--scene", scene]
    return glbench(a, driver, ["--mode", mode, *what, "--size", a.size, "--frames", str(frames),
                               "--warmup", str(warmup), "--warmup-ms", str(warmup_ms), "--out", out_png])


def texfilter_render(a, filt, out_png, scene):
    p = subprocess.run([a.texfilter, "render", "--scene", scene, "--size", a.size,
                        "--color", "linear", "--filter", filt, "-o", out_png],
                       capture_output=True, text=True)
    if p.returncode != 0:
        fail(f"texfilter render --filter {filt} failed:\n{p.stderr}")


def export_mesh(a):
    """`texfilter export` of the real mesh at --size in linear colour into OUT/mesh-draw, for
    glbench --draw; returns (directory, draw.json's scene name and triangle count)."""
    out = os.path.join(a.out, "mesh-draw")
    p = subprocess.run([a.texfilter, "export", "--scene", a.mesh_scene, "--size", a.size, "--color", "linear",
                        "--out", out], capture_output=True, text=True)
    if p.returncode != 0:
        fail(f"texfilter export --scene {a.mesh_scene} failed:\n{p.stderr}")
    with open(os.path.join(out, "draw.json")) as f:
        draw = json.load(f)
    return out, draw["scene"], draw["triangles"]


def machine():
    model = "unknown CPU"
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return f"{os.cpu_count()} cores ({model}), {platform.system()} {platform.release()}"


def write_atomic(path, text):
    """Writes through a temporary file and a rename: no half-written file on failure."""
    tmp = f"{path}.{os.getpid()}.tmp"
    with open(tmp, "w") as f:
        f.write(text)
    os.replace(tmp, path)


def git_commit():
    root = os.path.dirname(os.path.abspath(__file__))
    p = subprocess.run(["git", "-C", root, "describe", "--always", "--dirty"], capture_output=True, text=True)
    return p.stdout.strip() or "unknown"


def rounds_summary(runs):
    """One figure from several runs of one side: the median of the runs' medians, the
    fastest frame of any run, and every run's median (for results.json)."""
    medians = sorted(r["median_ms"] for r in runs)
    n = len(medians)
    median = medians[n // 2] if n % 2 else (medians[n // 2 - 1] + medians[n // 2]) / 2
    return dict(runs[-1], median_ms=median, min_ms=min(r["min_ms"] for r in runs),
                run_medians_ms=[r["median_ms"] for r in runs])


def measure(a):
    os.makedirs(a.out, exist_ok=True)
    rows, mesa_cache = [], {}
    for row_key, mode, filt, label, *rest in MODES:
        if row_key not in a.only:
            continue
        scene, draw, mesh = rest[0] if rest else "grazing-plane", None, None
        if scene == MESH:
            draw, name, triangles = export_mesh(a)
            scene, mesh = a.mesh_scene, f"{name}, {triangles} triangles"
            label = f"{label} ({mesh})"
        tag = {"grazing-plane": "", a.mesh_scene: "mesh-"}.get(scene, f"{scene}-")
        tf_runs, lp_runs = [], []
        png = os.path.join(a.out, f"mesa-llvmpipe-{tag}{mode}.png")
        for k in range(a.rounds):
            print(f"  {label}: texfilter {filt}, round {k + 1}/{a.rounds} ...", file=sys.stderr)
            tf_runs.append(texfilter_bench(a, filt, scene))
            # Every row interleaves its own llvmpipe runs (the EWA and Feline rows too), so
            # each ratio is of runs side by side.
            print(f"  {label}: Mesa llvmpipe, round {k + 1}/{a.rounds} ...", file=sys.stderr)
            lp_runs.append(dict(mesa_bench(a, mode, "llvmpipe", png, scene, draw), png=png))
        mesa = {"llvmpipe": rounds_summary(lp_runs)}
        key = (mode, "softpipe", scene)
        if key not in mesa_cache:  # the EWA and Feline rows reuse aniso16's softpipe run
            print(f"  {label}: Mesa softpipe ...", file=sys.stderr)
            spng = os.path.join(a.out, f"mesa-softpipe-{tag}{mode}.png")
            mesa_cache[key] = dict(mesa_bench(a, mode, "softpipe", spng, scene, draw), png=spng)
        mesa["softpipe"] = mesa_cache[key]
        rows.append({"key": row_key, "mode": mode, "label": label, "filter": filt, "scene": scene, "tag": tag,
                     "mesh": mesh, "texfilter": rounds_summary(tf_runs), "mesa": mesa})
    for row in rows:
        png = os.path.join(a.out, f"texfilter-{row['tag']}{row['filter']}.png")
        texfilter_render(a, row["filter"], png, row["scene"])
        row["texfilter"]["png"] = png
        row["diff"] = {d: run_json([a.imgdiff, png, row["mesa"][d]["png"]]) for d in DRIVERS}
    return rows


def table(rows):
    head = ["mode (GL)", "texfilter", "texfilter ms (min)", "llvmpipe ms (min)", "tf/llvmpipe (min)",
            "softpipe ms", "tf/softpipe", "diff vs llvmpipe max/mean", "diff vs softpipe max/mean"]
    body = []
    for r in rows:
        t, t_min = r["texfilter"]["median_ms"], r["texfilter"]["min_ms"]
        lp, lp_min = r["mesa"]["llvmpipe"]["median_ms"], r["mesa"]["llvmpipe"]["min_ms"]
        sp = r["mesa"]["softpipe"]["median_ms"]
        dl, ds = r["diff"]["llvmpipe"], r["diff"]["softpipe"]
        body.append([r["label"], r["filter"], f"{t:.2f} ({t_min:.2f})", f"{lp:.2f} ({lp_min:.2f})",
                     f"{t / lp:.2f} ({t_min / lp_min:.2f})", f"{sp:.1f}",
                     f"{t / sp:.3f}", f"{dl['max_abs']} / {dl['mean_abs']:.2f}",
                     f"{ds['max_abs']} / {ds['mean_abs']:.2f}"])
    widths = [max(len(x) for x in col) for col in zip(head, *body)]
    line = lambda cells: "| " + " | ".join(c.ljust(w) for c, w in zip(cells, widths)) + " |"
    sep = "|" + "|".join("-" * (w + 2) for w in widths) + "|"
    return "\n".join([line(head), sep] + [line(b) for b in body])


def reference_bench(a):
    """The supersampled reference of docs/design.md at 256x256, 512 samples per pixel (bilinear at
    level 0, Gaussian pixel filter): issue 14's target is one frame in at most 0.5 s. Warmed up
    like every other row (a sweep renders many in one process)."""
    cmd = [a.texfilter, "bench", "--scene", "grazing-plane", "--size", "256x256", "--filters", "bilinear",
           "--spp", "512", "--pixel-filter", "gaussian", "--frames", str(a.reference_frames), "--warmup", "0",
           "--warmup-ms", str(a.warmup_ms), "--json"]
    if a.threads:
        cmd += ["--threads", str(a.threads)]
    return run_json(cmd)[0]


def memory_bench(a):
    """One 4096x4096 nearest frame of an 8192x8192 checker in a process of its own
    (bench/plot.py's measurement): its bench row, whose pyramid bytes over level 0's RGBA8
    bytes issue 5 wants <= 1.4, and its peak resident memory against the pyramid's bytes
    plus the RGBA8 frame's, which issue 14 wants <= 1.5. The PNG is written to a temporary
    directory."""
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))
    from plot import checker_png, peak_rss  # bench/plot.py: the same checker at any size

    with tempfile.TemporaryDirectory() as tmp:
        png = os.path.join(tmp, "checker8192.png")
        with open(png, "wb") as f:
            f.write(checker_png(8192))
        rss, row = peak_rss(argparse.Namespace(texfilter=a.texfilter), 4096, png)
    frame = 4096 * 4096 * 4
    peak = {"peak_rss_bytes": rss, "pyramid_bytes": row["pyramid_bytes"], "frame_bytes": frame,
            "ratio": rss / (row["pyramid_bytes"] + frame)}
    return row, peak


def scaling_bench(a):
    """Trilinear frame time per pixel from 256x256 to 4096x4096 (all cores; the median of
    more frames for the small sizes, whose 1 ms frames a scheduler hiccup moves most): the
    largest over the smallest, which issue 14 wants within 20 %. llvmpipe's trilinear frame at
    each size, run right after, and texfilter's texels per pixel say how much of the spread
    is the scene's: the larger the image, the more of the plane is magnified, where trilinear
    reads one level's 4 texels instead of two levels' 8."""
    per_pixel, llvmpipe, texels = {}, {}, {}
    for side in (256, 512, 1024, 2048, 4096):
        frames = {256: 101, 512: 51, 1024: 15}.get(side, 5)
        cmd = [a.texfilter, "bench", "--scene", "grazing-plane", "--size", f"{side}x{side}", "--color", "linear",
               "--filters", "trilinear", "--frames", str(frames), "--warmup", "3",
               "--warmup-ms", str(a.warmup_ms), "--json"]
        if a.threads:
            cmd += ["--threads", str(a.threads)]
        row = run_json(cmd)[0]
        per_pixel[side] = row["median_ms"] * 1e6 / (side * side)
        texels[side] = row["texels_per_pixel"]
        gl = glbench(a, "llvmpipe", ["--mode", "linear_mipmap_linear", "--scene", "grazing-plane",
                                     "--size", f"{side}x{side}", "--frames", str(frames), "--warmup", "3",
                                     "--warmup-ms", str(a.warmup_ms)])
        llvmpipe[side] = gl["median_ms"] * 1e6 / (side * side)
    spread = lambda d: max(d.values()) / min(d.values())
    return {"ns_per_pixel": per_pixel, "spread": spread(per_pixel), "texels_per_pixel": texels,
            "llvmpipe_ns_per_pixel": llvmpipe, "llvmpipe_spread": spread(llvmpipe)}


def targets(rows, reference, memory, peak=None, scaling=None):
    by = {r["key"]: r for r in rows}
    ratio = lambda k, d="llvmpipe": by[k]["texfilter"]["median_ms"] / by[k]["mesa"][d]["median_ms"]
    # (row key, name, Mesa driver, target); a row not measured (--only) has no check.
    wanted = [
        ("trilinear", "trilinear: texfilter / llvmpipe trilinear", "llvmpipe", 1.0),
        ("nearest", "nearest: texfilter / llvmpipe nearest", "llvmpipe", 1.0),
        ("bilinear", "bilinear: texfilter / llvmpipe bilinear", "llvmpipe", 1.0),
        ("tessellated", "tessellated plane (2M triangles), trilinear: texfilter / llvmpipe", "llvmpipe", 1.0),
        ("mesh", None, "llvmpipe", 1.0),
        ("ewa", "ewa: texfilter / llvmpipe aniso16", "llvmpipe", 1.0),
        ("ewa", "ewa: texfilter / softpipe aniso16", "softpipe", 0.1),
        ("feline16", "feline16: texfilter / llvmpipe aniso16", "llvmpipe", 0.5),
        ("aniso16", "aniso16: texfilter / llvmpipe aniso16 (issue 5)", "llvmpipe", 0.5),
    ]
    checks, notes = [], []
    for key, name, driver, goal in wanted:
        if key in by:
            name = name or f"real mesh ({by[key]['mesh']}), trilinear: texfilter / llvmpipe"
            checks.append((name, ratio(key, driver), "<=", goal))
    if reference:
        checks.append(("reference 256x256, 512 spp: seconds per frame", reference["median_ms"] / 1e3, "<=", 0.5))
    if memory:
        checks.append(("memory: 8192x8192 pyramid bytes / level-0 RGBA8 bytes (issue 5)",
                       memory["pyramid_over_rgba8"], "<=", 1.4))
    if peak:
        checks.append((f"peak memory, 4096x4096 frame of an 8192x8192 texture: {peak['peak_rss_bytes'] / 2**20:.0f} "
                       f"MiB / (pyramid + RGBA8 frame, {(peak['pyramid_bytes'] + peak['frame_bytes']) / 2**20:.0f} MiB)",
                       peak["ratio"], "<=", 1.5))
    if scaling:
        shown = ", ".join(f"{k}^2 {v:.1f}" for k, v in scaling["ns_per_pixel"].items())
        checks.append((f"trilinear ns per pixel, 256^2 to 4096^2 ({shown}): largest / smallest",
                       scaling["spread"], "<=", 1.2))
        if "llvmpipe_spread" in scaling:
            lp = ", ".join(f"{k}^2 {v:.1f}" for k, v in scaling["llvmpipe_ns_per_pixel"].items())
            tx = ", ".join(f"{k}^2 {v:.2f}" for k, v in scaling["texels_per_pixel"].items())
            notes.append(f"  (context, no target: llvmpipe's trilinear ns per pixel {lp}: largest / smallest "
                         f"{scaling['llvmpipe_spread']:.2f}; texfilter's texels per pixel {tx})")
    out = []
    for name, value, op, goal in checks:
        ok = value <= goal if op == "<=" else value >= goal
        out.append(f"- {name} = {value:.2f} (target {op} {goal:g}): {'met' if ok else 'NOT met'}")
    return "\n".join(out + notes)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--texfilter", required=True, help="the texfilter binary")
    p.add_argument("--glbench", required=True, help="the glbench binary")
    p.add_argument("--imgdiff", required=True, help="the imgdiff binary")
    p.add_argument("--size", default="1024x1024", help="image size WxH (default 1024x1024)")
    p.add_argument("--frames", type=int, default=15, help="timed frames, texfilter and llvmpipe")
    p.add_argument("--warmup", type=int, default=3, help="untimed frames first")
    p.add_argument("--warmup-ms", type=int, default=200,
                   help="and untimed frames until this many ms have passed, texfilter and llvmpipe alike "
                        "(on a busy host a fresh worker pool can share work unevenly at first; default 200)")
    p.add_argument("--softpipe-frames", type=int, default=3, help="timed frames on softpipe (slow)")
    p.add_argument("--rounds", type=int, default=3,
                   help="texfilter and llvmpipe runs per mode, alternating (default 3)")
    p.add_argument("--reference-frames", type=int, default=1,
                   help="timed frames of the 256x256 512-spp reference (0: skip it)")
    p.add_argument("--no-memory", action="store_true", help="skip the 8192x8192 pyramid memory checks")
    p.add_argument("--no-scaling", action="store_true", help="skip the time-per-pixel check over image sizes")
    p.add_argument("--threads", type=int, default=0, help="threads for both (default: all cores)")
    p.add_argument("--out", default="out", help="directory for images, table.md and results.json")
    p.add_argument("--mesh-scene", default=os.path.join(HERE, "spider.toml"),
                   help="the real mesh's scene for texfilter (a .toml, .obj, .gltf or .glb; default spider.toml)")
    keys = [m[0] for m in MODES] + EXTRAS
    p.add_argument("--only", help=f"comma-separated rows and measurements to run, of: {', '.join(keys)} "
                                  "(default: all)")
    a = p.parse_args()
    a.only = set(keys) if a.only is None else {k.strip() for k in a.only.split(",") if k.strip()}
    if not a.only or a.only - set(keys):
        fail(f"--only names {', '.join(sorted(a.only - set(keys))) or 'nothing'}; expected some of {', '.join(keys)}")
    if (a.frames < 1 or a.softpipe_frames < 1 or a.rounds < 1 or a.warmup < 0 or a.warmup_ms < 0
            or a.threads < 0 or a.reference_frames < 0):
        fail("--frames, --softpipe-frames and --rounds must be >= 1; --warmup, --warmup-ms, --threads, "
             "--reference-frames >= 0")

    started = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    load_before = hostload.snapshot()
    rows = measure(a)
    reference = None
    if a.reference_frames and "reference" in a.only:
        print("  reference 256x256 at 512 spp ...", file=sys.stderr)
        reference = reference_bench(a)
    memory = peak = None
    if not a.no_memory and "memory" in a.only:
        print("  memory of an 8192x8192 pyramid and a 4096x4096 frame of it ...", file=sys.stderr)
        memory, peak = memory_bench(a)
    scaling = None
    if not a.no_scaling and "scaling" in a.only:
        print("  trilinear per pixel, 256x256 to 4096x4096 ...", file=sys.stderr)
        scaling = scaling_bench(a)
    load = hostload.other_load(load_before, hostload.snapshot())
    lp = rows[0]["mesa"]["llvmpipe"] if rows else {"version": "-", "renderer": "not run"}
    header = (f"grazing-plane {a.size} unless the row names another scene, --color linear, median of "
              f"{a.frames} frames after {a.warmup} "
              f"warm-up (and at least {a.warmup_ms} ms of them), {a.rounds} alternating rounds of texfilter and llvmpipe (the median of the "
              f"rounds' medians; in brackets the fastest frame) (softpipe: {a.softpipe_frames} after 1, "
              f"one round); threads: "
              f"{a.threads or 'all cores'}\n"
              f"date: {started}; machine: {machine()}\n"
              f"{hostload.describe(load)}\n"
              f"Mesa: {lp['version']}, {lp['renderer']} / softpipe; texfilter commit {git_commit()}\n"
              f"diff: absolute 8-bit difference over R, G, B of the whole image (max / mean)")
    if a.only != set(keys):
        header += f"\nonly: {', '.join(k for k in keys if k in a.only)}"
    text = f"{header}\n\n{table(rows)}\n\nTargets (issue 14, and two of issue 5):\n{targets(rows, reference, memory, peak, scaling)}\n"
    print(text)
    write_atomic(os.path.join(a.out, "table.md"), text)
    results = {"date": started, "machine": machine(), "size": a.size, "rows": rows, "reference": reference,
               "memory": memory, "peak_memory": peak, "scaling": scaling, "host_load": load}
    write_atomic(os.path.join(a.out, "results.json"), json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
