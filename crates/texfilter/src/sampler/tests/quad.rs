//! The quad and SIMD paths against the single lookups and the scalar paths they must equal
//! bit for bit: `sample_quad` lane by lane, the `Repeat` fast paths against the general
//! ones, and `simd`'s bilinear lookups and lane sums against their scalar forms.
//!
//! Why this file is long (~890 lines): every test here holds a fast path to the scalar
//! path bit for bit over the same classes of input (NaN, infinities, huge coordinates,
//! every level); together they are the one place that says which fast path exists and what
//! it must equal.

use glam::{Vec2, Vec4};

use super::{
    hashed_pixels, quad_footprints, random_footprint, rgba8_texture, sample_bits, texture_from_fn,
};
use crate::color::ColorSpace;
use crate::sampler::format::{with_format, TexelRead};
use crate::sampler::{
    level, sample, sample_quad, simd, AddressMode, Filter, FilterMode, Footprint, MipmapFilter,
    Sample, SamplerDescriptor,
};
#[cfg(target_arch = "x86_64")]
use crate::texture::TexelFormat;
use crate::texture::Texture;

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
        Filter::EwaPbrt(8),
        Filter::Feline(4),
        // Feline's quad path works out the four lanes' ellipses together.
        Filter::Feline(16),
    ];
    // [magnified, minified] lanes compared, per filter.
    let mut seen = [[false; 2]; 11];
    for tex in &textures {
        for (i, filter) in filters.into_iter().enumerate() {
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
                        seen[i][(single.lod > 0.0) as usize] = true;
                    }
                }
            }
        }
    }
    // Both sides of every mipmapped filter's level choice were compared (a level of detail
    // stuck at 0 would pass the comparisons above, the same in both paths).
    for (i, filter) in filters.into_iter().enumerate() {
        let mipmapped = filter.sampler().mipmap_filter != MipmapFilter::None;
        assert_eq!(
            seen[i],
            [true, mipmapped],
            "{filter}: [magnified, minified]"
        );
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
            // The comparison means something only if the two modes take different paths:
            // the fast ones under Repeat (every level power-of-two), the general ones else.
            assert!(simd::applies(tex, &repeat), "{filter}: fast path");
            assert!(!simd::applies(tex, &clamp), "{filter}: general path");
            for level in 0..tex.level_count() {
                assert!(simd::applies_to_level(tex.level(level), &repeat));
                assert!(!simd::applies_to_level(tex.level(level), &clamp));
            }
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
                }
            }
        }
    }
}

#[test]
fn quads_of_neighbouring_pixels_equal_single_lookups_bit_for_bit() {
    // As `quad_lookups_equal_single_lookups_bit_for_bit`, with the footprints a quad really
    // has (same derivatives, uv one pixel apart), so the side-by-side paths run with lanes
    // blending at different weights; plus lanes with NaN and infinite coordinates.
    let tex = rgba8_texture(64, 64, hashed_pixels(64 * 64, 2246822519), ColorSpace::Srgb);
    for filter in [
        Filter::Bilinear,
        Filter::NearestMipNearest,
        Filter::BilinearMipNearest,
        Filter::NearestMipLinear,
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
                    sample_bits(quad[l]),
                    sample_bits(sample(&tex, &s, &fps[l])),
                    "{filter:?} quad {q} lane {l}"
                );
            }
        }
    }
}

