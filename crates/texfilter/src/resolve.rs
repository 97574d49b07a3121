//! The resolve: pixel filters, and the accumulation of a tile's sample passes into its
//! pixels.
//!
//! A pixel is the filter-weighted mean of the samples within the filter's support: its own
//! and, for the tent and the Gaussian, those of the neighbours within the filter margin.
//! Passes arrive one at a time (see [`crate::pipeline`]); each pixel adds them in the same
//! order on every thread, so the result is bit-identical for any thread count.
//! The reference (`crate::reference`, feature `metrics`) resolves with these filters too.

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
    #[inline(always)]
    pub fn gather(&mut self, pass: &PassBuffer) {
        // The pixel's own samples: cost, coverage, and the whole box filter.
        // (Row slices and separate loops: they vectorize, and index checks go per row.)
        let w = self.width;
        for ty in 0..self.height {
            let y = self.y0 + ty as i32;
            let own = (y - pass.ry0) as usize * pass.width + (self.x0 - pass.rx0) as usize;
            let (mine, theirs) = (ty * w..(ty + 1) * w, own..own + w);
            for (t, &p) in self.texels[mine.clone()]
                .iter_mut()
                .zip(&pass.texels[theirs.clone()])
            {
                *t = t.saturating_add(p);
            }
            for (c, &hit) in self.coverage[mine.clone()]
                .iter_mut()
                .zip(&pass.hit[theirs.clone()])
            {
                *c += hit as u32;
            }
            if self.filter == PixelFilter::Box {
                for (c, &p) in self.color[mine.clone()].iter_mut().zip(&pass.color[theirs]) {
                    *c += p;
                }
                for s in &mut self.weight_sum[mine] {
                    *s += 1.0;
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
    #[inline(always)]
    fn splat(&mut self, pass: &PassBuffer) {
        let m = self.margin;
        debug_assert!(m as usize <= MAX_MARGIN);
        // Weights of each region quad's sample towards targets at offset t = -m..=m
        // (target = sample pixel + t): the sample lies at -t + offset - 1/2 from it.
        // (Written in place: pushing each quad's table copied it, 6 % of the reference.)
        let unused = [[0.0f32; 2 * MAX_MARGIN + 1]; 2];
        self.quad_weights.resize(pass.offsets.len(), unused);
        for (w, &(ox, oy)) in self.quad_weights.iter_mut().zip(&pass.offsets) {
            for t in -m..=m {
                w[0][(t + m) as usize] = self.weights.weight(-(t as i64) * ONE + ox - ONE / 2);
                w[1][(t + m) as usize] = self.weights.weight(-(t as i64) * ONE + oy - ONE / 2);
            }
        }
        for ty in 0..self.height {
            let y = self.y0 + ty as i32;
            let (ny0, ny1) = ((y - m).max(pass.ry0), (y + m + 1).min(pass.ry1));
            // Pixels whose whole 3x3 neighbourhood lies in the pass: one pass along the row.
            let interior = if m == 1 && ny1 - ny0 == 3 {
                let from = (pass.rx0 + 1 - self.x0).max(0) as usize;
                let to = ((pass.rx1 - 1 - self.x0).max(0) as usize).min(self.width);
                self.splat_row_3x3(pass, ty, from, to);
                from..to
            } else {
                0..0
            };
            // The pixels left of the interior and right of it (not a filter over every
            // pixel of the row: 8 % of the reference).
            for tx in 0..interior.start {
                self.splat_border_pixel(pass, ty, tx, (ny0, ny1));
            }
            for tx in interior.end.max(interior.start)..self.width {
                self.splat_border_pixel(pass, ty, tx, (ny0, ny1));
            }
        }
    }

    /// [`TileAccumulator::splat`] for pixel `tx` of tile row `ty`, whose neighbourhood rows
    /// in the pass are `rows`: any margin, any part of the neighbourhood outside the pass.
    #[inline(always)]
    fn splat_border_pixel(&mut self, pass: &PassBuffer, ty: usize, tx: usize, rows: (i32, i32)) {
        let m = self.margin;
        let (y, (ny0, ny1)) = (self.y0 + ty as i32, rows);
        let x = self.x0 + tx as i32;
        let (nx0, nx1) = ((x - m).max(pass.rx0), (x + m + 1).min(pass.rx1));
        let i = ty * self.width + tx;
        if m == 1 && nx1 - nx0 == 3 && ny1 - ny0 == 3 {
            // The common case (tent and Gaussian, away from the image border):
            // the same sum with constant bounds, which the compiler unrolls.
            let (c, wsum) = self.gather_3x3(pass, x, y);
            self.color[i] += c;
            self.weight_sum[i] += wsum;
            return;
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

    /// [`TileAccumulator::gather_3x3`] for the pixels `from..to` of tile row `ty`, whose
    /// 3x3 neighbourhoods all lie in the pass: the same products and sums in the same order
    /// per pixel, so the same bits, with the bounds checked once per row instead of three
    /// times per tap, and (with AVX) two neighbours side by side, one in each half of a
    /// register. (The resolve was 44 % of the 512-sample reference, most of it bounds checks
    /// and index arithmetic.)
    #[inline(always)]
    fn splat_row_3x3(&mut self, pass: &PassBuffer, ty: usize, from: usize, to: usize) {
        if from >= to {
            return;
        }
        let y = self.y0 + ty as i32;
        let rows: [usize; 3] = std::array::from_fn(|dy| (y - 1 + dy as i32 - pass.ry0) as usize);
        let col0 = |tx: usize| (self.x0 + tx as i32 - 1 - pass.rx0) as usize;
        // Every read below: rows[dy] * width + col0(tx) + dx for tx < to, dx < 3, and its
        // quad's weights.
        let last_col = col0(to - 1) + 2;
        assert!(y > pass.ry0 && self.x0 + from as i32 > pass.rx0);
        assert!(last_col < pass.width && (rows[2] + 1) * pass.width <= pass.color.len());
        assert!((rows[2] >> 1) * pass.quads_x + (last_col >> 1) < self.quad_weights.len());
        let (color, weights) = (pass.color.as_ptr(), self.quad_weights.as_ptr());
        let (width, quads_x) = (pass.width, pass.quads_x);
        // SAFETY: in range by the asserts above.
        let tap = |dy: usize, col: usize| unsafe {
            let row = rows[dy];
            let qw = &*weights.add((row >> 1) * quads_x + (col >> 1));
            (color.add(row * width + col), qw)
        };
        let mut tx = from;
        #[cfg(target_arch = "x86_64")]
        let pairs = crate::cpu::has_v3();
        #[cfg(target_arch = "x86_64")]
        while pairs && tx + 2 <= to {
            use std::arch::x86_64::*;
            // SAFETY: the CPU has AVX (has_v3); each load reads two adjacent in-range
            // `Vec4`s (asserted above: the second is column col + 1 of pixel tx + 1 < to).
            unsafe {
                let mut c = _mm256_setzero_ps();
                let mut wsum = [0.0f32; 2];
                for dy in 0..3 {
                    for dx in 0..3 {
                        let col = col0(tx) + dx;
                        let (p, qa) = tap(dy, col);
                        let (_, qb) = tap(dy, col + 1);
                        let wa = qa[0][2 - dx] * qa[1][2 - dy];
                        let wb = qb[0][2 - dx] * qb[1][2 - dy];
                        let w = _mm256_set_m128(_mm_set1_ps(wb), _mm_set1_ps(wa));
                        c = _mm256_add_ps(c, _mm256_mul_ps(_mm256_loadu_ps(p as *const f32), w));
                        wsum[0] += wa;
                        wsum[1] += wb;
                    }
                }
                let i = ty * self.width + tx;
                self.color[i] += Vec4::from(_mm256_castps256_ps128(c));
                self.color[i + 1] += Vec4::from(_mm256_extractf128_ps::<1>(c));
                self.weight_sum[i] += wsum[0];
                self.weight_sum[i + 1] += wsum[1];
            }
            tx += 2;
        }
        while tx < to {
            let mut c = Vec4::ZERO;
            let mut wsum = 0.0;
            for dy in 0..3 {
                for dx in 0..3 {
                    let (p, qw) = tap(dy, col0(tx) + dx);
                    let w = qw[0][2 - dx] * qw[1][2 - dy];
                    // SAFETY: in range (asserted above).
                    c += unsafe { *p } * w;
                    wsum += w;
                }
            }
            let i = ty * self.width + tx;
            self.color[i] += c;
            self.weight_sum[i] += wsum;
            tx += 1;
        }
    }

    /// Normalizes by the weights (pixels with no weight read `clear`) and hands each row
    /// to `write(y, pixels, texels, coverage)`, top to bottom.
    #[inline(always)]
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
