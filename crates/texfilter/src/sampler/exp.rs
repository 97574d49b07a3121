//! `f32::exp` of eight floats at once, with the bits `f32::exp` gives them: Feline's
//! probe weights (`feline::probes_of_ellipse`). A leaf module.
//!
//! Why: the weights' exponentials were calls into libm, one per pair of probes, 7.4 % of
//! a 1024x1024 `feline16` frame's instructions (65 M of 874 M).
//!
//! How the bits stay the same: on x86-64, glibc's `expf` (the one `f32::exp` calls on this
//! project's Debian) picks at load time a build of one algorithm for CPUs with FMA. That
//! algorithm works in doubles:
//! - x / ln 2 = k / N + r / N, with N = 32, k an integer and |r| <= 1/2;
//! - 2^(k / N) comes from a table of 2^(i / N), i = k mod N, with k / N added to its
//!   exponent bits;
//! - 2^(r / N) is a cubic in r.
//!
//! [`exp8_fma`] does the same operations in the same order, with a fused multiply-add
//! wherever that build has one, four doubles to a 256-bit register. Where the CPU has
//! x86-64-v3 (AVX2 and FMA, so glibc takes that build too) it gives `f32::exp`'s bits for
//! every float below the special range (|x| < 88 or so). I checked all 2^32 floats by
//! hand on 2026-12-18 (Debian 12, glibc 2.36): no mismatches. The test below checks a
//! strided subset of every float. The special lanes (large |x|, infinities, NaN), CPUs
//! without FMA and other C libraries than glibc take `f32::exp` itself. (A glibc told by
//! `GLIBC_TUNABLES` to hide FMA from its own choice would take its other build, whose bits
//! this need not match.)

/// The table: 2^(i / 32) as doubles, i = 0..32, each less i << 47 in its bits, so that
/// adding k << 47 to entry k mod 32 gives 2^(k / 32). (The test checks every entry
/// against `2f64.powf`.)
#[cfg(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"))]
const POW2_TABLE: [u64; 32] = [
    0x3ff0000000000000,
    0x3fefd9b0d3158574,
    0x3fefb5586cf9890f,
    0x3fef9301d0125b51,
    0x3fef72b83c7d517b,
    0x3fef54873168b9aa,
    0x3fef387a6e756238,
    0x3fef1e9df51fdee1,
    0x3fef06fe0a31b715,
    0x3feef1a7373aa9cb,
    0x3feedea64c123422,
    0x3feece086061892d,
    0x3feebfdad5362a27,
    0x3feeb42b569d4f82,
    0x3feeab07dd485429,
    0x3feea47eb03a5585,
    0x3feea09e667f3bcd,
    0x3fee9f75e8ec5f74,
    0x3feea11473eb0187,
    0x3feea589994cce13,
    0x3feeace5422aa0db,
    0x3feeb737b0cdc5e5,
    0x3feec49182a3f090,
    0x3feed503b23e255d,
    0x3feee89f995ad3ad,
    0x3feeff76f2fb5e47,
    0x3fef199bdd85529c,
    0x3fef3720dcef9069,
    0x3fef5818dcfba487,
    0x3fef7c97337b9b5f,
    0x3fefa4afa2a490da,
    0x3fefd0765b6e4540,
];

/// 32 / ln 2, rounded to a double.
#[cfg(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"))]
const INV_LN2_N: f64 = f64::from_bits(0x40471547652b82fe);
/// 1.5 * 2^52: added to a double of magnitude below 2^51, it rounds it to an integer,
/// which then sits in the low bits of the sum.
#[cfg(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"))]
const ROUNDING_SHIFT: f64 = f64::from_bits(0x4338000000000000);
/// The cubic's coefficients of r^3, r^2 and r (its constant term is 1).
#[cfg(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"))]
const CUBIC: [f64; 3] = [
    f64::from_bits(0x3ebc6af84b912394),
    f64::from_bits(0x3f2ebfce50fac4f3),
    f64::from_bits(0x3f962e42ff0c52d6),
];

/// `x.map(f32::exp)`, with the same bits: eight at once where the CPU has x86-64-v3, one
/// by one otherwise (see the module's page).
#[inline(always)]
pub(super) fn exp8(x: [f32; 8]) -> [f32; 8] {
    // (glibc's algorithm: elsewhere `f32::exp` is another library's, whose bits it need not
    // have.)
    #[cfg(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"))]
    if crate::cpu::has_v3() {
        // SAFETY: the CPU has AVX2 and FMA (has_v3).
        let (mut out, special) = unsafe { exp8_fma(x) };
        // (Nearly never: Feline's arguments lie in [-8, 0].)
        if special != 0 {
            for (k, (o, &v)) in out.iter_mut().zip(&x).enumerate() {
                if special & (1 << k) != 0 {
                    *o = v.exp();
                }
            }
        }
        return out;
    }
    x.map(f32::exp)
}

