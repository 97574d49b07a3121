//! Error measures of a render against the reference (docs/design.md, "Metrics"). Rendering
//! and timing a filter to measure it is experiment code: `report::measure_filter`.
//!
//! Every error is computed on the 8-bit encoded images (what a viewer sees and what other
//! tools compare), RGB channels only, over two pixel sets: the pixels the geometry covers
//! fully (the reference's [`crate::framebuffer::RenderedImage::fully_covered`]: sky and partly covered
//! silhouette pixels measure edge antialiasing, not texture filtering) and the whole image.

use image::RgbaImage;

use crate::{Error, Result};

/// SSIM's window: Gaussian with standard deviation 1.5 pixels, 11 taps (Wang et al. 2004).
const SSIM_SIGMA: f64 = 1.5;
const SSIM_RADIUS: i64 = 5;
/// SSIM's stabilizing constants for 8-bit values: (K1 L)^2 and (K2 L)^2, K1 .01, K2 .03.
const SSIM_C1: f64 = (0.01 * 255.0) * (0.01 * 255.0);
const SSIM_C2: f64 = (0.03 * 255.0) * (0.03 * 255.0);

/// Which pixels a measure runs over: `None` is the whole image, `Some(mask)` the pixels
/// whose entry is true.
pub type Mask<'a> = Option<&'a [bool]>;

fn check_same_size(a: &RgbaImage, b: &RgbaImage, mask: Mask) -> Result<()> {
    if a.dimensions() != b.dimensions() {
        return Err(Error::invalid(format!(
            "images differ in size: {}x{} and {}x{}",
            a.width(),
            a.height(),
            b.width(),
            b.height()
        )));
    }
    if let Some(m) = mask {
        if m.len() != (a.width() * a.height()) as usize {
            return Err(Error::invalid(format!(
                "mask has {} entries for a {}x{} image",
                m.len(),
                a.width(),
                a.height()
            )));
        }
    }
    Ok(())
}

/// Sum of `f(reference channel, test channel)` over the RGB channels of the pixels in
/// `mask`, and the number of channel values summed.
fn sum_channels(a: &RgbaImage, b: &RgbaImage, mask: Mask, f: impl Fn(f64) -> f64) -> (f64, u64) {
    let mut sum = 0.0;
    let mut n = 0u64;
    for (i, (p, q)) in a.pixels().zip(b.pixels()).enumerate() {
        if mask.is_none_or(|m| m[i]) {
            for c in 0..3 {
                sum += f(p.0[c] as f64 - q.0[c] as f64);
            }
            n += 3;
        }
    }
    (sum, n)
}

/// Peak signal-to-noise ratio in dB of the 8-bit RGB values: 10 log10(255^2 / MSE).
/// Infinite for identical images, NaN when the mask selects no pixel.
pub fn psnr(reference: &RgbaImage, test: &RgbaImage, mask: Mask) -> Result<f64> {
    check_same_size(reference, test, mask)?;
    let (sum, n) = sum_channels(reference, test, mask, |d| d * d);
    if n == 0 {
        return Ok(f64::NAN);
    }
    Ok(10.0 * (255.0 * 255.0 / (sum / n as f64)).log10())
}

/// Mean absolute error of the 8-bit RGB values, in 8-bit levels (0 to 255). NaN when the
/// mask selects no pixel.
pub fn mae(reference: &RgbaImage, test: &RgbaImage, mask: Mask) -> Result<f64> {
    check_same_size(reference, test, mask)?;
    let (sum, n) = sum_channels(reference, test, mask, f64::abs);
    Ok(if n == 0 { f64::NAN } else { sum / n as f64 })
}

/// The normalized 1D Gaussian window of SSIM.
fn ssim_window() -> Vec<f64> {
    let w: Vec<f64> = (-SSIM_RADIUS..=SSIM_RADIUS)
        .map(|k| (-((k * k) as f64) / (2.0 * SSIM_SIGMA * SSIM_SIGMA)).exp())
        .collect();
    let sum: f64 = w.iter().sum();
    w.into_iter().map(|x| x / sum).collect()
}

/// Separable Gaussian blur; near the border the window is cut off and its remaining
/// weights renormalized, so every pixel gets local statistics of its own neighbourhood
/// (the border pixels matter here: the masked mean must be defined for every pixel).
fn blur(values: &[f64], w: usize, h: usize, window: &[f64]) -> Vec<f64> {
    let pass = |src: &[f64], horizontal: bool| -> Vec<f64> {
        let mut out = vec![0.0; src.len()];
        for y in 0..h {
            for x in 0..w {
                let (mut acc, mut norm) = (0.0, 0.0);
                for (t, &wt) in window.iter().enumerate() {
                    let d = t as i64 - SSIM_RADIUS;
                    let (sx, sy) = if horizontal {
                        (x as i64 + d, y as i64)
                    } else {
                        (x as i64, y as i64 + d)
                    };
                    if sx >= 0 && sy >= 0 && (sx as usize) < w && (sy as usize) < h {
                        acc += wt * src[sy as usize * w + sx as usize];
                        norm += wt;
                    }
                }
                out[y * w + x] = acc / norm;
            }
        }
        out
    };
    pass(&pass(values, true), false)
}

