//! Four bilinear lookups at once, in SoA form (a vector per colour channel holding four
//! lookups), for the common case: one level of a power-of-two texture addressed with
//! `Repeat`. The four lookups are a quad's lanes, or four probes of an anisotropic lookup.
//!
//! Why: one lookup at a time is a long dependent chain (coordinates, floor, wrap, four
//! loads, three lerps) with little for the core to overlap; four side by side fill the
//! vector units and the load ports. The arithmetic is the scalar [`super::level`] path's,
//! operation for operation (`a * (1 - s) + b * s`, no fused multiply-adds), so results are
//! bit-identical to it (tested in `sampler::tests`).

use glam::{BVec4A, Mat4, Vec4};
use wide::{f32x8, i32x8};

use super::descriptor::{AddressMode, SamplerDescriptor};
use super::format::TexelRead;
use crate::lanes::per_lane;
use crate::texture::{Level, Texture};

/// Four values of each channel: `[r, g, b, a]`, lane i of each the i-th lookup.
pub(super) type Soa = [Vec4; 4];

/// Whether [`bilinear4`] serves this texture and sampler: `Repeat` on both axes and
/// power-of-two sides (so every level is power-of-two and wraps with a mask).
#[inline(always)]
pub(super) fn applies(texture: &Texture, sampler: &SamplerDescriptor) -> bool {
    sampler.address_mode_u == AddressMode::Repeat
        && sampler.address_mode_v == AddressMode::Repeat
        && texture.width().is_power_of_two()
        && texture.height().is_power_of_two()
}

/// [`applies`] for one level.
#[inline(always)]
pub(super) fn applies_to_level(l: &Level, sampler: &SamplerDescriptor) -> bool {
    sampler.address_mode_u == AddressMode::Repeat
        && sampler.address_mode_v == AddressMode::Repeat
        && l.width().is_power_of_two()
        && l.height().is_power_of_two()
}

/// One power-of-two level under `Repeat`, its geometry worked out once for many bilinear
/// lookups (an anisotropic lookup's probes): no address-mode or size checks per lookup.
#[derive(Clone, Copy)]
pub(super) struct RepeatLevel<'a> {
    level: &'a Level,
    width: f32,
    height: f32,
    x_mask: i32,
    y_mask: i32,
    shift: u32,
}

impl<'a> RepeatLevel<'a> {
    /// The level's geometry (the caller checked [`applies`]).
    #[inline(always)]
    pub(super) fn new(level: &'a Level) -> Self {
        let (w, h) = (level.width(), level.height());
        debug_assert!(w.is_power_of_two() && h.is_power_of_two());
        RepeatLevel {
            level,
            width: w as f32,
            height: h as f32,
            x_mask: w as i32 - 1,
            y_mask: h as i32 - 1,
            shift: w.trailing_zeros(),
        }
    }
}

/// The eight lanes' sum, in a fixed order (the same on every target).
#[inline(always)]
pub(super) fn sum_lanes(v: f32x8) -> f32 {
    let l = v.to_array();
    ((l[0] + l[1]) + (l[2] + l[3])) + ((l[4] + l[5]) + (l[6] + l[7]))
}

/// Four channels' lane sums as one colour: [`sum_lanes`] of each, in three horizontal
/// adds in the x86-64-v3 code (whose pairings are exactly `sum_lanes`'s).
#[inline(always)]
pub(super) fn sum_lanes4(v: [f32x8; 4]) -> Vec4 {
    #[cfg(target_arch = "x86_64")]
    if crate::cpu::has_v3() {
        // SAFETY: the CPU has AVX (has_v3); the wide and arch vector types have the same
        // size.
        unsafe {
            use std::arch::x86_64::{
                __m256, _mm256_castps256_ps128, _mm256_extractf128_ps, _mm256_hadd_ps, _mm_add_ps,
            };
            let [r, g, b, a]: [__m256; 4] = std::mem::transmute(v);
            // [r01, r23, g01, g23 | r45, r67, g45, g67], then [r0123, g0123, b0123, a0123 | r4567..].
            let sums = _mm256_hadd_ps(_mm256_hadd_ps(r, g), _mm256_hadd_ps(b, a));
            let low = _mm256_castps256_ps128(sums);
            return Vec4::from(_mm_add_ps(low, _mm256_extractf128_ps::<1>(sums)));
        }
    }
    Vec4::from_array(v.map(sum_lanes))
}

