//! What a render produces: a linear RGBA image plus per-pixel statistics, PNG output, and
//! the writer through which tiles rendered in parallel fill the image. (The pixel filters
//! that resolve samples into it live in [`crate::resolve`]; `PixelFilter` is re-exported
//! here, where it has always been found.)

use std::path::Path;

use glam::Vec4;

use crate::color::{linear_to_rgba8, ColorSpace};
pub use crate::pixel_filter::PixelFilter;
use crate::{Error, Result};

/// Largest framebuffer side accepted.
pub const MAX_FRAMEBUFFER_SIDE: u32 = 16384;

/// A rendered frame in linear light, with what each pixel cost and covered.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct RenderedImage {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Linear RGBA, row-major, row 0 at the top.
    pub pixels: Vec<Vec4>,
    /// Texels fetched for each pixel's own samples, summed (saturating at u32::MAX: 4 bytes
    /// a pixel instead of 8 is measurably less memory traffic per frame).
    pub texels: Vec<u32>,
    /// How many of the pixel's own samples geometry covered.
    pub coverage: Vec<u32>,
    /// Samples per pixel of the render.
    pub samples_per_pixel: u32,
    /// Margin of the pixel filter (samples this many pixels away reach a pixel).
    pub filter_margin: i32,
}

impl RenderedImage {
    /// Pixel (x, y).
    pub fn pixel(&self, x: u32, y: u32) -> Vec4 {
        self.pixels[(y * self.width + x) as usize]
    }

    /// Pixels whose filter support lies entirely on geometry: every sample of the pixel
    /// and of the neighbours within the filter margin was covered.
    pub fn fully_covered(&self) -> Vec<bool> {
        let (w, h, m) = (self.width as i32, self.height as i32, self.filter_margin);
        let full: Vec<bool> = self
            .coverage
            .iter()
            .map(|&c| c == self.samples_per_pixel)
            .collect();
        (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| {
                (-m..=m).all(|dy| {
                    (-m..=m).all(|dx| {
                        let (nx, ny) = (x + dx, y + dy);
                        nx < 0 || ny < 0 || nx >= w || ny >= h || full[(ny * w + nx) as usize]
                    })
                })
            })
            .collect()
    }

    /// Mean texels fetched per pixel over `mask` (all pixels if `None`).
    pub fn mean_texels(&self, mask: Option<&[bool]>) -> f64 {
        let mut sum = 0u64;
        let mut n = 0u64;
        for (i, &t) in self.texels.iter().enumerate() {
            if mask.is_none_or(|m| m[i]) {
                sum += t as u64;
                n += 1;
            }
        }
        if n == 0 {
            0.0
        } else {
            sum as f64 / n as f64
        }
    }

    /// 8-bit RGBA, encoded per `encoding` (sRGB: the linear values are encoded; linear:
    /// written unchanged).
    pub fn to_rgba8(&self, encoding: ColorSpace) -> image::RgbaImage {
        let mut img = image::RgbaImage::new(self.width, self.height);
        for (p, c) in img.pixels_mut().zip(&self.pixels) {
            p.0 = linear_to_rgba8(*c, encoding);
        }
        img
    }

    /// Writes a PNG atomically (see [`save_png`]).
    pub fn save_png(&self, path: &Path, encoding: ColorSpace) -> Result<()> {
        save_png(&self.to_rgba8(encoding), path)
    }
}

/// Writes `img` to `path` as PNG, atomically: to a temporary name beside it first, renamed
/// when complete, so a failed run leaves no half-written file.
pub fn save_png(img: &image::RgbaImage, path: &Path) -> Result<()> {
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|e| Error::file(path, format!("cannot encode PNG: {e}")))?;
    write_atomic(path, &bytes)
}

/// Writes `bytes` to `path` through a temporary file and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let file_name = path
        .file_name()
        .ok_or_else(|| Error::file(path, "not a file path"))?;
    let mut tmp_name = std::ffi::OsString::from(".");
    tmp_name.push(file_name);
    tmp_name.push(format!(".{}.tmp", std::process::id()));
    let tmp = path.with_file_name(tmp_name);
    let io = |cause| Error::Io {
        path: path.to_path_buf(),
        cause,
    };
    std::fs::write(&tmp, bytes).map_err(io)?;
    std::fs::rename(&tmp, path).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        io(e)
    })
}

/// Checks a framebuffer size: both sides in 1..=[`MAX_FRAMEBUFFER_SIDE`].
pub fn check_size(width: u32, height: u32) -> Result<()> {
    if width == 0 || height == 0 || width > MAX_FRAMEBUFFER_SIDE || height > MAX_FRAMEBUFFER_SIDE {
        return Err(Error::invalid(format!(
            "framebuffer size {width}x{height} out of range (each side 1 to {MAX_FRAMEBUFFER_SIDE})"
        )));
    }
    Ok(())
}

/// Write access to the output image for tiles rendered in parallel.
///
/// `unsafe` buys measured speed here: writing tiles in place removed a full-image copy and
/// a per-tile allocation every frame (7.6 % of a 1024x1024 trilinear frame in the profile).
/// It is sound because tiles are disjoint rectangles of the image, each written by exactly
/// one task, and the image outlives the parallel loop that holds the writer.
pub(crate) struct ImageWriter {
    pixels: *mut Vec4,
    texels: *mut u32,
    coverage: *mut u32,
    width: usize,
    len: usize,
}

// SAFETY: see the type's documentation: concurrent writers touch disjoint elements.
unsafe impl Sync for ImageWriter {}

impl ImageWriter {
    pub fn new(image: &mut RenderedImage) -> Self {
        ImageWriter {
            pixels: image.pixels.as_mut_ptr(),
            texels: image.texels.as_mut_ptr(),
            coverage: image.coverage.as_mut_ptr(),
            width: image.width as usize,
            len: image.pixels.len(),
        }
    }

    /// The `n` pixels of row `y` from column `x0`.
    ///
    /// # Safety
    /// No other live slice may overlap them (each tile asks only for its own rows).
    #[allow(clippy::mut_from_ref)]
    pub unsafe fn row(&self, x0: i32, y: i32, n: usize) -> (&mut [Vec4], &mut [u32], &mut [u32]) {
        let start = y as usize * self.width + x0 as usize;
        assert!(start + n <= self.len && x0 as usize + n <= self.width);
        // SAFETY: in bounds (asserted) and exclusive (the caller's contract).
        unsafe {
            (
                std::slice::from_raw_parts_mut(self.pixels.add(start), n),
                std::slice::from_raw_parts_mut(self.texels.add(start), n),
                std::slice::from_raw_parts_mut(self.coverage.add(start), n),
            )
        }
    }
}
