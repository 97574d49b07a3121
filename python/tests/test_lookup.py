import threading

import numpy as np
import pytest

import texfilter as tf
from conftest import random_footprints


def bits(a):
    """The array's raw bits, so equality is bit for bit (and -0.0 != 0.0)."""
    return np.ascontiguousarray(a).view(np.uint32)


TEXTURES = {
    "checker-srgb": lambda: tf.Texture.checker(),
    "random-float": lambda: tf.Texture.from_numpy(
        np.random.default_rng(5).random((96, 160, 4), dtype=np.float32)
    ),
    "random-linear8": lambda: tf.Texture.from_numpy(
        np.random.default_rng(6).integers(0, 256, (64, 64, 3), dtype=np.uint8), color_space="linear"
    ),
}


@pytest.mark.parametrize("texture", sorted(TEXTURES))
@pytest.mark.parametrize("filter", tf.filter_names())
def test_batch_is_bit_identical_to_the_rust_sampler_point_by_point(texture, filter):
    # sample_pointwise calls texfilter::sampler::sample once per footprint on one thread;
    # the batch cuts the work into chunks, filters four at a time and runs on all cores.
    tex = TEXTURES[texture]()
    uv, dx, dy = random_footprints(3001, seed=len(filter))
    for mode in ("repeat", "clamp-to-border", "mirror-repeat"):
        s = tf.Sampler(filter, address_mode=mode, border_color=(0.25, 0.5, 0.75, 1))
        color, texels, lod = tex.sample(s, uv, dx, dy, texels=True, lod=True)
        c1, t1, l1 = tf._native.sample_pointwise(tex, s, uv, dx, dy)
        assert color.shape == (3001, 4) and color.dtype == np.float32
        assert texels.shape == (3001,) and texels.dtype == np.uint32
        assert lod.shape == (3001,) and lod.dtype == np.float32
        assert np.array_equal(bits(color), bits(c1)), f"{filter} {mode}: colours differ"
        assert np.array_equal(texels, t1) and np.array_equal(bits(lod), bits(l1))
        assert texels.min() >= 1


def test_results_do_not_depend_on_the_batch_split():
    tex = tf.Texture.checker()
    s = tf.Sampler("aniso16")
    uv, dx, dy = random_footprints(5000)
    whole = tex.sample(s, uv, dx, dy)
    parts = np.concatenate([tex.sample(s, uv[i : i + 7], dx[i : i + 7], dy[i : i + 7]) for i in range(0, 5000, 7)])
    assert np.array_equal(bits(whole), bits(parts))


def test_nearest_reads_the_texel_under_the_point():
    a = np.random.default_rng(8).random((16, 32, 4), dtype=np.float32)
    tex = tf.Texture.from_numpy(a)
    ys, xs = np.mgrid[0:16, 0:32]
    uv = np.stack([(xs.ravel() + 0.3) / 32, (ys.ravel() + 0.8) / 16], axis=1)
    zero = np.zeros_like(uv)
    got = tex.sample(tf.Sampler("nearest"), uv, zero, zero)
    assert np.array_equal(got, a.reshape(-1, 4))


def test_bilinear_blends_neighbours_by_distance():
    a = np.random.default_rng(9).random((8, 8, 4), dtype=np.float32)
    tex = tf.Texture.from_numpy(a)
    # A quarter of the way from texel (2, 3)'s centre to texel (3, 3)'s.
    uv = np.array([[(2.5 + 0.25) / 8, 3.5 / 8]])
    got = tex.sample(tf.Sampler("bilinear"), uv, np.zeros((1, 2)), np.zeros((1, 2)))[0]
    expect = 0.75 * a[3, 2].astype(np.float64) + 0.25 * a[3, 3]
    assert np.allclose(got, expect, atol=1e-6)


def test_level_of_detail_is_log2_of_the_footprint_in_texels():
    tex = tf.Texture.checker()
    texels = np.array([1.0, 2.0, 3.0, 8.0, 20.0, 64.0])
    n = len(texels)
    uv = np.full((n, 2), 0.37)
    dx = np.stack([texels / 512, np.zeros(n)], axis=1)
    dy = np.stack([np.zeros(n), texels / 2 / 512], axis=1)
    _, lod = tex.sample(tf.Sampler("trilinear"), uv, dx, dy, lod=True)
    assert np.allclose(lod, np.log2(texels), atol=1e-5)
    # With a bias, and with a clamp.
    _, lod = tex.sample(tf.Sampler("trilinear", lod_bias=-1, lod_max_clamp=4), uv, dx, dy, lod=True)
    assert np.allclose(lod, np.clip(np.log2(texels) - 1, 0, 4), atol=1e-5)


