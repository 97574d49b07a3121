//! Unit tests of the filters against values worked out by hand, and properties that every
//! filter must have.

use glam::{Vec2, Vec4};

use super::*;
use crate::color::ColorSpace;
use crate::texture::{DownsampleFilter, Level, Texture};

/// A linear texture from a function of the texel coordinates.
fn texture_from_fn(w: u32, h: u32, f: impl Fn(u32, u32) -> f32) -> Texture {
    let texels = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| Vec4::new(f(x, y), 0.0, 0.0, 1.0))
        .collect();
    Texture::from_level(
        Level::new(w, h, texels).unwrap(),
        ColorSpace::Linear,
        DownsampleFilter::Box,
    )
}

/// An 8-bit texture in `space` from RGBA8 pixels, box pyramid.
fn rgba8_texture(w: u32, h: u32, pixels: Vec<[u8; 4]>, space: ColorSpace) -> Texture {
    Texture::from_level(
        Level::from_rgba8(w, h, pixels, space).unwrap(),
        space,
        DownsampleFilter::Box,
    )
}

/// `n` pseudo-random RGBA8 pixels: pixel i holds the bytes of i * `multiplier`.
fn hashed_pixels(n: u32, multiplier: u32) -> Vec<[u8; 4]> {
    (0..n)
        .map(|i| i.wrapping_mul(multiplier).to_le_bytes())
        .collect()
}

/// Texels 0, 1, 2, 3 along one row: values are the texel index.
fn ramp4() -> Texture {
    texture_from_fn(4, 1, |x, _| x as f32)
}

fn sampler_with(mode: AddressMode, filter: FilterMode) -> SamplerDescriptor {
    SamplerDescriptor {
        address_mode_u: mode,
        address_mode_v: mode,
        mag_filter: filter,
        min_filter: filter,
        mipmap_filter: MipmapFilter::None,
        border_color: [9.0, 9.0, 9.0, 9.0],
        ..SamplerDescriptor::default()
    }
}

/// A footprint at `uv` that magnifies (no derivatives).
fn at(u: f32) -> Footprint {
    Footprint {
        uv: Vec2::new(u, 0.5),
        ..Footprint::default()
    }
}

fn red(tex: &Texture, s: &SamplerDescriptor, u: f32) -> f32 {
    sample(tex, s, &at(u)).color.x
}

#[test]
fn nearest_reads_the_texel_containing_the_point() {
    let t = ramp4();
    for mode in [
        AddressMode::Repeat,
        AddressMode::MirrorRepeat,
        AddressMode::ClampToEdge,
        AddressMode::ClampToBorder,
    ] {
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

fn isotropic(uv: Vec2, texels: f32, size: f32) -> Footprint {
    Footprint {
        uv,
        duv_dx: Vec2::new(texels / size, 0.0),
        duv_dy: Vec2::new(0.0, texels / size),
    }
}

#[test]
fn lambda_follows_the_specification() {
    let t = Texture::checker_default_in(ColorSpace::Linear); // 512x512, 10 levels
    let tri = Filter::Trilinear.sampler();
    // rho = 8 texels: lambda 3.
    let s = sample(&t, &tri, &isotropic(Vec2::splat(0.3), 8.0, 512.0));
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
    assert!((sample(&t, &biased, &isotropic(Vec2::splat(0.3), 8.0, 512.0)).lod - 4.5).abs() < 1e-5);
    let clamped = SamplerDescriptor {
        lod_max_clamp: 2.0,
        ..tri
    };
    assert!(
        (sample(&t, &clamped, &isotropic(Vec2::splat(0.3), 64.0, 512.0)).lod - 2.0).abs() < 1e-5
    );
    let floor = SamplerDescriptor {
        lod_min_clamp: 1.0,
        ..tri
    };
    assert!((sample(&t, &floor, &isotropic(Vec2::splat(0.3), 0.5, 512.0)).lod - 1.0).abs() < 1e-5);
    // Beyond the pyramid: the last level.
    assert!((sample(&t, &tri, &isotropic(Vec2::splat(0.3), 1e6, 512.0)).lod - 9.0).abs() < 1e-5);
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
    let fp = isotropic(Vec2::splat(0.3), 2f32.powf(2.6), 512.0);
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
        let below = sample(&t, &s, &isotropic(uv, 2f32.powf(k as f32 - 1e-4), 512.0)).color;
        let above = sample(&t, &s, &isotropic(uv, 2f32.powf(k as f32 + 1e-4), 512.0)).color;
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
            &isotropic(uv, 2f32.powf(k as f32 + 0.5 - 1e-3), 512.0),
        )
        .color;
        let hi = sample(
            &t,
            &n,
            &isotropic(uv, 2f32.powf(k as f32 + 0.5 + 1e-3), 512.0),
        )
        .color;
        (lo - hi).abs().max_element() > 1e-2
    });
    assert!(jumps);
}

