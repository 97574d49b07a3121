//! The EWA walk ([`super::walk::Walk::sums`]) over a power-of-two RGBA8 level under `Repeat`, in
//! AVX2: eight texels per 256-bit instruction.
//!
//! Why a copy in raw intrinsics: the library is built for baseline x86-64, where `wide`'s
//! `f32x8` is two SSE halves, also in the x86-64-v3 copy of the hot paths; the walk's
//! loop took 181 instructions per eight texels that way (one 1024x1024 `ewa` frame: 2.9 G
//! instructions, 46 % in SSE halves); this one takes 69 with two gathers, and 91 with the
//! mix of a gather and loads that was the fastest here ([`load_words`]). Every lane does the
//! operations of the `wide` walk in the same order (no fused multiply-adds), so the sums are
//! bit for bit the same: the tests compare both walks to `ewa_sums_scalar`, and the
//! portable test run takes the `wide` one.

use std::arch::x86_64::*;

use glam::Vec2;
use wide::f32x8;

use crate::sampler::ewa::walk::{Ellipse, EwaSums, Walk, WalkLanes, WEIGHT_TABLE_SIZE};
use crate::sampler::format::Rgba8Decode;
use crate::sampler::simd::{sum_lanes, sum_lanes4};
use crate::texture::{Level, TexelFormat};

/// [`Walk::sums`] for a power-of-two RGBA8 `level` under `Repeat`, its words decoded by
/// `decode`.
///
/// # Safety
/// The CPU must have AVX2 (`crate::cpu::has_v3`); `level` must be an RGBA8 level with
/// power-of-two sides.
#[target_feature(enable = "avx2")]
pub(super) unsafe fn repeat_rgba8_sums(
    walk: &Walk,
    e: &Ellipse,
    st: Vec2,
    table: &[f32; WEIGHT_TABLE_SIZE],
    level: &Level,
    decode: Rgba8Decode,
) -> EwaSums {
    // One loop per decode: the compiler left the decode's branch inside a shared one.
    // SAFETY: the caller's contract.
    match decode {
        Rgba8Decode::Unorm => unsafe { sums::<false>(walk, e, st, table, level, &[0.0; 256]) },
        Rgba8Decode::Srgb(decode) => unsafe { sums::<true>(walk, e, st, table, level, decode) },
    }
}

