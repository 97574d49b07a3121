import json
import os
import subprocess
import sys

import numpy as np
import pandas as pd
import pytest

import texfilter as tf
from conftest import write_png

# The sweep: 4 textures x 6 filters x 2 scenes (small images, so it stays quick).
SIZE = (40, 32)
SPP = 8
FILTERS = ["nearest", "bilinear-mip-nearest", "trilinear", "aniso4", "ewa", "feline8"]
SCENES = ["grazing-plane", "tunnel"]


@pytest.fixture(scope="module")
def textures(tmp_path_factory):
    d = tmp_path_factory.mktemp("tex")
    rng = np.random.default_rng(11)
    paths = []
    for i, shape in enumerate([(32, 32, 4), (64, 16, 4), (48, 48, 4)]):
        path = d / f"noise{i}.png"
        write_png(path, rng.integers(0, 256, shape, dtype=np.uint8))
        paths.append(str(path))
    return ["checker", *paths]


@pytest.fixture(scope="module")
def local_table(textures):
    return tf.sweep(textures=textures, filters=FILTERS, scenes=SCENES, sizes=[SIZE], spp=SPP)


def metric_columns(df):
    """Everything but the timing (which differs run to run)."""
    return df.drop(columns=["render_ms"]).reset_index(drop=True)


def test_local_sweep_has_one_row_per_combination(local_table, textures):
    df = local_table
    assert isinstance(df, pd.DataFrame)
    assert list(df.columns) == tf.sweeps.COLUMNS
    assert len(df) == len(textures) * len(SCENES) * len(FILTERS)
    assert df["error"].isna().all()
    assert set(df["filter"]) == set(FILTERS) and set(df["scene"]) == set(SCENES)
    assert (df["width"] == SIZE[0]).all() and (df["spp"] == SPP).all()
    assert (df["texels_per_pixel"] > 0).all()


def test_sweep_rows_are_what_render_and_score_give(local_table, textures):
    row = local_table[(local_table["texture"] == textures[1]) & (local_table["scene"] == "tunnel")]
    row = row[row["filter"] == "aniso4"].iloc[0]
    assert len(local_table) == 4 * 6 * 2
    ref = tf.reference("tunnel", size=SIZE, spp=SPP, texture=textures[1])
    img = tf.render("tunnel", "aniso4", size=SIZE, texture=textures[1])
    expect = tf.score(img, ref)
    for key, value in expect.items():
        assert row[key] == value, key


def test_ray_sweep_gives_the_same_table_and_survives_a_killed_worker(local_table, textures, tmp_path):
    pytest.importorskip("ray")  # the suite installs Ray; outside it this test needs it too
    marker = tmp_path / "killed-once"
    df = tf.sweep(
        textures=textures,
        filters=FILTERS,
        scenes=SCENES,
        sizes=[SIZE],
        spp=SPP,
        backend="ray",
        _kill_worker_once=str(marker),
    )
    assert marker.exists(), "no worker was killed: the test proves nothing"
    assert df["error"].isna().all(), df["error"].dropna().tolist()
    pd.testing.assert_frame_equal(metric_columns(df), metric_columns(local_table))


def test_sweep_writes_csv_and_parquet(tmp_path, textures):
    kwargs = dict(textures=textures[:1], filters=["trilinear", "ewa"], sizes=[(24, 16)], spp=4)
    csv = tmp_path / "t.csv"
    parquet = tmp_path / "t.parquet"
    df = tf.sweep(out=str(csv), **kwargs)
    tf.sweep(out=str(parquet), **kwargs)
    back = pd.read_csv(csv)
    assert list(back["filter"]) == ["trilinear", "ewa"]
    assert np.allclose(back["psnr_covered"], df["psnr_covered"])
    pq = pd.read_parquet(parquet)
    assert list(pq.columns) == list(df.columns)
    assert np.array_equal(pq["ssim"], df["ssim"])


def test_a_camera_path_measures_what_compare_measures(cli, tmp_path):
    """Along a path, a row's shimmer and mean PSNR are what `texfilter compare
    --camera-path` reports for the same frames, and a still row sits beside it."""
    size, frames, filters = (48, 40), 3, ["nearest", "trilinear"]
    df = tf.sweep(filters=filters, sizes=[size], spp=16, camera_paths=[None, "dolly"], frames=frames)
    assert len(df) == 4 and df["error"].isna().all()
    still = df[df["camera_path"].isna()]
    assert (still["frames"] == 1).all() and still["temporal_error"].isna().all()
    moving = df[df["camera_path"] == "dolly"].set_index("filter")
    assert (moving["frames"] == frames).all()
    out = tmp_path / "report"
    cli(
        "compare", "--size", "%dx%d" % size, "--spp", "16", "--filters", ",".join(filters),
        "--camera-path", "dolly", "--frames", str(frames), "--lod-bias-curve", "none", "--out", out,
    )
    shimmer = json.loads((out / "metrics.json").read_text())["shimmer"]
    assert shimmer["camera_path"] == "dolly" and shimmer["frames"] == frames
    for entry in shimmer["filters"]:
        row = moving.loc[entry["filter"]]
        assert row["temporal_error"] == pytest.approx(entry["temporal_error"], rel=1e-12)
        assert row["psnr_covered"] == pytest.approx(entry["mean_psnr"], rel=1e-12)
    # Point sampling crawls as the camera moves; trilinear much less (the lecture's point).
    assert moving.loc["nearest", "temporal_error"] > 2 * moving.loc["trilinear", "temporal_error"]


