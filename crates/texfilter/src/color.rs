//! Colour encodings: the sRGB transfer function and 8-bit conversions.
//!
//! All filtering, mip generation and resolve happen in linear light (docs/design.md); these
//! functions are the only places where values cross between encoded and linear.

use std::sync::LazyLock;

use glam::Vec4;

/// How 8-bit values relate to the numbers the renderer works with.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum ColorSpace {
    /// 8-bit values are sRGB-encoded: decoded to linear before use, encoded on output.
    #[default]
    Srgb,
    /// Values are used as they are (what OpenGL does with a plain RGBA8 texture).
    Linear,
}

impl std::str::FromStr for ColorSpace {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<Self> {
        match s.to_ascii_lowercase().as_str() {
            "srgb" => Ok(ColorSpace::Srgb),
            "linear" => Ok(ColorSpace::Linear),
            other => Err(crate::Error::invalid(format!(
                "unknown colour space '{other}' (expected srgb or linear)"
            ))),
        }
    }
}

/// sRGB electro-optical transfer function: encoded value in `[0, 1]` to linear light.
pub fn srgb_to_linear(c: f32) -> f32 {
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// Inverse of [`srgb_to_linear`]; input is clamped to `[0, 1]`.
pub fn linear_to_srgb(c: f32) -> f32 {
    let c = c.clamp(0.0, 1.0);
    if c <= 0.0031308 {
        c * 12.92
    } else {
        1.055 * c.powf(1.0 / 2.4) - 0.055
    }
}

/// Decode table for 8-bit sRGB values, so decoding a texture costs one lookup per channel.
static SRGB_DECODE: LazyLock<[f32; 256]> =
    LazyLock::new(|| std::array::from_fn(|i| srgb_to_linear(i as f32 / 255.0)));

/// The decode table itself: entry v is the linear value of sRGB byte v. Hot loops take the
/// reference once (each access of the lazy static checks its state).
pub fn srgb_decode_table() -> &'static [f32; 256] {
    &SRGB_DECODE
}

/// An 8-bit channel value to the renderer's number in `space`.
///
/// ```
/// use texfilter::color::{decode_u8, ColorSpace};
/// assert_eq!(decode_u8(255, ColorSpace::Srgb), 1.0);
/// assert!((decode_u8(188, ColorSpace::Srgb) - 0.5).abs() < 0.005);
/// assert_eq!(decode_u8(51, ColorSpace::Linear), 0.2);
/// ```
pub fn decode_u8(v: u8, space: ColorSpace) -> f32 {
    match space {
        ColorSpace::Srgb => SRGB_DECODE[v as usize],
        ColorSpace::Linear => v as f32 / 255.0,
    }
}

/// The renderer's number to an 8-bit channel value in `space` (rounded, clamped).
///
/// sRGB goes through [`SrgbEncoder`]'s tables: the same byte as [`encode_u8_exact`] for
/// every float (tested on all of them), without its `powf`, which cost more than a
/// 1024x1024 trilinear frame's filtering when every pixel was encoded.
pub fn encode_u8(v: f32, space: ColorSpace) -> u8 {
    match space {
        ColorSpace::Srgb => SRGB_ENCODE.encode(v),
        ColorSpace::Linear => encode_u8_exact(v, space),
    }
}

/// The definition of [`encode_u8`]: the transfer function, then `e * 255 + 0.5` truncated
/// (NaN maps to 0 through the saturating cast).
pub fn encode_u8_exact(v: f32, space: ColorSpace) -> u8 {
    let e = match space {
        ColorSpace::Srgb => linear_to_srgb(v),
        ColorSpace::Linear => v.clamp(0.0, 1.0),
    };
    (e * 255.0 + 0.5) as u8
}