/// Eight bilinear lookups' geometry in one level, worked out side by side: lookup k reads
/// texels `index[c][k]` (corners 00, 10, 01, 11) with weights `s[k]`, `t[k]` (and their
/// complements `1 - s`, `1 - t`).
pub(super) struct Corners8 {
    pub index: [[u32; 8]; 4],
    pub s: [f32; 8],
    pub t: [f32; 8],
    pub one_s: [f32; 8],
    pub one_t: [f32; 8],
}

impl RepeatLevel<'_> {
    /// [`Corners8`] at (u[k], v[k]): the scalar path's coordinate arithmetic
    /// (`level::filter` with `FilterMode::Linear`), lane by lane: the same texels and
    /// weights.
    #[inline(always)]
    pub(super) fn corners8(&self, u: f32x8, v: f32x8) -> Corners8 {
        let x = u * f32x8::splat(self.width) - f32x8::splat(0.5);
        let y = v * f32x8::splat(self.height) - f32x8::splat(0.5);
        let (x0, y0) = (x.floor(), y.floor());
        let (ix, iy) = (to_i32x8(x0), to_i32x8(y0));
        let (x_mask, y_mask) = (i32x8::splat(self.x_mask), i32x8::splat(self.y_mask));
        let one = i32x8::splat(1);
        let (xa, xb) = (ix & x_mask, (ix + one) & x_mask);
        let shift = self.shift as i32;
        let (ra, rb) = ((iy & y_mask) << shift, ((iy + one) & y_mask) << shift);
        // Below 2^31 (levels hold fewer texels: `texture::check_texel_count`).
        let index = |row: i32x8, column: i32x8| (row | column).to_array().map(|i| i as u32);
        let (s, t) = (x - x0, y - y0);
        Corners8 {
            index: [index(ra, xa), index(ra, xb), index(rb, xa), index(rb, xb)],
            s: s.to_array(),
            t: t.to_array(),
            one_s: (f32x8::ONE - s).to_array(),
            one_t: (f32x8::ONE - t).to_array(),
        }
    }

    /// Lookup `k` (below 8) of `corners`, raw units: the scalar path's texels and lerps,
    /// operation for operation (`Vec4::lerp`'s `a * (1 - s) + b * s`, no fused
    /// multiply-adds).
    #[inline(always)]
    pub(super) fn bilinear_at<F: TexelRead>(&self, f: F, corners: &Corners8, k: usize) -> Vec4 {
        let k = k & 7;
        let i = &corners.index;
        let l = self.level;
        // SAFETY: masked coordinates lie in the level.
        let (f00, f10, f01, f11) = unsafe {
            (
                f.load(l, i[0][k] as usize),
                f.load(l, i[1][k] as usize),
                f.load(l, i[2][k] as usize),
                f.load(l, i[3][k] as usize),
            )
        };
        let (s, one_s) = (corners.s[k], corners.one_s[k]);
        let top = f00 * one_s + f10 * s;
        let bottom = f01 * one_s + f11 * s;
        top * corners.one_t[k] + bottom * corners.t[k]
    }
}

/// floor-ed values to i32 as `level::to_i32` does: NaN and out of range to i32::MIN
/// (cvttps2dq, on x86-64 in both the v3 and the baseline code).
#[inline(always)]
fn to_i32x8(x: f32x8) -> i32x8 {
    #[cfg(target_arch = "x86_64")]
    {
        x.fast_trunc_int()
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        i32x8::from(x.to_array().map(|v| to_i32x4(Vec4::splat(v))[0]))
    }
}

/// Bilinear lookups at (u[i], v[i]), i = 0..4, in level `l` (power-of-two, `Repeat`); raw
/// units, SoA.
#[inline(always)]
pub(super) fn bilinear4<F: TexelRead>(l: &Level, f: F, u: Vec4, v: Vec4) -> Soa {
    let (w, h) = (l.width() as i32, l.height() as i32);
    debug_assert!(w.count_ones() == 1 && h.count_ones() == 1);
    // As the scalar path: x = u * width - 1/2, texel centres at integers.
    let x = u * w as f32 - Vec4::splat(0.5);
    let y = v * h as f32 - Vec4::splat(0.5);
    let (x0, y0) = (x.floor(), y.floor());
    let (s, t) = (x - x0, y - y0);
    let (ix, iy) = (to_i32x4(x0), to_i32x4(y0));
    let shift = w.trailing_zeros();
    // (A macro, not a closure: the closure, called four times, stayed out of line,
    // compiled for the baseline: 4 % of the 512-sample reference.)
    macro_rules! corner {
        ($dx:expr, $dy:expr) => {
            per_lane!(|i| {
                let cx = (ix[i].wrapping_add($dx) & (w - 1)) as u32;
                let cy = (iy[i].wrapping_add($dy) & (h - 1)) as u32;
                // Below 2^31 (levels hold fewer texels: `texture::check_texel_count`).
                (cy << shift) | cx
            })
        };
    }
    // SAFETY: masked coordinates lie in [0, w) x [0, h), so every index is in the level.
    let (c00, c10, c01, c11) = unsafe {
        (
            load4(l, f, corner!(0, 0)),
            load4(l, f, corner!(1, 0)),
            load4(l, f, corner!(0, 1)),
            load4(l, f, corner!(1, 1)),
        )
    };
    let (one_s, one_t) = (Vec4::ONE - s, Vec4::ONE - t);
    per_lane!(|c| {
        let top = c00[c] * one_s + c10[c] * s;
        let bottom = c01[c] * one_s + c11[c] * s;
        top * one_t + bottom * t
    })
}

