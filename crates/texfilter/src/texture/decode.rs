//! Reading image files into textures, with limits that follow the file's size: a header
//! that claims a huge image from a few bytes is refused before anything is allocated.

use std::path::Path;

use crate::color::ColorSpace;
use crate::{Error, Result};

use super::pyramid::DownsampleFilter;
use super::storage::{Level, Texture, DEFAULT_MAX_TEXTURE_SIDE};

/// Texels an image file may always decode to, whatever its size: 2048x2048 (16 MiB of
/// RGBA8; building its pyramid peaks near 36 bytes a texel, about 150 MiB).
pub const TEXEL_FLOOR: u64 = 2048 * 2048;

/// Texels an image file may decode to per byte of file, above [`TEXEL_FLOOR`].
///
/// Deflate (PNG) cannot expand a byte to more than 1032 bytes, which is at most 344 texels
/// of 8-bit RGB; a baseline JPEG needs a few bits per 8x8 block and channel, under 512
/// texels a byte. Real textures (photographs, paintings, scans) stay far below: a few
/// texels a byte. Formats with runs or skips (1-bit PNG, BMP and TGA RLE, QOI, WebP
/// lossless, GIF) can claim an image of any size in a few bytes; they are admitted up to
/// this ratio. So a 16384x16384 texture needs a file of at least 256 KiB.
pub const TEXELS_PER_FILE_BYTE: u64 = 1024;

/// The most texels an image file of `file_bytes` bytes may decode to:
/// `max(TEXEL_FLOOR, TEXELS_PER_FILE_BYTE * file_bytes)`.
pub fn texel_limit(file_bytes: usize) -> u64 {
    TEXEL_FLOOR.max(TEXELS_PER_FILE_BYTE.saturating_mul(file_bytes as u64))
}

/// What an image decoder may allocate to read a header (and, added to 16 bytes a texel,
/// to decode).
const HEADER_ALLOC: u64 = 16 << 20;

/// Limits applied when loading textures from files (besides the texel budget of
/// [`texel_limit`], which follows the file's size).
#[derive(Clone, Copy, Debug)]
pub struct TextureLimits {
    /// Largest width or height accepted.
    pub max_side: u32,
}

impl Default for TextureLimits {
    fn default() -> Self {
        TextureLimits {
            max_side: DEFAULT_MAX_TEXTURE_SIDE,
        }
    }
}

impl Texture {
    /// Loads an image file (what the `image` crate decodes as built here: PNG, JPEG, BMP,
    /// GIF, TGA, TIFF, WebP, Radiance HDR, QOI; not OpenEXR).
    ///
    /// Errors name the file: missing, unreadable, corrupt, empty, or above `limits` or the
    /// texel budget of [`texel_limit`] (see [`Texture::decode`]).
    pub fn load(
        path: &Path,
        color_space: ColorSpace,
        filter: DownsampleFilter,
        limits: TextureLimits,
    ) -> Result<Self> {
        let bytes = std::fs::read(path)
            .map_err(|e| Error::file(path, format!("cannot open texture: {e}")))?;
        Texture::decode(&bytes, path, color_space, filter, limits)
    }

