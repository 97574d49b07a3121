//! Level of detail: scale factors from the footprint, lambda with bias and clamps, and the
//! level choice of each mip mode (Vulkan "Texel Filtering", OpenGL 4.6 section 8.14;
//! `docs/design.md` on LOD). A leaf module: it imports only the sampler state.

use glam::Vec4;

use super::descriptor::{Footprint, LodFormula, SamplerDescriptor};
use crate::texture::Texture;

/// The scale factors (rho_x, rho_y) of the footprint in level-0 texels: each direction's
/// length, or its largest component for `MaxAbs`.
#[inline(always)]
pub fn scale_factors(texture: &Texture, fp: &Footprint, formula: LodFormula) -> (f32, f32) {
    let size = glam::Vec2::new(texture.width() as f32, texture.height() as f32);
    let (dx, dy) = (fp.duv_dx * size, fp.duv_dy * size);
    match formula {
        LodFormula::Length | LodFormula::Min | LodFormula::Mean => (dx.length(), dy.length()),
        LodFormula::MaxAbs => (dx.abs().max_element(), dy.abs().max_element()),
    }
}

/// The scale factor rho that `formula` makes of the two directions' factors: the larger
/// (`Length`, `MaxAbs`), the smaller (`Min`) or their mean (`Mean`).
///
/// ```
/// use texfilter::sampler::{combined_scale_factor, LodFormula};
/// assert_eq!(combined_scale_factor(LodFormula::Length, 2.0, 8.0), 8.0);
/// assert_eq!(combined_scale_factor(LodFormula::Min, 2.0, 8.0), 2.0);
/// assert_eq!(combined_scale_factor(LodFormula::Mean, 2.0, 8.0), 5.0);
/// ```
#[inline(always)]
pub fn combined_scale_factor(formula: LodFormula, rho_x: f32, rho_y: f32) -> f32 {
    match formula {
        LodFormula::Length | LodFormula::MaxAbs => rho_x.max(rho_y),
        LodFormula::Min => rho_x.min(rho_y),
        LodFormula::Mean => 0.5 * (rho_x + rho_y),
    }
}

/// lambda = log2(rho) + bias, clamped to [lod_min_clamp, lod_max_clamp].
///
/// ```
/// use texfilter::sampler::{level_of_detail, SamplerDescriptor};
/// let s = SamplerDescriptor { lod_bias: 0.5, lod_max_clamp: 3.0, ..Default::default() };
/// assert_eq!(level_of_detail(4.0, &s), 2.5);
/// assert_eq!(level_of_detail(64.0, &s), 3.0);
/// assert_eq!(level_of_detail(0.25, &s), 0.0); // lod_min_clamp 0
/// ```
#[inline(always)]
pub fn level_of_detail(rho: f32, sampler: &SamplerDescriptor) -> f32 {
    bias_and_clamp(log2(rho), sampler)
}

/// log2(x), inlined. For every positive normal float it is within 3e-7 (plus one ulp of
/// the result) of the exact value, and exact at powers of two, so a lambda of exactly 3
/// reads one level. Zero, subnormal, infinite and NaN inputs take `f32::log2` (-inf, inf,
/// NaN as it gives them).
///
/// Why not `f32::log2`: it is a call into libm, and it was 9 % of a trilinear frame.
///
/// ```
/// use texfilter::sampler::log2;
/// assert_eq!(log2(8.0), 3.0);
/// assert_eq!(log2(0.25), -2.0);
/// assert!((log2(6.0) - 6f32.log2()).abs() < 1e-6);
/// ```
#[inline(always)]
pub fn log2(x: f32) -> f32 {
    if takes_libm_log2(x) {
        return x.log2();
    }
    log2_normal(x.to_bits())
}

/// Whether [`log2`] hands `x` to `f32::log2`: sign bit set (negative, -0), zero,
/// subnormal, inf, NaN.
#[inline(always)]
fn takes_libm_log2(x: f32) -> bool {
    !(1..255).contains(&(x.to_bits() >> 23))
}

/// [`log2`] of four values in one SSE vector (the same operations as [`log2_normal`], so the
/// same bits); lanes with special values take `f32::log2` afterwards.
#[inline(always)]
pub(crate) fn log2_lanes(x: [f32; 4]) -> [f32; 4] {
    let mut out = log2_normal_lanes(x);
    // One test of the four exponents first: nearly every quad has no special lane.
    let special = takes_libm_log2;
    let any = (special(x[0]) | special(x[1])) | (special(x[2]) | special(x[3]));
    if any {
        // (An index loop: see `lanes::LanesIn` on adaptors in the hot paths.)
        for l in 0..4 {
            if special(x[l]) {
                out[l] = x[l].log2();
            }
        }
    }
    out
}