/// [`bilinear4`] of the same four lanes in two levels at once, for linear 8-bit textures:
/// lanes 0..4 of AVX2's eight read `hi`, lanes 4..8 read `lo` (a trilinear quad's two
/// levels); with `lo` `None` the upper lanes read nothing and their half of the result is
/// unspecified. `None` for float and sRGB textures, and where the CPU lacks AVX2
/// ([`crate::cpu::has_v3`]): the caller uses [`bilinear4`].
///
/// Why not sRGB: decoding its colour bytes here takes twelve table gathers of eight lanes,
/// and gathers are slow on AMD's cores: on the development machine's EPYC a 1024x1024 sRGB
/// trilinear frame took 28.5 ms this way against 23.8 ms through [`bilinear4`], which reads
/// the table one channel at a time (2 threads, float target).
///
/// Why: [`bilinear4`] loads its sixteen texels one by one and unpacks each word channel by
/// channel, about 100 instructions per corner; here one gather per level and corner fetches
/// whole RGBA8 words, which are unpacked once for eight lanes. The arithmetic is
/// [`bilinear4`]'s, operation for operation on each lane (coordinates, floor, wrap with a
/// mask, `a * (1 - s) + b * s`), and the raw units are the formats' own (`format.rs`: 0..255
/// floats), so the results are bit-identical
/// (tested against the scalar path in `sampler::tests`).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(super) fn bilinear4_two_levels(
    hi: &Level,
    lo: Option<&Level>,
    u: Vec4,
    v: Vec4,
) -> Option<(Soa, Soa)> {
    use crate::texture::TexelFormat;
    if hi.format() != TexelFormat::Rgba8Unorm || !crate::cpu::has_v3() {
        return None;
    }
    // SAFETY: the CPU has AVX2 (has_v3).
    Some(unsafe { bilinear4_two_levels_avx2(hi, lo, u, v) })
}