/// The module's algorithm on eight floats, four doubles at a time, and the lanes it would
/// hand to its special cases (bit k for lane k: |x| >= 88-odd, infinities, NaN, where the
/// top twelve bits of `x` without its sign are above 0x42a), whose results here are
/// unspecified.
///
/// `#[inline(always)]`, without `#[target_feature]`: it is compiled into the caller's x86-64-v3
/// copy (`crate::cpu`), where its intrinsics inline (as a function of its own it was a call
/// a lane, and its arguments and results went through memory).
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[cfg(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"))]
#[inline(always)]
unsafe fn exp8_fma(x: [f32; 8]) -> ([f32; 8], u8) {
    use std::arch::x86_64::*;
    // SAFETY: the CPU has AVX2 and FMA (the caller's contract); the transmutes are
    // between 32-byte plain-data types.
    unsafe {
        let x = std::mem::transmute::<[f32; 8], __m256>(x);
        let top = _mm256_and_si256(
            _mm256_srli_epi32::<20>(_mm256_castps_si256(x)),
            _mm256_set1_epi32(0x7ff),
        );
        let special = _mm256_cmpgt_epi32(top, _mm256_set1_epi32(0x42a));
        let low = exp4_fma(_mm256_cvtps_pd(_mm256_castps256_ps128(x)));
        let high = exp4_fma(_mm256_cvtps_pd(_mm256_extractf128_ps::<1>(x)));
        (
            std::mem::transmute::<__m256, [f32; 8]>(_mm256_set_m128(high, low)),
            _mm256_movemask_ps(_mm256_castsi256_ps(special)) as u8,
        )
    }
}

/// exp of four doubles (floats widened), rounded to floats (see [`exp8_fma`]).
///
/// # Safety
/// The CPU must have AVX2 and FMA.
#[cfg(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"))]
#[inline(always)]
unsafe fn exp4_fma(x: std::arch::x86_64::__m256d) -> std::arch::x86_64::__m128 {
    use std::arch::x86_64::*;
    // SAFETY (the intrinsics): the CPU has AVX2 and FMA (the caller's contract).
    unsafe {
        let inv_ln2_n = _mm256_set1_pd(INV_LN2_N);
        let shift = _mm256_set1_pd(ROUNDING_SHIFT);
        // k = round(x N / ln 2), in the low bits of `rounded`; r = x N / ln 2 - k.
        let rounded = _mm256_fmadd_pd(inv_ln2_n, x, shift);
        let k_bits = _mm256_castpd_si256(rounded);
        let k = _mm256_sub_pd(rounded, shift);
        let r = _mm256_fmsub_pd(inv_ln2_n, x, k);
        // s = 2^(k / N): the table's entry k mod N, k / N added to its exponent.
        let entry = _mm256_and_si256(k_bits, _mm256_set1_epi64x(31));
        // SAFETY: every index is masked below the table's 32 entries.
        let table = _mm256_i64gather_epi64::<8>(POW2_TABLE.as_ptr().cast(), entry);
        let s = _mm256_castsi256_pd(_mm256_add_epi64(table, _mm256_slli_epi64::<47>(k_bits)));
        // 2^(r / N) ~ (c0 r + c1) r^2 + (c2 r + 1).
        // (Not `CUBIC.map`: the array's `map` stayed out of line, a call a lane.)
        let [c0, c1, c2] = CUBIC;
        let (c0, c1, c2) = (_mm256_set1_pd(c0), _mm256_set1_pd(c1), _mm256_set1_pd(c2));
        let z = _mm256_fmadd_pd(c0, r, c1);
        let r2 = _mm256_mul_pd(r, r);
        let y = _mm256_fmadd_pd(c2, r, _mm256_set1_pd(1.0));
        let y = _mm256_fmadd_pd(z, r2, y);
        _mm256_cvtpd_ps(_mm256_mul_pd(y, s))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// (On glibc, whose `expf` the fast path reproduces, as `ellipse`'s `hypot` test; the
    /// other platforms take `f32::exp` itself.)
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    #[test]
    fn eight_exponentials_have_the_bits_of_f32_exp() {
        // Every 4093rd float (all signs and exponents, about a million), then every class
        // of special value and the edges of the special range, eight at a time.
        let mut xs: Vec<f32> = (0..=u32::MAX).step_by(4093).map(f32::from_bits).collect();
        xs.extend([
            0.0,
            -0.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            88.0,
            88.72,
            89.0,
            -87.0,
            -88.0,
            -103.9,
            -104.0,
            -150.0,
            f32::MAX,
            f32::MIN,
            f32::MIN_POSITIVE,
        ]);
        // Feline's arguments, -t^2 / 2 for t in [-4, 4], densely.
        xs.extend((0..200_000).map(|i| -0.5 * (i as f32 / 25_000.0).powi(2)));
        let mut checked = 0;
        for chunk in xs.chunks(8) {
            let mut eight = [0.0f32; 8];
            eight[..chunk.len()].copy_from_slice(chunk);
            let got = exp8(eight);
            for (&x, &e) in eight.iter().zip(&got) {
                let want = x.exp();
                assert!(
                    e.to_bits() == want.to_bits() || (e.is_nan() && want.is_nan()),
                    "exp({x:e}): {e:e}, f32::exp {want:e}"
                );
                // And within an ulp of the exact value, independently of libm's float
                // function (where the result is a normal float).
                let exact = (x as f64).exp();
                if want.is_normal() && exact < f32::MAX as f64 {
                    let ulp = f64::from(f32::from_bits(want.to_bits() + 1) - want);
                    assert!((f64::from(e) - exact).abs() <= ulp, "exp({x:e})");
                }
                checked += 1;
            }
        }
        assert!(checked > 1_000_000);
    }

    #[cfg(all(target_arch = "x86_64", target_os = "linux", target_env = "gnu"))]
    #[test]
    fn the_table_holds_the_powers_of_two() {
        for (i, &bits) in POW2_TABLE.iter().enumerate() {
            let value = f64::from_bits(bits + ((i as u64) << 47));
            assert_eq!(value, 2f64.powf(i as f64 / 32.0), "entry {i}");
        }
        assert_eq!(INV_LN2_N, 32.0 / std::f64::consts::LN_2);
    }
}
