//! How a mip level is made from the one above it: an area-weighted box (exact for odd
//! sizes: the mean of every level equals the mean of level 0) or a Lanczos-3 kernel, in
//! linear light, on the exact (unrounded) values of the level above.

use std::collections::VecDeque;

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

/// Every level below a `width` x `height` level 0, made row by row: `row(y, out)` writes
/// level 0's row y (exact linear values) into `out`, and `emit(k, row)` receives each row of
/// level k (1, 2, ...) as soon as it is made, top to bottom within a level. Each level keeps
/// only the few rows of the level above that its next row still needs (two for a
/// power-of-two box), so building the pyramid of an 8192x8192 texture holds no full-size
/// float copy of any level (level 0 at 16 bytes a texel was 1 GiB, and the horizontal pass
/// another half of that). The values are exactly those of reducing whole levels one after
/// the other (the same taps, applied in the same order: tested against the tests' `next_level`).
pub(super) fn reduce_rows(
    width: u32,
    height: u32,
    filter: DownsampleFilter,
    mut row: impl FnMut(u32, &mut Vec<Vec4>),
    mut emit: impl FnMut(usize, &[Vec4]),
) {
    let Some(mut first) = Reducer::new(width, height, filter) else {
        return;
    };
    let mut texels = Vec::with_capacity(width as usize);
    for y in 0..height {
        texels.clear();
        row(y, &mut texels);
        first.push(y as usize, &texels, 1, &mut emit);
    }
}

/// The sides of every level below a `width` x `height` level 0, halved (rounded down, at
/// least 1) down to 1x1.
pub(super) fn sizes_below(mut width: u32, mut height: u32) -> Vec<(u32, u32)> {
    let mut sizes = Vec::new();
    while width > 1 || height > 1 {
        (width, height) = ((width / 2).max(1), (height / 2).max(1));
        sizes.push((width, height));
    }
    sizes
}

/// One level being made from the rows of the level above, which arrive in order.
struct Reducer {
    width: u32,
    taps_x: Vec<Vec<(usize, f32)>>,
    taps_y: Vec<Vec<(usize, f32)>>,
    /// Lanczos's negative lobes are clamped at zero (the box has none).
    clamp: bool,
    /// Rows of the level above, reduced horizontally, with their row index: those that the
    /// next rows of this level still need.
    window: VecDeque<(usize, Vec<Vec4>)>,
    /// This level's next row to make.
    next_row: usize,
    /// The level below, fed this level's rows as they are made (none at 1x1).
    below: Option<Box<Reducer>>,
}

impl Reducer {
    /// The reducer of the level below one of `src_width` x `src_height`, or `None` at 1x1.
    fn new(src_width: u32, src_height: u32, filter: DownsampleFilter) -> Option<Self> {
        if src_width == 1 && src_height == 1 {
            return None;
        }
        let (width, height) = ((src_width / 2).max(1), (src_height / 2).max(1));
        Some(Reducer {
            width,
            taps_x: reduction_taps(src_width, width, filter),
            taps_y: reduction_taps(src_height, height, filter),
            clamp: filter != DownsampleFilter::Box,
            window: VecDeque::new(),
            next_row: 0,
            below: Reducer::new(width, height, filter).map(Box::new),
        })
    }

    /// Row `y` of the level above, in order: makes every row of this level (level `level`)
    /// that has all its input now, hands it to `emit`, and feeds it to the levels below.
    fn push(
        &mut self,
        y: usize,
        row: &[Vec4],
        level: usize,
        emit: &mut impl FnMut(usize, &[Vec4]),
    ) {
        let reduced = self
            .taps_x
            .iter()
            .map(|t| apply_taps(t, |i| row[i]))
            .collect();
        self.window.push_back((y, reduced));
        while let Some(taps) = self.taps_y.get(self.next_row) {
            if taps.last().is_some_and(|&(last, _)| last > y) {
                break; // waits for a later row
            }
            let first_held = self.window.front().map_or(0, |r| r.0);
            let held = |i: usize| &self.window[i - first_held].1;
            let mut out: Vec<Vec4> = (0..self.width as usize)
                .map(|x| apply_taps(taps, |i| held(i)[x]))
                .collect();
            if self.clamp {
                for t in &mut out {
                    *t = t.max(Vec4::ZERO);
                }
            }
            emit(level, &out);
            if let Some(below) = &mut self.below {
                below.push(self.next_row, &out, level + 1, emit);
            }
            self.next_row += 1;
            // Drop the rows that no later row of this level reads.
            let needed = self
                .taps_y
                .get(self.next_row)
                .and_then(|t| t.first())
                .map_or(usize::MAX, |t| t.0);
            while self.window.front().is_some_and(|r| r.0 < needed) {
                self.window.pop_front();
            }
        }
    }
}

/// A level's exact linear values, for the whole-level reduction.
#[cfg(test)]
pub(super) struct FloatImage {
    pub width: u32,
    pub height: u32,
    pub texels: Vec<Vec4>,
}

/// The next smaller level (sides halved, rounded down, at least 1), or `None` at 1x1: the
/// whole-level reduction that [`reduce_rows`] must equal (the tests' reference).
#[cfg(test)]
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

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn row_by_row_levels_equal_whole_level_reduction_bit_for_bit() {
        let mut state = 0x9E37_79B9_u32;
        let mut value = move || {
            state = state.wrapping_mul(1_664_525).wrapping_add(1_013_904_223);
            (state >> 8) as f32 / (1u32 << 24) as f32
        };
        // Powers of two, odd sides (3-row box taps), a row and a column, one texel.
        for (w, h) in [(16, 16), (7, 5), (64, 33), (1, 9), (13, 1), (1, 1), (40, 3)] {
            let texels: Vec<Vec4> = (0..w * h)
                .map(|_| Vec4::new(value(), value(), value(), value()))
                .collect();
            for filter in [DownsampleFilter::Box, DownsampleFilter::Lanczos3] {
                let sizes = sizes_below(w, h);
                let mut got: Vec<Vec<Vec4>> = vec![Vec::new(); sizes.len()];
                let row = |y: u32, out: &mut Vec<Vec4>| {
                    out.extend_from_slice(&texels[(y * w) as usize..((y + 1) * w) as usize])
                };
                reduce_rows(w, h, filter, row, |k, r| got[k - 1].extend_from_slice(r));
                // The whole-level cascade, each level from the exact one above.
                let mut exact = FloatImage {
                    width: w,
                    height: h,
                    texels: texels.clone(),
                };
                let mut k = 0;
                while let Some(next) = next_level(&exact, filter) {
                    assert_eq!(
                        (next.width, next.height),
                        sizes[k],
                        "{w}x{h} {filter:?} level {}",
                        k + 1
                    );
                    let bits = |v: &[Vec4]| -> Vec<u32> {
                        v.iter()
                            .flat_map(|t| t.to_array())
                            .map(f32::to_bits)
                            .collect()
                    };
                    assert_eq!(
                        bits(&got[k]),
                        bits(&next.texels),
                        "{w}x{h} {filter:?} level {}",
                        k + 1
                    );
                    exact = next;
                    k += 1;
                }
                assert_eq!(k, sizes.len(), "{w}x{h} {filter:?}");
            }
        }
    }
}