/// [`bilinear4_two_levels`]' kernel (an 8-bit level `hi`).
///
/// Its helpers are local macros, not closures: a closure is a function of its own, which
/// the compiler left out of line here, compiled without the v3 features and so with every
/// intrinsic a call ([`crate::cpu`]).
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(super) unsafe fn bilinear4_two_levels_avx2(
    hi: &Level,
    lo: Option<&Level>,
    u: Vec4,
    v: Vec4,
) -> (Soa, Soa) {
    use std::arch::x86_64::*;
    let second = lo.unwrap_or(hi);
    debug_assert_eq!(second.format(), hi.format());
    let (wh, hh) = (hi.width() as i32, hi.height() as i32);
    let (wl, hl) = (second.width() as i32, second.height() as i32);
    debug_assert!([wh, hh, wl, hl].iter().all(|n| n.count_ones() == 1));
    // SAFETY: the CPU has AVX2 (the caller's contract). Every gathered index is a
    // masked coordinate pair of its own level (`(y & (h - 1)) << log2 w | (x & (w - 1))`),
    // below that level's texel count; the glam, array and arch vector types have the same
    // size.
    unsafe {
        // Per-half constants: the low 128 bits for `hi`, the high for `lo`.
        macro_rules! halves_ps {
            ($a:expr, $b:expr) => {
                _mm256_set_m128(_mm_set1_ps($b), _mm_set1_ps($a))
            };
        }
        macro_rules! halves_epi {
            ($a:expr, $b:expr) => {
                _mm256_set_m128i(_mm_set1_epi32($b), _mm_set1_epi32($a))
            };
        }
        let (u, v) = (__m128::from(u), __m128::from(v));
        let (u8, v8) = (_mm256_set_m128(u, u), _mm256_set_m128(v, v));
        let half = _mm256_set1_ps(0.5);
        let x = _mm256_sub_ps(_mm256_mul_ps(u8, halves_ps!(wh as f32, wl as f32)), half);
        let y = _mm256_sub_ps(_mm256_mul_ps(v8, halves_ps!(hh as f32, hl as f32)), half);
        let (x0, y0) = (_mm256_floor_ps(x), _mm256_floor_ps(y));
        let (s, t) = (_mm256_sub_ps(x, x0), _mm256_sub_ps(y, y0));
        // vcvttps2dq: NaN and out of range give i32::MIN, as `to_i32x4`.
        let (ix, iy) = (_mm256_cvttps_epi32(x0), _mm256_cvttps_epi32(y0));
        let one = _mm256_set1_epi32(1);
        let (x_mask, y_mask) = (halves_epi!(wh - 1, wl - 1), halves_epi!(hh - 1, hl - 1));
        let shift = halves_epi!(wh.trailing_zeros() as i32, wl.trailing_zeros() as i32);
        let (xa, xb) = (
            _mm256_and_si256(ix, x_mask),
            _mm256_and_si256(_mm256_add_epi32(ix, one), x_mask),
        );
        let (ra, rb) = (
            _mm256_sllv_epi32(_mm256_and_si256(iy, y_mask), shift),
            _mm256_sllv_epi32(_mm256_and_si256(_mm256_add_epi32(iy, one), y_mask), shift),
        );
        let (hi_base, lo_base) = (
            hi.rgba8_texels().as_ptr() as *const i32,
            second.rgba8_texels().as_ptr() as *const i32,
        );
        macro_rules! gather {
            ($row:expr, $column:expr) => {{
                let idx = _mm256_or_si256($row, $column);
                let low = _mm_i32gather_epi32::<4>(hi_base, _mm256_castsi256_si128(idx));
                let high = if lo.is_some() {
                    _mm_i32gather_epi32::<4>(lo_base, _mm256_extracti128_si256::<1>(idx))
                } else {
                    _mm_setzero_si128()
                };
                _mm256_set_m128i(high, low)
            }};
        }
        let words = [
            gather!(ra, xa),
            gather!(ra, xb),
            gather!(rb, xa),
            gather!(rb, xb),
        ];
        let byte = _mm256_set1_epi32(255);
        // Channel c of eight words in the format's raw units (0..255 floats).
        macro_rules! channel {
            ($w:expr, $c:expr) => {
                _mm256_cvtepi32_ps(_mm256_and_si256(
                    _mm256_srlv_epi32($w, _mm256_set1_epi32(8 * $c)),
                    byte,
                ))
            };
        }
        let one_f = _mm256_set1_ps(1.0);
        let (one_s, one_t) = (_mm256_sub_ps(one_f, s), _mm256_sub_ps(one_f, t));
        macro_rules! lerp {
            ($a:expr, $b:expr, $w_a:expr, $w_b:expr) => {
                _mm256_add_ps(_mm256_mul_ps($a, $w_a), _mm256_mul_ps($b, $w_b))
            };
        }
        let mut hi_soa = [Vec4::ZERO; 4];
        let mut lo_soa = [Vec4::ZERO; 4];
        for c in 0..4 {
            let (c00, c10) = (channel!(words[0], c), channel!(words[1], c));
            let (c01, c11) = (channel!(words[2], c), channel!(words[3], c));
            let top = lerp!(c00, c10, one_s, s);
            let bottom = lerp!(c01, c11, one_s, s);
            let r = lerp!(top, bottom, one_t, t);
            hi_soa[c as usize] = Vec4::from(_mm256_castps256_ps128(r));
            lo_soa[c as usize] = Vec4::from(_mm256_extractf128_ps::<1>(r));
        }
        (hi_soa, lo_soa)
    }
}

