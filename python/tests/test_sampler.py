import pytest

import texfilter as tf


def test_every_cli_filter_name_makes_a_sampler():
    names = tf.filter_names()
    assert "trilinear" in names and "aniso16" in names and "ewa" in names
    for name in names:
        assert tf.Sampler(name).filter == name


def test_presets_set_wgpu_fields():
    s = tf.Sampler("trilinear")
    assert (s.mag_filter, s.min_filter, s.mipmap_filter) == ("linear", "linear", "linear")
    assert s.anisotropy_clamp == 1 and s.address_mode_u == "repeat"
    n = tf.Sampler("nearest")
    assert (n.mag_filter, n.min_filter, n.mipmap_filter) == ("nearest", "nearest", "none")
    assert tf.Sampler("aniso8").max_anisotropy == 8
    assert tf.Sampler("ewa").ewa and tf.Sampler("ewa-gaussian").ewa_kernel == "pixel-gaussian"
    assert tf.Sampler("feline4").feline


def test_opengl_names_and_case_are_accepted():
    assert tf.Sampler("GL_LINEAR_MIPMAP_LINEAR") == tf.Sampler("trilinear")
    assert tf.Sampler("linear") == tf.Sampler("bilinear")


def test_fields_override_the_preset():
    s = tf.Sampler(
        "trilinear",
        address_mode="clamp-to-border",
        address_mode_v="mirror_repeat",
        lod_bias=-0.5,
        max_anisotropy=16,
        lod_min_clamp=1,
        lod_max_clamp=3,
        border_color=(1, 0, 0, 1),
        lod_formula="max-abs",
        mag_filter="nearest",
    )
    assert s.address_mode_u == "clamp-to-border" and s.address_mode_v == "mirror-repeat"
    assert s.lod_bias == -0.5 and s.anisotropy_clamp == 16
    assert (s.lod_min_clamp, s.lod_max_clamp) == (1, 3)
    assert s.border_color == [1, 0, 0, 1] and s.lod_formula == "max-abs"
    assert s.mag_filter == "nearest" and s.min_filter == "linear"
    assert s != tf.Sampler("trilinear")
    assert "lod_bias=-0.5" in repr(s)


def test_unknown_filter_names_the_problem_and_the_choices():
    with pytest.raises(ValueError, match=r"unknown filter 'bicubic'.*trilinear.*aniso16"):
        tf.Sampler("bicubic")


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(address_mode="wrap"), "unknown address_mode 'wrap'"),
        (dict(mag_filter="cubic"), "unknown mag_filter 'cubic'"),
        (dict(mipmap_filter="yes"), "unknown mipmap_filter 'yes'"),
        (dict(max_anisotropy=0), "anisotropy_clamp 0 out of range"),
        (dict(max_anisotropy=17), "anisotropy_clamp 17 out of range"),
        (dict(anisotropy_clamp=-3), "anisotropy_clamp -3 out of range"),
        (dict(max_anisotropy=4, anisotropy_clamp=4), "not both"),
        (dict(lod_min_clamp=4, lod_max_clamp=2), "must be ordered"),
        (dict(lod_bias=float("nan")), "must be ordered and finite"),
        (dict(lod_formula="euclid"), "unknown lod formula 'euclid'"),
        (dict(border_color=(0, 0, float("inf"), 1)), "border_color"),
    ],
)
def test_bad_fields_are_value_errors(kwargs, message):
    with pytest.raises(ValueError, match=message):
        tf.Sampler("trilinear", **kwargs)


def test_ewa_eccentricity_clamp_opens_to_64_and_no_further():
    # EWA's clamp bounds work, not a probe count: 1..=64; the probes' stays 1..=16.
    assert tf.Sampler("ewa", max_anisotropy=64).max_anisotropy == 64
    assert tf.Sampler("ewa32").max_anisotropy == 32
    with pytest.raises(ValueError, match=r"anisotropy_clamp 65 out of range 1..=64"):
        tf.Sampler("ewa", max_anisotropy=65)
    with pytest.raises(ValueError, match=r"anisotropy_clamp 32 out of range 1..=16"):
        tf.Sampler("feline", max_anisotropy=32)
