//! Four bilinear lookups at once, in SoA form (a vector per colour channel holding four
//! lookups), for the common case: one level of a power-of-two texture addressed with
//! `Repeat`. The four lookups are a quad's lanes, or four probes of an anisotropic lookup.
//!
//! Why: one lookup at a time is a long dependent chain (coordinates, floor, wrap, four
//! loads, three lerps) with little for the core to overlap; four side by side fill the
//! vector units and the load ports. The arithmetic is the scalar [`super::level`] path's,
//! operation for operation (`a * (1 - s) + b * s`, no fused multiply-adds), so results are
//! bit-identical to it (tested in `sampler::tests`).

use glam::{Mat4, Vec4};
use wide::{f32x8, i32x8};

use super::descriptor::{AddressMode, SamplerDescriptor};
use super::format::TexelRead;
use crate::lanes::lanes;
use crate::texture::{Level, Texture};

/// Four values of each channel: `[r, g, b, a]`, lane i of each the i-th lookup.
pub(super) type Soa = [Vec4; 4];

/// Whether [`bilinear4`] serves this texture and sampler: `Repeat` on both axes and
/// power-of-two sides (so every level is power-of-two and wraps with a mask).
#[inline]
pub(super) fn applies(texture: &Texture, sampler: &SamplerDescriptor) -> bool {
    sampler.address_mode_u == AddressMode::Repeat
        && sampler.address_mode_v == AddressMode::Repeat
        && texture.width().is_power_of_two()
        && texture.height().is_power_of_two()
}

/// [`applies`] for one level.
#[inline]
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
/// adds where AVX is available (whose pairings are exactly `sum_lanes`'s).
#[inline(always)]
pub(super) fn sum_lanes4(v: [f32x8; 4]) -> Vec4 {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    // SAFETY: AVX is enabled at compile time; the wide and arch vector types have the same
    // size.
    unsafe {
        use std::arch::x86_64::{
            __m256, _mm256_castps256_ps128, _mm256_extractf128_ps, _mm256_hadd_ps, _mm_add_ps,
        };
        let [r, g, b, a]: [__m256; 4] = std::mem::transmute(v);
        // [r01, r23, g01, g23 | r45, r67, g45, g67], then [r0123, g0123, b0123, a0123 | r4567..].
        let sums = _mm256_hadd_ps(_mm256_hadd_ps(r, g), _mm256_hadd_ps(b, a));
        let low = _mm256_castps256_ps128(sums);
        Vec4::from(_mm_add_ps(low, _mm256_extractf128_ps::<1>(sums)))
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
    {
        Vec4::from_array(v.map(sum_lanes))
    }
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

/// floor-ed values to i32 as `level::to_i32` does: NaN and out of range to i32::MIN.
#[inline(always)]
fn to_i32x8(x: f32x8) -> i32x8 {
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    {
        // vcvttps2dq: NaN and out of range give i32::MIN.
        x.fast_trunc_int()
    }
    #[cfg(not(all(target_arch = "x86_64", target_feature = "avx")))]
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
    let corner = |dx: i32, dy: i32| -> [u32; 4] {
        lanes(|i| {
            let cx = (ix[i].wrapping_add(dx) & (w - 1)) as u32;
            let cy = (iy[i].wrapping_add(dy) & (h - 1)) as u32;
            // Below 2^31 (levels hold fewer texels: `texture::check_texel_count`).
            (cy << shift) | cx
        })
    };
    // SAFETY: masked coordinates lie in [0, w) x [0, h), so every index is in the level.
    let (c00, c10, c01, c11) = unsafe {
        (
            load4(l, f, corner(0, 0)),
            load4(l, f, corner(1, 0)),
            load4(l, f, corner(0, 1)),
            load4(l, f, corner(1, 1)),
        )
    };
    let (one_s, one_t) = (Vec4::ONE - s, Vec4::ONE - t);
    lanes(|c| {
        let top = c00[c] * one_s + c10[c] * s;
        let bottom = c01[c] * one_s + c11[c] * s;
        top * one_t + bottom * t
    })
}

/// lerp(a, b, d) per lane and channel, as `Vec4::lerp` computes it.
#[inline(always)]
pub(super) fn lerp4(a: &Soa, b: &Soa, d: Vec4) -> Soa {
    let one_d = Vec4::ONE - d;
    lanes(|c| a[c] * one_d + b[c] * d)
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
fn to_i32x4(x: Vec4) -> [i32; 4] {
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
