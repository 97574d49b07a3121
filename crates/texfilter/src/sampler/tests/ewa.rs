//! Elliptical weighted average: the ellipse, its weights and the texels the walk visits,
//! the eight-lane walk against its scalar reference (pbrt's kernel and the pixel's
//! Gaussian), and which kernel each filter name and the default state choose.

use glam::{Vec2, Vec4};

use super::{footprints, hashed_pixels, rgba8_texture, texture_from_fn, ADDRESS_MODES};
use crate::color::ColorSpace;
use crate::pixel_filter::PixelFilter;
use crate::sampler::{
    ewa, format, sample, AddressMode, EwaKernel, Filter, Footprint, SamplerDescriptor,
};
use crate::texture::Texture;

/// Test ellipse `i`: a centre in [0, 1)^2, an angle, and axes (in texels) of
/// `major.0 + f * major.1` and `minor.0 + g * minor.1` for fractions f, g in [0, 1), each
/// stepped by an irrational amount so that the cases spread.
fn test_ellipse(i: u32, major: (f32, f32), minor: (f32, f32)) -> (Vec2, Vec2, Vec2) {
    let k = i as f32;
    let uv = Vec2::new((k * 0.618_034).fract(), (k * 0.414_214).fract());
    let angle = k * 0.37;
    let (major_len, minor_len) = (
        major.0 + (k * 0.29).fract() * major.1,
        minor.0 + (k * 0.71).fract() * minor.1,
    );
    let direction = Vec2::new(angle.cos(), angle.sin());
    (uv, direction * major_len, direction.perp() * minor_len)
}

#[test]
fn ewa_on_a_linear_ramp_returns_the_ramp_at_the_centre() {
    // A ramp along x and y; its mip levels are the same ramp, so a symmetric filter
    // returns the ramp's value at the sample point.
    let (w, h) = (256u32, 256u32);
    let t = texture_from_fn(w, h, |x, y| {
        (x as f32 + 0.5) / w as f32 + 0.5 * (y as f32 + 0.5) / h as f32
    });
    for filter in [Filter::Ewa(16), Filter::EwaPbrt(16)] {
        ramp_at_the_centre(&t, w, filter);
    }
}

