//! The pixel filters: how samples are weighted into a pixel. One definition serves the
//! resolve of every render and reference ([`crate::resolve`]) and the texture filters that
//! model the pixel (the Gaussian EWA kernel and Feline in [`crate::sampler`]), so "the
//! filter models the pixel" holds by construction. A leaf module: it imports nothing of
//! the pipeline.

use crate::{Error, Result};

/// How samples are weighted into pixels at resolve time.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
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
