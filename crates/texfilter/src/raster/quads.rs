//! The per-quad raster loop: one triangle into one sample pass of a tile.
//!
//! A `PassBuffer` (`pass_buffer.rs`) is a one-sample colour and depth buffer over a
//! tile's region (the tile plus the pixel filter's margin). `rasterize_into` walks a
//! triangle's bounding box in 2x2 quads, decides coverage with the exact integer edge
//! functions, runs the depth test, interpolates the varyings perspective-correctly with
//! their derivatives (quad differences or the analytic Jacobian), hands the quad to the
//! program's fragment stage and writes the covered lanes. See `docs/design.md`, "Rasterization" and "Derivatives".

use glam::{Vec2, Vec4, Vec4Swizzles};

pub(crate) use super::pass_buffer::{PassBuffer, PixelRect};
use super::spans::{interior_run, quad_span, INTERIOR_MIN_QUADS};
use super::{DepthFunc, SetupTriangle, ONE};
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

    /// Whether [`rasterize_into`] shades quads two at a time
    /// ([`QuadStage::shade_footprints_pair`]): for a stage whose lookups are long chains
    /// that the core can overlap when two quads' stages come side by side. Only with
    /// [`QuadStage::FOOTPRINTS_ONLY`].
    const PAIRS: bool = false;

    /// [`QuadStage::shade_footprints`] of two quads, each as that gives it. Called only
    /// where [`QuadStage::PAIRS`] is true.
    fn shade_footprints_pair(
        &self,
        masks: [u8; 2],
        quads: [&QuadFootprints; 2],
    ) -> [([Vec4; 4], [u32; 4]); 2] {
        let _ = (masks, quads);
        unreachable!("shade_footprints_pair on a stage that does not pair quads")
    }
}

impl QuadStage for dyn Program {
    #[inline(always)]
    fn shade(&self, quad: &mut QuadFragment<'_>) -> [Vec4; 4] {
        self.fragment_quad(quad)
    }
}