#[test]
fn trilinear_equals_bilinear_when_magnifying() {
    let t = Texture::checker_default_in(ColorSpace::Linear);
    let fp = isotropic(Vec2::new(0.123, 0.456), 0.5, 512.0);
    assert_eq!(
        sample(&t, &Filter::Trilinear.sampler(), &fp).color,
        sample(&t, &Filter::Bilinear.sampler(), &fp).color
    );
}

/// Footprints of every kind: magnified, isotropic, anisotropic at many angles and ratios.
fn footprints() -> Vec<Footprint> {
    let mut out = Vec::new();
    for (i, angle) in (0..12).map(|i| i as f32 * 0.37).enumerate() {
        for ratio in [1.0f32, 1.7, 4.0, 9.0, 30.0] {
            for minor in [0.3f32, 1.0, 3.0, 12.0] {
                let (s, c) = angle.sin_cos();
                let dx = Vec2::new(c, s) * minor * ratio / 512.0;
                let dy = Vec2::new(-s, c) * minor / 512.0;
                // Offsets keep the points off texel boundaries, where uv + integer rounds differently.
                let uv = Vec2::new(0.1123 + 0.07 * i as f32, 0.8929 - 0.05 * i as f32);
                out.push(Footprint {
                    uv,
                    duv_dx: dx,
                    duv_dy: dy,
                });
                out.push(Footprint {
                    uv,
                    duv_dx: dy,
                    duv_dy: dx,
                });
            }
        }
    }
    out
}

#[test]
fn a_constant_texture_stays_constant_under_every_filter() {
    let c = Vec4::new(0.25, 0.5, 0.75, 1.0);
    let tex = Texture::from_level(
        Level::new(37, 20, vec![c; 37 * 20]).unwrap(),
        ColorSpace::Linear,
        DownsampleFilter::Box,
    );
    for f in Filter::ALL {
        for mode in [
            AddressMode::Repeat,
            AddressMode::MirrorRepeat,
            AddressMode::ClampToEdge,
        ] {
            let s = SamplerDescriptor {
                address_mode_u: mode,
                address_mode_v: mode,
                ..f.sampler()
            };
            for fp in footprints() {
                let got = sample(&tex, &s, &fp).color;
                assert!(
                    (got - c).abs().max_element() < 1e-5,
                    "{f} {mode:?} {fp:?}: {got}"
                );
            }
        }
    }
}

#[test]
fn results_stay_within_the_texels_range() {
    let t = Texture::checker_default_in(ColorSpace::Linear);
    for f in Filter::ALL {
        for fp in footprints() {
            let c = sample(&t, &f.sampler(), &fp).color;
            assert!(
                c.min_element() >= -1e-6 && c.max_element() <= 1.0 + 1e-6,
                "{f}: {c}"
            );
        }
    }
}

