//! The pass buffer: one sample pass's colour and depth over a tile's region, written by
//! the raster loop ([`super::quads::rasterize_into`]) a quad or a pixel at a time.

use glam::Vec4;

use super::{SamplePattern, ONE};

/// A rectangle of pixels: columns `x0..x1`, rows `y0..y1`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) struct PixelRect {
    pub x0: i32,
    pub y0: i32,
    pub x1: i32,
    pub y1: i32,
}

/// One sample pass over a tile's region: a one-sample colour/depth buffer.
///
/// Pixels are stored row-major over the region `rx0..rx1` x `ry0..ry1` (whose origin is on
/// a quad boundary), `width` per row.
#[derive(Default)]
pub(crate) struct PassBuffer {
    pub rx0: i32,
    pub ry0: i32,
    pub rx1: i32,
    pub ry1: i32,
    pub width: usize,
    pub color: Vec<Vec4>,
    pub depth: Vec<f32>,
    /// Per pixel: whether a fragment was written (only when `per_pixel_stats`).
    pub hit: Vec<bool>,
    /// Per pixel: texels fetched by its fragments (only when `per_pixel_stats`).
    pub texels: Vec<u32>,
    /// Whether this pass keeps `hit` and `texels` per pixel, or only `texel_total`: the
    /// 8-bit frame reads neither per pixel, and clearing and writing them was about a
    /// sixth of a nearest frame's instructions ([`PassBuffer::reset`]).
    pub per_pixel_stats: bool,
    /// Texels fetched by every fragment of the pass, when not `per_pixel_stats`. A plain
    /// sum: the per-pixel counts saturate at u32::MAX, which no pixel reaches in practice
    /// (it takes fragments of about 10^9 texels each on one pixel), so the 8-bit frame's
    /// total equals the float image's summed counts.
    pub texel_total: u64,
    /// This pass's sample offset of every quad of the region (hashing once per quad, not
    /// once per use).
    pub offsets: Vec<(i64, i64)>,
    pub quads_x: usize,
    /// The offset shared by every quad when the pass has one sample per pixel (the pixel
    /// centre), `None` when it varies from quad to quad.
    pub uniform_offset: Option<(i64, i64)>,
    /// Every quad's [`SamplePattern::quad_key`], and the region and seed they are for:
    /// computed once for all the passes over a region.
    keys: Vec<u64>,
    keys_for: Option<(PixelRect, u64)>,
}

impl PassBuffer {
    /// Sizes the buffers for `region` (contents are set by [`PassBuffer::reset`]); its
    /// origin must lie on a quad boundary (even x and y).
    pub fn resize_for(&mut self, region: PixelRect) {
        // (Checked in release builds too: the raster loop's unchecked whole-quad rows rely
        // on it, and it costs one test a tile.)
        assert!(
            region.x0 % 2 == 0 && region.y0 % 2 == 0,
            "a pass region starts on a quad boundary"
        );
        self.width = (region.x1 - region.x0) as usize;
        let n = self.width * (region.y1 - region.y0) as usize;
        (self.rx0, self.ry0, self.rx1, self.ry1) = (region.x0, region.y0, region.x1, region.y1);
        // Both padded by a row and two: every quad with a lane in the region has all four
        // of its lanes' indices in the buffer ([`PassBuffer::quad_depths`],
        // [`PassBuffer::write_partial_quad`]). The rows read back are the region's alone.
        self.color.resize(n + self.width + 2, Vec4::ZERO);
        self.depth.resize(n + self.width + 2, 1.0);
        self.hit.resize(n, false);
        self.texels.resize(n, 0);
    }

    /// Clears the buffers and computes the sample offsets of pass `sample`; with
    /// `per_pixel_stats` false, the pass counts its texels in `texel_total` and leaves
    /// `hit` and `texels` as they are.
    #[inline(always)]
    pub fn reset(
        &mut self,
        clear: Vec4,
        pattern: &SamplePattern,
        sample: u32,
        per_pixel_stats: bool,
    ) {
        self.color.fill(clear);
        self.depth.fill(1.0);
        self.per_pixel_stats = per_pixel_stats;
        self.texel_total = 0;
        if per_pixel_stats {
            self.hit.fill(false);
            self.texels.fill(0);
        }
        self.quads_x = self.width.div_ceil(2);
        let quads_y = ((self.ry1 - self.ry0) as usize).div_ceil(2);
        self.offsets.clear();
        if pattern.samples() == 1 {
            // Every quad samples its pixel centres: no hashing (the keys and offsets of
            // every tile were 5 % of a nearest frame), and the raster loop steps its edge
            // functions by whole quads.
            self.uniform_offset = Some((ONE / 2, ONE / 2));
            self.offsets
                .resize(self.quads_x * quads_y, (ONE / 2, ONE / 2));
            return;
        }
        self.uniform_offset = None;
        let region = PixelRect {
            x0: self.rx0,
            y0: self.ry0,
            x1: self.rx1,
            y1: self.ry1,
        };
        let for_this = Some((region, pattern.seed()));
        if self.keys_for != for_this {
            self.keys.clear();
            for qy in 0..quads_y {
                for qx in 0..self.quads_x {
                    let (x, y) = (self.rx0 + 2 * qx as i32, self.ry0 + 2 * qy as i32);
                    self.keys.push(pattern.quad_key(x, y));
                }
            }
            self.keys_for = for_this;
        }
        // (A loop, not `extend(map(..))`: the adaptor's fold stayed out of line, compiled
        // for the baseline, 6 % of the 512-sample reference.)
        for &key in &self.keys {
            self.offsets.push(pattern.offset_of_quad(key, sample));
        }
    }