#[test]
fn level_choices_at_exact_halves_and_integers_equal_single_lookups_bit_for_bit() {
    // The vector level choices at the edges where they round: lambda exactly k (trilinear's
    // floor, no blend) and exactly k + 1/2 (the nearest-level modes round halves down, to
    // level k). Random footprints almost never land there. rho^2 is a power of two: both
    // derivatives 2^k texels along u, and along v as well for the halves.
    let tex = rgba8_texture(
        64,
        64,
        hashed_pixels(64 * 64, 2654435761),
        ColorSpace::Linear,
    );
    for filter in [
        Filter::NearestMipNearest,
        Filter::BilinearMipNearest,
        Filter::NearestMipLinear,
        Filter::Trilinear,
    ] {
        let s = filter.sampler();
        for k in 0..6 {
            for half in [false, true] {
                let d = (1u32 << k) as f32 / 64.0;
                let duv = Vec2::new(d, if half { d } else { 0.0 });
                let fps: [Footprint; 4] = std::array::from_fn(|l| Footprint {
                    uv: Vec2::new(0.3 + 0.11 * l as f32, 0.7 - 0.05 * l as f32),
                    duv_dx: duv,
                    duv_dy: duv.perp(),
                });
                let quad = sample_quad(&tex, &s, &fps, 0b1111);
                for l in 0..4 {
                    let single = sample(&tex, &s, &fps[l]);
                    assert_eq!(
                        sample_bits(quad[l]),
                        sample_bits(single),
                        "{filter} lambda {k}{} lane {l}",
                        if half { ".5" } else { "" }
                    );
                    // The expected lod, from the rules themselves.
                    let lambda = k as f32 + if half { 0.5 } else { 0.0 };
                    let nearest = s.mipmap_filter == MipmapFilter::Nearest;
                    let want = if nearest { k as f32 } else { lambda };
                    assert_eq!(single.lod, want, "{filter} lambda {lambda}");
                }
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
fn simd_bilinear_lookups_equal_the_scalar_bilinear_bit_for_bit() {
    // `simd::bilinear4` (four lookups side by side, SoA) and `RepeatLevel::corners8` with
    // `bilinear_at` (eight lookups' geometry at once, then each lookup's texels) against the
    // scalar bilinear lookup of `level::filter`, in every level of power-of-two textures
    // under Repeat: the same texels and the same lerps, so the same bits. Coordinates far
    // outside [0, 1], NaN and infinite ones included.
    let pixels = hashed_pixels(64 * 64, 2_654_435_761);
    let textures = [
        rgba8_texture(64, 64, pixels.clone(), ColorSpace::Srgb),
        rgba8_texture(64, 64, pixels, ColorSpace::Linear),
        texture_from_fn(64, 32, |x, y| ((x * 5 + y * 3) % 17) as f32 / 17.0),
        texture_from_fn(8, 128, |x, y| ((x * 3 + y * 7) % 13) as f32 / 13.0),
    ];
    let s = Filter::Bilinear.sampler();
    let coordinate = |i: u32| match i % 29 {
        0 => f32::NAN,
        1 => f32::INFINITY,
        2 => f32::NEG_INFINITY,
        3 => 1e9,
        4 => -3e7,
        _ => (i.wrapping_mul(2_654_435_761) >> 8) as f32 / (1u32 << 24) as f32 * 7.0 - 3.0,
    };
    let bits = |c: Vec4| c.to_array().map(f32::to_bits);
    for tex in &textures {
        assert!(simd::applies(tex, &s));
        for level in 0..tex.level_count() {
            let l = tex.level(level);
            let repeat = simd::RepeatLevel::new(l);
            for q in 0..200u32 {
                let u: [f32; 8] = std::array::from_fn(|k| coordinate(8 * q + k as u32));
                let v: [f32; 8] = std::array::from_fn(|k| coordinate(8 * q + k as u32 + 13));
                with_format!(tex, f => {
                    let scalar: [Vec4; 8] = std::array::from_fn(|k| {
                        level::filter(l, f, &s, FilterMode::Linear, Vec2::new(u[k], v[k])).0
                    });
                    let four = [0, 4].map(|o| {
                        let (u4, v4) = (Vec4::from_slice(&u[o..]), Vec4::from_slice(&v[o..]));
                        simd::colors(&simd::bilinear4(l, f, u4, v4))
                    });
                    let corners = repeat.corners8(wide::f32x8::from(u), wide::f32x8::from(v));
                    for k in 0..8 {
                        let at = (level, u[k], v[k]);
                        assert_eq!(bits(four[k / 4][k % 4]), bits(scalar[k]), "bilinear4 {at:?}");
                        let eight = repeat.bilinear_at(f, &corners, k);
                        assert_eq!(bits(eight), bits(scalar[k]), "corners8 {at:?}");
                    }
                });
            }
        }
    }
}

#[cfg(target_arch = "x86_64")]
#[test]
fn two_level_gathers_equal_the_scalar_bilinear_bit_for_bit() {
    // `simd::bilinear4_two_levels` (a quad's lanes in two levels, eight AVX2 lanes, whole
    // RGBA8 words gathered) against the scalar bilinear lookup of `level::filter` in each
    // level, for linear 8-bit textures, square and oblong, every pair of adjacent levels
    // and the one-level form (whose second result is zeros, unused); coordinates far outside [0, 1],
    // NaN and infinite ones included. Float and sRGB textures are not served (`None`).
    // Two levels take 64-bit gathers of adjacent texel pairs unless a lane's left column is
    // its level's last: the large levels take them for most quads, levels 1 to 4 wide for
    // few (swapping two corners of the pair path, or taking it at the last column, fails
    // here).
    let textures = [
        rgba8_texture(
            64,
            64,
            hashed_pixels(64 * 64, 2_654_435_761),
            ColorSpace::Linear,
        ),
        rgba8_texture(64, 64, hashed_pixels(64 * 64, 40_503), ColorSpace::Linear),
        rgba8_texture(
            128,
            8,
            hashed_pixels(128 * 8, 2_246_822_519),
            ColorSpace::Linear,
        ),
        rgba8_texture(
            4,
            32,
            hashed_pixels(4 * 32, 3_266_489_917),
            ColorSpace::Linear,
        ),
    ];
    let s = Filter::Bilinear.sampler();
    let coordinate = |i: u32| match i % 31 {
        0 => f32::NAN,
        1 => f32::INFINITY,
        2 => f32::NEG_INFINITY,
        3 => 1e9,
        4 => -3e7,
        5 => -0.0,
        _ => (i.wrapping_mul(2_654_435_761) >> 8) as f32 / (1u32 << 24) as f32 * 7.0 - 3.0,
    };
    let bits = |c: Vec4| c.to_array().map(f32::to_bits);
    // (Every x86-64-v3 CPU has AVX2; the test runs the kernel whatever the dispatch chose.)
    assert!(std::is_x86_feature_detected!("avx2"));
    for tex in &textures {
        for hi in 0..tex.level_count() {
            let lo = (hi + 1 < tex.level_count()).then_some(hi + 1);
            for q in 0..300u32 {
                let u: [f32; 4] = std::array::from_fn(|k| coordinate(4 * q + k as u32));
                let v: [f32; 4] = std::array::from_fn(|k| coordinate(4 * q + k as u32 + 17));
                let (u4, v4) = (Vec4::from_array(u), Vec4::from_array(v));
                for second in [lo, None] {
                    let served = simd::bilinear4_two_levels::<false>(
                        tex.level(hi),
                        second.map(|l| tex.level(l)),
                        u4,
                        v4,
                    );
                    // The baseline code (TEXFILTER_DISPATCH=portable) declines; the v3
                    // code serves 8-bit textures.
                    assert_eq!(served.is_some(), crate::cpu::has_v3());
                    // The kernel itself, whatever the dispatch chose (the CPU has AVX2:
                    // asserted above the loop).
                    // SAFETY: the CPU has AVX2.
                    let (a, b) = unsafe {
                        simd::bilinear4_two_levels_avx2(
                            tex.level(hi),
                            second.map(|l| tex.level(l)),
                            u4,
                            v4,
                        )
                    };
                    let (a, b) = (simd::colors(&a), simd::colors(&b));
                    with_format!(tex, f => {
                        for k in 0..4 {
                            let uv = Vec2::new(u[k], v[k]);
                            let at = (hi, second, u[k], v[k]);
                            let want = level::filter(tex.level(hi), f, &s, FilterMode::Linear, uv).0;
                            assert_eq!(bits(a[k]), bits(want), "finer level {at:?}");
                            // (Without a coarser level the second result is unused.)
                            if let Some(l) = second {
                                let want =
                                    level::filter(tex.level(l), f, &s, FilterMode::Linear, uv).0;
                                assert_eq!(bits(b[k]), bits(want), "coarser level {at:?}");
                            }
                        }
                    });
                }
            }
        }
    }
    let float = texture_from_fn(16, 16, |x, y| (x + y) as f32 / 32.0);
    assert!(
        simd::bilinear4_two_levels::<false>(float.level(0), None, Vec4::ZERO, Vec4::ZERO).is_none()
    );
    let srgb = rgba8_texture(8, 8, hashed_pixels(64, 7), ColorSpace::Srgb);
    assert!(
        simd::bilinear4_two_levels::<false>(srgb.level(0), None, Vec4::ZERO, Vec4::ZERO).is_none()
    );
}

/// Values of every float class (NaN of both signs, infinities, zeros of both signs,
/// subnormal, normal, the largest), for the lane-wise helpers.
const EVERY_CLASS: [f32; 12] = [
    f32::NAN,
    -f32::NAN,
    f32::INFINITY,
    f32::NEG_INFINITY,
    0.0,
    -0.0,
    1.0e-40,
    1.0,
    -1.0,
    3.5,
    -7.25,
    f32::MAX,
];

/// The same bits, or both NaN (a NaN's payload is not part of what the helpers promise:
/// the lookups only test for NaN).
fn same_value(a: f32, b: f32) -> bool {
    a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan())
}

#[test]
fn max_lanes_is_f32_max_lane_by_lane() {
    for &a in &EVERY_CLASS {
        for b in EVERY_CLASS.chunks(4) {
            let got = simd::max_lanes(Vec4::splat(a), Vec4::from_slice(b)).to_array();
            for k in 0..4 {
                let want = a.max(b[k]);
                // f32::max may give either zero for +0 and -0; the lookups never ask
                // (their lengths squared are never -0).
                if a == 0.0 && b[k] == 0.0 {
                    assert_eq!(got[k], 0.0);
                    continue;
                }
                assert!(
                    same_value(got[k], want),
                    "max({a}, {}) = {} not {want}",
                    b[k],
                    got[k]
                );
            }
            // And the other way round.
            let got = simd::max_lanes(Vec4::from_slice(b), Vec4::splat(a)).to_array();
            for k in 0..4 {
                if a == 0.0 && b[k] == 0.0 {
                    continue;
                }
                assert!(
                    same_value(got[k], b[k].max(a)),
                    "max({}, {a}) = {}",
                    b[k],
                    got[k]
                );
            }
        }
    }
}

#[test]
fn lane_mask_sets_the_lanes_of_the_mask() {
    for mask in 0..16u8 {
        let got = simd::lane_mask(mask).bitmask() as u8;
        assert_eq!(got, mask);
    }
}

#[test]
fn four_lambdas_are_biased_and_clamped_as_one() {
    use crate::sampler::lod::{bias_and_clamp, bias_and_clamp4};
    let samplers = [
        SamplerDescriptor::default(),
        SamplerDescriptor {
            lod_bias: 1.5,
            lod_min_clamp: 0.5,
            lod_max_clamp: 3.0,
            ..SamplerDescriptor::default()
        },
        SamplerDescriptor {
            lod_bias: -2.0,
            lod_min_clamp: -1.0,
            lod_max_clamp: -1.0,
            ..SamplerDescriptor::default()
        },
        SamplerDescriptor {
            lod_bias: 0.25,
            lod_min_clamp: f32::NEG_INFINITY,
            lod_max_clamp: f32::INFINITY,
            ..SamplerDescriptor::default()
        },
    ];
    for s in &samplers {
        s.validate().unwrap();
        for lambdas in EVERY_CLASS.chunks(4) {
            let got = bias_and_clamp4(Vec4::from_slice(lambdas), s).to_array();
            for k in 0..4 {
                let want = bias_and_clamp(lambdas[k], s);
                assert!(
                    same_value(got[k], want),
                    "{s:?} lambda {}: {} not {want}",
                    lambdas[k],
                    got[k]
                );
            }
        }
    }
}

#[test]
fn four_lane_remainders_equal_rem_euclid() {
    // `simd::rem4` (the f64-reciprocal remainder with one correction) against
    // `i32::rem_euclid` for the sides of non-power-of-two levels and their doubles, at the
    // edges of the quotient (multiples of n and their neighbours), the clamped coordinate
    // range (+-2^30) and the i32 limits that NaN and overflow truncate to.
    let sides = [
        1,
        2,
        3,
        5,
        6,
        7,
        12,
        24,
        48,
        96,
        100,
        192,
        384,
        768,
        1000,
        1023,
        1025,
        1536,
        16383,
        65535,
        1 << 20 | 1,
        (1 << 30) - 1,
        i32::MAX,
    ];
    for n in sides {
        let mut values = vec![
            i32::MIN,
            i32::MIN + 1,
            -(1 << 30) - 1,
            -(1 << 30),
            -(1 << 30) + 1,
            -1,
            0,
            1,
            (1 << 30) - 1,
            1 << 30,
            (1 << 30) + 1,
            i32::MAX - 1,
            i32::MAX,
        ];
        // Multiples of n near 0 and near the ends of the range, and their neighbours.
        let top = (i32::MAX / n) as i64;
        for k in [0, 1, 2, 3, top / 2, top - 1, top, top + 1] {
            for d in [-1, 0, 1] {
                for m in [k * n as i64 + d, -k * n as i64 + d] {
                    values.extend(i32::try_from(m));
                }
            }
        }
        values.extend((0..400u32).map(|i| i.wrapping_mul(2_654_435_761) as i32));
        while values.len() % 4 != 0 {
            values.push(0);
        }
        for four in values.chunks(4) {
            let i: [i32; 4] = four.try_into().unwrap();
            let want = i.map(|i| i.rem_euclid(n));
            let side = simd::Side::new(n);
            assert_eq!(simd::rem4::<false>(i, side), want, "{i:?} mod {n}");
            if crate::cpu::has_v3() {
                assert_eq!(simd::rem4::<true>(i, side), want, "{i:?} mod {n}, v3");
            }
        }
    }
}

#[test]
fn four_lane_lookups_on_sides_that_are_not_powers_of_two_equal_the_scalar_ones() {
    // `simd::bilinear4`, `simd::nearest4` and (with AVX2) the two-level gathers, on levels
    // whose sides are not powers of two (wrapped with `simd::rem4`) or only one of which is
    // (where the scalar path clamps both coordinates before it wraps), against
    // `level::filter` under Repeat, bit for bit. Coordinates include those whose texel
    // coordinate lies between 2^30 and 2^31 on a power-of-two side wider than 128 texels,
    // where clamping first changes the texel, and NaN and infinities.
    let textures = [
        rgba8_texture(
            48,
            40,
            hashed_pixels(48 * 40, 2_654_435_761),
            ColorSpace::Linear,
        ),
        rgba8_texture(12, 7, hashed_pixels(12 * 7, 40_503), ColorSpace::Srgb),
        rgba8_texture(
            256,
            3,
            hashed_pixels(256 * 3, 2_246_822_519),
            ColorSpace::Linear,
        ),
        rgba8_texture(
            3,
            512,
            hashed_pixels(3 * 512, 3_266_489_917),
            ColorSpace::Linear,
        ),
        texture_from_fn(24, 5, |x, y| ((x * 5 + y * 3) % 17) as f32 / 17.0),
    ];
    let s = Filter::Bilinear.sampler();
    let wide = |i: u32| {
        // Texel coordinates of 1.25 * 2^30 (and below -2^30) on a 256- or 512-texel side.
        let x = [1.25, -1.25, 1.75, -1.75][(i / 37 % 4) as usize] * (1u64 << 30) as f32;
        x / [256.0, 512.0][(i / 7 % 2) as usize]
    };
    let coordinate = |i: u32| match i % 23 {
        0 => f32::NAN,
        1 => f32::INFINITY,
        2 => f32::NEG_INFINITY,
        3 => 1e9,
        4 => -3e7,
        5 | 6 => wide(i),
        _ => (i.wrapping_mul(2_654_435_761) >> 8) as f32 / (1u32 << 24) as f32 * 7.0 - 3.0,
    };
    let bits = |c: Vec4| c.to_array().map(f32::to_bits);
    let mut levels_seen = 0;
    for tex in &textures {
        assert!(
            !simd::applies(tex, &s),
            "a texture the pow2 paths do not serve"
        );
        assert!(simd::repeats(&s));
        for level in 0..tex.level_count() {
            let l = tex.level(level);
            levels_seen += 1;
            for q in 0..302u32 {
                let u: [f32; 4] = std::array::from_fn(|k| coordinate(4 * q + k as u32));
                let v: [f32; 4] = std::array::from_fn(|k| coordinate(4 * q + k as u32 + 11));
                // Two quads by design, not by chance: every lane well inside both levels
                // (each row's two texels adjacent, the AVX2 kernel's pair gathers, where the
                // levels are wider than a texel), and one lane on the last column (not
                // adjacent: the 32-bit gathers).
                let (u, v) = match q {
                    300 => ([0.25, 0.26, 0.24, 0.3], [0.25, 0.3, 0.26, 0.24]),
                    301 => ([0.25, 0.999, 0.5, 0.3], [0.25, 0.3, 0.26, 0.24]),
                    _ => (u, v),
                };
                let (u4, v4) = (Vec4::from_array(u), Vec4::from_array(v));
                with_format!(tex, f => {
                    let four = simd::colors(&simd::bilinear4(l, f, u4, v4));
                    let nearest = simd::nearest4::<false>(l, u4, v4);
                    // The v3 code's form (its `roundps` floor) where the CPU runs it.
                    if crate::cpu::has_v3() {
                        assert_eq!(simd::nearest4::<true>(l, u4, v4), nearest, "nearest4 v3");
                    }
                    for k in 0..4 {
                        let (uv, at) = (Vec2::new(u[k], v[k]), (level, u[k], v[k]));
                        let want = level::filter(l, f, &s, FilterMode::Linear, uv).0;
                        assert_eq!(bits(four[k]), bits(want), "bilinear4 {at:?}");
                        let want = level::filter(l, f, &s, FilterMode::Nearest, uv).0;
                        let texels = l.width() as usize * l.height() as usize;
                        assert!((nearest[k] as usize) < texels, "nearest4 {at:?}");
                        // SAFETY: in the level (asserted above).
                        let got = unsafe { f.load(l, nearest[k] as usize) };
                        assert_eq!(bits(got), bits(want), "nearest4 {at:?}");
                    }
                });
                #[cfg(target_arch = "x86_64")]
                if std::is_x86_feature_detected!("avx2") && tex.format() == TexelFormat::Rgba8Unorm
                {
                    // Both forms: with the next level (if any) and alone, for every level
                    // (sides that are not powers of two take `corner_indices4`).
                    let next = (level + 1 < tex.level_count()).then(|| tex.level(level + 1));
                    for second in [next, None] {
                        // SAFETY: the CPU has AVX2 (just checked).
                        let (a, b) = unsafe { simd::bilinear4_two_levels_avx2(l, second, u4, v4) };
                        let (a, b) = (simd::colors(&a), simd::colors(&b));
                        with_format!(tex, f => {
                            for k in 0..4 {
                                let (uv, at) = (Vec2::new(u[k], v[k]), (level, u[k], v[k]));
                                let want = level::filter(l, f, &s, FilterMode::Linear, uv).0;
                                assert_eq!(bits(a[k]), bits(want), "finer level {at:?}");
                                if let Some(c) = second {
                                    let want = level::filter(c, f, &s, FilterMode::Linear, uv).0;
                                    assert_eq!(bits(b[k]), bits(want), "coarser level {at:?}");
                                }
                            }
                        });
                    }
                }
            }
        }
    }
    assert!(levels_seen > 20);
}

#[test]
fn the_v3_floor_is_glams_floor_bit_for_bit() {
    // `simd::floor4::<true>` (one `roundps` and +0.0) must give glam's baseline floor
    // exactly: signed zeros, halves, whole numbers on both sides, the 2^23 boundary,
    // infinities, NaN and random values of every magnitude.
    if !crate::cpu::has_v3() {
        return; // only the baseline form runs on this CPU, and it is glam's own
    }
    let mut values = vec![0.0f32, -0.0, 0.5, -0.5, 1.0, -1.0, 2.5, -2.5, f32::INFINITY];
    values.extend([
        f32::NEG_INFINITY,
        f32::NAN,
        f32::MIN_POSITIVE,
        -f32::MIN_POSITIVE,
    ]);
    for p in [8_388_607.0f32, 8_388_608.0, 8_388_609.0, 16_777_216.0, 3e9] {
        for v in [
            p,
            -p,
            f32::from_bits(p.to_bits() - 1),
            -f32::from_bits(p.to_bits() + 1),
        ] {
            values.push(v);
            values.push(v + 0.5);
        }
    }
    let mut seed = 7u32;
    for _ in 0..100_000 {
        seed = seed.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
        values.push(f32::from_bits(seed));
    }
    for chunk in values.chunks_exact(4) {
        let v = Vec4::from_slice(chunk);
        let (got, want) = (simd::floor4::<true>(v), v.floor());
        for k in 0..4 {
            let (g, w) = (got[k], want[k]);
            assert!(
                g.to_bits() == w.to_bits() || (g.is_nan() && w.is_nan()),
                "floor of {} ({:#x}): {g} against glam's {w}",
                chunk[k],
                chunk[k].to_bits()
            );
        }
    }
}

/// The hot lookups' tests' textures: 8-bit linear, one with power-of-two sides and one
/// without.
fn hot_textures() -> [Texture; 2] {
    [
        rgba8_texture(
            64,
            64,
            hashed_pixels(64 * 64, 2654435761),
            ColorSpace::Linear,
        ),
        rgba8_texture(48, 20, hashed_pixels(48 * 20, 40503), ColorSpace::Linear),
    ]
}

#[test]
fn hot_lookups_equal_the_quad_lookups_bit_for_bit() {
    // `sample_quad_hot` (the tile loop's hot stages), with `V3` false and, where the CPU has
    // AVX2, true, must give `sample_quad`'s colours and texel counts in every masked lane:
    // the filters it serves, on 8-bit linear textures with power-of-two and other sides,
    // over random quads of every scale and every mask.
    use crate::sampler::{sample_quad_hot, HotLookup, QuadFootprints, ShortMethod};
    let textures = hot_textures();
    let filters = [
        (Filter::Nearest, HotLookup::Nearest),
        (Filter::Bilinear, HotLookup::Bilinear),
        (Filter::Trilinear, HotLookup::Isotropic),
        (Filter::BilinearMipNearest, HotLookup::Isotropic),
        (Filter::NearestMipLinear, HotLookup::Isotropic),
        (Filter::NearestMipNearest, HotLookup::Isotropic),
    ];
    let bits = |c: Vec4| c.to_array().map(f32::to_bits);
    let mut compared = 0;
    for tex in &textures {
        for (filter, lookup) in filters {
            let s = filter.sampler();
            assert_eq!(
                HotLookup::of(tex, ShortMethod::of(&s)),
                Some(lookup),
                "{filter}"
            );
            for q in 0..400u32 {
                let footprints = quad_footprints(q);
                let quad = QuadFootprints::from_lanes(&footprints);
                let mask = [0b1111, 0b0110, 0b1000, 0b1011][q as usize % 4];
                let want = sample_quad(tex, &s, &footprints, mask);
                macro_rules! hot {
                    ($v3:expr) => {
                        match lookup {
                            HotLookup::Nearest => {
                                sample_quad_hot::<{ HotLookup::NEAREST }, $v3>(tex, &s, &quad, mask)
                            }
                            HotLookup::Bilinear => sample_quad_hot::<{ HotLookup::BILINEAR }, $v3>(
                                tex, &s, &quad, mask,
                            ),
                            HotLookup::Isotropic => {
                                sample_quad_hot::<{ HotLookup::ISOTROPIC }, $v3>(
                                    tex, &s, &quad, mask,
                                )
                            }
                        }
                    };
                }
                let mut got = vec![("baseline", hot!(false))];
                if crate::cpu::has_v3() {
                    got.push(("v3", hot!(true)));
                }
                for (level, got) in got {
                    for l in (0..4).filter(|l| mask & (1 << l) != 0) {
                        let at = (filter, level, q, l);
                        assert_eq!(bits(got.colors[l]), bits(want[l].color), "colour {at:?}");
                        assert_eq!(got.texels[l], want[l].texels, "texels {at:?}");
                        compared += 1;
                    }
                }
            }
        }
    }
    assert!(compared > 2 * 6 * 400 * 2, "{compared} lanes compared");
}

#[test]
fn hot_pairs_equal_two_hot_lookups_bit_for_bit() {
    // `sample_quad_hot_pair` (two quads at once, the tile loop's pairs: the mip modes stage
    // by stage, bilinear in one pass of the AVX2 kernel) must give what `sample_quad_hot`
    // gives for each quad alone, in every masked lane: random quads of every scale (pairs
    // whose lanes share a level and pairs whose do not, which take the lane-by-lane path;
    // pairs of quads that share their levels, which one-level pairs read in one pass),
    // every mask, textures with power-of-two and other sides, both code levels where the
    // CPU has AVX2.
    use crate::sampler::{sample_quad_hot, sample_quad_hot_pair, HotLookup, QuadFootprints};
    let textures = hot_textures();
    let bits = |c: Vec4| c.to_array().map(f32::to_bits);
    let masks = [0b1111, 0b0110, 0b1000, 0b1011, 0b1111];
    let mut compared = 0;
    const ISO: u8 = HotLookup::ISOTROPIC;
    const BIL: u8 = HotLookup::BILINEAR;
    macro_rules! runs {
        ($lookup:expr, $tex:expr, $s:expr, $quads:expr, $masks:expr) => {{
            let (tex, s, quads, m) = ($tex, $s, $quads, $masks);
            let mut runs = vec![(
                sample_quad_hot_pair::<{ $lookup }, false>(tex, s, [&quads[0], &quads[1]], m),
                [0, 1].map(|k| sample_quad_hot::<{ $lookup }, false>(tex, s, &quads[k], m[k])),
            )];
            if crate::cpu::has_v3() {
                runs.push((
                    sample_quad_hot_pair::<{ $lookup }, true>(tex, s, [&quads[0], &quads[1]], m),
                    [0, 1].map(|k| sample_quad_hot::<{ $lookup }, true>(tex, s, &quads[k], m[k])),
                ));
            }
            runs
        }};
    }
    for tex in &textures {
        for filter in [
            Filter::Bilinear,
            Filter::Trilinear,
            Filter::BilinearMipNearest,
            Filter::NearestMipLinear,
            Filter::NearestMipNearest,
        ] {
            let s = filter.sampler();
            for q in 0..300u32 {
                let mut quads =
                    [q, q + 1000].map(|k| QuadFootprints::from_lanes(&quad_footprints(k)));
                if q % 3 == 0 {
                    // A neighbour of the same scale: the same derivatives, so the same
                    // levels and blends (the mip-nearest modes' and magnified trilinear
                    // pairs, one pass of the AVX2 kernel for both quads).
                    quads[1] = QuadFootprints {
                        u: quads[0].u + Vec4::splat(0.371),
                        v: quads[0].v - Vec4::splat(0.113),
                        ..quads[0]
                    };
                }
                if q % 7 == 1 {
                    // Lanes whose rho^2 is NaN, zero or infinite, in either quad of the
                    // pair: their log2 takes `f32::log2` (NaN magnifies; the fast log2's
                    // bit tricks would give some 128 for it).
                    let odd = Vec4::new(f32::NAN, 0.0, f32::INFINITY, 0.25);
                    quads[q as usize % 2] = QuadFootprints {
                        du_dx: odd,
                        dv_dx: odd,
                        du_dy: odd,
                        dv_dy: odd,
                        ..quads[q as usize % 2]
                    };
                }
                let pair_masks = [masks[q as usize % 5], masks[(q as usize / 5) % 5]];
                let runs = if filter == Filter::Bilinear {
                    runs!(BIL, tex, &s, &quads, pair_masks)
                } else {
                    runs!(ISO, tex, &s, &quads, pair_masks)
                };
                for (pair, alone) in &runs {
                    for k in 0..2 {
                        for l in (0..4).filter(|l| pair_masks[k] & (1 << l) != 0) {
                            let at = (filter, q, k, l);
                            let (p, a) = (&pair[k], &alone[k]);
                            assert_eq!(bits(p.colors[l]), bits(a.colors[l]), "{at:?}");
                            assert_eq!(p.texels[l], a.texels[l], "texels {at:?}");
                            assert_eq!(p.lods[l].to_bits(), a.lods[l].to_bits(), "{at:?}");
                            compared += 1;
                        }
                    }
                }
            }
        }
    }
    assert!(compared > 2 * 5 * 300 * 2 * 2, "{compared} lanes compared");
}
