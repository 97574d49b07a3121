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
pub fn encode_u8(v: f32, space: ColorSpace) -> u8 {
    let e = match space {
        ColorSpace::Srgb => linear_to_srgb(v),
        ColorSpace::Linear => v.clamp(0.0, 1.0),
    };
    // NaN maps to 0 through the saturating cast.
    (e * 255.0 + 0.5) as u8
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
pub fn linear_to_rgba8(c: glam::Vec4, space: ColorSpace) -> [u8; 4] {
    [
        encode_u8(c.x, space),
        encode_u8(c.y, space),
        encode_u8(c.z, space),
        encode_u8(c.w, ColorSpace::Linear),
    ]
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

    #[test]
    fn mid_grey_is_188_in_srgb() {
        // Average of black and white in linear light, encoded: the classic 188.
        assert_eq!(encode_u8(0.5, ColorSpace::Srgb), 188);
    }
}