/// The texel indices of nearest lookups at (u[i], v[i]), i = 0..4, in level `l`
/// (power-of-two, `Repeat`): `level::filter`'s nearest arithmetic for four lanes at once
/// (x = u * width, floor, clamped to +-2^30 with NaN kept, truncated with NaN to i32::MIN,
/// wrapped with the mask), so the same texels as the scalar path.
#[inline(always)]
pub(super) fn nearest4(l: &Level, u: Vec4, v: Vec4) -> [u32; 4] {
    let (w, h) = (l.width() as i32, l.height() as i32);
    debug_assert!(w.count_ones() == 1 && h.count_ones() == 1);
    let limit = Vec4::splat((1u32 << 30) as f32);
    // max/min with the value second: NaN passes through both, as f32::clamp keeps it.
    let clamp = |t: Vec4| -> Vec4 {
        #[cfg(target_arch = "x86_64")]
        {
            use std::arch::x86_64::{__m128, _mm_max_ps, _mm_min_ps};
            // SAFETY: SSE is part of the x86_64 baseline.
            unsafe {
                let t: __m128 = t.into();
                Vec4::from(_mm_min_ps(limit.into(), _mm_max_ps((-limit).into(), t)))
            }
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            Vec4::from_array(t.to_array().map(|x| x.clamp(-limit.x, limit.x)))
        }
    };
    let ix = to_i32x4(clamp((u * w as f32).floor()));
    let iy = to_i32x4(clamp((v * h as f32).floor()));
    let shift = w.trailing_zeros();
    // Below 2^31 (levels hold fewer texels: `texture::check_texel_count`).
    per_lane!(|i| (((iy[i] & (h - 1)) as u32) << shift) | (ix[i] & (w - 1)) as u32)
}

/// lerp(a, b, d) per lane and channel, as `Vec4::lerp` computes it.
#[inline(always)]
pub(super) fn lerp4(a: &Soa, b: &Soa, d: Vec4) -> Soa {
    let one_d = Vec4::ONE - d;
    per_lane!(|c| a[c] * one_d + b[c] * d)
}

/// `mask`'s lanes as a vector mask: lane l all ones where bit l is set.
#[inline(always)]
pub(super) fn lane_mask(mask: u8) -> BVec4A {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{
            _mm_and_si128, _mm_castsi128_ps, _mm_cmpeq_epi32, _mm_set1_epi32, _mm_setr_epi32,
        };
        // SAFETY: SSE2 is part of the x86_64 baseline; BVec4A is the __m128 there.
        unsafe {
            let bits = _mm_setr_epi32(1, 2, 4, 8);
            let set = _mm_cmpeq_epi32(_mm_and_si128(_mm_set1_epi32(mask as i32), bits), bits);
            std::mem::transmute::<std::arch::x86_64::__m128, BVec4A>(_mm_castsi128_ps(set))
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        BVec4A::new(mask & 1 != 0, mask & 2 != 0, mask & 4 != 0, mask & 8 != 0)
    }
}

/// `f32::max` lane by lane: the larger, or the one that is not NaN where one is.
#[inline(always)]
pub(super) fn max_lanes(a: Vec4, b: Vec4) -> Vec4 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::_mm_max_ps;
        // maxps(b, a) is b where b > a, else a: right where b is NaN; where a is NaN
        // `f32::max` gives b, so those lanes take b.
        // SAFETY: SSE is part of the x86_64 baseline.
        let m = Vec4::from(unsafe { _mm_max_ps(b.into(), a.into()) });
        Vec4::select(a.is_nan_mask(), b, m)
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        Vec4::new(a.x.max(b.x), a.y.max(b.y), a.z.max(b.z), a.w.max(b.w))
    }
}

/// The four lookups as colours (SoA to AoS).
#[inline(always)]
pub(super) fn colors(soa: &Soa) -> [Vec4; 4] {
    let m = Mat4::from_cols(soa[0], soa[1], soa[2], soa[3]).transpose();
    [m.x_axis, m.y_axis, m.z_axis, m.w_axis]
}

/// Four texels of `l` in SoA form.
///
/// # Safety
/// Every index must be below `l.width() * l.height()`.
#[inline(always)]
unsafe fn load4<F: TexelRead>(l: &Level, f: F, idx: [u32; 4]) -> Soa {
    // SAFETY: the caller's contract.
    unsafe { f.load4(l, idx) }
}

/// floor-ed values to i32 as `level::to_i32` does: NaN and out of range to i32::MIN.
#[inline(always)]
pub(super) fn to_i32x4(x: Vec4) -> [i32; 4] {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{__m128, __m128i, _mm_cvttps_epi32};
        // SAFETY: SSE2 is part of the x86_64 baseline; __m128i and [i32; 4] have the same
        // size and any bits are a valid [i32; 4].
        unsafe {
            let v: __m128i = _mm_cvttps_epi32(__m128::from(x));
            std::mem::transmute::<__m128i, [i32; 4]>(v)
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        x.to_array().map(|v| {
            if v.is_nan() || v >= 2147483648.0 || v < -2147483648.0 {
                i32::MIN
            } else {
                v as i32
            }
        })
    }
}