#[test]
fn repeat_is_periodic() {
    let t = texture_from_fn(16, 8, |x, y| ((x * 7 + y * 3) % 11) as f32);
    for f in Filter::ALL {
        for fp in footprints().into_iter().step_by(7) {
            let shifted = Footprint {
                uv: fp.uv + Vec2::new(3.0, -2.0),
                ..fp
            };
            let (a, b) = (
                sample(&t, &f.sampler(), &fp).color,
                sample(&t, &f.sampler(), &shifted).color,
            );
            assert!((a - b).abs().max_element() < 2e-3, "{f}: {a} vs {b}");
        }
    }
}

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
    let fp = isotropic(Vec2::splat(0.4), 6.0, 512.0);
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
fn ewa_on_a_linear_ramp_returns_the_ramp_at_the_centre() {
    // A ramp along x and y; its mip levels are the same ramp, so a symmetric filter
    // returns the ramp's value at the sample point.
    let (w, h) = (256u32, 256u32);
    let t = texture_from_fn(w, h, |x, y| {
        (x as f32 + 0.5) / w as f32 + 0.5 * (y as f32 + 0.5) / h as f32
    });
    let s = SamplerDescriptor {
        address_mode_u: AddressMode::ClampToEdge,
        address_mode_v: AddressMode::ClampToEdge,
        ..Filter::Ewa(16).sampler()
    };
    for fp in footprints() {
        // Keep the ellipse away from the edges, where clamping breaks the ramp.
        let fp = Footprint {
            uv: Vec2::new(0.43, 0.57),
            duv_dx: fp.duv_dx * 0.25,
            duv_dy: fp.duv_dy * 0.25,
        };
        let expect = fp.uv.x + 0.5 * fp.uv.y;
        let result = sample(&t, &s, &fp);
        // Symmetric weights on a discrete texel lattice: the weights' centroid can sit off
        // the centre by a small fraction of a texel of the level used. Allow 0.05 texel.
        let texel = 2f32.powf(result.lod.ceil()) / w as f32;
        let tolerance = 0.05 * texel * 1.5 + 1e-5;
        assert!(
            (result.color.x - expect).abs() < tolerance,
            "{fp:?}: {} vs {expect}",
            result.color.x
        );
    }
}

#[test]
fn ewa_weights_integrate_to_the_gaussian_over_the_ellipse() {
    // Over a big ellipse, the sum of the tabulated weights at texel centres approximates
    // the integral of exp(-2 r^2) - exp(-2) over the ellipse: pi a b ((1 - e^-2)/2 - e^-2),
    // where a and b are the semi-axes including the +1 texel reconstruction term.
    let t = texture_from_fn(512, 512, |_, _| 1.0);
    let s = Filter::Ewa(16).sampler();
    let (a_len, b_len) = (30.0f32, 12.0f32);
    let angle = 0.6f32;
    let major = Vec2::new(angle.cos(), angle.sin()) * a_len / 512.0;
    let minor = Vec2::new(-angle.sin(), angle.cos()) * b_len / 512.0;
    let sums = ewa::ewa_sums(
        t.level(0),
        format::Float32,
        &s,
        Vec2::splat(0.5),
        major,
        minor,
    );
    let e2 = (-2.0f32).exp();
    let semi = |l: f32| (l * l + 1.0).sqrt();
    let integral = std::f32::consts::PI * semi(a_len) * semi(b_len) * ((1.0 - e2) / 2.0 - e2);
    assert!(
        (sums.weight_sum / integral - 1.0).abs() < 0.03,
        "{} vs {integral}",
        sums.weight_sum
    );
    // And the normalized result of a constant 1 is exactly 1.
    assert!((sums.weighted.x / sums.weight_sum - 1.0).abs() < 1e-5);
}

