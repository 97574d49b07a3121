//! Anisotropic filtering: the probes of EXT_texture_filter_anisotropic.

use glam::Vec2;

use super::{footprints, isotropic_footprint};
use crate::color::ColorSpace;
use crate::sampler::{anisotropic_probes, sample, Filter, Footprint, SamplerDescriptor};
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
