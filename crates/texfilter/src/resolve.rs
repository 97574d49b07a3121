//! The resolve: pixel filters, and the accumulation of a tile's sample passes into its
//! pixels.
//!
//! A pixel is the filter-weighted mean of the samples within the filter's support: its own
//! and, for the tent and the Gaussian, those of the neighbours within the filter margin.
//! Passes arrive one at a time (see [`crate::pipeline`]); each pixel adds them in the same
//! order on every thread, so the result is bit-identical for any thread count.
//! The reference ([`crate::reference`], feature `metrics`) resolves with these filters too.

use glam::Vec4;

use crate::raster::quads::PassBuffer;
use crate::raster::ONE;
use crate::tiling::TileRect;

pub use crate::pixel_filter::PixelFilter;

/// Largest pixel-filter margin (pixels on each side whose samples reach a pixel).
const MAX_MARGIN: usize = 2;

/// The pixel filter's 1D weight tabulated by signed distance in fixed-point units, made once
/// per frame (positions are integers in those units, so the table is exact).
pub(crate) struct FilterTable {
    weights: Vec<f32>,
    origin: i64,
}

impl FilterTable {
    pub fn new(filter: PixelFilter) -> Self {
        if filter == PixelFilter::Box {
            // The box path never reads the table.
            return FilterTable {
                weights: Vec::new(),
                origin: 0,
            };
        }
        let origin = (filter.margin() as i64 + 1) * ONE;
        let weights = (0..=2 * origin)
            .map(|d| filter.weight_1d((d - origin) as f32 / ONE as f32))
            .collect();
        FilterTable { weights, origin }
    }

    #[inline(always)]
    fn weight(&self, d: i64) -> f32 {
        self.weights[(d + self.origin) as usize]
    }
}

/// The tile's pixels as they accumulate filtered samples, pass after pass.
pub(crate) struct TileAccumulator<'a> {
    x0: i32,
    y0: i32,
    width: usize,
    height: usize,
    margin: i32,
    filter: PixelFilter,
    weights: &'a FilterTable,
    color: Vec<Vec4>,
    weight_sum: Vec<f32>,
    texels: Vec<u32>,
    coverage: Vec<u32>,
    /// Per-pass scratch: each region quad's 1D weights in x and y.
    quad_weights: Vec<[[f32; 2 * MAX_MARGIN + 1]; 2]>,
}

impl<'a> TileAccumulator<'a> {
    pub fn new(r: &TileRect, filter: PixelFilter, weights: &'a FilterTable) -> Self {
        let margin = filter.margin();
        let (width, height) = ((r.x1 - r.x0) as usize, (r.y1 - r.y0) as usize);
        TileAccumulator {
            x0: r.x0,
            y0: r.y0,
            width,
            height,
            margin,
            filter,
            weights,
            color: vec![Vec4::ZERO; width * height],
            weight_sum: vec![0.0; width * height],
            texels: vec![0; width * height],
            coverage: vec![0; width * height],
            quad_weights: Vec::new(),
        }
    }

    /// Adds one sample pass.
    pub fn gather(&mut self, pass: &PassBuffer) {
        // The pixel's own samples: cost, coverage, and the whole box filter.
        for ty in 0..self.height {
            let y = self.y0 + ty as i32;
            let own_row = (y - pass.ry0) as usize * pass.width + (self.x0 - pass.rx0) as usize;
            for tx in 0..self.width {
                let (i, own) = (ty * self.width + tx, own_row + tx);
                self.texels[i] = self.texels[i].saturating_add(pass.texels[own]);
                self.coverage[i] += pass.hit[own] as u32;
                if self.filter == PixelFilter::Box {
                    self.color[i] += pass.color[own];
                    self.weight_sum[i] += 1.0;
                }
            }
        }
        if self.filter != PixelFilter::Box {
            self.splat(pass);
        }
    }

