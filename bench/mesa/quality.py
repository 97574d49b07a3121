#!/usr/bin/env python3
"""texfilter's filters against Mesa's, scored on the same reference: quality, not speed.

For each case (a built-in scene and a texture: the checker and two photographs on the
grazing plane, the checker on rotated-plane and tunnel), at 256x256 in linear colour:
- Mesa draws the scene with `glbench` under llvmpipe and softpipe, for trilinear
  (GL_LINEAR_MIPMAP_LINEAR) and anisotropic 2x..16x;
- texfilter renders trilinear, aniso16, feline16, ewa, ewa32 (its eccentricity clamp at 32)
  and ewa-pbrt at LOD biases +1 .. -1.5 (the curves of quality against cost);
- `texfilter score` scores every image against one supersampled reference of the case
  (512 spp, Gaussian pixel filter: the project's default), so all images meet the same
  judge. Texels per pixel come from texfilter's own count.

Prints one Markdown table per case and the checks of issue 11 ("ewa at its default is at
least as good as Mesa's best anisotropic mode everywhere, >= 3 dB better on the checker;
somewhere on its curve >= 6 dB better everywhere; feline16 beats trilinear and aniso16
everywhere at fewer texels per pixel than ewa"), and writes OUT/quality.md and
OUT/quality.json. It also draws Mesa's images of the demo's own scene (grazing plane,
256x256, sRGB: --srgb) into DEMO_OUT, for `texfilter demo --mesa-images DEMO_OUT`. Run through quality.sh, which installs Mesa, builds glbench and
texfilter and fetches the photographs. Standard library only.
"""

import argparse
import datetime
import json
import os
import re
import subprocess
import sys

from compare import fail, git_commit, machine, run_json, write_atomic

# (case name, scene, texture file name in --photos or None for the scene's checker)
CASES = [
    ("grazing-plane, checker", "grazing-plane", None),
    ("grazing-plane, astronaut", "grazing-plane", "astronaut.png"),
    ("grazing-plane, brick", "grazing-plane", "brick.png"),
    ("rotated-plane, checker", "rotated-plane", None),
    ("tunnel, checker", "tunnel", None),
]
MESA_MODES = ["linear_mipmap_linear", "aniso2", "aniso4", "aniso8", "aniso16"]
DRIVERS = ["llvmpipe", "softpipe"]
# texfilter filters, each at every bias of BIASES (the curve); bias 0 is the default.
# ewa32: EWA with its eccentricity clamp opened from 16 to 32 (a second axis of ewa's curve).
FILTERS = ["trilinear", "aniso16", "feline16", "ewa", "ewa32", "ewa-pbrt"]
BIASES = [1.0, 0.5, 0.0, -0.5, -1.0, -1.5]
WROTE = re.compile(r"([0-9.]+) texels per pixel")


def scene_flags(scene, texture):
    return ["--scene", scene, "--size", "256x256", "--color", "linear"] + (
        ["--texture", texture] if texture else [])


# Mesa's modes in the demo's table.
DEMO_MODES = ["linear_mipmap_nearest", "linear_mipmap_linear", "aniso16"]


def mesa_image(a, scene, texture, driver, mode, png, srgb=False):
    env = dict(os.environ, GALLIUM_DRIVER=driver)
    cmd = [a.glbench, "--mode", mode, "--scene", scene, "--size", "256x256", "--frames", "1",
           "--warmup", "0", "--out", png] + (["--texture", texture] if texture else [])
    cmd += ["--srgb"] if srgb else []
    r = run_json(cmd, env)
    if driver not in r["renderer"]:
        fail(f"asked Mesa for {driver} but GL_RENDERER is '{r['renderer']}'")


def texfilter_image(a, scene, texture, filt, bias, png):
    """Renders one image; returns texfilter's texels per pixel."""
    cmd = [a.texfilter, "render", "--filter", filt, "--lod-bias", str(bias), "-o", png]
    p = subprocess.run(cmd + scene_flags(scene, texture), capture_output=True, text=True)
    m = WROTE.search(p.stderr + p.stdout)
    if p.returncode != 0 or not m:
        fail(f"{' '.join(cmd)} failed ({p.returncode}):\n{p.stderr}")
    return float(m.group(1))


def measure_case(a, name, scene, texture_name):
    texture = os.path.join(a.photos, texture_name) if texture_name else None
    if texture and not os.path.exists(texture):
        fail(f"{texture}: missing (quality.sh fetches the photographs)")
    tag = re.sub(r"[^a-z0-9]+", "-", name.lower()).strip("-")
    images = []
    for driver in DRIVERS:
        for mode in MESA_MODES:
            png = os.path.join(a.out, f"{tag}-mesa-{driver}-{mode}.png")
            print(f"  {name}: Mesa {driver} {mode}", file=sys.stderr)
            mesa_image(a, scene, texture, driver, mode, png)
            images.append({"renderer": f"mesa-{driver}", "filter": mode, "bias": 0.0, "png": png})
    for filt in FILTERS:
        for bias in BIASES:
            png = os.path.join(a.out, f"{tag}-texfilter-{filt}-bias{bias:+.1f}.png")
            print(f"  {name}: texfilter {filt} bias {bias:+.1f}", file=sys.stderr)
            texels = texfilter_image(a, scene, texture, filt, bias, png)
            images.append({"renderer": "texfilter", "filter": filt, "bias": bias, "png": png,
                           "texels_per_pixel": texels})
    print(f"  {name}: reference at {a.spp} spp and scores", file=sys.stderr)
    scored = run_json([a.texfilter, "score", "--json", "--spp", str(a.spp)] + scene_flags(scene, texture)
                      + [i["png"] for i in images])
    for image, s in zip(images, scored):
        image.update(psnr_covered=s["psnr_covered"], flip=s["flip"])
    return {"case": name, "scene": scene, "texture": texture_name or "checker", "images": images}


