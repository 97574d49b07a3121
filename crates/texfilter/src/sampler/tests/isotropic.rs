//! Isotropic filtering: nearest and bilinear within a level and the address modes, lambda
//! and the level choice of each mip mode, against values worked out by hand.

use glam::Vec2;

use super::{isotropic_footprint, ramp4, red, sampler_with, texture_from_fn, ADDRESS_MODES};
use crate::color::ColorSpace;
use crate::sampler::{
    lod, sample, scale_factors, AddressMode, Filter, FilterMode, Footprint, LodFormula,
    MipmapFilter, SamplerDescriptor,
};
use crate::texture::Texture;

#[test]
fn nearest_reads_the_texel_containing_the_point() {
    let t = ramp4();
    for mode in ADDRESS_MODES {
        let s = sampler_with(mode, FilterMode::Nearest);
        // Texel i covers u in [i/4, (i+1)/4).
        assert_eq!(red(&t, &s, 0.125), 0.0, "{mode:?}");
        assert_eq!(
            red(&t, &s, 0.25),
            1.0,
            "{mode:?}: left edge belongs to texel 1"
        );
        assert_eq!(red(&t, &s, 0.2499), 0.0, "{mode:?}");
        assert_eq!(red(&t, &s, 0.875), 3.0, "{mode:?}");
    }
    // Outside [0, 1): u = 1.125 is texel 4, u = -0.125 texel -1.
    let cases = [
        (AddressMode::Repeat, 0.0, 3.0),
        (AddressMode::MirrorRepeat, 3.0, 0.0),
        (AddressMode::ClampToEdge, 3.0, 0.0),
        (AddressMode::ClampToBorder, 9.0, 9.0),
    ];
    for (mode, at_4, at_minus_1) in cases {
        let s = sampler_with(mode, FilterMode::Nearest);
        assert_eq!(red(&t, &s, 1.125), at_4, "{mode:?} texel 4");
        assert_eq!(red(&t, &s, -0.125), at_minus_1, "{mode:?} texel -1");
    }
    // Mirror repeat's second period runs backwards: texel 5 reads 2, texel 7 reads 0.
    let s = sampler_with(AddressMode::MirrorRepeat, FilterMode::Nearest);
    assert_eq!(red(&t, &s, 1.375), 2.0);
    assert_eq!(red(&t, &s, 1.875), 0.0);
    assert_eq!(red(&t, &s, 2.125), 0.0, "period 2: texel 8 reads 0");
}

#[test]
fn bilinear_interpolates_between_texel_centres() {
    let t = ramp4();
    let s = sampler_with(AddressMode::ClampToEdge, FilterMode::Linear);
    // Texel centres read exactly their value.
    for i in 0..4 {
        assert!((red(&t, &s, (i as f32 + 0.5) / 4.0) - i as f32).abs() < 1e-6);
    }
    // Halfway between centres 1 and 2 (u = 0.5): 1.5; a quarter of the way: 1.25.
    assert!((red(&t, &s, 0.5) - 1.5).abs() < 1e-6);
    assert!((red(&t, &s, 0.4375) - 1.25).abs() < 1e-6);
    // Edges: clamp-to-edge holds the edge texel's value out to u = 0.
    assert!((red(&t, &s, 0.0) - 0.0).abs() < 1e-6);
    assert!((red(&t, &s, 1.0) - 3.0).abs() < 1e-6);
    // Across the wrap boundary (u = 0 is halfway between texel -1 and texel 0):
    let wrap = |mode| red(&t, &sampler_with(mode, FilterMode::Linear), 0.0);
    assert!(
        (wrap(AddressMode::Repeat) - 1.5).abs() < 1e-6,
        "(3 + 0) / 2"
    );
    assert!(
        (wrap(AddressMode::MirrorRepeat) - 0.0).abs() < 1e-6,
        "(0 + 0) / 2"
    );
    assert!(
        (wrap(AddressMode::ClampToBorder) - 4.5).abs() < 1e-6,
        "(9 + 0) / 2"
    );
    // u = 1 + 1/8 (texel 4's centre) under repeat reads texel 0 exactly.
    assert!(
        red(
            &t,
            &sampler_with(AddressMode::Repeat, FilterMode::Linear),
            1.125
        )
        .abs()
            < 1e-6
    );
}

