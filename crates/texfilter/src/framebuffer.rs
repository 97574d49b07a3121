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

/// A GL-like 8-bit frame: every pixel encoded to RGBA8 as its tile finishes, so a frame
/// that needs neither float colour nor per-pixel statistics writes 4 bytes a pixel instead
/// of [`RenderedImage`]'s 24 (copying float tiles was 9 % of a trilinear frame). The bytes
/// are exactly [`RenderedImage::to_rgba8`]'s of the same render.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct Rgba8Frame {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// How the linear pixels were encoded (alpha always linear).
    pub encoding: ColorSpace,
    /// RGBA8, row-major, row 0 at the top.
    pub pixels: Vec<[u8; 4]>,
    /// Texels fetched by the whole frame's own samples, summed (the cost without a
    /// per-pixel buffer).
    pub texels: u64,
}

impl Rgba8Frame {
    /// Mean texels fetched per pixel over the whole frame.
    pub fn mean_texels(&self) -> f64 {
        let n = self.pixels.len();
        if n == 0 {
            0.0
        } else {
            self.texels as f64 / n as f64
        }
    }

    /// The frame as an `image` buffer.
    pub fn to_image(&self) -> image::RgbaImage {
        let bytes = self.pixels.iter().flatten().copied().collect();
        image::RgbaImage::from_raw(self.width, self.height, bytes)
            .expect("width x height pixels by construction")
    }

    /// Writes a PNG atomically (see [`save_png`]).
    pub fn save_png(&self, path: &Path) -> Result<()> {
        save_png(&self.to_image(), path)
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

/// One row of a finished tile, as the renderer hands it to a [`TileWriter`]: colours,
/// texels fetched, and coverage (per-pixel hits of a one-sample pass, or sample counts).
pub(crate) struct TileRow<'a> {
    pub pixels: &'a [Vec4],
    pub texels: &'a [u32],
    pub coverage: Coverage<'a>,
}

impl<'a> TileRow<'a> {
    /// A row of colours only, for a writer that does not read texels and coverage per
    /// pixel ([`TileWriter::READS_PIXEL_STATS`]).
    pub fn colors_only(pixels: &'a [Vec4]) -> Self {
        TileRow {
            pixels,
            texels: &[],
            coverage: Coverage::Hits(&[]),
        }
    }
}

/// Coverage of a [`TileRow`].
pub(crate) enum Coverage<'a> {
    /// One sample per pixel: whether it was hit.
    Hits(&'a [bool]),
    /// Covered samples per pixel.
    Counts(&'a [u32]),
}

/// Where the renderer's tiles go: the float [`RenderedImage`] ([`ImageWriter`]) or the
/// 8-bit [`Rgba8Frame`] ([`Rgba8Writer`]).
pub(crate) trait TileWriter: Sync {
    /// Whether [`TileWriter::write_row`] reads each pixel's texels and coverage. When not,
    /// a one-sample pass with the box filter counts only its tile's texels, hands rows of
    /// colours only ([`TileRow::colors_only`]) and the total to
    /// [`TileWriter::add_texels`], and clears and writes no per-pixel counts or hits.
    const READS_PIXEL_STATS: bool;

    /// Writes `row` at column `x0` of row `y`.
    ///
    /// # Safety
    /// No other task writes the same pixels at the same time (each tile writes its own).
    unsafe fn write_row(&self, x0: i32, y: i32, row: TileRow<'_>);

    /// Adds `texels` fetched by rows written without per-pixel counts. Called only where
    /// [`TileWriter::READS_PIXEL_STATS`] is false.
    fn add_texels(&self, texels: u64);
}

impl TileWriter for ImageWriter {
    const READS_PIXEL_STATS: bool = true;

    fn add_texels(&self, _: u64) {
        unreachable!("add_texels on a writer that reads per-pixel texel counts")
    }

    #[inline(always)]
    unsafe fn write_row(&self, x0: i32, y: i32, row: TileRow<'_>) {
        // SAFETY: the caller's contract.
        let (pixels, texels, coverage) = unsafe { self.row(x0, y, row.pixels.len()) };
        pixels.copy_from_slice(row.pixels);
        texels.copy_from_slice(row.texels);
        match row.coverage {
            // A loop of its own: it vectorizes (a zip with the other arrays did not).
            Coverage::Hits(hits) => {
                for (c, &hit) in coverage.iter_mut().zip(hits) {
                    *c = hit as u32;
                }
            }
            Coverage::Counts(counts) => coverage.copy_from_slice(counts),
        }
    }
}

/// Write access to an [`Rgba8Frame`] for tiles rendered in parallel: pixels are encoded as
/// they are written, texel counts summed into one total. Sound for the reasons
/// [`ImageWriter`] is.
pub(crate) struct Rgba8Writer {
    pixels: *mut [u8; 4],
    width: usize,
    len: usize,
    encoding: ColorSpace,
    texels: std::sync::atomic::AtomicU64,
}

// SAFETY: concurrent writers touch disjoint pixels; the texel total is atomic.
unsafe impl Sync for Rgba8Writer {}

impl Rgba8Writer {
    pub fn new(frame: &mut Rgba8Frame) -> Self {
        Rgba8Writer {
            pixels: frame.pixels.as_mut_ptr(),
            width: frame.width as usize,
            len: frame.pixels.len(),
            encoding: frame.encoding,
            texels: 0.into(),
        }
    }

    /// The texels fetched by every row written so far.
    pub fn texels(&self) -> u64 {
        self.texels.load(std::sync::atomic::Ordering::Relaxed)
    }
}

impl TileWriter for Rgba8Writer {
    const READS_PIXEL_STATS: bool = false;

    #[inline(always)]
    fn add_texels(&self, texels: u64) {
        self.texels
            .fetch_add(texels, std::sync::atomic::Ordering::Relaxed);
    }

    #[inline(always)]
    unsafe fn write_row(&self, x0: i32, y: i32, row: TileRow<'_>) {
        let n = row.pixels.len();
        let start = y as usize * self.width + x0 as usize;
        assert!(start + n <= self.len && x0 as usize + n <= self.width);
        // SAFETY: in bounds (asserted) and exclusive (the caller's contract).
        let out = unsafe { std::slice::from_raw_parts_mut(self.pixels.add(start), n) };
        match self.encoding {
            ColorSpace::Linear => crate::color::encode_linear_row(out, row.pixels),
            ColorSpace::Srgb => {
                let srgb = crate::color::srgb_encoder();
                for (o, &c) in out.iter_mut().zip(row.pixels) {
                    *o = srgb.encode_rgba8(c);
                }
            }
        }
        // Rows of a resolve of several samples or a wider filter carry their counts
        // (`colors_only` rows none).
        if !row.texels.is_empty() {
            self.add_texels(row.texels.iter().map(|&t| t as u64).sum());
        }
    }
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