#[test]
fn ewa_walk_visits_every_texel_inside_the_ellipse() {
    // Brute force over a box wider than any ellipse here: every texel centre with
    // r2 < 1 weighted by the table rule (exp(-2 r2) - exp(-2) at r2 rounded down to a
    // multiple of 1/128, the table built at i/127). The walk must find the same texels,
    // and the same sums up to the order of the additions.
    let (w, h) = (64u32, 64u32);
    let t = rgba8_texture(
        w,
        h,
        hashed_pixels(w * h, 2_654_435_761),
        ColorSpace::Linear,
    );
    let s = Filter::Ewa(16).sampler();
    let l = t.level(0);
    let table_weight = |r2: f32| {
        let i = ((r2 * 128.0) as i32).clamp(0, 127) as f32;
        (-2.0 * i / 127.0).exp() - (-2.0f32).exp()
    };
    for i in 0..400u32 {
        let k = i as f32;
        let uv = Vec2::new((k * 0.618_034).fract(), (k * 0.414_214).fract());
        let angle = k * 0.37;
        let (major_len, minor_len) = (
            1.0 + (k * 0.29).fract() * 20.0,
            0.2 + (k * 0.71).fract() * 3.0,
        );
        let major = Vec2::new(angle.cos(), angle.sin()) * major_len;
        let minor = Vec2::new(-angle.sin(), angle.cos()) * minor_len;
        let got = ewa::ewa_sums(
            l,
            format::Unorm8,
            &s,
            uv,
            major / w as f32,
            minor / h as f32,
        );
        let e = ewa::ellipse(major, minor);
        let st = uv * Vec2::new(w as f32, h as f32) - Vec2::splat(0.5);
        let (mut weighted, mut weight_sum, mut texels) = (Vec4::ZERO, 0.0f32, 0u32);
        let (cx, cy) = (st.x.floor() as i32, st.y.floor() as i32);
        for y in cy - 40..=cy + 40 {
            for x in cx - 40..=cx + 40 {
                let (ss, tt) = (x as f32 - st.x, y as f32 - st.y);
                let r2 = e.a * ss * ss + e.b * tt * ss + e.c * tt * tt;
                if r2 < 1.0 {
                    let p = l.rgba8_texels()[(y.rem_euclid(h as i32) as u32 * w
                        + x.rem_euclid(w as i32) as u32)
                        as usize];
                    let texel = Vec4::from_array(p.map(|c| c as f32));
                    let wt = table_weight(r2);
                    weighted += texel * wt;
                    weight_sum += wt;
                    texels += 1;
                }
            }
        }
        assert_eq!(got.texels, texels, "case {i}: {e:?}");
        assert!(
            (got.weight_sum - weight_sum).abs() <= 1e-4 * weight_sum,
            "case {i}"
        );
        assert!(
            (got.weighted - weighted).abs().max_element() <= 1e-4 * weighted.max_element(),
            "case {i}: {} vs {weighted}",
            got.weighted
        );
    }
}

#[test]
fn ewa_eccentricity_clamp_bounds_the_texels_fetched() {
    let t = Texture::checker_default_in(ColorSpace::Linear);
    let s = Filter::Ewa(16).sampler();
    let fp = |ratio: f32| Footprint {
        uv: Vec2::splat(0.5),
        duv_dx: Vec2::new(2.0 * ratio, 0.0) / 512.0,
        duv_dy: Vec2::new(0.0, 2.0) / 512.0,
    };
    // After the clamp the minor axis is at least major/16, and the level is chosen so the
    // minor axis spans 1 to 2 texels: the finer level's ellipse (with +1 reconstruction)
    // has semi-axes of at most sqrt(32^2+1) and sqrt(2^2+1) texels, the coarser one half
    // that. Its area bounds the texels inside, up to lattice slack (20 %).
    let semi = |l: f32| (l * l + 1.0).sqrt();
    let pi = std::f32::consts::PI;
    let bound = 1.2 * pi * (semi(32.0) * semi(2.0) + semi(16.0) * semi(1.0));
    for ratio in [16.0, 100.0, 1000.0, 1e6] {
        let n = sample(&t, &s, &fp(ratio)).texels;
        assert!(
            (n as f32) < bound,
            "ratio {ratio}: {n} texels, bound {bound}"
        );
    }
    for fp in footprints() {
        let n = sample(&t, &s, &fp).texels;
        assert!((n as f32) < bound, "{fp:?}: {n} texels");
    }
    // Without the clamp a 1000:1 footprint would cover thousands of texels at its level.
    let loose = SamplerDescriptor {
        anisotropy_clamp: 16,
        ..s
    };
    assert!(sample(&t, &loose, &fp(1000.0)).texels < 400);
}

#[test]
fn ewa_falls_back_to_bilinear_when_magnifying() {
    let t = Texture::checker_default_in(ColorSpace::Linear);
    let fp = Footprint {
        uv: Vec2::new(0.3, 0.6),
        duv_dx: Vec2::new(0.5, 0.2) / 512.0,
        duv_dy: Vec2::new(-0.1, 0.7) / 512.0,
    };
    let e = sample(&t, &Filter::Ewa(16).sampler(), &fp);
    let b = sample(&t, &Filter::Bilinear.sampler(), &fp);
    assert_eq!(e, b);
    assert_eq!(e.texels, 4);
}

