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
    /// Per-pass scratch: each region quad's 1D weights in x and y, as planes of one
    /// weight each ([`TileAccumulator::weight_x`], [`TileAccumulator::weight_y`]): eight
    /// neighbouring quads' weights in one load ([`TileAccumulator::splat_eight_3x3`]).
    quad_planes: Vec<f32>,
    /// Each plane's length: the region's quads plus a padding of eight.
    planes_stride: usize,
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
            quad_planes: Vec::new(),
            planes_stride: 0,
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
        self.fill_quad_planes(pass);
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

    /// The weights of each region quad's sample towards targets at offset t = -m..=m
    /// (target = sample pixel + t; the sample lies at -t + offset - 1/2 from it): plane j
    /// (x weights) and plane 2m + 1 + j (y weights) hold t = j - m, each plane padded by
    /// eight so that an eight-quad load from any quad of the region stays inside it.
    /// (Plane by plane: a table of both axes' weights per quad, written quad by quad, was
    /// a seventh of the 512-sample reference.)
    #[inline(always)]
    fn fill_quad_planes(&mut self, pass: &PassBuffer) {
        let (m, n) = (self.margin, pass.offsets.len());
        let taps = (2 * m + 1) as usize;
        self.planes_stride = n + 8;
        self.quad_planes.resize(2 * taps * self.planes_stride, 0.0);
        let stride = self.planes_stride;
        for j in 0..taps {
            let d = -((j as i64) - m as i64) * ONE - ONE / 2;
            let (x_plane, rest) = self.quad_planes[j * stride..].split_at_mut(stride);
            let y_plane = &mut rest[(taps - 1) * stride..][..stride];
            for ((x, y), &(ox, oy)) in x_plane.iter_mut().zip(y_plane).zip(&pass.offsets) {
                *x = self.weights.weight(d + ox);
                *y = self.weights.weight(d + oy);
            }
        }
    }

    /// Quad `q`'s x weight of plane `j` (see [`TileAccumulator::fill_quad_planes`]).
    #[inline(always)]
    fn weight_x(&self, j: usize, q: usize) -> f32 {
        self.quad_planes[j * self.planes_stride + q]
    }

    /// Quad `q`'s y weight of plane `j`.
    #[inline(always)]
    fn weight_y(&self, j: usize, q: usize) -> f32 {
        // (The y planes follow the 2m + 1 x planes.)
        let first = (2 * self.margin as usize + 1) * self.planes_stride;
        self.quad_planes[first + j * self.planes_stride + q]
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
                let q = qrow + (col >> 1);
                let w = self.weight_x((x - nx + m) as usize, q) * self.weight_y(jy, q);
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
                let q = qrow + (col >> 1);
                let w = self.weight_x((2 - dx) as usize, q) * self.weight_y(jy, q);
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
        let (x0, rx0) = (self.x0, pass.rx0);
        let col0 = move |tx: usize| (x0 + tx as i32 - 1 - rx0) as usize;
        // Every read below: rows[dy] * width + col0(tx) + dx for tx < to, dx < 3, and its
        // quad's weights.
        let last_col = col0(to - 1) + 2;
        assert!(y > pass.ry0 && self.x0 + from as i32 > pass.rx0);
        // (Against the region's rows: the colour buffer is padded past them.)
        let region_pixels = pass.width * (pass.ry1 - pass.ry0) as usize;
        assert!(last_col < pass.width && (rows[2] + 1) * pass.width <= region_pixels);
        // (Every quad read is a region quad; the eight-quad loads of `splat_eight_3x3`
        // reach at most seven past one, into the planes' padding of eight.)
        let stride = self.planes_stride;
        assert!((rows[2] >> 1) * pass.quads_x + (last_col >> 1) < pass.offsets.len());
        assert!(self.margin == 1 && stride == pass.offsets.len() + 8);
        assert!(self.quad_planes.len() == 6 * stride);
        let (color, planes) = (pass.color.as_ptr(), self.quad_planes.as_ptr());
        let (width, quads_x) = (pass.width, pass.quads_x);
        // Tap (dy, col)'s colour and weight.
        // SAFETY: in range by the asserts above.
        let tap = |dy: usize, dx: usize, col: usize| unsafe {
            let row = rows[dy];
            let q = (row >> 1) * quads_x + (col >> 1);
            let w = *planes.add((2 - dx) * stride + q) * *planes.add((3 + 2 - dy) * stride + q);
            (color.add(row * width + col), w)
        };
        let mut tx = from;
        #[cfg(target_arch = "x86_64")]
        let pairs = crate::cpu::has_v3();
        #[cfg(target_arch = "x86_64")]
        if pairs {
            // SAFETY: the CPU has AVX2 (has_v3); the reads are in range by the asserts
            // above (see `splat_eight_3x3`).
            while tx + 8 <= to {
                unsafe { self.splat_eight_3x3(pass, ty, tx, rows) };
                tx += 8;
            }
        }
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
                        let (p, wa) = tap(dy, dx, col);
                        let (_, wb) = tap(dy, dx, col + 1);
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
                    let (p, w) = tap(dy, dx, col0(tx) + dx);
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

    /// [`TileAccumulator::splat_row_3x3`] for the eight pixels `tx..tx + 8` of tile row
    /// `ty`, whose neighbourhoods lie in source rows `rows` of the pass, in AVX2: per tap,
    /// the eight pixels' weights from two plane loads ([`TileAccumulator::quad_planes`])
    /// multiplied as `gather_3x3` multiplies them, the eight weighted colours in four
    /// registers of two. Each pixel adds the same products in the same order as
    /// [`TileAccumulator::gather_3x3`], so the same bits. (Two pixels at a time, weights
    /// read and multiplied one by one, the resolve was half of the 512-sample reference.)
    ///
    /// # Safety
    /// The CPU must have AVX2; the tap reads of pixels `tx..tx + 8` must be in range, as
    /// `splat_row_3x3` asserts for its row, and `quad_planes` filled for this pass.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn splat_eight_3x3(
        &mut self,
        pass: &PassBuffer,
        ty: usize,
        tx: usize,
        rows: [usize; 3],
    ) {
        use std::arch::x86_64::*;
        let col0 = (self.x0 + tx as i32 - 1 - pass.rx0) as usize;
        let (color, planes) = (pass.color.as_ptr() as *const f32, self.quad_planes.as_ptr());
        let stride = self.planes_stride;
        // SAFETY: the caller's contract: every source pixel read is inside the pass
        // (columns col0..col0 + 10 of rows `rows`), every quad read inside the region's
        // quads plus the planes' padding of eight.
        unsafe {
            // Eight consecutive pixels from quad q: each quad's weight twice, starting
            // with its second pixel where the first pixel's column is odd.
            let from_even = _mm256_setr_epi32(0, 0, 1, 1, 2, 2, 3, 3);
            let from_odd = _mm256_setr_epi32(0, 1, 1, 2, 2, 3, 3, 4);
            // Pixel pair k's two weights, each in four lanes.
            let expand = [
                _mm256_setr_epi32(0, 0, 0, 0, 1, 1, 1, 1),
                _mm256_setr_epi32(2, 2, 2, 2, 3, 3, 3, 3),
                _mm256_setr_epi32(4, 4, 4, 4, 5, 5, 5, 5),
                _mm256_setr_epi32(6, 6, 6, 6, 7, 7, 7, 7),
            ];
            let mut c = [_mm256_setzero_ps(); 4];
            let mut wsum = _mm256_setzero_ps();
            for (dy, &row) in rows.iter().enumerate() {
                let qrow = (row >> 1) * pass.quads_x;
                for dx in 0..3 {
                    let col = col0 + dx;
                    let q = qrow + (col >> 1);
                    let spread = if col & 1 == 0 { from_even } else { from_odd };
                    // (A macro, not a closure: see `sampler::simd`'s AVX2 kernels.)
                    macro_rules! plane {
                        ($p:expr) => {
                            _mm256_permutevar8x32_ps(
                                _mm256_loadu_ps(planes.add($p * stride + q)),
                                spread,
                            )
                        };
                    }
                    let w = _mm256_mul_ps(plane!(2 - dx), plane!(3 + 2 - dy));
                    wsum = _mm256_add_ps(wsum, w);
                    let p = color.add(4 * (row * pass.width + col));
                    for (k, ck) in c.iter_mut().enumerate() {
                        let wk = _mm256_permutevar8x32_ps(w, expand[k]);
                        *ck = _mm256_add_ps(*ck, _mm256_mul_ps(_mm256_loadu_ps(p.add(8 * k)), wk));
                    }
                }
            }
            let i = ty * self.width + tx;
            let out = &mut self.color[i..i + 8];
            for (k, ck) in c.iter().enumerate() {
                out[2 * k] += Vec4::from(_mm256_castps256_ps128(*ck));
                out[2 * k + 1] += Vec4::from(_mm256_extractf128_ps::<1>(*ck));
            }
            let mut sums = [0.0f32; 8];
            _mm256_storeu_ps(sums.as_mut_ptr(), wsum);
            for (s, w) in self.weight_sum[i..i + 8].iter_mut().zip(sums) {
                *s += w;
            }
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::SamplePattern;
    use crate::tiling::{TileGrid, TileRect};

    /// Splatting by the definition, pixel by pixel: each tile pixel adds the samples of
    /// the pass pixels within the margin, rows then columns ascending, each weighted by
    /// w(dx) w(dy) of its quad's offset, summed apart and then added to the pixel.
    fn splat_by_definition(
        (color, weight_sum): (&mut [Vec4], &mut [f32]),
        r: &TileRect,
        m: i32,
        table: &FilterTable,
        pass: &PassBuffer,
    ) {
        let width = (r.x1 - r.x0) as usize;
        for y in r.y0..r.y1 {
            for x in r.x0..r.x1 {
                let (mut c, mut wsum) = (Vec4::ZERO, 0.0f32);
                for ny in (y - m).max(pass.ry0)..(y + m + 1).min(pass.ry1) {
                    for nx in (x - m).max(pass.rx0)..(x + m + 1).min(pass.rx1) {
                        let (row, col) = ((ny - pass.ry0) as usize, (nx - pass.rx0) as usize);
                        let (ox, oy) = pass.offsets[(row >> 1) * pass.quads_x + (col >> 1)];
                        let wx = table.weight(-((x - nx) as i64) * ONE + ox - ONE / 2);
                        let wy = table.weight(-((y - ny) as i64) * ONE + oy - ONE / 2);
                        let w = wx * wy;
                        c += pass.color[row * pass.width + col] * w;
                        wsum += w;
                    }
                }
                let i = (y - r.y0) as usize * width + (x - r.x0) as usize;
                color[i] += c;
                weight_sum[i] += wsum;
            }
        }
    }

    #[test]
    fn wide_filters_splat_as_the_definition_bit_for_bit() {
        // The resolve's fast paths (eight pixels and two pixels at a time in AVX2, the
        // unrolled 3x3, the image border) against the definition, over three jittered
        // passes of every tile of a frame whose tiles are whole, cut by the image's edge,
        // and narrower than eight pixels' interior; colours of every magnitude and sign,
        // with infinities and NaN rare enough that nearly every sum stays finite, where a
        // wrong tap shows. (Under TEXFILTER_DISPATCH=portable, the scalar paths alone.)
        let mut state = 12345u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 33) as u32
        };
        let same = |a: f32, b: f32| a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan());
        for (w, h) in [(77, 53), (70, 9), (8, 40)] {
            for filter in [PixelFilter::Tent, PixelFilter::Gaussian] {
                let m = filter.margin();
                let table = FilterTable::new(filter);
                let pattern = SamplePattern::new(16, 99);
                let grid = TileGrid::new(w, h, m);
                for t in 0..grid.count() {
                    let r = TileRect::new(&grid, t);
                    let mut acc = TileAccumulator::new(&r, filter, &table);
                    let n = acc.color.len();
                    let (mut color, mut weight_sum) = (vec![Vec4::ZERO; n], vec![0.0f32; n]);
                    let mut pass = PassBuffer::default();
                    pass.resize_for(r.region());
                    for sample in 0..3 {
                        pass.reset(Vec4::ZERO, &pattern, sample, true);
                        for c in &mut pass.color {
                            *c = Vec4::from_array(std::array::from_fn(|_| match next() % 1999 {
                                0 => f32::INFINITY,
                                1 => f32::NAN,
                                2 => -0.0,
                                k => (k as f32 - 999.0) * (next() % 1000) as f32 / 99_700.0,
                            }));
                        }
                        acc.gather(&pass);
                        splat_by_definition((&mut color, &mut weight_sum), &r, m, &table, &pass);
                    }
                    for i in 0..n {
                        let (got, want) = (acc.color[i].to_array(), color[i].to_array());
                        assert!(
                            (0..4).all(|c| same(got[c], want[c])),
                            "{w}x{h} {filter:?} tile {t} pixel {i}: {got:?} != {want:?}"
                        );
                        assert!(
                            same(acc.weight_sum[i], weight_sum[i]),
                            "{w}x{h} {filter:?} tile {t} pixel {i}"
                        );
                    }
                }
            }
        }
    }
}
