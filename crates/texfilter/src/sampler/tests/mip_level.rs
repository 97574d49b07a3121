//! The lecture's last two figures: every lookup at one mip level (`at_mip_level`, GLSL's
//! textureLod), and the level-of-detail formulas min and mean beside max.

use glam::Vec2;

use super::{footprints, hashed_pixels, rgba8_texture, sample_bits};
use crate::color::ColorSpace;
use crate::sampler::{sample, sample_quad, Filter, Footprint, LodFormula, SamplerDescriptor};

/// A 64x48 8-bit texture of hashed colours: every level differs from the others.
fn busy_texture() -> crate::texture::Texture {
    rgba8_texture(64, 48, hashed_pixels(64 * 48, 40_503), ColorSpace::Srgb)
}

#[test]
fn level_zero_is_bilinear_without_mipmaps_bit_for_bit() {
    let t = busy_texture();
    let (at0, bilinear) = (
        SamplerDescriptor::at_mip_level(0.0).unwrap(),
        Filter::Bilinear.sampler(),
    );
    for fp in footprints() {
        let (a, b) = (sample(&t, &at0, &fp), sample(&t, &bilinear, &fp));
        assert_eq!(
            a.color.to_array().map(f32::to_bits),
            b.color.to_array().map(f32::to_bits)
        );
        assert_eq!(a.texels, b.texels, "{fp:?}");
        let quad = [fp; 4];
        let (qa, qb) = (
            sample_quad(&t, &at0, &quad, 0b1111),
            sample_quad(&t, &bilinear, &quad, 0b1111),
        );
        for i in 0..4 {
            assert_eq!(
                qa[i].color.to_array().map(f32::to_bits),
                qb[i].color.to_array().map(f32::to_bits)
            );
        }
    }
}

#[test]
fn level_k_at_its_texel_centres_returns_level_ks_texels() {
    // Bilinear at a texel centre of level k is that texel: compare with the level's own
    // stored texels, whatever the footprint asks for.
    let t = busy_texture();
    for k in 0..t.level_count() {
        let s = SamplerDescriptor::at_mip_level(k as f32).unwrap();
        let l = t.level(k);
        for (i, fp) in footprints().into_iter().enumerate().step_by(7) {
            let (x, y) = ((i as u32 * 5) % l.width(), (i as u32 * 3) % l.height());
            let uv = Vec2::new(
                (x as f32 + 0.5) / l.width() as f32,
                (y as f32 + 0.5) / l.height() as f32,
            );
            let got = sample(&t, &s, &Footprint { uv, ..fp });
            let expect = l.texel(x, y);
            assert!(
                (got.color - expect).abs().max_element() < 1e-5,
                "level {k} texel ({x}, {y}): {} vs {expect}",
                got.color
            );
            assert_eq!(got.lod, k as f32);
        }
    }
}

#[test]
fn a_fractional_level_blends_the_two_around_it_and_levels_past_the_last_clamp() {
    let t = busy_texture();
    let at = |k: f32| SamplerDescriptor::at_mip_level(k).unwrap();
    let last = (t.level_count() - 1) as f32;
    for fp in footprints().into_iter().step_by(5) {
        let (one, two) = (sample(&t, &at(1.0), &fp), sample(&t, &at(2.0), &fp));
        let mixed = sample(&t, &at(1.25), &fp);
        let expect = one.color * 0.75 + two.color * 0.25;
        assert!((mixed.color - expect).abs().max_element() < 1e-5, "{fp:?}");
        assert_eq!(mixed.lod, 1.25);
        assert_eq!(
            sample_bits(sample(&t, &at(99.0), &fp)).0,
            sample_bits(sample(&t, &at(last), &fp)).0
        );
    }
}

#[test]
fn bad_mip_levels_are_refused_with_the_level_named() {
    for k in [f32::NAN, -0.5, f32::INFINITY, f32::NEG_INFINITY] {
        let e = SamplerDescriptor::at_mip_level(k).unwrap_err().to_string();
        assert!(e.contains(&format!("mip level {k}")), "{e}");
    }
}

#[test]
fn min_and_mean_take_the_shorter_and_the_mean_direction() {
    // 8 texels along x per pixel, 2 along y: max (length) lambda 3, min 1, mean log2 5.
    let t = busy_texture();
    let (w, h) = (t.width() as f32, t.height() as f32);
    let fp = Footprint {
        uv: Vec2::new(0.3, 0.6),
        duv_dx: Vec2::new(8.0 / w, 0.0),
        duv_dy: Vec2::new(0.0, 2.0 / h),
    };
    let lod = |formula| {
        let s = SamplerDescriptor {
            lod_formula: formula,
            ..Filter::Trilinear.sampler()
        };
        sample(&t, &s, &fp).lod
    };
    assert!((lod(LodFormula::Length) - 3.0).abs() < 1e-5);
    assert!((lod(LodFormula::Min) - 1.0).abs() < 1e-5);
    assert!((lod(LodFormula::Mean) - 5f32.log2()).abs() < 1e-5);
    // min <= mean <= max for every footprint.
    for fp in footprints() {
        let s = |formula| SamplerDescriptor {
            lod_formula: formula,
            ..Filter::Trilinear.sampler()
        };
        let l = |f| sample(&t, &s(f), &fp).lod;
        let (min, mean, max) = (
            l(LodFormula::Min),
            l(LodFormula::Mean),
            l(LodFormula::Length),
        );
        assert!(
            min <= mean + 1e-6 && mean <= max + 1e-6,
            "{fp:?}: {min} {mean} {max}"
        );
    }
    assert_eq!("min".parse::<LodFormula>().unwrap(), LodFormula::Min);
    assert_eq!("mean".parse::<LodFormula>().unwrap(), LodFormula::Mean);
}
