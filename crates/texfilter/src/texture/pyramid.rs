//! How a mip level is made from the one above it: an area-weighted box (exact for odd
//! sizes: the mean of every level equals the mean of level 0) or a Lanczos-3 kernel, in
//! linear light, on the exact (unrounded) values of the level above.

use glam::Vec4;

use crate::{Error, Result};

/// How each mip level is made from the one above it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum DownsampleFilter {
    /// Area-weighted box: 2x2 averaging, with exact fractional weights for odd sizes.
    /// Preserves the mean of every level.
    #[default]
    Box,
    /// Lanczos (a = 3) scaled to the reduction: sharper levels, slight ringing, negative
    /// lobes clamped at zero.
    Lanczos3,
}

impl std::str::FromStr for DownsampleFilter {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "box" => Ok(DownsampleFilter::Box),
            "lanczos" | "lanczos3" => Ok(DownsampleFilter::Lanczos3),
            other => Err(Error::invalid(format!(
                "unknown downsample filter '{other}' (expected box or lanczos3)"
            ))),
        }
    }
}

/// A level's exact linear values while the pyramid is built.
pub(super) struct FloatImage {
    pub width: u32,
    pub height: u32,
    pub texels: Vec<Vec4>,
}

/// The next smaller level (sides halved, rounded down, at least 1), or `None` at 1x1.
pub(super) fn next_level(level: &FloatImage, filter: DownsampleFilter) -> Option<FloatImage> {
    if level.width == 1 && level.height == 1 {
        return None;
    }
    let w = (level.width / 2).max(1);
    let h = (level.height / 2).max(1);
    // Separable: reduce rows first, then columns.
    let taps_x = reduction_taps(level.width, w, filter);
    let taps_y = reduction_taps(level.height, h, filter);
    let mut horizontal = vec![Vec4::ZERO; w as usize * level.height as usize];
    for y in 0..level.height as usize {
        let row = &level.texels[y * level.width as usize..][..level.width as usize];
        for (x, taps) in taps_x.iter().enumerate() {
            horizontal[y * w as usize + x] = apply_taps(taps, |i| row[i]);
        }
    }
    let mut texels = vec![Vec4::ZERO; w as usize * h as usize];
    for (y, taps) in taps_y.iter().enumerate() {
        for x in 0..w as usize {
            texels[y * w as usize + x] = apply_taps(taps, |i| horizontal[i * w as usize + x]);
        }
    }
    if filter != DownsampleFilter::Box {
        for t in &mut texels {
            *t = t.max(Vec4::ZERO);
        }
    }
    Some(FloatImage {
        width: w,
        height: h,
        texels,
    })
}

fn apply_taps(taps: &[(usize, f32)], fetch: impl Fn(usize) -> Vec4) -> Vec4 {
    taps.iter()
        .fold(Vec4::ZERO, |acc, &(i, w)| acc + fetch(i) * w)
}

/// For each of `dst` output texels, the input texels and weights that make it.
///
/// Box: output texel i covers input interval [i*r, (i+1)*r) with r = src/dst, and each input
/// texel weighs by its overlap with that interval, divided by r. Every input texel's
/// weights over all outputs sum to 1/r, so the mean is preserved exactly (up to rounding).
fn reduction_taps(src: u32, dst: u32, filter: DownsampleFilter) -> Vec<Vec<(usize, f32)>> {
    let r = src as f64 / dst as f64;
    (0..dst)
        .map(|i| match filter {
            DownsampleFilter::Box => {
                let (lo, hi) = (i as f64 * r, (i + 1) as f64 * r);
                let first = lo.floor() as usize;
                let last = (hi.ceil() as usize).min(src as usize);
                (first..last)
                    .filter_map(|j| {
                        let overlap = (hi.min(j as f64 + 1.0) - lo.max(j as f64)).max(0.0);
                        (overlap > 0.0).then_some((j, (overlap / r) as f32))
                    })
                    .collect()
            }
            DownsampleFilter::Lanczos3 => lanczos_taps(src, i, r),
        })
        .collect()
}

fn lanczos_taps(src: u32, i: u32, r: f64) -> Vec<(usize, f32)> {
    const A: f64 = 3.0;
    let centre = (i as f64 + 0.5) * r;
    let support = A * r.max(1.0);
    let first = (centre - support).floor().max(0.0) as usize;
    let last = ((centre + support).ceil() as usize).min(src as usize);
    let sinc = |x: f64| {
        if x.abs() < 1e-9 {
            1.0
        } else {
            (std::f64::consts::PI * x).sin() / (std::f64::consts::PI * x)
        }
    };
    let mut taps: Vec<(usize, f64)> = (first..last)
        .filter_map(|j| {
            let x = (j as f64 + 0.5 - centre) / r.max(1.0);
            (x.abs() < A).then(|| (j, sinc(x) * sinc(x / A)))
        })
        .collect();
    let sum: f64 = taps.iter().map(|t| t.1).sum();
    for t in &mut taps {
        t.1 /= sum;
    }
    taps.into_iter().map(|(j, w)| (j, w as f32)).collect()
}