#[test]
fn bilinear_in_two_dimensions_matches_the_lecture_formula() {
    // f00 = 0, f10 = 1, f01 = 2, f11 = 4 on a 2x2 texture.
    let t = texture_from_fn(2, 2, |x, y| {
        [[0.0, 1.0], [2.0, 4.0]][y as usize][x as usize]
    });
    let s = sampler_with(AddressMode::ClampToEdge, FilterMode::Linear);
    let (sx, ty) = (0.3f32, 0.8f32);
    // Texel centres at 0.25 and 0.75: uv = 0.25 + 0.5 * (s, t).
    let uv = Vec2::new(0.25 + 0.5 * sx, 0.25 + 0.5 * ty);
    let got = sample(
        &t,
        &s,
        &Footprint {
            uv,
            ..Default::default()
        },
    )
    .color
    .x;
    let expect = (1.0 - sx) * (1.0 - ty) * 0.0
        + sx * (1.0 - ty) * 1.0
        + (1.0 - sx) * ty * 2.0
        + sx * ty * 4.0;
    assert!((got - expect).abs() < 1e-5, "{got} vs {expect}");
}

#[test]
fn integer_aligned_bilinear_equals_nearest() {
    let t = texture_from_fn(8, 8, |x, y| (x * 3 + y * 5 % 7) as f32);
    let lin = sampler_with(AddressMode::Repeat, FilterMode::Linear);
    let near = sampler_with(AddressMode::Repeat, FilterMode::Nearest);
    for y in 0..8 {
        for x in 0..8 {
            let fp = Footprint {
                uv: Vec2::new((x as f32 + 0.5) / 8.0, (y as f32 + 0.5) / 8.0),
                ..Default::default()
            };
            assert_eq!(sample(&t, &lin, &fp).color, sample(&t, &near, &fp).color);
        }
    }
}

#[test]
fn lambda_follows_the_specification() {
    let t = Texture::checker_default_in(ColorSpace::Linear); // 512x512, 10 levels
    let tri = Filter::Trilinear.sampler();
    // rho = 8 texels: lambda 3.
    let s = sample(&t, &tri, &isotropic_footprint(Vec2::splat(0.3), 8.0, 512.0));
    assert!((s.lod - 3.0).abs() < 1e-5);
    // Vector lengths, not components: (3, 4) texels per pixel is rho 5.
    let fp = Footprint {
        uv: Vec2::splat(0.3),
        duv_dx: Vec2::new(3.0, 4.0) / 512.0,
        duv_dy: Vec2::new(0.0, 1.0) / 512.0,
    };
    let (rx, ry) = scale_factors(&t, &fp, LodFormula::Length);
    assert!((rx - 5.0).abs() < 1e-5 && (ry - 1.0).abs() < 1e-5);
    assert!((sample(&t, &tri, &fp).lod - 5f32.log2()).abs() < 1e-5);
    // The lecture's max-abs formula: max(3, 4, 0, 1) = 4.
    let maxabs = SamplerDescriptor {
        lod_formula: LodFormula::MaxAbs,
        ..tri
    };
    assert!((sample(&t, &maxabs, &fp).lod - 2.0).abs() < 1e-5);
    // Bias and clamps.
    let biased = SamplerDescriptor {
        lod_bias: 1.5,
        ..tri
    };
    assert!(
        (sample(
            &t,
            &biased,
            &isotropic_footprint(Vec2::splat(0.3), 8.0, 512.0)
        )
        .lod - 4.5)
            .abs()
            < 1e-5
    );
    let clamped = SamplerDescriptor {
        lod_max_clamp: 2.0,
        ..tri
    };
    assert!(
        (sample(
            &t,
            &clamped,
            &isotropic_footprint(Vec2::splat(0.3), 64.0, 512.0)
        )
        .lod - 2.0)
            .abs()
            < 1e-5
    );
    let floor = SamplerDescriptor {
        lod_min_clamp: 1.0,
        ..tri
    };
    assert!(
        (sample(
            &t,
            &floor,
            &isotropic_footprint(Vec2::splat(0.3), 0.5, 512.0)
        )
        .lod - 1.0)
            .abs()
            < 1e-5
    );
    // Beyond the pyramid: the last level.
    assert!(
        (sample(&t, &tri, &isotropic_footprint(Vec2::splat(0.3), 1e6, 512.0)).lod - 9.0).abs()
            < 1e-5
    );
}

