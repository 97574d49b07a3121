//! The per-quad raster loop: one triangle into one sample pass of a tile.
//!
//! A `PassBuffer` is a one-sample colour and depth buffer over a tile's region (the tile
//! plus the pixel filter's margin). `rasterize_into` walks a triangle's bounding box in
//! 2x2 quads, decides coverage with the exact integer edge functions, runs the depth test,
//! interpolates the varyings perspective-correctly with their derivatives (quad
//! differences or the analytic Jacobian), hands the quad to the program's fragment stage
//! and writes the covered lanes. See `docs/design.md`, "Rasterization" and "Derivatives".

use glam::{Vec2, Vec4, Vec4Swizzles};

use super::spans::{interior_run, quad_span, INTERIOR_MIN_QUADS};
use super::{DepthFunc, SamplePattern, SetupTriangle, ONE};
use crate::lanes::{per_lane, MAX_VARYINGS};
use crate::program::{Derivatives, Program, QuadFragment};
use crate::sampler::QuadFootprints;

/// The fragment stage as [`rasterize_into`] calls it, once per quad: through `dyn Program`
/// for any program, or directly for a concrete program whose quad stage is compiled into
/// the tile loop's own x86-64-v3 and baseline copies (the scenes' textured program: its
/// two calls per quad, the virtual one and the dispatch's, with the quad passed through
/// memory, were a tenth of a nearest frame's cycles).
pub(crate) trait QuadStage {
    /// The colours of the lanes in `quad.mask`, as [`Program::fragment_quad`] gives them.
    fn shade(&self, quad: &mut QuadFragment<'_>) -> [Vec4; 4];

    /// Whether the stage reads nothing but varyings 0 and 1, as texture coordinates with
    /// their derivatives: then [`rasterize_into`] hands it those as vectors
    /// ([`QuadStage::shade_footprints`]) and never calls [`QuadStage::shade`], instead of a
    /// [`QuadFragment`], whose lane-by-lane arrays the stage would only put back together.
    /// A constant, so that only one of the two calls is compiled into the tile loop (with
    /// both, the lookups were inlined twice, and compiling the library took twice as long).
    const FOOTPRINTS_ONLY: bool = false;

    /// What [`QuadStage::shade`] gives for the lanes in `mask` of a quad whose varyings 0
    /// and 1 are `quad`, and each lane's texels fetched (the other lanes' unspecified).
    /// Called only where [`QuadStage::FOOTPRINTS_ONLY`] is true.
    fn shade_footprints(&self, mask: u8, quad: &QuadFootprints) -> ([Vec4; 4], [u32; 4]) {
        let _ = (mask, quad);
        unreachable!("shade_footprints on a stage that is not FOOTPRINTS_ONLY")
    }
}

impl QuadStage for dyn Program {
    #[inline(always)]
    fn shade(&self, quad: &mut QuadFragment<'_>) -> [Vec4; 4] {
        self.fragment_quad(quad)
    }
}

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
        self.color.resize(n, Vec4::ZERO);
        self.depth.resize(n, 1.0);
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
    /// the buffers' length (as for every quad whose four lanes the raster loop lets
    /// through: the region starts on a quad boundary, [`PassBuffer::resize_for`], and the
    /// mask's bounds or the interior run keep the quad's columns and rows inside it).
    #[inline(always)]
    unsafe fn write_quad(
        &mut self,
        base: usize,
        color: [Vec4; 4],
        texels: [u32; 4],
        depth: Option<[f32; 4]>,
    ) {
        let w = self.width;
        // SAFETY (each call): the caller's contract; the four buffers have one length.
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

    /// The stored depths of the whole quad whose top-left pixel is buffer index `base`, in
    /// lane order.
    ///
    /// # Safety
    /// As [`PassBuffer::write_quad`]: the whole quad lies in the region.
    #[inline(always)]
    unsafe fn quad_depths(&self, base: usize) -> Vec4 {
        let w = self.width;
        debug_assert!(w >= 2 && base + w + 2 <= self.depth.len());
        // SAFETY: the caller's contract.
        unsafe {
            let p = self.depth.as_ptr().add(base);
            Vec4::new(*p, *p.add(1), *p.add(w), *p.add(w + 1))
        }
    }

    /// Writes one shaded pixel at buffer index `at` (a lane of a partly covered quad), as
    /// [`PassBuffer::write_quad`] writes a whole quad's.
    #[inline(always)]
    fn write_pixel(&mut self, at: usize, color: Vec4, texels: u32, depth: Option<f32>) {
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
    fn offset(&self, x: i32, y: i32) -> (i64, i64) {
        let qx = ((x - self.rx0) >> 1) as usize;
        let qy = ((y - self.ry0) >> 1) as usize;
        self.offsets[qy * self.quads_x + qx]
    }
}

/// Rasterizes one triangle into the pass buffer at sample `sample` of each pixel: quads,
/// coverage, depth test, interpolation and derivatives, then the fragment stage.
///
/// Per quad, the three edge functions are evaluated once at lane 0; their extremes over
/// the four lanes (lane offsets are whole pixels) decide "all outside" and "all inside"
/// with one compare per edge, so only quads on an edge test lanes one by one (coverage
/// stays exact: integer edge values). Barycentrics, depth and the varyings are then
/// computed for the four lanes as vectors: lane 0's barycentrics from its exact edge
/// values, the other lanes' by adding whole-pixel steps, within an ulp or so of their own.
///
/// Along a row of quads the edge values step by whole quads (integers, so exactly the
/// values evaluated afresh), and each row walks only the span of quads that can reach
/// inside every edge ([`quad_span`]) instead of the whole bounding box; at one sample per
/// pixel, the quads of a long row that lie wholly inside ([`interior_run`]) skip the
/// coverage test.
///
/// `depth_test`: the comparison when depth testing (and writing) is on.
///
/// `#[inline(always)]`: it is compiled into the tile loop's x86-64-v3 and baseline copies
/// (`Frame::render_tile`, [`crate::cpu`]).
#[inline(always)]
pub(crate) fn rasterize_into<S: QuadStage + ?Sized>(
    pass: &mut PassBuffer,
    tri: &SetupTriangle,
    qf: &[[f32; 3]],
    program: &S,
    depth_test: Option<DepthFunc>,
    derivatives: Derivatives,
) {
    let [bx0, by0, bx1, by1] = tri.bbox;
    let x0 = bx0.max(pass.rx0) & !1;
    let y0 = by0.max(pass.ry0) & !1;
    let x1 = bx1.min(pass.rx1);
    let y1 = by1.min(pass.ry1);
    let n = qf.len();
    // Edge values relative to lane 0 and their extremes over the lanes, minus the
    // top-left bias: lane l is inside edge i iff w00[i] + offset[l][i] - bias[i] >= 0.
    let lane_offsets: [[i64; 3]; 4] = [
        [0; 3],
        tri.a.map(|a| a * ONE),
        tri.b.map(|b| b * ONE),
        std::array::from_fn(|i| (tri.a[i] + tri.b[i]) * ONE),
    ];
    let lowest: [i64; 3] =
        std::array::from_fn(|i| lane_offsets.iter().map(|o| o[i]).min().unwrap_or(0) - tri.bias[i]);
    let highest: [i64; 3] =
        std::array::from_fn(|i| lane_offsets.iter().map(|o| o[i]).max().unwrap_or(0) - tri.bias[i]);
    // Barycentric steps from lane 0 to the others (exact multiples of dbdx and dbdy).
    let lane_dx = Vec4::new(0.0, 1.0, 0.0, 1.0);
    let lane_dy = Vec4::new(0.0, 0.0, 1.0, 1.0);
    let db: [Vec4; 3] = std::array::from_fn(|i| lane_dx * tri.dbdx[i] + lane_dy * tri.dbdy[i]);
    let mut values = [[0.0f32; MAX_VARYINGS]; 4];
    let mut ddx = [[0.0f32; MAX_VARYINGS]; 4];
    let mut ddy = [[0.0f32; MAX_VARYINGS]; 4];
    // Varyings 0 and 1 as the stage's footprints, vectors kept as vectors (see
    // `QuadStage::FOOTPRINTS_ONLY`).
    let by_footprints = S::FOOTPRINTS_ONLY;
    // Varyings 0 and 1 once, not per quad (zeros for a stage that does not use them).
    let [qf_u, qf_v] = if by_footprints {
        [qf[0], qf[1]]
    } else {
        [[0.0; 3]; 2]
    };
    let mut footprints = QuadFootprints::default();
    // Edge values step by whole quads: 2 pixels right. The sample offset's part of them,
    // a * ox + b * oy, is one constant at one sample per pixel, and otherwise lies within
    // `jitter_max` (offsets are within [0, ONE)).
    let quad_step: [i64; 3] = tri.a.map(|a| 2 * ONE * a);
    let uniform = pass.uniform_offset;
    let jitter_max: [i64; 3] = match uniform {
        Some((ox, oy)) => std::array::from_fn(|i| tri.a[i] * ox + tri.b[i] * oy),
        None => std::array::from_fn(|i| (tri.a[i].max(0) + tri.b[i].max(0)) * (ONE - 1)),
    };
    let row_quads = ((x1 - x0).max(0) as i64 + 1) / 2;
    let mut qy = y0;
    while qy < y1 {
        // Lanes inside the bounding box and the region, by row and by column.
        let rows = (qy >= by0) as u8 | (((qy + 1 < y1) as u8) << 2);
        let row_mask = rows | (rows << 1);
        // Edge values at the row's first quad, without the sample offset (exact integers:
        // the sum of the parts is the value at the sample, whatever the order).
        let row_w = tri.edges_at(x0 as i64 * ONE, qy as i64 * ONE);
        let (first, end) = quad_span(&row_w, &quad_step, &jitter_max, &highest, row_quads);
        // With one offset for every quad, its part of the edge values once per row
        // (`jitter_max` is that part then).
        let row_w_uniform: [i64; 3] = std::array::from_fn(|i| row_w[i] + jitter_max[i]);
        // The pass buffer index of the row's first quad (its top-left pixel).
        let row_base = (qy - pass.ry0) as usize * pass.width + (x0 - pass.rx0) as usize;
        // The quads of the row whose every lane is inside every edge and the bounds (with
        // one offset for every quad; none otherwise): their mask is whole without a test.
        let (run_first, run_end) = match uniform {
            Some(_) if rows == 0b101 && row_quads > INTERIOR_MIN_QUADS => {
                let bounds = ((x0 < bx0) as i64, ((x1 - x0).max(0) / 2) as i64);
                interior_run(&row_w_uniform, &quad_step, &lowest, bounds)
            }
            _ => (0, 0),
        };
        for k in first..end {
            let qx = x0 + 2 * k as i32;
            let (ox, oy, w00) = match uniform {
                Some((ox, oy)) => {
                    let w00: [i64; 3] =
                        std::array::from_fn(|i| row_w_uniform[i] + k * quad_step[i]);
                    (ox, oy, w00)
                }
                None => {
                    let (ox, oy) = pass.offset(qx, qy);
                    let w00: [i64; 3] = std::array::from_fn(|i| {
                        row_w[i] + k * quad_step[i] + tri.a[i] * ox + tri.b[i] * oy
                    });
                    (ox, oy, w00)
                }
            };
            let mut mask = if run_first <= k && k < run_end {
                0b1111
            } else {
                // (Written out, not `any`/`all`: see `lanes::LanesIn`.)
                let outside = |i: usize| w00[i] + highest[i] < 0;
                if outside(0) || outside(1) || outside(2) {
                    continue; // every lane outside one edge
                }
                let cols = (qx >= bx0) as u8 | (((qx + 1 < x1) as u8) << 1);
                let bounds = row_mask & (cols | (cols << 2));
                let inside = |i: usize| w00[i] + lowest[i] >= 0;
                let mask = if inside(0) && inside(1) && inside(2) {
                    0b1111
                } else {
                    let mut m = 0u8;
                    for (l, o) in lane_offsets.iter().enumerate() {
                        let w: [i64; 3] = std::array::from_fn(|i| w00[i] + o[i]);
                        m |= (tri.inside(&w) as u8) << l;
                    }
                    m
                } & bounds;
                if mask == 0 {
                    continue;
                }
                mask
            };
            // Barycentrics of the four lanes: lane 0 exactly, the others by whole-pixel
            // steps; b[i] holds edge i's barycentric for lanes 0..4.
            let b0 = tri.barycentrics(&w00);
            let b: [Vec4; 3] = [0, 1, 2].map(|i| Vec4::splat(b0[i]) + db[i]);
            let z = (b[0] * tri.z[0] + b[1] * tri.z[1] + b[2] * tri.z[2]).to_array();
            let inv = Vec4::ONE / (b[0] * tri.q[0] + b[1] * tri.q[1] + b[2] * tri.q[2]);
            if by_footprints && derivatives == Derivatives::Quad {
                // The arithmetic of the loop below for k = 0 and 1, without the arrays.
                macro_rules! varying {
                    ($k:expr) => {
                        (b[0] * $k[0] + b[1] * $k[1] + b[2] * $k[2]) * inv
                    };
                }
                let (u, v) = (varying!(qf_u), varying!(qf_v));
                footprints = QuadFootprints {
                    u,
                    v,
                    du_dx: u.yyww() - u.xxzz(),
                    dv_dx: v.yyww() - v.xxzz(),
                    du_dy: u.zwzw() - u.xyxy(),
                    dv_dy: v.zwzw() - v.xyxy(),
                };
            } else if derivatives == Derivatives::Quad {
                for (k, f) in qf.iter().enumerate() {
                    let v = (b[0] * f[0] + b[1] * f[1] + b[2] * f[2]) * inv;
                    // d/dx within each row, d/dy within each column.
                    // (Arrays, not `Vec4` indexing: glam's `Index` is a match per access.)
                    let v_l = v.to_array();
                    let dx = (v.yyww() - v.xxzz()).to_array();
                    let dy = (v.zwzw() - v.xyxy()).to_array();
                    for l in 0..4 {
                        values[l][k] = v_l[l];
                        ddx[l][k] = dx[l];
                        ddy[l][k] = dy[l];
                    }
                }
            }
            // The quad's top-left pixel in the pass buffer; lane l's is `index!(l)` (a lane
            // past the region's last row or column has its mask bit clear and is never read).
            let base = row_base + 2 * k as usize;
            let width = pass.width;
            macro_rules! index {
                ($l:expr) => {
                    base + ($l & 1) + ($l >> 1) * width
                };
            }
            if let Some(func) = depth_test {
                if mask == 0b1111 {
                    // The whole quad: one compare. SAFETY: a quad with every lane set lies
                    // in the region (`write_quad`'s contract: the bounds are in the mask,
                    // or in the interior run's, and the region starts on a quad boundary).
                    let stored = unsafe { pass.quad_depths(base) };
                    mask = func.passes4(Vec4::from_array(z), stored);
                } else {
                    for (l, &z) in z.iter().enumerate() {
                        if mask & (1 << l) != 0 && !func.passes(z, pass.depth[index!(l)]) {
                            mask &= !(1 << l);
                        }
                    }
                }
            }
            if mask == 0 {
                continue;
            }
            if derivatives == Derivatives::Analytic {
                for l in 0..4 {
                    if mask & (1 << l) != 0 {
                        let bl = b.map(|bi| bi.to_array()[l]);
                        let (v, dx, dy) = (&mut values[l], &mut ddx[l], &mut ddy[l]);
                        interpolate_analytic(tri, qf, &bl, v, dx, dy);
                    }
                }
                if by_footprints {
                    // The masked lanes' values (the others' are left from earlier quads,
                    // and their results are not written).
                    macro_rules! lanes {
                        ($a:expr, $k:expr) => {
                            Vec4::new($a[0][$k], $a[1][$k], $a[2][$k], $a[3][$k])
                        };
                    }
                    footprints = QuadFootprints {
                        u: lanes!(values, 0),
                        v: lanes!(values, 1),
                        du_dx: lanes!(ddx, 0),
                        dv_dx: lanes!(ddx, 1),
                        du_dy: lanes!(ddy, 0),
                        dv_dy: lanes!(ddy, 1),
                    };
                }
            }
            let (colors, texels) = if by_footprints {
                program.shade_footprints(mask, &footprints)
            } else {
                let (fx, fy) = (ox as f32 / ONE as f32, oy as f32 / ONE as f32);
                let positions = per_lane!(|l| {
                    Vec2::new(
                        (qx + (l as i32 & 1)) as f32 + fx,
                        (qy + (l as i32 >> 1)) as f32 + fy,
                    )
                });
                let mut quad = QuadFragment::new(mask, positions, z, n, &values, &ddx, &ddy);
                let colors = program.shade(&mut quad);
                (colors, quad.texels())
            };
            let z = depth_test.is_some().then_some(z);
            if mask == 0b1111 {
                // SAFETY: as for the depth test above.
                unsafe { pass.write_quad(base, colors, texels, z) };
                continue;
            }
            for l in 0..4 {
                if mask & (1 << l) != 0 {
                    pass.write_pixel(index!(l), colors[l], texels[l], z.map(|z| z[l]));
                }
            }
        }
        qy += 2;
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

/// Perspective-correct interpolation: f = sum(b_i q_i f_i) / sum(b_i q_i).
#[inline(always)]
fn interpolate(tri: &SetupTriangle, qf: &[[f32; 3]], b: &[f32; 3], out: &mut [f32; MAX_VARYINGS]) {
    let c = b[0] * tri.q[0] + b[1] * tri.q[1] + b[2] * tri.q[2];
    let inv = 1.0 / c;
    for (o, f) in out.iter_mut().zip(qf) {
        *o = (b[0] * f[0] + b[1] * f[1] + b[2] * f[2]) * inv;
    }
}

/// Values and their exact screen derivatives: with a = sum(b_i q_i f_i) and c = sum(b_i q_i)
/// both affine in (x, y), d(a/c)/dx = (da/dx - f dc/dx) / c.
#[inline(always)]
fn interpolate_analytic(
    tri: &SetupTriangle,
    qf: &[[f32; 3]],
    b: &[f32; 3],
    out: &mut [f32; MAX_VARYINGS],
    ddx: &mut [f32; MAX_VARYINGS],
    ddy: &mut [f32; MAX_VARYINGS],
) {
    interpolate(tri, qf, b, out);
    let c = b[0] * tri.q[0] + b[1] * tri.q[1] + b[2] * tri.q[2];
    let inv = 1.0 / c;
    let dcdx = tri.dbdx[0] * tri.q[0] + tri.dbdx[1] * tri.q[1] + tri.dbdx[2] * tri.q[2];
    let dcdy = tri.dbdy[0] * tri.q[0] + tri.dbdy[1] * tri.q[1] + tri.dbdy[2] * tri.q[2];
    for (k, f) in qf.iter().enumerate() {
        let dadx = tri.dbdx[0] * f[0] + tri.dbdx[1] * f[1] + tri.dbdx[2] * f[2];
        let dady = tri.dbdy[0] * f[0] + tri.dbdy[1] * f[1] + tri.dbdy[2] * f[2];
        ddx[k] = (dadx - out[k] * dcdx) * inv;
        ddy[k] = (dady - out[k] * dcdy) * inv;
    }
}
