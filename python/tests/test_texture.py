import numpy as np
import pytest

import texfilter as tf
from conftest import read_png, write_png


def srgb_to_linear(c):
    c = np.asarray(c, dtype=np.float64)
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def test_checker_has_the_documented_pyramid():
    t = tf.Texture.checker()
    assert (t.width, t.height, t.level_count) == (512, 512, 10)
    assert t.format == "rgba8unorm-srgb" and t.color_space == "srgb"
    levels = t.levels
    assert [lv.shape for lv in levels] == [(512 >> i, 512 >> i, 4) for i in range(10)]
    assert all(lv.dtype == np.float32 for lv in levels)
    assert levels[0][0, 0].tolist() == [1, 1, 1, 1] and levels[0][0, 8].tolist() == [0, 0, 0, 1]
    # 8x8 squares: level 3's texels each average one square exactly.
    assert set(np.unique(levels[3][..., 0])) == {0.0, 1.0}
    # Level 4 averages four squares, two of each: grey in linear light, about 0.5.
    assert np.allclose(levels[4][..., :3], 0.5, atol=0.003)


def test_from_numpy_uint8_decodes_srgb_and_keeps_8_bits():
    rng = np.random.default_rng(1)
    a = rng.integers(0, 256, size=(6, 10, 4), dtype=np.uint8)
    t = tf.Texture.from_numpy(a)
    assert t.format == "rgba8unorm-srgb" and (t.width, t.height) == (10, 6)
    l0 = t.level(0)
    assert np.allclose(l0[..., :3], srgb_to_linear(a[..., :3] / 255.0), atol=2e-6)
    assert np.allclose(l0[..., 3], a[..., 3] / 255.0, atol=1e-7)  # alpha is linear
    lin = tf.Texture.from_numpy(a, color_space="linear")
    assert lin.format == "rgba8unorm" and np.allclose(lin.level(0), a / 255.0, atol=1e-7)


def test_from_numpy_grey_and_rgb_get_opaque_alpha():
    g = np.array([[0, 255], [255, 0]], dtype=np.uint8)
    t = tf.Texture.from_numpy(g, color_space="linear")
    assert t.level(0)[..., 0].tolist() == [[0, 1], [1, 0]]
    assert (t.level(0)[..., 3] == 1).all()
    rgb = np.zeros((3, 3, 3), dtype=np.uint8)
    assert (tf.Texture.from_numpy(rgb).level(0)[..., 3] == 1).all()
    one = np.full((2, 2, 1), 255, dtype=np.uint8)
    assert (tf.Texture.from_numpy(one).level(0) == 1).all()


def test_from_numpy_float_is_exact_and_the_box_pyramid_averages():
    rng = np.random.default_rng(2)
    a = rng.random((8, 4, 4), dtype=np.float32)
    t = tf.Texture.from_numpy(a)
    assert t.format == "rgba32float" and t.color_space == "linear"
    assert np.array_equal(t.level(0), a)
    assert [lv.shape[:2] for lv in t.levels] == [(8, 4), (4, 2), (2, 1), (1, 1)]
    box = a.reshape(4, 2, 2, 2, 4).mean(axis=(1, 3))
    assert np.allclose(t.level(1), box, atol=1e-6)
    # A non-contiguous view reads in logical order.
    view = np.ascontiguousarray(a[:, ::-1])
    assert np.array_equal(tf.Texture.from_numpy(a[:, ::-1]).level(0), view)


def test_from_numpy_uint16_scales_and_decodes():
    a = np.array([[[0, 65535, 32768, 65535]]], dtype=np.uint16)
    lin = tf.Texture.from_numpy(a, color_space="linear").level(0)[0, 0]
    assert np.allclose(lin, [0, 1, 32768 / 65535, 1], atol=1e-7)
    srgb = tf.Texture.from_numpy(a).level(0)[0, 0]
    assert np.allclose(srgb[:3], srgb_to_linear([0, 1, 32768 / 65535]), atol=2e-6)


@pytest.mark.parametrize(
    "array, message",
    [
        (np.zeros((4, 4, 2), np.uint8), r"shape \(H, W\).*got \(4, 4, 2\)"),
        (np.zeros((4,), np.uint8), r"got \(4,\)"),
        (np.zeros((0, 4, 4), np.float32), "each side must be 1 to"),
        (np.zeros((2, 2, 4), np.int64), "dtype int64 is not supported"),
        (np.full((2, 2, 4), np.nan, np.float32), "must be finite"),
    ],
)
def test_from_numpy_rejects_bad_arrays(array, message):
    with pytest.raises(ValueError, match=message):
        tf.Texture.from_numpy(array)


def test_from_numpy_rejects_unknown_colour_space():
    with pytest.raises(ValueError, match="unknown colour space 'cmyk'"):
        tf.Texture.from_numpy(np.zeros((2, 2), np.uint8), color_space="cmyk")


def test_from_file_reads_png(tmp_path):
    rng = np.random.default_rng(3)
    a = rng.integers(0, 256, size=(5, 7, 4), dtype=np.uint8)
    path = tmp_path / "t.png"
    write_png(path, a)
    t = tf.Texture.from_file(path, color_space="linear")
    assert (t.width, t.height) == (7, 5)
    assert np.allclose(t.level(0), a / 255.0, atol=1e-7)
    s = tf.Texture.from_file(str(path))
    assert s.color_space == "srgb"


def test_from_file_errors_name_the_file(tmp_path):
    missing = tmp_path / "missing.png"
    with pytest.raises(FileNotFoundError, match="missing.png"):
        tf.Texture.from_file(missing)
    junk = tmp_path / "junk.png"
    junk.write_bytes(b"not a png at all")
    with pytest.raises(ValueError, match="junk.png"):
        tf.Texture.from_file(junk)
    with pytest.raises(ValueError, match="lanczos"):
        tf.Texture.from_file(junk, mip_filter="gauss")


def test_level_index_is_checked():
    t = tf.Texture.checker(size=16, square=4)
    assert t.level(4).shape == (1, 1, 4)
    for bad in (5, -1):
        with pytest.raises(ValueError, match="out of range"):
            t.level(bad)


def test_repr_png_is_level_0(tmp_path):
    t = tf.Texture.checker(size=32, square=4)
    png = t._repr_png_()
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    path = tmp_path / "t.png"
    path.write_bytes(png)
    px = read_png(path)
    assert px.shape == (32, 32, 4)
    assert px[0, 0].tolist() == [255, 255, 255, 255] and px[0, 4].tolist() == [0, 0, 0, 255]


def test_repr_names_size_levels_and_format():
    assert repr(tf.Texture.checker(size=64)) == "Texture(64x64, 7 levels, rgba8unorm-srgb)"
    assert tf.render(size=(8, 8)).color_space == "srgb"
    assert tf.render(size=(8, 8), color="linear").color_space == "linear"
