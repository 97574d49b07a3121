import json

import numpy as np
import pytest

import texfilter as tf
from conftest import read_png, write_png

SIZE = (72, 48)


@pytest.mark.parametrize(
    "scene, filter, extra_py, extra_cli",
    [
        ("grazing-plane", "trilinear", {}, []),
        ("grazing-plane", "aniso16", {}, []),
        ("grazing-plane", "ewa", {}, []),
        ("tunnel", "nearest-mip-linear", dict(lod_bias=-0.5), ["--lod-bias", "-0.5"]),
        ("rotated-plane", "feline8", dict(spp=4, pixel_filter="gaussian"), ["--spp", "4", "--pixel-filter", "gaussian"]),
        ("grazing-plane", "trilinear", dict(view="mip-level"), ["--view", "mip-level"]),
        ("grazing-plane", "bilinear", dict(eye=(0, 1, 3), fov=50), ["--eye", "0,1,3", "--fov", "50"]),
        ("grazing-plane", "trilinear", dict(color="linear", derivatives="analytic"), ["--color", "linear", "--derivatives", "analytic"]),
    ],
)
def test_render_matches_the_cli_bit_for_bit(cli, tmp_path, scene, filter, extra_py, extra_cli):
    png = tmp_path / "cli.png"
    cli("render", "--scene", scene, "--filter", filter, "--size", "%dx%d" % SIZE, "-o", png, *extra_cli)
    img = tf.render(scene, filter, size=SIZE, **extra_py)
    assert np.array_equal(img.rgba8(), read_png(png))


@pytest.mark.parametrize("k", [0, 2, 1.5])
def test_mip_level_matches_the_cli_bit_for_bit(cli, tmp_path, k):
    # The lecture's "everything at level k": Sampler.at_mip_level is render --mip-level.
    png = tmp_path / "cli.png"
    cli("render", "--mip-level", str(k), "--size", "%dx%d" % SIZE, "-o", png)
    img = tf.render("grazing-plane", tf.Sampler.at_mip_level(k), size=SIZE)
    assert np.array_equal(img.rgba8(), read_png(png))


def test_mip_level_zero_is_bilinear_and_bad_levels_raise():
    at0 = tf.render(filter=tf.Sampler.at_mip_level(0), size=SIZE)
    bilinear = tf.render(filter="bilinear", size=SIZE)
    assert np.array_equal(at0.rgba8(), bilinear.rgba8())
    for k in (-1.0, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="mip level"):
            tf.Sampler.at_mip_level(k)


@pytest.mark.parametrize("formula", ["min", "mean"])
def test_min_and_mean_lod_formulas_match_the_cli(cli, tmp_path, formula):
    png = tmp_path / "cli.png"
    cli("render", "--lod-formula", formula, "--size", "128x128", "-o", png)
    img = tf.render("grazing-plane", "trilinear", size=(128, 128), lod_formula=formula)
    assert np.array_equal(img.rgba8(), read_png(png))
    assert tf.Sampler("trilinear", lod_formula=formula).lod_formula == formula


def test_render_with_a_texture_matches_the_cli(cli, tmp_path):
    rng = np.random.default_rng(4)
    tex_png = tmp_path / "tex.png"
    write_png(tex_png, rng.integers(0, 256, (64, 96, 4), dtype=np.uint8))
    out = tmp_path / "cli.png"
    cli("render", "--texture", tex_png, "--filter", "aniso4", "--size", "64x40", "-o", out)
    by_path = tf.render(filter="aniso4", size=(64, 40), texture=str(tex_png))
    by_texture = tf.render(filter="aniso4", size=(64, 40), texture=tf.Texture.from_file(tex_png))
    assert np.array_equal(by_path.rgba8(), read_png(out))
    assert np.array_equal(by_texture.rgba8(), by_path.rgba8())


def test_render_arrays_have_the_documented_shapes_and_types():
    img = tf.render(size=SIZE, filter=tf.Sampler("aniso8"))
    w, h = SIZE
    assert (img.width, img.height) == SIZE
    assert img.color.shape == (h, w, 4) and img.color.dtype == np.float32
    assert img.rgba8().shape == (h, w, 4) and img.rgba8().dtype == np.uint8
    assert img.texels.shape == (h, w) and img.texels.dtype == np.uint32
    assert img.coverage.shape == (h, w) and img.fully_covered.dtype == np.bool_
    assert np.array_equal(np.asarray(img), img.color)
    # Some pixels show the plane (texels fetched), the sky above it fetches none.
    assert img.texels.max() > 0 and img.texels[0].max() == 0
    assert img.mean_texels > 4  # aniso8 on a grazing plane takes several probes
    # sRGB encoding of the linear colour, computed here independently.
    c = img.color[..., :3].astype(np.float64)
    enc = np.where(c <= 0.0031308, c * 12.92, 1.055 * np.power(c, 1 / 2.4) - 0.055)
    assert np.abs(np.round(enc * 255) - img.rgba8()[..., :3]).max() <= 1
    assert np.array_equal(img.rgba8("linear")[..., :3], np.round(c * 255).astype(np.uint8))


def test_image_saves_and_shows_the_same_png(tmp_path):
    img = tf.render(size=(40, 30))
    path = tmp_path / "img.png"
    img.save_png(path)
    assert np.array_equal(read_png(path), img.rgba8())
    shown = tmp_path / "shown.png"
    shown.write_bytes(img._repr_png_())
    assert np.array_equal(read_png(shown), img.rgba8())