/// [`repeat_rgba8_sums`] with the colour bytes through `decode` if `SRGB`.
///
/// # Safety
/// As [`repeat_rgba8_sums`].
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn sums<const SRGB: bool>(
    walk: &Walk,
    e: &Ellipse,
    st: Vec2,
    table: &[f32; WEIGHT_TABLE_SIZE],
    level: &Level,
    decode: &[f32; 256],
) -> EwaSums {
    debug_assert!(level.width().is_power_of_two() && level.height().is_power_of_two());
    debug_assert!(matches!(
        level.format(),
        TexelFormat::Rgba8Unorm | TexelFormat::Rgba8UnormSrgb
    ));
    debug_assert_eq!(
        level.rgba8_texels().len(),
        level.width() as usize * level.height() as usize
    );
    let WalkLanes {
        row,
        column,
        step_row,
        step_column,
        columns,
        steps,
    } = walk.lanes();
    // SAFETY (all intrinsics below): the CPU has AVX2 (the caller's contract).
    let v = |x: f32x8| -> __m256 { unsafe { std::mem::transmute::<f32x8, __m256>(x) } };
    let (mut row, mut column) = (v(row), v(column));
    let (step_row, step_column, columns) = (v(step_row), v(step_column), v(columns));
    let (a, b, c) = (
        _mm256_set1_ps(e.a),
        _mm256_set1_ps(e.b),
        _mm256_set1_ps(e.c),
    );
    let (st_x, st_y) = (_mm256_set1_ps(st.x), _mm256_set1_ps(st.y));
    let shear = _mm256_set1_ps(e.shear);
    let left = _mm256_set1_ps(st.x - e.half_chord);
    let top = _mm256_set1_ps(walk.t0 as f32);
    let one = _mm256_set1_ps(1.0);
    let table_size = _mm256_set1_ps(WEIGHT_TABLE_SIZE as f32);
    let last_entry = _mm256_set1_epi32(WEIGHT_TABLE_SIZE as i32 - 1);
    let x_mask = _mm256_set1_epi32(level.width() as i32 - 1);
    let y_mask = _mm256_set1_epi32(level.height() as i32 - 1);
    let shift = _mm_cvtsi32_si128(level.width().trailing_zeros() as i32);
    let words = level.rgba8_texels().as_ptr() as *const i32;
    let mut weighted = [_mm256_setzero_ps(); 4];
    let mut weight_sum = _mm256_setzero_ps();
    let mut count = _mm256_setzero_ps();
    for _ in 0..steps {
        let t = _mm256_add_ps(top, row);
        let tt = _mm256_sub_ps(t, st_y);
        let chord_start = _mm256_sub_ps(left, _mm256_mul_ps(shear, tt));
        let s = _mm256_add_ps(
            _mm256_round_ps::<{ _MM_FROUND_TO_POS_INF | _MM_FROUND_NO_EXC }>(chord_start),
            column,
        );
        let ss = _mm256_sub_ps(s, st_x);
        // a ss ss + b tt ss + c tt tt, left to right as the `wide` walk evaluates it.
        let r2 = _mm256_add_ps(
            _mm256_add_ps(
                _mm256_mul_ps(_mm256_mul_ps(a, ss), ss),
                _mm256_mul_ps(_mm256_mul_ps(b, tt), ss),
            ),
            _mm256_mul_ps(_mm256_mul_ps(c, tt), tt),
        );
        let inside = _mm256_cmp_ps::<_CMP_LT_OQ>(r2, one);
        // The weights: `walk::weights`, the table's index clamped as there.
        let entry = _mm256_min_epi32(
            _mm256_max_epi32(
                _mm256_cvttps_epi32(_mm256_mul_ps(r2, table_size)),
                _mm256_setzero_si256(),
            ),
            last_entry,
        );
        // SAFETY: every entry is clamped into the table. (A gather, where the texel words
        // and the sRGB decodes take plain loads: see `load_words`.)
        let w = unsafe { _mm256_i32gather_ps::<4>(table.as_ptr(), entry) };
        let w = _mm256_and_ps(w, inside);
        // The texels: `walk::RepeatTexels`, coordinates wrapped with masks (any integer,
        // NaN's i32::MIN included, masks into the level).
        let (s_i, t_i) = (_mm256_cvttps_epi32(s), _mm256_cvttps_epi32(t));
        let index = _mm256_or_si256(
            _mm256_sll_epi32(_mm256_and_si256(t_i, y_mask), shift),
            _mm256_and_si256(s_i, x_mask),
        );
        // SAFETY: masked coordinates lie in the level.
        let word = _mm256_and_si256(
            unsafe { load_words(words, index) },
            _mm256_castps_si256(inside),
        );
        // SAFETY: this function's contract.
        let texel = unsafe { channels::<SRGB>(word, decode) };
        for (sum, channel) in weighted.iter_mut().zip(texel) {
            *sum = _mm256_add_ps(*sum, _mm256_mul_ps(w, channel));
        }
        weight_sum = _mm256_add_ps(weight_sum, w);
        count = _mm256_add_ps(count, _mm256_and_ps(one, inside));
        // Step 8 texels on: the column wraps into the next row at most once.
        column = _mm256_add_ps(column, step_column);
        row = _mm256_add_ps(row, step_row);
        let wrapped = _mm256_cmp_ps::<_CMP_GE_OQ>(column, columns);
        column = _mm256_sub_ps(column, _mm256_and_ps(columns, wrapped));
        row = _mm256_add_ps(row, _mm256_and_ps(one, wrapped));
    }
    let w = |x: __m256| -> f32x8 { unsafe { std::mem::transmute::<__m256, f32x8>(x) } };
    EwaSums {
        weighted: sum_lanes4(weighted.map(w)),
        weight_sum: sum_lanes(w(weight_sum)),
        // (Exact: at most 2^24 texels a lane.)
        texels: sum_lanes(w(count)) as u32,
    }
}