#[test]
fn texel_counts_per_filter() {
    let t = Texture::checker_default_in(ColorSpace::Linear);
    let fp = isotropic(Vec2::splat(0.3), 2f32.powf(2.5), 512.0);
    let count = |f: Filter| sample(&t, &f.sampler(), &fp).texels;
    assert_eq!(count(Filter::Nearest), 1);
    assert_eq!(count(Filter::Bilinear), 4);
    assert_eq!(count(Filter::NearestMipNearest), 1);
    assert_eq!(count(Filter::BilinearMipNearest), 4);
    assert_eq!(count(Filter::NearestMipLinear), 2);
    assert_eq!(count(Filter::Trilinear), 8);
    let aniso = Footprint {
        duv_dx: fp.duv_dx * 4.0,
        ..fp
    };
    assert_eq!(
        sample(&t, &Filter::Anisotropic(16).sampler(), &aniso).texels,
        4 * 8
    );
}

#[test]
fn filter_names_round_trip() {
    for f in Filter::ALL {
        assert_eq!(f.to_string().parse::<Filter>().unwrap(), f);
    }
    for (gl, f) in [
        ("GL_NEAREST", Filter::Nearest),
        ("linear", Filter::Bilinear),
        ("nearest_mipmap_nearest", Filter::NearestMipNearest),
        ("linear_mipmap_nearest", Filter::BilinearMipNearest),
        ("nearest_mipmap_linear", Filter::NearestMipLinear),
        ("LINEAR_MIPMAP_LINEAR", Filter::Trilinear),
    ] {
        assert_eq!(gl.parse::<Filter>().unwrap(), f);
    }
    assert!("aniso3".parse::<Filter>().is_err());
    assert!("".parse::<Filter>().is_err());
}

#[test]
fn wild_footprints_never_panic() {
    // Tests build with overflow checks: NaN, infinite and huge coordinates and derivatives
    // must give some colour (possibly NaN) without panicking, under every filter and mode.
    let pixels = hashed_pixels(16 * 8, 2654435761);
    let textures = [
        texture_from_fn(5, 3, |x, y| (x + y) as f32),
        // Power-of-two 8-bit textures take the unchecked fast paths.
        rgba8_texture(16, 8, pixels.clone(), ColorSpace::Srgb),
        rgba8_texture(16, 8, pixels, ColorSpace::Linear),
    ];
    let values = [
        0.0f32,
        1e-30,
        0.3,
        -0.7,
        1e9,
        -1e30,
        f32::MAX,
        f32::NAN,
        f32::INFINITY,
        f32::NEG_INFINITY,
    ];
    let mut n = 0;
    for f in Filter::ALL {
        for mode in [
            AddressMode::Repeat,
            AddressMode::MirrorRepeat,
            AddressMode::ClampToEdge,
            AddressMode::ClampToBorder,
        ] {
            let s = SamplerDescriptor {
                address_mode_u: mode,
                address_mode_v: mode,
                ..f.sampler()
            };
            for (i, &u) in values.iter().enumerate() {
                let d = values[(i * 7 + 3) % values.len()];
                let fp = Footprint {
                    uv: Vec2::new(u, -u),
                    duv_dx: Vec2::new(d, 0.1),
                    duv_dy: Vec2::new(0.01, d),
                };
                for t in &textures {
                    let _ = sample(t, &s, &fp);
                    let _ = sample_level(t, &s, fp.uv, d);
                    let other = Footprint {
                        uv: Vec2::new(-u, d),
                        ..fp
                    };
                    let _ = sample_quad(t, &s, &[fp, other, fp, other], 0b1011);
                    n += 1;
                }
            }
        }
    }
    assert_eq!(n, Filter::ALL.len() * 4 * values.len() * textures.len());
}

