//! Four bilinear lookups at once, in SoA form (a vector per colour channel holding four
//! lookups), for the common case: one level of a texture addressed with `Repeat` (of any
//! size for a quad's lanes; of a power-of-two size for the four or eight probes of an
//! anisotropic or Feline lookup, [`RepeatLevel`]).
//!
//! Why: one lookup at a time is a long dependent chain (coordinates, floor, wrap, four
//! loads, three lerps) with little for the core to overlap; four side by side fill the
//! vector units and the load ports. The arithmetic is the scalar [`super::level`] path's,
//! operation for operation (`a * (1 - s) + b * s`, no fused multiply-adds), so results are
//! bit-identical to it (tested in `sampler::tests`).
//!
//! Why this file is long (~760 lines): the four- and eight-lane kernels share their
//! coordinate arithmetic (floors, clamps, the mask and remainder wraps, `corner_indices4`),
//! each written once here to match `super::level` operation for operation; split, the
//! kernels would be read apart from the one helper their bit-identity rests on.

use glam::{BVec4A, Mat4, Vec4};
use wide::{f32x8, i32x8};

use super::descriptor::{AddressMode, SamplerDescriptor};
use super::format::TexelRead;
use crate::lanes::per_lane;
use crate::texture::{Level, Texture};

/// Four values of each channel: `[r, g, b, a]`, lane i of each the i-th lookup.
pub(super) type Soa = [Vec4; 4];

/// Whether the anisotropic and Feline probes' paths ([`RepeatLevel`]) serve this texture
/// and sampler: `Repeat` on both axes and power-of-two sides (so every level is
/// power-of-two and wraps with a mask). The quad lookups need only [`repeats`].
#[inline(always)]
pub(super) fn applies(texture: &Texture, sampler: &SamplerDescriptor) -> bool {
    sampler.address_mode_u == AddressMode::Repeat
        && sampler.address_mode_v == AddressMode::Repeat
        && texture.width().is_power_of_two()
        && texture.height().is_power_of_two()
}