    /// Writes a whole shaded quad whose top-left pixel is buffer index `base`: colour,
    /// depth when the test is on, and its texels (added to the pixels' counts and hits, or
    /// to the pass's total).
    ///
    /// # Safety
    /// The whole quad lies in the region: `width >= 2` and `base + width + 2` is at most
    /// the region's pixel count, `width * rows` (the length of `hit` and `texels`; the
    /// colour and depth buffers are longer, padded), as for every quad whose four lanes the
    /// raster loop lets through: the region starts on a quad boundary
    /// ([`PassBuffer::resize_for`]), and the mask's bounds or the interior run keep the
    /// quad's columns and rows inside it.
    #[inline(always)]
    pub(super) unsafe fn write_quad(
        &mut self,
        base: usize,
        color: [Vec4; 4],
        texels: [u32; 4],
        depth: Option<[f32; 4]>,
    ) {
        let w = self.width;
        // SAFETY (each call): the caller's contract; the depth buffer is at least as long as
        // the others (its padding).
        let (top, bottom) = unsafe { quad_rows_mut(&mut self.color, base, w) };
        *top = [color[0], color[1]];
        *bottom = [color[2], color[3]];
        if let Some(z) = depth {
            let (top, bottom) = unsafe { quad_rows_mut(&mut self.depth, base, w) };
            *top = [z[0], z[1]];
            *bottom = [z[2], z[3]];
        }
        if !self.per_pixel_stats {
            self.texel_total += texels.iter().map(|&t| t as u64).sum::<u64>();
            return;
        }
        let (top, bottom) = unsafe { quad_rows_mut(&mut self.hit, base, w) };
        *top = [true; 2];
        *bottom = [true; 2];
        let (top, bottom) = unsafe { quad_rows_mut(&mut self.texels, base, w) };
        for (t, n) in top.iter_mut().chain(bottom.iter_mut()).zip(texels) {
            *t = t.saturating_add(n);
        }
    }

    /// Writes the lanes in `mask` of a shaded quad whose top-left pixel is buffer index
    /// `base`: all at once where every lane is set ([`PassBuffer::write_quad`]); else, in a
    /// pass without per-pixel counts on x86-64, the quad's four pixels with the others'
    /// old values ([`PassBuffer::write_partial_quad`], after checking that `base` is a
    /// pixel of the region), and otherwise pixel by pixel ([`PassBuffer::write_pixel`],
    /// bounds-checked).
    ///
    /// # Safety
    /// Where `mask` has every lane set, [`PassBuffer::write_quad`]'s contract.
    #[inline(always)]
    pub(super) unsafe fn write_lanes(
        &mut self,
        base: usize,
        mask: u8,
        colors: [Vec4; 4],
        texels: [u32; 4],
        depth: Option<[f32; 4]>,
    ) {
        if mask == 0b1111 {
            // SAFETY: the caller's contract.
            unsafe { self.write_quad(base, colors, texels, depth) };
            return;
        }
        #[cfg(target_arch = "x86_64")]
        if !self.per_pixel_stats && base < self.width * (self.ry1 - self.ry0) as usize {
            // SAFETY: `base` is a pixel of the region (just checked), and the colour and
            // depth buffers are padded for the rest of its quad.
            unsafe { self.write_partial_quad(base, mask, colors, texels, depth) };
            return;
        }
        for l in 0..4 {
            if mask & (1 << l) != 0 {
                let at = base + (l & 1) + (l >> 1) * self.width;
                self.write_pixel(at, colors[l], texels[l], depth.map(|z| z[l]));
            }
        }
    }

