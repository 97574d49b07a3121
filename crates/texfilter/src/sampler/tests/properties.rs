//! Properties of every filter: constants stay constant, results stay in range, repeat is
//! periodic, the cost of each filter, the names, wild input, 8-bit against float textures;
//! and which method each sampler state selects.

use glam::{Vec2, Vec4};

use super::{
    footprints, hashed_pixels, isotropic_footprint, random_footprint, rgba8_texture,
    texture_from_fn, ADDRESS_MODES,
};
use crate::color::ColorSpace;
use crate::sampler::descriptor::NO_SAMPLE;
use crate::sampler::{
    sample, sample_level, sample_quad, AddressMode, Filter, FilterMode, Footprint, LodFormula,
    Method, MipmapFilter, Sample, SamplerDescriptor,
};
use crate::texture::{DownsampleFilter, Level, Texture};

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
fn texel_counts_per_filter() {
    let t = Texture::checker_default_in(ColorSpace::Linear);
    let fp = isotropic_footprint(Vec2::splat(0.3), 2f32.powf(2.5), 512.0);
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
fn wild_footprints_never_panic_and_stay_bounded() {
    // Tests build with overflow checks: NaN, infinite and huge coordinates and derivatives
    // must give some colour (possibly NaN) without panicking, under every filter and mode;
    // the work stays bounded (at most 2 levels of 4 texels a probe, at most `anisotropy_clamp`
    // probes, EWA's axes capped at 2 * clamp + 1 texels a level), and quads still give
    // exactly the single lookups, lanes outside the mask zero.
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
    // Bits, except that every NaN counts as one: a NaN coordinate gives a NaN colour, and
    // which operand's NaN (sign and payload) survives a product depends on the operand
    // order the compiler picks for each path, not on the source. Every NaN encodes to the
    // same byte.
    let canonical = |v: f32| if v.is_nan() { f32::NAN } else { v }.to_bits();
    let bits = |s: Sample| {
        (
            s.color.to_array().map(canonical),
            s.texels,
            canonical(s.lod),
        )
    };
    for f in Filter::ALL {
        let max_texels = match f {
            Filter::Anisotropic(n) => 8 * n as u32,
            // At most a circle of radius sqrt(cap^2 + 1) texels (the axes capped, plus the
            // +1 of reconstruction) in one level, the top one (lower, the minor axis spans
            // 1 to 2 texels and two levels' ellipses hold far fewer); 20 % lattice slack.
            Filter::EwaPbrt(n) => {
                let cap = 2.0 * n as f32 + 1.0;
                (1.2 * std::f32::consts::PI * (cap * cap + 1.0)) as u32
            }
            // The same, the cap widened for the kernel's half-level-finer level (2^0.5),
            // the capped axes then scaled to the pixel filter's radius 1.5.
            Filter::Ewa(n) => {
                let cap = 1.5 * (2.0 * n as f32 + 1.0) * std::f32::consts::SQRT_2;
                (1.2 * std::f32::consts::PI * (cap * cap + 1.0)) as u32
            }
            // At most `anisotropy_clamp` trilinear probes.
            Filter::Feline(n) => 8 * n as u32,
            _ => 8,
        };
        for mode in ADDRESS_MODES {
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
                    let single = sample(t, &s, &fp);
                    assert!(
                        single.texels <= max_texels,
                        "{f} {mode:?} {fp:?}: {single:?}"
                    );
                    let explicit = sample_level(t, &s, fp.uv, d);
                    assert!(explicit.texels <= 8, "{f} {mode:?} lod {d}: {explicit:?}");
                    let other = Footprint {
                        uv: Vec2::new(-u, d),
                        ..fp
                    };
                    let quad = sample_quad(t, &s, &[fp, other, fp, other], 0b1011);
                    assert_eq!(bits(quad[0]), bits(single), "{f} {mode:?} {fp:?}");
                    assert_eq!(bits(quad[1]), bits(sample(t, &s, &other)), "{f} {other:?}");
                    assert_eq!(bits(quad[2]), bits(NO_SAMPLE), "{f}: lane 2 is masked");
                    assert_eq!(bits(quad[3]), bits(quad[1]), "{f} {other:?}");
                }
            }
        }
    }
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
fn each_sampler_state_selects_one_method() {
    let level0 = |filter| Method::Level0 { filter };
    let length = Method::Isotropic {
        formula: LodFormula::Length,
    };
    for (f, method) in [
        (Filter::Nearest, level0(FilterMode::Nearest)),
        (Filter::Bilinear, level0(FilterMode::Linear)),
        (Filter::NearestMipNearest, length),
        (Filter::BilinearMipNearest, length),
        (Filter::NearestMipLinear, length),
        (Filter::Trilinear, length),
        (Filter::Anisotropic(2), Method::Anisotropic { max: 2 }),
        (Filter::Anisotropic(16), Method::Anisotropic { max: 16 }),
        (Filter::Ewa(16), Method::Ewa { max: 16 }),
        (Filter::Ewa(1), Method::Ewa { max: 1 }),
    ] {
        assert_eq!(f.sampler().method(), method, "{f}");
    }
    // Without mipmaps the anisotropy clamp does not apply, and differing magnification and
    // minification filters still need lambda to choose between them.
    let unmipmapped = SamplerDescriptor {
        mipmap_filter: MipmapFilter::None,
        anisotropy_clamp: 16,
        ..SamplerDescriptor::default()
    };
    assert_eq!(unmipmapped.method(), level0(FilterMode::Linear));
    let switching = SamplerDescriptor {
        mag_filter: FilterMode::Nearest,
        lod_formula: LodFormula::MaxAbs,
        ..unmipmapped
    };
    assert_eq!(
        switching.method(),
        Method::Isotropic {
            formula: LodFormula::MaxAbs
        }
    );
    // `ewa` overrides everything else.
    let ewa = SamplerDescriptor {
        ewa: true,
        ..switching
    };
    assert_eq!(ewa.method(), Method::Ewa { max: 16 });
    // And the lookups follow the method: the clamp of an unmipmapped sampler changes nothing.
    let t = Texture::checker_default_in(ColorSpace::Linear);
    let one = SamplerDescriptor {
        anisotropy_clamp: 1,
        ..switching
    };
    for fp in footprints() {
        assert_eq!(sample(&t, &switching, &fp), sample(&t, &one, &fp), "{fp:?}");
    }
}