/// Whether the isotropic quad lookups ([`bilinear4`], [`bilinear4_two_levels`],
/// [`nearest4`]) serve this sampler: `Repeat` on both axes, levels of any size (a side
/// that is not a power of two wraps with a remainder, four lanes at once:
/// [`repeat_pairs4`]).
#[inline(always)]
pub(super) fn repeats(sampler: &SamplerDescriptor) -> bool {
    sampler.address_mode_u == AddressMode::Repeat && sampler.address_mode_v == AddressMode::Repeat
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
    /// [`Corners8`] at (`u[k]`, `v[k]`): the scalar path's coordinate arithmetic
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

/// A side of a level, `n` texels, with `1 / n` in f64 ([`rem4`]'s reciprocal, worked out
/// when the level is made: [`Level::inv_size`]).
#[derive(Clone, Copy, Debug)]
pub(super) struct Side {
    n: i32,
    inv: f64,
}

impl Side {
    /// A side of `n` texels (n > 0), its reciprocal as `Level` computes it.
    #[cfg(test)]
    pub(super) fn new(n: i32) -> Self {
        Side {
            n,
            inv: 1.0 / n as f64,
        }
    }

    /// Level `l`'s width and height.
    #[inline(always)]
    fn of(l: &Level) -> (Side, Side) {
        let [inv_w, inv_h] = l.inv_size();
        (
            Side {
                n: l.width() as i32,
                inv: inv_w,
            },
            Side {
                n: l.height() as i32,
                inv: inv_h,
            },
        )
    }
}

/// `i.rem_euclid(n)` of four lanes (n > 0, the side's texels): the scalar path's
/// `level::wrap`, lane by lane.
///
/// With AVX the four remainders come from a multiply by the f64 reciprocal: the quotient
/// `floor(i * (1 / n))` is the true one or one less (the product's error, below
/// `|i| / n * 2^-52`, is less than the `1 / n` that separates a quotient that is not an
/// integer from the next integer, so it can only move an exact integer down), so the
/// remainder is in [0, 2n) and one conditional subtraction makes it exact; the test
/// checks every lane against `rem_euclid`. Without AVX, one division per lane. `V3`: the
/// caller is x86-64-v3 code, so the CPU is not asked ([`floor4`]).
#[inline(always)]
pub(super) fn rem4<const V3: bool>(i: [i32; 4], side: Side) -> [i32; 4] {
    let n = side.n;
    #[cfg(target_arch = "x86_64")]
    if V3 || crate::cpu::has_v3() {
        use std::arch::x86_64::*;
        // SAFETY: the CPU has AVX and SSE4.1 (has_v3, or V3: the caller is v3 code);
        // [i32; 4] and __m128i have the same size.
        unsafe {
            let i: __m128i = std::mem::transmute::<[i32; 4], __m128i>(i);
            let q = _mm256_floor_pd(_mm256_mul_pd(
                _mm256_cvtepi32_pd(i),
                _mm256_set1_pd(side.inv),
            ));
            // q is within i32 (|q| <= |i|): the conversion is exact.
            let q = _mm256_cvttpd_epi32(q);
            let n4 = _mm_set1_epi32(n);
            let r = _mm_sub_epi32(i, _mm_mullo_epi32(q, n4));
            let over = _mm_cmpgt_epi32(r, _mm_set1_epi32(n - 1));
            let r = _mm_sub_epi32(r, _mm_and_si128(over, n4));
            return std::mem::transmute::<__m128i, [i32; 4]>(r);
        }
    }
    per_lane!(|k| super::level::wrap(i[k], n))
}

/// Four coordinates wrapped by `Repeat` along a side of `n` texels: a mask for a power of
/// two, [`rem4`] otherwise (`level::wrap_coordinate`, lane by lane).
#[inline(always)]
fn wrap4<const V3: bool>(i: [i32; 4], side: Side) -> [i32; 4] {
    let n = side.n;
    if n & (n - 1) == 0 {
        let m = n - 1;
        return per_lane!(|k| i[k] & m);
    }
    rem4::<V3>(i, side)
}

/// The two texel columns (or rows) of four bilinear lookups along a side of `n` texels
/// under `Repeat`, from the truncated coordinates `i`: `level::bilinear`'s general path,
/// lane by lane (`wrap_pair`): a power-of-two side masks `i` and `i + 1`; any other side
/// wraps `i` with a remainder and finds the second from the first.
#[inline(always)]
fn repeat_pairs4<const V3: bool>(i: [i32; 4], side: Side) -> ([i32; 4], [i32; 4]) {
    let n = side.n;
    if n & (n - 1) == 0 {
        let m = n - 1;
        return (
            per_lane!(|k| i[k] & m),
            per_lane!(|k| i[k].wrapping_add(1) & m),
        );
    }
    let first = rem4::<V3>(i, side);
    let second = per_lane!(|k| {
        let b = first[k] + 1;
        if b == n {
            0
        } else {
            b
        }
    });
    (first, second)
}

/// `level::clamp_coordinate` of four lanes: +-2^30, NaN kept (maxps and minps return
/// their second operand where either is NaN).
#[inline(always)]
fn clamp_coordinates(x: Vec4) -> Vec4 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{__m128, _mm_max_ps, _mm_min_ps};
        let limit = Vec4::splat((1u32 << 30) as f32);
        // SAFETY: SSE is part of the x86_64 baseline.
        unsafe {
            let t: __m128 = x.into();
            Vec4::from(_mm_min_ps(limit.into(), _mm_max_ps((-limit).into(), t)))
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        Vec4::from_array(x.to_array().map(super::level::clamp_coordinate))
    }
}