    /// [`PassBuffer::write_lanes`] of a partly covered quad into a pass that keeps no
    /// per-pixel counts, without a branch per lane: each of the quad's four pixels is
    /// rewritten, with its old colour and depth where its lane is not in `mask` (masks and
    /// blends, where the lane-by-lane writes' branches, in no pattern along a mesh's
    /// edges, were mispredicted).
    ///
    /// # Safety
    /// `base` is a pixel of the region (`base < width * rows`), so that the padding of the
    /// colour and depth buffers ([`PassBuffer::resize_for`]) holds the quad's other lanes.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    unsafe fn write_partial_quad(
        &mut self,
        base: usize,
        mask: u8,
        colors: [Vec4; 4],
        texels: [u32; 4],
        depth: Option<[f32; 4]>,
    ) {
        use std::arch::x86_64::*;
        debug_assert!(!self.per_pixel_stats);
        let w = self.width;
        debug_assert!(base + w + 2 <= self.color.len() && base + w + 2 <= self.depth.len());
        // Lane l's mask: all ones where it is in `mask`.
        let lane = |l: u8| 0u32.wrapping_sub(((mask >> l) & 1) as u32);
        let lanes = [lane(0), lane(1), lane(2), lane(3)];
        // SAFETY: SSE2 is part of the x86_64 baseline; the quad's four indices lie in both
        // buffers (the caller's contract), and no other reference to them is live.
        unsafe {
            let color = self.color.as_mut_ptr() as *mut __m128;
            for (l, c) in colors.into_iter().enumerate() {
                let at = color.add(base + (l & 1) + (l >> 1) * w);
                let m = _mm_castsi128_ps(_mm_set1_epi32(lanes[l] as i32));
                let c = _mm_or_ps(_mm_and_ps(m, c.into()), _mm_andnot_ps(m, *at));
                *at = c;
            }
            if let Some(z) = depth {
                let d = self.depth.as_mut_ptr() as *mut u32;
                for l in 0..4 {
                    let at = d.add(base + (l & 1) + (l >> 1) * w);
                    *at = (z[l].to_bits() & lanes[l]) | (*at & !lanes[l]);
                }
            }
        }
        let texel = |l: usize| (texels[l] & lanes[l]) as u64;
        self.texel_total += (texel(0) + texel(1)) + (texel(2) + texel(3));
    }

    /// The stored depths at the four lanes of the quad whose top-left pixel is buffer index
    /// `base`, in lane order. A lane outside the region reads another pixel's depth or the
    /// buffer's padding: the caller masks it off.
    ///
    /// # Safety
    /// `base` is a pixel of the region (`base < width * rows`): the depth buffer's padding
    /// ([`PassBuffer::resize_for`]) then holds the other three lanes' indices.
    #[inline(always)]
    pub(super) unsafe fn quad_depths(&self, base: usize) -> Vec4 {
        let w = self.width;
        debug_assert!(base + w + 2 <= self.depth.len());
        // SAFETY: the caller's contract.
        unsafe {
            let p = self.depth.as_ptr().add(base);
            Vec4::new(*p, *p.add(1), *p.add(w), *p.add(w + 1))
        }
    }

    /// Writes one shaded pixel at buffer index `at` (a lane of a partly covered quad), as
    /// [`PassBuffer::write_quad`] writes a whole quad's.
    #[inline(always)]
    pub(super) fn write_pixel(&mut self, at: usize, color: Vec4, texels: u32, depth: Option<f32>) {
        self.color[at] = color;
        if let Some(z) = depth {
            self.depth[at] = z;
        }
        if !self.per_pixel_stats {
            self.texel_total += texels as u64;
            return;
        }
        self.hit[at] = true;
        self.texels[at] = self.texels[at].saturating_add(texels);
    }

    /// The sample offset of the quad holding pixel (x, y) (inside the region).
    #[inline(always)]
    pub(super) fn offset(&self, x: i32, y: i32) -> (i64, i64) {
        let qx = ((x - self.rx0) >> 1) as usize;
        let qy = ((y - self.ry0) >> 1) as usize;
        self.offsets[qy * self.quads_x + qx]
    }
}

/// A whole quad's two rows of two pixels in `buf`, from its top-left `base`, rows `w`
/// apart. Unchecked: the bounds checks of slicing the rows were a tenth of a nearest
/// frame's instructions, and the raster loop's bounds already keep every whole quad in the
/// region (checked in debug builds).
///
/// # Safety
/// `w >= 2` and `base + w + 2 <= buf.len()`.
#[inline(always)]
unsafe fn quad_rows_mut<T>(buf: &mut [T], base: usize, w: usize) -> (&mut [T; 2], &mut [T; 2]) {
    debug_assert!(w >= 2 && base + w + 2 <= buf.len());
    // SAFETY: the caller's contract: both rows lie in `buf`, and they do not overlap
    // (w >= 2).
    unsafe {
        let p = buf.as_mut_ptr();
        (
            &mut *(p.add(base) as *mut [T; 2]),
            &mut *(p.add(base + w) as *mut [T; 2]),
        )
    }
}