/// [`encode_u8_exact`] for sRGB by table. The exact encoder is monotonic in its input, so
/// it is a step function with 255 steps: byte `v` starts at `thresholds[v]`, the smallest
/// float that encodes to `v` or more. A float's top 16 bits (sign, exponent, 7 bits of
/// mantissa) index `start`, the byte of the smallest float with those bits; at most one
/// step then lies between it and the float itself (a bucket is 0.8 % wide, under 0.9 of a
/// byte step anywhere on the curve; checked when the tables are built), so one comparison
/// finishes it, without a branch.
pub struct SrgbEncoder {
    /// `start[bits >> 16]`: the byte of the smallest float with those top bits, for [0, 1).
    start: Vec<u8>,
    /// `thresholds[v]`: the smallest float that encodes to `v` or more (`thresholds[0]` = 0,
    /// `thresholds[256]` = infinity, so that byte 255 never steps).
    thresholds: [f32; 257],
}

static SRGB_ENCODE: LazyLock<SrgbEncoder> = LazyLock::new(SrgbEncoder::new);

/// The sRGB encoder's tables (built on first use).
pub fn srgb_encoder() -> &'static SrgbEncoder {
    &SRGB_ENCODE
}

impl SrgbEncoder {
    fn new() -> Self {
        let exact = |bits: u32| encode_u8_exact(f32::from_bits(bits), ColorSpace::Srgb);
        let one = 1.0f32.to_bits();
        let mut thresholds = [f32::INFINITY; 257];
        thresholds[0] = 0.0;
        for (v, t) in thresholds.iter_mut().enumerate().take(256).skip(1) {
            // The smallest bits in (0, one] whose float encodes to v or more.
            let (mut lo, mut hi) = (0u32, one);
            while lo < hi {
                let mid = lo + (hi - lo) / 2;
                if exact(mid) as usize >= v {
                    hi = mid;
                } else {
                    lo = mid + 1;
                }
            }
            *t = f32::from_bits(lo);
        }
        let start: Vec<u8> = (0..one >> 16).map(|k| exact(k << 16)).collect();
        // One step at most per bucket: the next bucket starts at most one byte higher.
        let next = |k: u32| start.get(k as usize + 1).copied().unwrap_or(255);
        assert!(
            (0..one >> 16).all(|k| next(k) as u16 <= start[k as usize] as u16 + 1),
            "an sRGB encoding bucket spans two steps"
        );
        SrgbEncoder { start, thresholds }
    }

    /// [`linear_to_rgba8`] in sRGB (alpha stays linear); loops over many pixels take the
    /// encoder once, through [`srgb_encoder`], instead of checking the lazy tables per pixel.
    #[inline(always)]
    pub fn encode_rgba8(&self, c: glam::Vec4) -> [u8; 4] {
        [
            self.encode(c.x),
            self.encode(c.y),
            self.encode(c.z),
            encode_u8_exact(c.w, ColorSpace::Linear),
        ]
    }

    /// The sRGB byte of linear `v`, as [`encode_u8_exact`] gives it.
    #[inline(always)]
    pub fn encode(&self, v: f32) -> u8 {
        // NaN, negatives and zero encode to 0; 1 and above to 255.
        if v.is_nan() || v <= 0.0 {
            return 0;
        }
        if v >= 1.0 {
            return 255;
        }
        let byte = self.start[(v.to_bits() >> 16) as usize];
        byte + (v >= self.thresholds[byte as usize + 1]) as u8
    }
}

/// An RGBA colour given as 8-bit values (alpha always linear) to linear floats.
pub fn rgba8_to_linear(c: [u8; 4], space: ColorSpace) -> glam::Vec4 {
    glam::Vec4::new(
        decode_u8(c[0], space),
        decode_u8(c[1], space),
        decode_u8(c[2], space),
        c[3] as f32 / 255.0,
    )
}

