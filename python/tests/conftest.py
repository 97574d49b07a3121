"""Shared fixtures: the CLI binary the renders are held against, PNG reading, footprints."""

import os
import pathlib
import subprocess

import numpy as np
import pytest

ROOT = pathlib.Path(__file__).resolve().parents[2]


@pytest.fixture(scope="session")
def cli():
    """Runs the `texfilter` command line (built by scripts/tests.d/20-python.sh, or named by
    TEXFILTER_CLI) and returns its CompletedProcess; fails the test on a non-zero exit."""
    exe = os.environ.get("TEXFILTER_CLI") or str(ROOT / "target" / "release" / "texfilter")
    if not os.path.exists(exe):
        pytest.fail(f"the texfilter CLI is not built at {exe} (run scripts/tests.d/20-python.sh)")

    def run(*args, check=True):
        p = subprocess.run([exe, *map(str, args)], capture_output=True, text=True)
        if check and p.returncode != 0:
            pytest.fail(f"texfilter {' '.join(map(str, args))} exited {p.returncode}: {p.stderr}")
        return p

    return run


def read_png(path):
    """An 8-bit PNG as an (H, W, 4) uint8 array, decoded by Pillow (not by texfilter)."""
    from PIL import Image

    with Image.open(path) as im:
        return np.asarray(im.convert("RGBA")).copy()


def write_png(path, rgba):
    from PIL import Image

    Image.fromarray(np.asarray(rgba, dtype=np.uint8), "RGBA").save(path)


def random_footprints(n, seed=7, side=512):
    """A mix like the benchmark's: magnified, isotropic and anisotropic footprints at any
    angle, uv over several repeats; float64 (the binding converts)."""
    rng = np.random.default_rng(seed)
    uv = rng.uniform(-2, 2, size=(n, 2))
    angle = rng.uniform(0, 2 * np.pi, size=n)
    minor = 2.0 ** rng.uniform(-3, 5, size=n) / side
    ratio = rng.choice([1.0, 1.0, 2.0, 4.0, 8.0, 16.0, 40.0], size=n)
    d = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    dx = d * (minor * ratio)[:, None]
    dy = np.stack([-d[:, 1], d[:, 0]], axis=1) * minor[:, None]
    return uv, dx, dy