def test_camera_path_cameras_move_as_documented():
    cams = tf.camera_path("grazing-plane", "dolly", 5)
    assert len(cams) == 5
    (eye0, target0), (eye4, target4) = cams[0], cams[-1]
    forward = np.subtract(target0, eye0)
    # Frame 0 is the scene's camera; the last has moved a quarter of the eye-target distance
    # along the view direction, eye and target alike.
    assert np.allclose(np.subtract(eye4, eye0), 0.25 * forward, atol=1e-5)
    assert np.allclose(np.subtract(target4, target0), 0.25 * forward, atol=1e-5)
    with pytest.raises(ValueError, match="unknown camera path 'zoom'"):
        tf.camera_path("grazing-plane", "zoom", 4)
    with pytest.raises(ValueError, match="no perspective camera"):
        tf.camera_path("homework", "dolly", 4)


def test_temporal_error_is_the_documented_mean():
    grey = lambda v: np.full((1, 2, 4), v, dtype=np.uint8)  # noqa: E731
    ref, masks = [grey(100), grey(110)], [np.ones((1, 2), bool)] * 2
    assert tf.temporal_error([grey(50), grey(60)], ref, masks) == 0.0
    assert tf.temporal_error([grey(50), grey(50)], ref, masks) == 10.0
    with pytest.raises(ValueError, match="at least 2"):
        tf.temporal_error([grey(50)], ref[:1], masks[:1])


def test_a_failing_group_is_reported_not_lost(tmp_path):
    missing = str(tmp_path / "gone.png")
    df = tf.sweep(textures=["checker", missing], filters=["trilinear"], sizes=[(16, 16)], spp=2)
    assert len(df) == 2
    bad = df[df["texture"] == missing].iloc[0]
    assert "FileNotFoundError" in bad["error"] and "gone.png" in bad["error"]
    assert df[df["texture"] == "checker"]["error"].isna().all()


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(filters=["trilinear", "bicubic"]), "unknown filter 'bicubic'"),
        (dict(sizes=[(0, 4)]), "at least 1"),
        (dict(sizes=["big"]), "not a \\(width, height\\) pair"),
        (dict(backend="dask"), "unknown backend 'dask'"),
        (dict(camera_paths=["spiral"]), "unknown camera path 'spiral'"),
        (dict(camera_paths=["dolly"], frames=1), "2 to 1024"),
        (dict(frames=2.5), "2 to 1024"),
        (dict(out="table.xlsx"), ".csv or .parquet"),
        (dict(filters=[]), "at least one"),
    ],
)
def test_bad_sweeps_fail_before_any_work(kwargs, message):
    with pytest.raises(ValueError, match=message):
        tf.sweep(**kwargs)


def test_sweep_command_line(tmp_path, textures):
    spec = tmp_path / "sweep.toml"
    spec.write_text(
        'textures = ["checker"]\nfilters = ["nearest", "trilinear"]\nscenes = ["grazing-plane"]\n'
        "sizes = [[24, 16]]\nspp = 4\n"
    )
    out = tmp_path / "out.csv"
    p = subprocess.run([sys.executable, "-m", "texfilter", str(spec), "--out", str(out)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    assert list(pd.read_csv(out)["filter"]) == ["nearest", "trilinear"]
    assert "trilinear" in p.stdout
    bad = tmp_path / "bad.toml"
    bad.write_text('filters = ["trilinear"]\ncolour = "srgb"\n')
    p = subprocess.run([sys.executable, "-m", "texfilter", str(bad)], capture_output=True, text=True)
    assert p.returncode == 2 and "unknown keys colour" in p.stderr
    p = subprocess.run([sys.executable, "-m", "texfilter", str(tmp_path / "none.toml")], capture_output=True, text=True)
    assert p.returncode == 2 and "none.toml" in p.stderr



def test_texfilter_sweep_runs_the_same_sweep(cli, tmp_path):
    """`texfilter sweep FILE` (the Rust command line) runs this package's sweep: the same
    table as `python -m texfilter FILE`."""
    spec = tmp_path / "sweep.toml"
    spec.write_text(
        'filters = ["nearest", "ewa"]\nscenes = ["grazing-plane", "tunnel"]\n'
        'sizes = [[24, 16]]\ncamera_paths = ["none", "orbit"]\nframes = 2\nspp = 4\n'
    )
    a, b = tmp_path / "a.csv", tmp_path / "b.csv"
    cli("sweep", spec, "--out", a, "--python", sys.executable)
    p = subprocess.run([sys.executable, "-m", "texfilter", str(spec), "--out", str(b)], capture_output=True, text=True)
    assert p.returncode == 0, p.stderr
    ta, tb = pd.read_csv(a), pd.read_csv(b)
    assert len(ta) == 8 and set(ta["camera_path"].dropna()) == {"orbit"}
    pd.testing.assert_frame_equal(ta.drop(columns=["render_ms"]), tb.drop(columns=["render_ms"]))
    bad = tmp_path / "bad.toml"
    bad.write_text('filters = ["bicubic"]\n')
    p = cli("sweep", bad, "--python", sys.executable, check=False)
    assert p.returncode == 2 and "unknown filter 'bicubic'" in p.stderr