def test_anisotropic_probes_cost_more_texels_than_trilinear():
    tex = tf.Texture.checker()
    uv = np.array([[0.3, 0.4]])
    dx, dy = np.array([[16 / 512, 0]]), np.array([[0, 1 / 512]])
    _, t_tri = tex.sample(tf.Sampler("trilinear"), uv, dx, dy, texels=True)
    _, t_an = tex.sample(tf.Sampler("aniso16"), uv, dx, dy, texels=True)
    assert t_an[0] > 4 * t_tri[0]


def test_sample_level_matches_explicit_lods():
    a = np.random.default_rng(10).random((32, 32, 4), dtype=np.float32)
    tex = tf.Texture.from_numpy(a)
    uv = np.array([[0.5 / 32, 0.5 / 32], [10.5 / 32, 4.5 / 32]])
    # Level 0 at texel centres: the texels themselves.
    got = tex.sample_level(tf.Sampler("trilinear"), uv, 0.0)
    assert np.allclose(got, a[[0, 4], [0, 10]], atol=1e-6)
    # Level 1 exactly: the box average of the 2x2 block around the point's level-1 texel.
    uv1 = np.array([[1.0 / 32, 1.0 / 32]])
    got1 = tex.sample_level(tf.Sampler("trilinear"), uv1, np.array([1.0]))
    assert np.allclose(got1[0], a[0:2, 0:2].mean(axis=(0, 1)), atol=1e-6)
    colors, lod = tex.sample_level(tf.Sampler("trilinear", lod_bias=0.5), uv, [0.25, 2.0], return_lod=True)
    assert np.allclose(lod, [0.75, 2.5])
    with pytest.raises(ValueError, match="uv has 2 rows but lod 3 values"):
        tex.sample_level(tf.Sampler(), uv, [0, 1, 2])
    with pytest.raises(ValueError, match="lod NaN is not finite"):
        tex.sample_level(tf.Sampler(), uv, float("nan"))


def test_inputs_may_be_lists_and_float64_and_empty():
    tex = tf.Texture.checker()
    s = tf.Sampler()
    got = tex.sample(s, [[0.1, 0.2]], [[0.001, 0]], [[0, 0.001]])
    ref = tex.sample(s, np.array([[0.1, 0.2]], np.float32), np.array([[0.001, 0]], np.float32), np.array([[0, 0.001]], np.float32))
    assert np.array_equal(got, ref)
    empty = np.zeros((0, 2))
    out = tex.sample(s, empty, empty, empty)
    assert out.shape == (0, 4) and out.dtype == np.float32


@pytest.mark.parametrize(
    "uv, dx, dy, message",
    [
        (np.zeros((5, 3)), np.zeros((5, 2)), np.zeros((5, 2)), r"uv must have shape \(N, 2\), got \(5, 3\)"),
        (np.zeros(10), np.zeros((5, 2)), np.zeros((5, 2)), r"uv must have shape \(N, 2\), got \(10,\)"),
        (np.zeros((5, 2)), np.zeros((4, 2)), np.zeros((5, 2)), "same number of rows, got 5, 4 and 5"),
        (np.zeros((5, 2)), np.zeros((5, 2)), np.full((5, 2), np.inf), "duv_dy: row 0 holds inf"),
        (np.array([[0, 0], [np.nan, 0]]), np.zeros((2, 2)), np.zeros((2, 2)), "uv: row 1 holds NaN"),
        ([["a", "b"]], np.zeros((1, 2)), np.zeros((1, 2)), "uv: cannot be read as float32"),
    ],
)
def test_bad_inputs_are_value_errors(uv, dx, dy, message):
    with pytest.raises(ValueError, match=message):
        tf.Texture.checker(size=8, square=2).sample(tf.Sampler(), uv, dx, dy)


def test_concurrent_calls_from_python_threads_agree():
    # The GIL is released during the batch: threads run their batches side by side and
    # each gets exactly its own results.
    tex = tf.Texture.checker()
    uv, dx, dy = random_footprints(20000)
    s = tf.Sampler("ewa")
    expect = tex.sample(s, uv, dx, dy)
    results = [None] * 4

    def work(i):
        results[i] = tex.sample(s, uv, dx, dy)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(4)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert all(np.array_equal(bits(r), bits(expect)) for r in results)
    assert tf.threads() >= 1