#[cfg(target_arch = "x86_64")]
#[inline(always)]
fn log2_normal_lanes(x: [f32; 4]) -> [f32; 4] {
    use std::arch::x86_64::*;
    const MANTISSA: i32 = 0x007f_ffff;
    const K: f32 = 2.0 / std::f32::consts::LN_2;
    // SAFETY: SSE2 is part of the x86_64 baseline; the transmutes are between 16-byte
    // plain-data types.
    unsafe {
        let bits: __m128i = std::mem::transmute::<[f32; 4], __m128i>(x);
        let mant = _mm_and_si128(bits, _mm_set1_epi32(MANTISSA));
        let sqrt2 = _mm_set1_epi32((std::f32::consts::SQRT_2.to_bits() as i32) & MANTISSA);
        let big = _mm_cmpgt_epi32(mant, sqrt2); // all ones where big
                                                // e = exponent - 127 + big (big is -1 where set: subtract it).
        let e = _mm_sub_epi32(
            _mm_sub_epi32(_mm_srli_epi32(bits, 23), _mm_set1_epi32(127)),
            big,
        );
        let exp_bits = _mm_or_si128(
            _mm_and_si128(big, _mm_set1_epi32(0x3f00_0000)),
            _mm_andnot_si128(big, _mm_set1_epi32(0x3f80_0000)),
        );
        let m = _mm_castsi128_ps(_mm_or_si128(mant, exp_bits));
        let one = _mm_set1_ps(1.0);
        let z = _mm_div_ps(_mm_sub_ps(m, one), _mm_add_ps(m, one));
        let z2 = _mm_mul_ps(z, z);
        let series = _mm_add_ps(
            _mm_mul_ps(z2, _mm_set1_ps(1.0 / 9.0)),
            _mm_set1_ps(1.0 / 7.0),
        );
        let series = _mm_add_ps(_mm_mul_ps(z2, series), _mm_set1_ps(1.0 / 5.0));
        let series = _mm_add_ps(_mm_mul_ps(z2, series), _mm_set1_ps(1.0 / 3.0));
        let series = _mm_add_ps(_mm_mul_ps(z2, series), one);
        let r = _mm_add_ps(
            _mm_cvtepi32_ps(e),
            _mm_mul_ps(_mm_mul_ps(_mm_set1_ps(K), z), series),
        );
        std::mem::transmute::<__m128, [f32; 4]>(r)
    }
}

#[cfg(not(target_arch = "x86_64"))]
#[inline(always)]
fn log2_normal_lanes(x: [f32; 4]) -> [f32; 4] {
    x.map(|v| log2_normal(v.to_bits()))
}

/// log2 of the positive normal float with bits `bits`.
#[inline(always)]
fn log2_normal(bits: u32) -> f32 {
    // x = 2^e * m with m in [sqrt(1/2), sqrt(2)): log2 x = e + log2 m, and
    // log2 m = 2/ln2 * atanh(z), z = (m - 1)/(m + 1), |z| < 0.1716: an odd series in z.
    const MANTISSA: u32 = 0x007f_ffff;
    // Mantissas above sqrt(2)'s take m/2 (exponent field 126) and e + 1.
    let big = (bits & MANTISSA) > (std::f32::consts::SQRT_2.to_bits() & MANTISSA);
    let e = (bits >> 23) as i32 - 127 + big as i32;
    let m = f32::from_bits((bits & MANTISSA) | if big { 0x3f00_0000 } else { 0x3f80_0000 });
    let z = (m - 1.0) / (m + 1.0);
    let z2 = z * z;
    // 2/ln2 * (z + z^3/3 + z^5/5 + z^7/7 + z^9/9); the next term is below 2e-9.
    // (Plain products, not `mul_add`: without FMA in the target that is a libm call.)
    const K: f32 = 2.0 / std::f32::consts::LN_2;
    let series = z2 * (1.0 / 9.0) + 1.0 / 7.0;
    let series = z2 * series + 1.0 / 5.0;
    let series = z2 * series + 1.0 / 3.0;
    let series = z2 * series + 1.0;
    e as f32 + K * z * series
}

/// Adds the bias and applies the clamps (NaN stays NaN: treated as magnification).
#[inline(always)]
pub fn bias_and_clamp(lambda_base: f32, sampler: &SamplerDescriptor) -> f32 {
    clamp_lod(lambda_base + sampler.lod_bias, sampler)
}