def test_score_matches_the_cli(cli, tmp_path):
    png = tmp_path / "tri.png"
    cli("render", "--filter", "trilinear", "--size", "64x48", "-o", png)
    p = cli("score", "--json", "--spp", "16", "--size", "64x48", png)
    expect = json.loads(p.stdout)[0]
    ref = tf.reference(size=(64, 48), spp=16)
    got = tf.score(tf.render(filter="trilinear", size=(64, 48)), ref)
    for key, value in got.items():
        assert value == pytest.approx(expect[key], rel=1e-12), key
    # The same from plain arrays and an explicit mask.
    again = tf.score(read_png(png), ref.rgba8(), ref.fully_covered)
    assert again == got
    assert ref.samples_per_pixel == 16


def test_score_of_an_image_against_itself_is_perfect():
    ref = tf.reference(size=(32, 32), spp=4)
    s = tf.score(ref, ref)
    assert s["psnr_covered"] is None  # infinite PSNR, as `score --json` writes it (null)
    assert s["mae"] == 0 and s["ssim"] == pytest.approx(1.0)


def test_score_rejects_mismatched_inputs():
    ref = tf.reference(size=(32, 32), spp=4)
    with pytest.raises(ValueError, match="image is 16x16 but reference 32x32"):
        tf.score(np.zeros((16, 16, 4), np.uint8), ref)
    with pytest.raises(ValueError, match=r"mask must have shape \(32, 32\), got \(3, 3\)"):
        tf.score(ref, ref, np.ones((3, 3), bool))
    with pytest.raises(ValueError, match=r"image must have shape \(H, W, 4\)"):
        tf.score(np.zeros((32, 32, 3), np.uint8), ref)
    with pytest.raises(ValueError, match="image must be an Image or an"):
        tf.score(np.zeros((32, 32, 4), np.float32), ref)


def test_compare_matches_the_cli_metrics(cli, tmp_path):
    out = tmp_path / "cli"
    args = ["--filters", "nearest,trilinear,ewa", "--size", "48x32", "--spp", "16", "--lod-bias-curve", "none"]
    cli("compare", *args, "--out", out)
    expect = json.loads((out / "metrics.json").read_text())
    py_out = tmp_path / "py"
    got = tf.compare(filters="nearest,trilinear,ewa", size=(48, 32), spp=16, lod_bias_curve=[], out=py_out)
    assert [f["filter"] for f in got["filters"]] == ["nearest", "trilinear", "ewa"]
    for g, e in zip(got["filters"], expect["filters"]):
        for key in ("psnr_covered", "ssim", "mae", "flip", "texels_per_pixel"):
            assert g[key] == e[key], (g["filter"], key)
    assert got["reference"]["noise_floor_psnr"] == expect["reference"]["noise_floor_psnr"]
    assert (py_out / "index.html").exists() and (py_out / "trilinear.png").exists()
    df = tf.to_dataframe(got)
    assert list(df["filter"]) == ["nearest", "trilinear", "ewa"]
    assert df["psnr_covered"].iloc[2] > df["psnr_covered"].iloc[0]  # EWA beats point sampling


@pytest.mark.parametrize(
    "call, error, message",
    [
        (lambda: tf.render("no-such-scene"), ValueError, "no-such-scene"),
        (lambda: tf.render(filter="bicubic"), ValueError, "unknown filter 'bicubic'"),
        (lambda: tf.render(size=(0, 10)), ValueError, "size"),
        (lambda: tf.render(view="depth"), ValueError, "unknown view 'depth'"),
        (lambda: tf.render(pixel_filter="sinc"), ValueError, "sinc"),
        (lambda: tf.render(texture="/no/such/texture.png"), FileNotFoundError, "texture.png"),
        (lambda: tf.render("homework", eye=(0, 0, 1)), ValueError, "no camera to override"),
        (lambda: tf.render(filter=tf.Sampler(), lod_bias=1), ValueError, "belong in the Sampler"),
        (lambda: tf.reference(spp=0, size=(8, 8)), ValueError, "samples per pixel 0 out of range"),
        (lambda: tf.compare(filters=["ewa", "cubic"]), ValueError, "unknown filter 'cubic'"),
    ],
)
def test_bad_arguments_raise_clear_errors(call, error, message):
    with pytest.raises(error, match=message):
        call()


def test_scene_names_are_the_cli_builtins():
    assert {"grazing-plane", "rotated-plane", "tunnel", "homework"} <= set(tf.scene_names())


def test_mip_level_per_pixel():
    img = tf.render("grazing-plane", "trilinear", size=(64, 48))
    lod = img.mip_level
    assert lod.shape == (48, 64) and lod.dtype == np.float32
    assert np.array_equal(np.isnan(lod), img.coverage == 0)  # sky: no lookup, no level
    assert np.nanmin(lod) >= 0
    # The plane recedes towards the horizon: coarser levels higher up the image.
    rows = [np.nanmean(lod[y]) for y in range(48) if not np.isnan(lod[y]).all()]
    assert rows[0] > rows[-1] + 1
    # A bias shifts every level by itself, down to the clamp at 0 (where the unbiased one
    # is not already held at the pyramid's last level, 9 for the 512x512 checker).
    assert np.nanmax(lod) == 9
    biased = tf.render("grazing-plane", "trilinear", size=(64, 48), lod_bias=-1).mip_level
    covered = ~np.isnan(lod)
    free = covered & (lod < 9)
    assert free.sum() > 100
    assert np.allclose(biased[free], np.maximum(lod[free] - 1, 0), atol=1e-5)
    # It is the number the mip-level view draws: pixels of one rounded level share a colour.
    view = tf.render("grazing-plane", "trilinear", size=(64, 48), view="mip-level").color
    level = np.ceil(lod - 0.5)  # nearest level, halves down (as the view rounds)
    for k in np.unique(level[covered]):
        colours = view[level == k].reshape(-1, 4)
        assert (colours == colours[0]).all()
    assert tf.reference(size=(16, 16), spp=1).mip_level is None