/// The SSIM map of one channel (Wang et al. 2004).
fn ssim_channel(x: &[f64], y: &[f64], w: usize, h: usize, window: &[f64]) -> Vec<f64> {
    let product = |a: &[f64], b: &[f64]| a.iter().zip(b).map(|(p, q)| p * q).collect::<Vec<_>>();
    let mx = blur(x, w, h, window);
    let my = blur(y, w, h, window);
    let mxx = blur(&product(x, x), w, h, window);
    let myy = blur(&product(y, y), w, h, window);
    let mxy = blur(&product(x, y), w, h, window);
    (0..x.len())
        .map(|i| {
            let (ux, uy) = (mx[i], my[i]);
            let vx = mxx[i] - ux * ux;
            let vy = myy[i] - uy * uy;
            let cxy = mxy[i] - ux * uy;
            ((2.0 * ux * uy + SSIM_C1) * (2.0 * cxy + SSIM_C2))
                / ((ux * ux + uy * uy + SSIM_C1) * (vx + vy + SSIM_C2))
        })
        .collect()
}

/// The per-pixel SSIM of the 8-bit RGB values (each channel on its own, then averaged):
/// 11x11 Gaussian window of standard deviation 1.5, K1 = 0.01, K2 = 0.03, L = 255; the
/// window is cut off at the image border and renormalized.
pub fn ssim_map(reference: &RgbaImage, test: &RgbaImage) -> Result<Vec<f64>> {
    check_same_size(reference, test, None)?;
    let (w, h) = (reference.width() as usize, reference.height() as usize);
    let window = ssim_window();
    let mut total = vec![0.0; w * h];
    for c in 0..3 {
        let channel = |img: &RgbaImage| img.pixels().map(|p| p.0[c] as f64).collect::<Vec<_>>();
        let map = ssim_channel(&channel(reference), &channel(test), w, h, &window);
        for (t, v) in total.iter_mut().zip(map) {
            *t += v / 3.0;
        }
    }
    Ok(total)
}

/// The NVIDIA FLIP error map (LDR-FLIP, nv-flip crate, 67 pixels per degree) of the 8-bit
/// RGB values, read as sRGB: one value in [0, 1] per pixel.
pub fn flip_map(reference: &RgbaImage, test: &RgbaImage) -> Result<Vec<f32>> {
    check_same_size(reference, test, None)?;
    let rgb = |img: &RgbaImage| {
        let data: Vec<u8> = img
            .pixels()
            .flat_map(|p| [p.0[0], p.0[1], p.0[2]])
            .collect();
        nv_flip::FlipImageRgb8::with_data(img.width(), img.height(), &data)
    };
    let map = nv_flip::flip(
        rgb(reference),
        rgb(test),
        nv_flip::DEFAULT_PIXELS_PER_DEGREE,
    );
    Ok(map.to_vec())
}

/// Mean of `values` over `mask`; NaN when the mask selects nothing.
pub fn mean_over<T: Copy + Into<f64>>(values: &[T], mask: Mask) -> f64 {
    let (mut sum, mut n) = (0.0, 0u64);
    for (i, &v) in values.iter().enumerate() {
        if mask.is_none_or(|m| m[i]) {
            sum += v.into();
            n += 1;
        }
    }
    if n == 0 {
        f64::NAN
    } else {
        sum / n as f64
    }
}

/// Every error measure of one image against the reference, over the fully covered pixels
/// (`*_covered`, the ones that rank filters) and over the whole image (`*_all`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct ErrorMetrics {
    /// PSNR (dB) over the fully covered pixels.
    pub psnr_covered: f64,
    /// PSNR (dB) over the whole image.
    pub psnr_all: f64,
    /// Mean SSIM over the fully covered pixels.
    pub ssim_covered: f64,
    /// Mean SSIM over the whole image.
    pub ssim_all: f64,
    /// Mean absolute error (8-bit levels) over the fully covered pixels.
    pub mae_covered: f64,
    /// Mean absolute error (8-bit levels) over the whole image.
    pub mae_all: f64,
    /// Mean FLIP over the fully covered pixels.
    pub flip_covered: f64,
    /// Mean FLIP over the whole image.
    pub flip_all: f64,
}

/// The error measures of `test` against `reference` (8-bit images of the same size) with
/// `covered` the fully covered pixels; also returns the FLIP map for the error picture.
pub fn compare_images(
    reference: &RgbaImage,
    test: &RgbaImage,
    covered: &[bool],
) -> Result<(ErrorMetrics, Vec<f32>)> {
    let covered = Some(covered);
    let ssim = ssim_map(reference, test)?;
    let flip = flip_map(reference, test)?;
    let metrics = ErrorMetrics {
        psnr_covered: psnr(reference, test, covered)?,
        psnr_all: psnr(reference, test, None)?,
        ssim_covered: mean_over(&ssim, covered),
        ssim_all: mean_over(&ssim, None),
        mae_covered: mae(reference, test, covered)?,
        mae_all: mae(reference, test, None)?,
        flip_covered: mean_over(&flip, covered),
        flip_all: mean_over(&flip, None),
    };
    Ok((metrics, flip))
}