fn ramp_at_the_centre(t: &Texture, w: u32, filter: Filter) {
    let s = SamplerDescriptor {
        address_mode_u: AddressMode::ClampToEdge,
        address_mode_v: AddressMode::ClampToEdge,
        ..filter.sampler()
    };
    for fp in footprints() {
        // Keep the ellipse away from the edges, where clamping breaks the ramp.
        let fp = Footprint {
            uv: Vec2::new(0.43, 0.57),
            duv_dx: fp.duv_dx * 0.25,
            duv_dy: fp.duv_dy * 0.25,
        };
        let expect = fp.uv.x + 0.5 * fp.uv.y;
        let result = sample(t, &s, &fp);
        // Symmetric weights on a discrete texel lattice: the weights' centroid can sit off
        // the centre by a fraction of a texel of the level used, most where the ellipse
        // holds a few texel centres (measured: 0.11 texel for the Gaussian kernel's thin
        // ellipse of about 2 by 1 texels). Allow 0.15 texel: an ellipse centred half a
        // texel off would fail.
        let texel = 2f32.powf(result.lod.ceil()) / w as f32;
        let tolerance = 0.15 * texel * 1.5 + 1e-5;
        assert!(
            (result.color.x - expect).abs() < tolerance,
            "{filter} {fp:?}: {} vs {expect}",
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
    let s = Filter::EwaPbrt(16).sampler();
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
    let s = Filter::EwaPbrt(16).sampler();
    let l = t.level(0);
    let table_weight = |r2: f32| {
        let i = ((r2 * 128.0) as i32).clamp(0, 127) as f32;
        (-2.0 * i / 127.0).exp() - (-2.0f32).exp()
    };
    for i in 0..400u32 {
        let (uv, major, minor) = test_ellipse(i, (1.0, 20.0), (0.2, 3.0));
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
    let s = Filter::EwaPbrt(16).sampler();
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
    // Without the clamp a 1000:1 footprint would cover thousands of texels at its level:
    // a clamp of 1000 (out of `validate`'s range, so never reached here) leaves the minor
    // axis at 2 texels, level 1, and an ellipse 1000 by 1 texels there.
    let loose = SamplerDescriptor {
        anisotropy_clamp: 1000,
        ..s
    };
    let (clamped, unclamped) = (
        sample(&t, &s, &fp(1000.0)).texels,
        sample(&t, &loose, &fp(1000.0)).texels,
    );
    assert!(
        unclamped > 2000 && unclamped > 10 * clamped,
        "{unclamped} texels unclamped, {clamped} clamped"
    );
}

#[test]
fn a_wider_eccentricity_clamp_acts_only_past_the_narrower_one() {
    // `ewa64` differs from `ewa` only where the footprint is more eccentric than 16:1.
    let t = rgba8_texture(
        64,
        64,
        hashed_pixels(64 * 64, 2_654_435_761),
        ColorSpace::Srgb,
    );
    let fp = |ratio: f32| Footprint {
        uv: Vec2::new(0.37, 0.61),
        duv_dx: Vec2::new(1.5 * ratio, 0.4) / 64.0,
        duv_dy: Vec2::new(-0.1, 1.5) / 64.0,
    };
    for kernel in [Filter::Ewa(16), Filter::EwaPbrt(16)] {
        let (s16, s64) = (
            kernel.sampler(),
            SamplerDescriptor {
                anisotropy_clamp: crate::sampler::MAX_EWA_ECCENTRICITY,
                ..kernel.sampler()
            },
        );
        assert!(s64.validate().is_ok());
        for ratio in [1.0, 3.0, 8.0, 12.0] {
            let (a, b) = (sample(&t, &s16, &fp(ratio)), sample(&t, &s64, &fp(ratio)));
            assert_eq!(
                (a.color, a.texels),
                (b.color, b.texels),
                "{kernel} at {ratio}:1"
            );
        }
        // At 40:1 the narrower clamp widens the minor axis; the wider one keeps it, so it
        // reads a longer, thinner ellipse one or two levels finer: more texels.
        let (a, b) = (sample(&t, &s16, &fp(40.0)), sample(&t, &s64, &fp(40.0)));
        assert!(
            a.color != b.color && b.texels > a.texels,
            "{kernel}: {a:?} {b:?}"
        );
    }
}

#[test]
fn ewa_falls_back_to_bilinear_when_magnifying() {
    let t = Texture::checker_default_in(ColorSpace::Linear);
    let fp = Footprint {
        uv: Vec2::new(0.3, 0.6),
        duv_dx: Vec2::new(0.5, 0.2) / 512.0,
        duv_dy: Vec2::new(-0.1, 0.7) / 512.0,
    };
    let b = sample(&t, &Filter::Bilinear.sampler(), &fp);
    for filter in [Filter::Ewa(16), Filter::EwaPbrt(16)] {
        let e = sample(&t, &filter.sampler(), &fp);
        assert_eq!(e, b, "{filter}");
        assert_eq!(e.texels, 4);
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
        ewa_kernel: crate::sampler::EwaKernel::Pbrt,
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

#[test]
fn eight_lane_walk_equals_the_scalar_walk_bit_for_bit() {
    // Every walk path (power-of-two `Repeat` by masks: on an AVX2 CPU the AVX2 walk of
    // `ewa/walk_avx2.rs` for the 8-bit textures, and the `wide` walk in the portable test run and
    // for float textures; any other level or mode texel by texel) against
    // `ewa_sums_scalar`: the same texels, weights and order of
    // additions, so the same bits. Ellipses from under a texel (a walk of one step) to dozens
    // of texels (many rows, rows wider than eight lanes), centred anywhere, some outside
    // the texture so that every address mode wraps, clamps or reads the border.
    let pixels = hashed_pixels(64 * 64, 2_654_435_761);
    // (The oblong 8-bit ones: a swapped column mask or row shift fails here.)
    let textures = [
        rgba8_texture(64, 64, pixels.clone(), ColorSpace::Srgb),
        rgba8_texture(64, 64, pixels.clone(), ColorSpace::Linear),
        rgba8_texture(64, 16, pixels[..64 * 16].to_vec(), ColorSpace::Linear),
        rgba8_texture(16, 64, pixels[..64 * 16].to_vec(), ColorSpace::Srgb),
        texture_from_fn(64, 32, |x, y| ((x * 5 + y * 3) % 17) as f32 / 17.0 - 0.25),
        texture_from_fn(48, 40, |x, y| ((x * 3 + y * 5) % 11) as f32 / 11.0),
    ];
    let (mut fewest, mut most) = (u32::MAX, 0);
    for tex in &textures {
        for mode in ADDRESS_MODES {
            let s = SamplerDescriptor {
                address_mode_u: mode,
                address_mode_v: mode,
                border_color: [0.25, 0.5, 0.75, 1.0],
                ..Filter::EwaPbrt(16).sampler()
            };
            for level in [0, 1, 3] {
                let l = tex.level(level);
                let size = Vec2::new(l.width() as f32, l.height() as f32);
                for i in 0..150u32 {
                    let k = i as f32;
                    let uv = Vec2::new((k * 0.618_034).fract(), (k * 0.414_214).fract()) * 1.6
                        - Vec2::splat(0.3);
                    let angle = k * 0.37;
                    let (major_len, minor_len) = (
                        0.3 + (k * 0.29).fract() * 40.0,
                        0.1 + (k * 0.71).fract() * 12.0,
                    );
                    let major = Vec2::new(angle.cos(), angle.sin()) * major_len / size;
                    let minor = Vec2::new(-angle.sin(), angle.cos()) * minor_len / size;
                    let sums = |walk: &dyn Fn() -> ewa::EwaSums| {
                        let s = walk();
                        (
                            s.weighted.to_array().map(f32::to_bits),
                            s.weight_sum.to_bits(),
                            s.texels,
                        )
                    };
                    let (got, expect) = crate::sampler::format::with_format!(tex, f => (
                        sums(&|| ewa::ewa_sums(l, f, &s, uv, major, minor)),
                        sums(&|| ewa::ewa_sums_scalar(l, f, &s, uv, major, minor)),
                    ));
                    assert_eq!(got, expect, "{mode:?} level {level} case {i}");
                    (fewest, most) = (fewest.min(expect.2), most.max(expect.2));
                }
            }
        }
    }
    assert!(fewest <= 4 && most > 200, "texels: {fewest} to {most}");
}

#[test]
fn gaussian_eight_lane_walk_equals_the_scalar_walk_bit_for_bit() {
    // The Gaussian kernel through the same eight-lane walk as pbrt's: against the scalar
    // reference with the same table and scale.
    let pixels = hashed_pixels(64 * 64, 2_654_435_761);
    let textures = [
        rgba8_texture(64, 64, pixels.clone(), ColorSpace::Srgb),
        texture_from_fn(48, 40, |x, y| ((x * 3 + y * 5) % 11) as f32 / 11.0),
    ];
    for tex in &textures {
        for mode in [AddressMode::Repeat, AddressMode::ClampToBorder] {
            let s = SamplerDescriptor {
                address_mode_u: mode,
                address_mode_v: mode,
                border_color: [0.25, 0.5, 0.75, 1.0],
                ..Filter::Ewa(16).sampler()
            };
            for level in [0, 2] {
                let l = tex.level(level);
                let size = Vec2::new(l.width() as f32, l.height() as f32);
                for i in 0..100u32 {
                    let (uv, major, minor) = test_ellipse(i, (0.3, 30.0), (0.1, 8.0));
                    let (major, minor) = (major / size, minor / size);
                    let kernel = EwaKernel::PixelGaussian;
                    let sums = |s: ewa::EwaSums| {
                        (
                            s.weighted.to_array().map(f32::to_bits),
                            s.weight_sum.to_bits(),
                            s.texels,
                        )
                    };
                    let (got, expect) = crate::sampler::format::with_format!(tex, f => (
                        sums(ewa::ewa_sums_with(l, f, &s, kernel, uv, major, minor)),
                        sums(ewa::ewa_sums_scalar_with(l, f, &s, kernel, uv, major, minor)),
                    ));
                    assert_eq!(got, expect, "{mode:?} level {level} case {i}");
                }
            }
        }
    }
    // The table is the pixel filter's 1D weight at R r pixels.
    let table = ewa::kernel_table(EwaKernel::PixelGaussian);
    assert_eq!(table[0], PixelFilter::Gaussian.weight_1d(0.0));
    assert_eq!(table[table.len() - 1], 0.0);
}

#[test]
fn ewa_defaults_to_the_pixel_gaussian_and_ewa_pbrt_keeps_pbrts_kernel() {
    // The measurements of docs/design.md chose the Gaussian kernel for `ewa` and for a
    // state that names no kernel; `ewa-pbrt` is the kernel `ewa` had before.
    let d = SamplerDescriptor::default();
    assert_eq!((d.ewa_kernel, d.feline), (EwaKernel::PixelGaussian, false));
    for f in Filter::ALL {
        let s = f.sampler();
        assert_eq!(
            s.ewa_kernel == EwaKernel::Pbrt,
            matches!(f, Filter::EwaPbrt(_)),
            "{f}"
        );
        assert_eq!(s.feline, matches!(f, Filter::Feline(_)));
    }
    assert_eq!("ewa-gaussian".parse::<Filter>().unwrap(), Filter::Ewa(16));
    assert_eq!("ewa-gaussian8".parse::<Filter>().unwrap(), Filter::Ewa(8));
    assert_eq!("ewa-pbrt4".parse::<Filter>().unwrap(), Filter::EwaPbrt(4));
    assert_eq!(Filter::EwaPbrt(4).to_string(), "ewa-pbrt4");
    // A state without the field takes the default kernel; either can be named (serde_json
    // comes with the report feature).
    #[cfg(feature = "report")]
    {
        let old: SamplerDescriptor = serde_json::from_str(r#"{"ewa": true}"#).unwrap();
        assert_eq!(
            (old.ewa_kernel, old.feline),
            (EwaKernel::PixelGaussian, false)
        );
        let pbrt: SamplerDescriptor =
            serde_json::from_str(r#"{"ewa": true, "ewa_kernel": "pbrt"}"#).unwrap();
        assert_eq!(pbrt.ewa_kernel, EwaKernel::Pbrt);
    }
}