/// A pseudo-random footprint: uv anywhere (also outside [0, 1]), derivatives from 1/64 to
/// 64 texels of a 64-texel texture in any direction, sometimes degenerate.
fn random_footprint(i: u32) -> Footprint {
    let h = |k: u32| {
        let v = i
            .wrapping_mul(2654435761)
            .wrapping_add(k.wrapping_mul(40503))
            .wrapping_mul(2246822519);
        (v >> 8) as f32 / (1u32 << 24) as f32
    };
    let scale = |k: u32| 2f32.powf(h(k) * 12.0 - 6.0) / 64.0;
    let dir = |k: u32| {
        let a = h(k) * std::f32::consts::TAU;
        Vec2::new(a.cos(), a.sin())
    };
    let mut fp = Footprint {
        uv: Vec2::new(h(1) * 3.0 - 1.0, h(2) * 3.0 - 1.0),
        duv_dx: dir(3) * scale(4),
        duv_dy: dir(5) * scale(6),
    };
    match i % 17 {
        0 => fp.duv_dx = Vec2::ZERO,
        1 => fp.duv_dy = Vec2::ZERO,
        2 => fp.duv_dx = Vec2::new(f32::NAN, 0.0),
        _ => {}
    }
    fp
}

#[test]
fn quad_lookups_equal_single_lookups_bit_for_bit() {
    // The renderer shades quads with `sample_quad`; it must give exactly what `sample`
    // gives lane by lane, for every filter, format and address mode, masked lanes zero.
    let pixels: Vec<[u8; 4]> = (0..64 * 64u32)
        .map(|i| {
            let v = i.wrapping_mul(2654435761).to_le_bytes();
            [v[3], v[2], v[1], 200 | v[0]]
        })
        .collect();
    let textures = [
        rgba8_texture(64, 64, pixels.clone(), ColorSpace::Srgb),
        rgba8_texture(64, 64, pixels.clone(), ColorSpace::Linear),
        texture_from_fn(64, 64, |x, y| ((x * 7 + y * 13) % 64) as f32 / 64.0),
        texture_from_fn(48, 40, |x, y| ((x * 3 + y * 5) % 11) as f32 / 11.0),
    ];
    let filters = [
        Filter::Nearest,
        Filter::Bilinear,
        Filter::NearestMipNearest,
        Filter::BilinearMipNearest,
        Filter::NearestMipLinear,
        Filter::Trilinear,
        Filter::Anisotropic(4),
        Filter::Ewa(8),
    ];
    let mut compared = 0;
    for tex in &textures {
        for filter in filters {
            for mode in [
                AddressMode::Repeat,
                AddressMode::MirrorRepeat,
                AddressMode::ClampToBorder,
            ] {
                let s = SamplerDescriptor {
                    address_mode_u: mode,
                    address_mode_v: mode,
                    border_color: [0.25, 0.5, 0.75, 1.0],
                    ..filter.sampler()
                };
                for q in 0..40u32 {
                    let fps: [Footprint; 4] =
                        std::array::from_fn(|l| random_footprint(4 * q + l as u32));
                    let mask = (q % 15 + 1) as u8;
                    let quad = sample_quad(tex, &s, &fps, mask);
                    for l in 0..4 {
                        if mask & (1 << l) == 0 {
                            assert_eq!((quad[l].color, quad[l].texels), (Vec4::ZERO, 0));
                            continue;
                        }
                        let single = sample(tex, &s, &fps[l]);
                        let bits = |v: Vec4| v.to_array().map(f32::to_bits);
                        assert_eq!(
                            (bits(quad[l].color), quad[l].texels, quad[l].lod.to_bits()),
                            (bits(single.color), single.texels, single.lod.to_bits()),
                            "{filter:?} {mode:?} lane {l} of quad {q} at {:?}",
                            fps[l]
                        );
                        compared += 1;
                    }
                }
            }
        }
    }
    assert!(compared > 3000, "{compared} lookups compared");
}

