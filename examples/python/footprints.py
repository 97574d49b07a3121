"""Samples a texture over a grid of footprints -- sizes from a fraction of a texel to 64
texels, anisotropy from 1 to 16 -- with three filters, and shows what each returns: the
colour, the level of detail it chose and the texels it read. With matplotlib installed it
plots the three as image grids (footprints.png); without, it prints them.

    python examples/python/footprints.py [--texture FILE] [--out footprints.png]
"""

import argparse

import numpy as np

import texfilter as tf


def grid(sizes, ratios, side):
    """Footprints at one point: rows are minor-axis sizes (texels), columns anisotropy."""
    minor, ratio = np.meshgrid(sizes, ratios, indexing="ij")
    n = minor.size
    uv = np.tile([0.3, 0.3], (n, 1))
    duv_dx = np.stack([(minor * ratio).ravel() / side, np.zeros(n)], axis=1)
    duv_dy = np.stack([np.zeros(n), minor.ravel() / side], axis=1)
    return uv, duv_dx, duv_dy


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--texture", help="an image file (default: the checker)")
    ap.add_argument("--out", default="footprints.png")
    a = ap.parse_args()
    tex = tf.Texture.from_file(a.texture) if a.texture else tf.Texture.checker()
    sizes = 2.0 ** np.arange(-2, 7)           # 0.25 ... 64 texels
    ratios = np.array([1, 2, 4, 8, 16])
    uv, dx, dy = grid(sizes, ratios, tex.width)
    filters = ["trilinear", "aniso16", "ewa"]
    results = {}
    for f in filters:
        color, texels, lod = tex.sample(tf.Sampler(f), uv, dx, dy, texels=True, lod=True)
        shape = (len(sizes), len(ratios))
        results[f] = (color[:, :3].mean(axis=1).reshape(shape), lod.reshape(shape), texels.reshape(shape))
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        for f, (grey, lod, texels) in results.items():
            print(f"{f}: level of detail (rows: minor axis {sizes.tolist()} texels; columns: anisotropy {ratios.tolist()})")
            print(np.array2string(lod, precision=2))
            print(f"{f}: texels read")
            print(texels)
        return
    fig, axes = plt.subplots(3, len(filters), figsize=(4 * len(filters), 10))
    for j, f in enumerate(filters):
        for i, (name, values) in enumerate(zip(["grey level", "level of detail", "texels read"], results[f])):
            ax = axes[i, j]
            im = ax.imshow(values, origin="lower", aspect="auto")
            ax.set_title(f"{f}: {name}")
            ax.set_xticks(range(len(ratios)), ratios)
            ax.set_yticks(range(len(sizes)), [f"{s:g}" for s in sizes])
            ax.set_xlabel("anisotropy")
            ax.set_ylabel("minor axis (texels)")
            fig.colorbar(im, ax=ax)
    fig.tight_layout()
    fig.savefig(a.out)
    print(f"wrote {a.out}")


if __name__ == "__main__":
    main()
