//! What a render produces: a linear RGBA image plus per-pixel statistics, the pixel
//! filters that resolve samples into it, and PNG output.

use std::path::Path;

use glam::Vec4;

use crate::color::{linear_to_rgba8, ColorSpace};
use crate::{Error, Result};

/// Largest framebuffer side accepted.
pub const MAX_FRAMEBUFFER_SIDE: u32 = 16384;

/// How samples are weighted into pixels at resolve time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum PixelFilter {
    /// Every sample inside the pixel square counts equally (the lecture's supersampling).
    #[default]
    Box,
    /// Separable tent of radius 1 pixel.
    Tent,
    /// Separable Gaussian, standard deviation 0.5 pixel, radius 1.5, shifted to reach zero
    /// at the radius (pbrt-v4's default).
    Gaussian,
}

impl std::str::FromStr for PixelFilter {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "box" => Ok(PixelFilter::Box),
            "tent" | "triangle" => Ok(PixelFilter::Tent),
            "gaussian" => Ok(PixelFilter::Gaussian),
            other => Err(Error::invalid(format!(
                "unknown pixel filter '{other}' (expected box, tent or gaussian)"
            ))),
        }
    }
}

impl std::fmt::Display for PixelFilter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            PixelFilter::Box => "box",
            PixelFilter::Tent => "tent",
            PixelFilter::Gaussian => "gaussian",
        })
    }
}

impl PixelFilter {
    /// Standard deviation of [`PixelFilter::Gaussian`] in pixels, before truncation: the one
    /// Gaussian that the reference resolves with and that the filters modelling the pixel
    /// (the Gaussian EWA kernel, Feline) derive theirs from.
    pub const GAUSSIAN_SIGMA: f32 = 0.5;
    /// Support radius of [`PixelFilter::Gaussian`] in pixels (3 sigma): its weight is shifted
    /// to reach zero there.
    pub const GAUSSIAN_RADIUS: f32 = 1.5;

    /// Support radius in pixels.
    pub fn radius(self) -> f32 {
        match self {
            PixelFilter::Box => 0.5,
            PixelFilter::Tent => 1.0,
            PixelFilter::Gaussian => Self::GAUSSIAN_RADIUS,
        }
    }

    /// The Gaussian's falloff exp(-x^2 / (2 sigma^2)) at `x` pixels, not truncated.
    #[inline]
    pub fn gaussian(x: f32) -> f32 {
        let sigma = Self::GAUSSIAN_SIGMA;
        (-x * x / (2.0 * (sigma * sigma))).exp()
    }

    /// The per-axis standard deviation of the filter's 1D weight in pixels (the Gaussian's
    /// after truncation and shift: 0.479), integrated numerically.
    ///
    /// ```
    /// use texfilter::framebuffer::PixelFilter;
    /// assert!((PixelFilter::Gaussian.std_1d() - 0.479).abs() < 1e-3);
    /// assert!((PixelFilter::Box.std_1d() - (1.0f32 / 12.0).sqrt()).abs() < 1e-3);
    /// ```
    pub fn std_1d(self) -> f32 {
        let r = self.radius() as f64;
        let n = 20_000;
        let (mut w_sum, mut m2) = (0.0f64, 0.0f64);
        for i in 0..n {
            let d = -r + (i as f64 + 0.5) * 2.0 * r / n as f64;
            let w = self.weight_1d(d as f32) as f64;
            w_sum += w;
            m2 += w * d * d;
        }
        (m2 / w_sum).sqrt() as f32
    }

    /// How many neighbouring pixels on each side can hold samples inside the support.
    pub fn margin(self) -> i32 {
        (self.radius() - 0.5).ceil() as i32
    }

    /// The 1D weight at distance `d` pixels from the pixel centre (separable filters).
    ///
    /// ```
    /// use texfilter::framebuffer::PixelFilter;
    /// assert_eq!(PixelFilter::Tent.weight_1d(0.5), 0.5);
    /// assert_eq!(PixelFilter::Gaussian.weight_1d(1.5), 0.0);
    /// assert!(PixelFilter::Gaussian.weight_1d(0.0) > PixelFilter::Gaussian.weight_1d(0.5));
    /// ```
    pub fn weight_1d(self, d: f32) -> f32 {
        let d = d.abs();
        match self {
            PixelFilter::Box => {
                if d <= 0.5 {
                    1.0
                } else {
                    0.0
                }
            }
            PixelFilter::Tent => (1.0 - d).max(0.0),
            PixelFilter::Gaussian => {
                let g = PixelFilter::gaussian;
                (g(d) - g(Self::GAUSSIAN_RADIUS)).max(0.0)
            }
        }
    }
}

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