#[test]
fn eight_bit_textures_filter_like_their_float_decoding() {
    // The same image stored as RGBA8 (sRGB and linear) and as the f32 values it decodes
    // to: level 0 holds the same numbers, so magnified and level-0 lookups agree to
    // float rounding; smaller levels differ by the 8-bit rounding of each level only.
    for space in [ColorSpace::Srgb, ColorSpace::Linear] {
        let eight = rgba8_texture(32, 32, hashed_pixels(32 * 32, 2246822519), space);
        let float = Texture::from_level(
            Level::new(32, 32, eight.level(0).texels()).unwrap(),
            space,
            DownsampleFilter::Box,
        );
        assert_eq!(eight.format(), crate::texture::TexelFormat::rgba8(space));
        for filter in [Filter::Bilinear, Filter::Trilinear, Filter::Ewa(16)] {
            for i in 0..500 {
                let fp = random_footprint(i);
                let (a, b) = (
                    sample(&eight, &filter.sampler(), &fp),
                    sample(&float, &filter.sampler(), &fp),
                );
                // 8-bit rounding: half a step of 1/255, times sRGB's steepest slope (~2.3).
                let tolerance = if filter == Filter::Bilinear {
                    1e-6
                } else {
                    0.5 / 255.0 * 2.4
                };
                let diff = (a.color - b.color).abs().max_element();
                assert!(diff <= tolerance, "{space:?} {filter:?} {fp:?}: {diff}");
                assert_eq!(a.texels, b.texels);
            }
        }
    }
}