/// Inverse of [`rgba8_to_linear`].
#[inline(always)]
pub fn linear_to_rgba8(c: glam::Vec4, space: ColorSpace) -> [u8; 4] {
    match space {
        ColorSpace::Srgb => SRGB_ENCODE.encode_rgba8(c),
        ColorSpace::Linear => c.to_array().map(|v| encode_u8_exact(v, ColorSpace::Linear)),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn srgb_round_trips_every_byte() {
        for v in 0..=255u8 {
            assert_eq!(
                encode_u8(decode_u8(v, ColorSpace::Srgb), ColorSpace::Srgb),
                v
            );
            assert_eq!(
                encode_u8(decode_u8(v, ColorSpace::Linear), ColorSpace::Linear),
                v
            );
        }
    }

    /// The table encoder against the definition on every float from 0 to 1 (and around
    /// them): this is what makes the tables exact, since they assume the definition is
    /// monotonic.
    #[test]
    fn srgb_tables_encode_every_float_as_the_definition_does() {
        use rayon::prelude::*;
        let one = 1.0f32.to_bits();
        let mismatches: u64 = (0..=(one >> 16) + 1)
            .into_par_iter()
            .map(|k| {
                let mut bad = 0;
                for low in 0..1u32 << 16 {
                    let v = f32::from_bits((k << 16) | low);
                    bad += (encode_u8(v, ColorSpace::Srgb) != encode_u8_exact(v, ColorSpace::Srgb))
                        as u64;
                }
                bad
            })
            .sum();
        assert_eq!(mismatches, 0);
        for v in [
            f32::NAN,
            -f32::NAN,
            -0.0,
            -1e-30,
            -1.0,
            f32::NEG_INFINITY,
            f32::INFINITY,
            1.5,
            f32::MAX,
        ] {
            assert_eq!(
                encode_u8(v, ColorSpace::Srgb),
                encode_u8_exact(v, ColorSpace::Srgb),
                "{v}"
            );
        }
    }

    #[test]
    fn mid_grey_is_188_in_srgb() {
        // Average of black and white in linear light, encoded: the classic 188.
        assert_eq!(encode_u8(0.5, ColorSpace::Srgb), 188);
    }
}

/// `pixels` encoded into `out` with [`ColorSpace::Linear`]: the AVX2 kernel where the CPU
/// has it (asked once per row), [`linear_to_rgba8`] otherwise; the same bytes either way.
#[inline(always)]
pub(crate) fn encode_linear_row(out: &mut [[u8; 4]], pixels: &[Vec4]) {
    #[cfg(target_arch = "x86_64")]
    if crate::cpu::has_v3() {
        // SAFETY: the CPU has AVX2 (has_v3).
        unsafe { encode_linear_row_avx2(out, pixels) };
        return;
    }
    for (o, &c) in out.iter_mut().zip(pixels) {
        *o = linear_to_rgba8(c, ColorSpace::Linear);
    }
}

/// [`encode_linear_row`] in AVX2: eight pixels per 32-byte store, each lane the
/// arithmetic of [`linear_to_i32_sse41`] (so the same bytes); the row's last one to seven
/// pixels four at a time and one by one. Four pixels a 16-byte store had been 28
/// instructions, 7 % of a nearest frame's.
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
unsafe fn encode_linear_row_avx2(out: &mut [[u8; 4]], pixels: &[Vec4]) {
    use std::arch::x86_64::*;
    let mut outs = out.chunks_exact_mut(8);
    let mut ins = pixels.chunks_exact(8);
    // `packus` works within each 128-bit half, leaving pixels 0 2 4 6 | 1 3 5 7: this
    // puts them back in order.
    let order = _mm256_setr_epi32(0, 4, 1, 5, 2, 6, 3, 7);
    for (o, c) in (&mut outs).zip(&mut ins) {
        let at = c.as_ptr().cast::<f32>();
        // (A macro, not a closure: a closure is a function of its own, which need not
        // carry this function's AVX2 and may call every intrinsic out of line.)
        macro_rules! two {
            // SAFETY: pixels i and i + 1 of the eight, 8 floats; unaligned loads; the CPU
            // has AVX2 (this function's contract).
            ($i:expr) => {
                unsafe { linear_to_i32_avx2(_mm256_loadu_ps(at.add(4 * $i))) }
            };
        }
        let (p01, p23, p45, p67) = (two!(0), two!(2), two!(4), two!(6));
        // Negative values (NaN's i32::MIN) saturate to 0, as `as u8` does.
        let words = (_mm256_packus_epi32(p01, p23), _mm256_packus_epi32(p45, p67));
        let bytes = _mm256_permutevar8x32_epi32(_mm256_packus_epi16(words.0, words.1), order);
        // SAFETY: `o` is eight [u8; 4], 32 bytes.
        unsafe { _mm256_storeu_si256(o.as_mut_ptr().cast(), bytes) };
    }
    let mut outs = outs.into_remainder().chunks_exact_mut(4);
    let mut ins = ins.remainder().chunks_exact(4);
    for (o, c) in (&mut outs).zip(&mut ins) {
        // SAFETY: the CPU has SSE4.1 (it has AVX2).
        let four = unsafe { encode_linear_rgba8x4_sse41([c[0], c[1], c[2], c[3]]) };
        o.copy_from_slice(&four);
    }
    for (o, &c) in outs.into_remainder().iter_mut().zip(ins.remainder()) {
        // SAFETY: the CPU has SSE4.1 (it has AVX2).
        *o = unsafe { encode_linear_rgba8_sse41(c) };
    }
}

/// [`linear_to_i32_sse41`] for two pixels' channels in one vector, without its `max`
/// (the caller's unsigned saturating pack turns NaN's i32::MIN into 0 as that `max` did).
///
/// # Safety
/// The CPU must have AVX2.
#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "avx2")]
#[inline]
unsafe fn linear_to_i32_avx2(c: std::arch::x86_64::__m256) -> std::arch::x86_64::__m256i {
    use std::arch::x86_64::*;
    let e = _mm256_max_ps(_mm256_setzero_ps(), _mm256_min_ps(_mm256_set1_ps(1.0), c));
    let scaled = _mm256_add_ps(_mm256_mul_ps(e, _mm256_set1_ps(255.0)), _mm256_set1_ps(0.5));
    _mm256_cvttps_epi32(scaled)
}

/// [`linear_to_rgba8`] with [`ColorSpace::Linear`], in a few SSE4.1 instructions (the
/// scalar form was 35 instructions a pixel): the same clamp to [0, 1] (NaN kept),
/// `e * 255 + 0.5` and truncation, NaN to 0, so the same bytes (tested on every float class
/// in `tests`).
///
/// # Safety
/// The CPU must have SSE4.1.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn encode_linear_rgba8_sse41(c: Vec4) -> [u8; 4] {
    // SAFETY: the caller's contract; __m128i and [u8; 16] have the same size.
    unsafe {
        use std::arch::x86_64::*;
        let i = linear_to_i32_sse41(c);
        let bytes = _mm_packus_epi16(_mm_packus_epi32(i, i), _mm_setzero_si128());
        let b: [u8; 16] = std::mem::transmute(bytes);
        [b[0], b[1], b[2], b[3]]
    }
}