/// Eight RGBA8 words to raw channels: the bytes as 0..255 floats (`Unorm8::load8`), the
/// colour bytes through `decode` if `SRGB` (`Srgb8::load8`, with plain loads, not gathers:
/// see [`load_words`]).
///
/// # Safety
/// The CPU must have AVX2.
#[inline(always)]
unsafe fn channels<const SRGB: bool>(word: __m256i, decode: &[f32; 256]) -> [__m256; 4] {
    // SAFETY: the CPU has AVX2 (the caller's contract); every colour byte is below the
    // table's 256 entries.
    unsafe {
        let byte = _mm256_set1_epi32(255);
        let r = _mm256_and_si256(word, byte);
        let g = _mm256_and_si256(_mm256_srli_epi32::<8>(word), byte);
        let b = _mm256_and_si256(_mm256_srli_epi32::<16>(word), byte);
        let a = _mm256_cvtepi32_ps(_mm256_srli_epi32::<24>(word));
        if SRGB {
            [lookup(decode, r), lookup(decode, g), lookup(decode, b), a]
        } else {
            [
                _mm256_cvtepi32_ps(r),
                _mm256_cvtepi32_ps(g),
                _mm256_cvtepi32_ps(b),
                a,
            ]
        }
    }
}

/// `table` at eight indices, with plain loads (see [`load_words`] for why): the sRGB
/// decodes.
///
/// # Safety
/// Every lane of `indices` below `N`.
#[inline(always)]
unsafe fn lookup<const N: usize>(table: &[f32; N], indices: __m256i) -> __m256 {
    // SAFETY: the array and arch vector types have the same size; the caller's contract.
    unsafe { std::mem::transmute::<[f32; 8], __m256>(load_lanes(table.as_ptr(), indices)) }
}

/// The words at eight indices, with plain loads (every lane's, inside the ellipse or not:
/// the masked indices all lie in the level).
///
/// Why loads here, and a gather for the weights: on the Zen 3 cores measured, that mix was
/// the fastest, though eight loads take more instructions than a gather (1024x1024 `ewa`
/// frames, medians of alternated runs, two threads unless said):
/// - round thirteen: both gathered 153 ms, both loaded 144 (linear, seven runs); sRGB 231
///   and 219 (five);
/// - round fourteen: the weights gathered 146.0 ms, all loaded 151.9 (linear, nine runs);
///   one thread 298.7 and 310.5 (seven); sRGB 216.9 and 221.0, and 222.5 with the sRGB
///   decodes gathered too (seven); in another run (five), the words gathered instead of
///   the weights 151.9, all loaded 144.0, the weights gathered 144.7.
///
/// # Safety
/// Every index in range of `words`.
#[inline(always)]
unsafe fn load_words(words: *const i32, indices: __m256i) -> __m256i {
    // SAFETY: the array and arch vector types have the same size; the caller's contract.
    unsafe { std::mem::transmute::<[i32; 8], __m256i>(load_lanes(words, indices)) }
}

/// The elements of `base` at eight indices, with plain (unaligned) loads: the texels are
/// stored as bytes, aligned to 1. The indices are read as unsigned (every caller's are
/// below 2^31), which the 32-bit lane extracts zero-extend for free: as signed, each took a
/// sign extension as well (8 of the walk's 113 instructions a step).
///
/// # Safety
/// Every lane of `indices` a valid index from `base`.
#[inline(always)]
unsafe fn load_lanes<T: Copy>(base: *const T, indices: __m256i) -> [T; 8] {
    // SAFETY: the array and arch vector types have the same size; the caller's contract.
    unsafe {
        let c = std::mem::transmute::<__m256i, [u32; 8]>(indices);
        let at = |k: usize| base.add(c[k] as usize).read_unaligned();
        [at(0), at(1), at(2), at(3), at(4), at(5), at(6), at(7)]
    }
}