def best_mesa(case):
    """Mesa's best anisotropic image of the case (either driver, any of 2x..16x)."""
    aniso = [i for i in case["images"] if i["renderer"].startswith("mesa") and i["filter"].startswith("aniso")]
    return max(aniso, key=lambda i: i["psnr_covered"])


def pick(case, filt, bias=0.0):
    return next(i for i in case["images"]
                if i["renderer"] == "texfilter" and i["filter"] == filt and i["bias"] == bias)


def case_table(case):
    rows = [["image", "LOD bias", "PSNR covered (dB)", "FLIP", "texels/px"]]
    for i in case["images"]:
        label = f"{i['renderer']} {i['filter']}"
        texels = f"{i['texels_per_pixel']:.1f}" if "texels_per_pixel" in i else "-"
        rows.append([label, f"{i['bias']:+.1f}", f"{i['psnr_covered']:.2f}", f"{i['flip']:.4f}", texels])
    widths = [max(len(r[c]) for r in rows) for c in range(len(rows[0]))]
    line = lambda r: "| " + " | ".join(x.ljust(w) for x, w in zip(r, widths)) + " |"
    sep = "|" + "|".join("-" * (w + 2) for w in widths) + "|"
    return "\n".join([line(rows[0]), sep] + [line(r) for r in rows[1:]])


def checks(cases):
    out = []

    def check(text, ok):
        out.append(f"- {'met' if ok else 'NOT met'}: {text}")

    for c in cases:
        mesa = best_mesa(c)
        m = mesa["psnr_covered"]
        ewa = pick(c, "ewa")["psnr_covered"]
        need = 3.0 if c["case"] == "grazing-plane, checker" else 0.0
        check(f"{c['case']}: ewa {ewa:.2f} dB >= Mesa's best ({mesa['renderer']} {mesa['filter']}, "
              f"{m:.2f}) + {need:g}", ewa >= m + need)
        for family in (["ewa"], ["ewa", "ewa32"]):
            curve = [i for i in c["images"] if i["renderer"] == "texfilter" and i["filter"] in family]
            top = max(curve, key=lambda i: i["psnr_covered"])
            check(f"{c['case']}: best of {' and '.join(family)} on the curve {top['psnr_covered']:.2f} dB "
                  f"({top['filter']}, bias {top['bias']:+.1f}) >= Mesa's best + 6", top["psnr_covered"] >= m + 6.0)
        f, t, an, e = pick(c, "feline16"), pick(c, "trilinear"), pick(c, "aniso16"), pick(c, "ewa")
        check(f"{c['case']}: feline16 {f['psnr_covered']:.2f} dB > trilinear {t['psnr_covered']:.2f} and "
              f"aniso16 {an['psnr_covered']:.2f}, at {f['texels_per_pixel']:.1f} texels/px < ewa's "
              f"{e['texels_per_pixel']:.1f}",
              f["psnr_covered"] > max(t["psnr_covered"], an["psnr_covered"])
              and f["texels_per_pixel"] < e["texels_per_pixel"])
    return "\n".join(out)


def main():
    p = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--texfilter", required=True, help="the texfilter binary")
    p.add_argument("--glbench", required=True, help="the glbench binary")
    p.add_argument("--photos", required=True, help="directory holding astronaut.png and brick.png")
    p.add_argument("--spp", type=int, default=512, help="samples per pixel of the reference (default 512)")
    p.add_argument("--out", default="out/quality", help="directory for images, quality.md and quality.json")
    p.add_argument("--demo-out", default="out/demo-mesa",
                   help="directory for Mesa's images of the demo's scene (for demo --mesa-images)")
    a = p.parse_args()
    if a.spp < 1:
        fail("--spp must be >= 1")
    os.makedirs(a.out, exist_ok=True)
    started = datetime.datetime.now(datetime.timezone.utc).strftime("%Y-%m-%d %H:%M UTC")
    cases = [measure_case(a, *c) for c in CASES]
    os.makedirs(a.demo_out, exist_ok=True)
    for driver in DRIVERS:
        for mode in DEMO_MODES:
            print(f"  demo scene (sRGB): Mesa {driver} {mode}", file=sys.stderr)
            mesa_image(a, "grazing-plane", None, driver, mode,
                       os.path.join(a.demo_out, f"mesa-{driver}-{mode}.png"), srgb=True)
    header = (f"256x256, --color linear, every image scored by `texfilter score` against one reference per "
              f"case ({a.spp} spp, Gaussian pixel filter); PSNR over fully covered pixels; texels/px: "
              f"texfilter's texels fetched per image pixel (the sky included), as `render` prints it\n"
              f"date: {started}; machine: {machine()}; texfilter commit {git_commit()}\n"
              f"photographs: astronaut.png and brick.png from the scikit-image wheel (skimage/data)")
    parts = [header] + [f"## {c['case']}\n\n{case_table(c)}" for c in cases]
    parts.append(f"## Checks (issue 11)\n\n{checks(cases)}")
    text = "\n\n".join(parts) + "\n"
    print(text)
    write_atomic(os.path.join(a.out, "quality.md"), text)
    write_atomic(os.path.join(a.out, "quality.json"), json.dumps({"date": started, "cases": cases}, indent=1))


if __name__ == "__main__":
    main()