/// The channels of `c` as 0..=255 in four i32 lanes: clamped to [0, 1], `e * 255 + 0.5`,
/// truncated, NaN to 0.
///
/// # Safety
/// The CPU must have SSE4.1.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn linear_to_i32_sse41(c: Vec4) -> std::arch::x86_64::__m128i {
    // SAFETY: the caller's contract.
    unsafe {
        use std::arch::x86_64::*;
        // minps/maxps return their second operand when either is NaN: NaN stays NaN, as
        // f32::clamp keeps it.
        let e = _mm_max_ps(_mm_setzero_ps(), _mm_min_ps(_mm_set1_ps(1.0), c.into()));
        let scaled = _mm_add_ps(_mm_mul_ps(e, _mm_set1_ps(255.0)), _mm_set1_ps(0.5));
        // Truncation gives 0..=255, or i32::MIN for NaN, which the max turns into 0 (the
        // saturating `as u8` of NaN).
        _mm_max_epi32(_mm_cvttps_epi32(scaled), _mm_setzero_si128())
    }
}

/// [`encode_linear_rgba8_sse41`] for four pixels: the same per-lane arithmetic, the four
/// results packed into one vector (so the same bytes as four single calls).
///
/// # Safety
/// The CPU must have SSE4.1.
#[cfg(target_arch = "x86_64")]
#[inline(always)]
unsafe fn encode_linear_rgba8x4_sse41(c: [Vec4; 4]) -> [[u8; 4]; 4] {
    // SAFETY: the caller's contract; __m128i and [[u8; 4]; 4] have the same size.
    unsafe {
        use std::arch::x86_64::*;
        let [i0, i1, i2, i3] = [
            linear_to_i32_sse41(c[0]),
            linear_to_i32_sse41(c[1]),
            linear_to_i32_sse41(c[2]),
            linear_to_i32_sse41(c[3]),
        ];
        let bytes = _mm_packus_epi16(_mm_packus_epi32(i0, i1), _mm_packus_epi32(i2, i3));
        std::mem::transmute(bytes)
    }
}