/// The texel indices of four bilinear lookups' corners (00, 10, 01, 11) in a level of
/// `w` x `h` texels under `Repeat`, from the floored coordinates `x0`, `y0`, as
/// `level::bilinear` finds them: where both sides are powers of two, the truncated
/// coordinates masked; otherwise both clamped to +-2^30 first (NaN kept, so it truncates to
/// i32::MIN as there), then wrapped side by side ([`repeat_pairs4`]). (The clamp matters
/// on a power-of-two side too when the other is not: 2^30 + 128 masked by 256 is 128,
/// clamped first it is 0.) Indices are below 2^31 (levels hold fewer texels:
/// `texture::check_texel_count`).
#[inline(always)]
fn corner_indices4<const V3: bool>(x0: Vec4, y0: Vec4, l: &Level) -> [[u32; 4]; 4] {
    let (sw, sh) = Side::of(l);
    let (w, h) = (sw.n, sh.n);
    let both_pow2 = (w & (w - 1)) | (h & (h - 1)) == 0;
    let (ix, iy) = if both_pow2 {
        (to_i32x4(x0), to_i32x4(y0))
    } else {
        (
            to_i32x4(clamp_coordinates(x0)),
            to_i32x4(clamp_coordinates(y0)),
        )
    };
    let (xa, xb) = repeat_pairs4::<V3>(ix, sw);
    let (ya, yb) = repeat_pairs4::<V3>(iy, sh);
    let w = w as u32;
    let (ra, rb) = (
        per_lane!(|k| ya[k] as u32 * w),
        per_lane!(|k| yb[k] as u32 * w),
    );
    [
        per_lane!(|k| ra[k] + xa[k] as u32),
        per_lane!(|k| ra[k] + xb[k] as u32),
        per_lane!(|k| rb[k] + xa[k] as u32),
        per_lane!(|k| rb[k] + xb[k] as u32),
    ]
}