    /// Decodes an image file held in memory; `name` is the file errors name.
    ///
    /// The work is bounded by the input: the image must have at most `limits.max_side`
    /// texels per side and at most [`texel_limit`]`(bytes.len())` texels, checked from its
    /// header before anything is decoded; the decoder may then allocate at most 16 bytes
    /// a texel (the widest format it produces, RGBA f32) plus 16 MiB
    /// ([`image::Limits::max_alloc`]). So a 1 KB file that claims to be 16384x16384 is an
    /// error before a buffer is allocated.
    pub fn decode(
        bytes: &[u8],
        name: &Path,
        color_space: ColorSpace,
        filter: DownsampleFilter,
        limits: TextureLimits,
    ) -> Result<Self> {
        let reader = |image_limits: image::Limits| {
            let mut r = image::ImageReader::new(std::io::Cursor::new(bytes))
                .with_guessed_format()
                .map_err(|e| Error::file(name, format!("cannot read texture: {e}")))?;
            refuse_exr(r.format(), name)?;
            r.limits(image_limits);
            Ok::<_, Error>(r)
        };
        let mut header_limits = image::Limits::default();
        header_limits.max_alloc = Some(HEADER_ALLOC);
        let (w, h) = reader(header_limits.clone())?
            .into_dimensions()
            .map_err(|e| Error::file(name, format!("not a readable image: {e}")))?;
        check_size(name, w, h, limits)?;
        let texels = w as u64 * h as u64;
        let budget = texel_limit(bytes.len());
        if texels > budget {
            return Err(Error::file(
                name,
                format!(
                    "texture is {w}x{h} ({texels} texels) in a file of {} bytes: above the \
                     limit of {budget} texels for its size (max(2048x2048, {TEXELS_PER_FILE_BYTE} \
                     per byte))",
                    bytes.len()
                ),
            ));
        }
        let mut decode_limits = header_limits;
        decode_limits.max_image_width = Some(limits.max_side);
        decode_limits.max_image_height = Some(limits.max_side);
        decode_limits.max_alloc = Some(texels * 16 + HEADER_ALLOC);
        let img = reader(decode_limits)?
            .decode()
            .map_err(|e| Error::file(name, format!("not a readable image: {e}")))?;
        let rgba = img.into_rgba8();
        let (width, height) = rgba.dimensions();
        let texels = texels_of(rgba.into_raw());
        let base = Level::from_rgba8(width, height, texels, color_space)
            .map_err(|e| Error::file(name, e))?;
        Ok(Texture::from_level(base, color_space, filter))
    }
}

/// OpenEXR is an output format here (`texfilter render -o out.exr`, the float image), not
/// a texture format: the `image` crate is built without its EXR decoder, which would be
/// one more decoder of untrusted files beside those the fuzz target covers. A file of it
/// is refused by name with that reason, not the decoder's "unsupported format".
fn refuse_exr(format: Option<image::ImageFormat>, name: &Path) -> Result<()> {
    if format == Some(image::ImageFormat::OpenExr) {
        return Err(Error::file(
            name,
            "OpenEXR is not read as a texture (it is texfilter's float output format): \
             convert it to PNG",
        ));
    }
    Ok(())
}

/// RGBA bytes as texels, in the same allocation when it allows (an 8192x8192 texture's
/// copy was 256 MiB more at the peak of a load).
fn texels_of(bytes: Vec<u8>) -> Vec<[u8; 4]> {
    if bytes.len() % 4 != 0 || bytes.capacity() % 4 != 0 {
        return bytes
            .chunks_exact(4)
            .map(|p| [p[0], p[1], p[2], p[3]])
            .collect();
    }
    let mut bytes = std::mem::ManuallyDrop::new(bytes);
    let (ptr, len, capacity) = (bytes.as_mut_ptr(), bytes.len(), bytes.capacity());
    // SAFETY: `[u8; 4]` has the size of four `u8`s and their alignment (1), so the
    // allocation of `capacity` bytes is exactly one of `capacity / 4` texels, freed with
    // the same layout; the first `len / 4` texels are the initialized bytes; `bytes` is
    // not used or dropped again.
    unsafe { Vec::from_raw_parts(ptr.cast::<[u8; 4]>(), len / 4, capacity / 4) }
}

fn check_size(path: &Path, w: u32, h: u32, limits: TextureLimits) -> Result<()> {
    if w == 0 || h == 0 {
        return Err(Error::file(path, format!("empty image ({w}x{h})")));
    }
    if w > limits.max_side || h > limits.max_side {
        return Err(Error::file(
            path,
            format!(
                "texture is {w}x{h}, above the limit of {} per side",
                limits.max_side
            ),
        ));
    }
    Ok(())
}
