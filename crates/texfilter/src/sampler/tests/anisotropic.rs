//! Anisotropic filtering: the probes of EXT_texture_filter_anisotropic, and the eight-probe
//! path against the probes one by one.

use glam::Vec2;

use super::{
    footprints, hashed_pixels, isotropic_footprint, random_footprint, rgba8_texture, sample_bits,
    texture_from_fn,
};
use crate::color::ColorSpace;
use crate::sampler::anisotropic::{sample_probes, sample_probes_scalar};
use crate::sampler::format::with_format;
use crate::sampler::isotropic::LevelChoice;
use crate::sampler::simd;
use crate::sampler::{
    anisotropic_probes, sample, Filter, FilterMode, Footprint, SamplerDescriptor,
};
use crate::texture::Texture;

#[test]
fn anisotropic_with_one_probe_equals_trilinear() {
    let t = Texture::checker_default_in(ColorSpace::Linear);
    let one = SamplerDescriptor {
        anisotropy_clamp: 1,
        ..Filter::Anisotropic(16).sampler()
    };
    for fp in footprints() {
        assert_eq!(
            sample(&t, &one, &fp),
            sample(&t, &Filter::Trilinear.sampler(), &fp)
        );
    }
    // An isotropic footprint gives N = 1 even with a clamp of 16.
    let fp = isotropic_footprint(Vec2::splat(0.4), 6.0, 512.0);
    assert_eq!(
        sample(&t, &Filter::Anisotropic(16).sampler(), &fp),
        sample(&t, &Filter::Trilinear.sampler(), &fp)
    );
}

#[test]
fn anisotropic_probes_lie_on_the_major_axis_at_any_angle() {
    let t = Texture::checker_default_in(ColorSpace::Linear);
    let s = Filter::Anisotropic(16).sampler();
    for k in 0..36 {
        let angle = k as f32 * 10.0f32.to_radians();
        for ratio in [1.5f32, 2.0, 3.3, 8.0, 16.0, 40.0] {
            let (sn, cs) = angle.sin_cos();
            let minor = 2.0;
            let major_vec = Vec2::new(cs, sn) * minor * ratio / 512.0;
            let fp = Footprint {
                uv: Vec2::new(0.5, 0.5),
                duv_dx: Vec2::new(-sn, cs) * minor / 512.0,
                duv_dy: major_vec,
            };
            let probes = anisotropic_probes(&t, &s, &fp);
            let n = probes.positions().len();
            assert_eq!(
                n,
                (ratio.ceil() as usize).min(16),
                "angle {k}0 ratio {ratio}"
            );
            let dir = major_vec.normalize();
            let mut mean = Vec2::ZERO;
            for (i, p) in probes.positions().enumerate() {
                let d = p - fp.uv;
                assert!(d.perp_dot(dir).abs() < 1e-6, "probe {i} off the major axis");
                // Spacing: major * (i/(N+1) - 1/2).
                let expect = (i + 1) as f32 / (n + 1) as f32 - 0.5;
                assert!((d.dot(dir) / major_vec.length() - expect).abs() < 1e-4);
                mean += d;
            }
            assert!((mean / n as f32).length() < 1e-6, "probes centred on uv");
            // lambda = log2(max(Pmin, Pmax / 16)): never finer than the minor axis.
            let p_max = minor * ratio;
            let expect = minor.max(p_max / 16.0).log2().max(0.0);
            assert!(
                (probes.lambda - expect).abs() < 1e-4,
                "{} vs {expect}",
                probes.lambda
            );
        }
    }
}

#[test]
fn eight_probes_at_a_time_equal_the_probes_one_by_one_bit_for_bit() {
    // `sample_probes` on its eight-probe path (the probes' coordinates eight at a time, bare
    // bilinear lookups in masked levels) against `sample_probes_scalar` (an isotropic lookup
    // per probe) in the same levels: the same texels, weights and order of additions, so the same bits. uv
    // anywhere (the probes wrap around the texture), 1 to 16 probes, blended or not.
    let pixels = hashed_pixels(64 * 64, 2_246_822_519);
    let textures = [
        rgba8_texture(64, 64, pixels.clone(), ColorSpace::Srgb),
        rgba8_texture(64, 64, pixels, ColorSpace::Linear),
        texture_from_fn(64, 32, |x, y| ((x * 5 + y * 3) % 17) as f32 / 17.0),
    ];
    let (mut two_chunks, mut blended, mut single) = (false, false, false);
    for tex in &textures {
        for filter in [Filter::Anisotropic(16), Filter::Anisotropic(4)] {
            let s = filter.sampler();
            for i in 0..2000 {
                let fp = random_footprint(i);
                let probes = anisotropic_probes(tex, &s, &fp);
                let levels = LevelChoice::new(tex, &s, probes.lambda);
                // The condition of `sample_probes`'s eight-probe path.
                assert!(levels.filter == FilterMode::Linear && simd::applies(tex, &s));
                let (got, expect) = with_format!(tex, f => (
                    sample_probes(tex, f, &s, &probes),
                    sample_probes_scalar(tex, f, &s, &levels, &probes),
                ));
                assert_eq!(sample_bits(got), sample_bits(expect), "{filter} {fp:?}");
                two_chunks |= probes.count() > 8;
                blended |= levels.blends();
                single |= !levels.blends() && probes.count() > 1;
            }
        }
    }
    assert!(two_chunks && blended && single, "cases of every kind");
}
