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
            ColorSpace::Linear => encode_linear_row(out, row.pixels),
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

/// `pixels` encoded into `out` with [`ColorSpace::Linear`]: the AVX2 kernel where the CPU
/// has it (asked once per row), [`linear_to_rgba8`] otherwise; the same bytes either way.
#[inline(always)]
fn encode_linear_row(out: &mut [[u8; 4]], pixels: &[Vec4]) {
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

// (x86-64 only: the SSE4.1 kernel it checks exists only there.)
#[cfg(all(test, target_arch = "x86_64"))]
mod tests {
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
