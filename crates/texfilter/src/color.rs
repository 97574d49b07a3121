//! Colour encodings: the sRGB transfer function and 8-bit conversions.
//!
//! All filtering, mip generation and resolve happen in linear light (docs/design.md); these
//! functions are the only places where values cross between encoded and linear.

use std::sync::LazyLock;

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