/// The sampler's lod clamps applied to `l` (NaN stays NaN).
#[inline(always)]
fn clamp_lod(l: f32, sampler: &SamplerDescriptor) -> f32 {
    if l.is_nan() {
        return l;
    }
    l.clamp(sampler.lod_min_clamp, sampler.lod_max_clamp)
}

/// [`bias_and_clamp`] of four lambdas at once, the same operations lane by lane: NaN stays
/// NaN (`maxps`/`minps` return their second operand when either is NaN, and the lambda is
/// that operand), and `x < min` then `x > max` as `f32::clamp` tests them.
#[inline(always)]
pub(crate) fn bias_and_clamp4(lambda_base: Vec4, sampler: &SamplerDescriptor) -> Vec4 {
    let l = lambda_base + Vec4::splat(sampler.lod_bias);
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_max_ps, _mm_min_ps, _mm_set1_ps};
        // SAFETY: SSE is part of the x86_64 baseline.
        unsafe {
            let low = _mm_max_ps(_mm_set1_ps(sampler.lod_min_clamp), l.into());
            Vec4::from(_mm_min_ps(_mm_set1_ps(sampler.lod_max_clamp), low))
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        Vec4::from_array(l.to_array().map(|l| clamp_lod(l, sampler)))
    }
}

/// Nearest mip level: ceil(lambda + 1/2) - 1 (rounds halves down), within [0, last].
#[inline(always)]
pub fn nearest_level(lambda: f32, last: usize) -> usize {
    let d = (lambda + 0.5).ceil() - 1.0;
    (d.max(0.0) as usize).min(last)
}

/// Linear mip mode: the finer level floor(lambda), the coarser one above it, and the blend
/// weight of the coarser; all clamped to the pyramid.
#[inline(always)]
pub fn linear_levels(lambda: f32, last: usize) -> (usize, usize, f32) {
    // A pyramid of u32-sided levels has at most 32; the clamp keeps the unchecked
    // conversion below sound for any argument.
    let last = last.min(64);
    let lambda = lambda.max(0.0);
    if lambda >= last as f32 {
        return (last, last, 0.0);
    }
    let hi = lambda.floor();
    // SAFETY: hi is an integer in [0, last) with last <= 64 (NaN became 0 above, infinity
    // returned): in i32 range, so no saturating conversion sequence is needed.
    let level = unsafe { hi.to_int_unchecked::<i32>() } as usize;
    (level, level + 1, lambda - hi)
}

#[cfg(test)]
mod tests {
    use super::log2;

    #[test]
    fn fast_log2_matches_f64_log2() {
        // Every 997th float bit pattern from the smallest normal up to f32::MAX, plus the
        // neighbourhoods of 1 and sqrt 2 where the mantissa range is split.
        let mut xs: Vec<f32> = (0x0080_0000u32..0x7f80_0000)
            .step_by(997)
            .map(f32::from_bits)
            .collect();
        for k in -2000i32..2000 {
            xs.push(f32::from_bits((1.0f32.to_bits() as i32 + k) as u32));
            xs.push(f32::from_bits(
                (std::f32::consts::SQRT_2.to_bits() as i32 + k) as u32,
            ));
        }
        for &x in &xs {
            let exact = (x as f64).log2();
            let got = log2(x) as f64;
            let ulp = (exact as f32).abs().max(f32::MIN_POSITIVE) as f64 * f32::EPSILON as f64;
            assert!(
                (got - exact).abs() <= 3e-7 + ulp,
                "log2({x:e}) = {got}, exact {exact}"
            );
        }
        for e in -126..128 {
            assert_eq!(log2(2f32.powi(e)), e as f32);
        }
        // The four-lane form gives the same bits, special values included.
        xs.extend([0.0, -0.0, 1e-40, f32::INFINITY, f32::NAN, -2.0]);
        for chunk in xs.chunks_exact(4) {
            let four = super::log2_lanes([chunk[0], chunk[1], chunk[2], chunk[3]]);
            for (&x, y) in chunk.iter().zip(four) {
                assert_eq!(log2(x).to_bits(), y.to_bits(), "log2_lanes({x:e})");
            }
        }
    }

    #[test]
    fn fast_log2_special_values_follow_std() {
        assert_eq!(log2(0.0), f32::NEG_INFINITY);
        assert_eq!(log2(f32::INFINITY), f32::INFINITY);
        assert!(log2(f32::NAN).is_nan() && log2(-1.0).is_nan());
        assert_eq!(log2(f32::from_bits(1)), f32::from_bits(1).log2());
    }
}