/// Rasterizes one triangle into the pass buffer at sample `sample` of each pixel: quads,
/// coverage, depth test, interpolation and derivatives, then the fragment stage.
///
/// Per quad, the three edge functions are evaluated once at lane 0; lane offsets are whole
/// pixels, so every lane's values follow by adding constants, and the four lanes'
/// coverage is one branch-free test ([`lanes_inside`]; exact: integer edge values), as is
/// the depth test (one four-lane compare). Barycentrics, depth and the varyings are then
/// computed for the four lanes as vectors: lane 0's barycentrics from its exact edge
/// values, the other lanes' by adding whole-pixel steps, within an ulp or so of their own.
///
/// Along a row of quads the edge values step by whole quads (integers, so exactly the
/// values evaluated afresh), and each row walks only the span of quads that can reach
/// inside every edge ([`quad_span`]) instead of the whole bounding box; at one sample per
/// pixel, the quads of a long row that lie wholly inside ([`interior_run`]) skip the
/// coverage test.
///
/// A stage that pairs its quads ([`QuadStage::PAIRS`]: the scenes' mip modes) gets them
/// two at a time, each held after its depth test until the triangle's next quad is ready
/// (the two never share a pixel, so the order of their writes does not matter); the last
/// one, if alone, is shaded by itself when the triangle is done. Why:
/// one trilinear quad's chain of dependent work is longer than the core's reorder window,
/// and two side by side took 5.20 ms a 1024x1024 frame where one at a time took 6.74.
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
    // Per edge, each lane's offset minus the bias: lane l is inside edge i iff
    // w00[i] + biased[i][l] >= 0 (`lanes_inside`).
    let biased: [[i64; 4]; 3] = std::array::from_fn(|i| lane_offsets.map(|o| o[i] - tri.bias[i]));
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
    // A quad shaded with the next one (`QuadStage::PAIRS`): its buffer index, mask,
    // footprints and depths.
    let pairs = S::PAIRS && by_footprints && derivatives == Derivatives::Quad;
    let mut waiting: Option<(usize, u8, QuadFootprints, Option<[f32; 4]>)> = None;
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
                let cols = (qx >= bx0) as u8 | (((qx + 1 < x1) as u8) << 1);
                let bounds = row_mask & (cols | (cols << 2));
                let mask = lanes_inside(&w00, &biased) & bounds;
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
            // past the region's last row or column has its mask bit clear and is never
            // written).
            let base = row_base + 2 * k as usize;
            let width = pass.width;
            macro_rules! index {
                ($l:expr) => {
                    base + ($l & 1) + ($l >> 1) * width
                };
            }
            if let Some(func) = depth_test {
                // All four lanes' stored depths, whatever the mask: one compare, no branch
                // per lane (a lane outside the mask reads some other pixel's depth, or the
                // buffer's padding, and its result is masked off). SAFETY: `base` is the
                // top-left pixel of a quad with a lane in the region
                // (`PassBuffer::quad_depths`' contract).
                let stored = unsafe { pass.quad_depths(base) };
                mask &= func.passes4(Vec4::from_array(z), stored);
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
            if pairs {
                let z = depth_test.is_some().then_some(z);
                let Some((first, first_mask, quad, first_z)) = waiting.take() else {
                    waiting = Some((base, mask, footprints, z));
                    continue;
                };
                let masks = [first_mask, mask];
                let [(c0, t0), (c1, t1)] =
                    program.shade_footprints_pair(masks, [&quad, &footprints]);
                // SAFETY: a full mask lies in the region (`PassBuffer::write_quad`'s contract:
                // the bounds are in the mask, or in the interior run's, and the region starts
                // on a quad boundary); `write_lanes` checks what it needs of other masks.
                unsafe {
                    pass.write_lanes(first, first_mask, c0, t0, first_z);
                    pass.write_lanes(base, mask, c1, t1, z);
                }
                continue;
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
            // (Written out, not `write_lanes`: through it, the nearest and bilinear frames
            // took 10 % longer, 2.07 against 1.88 ms and 3.17 against 2.90; but a partly
            // covered quad of a pass without per-pixel counts takes its branch-free write.)
            if mask == 0b1111 {
                // SAFETY: a full mask lies in the region (`PassBuffer::write_quad`'s contract,
                // as for the pairs above).
                unsafe { pass.write_quad(base, colors, texels, z) };
                continue;
            }
            if !pass.per_pixel_stats {
                // SAFETY: as for the pairs above (`write_lanes` checks a partial quad's
                // `base` before it writes the quad whole).
                unsafe { pass.write_lanes(base, mask, colors, texels, z) };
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
    if let Some((base, mask, quad, z)) = waiting {
        let (colors, texels) = program.shade_footprints(mask, &quad);
        // SAFETY: a full mask lies in the region (`PassBuffer::write_quad`'s contract, as in
        // the loop); `write_lanes` checks what it needs of other masks.
        unsafe { pass.write_lanes(base, mask, colors, texels, z) };
    }
}

/// The lanes of a quad inside all three edges: bit l set where every
/// `w00[i] + biased[i][l]` is not negative (`biased`: each lane's offset from lane 0 minus
/// the edge's top-left bias).
///
/// Without a branch: OR-ing the three values leaves a lane's sign bit set exactly when one
/// of them is negative. The tests it replaces (every lane outside one edge, every lane
/// inside all, else lane by lane) branched three ways on each quad, which the quads along
/// a mesh's edges take in no pattern. With them, and the depth test's lane-by-lane branches
/// (now one compare, `rasterize_into`), the spider's 1024x1024 trilinear frame had 375,000
/// mispredicted branches in its raster loop; without, 321,000 (callgrind's branch
/// simulation, one thread), and took 5 % less time.
///
/// On x86-64 in SSE2 (every x86-64 CPU has it, so the baseline copy of the raster loop
/// may use it too): two lanes to a register, the sign bits taken by `movmskpd`. The
/// compiler left the scalar form scalar, 43 instructions a quad.
#[inline(always)]
pub(super) fn lanes_inside(w00: &[i64; 3], biased: &[[i64; 4]; 3]) -> u8 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::*;
        // SAFETY: SSE2 is part of x86-64; the loads read the arrays' own elements.
        unsafe {
            // Edge i's values at lanes 0-1 and 2-3. (A macro, not a closure: see
            // `lanes::per_lane`.)
            macro_rules! edge {
                ($i:expr) => {{
                    let w = _mm_set1_epi64x(w00[$i]);
                    let o = biased[$i].as_ptr() as *const __m128i;
                    (
                        _mm_add_epi64(w, _mm_loadu_si128(o)),
                        _mm_add_epi64(w, _mm_loadu_si128(o.add(1))),
                    )
                }};
            }
            let ((a0, a1), (b0, b1), (c0, c1)) = (edge!(0), edge!(1), edge!(2));
            let low = _mm_or_si128(_mm_or_si128(a0, b0), c0);
            let high = _mm_or_si128(_mm_or_si128(a1, b1), c1);
            let outside = _mm_movemask_pd(_mm_castsi128_pd(low))
                | (_mm_movemask_pd(_mm_castsi128_pd(high)) << 2);
            !(outside as u8) & 0b1111
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let mut outside = 0u8;
        let lanes = biased[0].iter().zip(&biased[1]).zip(&biased[2]);
        for (l, ((o0, o1), o2)) in lanes.enumerate() {
            let any = (w00[0] + o0) | (w00[1] + o1) | (w00[2] + o2);
            outside |= ((any as u64 >> 63) as u8) << l;
        }
        !outside & 0b1111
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