#[test]
fn repeat_fast_paths_equal_the_general_path_inside_the_texture() {
    // Power-of-two textures under Repeat take dedicated paths (masked addresses, probes and
    // quads side by side, the EWA walk by mask); ClampToEdge takes the general one. Footprints
    // whose texels all lie inside the image read the same texels under both modes, so the
    // results must be the same bits, lookup by lookup and quad by quad.
    let pixels = hashed_pixels(64 * 64, 2246822519);
    let textures = [
        rgba8_texture(64, 64, pixels.clone(), ColorSpace::Srgb),
        rgba8_texture(64, 64, pixels, ColorSpace::Linear),
        texture_from_fn(64, 32, |x, y| ((x * 5 + y * 3) % 17) as f32 / 17.0),
    ];
    let mut compared = 0;
    for tex in &textures {
        for filter in [
            Filter::Bilinear,
            Filter::Trilinear,
            Filter::Anisotropic(16),
            Filter::Ewa(16),
        ] {
            let repeat = filter.sampler();
            let clamp = SamplerDescriptor {
                address_mode_u: AddressMode::ClampToEdge,
                address_mode_v: AddressMode::ClampToEdge,
                ..repeat
            };
            for q in 0..200u32 {
                // Centres in the middle of the texture, footprints up to 1/16 of it, so
                // every texel read (all probes, the EWA ellipse at the chosen levels)
                // stays inside: clamping never engages.
                let fps: [Footprint; 4] = std::array::from_fn(|l| {
                    let mut fp = random_footprint(4 * q + l as u32);
                    fp.uv = Vec2::splat(0.4) + fp.uv.fract() * 0.2;
                    let cap = |d: Vec2| d.clamp_length_max(1.0 / 16.0);
                    fp.duv_dx = cap(fp.duv_dx);
                    fp.duv_dy = cap(fp.duv_dy);
                    fp
                });
                let bits = |s: Sample| (s.color.to_array().map(f32::to_bits), s.texels);
                let (qa, qb) = (
                    sample_quad(tex, &repeat, &fps, 0b1111),
                    sample_quad(tex, &clamp, &fps, 0b1111),
                );
                for l in 0..4 {
                    let (a, b) = (sample(tex, &repeat, &fps[l]), sample(tex, &clamp, &fps[l]));
                    assert_eq!(bits(a), bits(b), "{filter:?} lookup {:?}", fps[l]);
                    assert_eq!(
                        bits(qa[l]),
                        bits(qb[l]),
                        "{filter:?} quad lane {l} {:?}",
                        fps[l]
                    );
                    compared += 1;
                }
            }
        }
    }
    assert_eq!(compared, 3 * 4 * 200 * 4);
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

/// The footprints of a real 2x2 quad: lane l at uv + dx * (l & 1) + dy * (l >> 1), all four
/// sharing the derivatives, so their levels of detail are close and often share a level.
fn quad_footprints(i: u32) -> [Footprint; 4] {
    let base = random_footprint(i);
    std::array::from_fn(|l| Footprint {
        uv: base.uv + base.duv_dx * (l & 1) as f32 + base.duv_dy * (l >> 1) as f32,
        ..base
    })
}

#[test]
fn quads_of_neighbouring_pixels_equal_single_lookups_bit_for_bit() {
    // As `quad_lookups_equal_single_lookups_bit_for_bit`, with the footprints a quad really
    // has (same derivatives, uv one pixel apart), so the side-by-side paths run with lanes
    // blending at different weights; plus lanes with NaN and infinite coordinates.
    let tex = rgba8_texture(64, 64, hashed_pixels(64 * 64, 2246822519), ColorSpace::Srgb);
    let bits = |s: Sample| {
        (
            s.color.to_array().map(f32::to_bits),
            s.texels,
            s.lod.to_bits(),
        )
    };
    for filter in [
        Filter::Bilinear,
        Filter::BilinearMipNearest,
        Filter::Trilinear,
        Filter::Anisotropic(8),
    ] {
        let s = filter.sampler();
        for q in 0..500u32 {
            let mut fps = quad_footprints(q);
            if q % 50 == 7 {
                fps[1].uv = Vec2::new(f32::NAN, 0.5);
                fps[2].uv = Vec2::new(f32::INFINITY, f32::NEG_INFINITY);
            }
            let quad = sample_quad(&tex, &s, &fps, 0b1111);
            for l in 0..4 {
                assert_eq!(
                    bits(quad[l]),
                    bits(sample(&tex, &s, &fps[l])),
                    "{filter:?} quad {q} lane {l}"
                );
            }
        }
    }
}

#[test]
fn four_channel_lane_sums_equal_lane_sums_bit_for_bit() {
    // The horizontal-add version must pair the lanes exactly as `sum_lanes` does; values
    // of mixed magnitudes make any other order round differently.
    for i in 0..200u32 {
        let v: [wide::f32x8; 4] = std::array::from_fn(|c| {
            wide::f32x8::from(std::array::from_fn::<f32, 8, _>(|k| {
                let h = (i * 97 + c as u32 * 31 + k as u32 * 7).wrapping_mul(2_654_435_761);
                (h >> 8) as f32 * 10f32.powi((h % 9) as i32 - 4)
            }))
        });
        let got = simd::sum_lanes4(v);
        for c in 0..4 {
            assert_eq!(
                got[c].to_bits(),
                simd::sum_lanes(v[c]).to_bits(),
                "case {i}, channel {c}"
            );
        }
    }
}

#[test]
fn ewa_weights_clamp_every_lane_to_the_table() {
    // Lanes inside the ellipse with r2 rounded below zero (an unvalidated sampler with a
    // huge anisotropy clamp gets down to about -2) must read the table's first entry, not
    // memory before it; lanes outside weigh zero.
    use wide::{f32x8, CmpLt};
    let table = ewa::weight_table();
    let r2 = f32x8::from([-2.0, -1.0, -0.01, 0.0, 0.5, 0.999_999, 5.0, f32::NAN]);
    let inside = r2.cmp_lt(f32x8::ONE);
    let w = ewa::weights(table, r2, inside).to_array();
    let expect = [
        table[0], table[0], table[0], table[0], table[64], table[127], 0.0, 0.0,
    ];
    assert_eq!(w.map(f32::to_bits), expect.map(f32::to_bits));
    // And a lookup through such a sampler stays finite and in range.
    let t = Texture::checker_default_in(ColorSpace::Linear);
    let s = SamplerDescriptor {
        ewa: true,
        anisotropy_clamp: u16::MAX,
        lod_max_clamp: 0.0,
        ..SamplerDescriptor::default()
    };
    let fp = Footprint {
        uv: Vec2::splat(0.3),
        duv_dx: Vec2::new(9679.692, 3704.847) / 512.0,
        duv_dy: Vec2::new(6193.03, 2370.349) / 512.0,
    };
    let c = sample(&t, &s, &fp).color;
    assert!(
        c.is_finite() && c.min_element() >= 0.0 && c.max_element() <= 1.0 + 1e-6,
        "{c}"
    );
}