#[test]
fn nearest_level_rounds_halves_down() {
    assert_eq!(lod::nearest_level(0.5, 9), 0);
    assert_eq!(lod::nearest_level(0.5001, 9), 1);
    assert_eq!(lod::nearest_level(1.5, 9), 1);
    assert_eq!(lod::nearest_level(1.51, 9), 2);
    assert_eq!(lod::nearest_level(20.0, 9), 9);
    let t = Texture::checker_default_in(ColorSpace::Linear);
    let s = Filter::BilinearMipNearest.sampler();
    let fp = isotropic_footprint(Vec2::splat(0.3), 2f32.powf(2.6), 512.0);
    assert_eq!(sample(&t, &s, &fp).lod, 3.0);
}

#[test]
fn magnification_and_minification_switch_at_lambda_zero() {
    // mag nearest, min linear: just below one texel per pixel the magnification filter runs.
    let t = ramp4();
    let s = SamplerDescriptor {
        mag_filter: FilterMode::Nearest,
        min_filter: FilterMode::Linear,
        mipmap_filter: MipmapFilter::None,
        address_mode_u: AddressMode::ClampToEdge,
        ..Default::default()
    };
    let fp = |texels: f32| Footprint {
        uv: Vec2::new(0.5, 0.5),
        duv_dx: Vec2::new(texels / 4.0, 0.0),
        duv_dy: Vec2::ZERO,
    };
    assert_eq!(
        sample(&t, &s, &fp(0.99)).color.x,
        2.0,
        "mag: nearest texel 2"
    );
    assert!(
        (sample(&t, &s, &fp(1.01)).color.x - 1.5).abs() < 1e-6,
        "min: bilinear"
    );
}

#[test]
fn trilinear_is_continuous_in_lambda() {
    let t = Texture::checker_default_in(ColorSpace::Linear);
    let s = Filter::Trilinear.sampler();
    let uv = Vec2::new(0.3137, 0.7093);
    for k in 1..9 {
        let below = sample(
            &t,
            &s,
            &isotropic_footprint(uv, 2f32.powf(k as f32 - 1e-4), 512.0),
        )
        .color;
        let above = sample(
            &t,
            &s,
            &isotropic_footprint(uv, 2f32.powf(k as f32 + 1e-4), 512.0),
        )
        .color;
        assert!(
            (below - above).abs().max_element() < 1e-3,
            "jump at level {k}: {below} vs {above}"
        );
    }
    // Whereas nearest-level mipmapping does jump somewhere (the lecture's point).
    let n = Filter::BilinearMipNearest.sampler();
    let jumps = (1..9).any(|k| {
        let lo = sample(
            &t,
            &n,
            &isotropic_footprint(uv, 2f32.powf(k as f32 + 0.5 - 1e-3), 512.0),
        )
        .color;
        let hi = sample(
            &t,
            &n,
            &isotropic_footprint(uv, 2f32.powf(k as f32 + 0.5 + 1e-3), 512.0),
        )
        .color;
        (lo - hi).abs().max_element() > 1e-2
    });
    assert!(jumps);
}

#[test]
fn trilinear_equals_bilinear_when_magnifying() {
    let t = Texture::checker_default_in(ColorSpace::Linear);
    let fp = isotropic_footprint(Vec2::new(0.123, 0.456), 0.5, 512.0);
    assert_eq!(
        sample(&t, &Filter::Trilinear.sampler(), &fp).color,
        sample(&t, &Filter::Bilinear.sampler(), &fp).color
    );
}

#[test]
fn clamp_to_edge_keeps_huge_coordinates_on_their_side() {
    // Coordinates far outside the texture (and infinities) read the edge they lie beyond,
    // like coordinates just outside it.
    let t = ramp4();
    for (filter, far_values) in [
        (
            FilterMode::Nearest,
            &[2.0f32, 1e6, 1e10, f32::MAX, f32::INFINITY][..],
        ),
        // (Bilinear's fraction of an infinite coordinate is NaN: finite ones only.)
        (FilterMode::Linear, &[2.0f32, 1e6, 1e10, 1e30][..]),
    ] {
        let s = sampler_with(AddressMode::ClampToEdge, filter);
        for &far in far_values {
            assert_eq!(red(&t, &s, far), 3.0, "{filter:?} u = {far}");
            assert_eq!(red(&t, &s, -far), 0.0, "{filter:?} u = -{far}");
        }
    }
}