/// Bilinear lookups at (`u[i]`, `v[i]`), i = 0..4, in level `l` (`Repeat`, any size); raw
/// units, SoA.
#[inline(always)]
pub(super) fn bilinear4<F: TexelRead>(l: &Level, f: F, u: Vec4, v: Vec4) -> Soa {
    let (w, h) = (l.width() as i32, l.height() as i32);
    // As the scalar path: x = u * width - 1/2, texel centres at integers.
    let x = u * w as f32 - Vec4::splat(0.5);
    let y = v * h as f32 - Vec4::splat(0.5);
    let (x0, y0) = (x.floor(), y.floor());
    let (s, t) = (x - x0, y - y0);
    let [i00, i10, i01, i11] = corner_indices4::<false>(x0, y0, l);
    // SAFETY: wrapped coordinates lie in [0, w) x [0, h), so every index is in the level.
    let (c00, c10, c01, c11) = unsafe {
        (
            load4(l, f, i00),
            load4(l, f, i10),
            load4(l, f, i01),
            load4(l, f, i11),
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
/// levels); with `lo` `None` both halves read `hi`, each pass filtering two channels of it
/// (red and blue, then green and alpha), and the second result is zeros (unused).
/// `None` for float and sRGB textures, and where the CPU lacks AVX2
/// ([`crate::cpu::has_v3`], which `V3`, the caller being x86-64-v3 code, answers without
/// asking): the caller uses [`bilinear4`].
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
/// mask or [`corner_indices4`], `a * (1 - s) + b * s`), and the raw units are the formats' own (`format.rs`: 0..255
/// floats), so the results are bit-identical
/// (tested against the scalar path in `sampler::tests`).
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(super) fn bilinear4_two_levels<const V3: bool>(
    hi: &Level,
    lo: Option<&Level>,
    u: Vec4,
    v: Vec4,
) -> Option<(Soa, Soa)> {
    use crate::texture::TexelFormat;
    if hi.format() != TexelFormat::Rgba8Unorm || !(V3 || crate::cpu::has_v3()) {
        return None;
    }
    // SAFETY: the CPU has AVX2 (has_v3, or V3: the caller is v3 code).
    Some(unsafe { bilinear4_two_levels_avx2(hi, lo, u, v) })
}

/// [`bilinear4_two_levels`]' kernel (an 8-bit level `hi`).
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
    // SAFETY: the caller's contract.
    unsafe { bilinear4_halves_avx2(hi, lo, (u, v), (u, v)) }
}

/// Bilinear lookups of two quads in one 8-bit level, side by side in the AVX2 kernel: quad
/// a's lanes in its lower half, quad b's in its upper one (the kernel's two levels, both
/// `level`), each lane's arithmetic [`bilinear4`]'s, so each quad's results are those of
/// its own [`bilinear4_two_levels`] call. `None` where that kernel does not serve `level`.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
pub(super) fn bilinear4_two_quads<const V3: bool>(
    level: &Level,
    a: (Vec4, Vec4),
    b: (Vec4, Vec4),
) -> Option<(Soa, Soa)> {
    use crate::texture::TexelFormat;
    if level.format() != TexelFormat::Rgba8Unorm || !(V3 || crate::cpu::has_v3()) {
        return None;
    }
    // SAFETY: the CPU has AVX2 (has_v3, or V3: the caller is v3 code).
    Some(unsafe { bilinear4_halves_avx2(level, Some(level), a, b) })
}

/// The kernel of [`bilinear4_two_levels`] and [`bilinear4_two_quads`]: the lower half's
/// lanes at (`lower.0`, `lower.1`) in `hi`, the upper half's at (`upper.0`, `upper.1`) in
/// `lo` (or `hi`; without `lo` the halves must be the same coordinates, and the upper
/// result is zeros).
///
/// Its helpers are local macros, not closures: a closure is a function of its own, which
/// the compiler left out of line here, compiled without the v3 features and so with every
/// intrinsic a call ([`crate::cpu`]).
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn bilinear4_halves_avx2(
    hi: &Level,
    lo: Option<&Level>,
    lower: (Vec4, Vec4),
    upper: (Vec4, Vec4),
) -> (Soa, Soa) {
    use std::arch::x86_64::*;
    // (Bits, not `==`: NaN coordinates are the same coordinates.)
    let bits = |(u, v): (Vec4, Vec4)| {
        (
            u.to_array().map(f32::to_bits),
            v.to_array().map(f32::to_bits),
        )
    };
    debug_assert!(lo.is_some() || bits(lower) == bits(upper));
    let second = lo.unwrap_or(hi);
    debug_assert_eq!(second.format(), hi.format());
    let (wh, hh) = (hi.width() as i32, hi.height() as i32);
    let (wl, hl) = (second.width() as i32, second.height() as i32);
    let all_pow2 = (wh & (wh - 1)) | (hh & (hh - 1)) | (wl & (wl - 1)) | (hl & (hl - 1)) == 0;
    // SAFETY: the CPU has AVX2 (the caller's contract). Every gathered index is a
    // wrapped coordinate pair of its own level (masked, `(y & (h - 1)) << log2 w |
    // (x & (w - 1))`, or from `corner_indices4`), below that level's texel count, and a
    // 64-bit pair read starts at a column below the level's last, so it ends inside the
    // row; the glam, array and arch vector types have the same size.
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
        let (u8, v8) = (
            _mm256_set_m128(upper.0.into(), lower.0.into()),
            _mm256_set_m128(upper.1.into(), lower.1.into()),
        );
        let half = _mm256_set1_ps(0.5);
        let x = _mm256_sub_ps(_mm256_mul_ps(u8, halves_ps!(wh as f32, wl as f32)), half);
        let y = _mm256_sub_ps(_mm256_mul_ps(v8, halves_ps!(hh as f32, hl as f32)), half);
        let (x0, y0) = (_mm256_floor_ps(x), _mm256_floor_ps(y));
        let (s, t) = (_mm256_sub_ps(x, x0), _mm256_sub_ps(y, y0));
        // vcvttps2dq: NaN and out of range give i32::MIN, as `to_i32x4`.
        let (ix, iy) = (_mm256_cvttps_epi32(x0), _mm256_cvttps_epi32(y0));
        // Each corner's eight texel indices: masks and shifts where every side is a power
        // of two, [`corner_indices4`] per level otherwise.
        // With them, whether every gathered lane's left column lies left of its level's
        // last one, so that each row's two texels are adjacent in memory.
        let (corners, adjacent): ([__m256i; 4], bool) = if all_pow2 {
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
            // (Only for two levels: for one, two 64-bit gathers and their shuffles were no
            // faster than four 32-bit gathers.)
            let last_column = _mm256_castsi256_ps(_mm256_cmpeq_epi32(xa, x_mask));
            let corners = [
                _mm256_or_si256(ra, xa),
                _mm256_or_si256(ra, xb),
                _mm256_or_si256(rb, xa),
                _mm256_or_si256(rb, xb),
            ];
            (
                corners,
                lo.is_some() && _mm256_movemask_ps(last_column) == 0,
            )
        } else {
            macro_rules! lower {
                ($v:expr) => {
                    Vec4::from(_mm256_castps256_ps128($v))
                };
            }
            macro_rules! upper {
                ($v:expr) => {
                    Vec4::from(_mm256_extractf128_ps::<1>($v))
                };
            }
            // (`true`: this kernel runs only where the CPU has AVX2.)
            let of_hi = corner_indices4::<true>(lower!(x0), lower!(y0), hi);
            let of_lo = if lo.is_some() {
                corner_indices4::<true>(upper!(x0), upper!(y0), second)
            } else {
                [[0; 4]; 4]
            };
            macro_rules! both {
                ($c:expr) => {
                    _mm256_set_m128i(
                        std::mem::transmute::<[u32; 4], __m128i>(of_lo[$c]),
                        std::mem::transmute::<[u32; 4], __m128i>(of_hi[$c]),
                    )
                };
            }
            let corners = [both!(0), both!(1), both!(2), both!(3)];
            // Each row's right texel next to its left one in every lane (its left column is
            // not the level's last): `corner_indices4` gives 10 = 00 + 1 exactly then (the
            // rows' columns are the same pair), and a 64-bit read at 00 ends inside the row.
            let next = _mm256_add_epi32(corners[0], _mm256_set1_epi32(1));
            let adjacent = _mm256_movemask_epi8(_mm256_cmpeq_epi32(next, corners[1])) == -1;
            (corners, lo.is_some() && adjacent)
        };
        let (hi_base, lo_base) = (
            hi.rgba8_texels().as_ptr() as *const i32,
            second.rgba8_texels().as_ptr() as *const i32,
        );
        macro_rules! gather {
            ($idx:expr) => {{
                let idx = $idx;
                let low = _mm_i32gather_epi32::<4>(hi_base, _mm256_castsi256_si128(idx));
                // (One level: the upper half repeats the lower, for the two-channel passes
                // below.)
                let high = if lo.is_some() {
                    _mm_i32gather_epi32::<4>(lo_base, _mm256_extracti128_si256::<1>(idx))
                } else {
                    low
                };
                _mm256_set_m128i(high, low)
            }};
        }
        // A row's two adjacent texels as one 64-bit element, left in the low half: the
        // row's left and right corners of both levels from two 64-bit gathers instead of
        // four 32-bit ones (the gathers were a fifth of a trilinear frame's time; this
        // made it 2.5 % faster).
        macro_rules! gather_pairs {
            ($idx:expr) => {{
                let idx = $idx;
                let low =
                    _mm256_i32gather_epi64::<4>(hi_base as *const i64, _mm256_castsi256_si128(idx));
                let high = _mm256_i32gather_epi64::<4>(
                    lo_base as *const i64,
                    _mm256_extracti128_si256::<1>(idx),
                );
                // Each level's four left texels, then its four right ones.
                let split = _mm256_setr_epi32(0, 2, 4, 6, 1, 3, 5, 7);
                let (low, high) = (
                    _mm256_permutevar8x32_epi32(low, split),
                    _mm256_permutevar8x32_epi32(high, split),
                );
                (
                    _mm256_permute2x128_si256::<0x20>(low, high),
                    _mm256_permute2x128_si256::<0x31>(low, high),
                )
            }};
        }
        let words = if adjacent {
            // (An element read at a left column below the last ends inside its row.)
            let (c00, c10) = gather_pairs!(corners[0]);
            let (c01, c11) = gather_pairs!(corners[2]);
            [c00, c10, c01, c11]
        } else {
            [
                gather!(corners[0]),
                gather!(corners[1]),
                gather!(corners[2]),
                gather!(corners[3]),
            ]
        };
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
        if lo.is_none() {
            // One level: both halves hold the same texels and weights (`second` is `hi`), so
            // each pass filters two channels, red and blue, then green and alpha: half the
            // unpacks and lerps, each lane's operations unchanged.
            let mut pairs = [_mm256_setzero_ps(); 2];
            for (pair, shift) in pairs.iter_mut().zip([
                _mm256_setr_epi32(0, 0, 0, 0, 16, 16, 16, 16),
                _mm256_setr_epi32(8, 8, 8, 8, 24, 24, 24, 24),
            ]) {
                macro_rules! channels {
                    ($w:expr) => {
                        _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srlv_epi32($w, shift), byte))
                    };
                }
                let (c00, c10) = (channels!(words[0]), channels!(words[1]));
                let (c01, c11) = (channels!(words[2]), channels!(words[3]));
                let top = lerp!(c00, c10, one_s, s);
                let bottom = lerp!(c01, c11, one_s, s);
                *pair = lerp!(top, bottom, one_t, t);
            }
            let [rb, ga] = pairs;
            let (lower, upper) = (_mm256_castps256_ps128, _mm256_extractf128_ps::<1>);
            let soa = [lower(rb), lower(ga), upper(rb), upper(ga)].map(Vec4::from);
            return (soa, [Vec4::ZERO; 4]);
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

/// The texel indices of nearest lookups at (`u[i]`, `v[i]`), i = 0..4, in level `l` (`Repeat`,
/// any size): `level::filter`'s nearest arithmetic for four lanes at once (x = u * width,
/// floor, clamped to +-2^30 with NaN kept, truncated with NaN to i32::MIN, wrapped:
/// [`wrap4`]), so the same texels as the scalar path. `V3`: the caller is x86-64-v3 code
/// ([`floor4`]).
#[inline(always)]
pub(super) fn nearest4<const V3: bool>(l: &Level, u: Vec4, v: Vec4) -> [u32; 4] {
    let (w, h) = (l.width() as i32, l.height() as i32);
    let ix = to_i32x4(clamp_coordinates(floor4::<V3>(u * w as f32)));
    let iy = to_i32x4(clamp_coordinates(floor4::<V3>(v * h as f32)));
    let (sw, sh) = Side::of(l);
    let (x, y) = (wrap4::<V3>(ix, sw), wrap4::<V3>(iy, sh));
    // Below 2^31 (levels hold fewer texels: `texture::check_texel_count`).
    per_lane!(|i| y[i] as u32 * w as u32 + x[i] as u32)
}

/// `v.floor()`, lane by lane, as glam computes it in this baseline build (where -0.0
/// floors to +0.0); in two instructions where `V3` says the caller is x86-64-v3 code
/// (`crate::cpu`'s `dispatch!`). glam is compiled for the baseline, where its floor is nine
/// instructions of SSE2 emulation, and v3 code that inlines it keeps them. `roundps`
/// floors every other value as that emulation does (whole numbers, magnitudes of 2^23 and
/// beyond, infinities and quiet NaNs pass through; a signalling NaN comes out quieted,
/// which no lookup can tell apart: its inputs are arithmetic results, and a NaN lane
/// truncates to i32::MIN whatever its payload), and adding +0.0 turns its -0.0 into +0.0
/// and changes nothing else. (Asking [`crate::cpu::has_v3`] here instead cost as much as it
/// saved: a load and two branches a call.)
#[inline(always)]
pub(super) fn floor4<const V3: bool>(v: Vec4) -> Vec4 {
    #[cfg(target_arch = "x86_64")]
    if V3 {
        use std::arch::x86_64::{__m128, _mm_add_ps, _mm_floor_ps, _mm_setzero_ps};
        // SAFETY: V3 is true only in the v3 copy of the code, which runs where the CPU
        // has SSE4.1.
        return unsafe { Vec4::from(_mm_add_ps(_mm_floor_ps(__m128::from(v)), _mm_setzero_ps())) };
    }
    v.floor()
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
            if v.is_nan() || !(-2147483648.0..2147483648.0).contains(&v) {
                i32::MIN
            } else {
                v as i32
            }
        })
    }
}