// The linear row encoding's kernels against `linear_to_rgba8`. (x86-64 only: the SSE4.1
// and AVX2 kernels exist only there.)
#[cfg(all(test, target_arch = "x86_64"))]
mod linear_row_tests {
    use super::*;

    /// Every class of float: in range, out of range both ways, halfway points, signed
    /// zeros, subnormals, infinities and NaN.
    fn float_classes() -> Vec<f32> {
        let mut values = vec![
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5 / 255.0,
            1.5 / 255.0,
            254.5 / 255.0,
            f32::MIN_POSITIVE / 2.0,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
            -f32::NAN,
            1e30,
            -1e30,
        ];
        values.extend((0..5000).map(|i| i as f32 / 4000.0 - 0.1));
        values.extend((0..=255).map(|b| b as f32 / 255.0));
        values.extend((0..=255).map(|b| (b as f32 + 0.5) / 255.0));
        values
    }

    #[test]
    fn the_vector_linear_encoding_equals_the_scalar_one() {
        // Every class of float in every channel.
        let values = float_classes();
        // (Every x86-64 CPU since 2008 has SSE4.1; the test runs the kernel whatever the
        // dispatch chose.)
        assert!(std::is_x86_feature_detected!("sse4.1"));
        for (k, &v) in values.iter().enumerate() {
            let w = values[(k * 7 + 3) % values.len()];
            let c = Vec4::new(v, w, -v, 1.0 - w);
            assert_eq!(
                // SAFETY: the CPU has SSE4.1 (asserted above).
                unsafe { encode_linear_rgba8_sse41(c) },
                linear_to_rgba8(c, ColorSpace::Linear),
                "{c:?}"
            );
        }
        // Four at a time: each pixel of the four as the scalar encoding gives it.
        for (k, four) in values.windows(7).enumerate() {
            let pixels: [Vec4; 4] = std::array::from_fn(|p| {
                let at = |i: usize| four[(i + p + k) % 7];
                Vec4::new(at(0), at(1), at(2), at(3))
            });
            // SAFETY: the CPU has SSE4.1 (asserted above).
            let got = unsafe { encode_linear_rgba8x4_sse41(pixels) };
            assert_eq!(
                got,
                pixels.map(|c| linear_to_rgba8(c, ColorSpace::Linear)),
                "{pixels:?}"
            );
        }
    }

    #[test]
    fn a_row_encodes_as_its_pixels_one_by_one() {
        // Every row length from 0 to 29 (the eight-pixel body, the four-pixel step and
        // each remainder length), then rows of every float class in every channel.
        let values = float_classes();
        let pixel = |k: usize| {
            let at = |i: usize| values[(k * 5 + i * 11) % values.len()];
            Vec4::new(at(0), at(1), at(2), at(3))
        };
        let mut rows: Vec<Vec<Vec4>> = (0..30)
            .map(|n| {
                (0..n)
                    .map(|i| Vec4::new(i as f32 / 9.0, 1.0 - i as f32 / 7.0, f32::NAN, 0.3))
                    .collect()
            })
            .collect();
        rows.extend(
            (0..values.len())
                .step_by(61)
                .map(|k| (k..k + 61).map(pixel).collect()),
        );
        for pixels in rows {
            let n = pixels.len();
            let mut out = vec![[7u8; 4]; n];
            encode_linear_row(&mut out, &pixels);
            let want: Vec<[u8; 4]> = pixels
                .iter()
                .map(|&c| linear_to_rgba8(c, ColorSpace::Linear))
                .collect();
            assert_eq!(out, want, "row of {n}: {pixels:?}");
        }
    }
}