    /// Wider filters: each pixel gathers the samples of the pixels within the margin,
    /// weighted by the separable w(dx) w(dy). The 1D weights depend only on a quad's sample
    /// offset, so they are tabulated once per quad and pass; every pixel adds its
    /// contributions in the same order on any thread.
    fn splat(&mut self, pass: &PassBuffer) {
        let m = self.margin;
        debug_assert!(m as usize <= MAX_MARGIN);
        // Weights of each region quad's sample towards targets at offset t = -m..=m
        // (target = sample pixel + t): the sample lies at -t + offset - 1/2 from it.
        self.quad_weights.clear();
        for &(ox, oy) in &pass.offsets {
            let mut w = [[0.0f32; 2 * MAX_MARGIN + 1]; 2];
            for t in -m..=m {
                w[0][(t + m) as usize] = self.weights.weight(-(t as i64) * ONE + ox - ONE / 2);
                w[1][(t + m) as usize] = self.weights.weight(-(t as i64) * ONE + oy - ONE / 2);
            }
            self.quad_weights.push(w);
        }
        for ty in 0..self.height {
            let y = self.y0 + ty as i32;
            let (ny0, ny1) = ((y - m).max(pass.ry0), (y + m + 1).min(pass.ry1));
            let mut tx = 0;
            while tx < self.width {
                let x = self.x0 + tx as i32;
                let (nx0, nx1) = ((x - m).max(pass.rx0), (x + m + 1).min(pass.rx1));
                let i = ty * self.width + tx;
                tx += 1;
                #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
                if m == 1
                    && ny1 - ny0 == 3
                    && x - 1 >= pass.rx0
                    && x + 3 <= pass.rx1
                    && tx < self.width
                {
                    // Two neighbours at once, both in the common case below.
                    let (c, wsum) = self.gather_3x3_pair(pass, x, y);
                    for k in 0..2 {
                        self.color[i + k] += c[k];
                        self.weight_sum[i + k] += wsum[k];
                    }
                    tx += 1;
                    continue;
                }
                if m == 1 && nx1 - nx0 == 3 && ny1 - ny0 == 3 {
                    // The common case (tent and Gaussian, away from the image border):
                    // the same sum with constant bounds, which the compiler unrolls.
                    let (c, wsum) = self.gather_3x3(pass, x, y);
                    self.color[i] += c;
                    self.weight_sum[i] += wsum;
                    continue;
                }
                let mut c = Vec4::ZERO;
                let mut wsum = 0.0;
                for ny in ny0..ny1 {
                    let row = (ny - pass.ry0) as usize;
                    let qrow = (row >> 1) * pass.quads_x;
                    let jy = (y - ny + m) as usize;
                    for nx in nx0..nx1 {
                        let col = (nx - pass.rx0) as usize;
                        let qw = &self.quad_weights[qrow + (col >> 1)];
                        let w = qw[0][(x - nx + m) as usize] * qw[1][jy];
                        c += pass.color[row * pass.width + col] * w;
                        wsum += w;
                    }
                }
                self.color[i] += c;
                self.weight_sum[i] += wsum;
            }
        }
    }

    /// The 3x3 neighbourhood of pixel (x, y), all inside the pass region, weighted: what
    /// the general loop of [`TileAccumulator::splat`] computes for margin 1, in the same
    /// order (rows, then columns, ascending), so the same bits.
    #[inline(always)]
    fn gather_3x3(&self, pass: &PassBuffer, x: i32, y: i32) -> (Vec4, f32) {
        let mut c = Vec4::ZERO;
        let mut wsum = 0.0;
        for dy in 0..3 {
            let row = (y - 1 + dy - pass.ry0) as usize;
            let qrow = (row >> 1) * pass.quads_x;
            let jy = (2 - dy) as usize;
            for dx in 0..3 {
                let col = (x - 1 + dx - pass.rx0) as usize;
                let qw = &self.quad_weights[qrow + (col >> 1)];
                let w = qw[0][(2 - dx) as usize] * qw[1][jy];
                c += pass.color[row * pass.width + col] * w;
                wsum += w;
            }
        }
        (c, wsum)
    }

    /// [`TileAccumulator::gather_3x3`] of pixels (x, y) and (x + 1, y) side by side, one in
    /// each half of an AVX register: the same products and sums in the same order per
    /// pixel, so the same bits, for half the vector instructions (the resolve was 44 % of
    /// the 512-sample reference).
    #[cfg(all(target_arch = "x86_64", target_feature = "avx"))]
    #[inline(always)]
    fn gather_3x3_pair(&self, pass: &PassBuffer, x: i32, y: i32) -> ([Vec4; 2], [f32; 2]) {
        use std::arch::x86_64::*;
        // SAFETY: AVX is enabled at compile time (cfg above); the two colours loaded are
        // a checked slice of two `Vec4`s, 32 contiguous bytes.
        unsafe {
            let mut c = _mm256_setzero_ps();
            let mut wsum = [0.0f32; 2];
            for dy in 0..3 {
                let row = (y - 1 + dy - pass.ry0) as usize;
                let qrow = (row >> 1) * pass.quads_x;
                let jy = (2 - dy) as usize;
                for dx in 0..3 {
                    let col = (x - 1 + dx - pass.rx0) as usize;
                    let weight = |col: usize| {
                        let qw = &self.quad_weights[qrow + (col >> 1)];
                        qw[0][(2 - dx) as usize] * qw[1][jy]
                    };
                    let (wa, wb) = (weight(col), weight(col + 1));
                    let at = row * pass.width + col;
                    let colors = _mm256_loadu_ps(pass.color[at..at + 2].as_ptr() as *const f32);
                    let w = _mm256_set_m128(_mm_set1_ps(wb), _mm_set1_ps(wa));
                    c = _mm256_add_ps(c, _mm256_mul_ps(colors, w));
                    wsum[0] += wa;
                    wsum[1] += wb;
                }
            }
            let pair = [
                Vec4::from(_mm256_castps256_ps128(c)),
                Vec4::from(_mm256_extractf128_ps::<1>(c)),
            ];
            (pair, wsum)
        }
    }

    /// Normalizes by the weights (pixels with no weight read `clear`) and hands each row
    /// to `write(y, pixels, texels, coverage)`, top to bottom.
    pub fn finish(mut self, clear: Vec4, mut write: impl FnMut(i32, &[Vec4], &[u32], &[u32])) {
        for (c, &w) in self.color.iter_mut().zip(&self.weight_sum) {
            *c = if w > 0.0 { *c / w } else { clear };
        }
        for row in 0..self.height {
            let src = row * self.width..(row + 1) * self.width;
            write(
                self.y0 + row as i32,
                &self.color[src.clone()],
                &self.texels[src.clone()],
                &self.coverage[src],
            );
        }
    }
}
