//! Rasterization: triangle setup in fixed point, edge functions with the top-left fill
//! rule, the per-quad sample pattern, and (in [`quads`]) the loop that walks a triangle in
//! 2x2 quads: coverage, depth test, interpolation, derivatives, then the fragment stage.
//!
//! Window coordinates are snapped to 1/4096 pixel ([`SUBPIXEL_BITS`] = 12; GPUs use 8 or
//! more: 12 keeps the snap error of interpolated attributes below 1e-4 of a texel), and
//! the edge functions are evaluated exactly in 64-bit integers. Two triangles that share
//! an edge see the same edge function with opposite sign, and the top-left rule gives
//! every sample exactly on it to one of them: no gaps, no double coverage.

mod pass_buffer;
pub mod quads;
mod spans;

/// Bits of sub-pixel precision of vertex and sample positions.
pub const SUBPIXEL_BITS: u32 = 12;
/// One pixel in fixed-point units.
pub const ONE: i64 = 1 << SUBPIXEL_BITS;

/// Largest window coordinate accepted (2^17 pixels): in fixed point 2^29, so edge-function
/// products stay below 2^61 in i64.
pub const MAX_WINDOW_COORD: f32 = 131072.0;

/// A triangle in window space, ready to rasterize: vertices ordered so its area is
/// positive, edge function coefficients, and per-vertex depth and 1/w for interpolation.
///
/// Its varyings are kept apart, sized to its draw ([`SetupTriangle::new`] appends them to
/// a list): slots for the most varyings a program may have were 192 of the triangle's 370
/// bytes, where the built-in scenes use 2, and a 2-million-triangle frame wrote and read
/// them all back once a frame.
#[derive(Clone, Debug)]
pub struct SetupTriangle {
    /// Edge i (opposite vertex i): `w_i(P) = a[i] * P.x + b[i] * P.y + c[i]`, P in fixed point.
    pub a: [i64; 3],
    /// See `a`.
    pub b: [i64; 3],
    /// See `a`.
    pub c: [i64; 3],
    /// 1 for edges that are not top or left edges (samples exactly on them are outside).
    pub bias: [i64; 3],
    /// The pixels whose sample can lie in the triangle's bounds ([`Viewport::samples`]),
    /// clamped to the framebuffer: x0..x1, y0..y1 (exclusive ends).
    pub bbox: [i32; 4],
    /// Window depth in [0, 1] per vertex.
    pub z: [f32; 3],
    /// 1 / w_clip per vertex.
    pub q: [f32; 3],
    /// Which draw call it belongs to.
    pub draw: u32,
    /// d(barycentric_i)/dx per pixel.
    pub dbdx: [f32; 3],
    /// d(barycentric_i)/dy per pixel.
    pub dbdy: [f32; 3],
    /// 1 / area.
    pub inv_area: f32,
}

/// Where in its pixel a pass's sample can lie: fixed-point offsets `first..=last` from the
/// pixel's top-left corner, on both axes.
///
/// Setup keeps only the pixels whose sample can fall inside a triangle's bounds. With one
/// sample at every pixel's centre, a triangle whose bounds lie between two rows or columns
/// of centres covers no sample and is not set up at all: most of the 2-million-triangle
/// plane's triangles past mid-distance are smaller than a pixel, and dropping them before
/// they were stored and binned took its frame from 96 to 69 ms (2 threads, medians of six
/// interleaved rounds).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SampleSpread {
    first: i64,
    last: i64,
}

impl SampleSpread {
    /// Every sample at its pixel's centre (one sample per pixel).
    pub const CENTRE: SampleSpread = SampleSpread {
        first: ONE / 2,
        last: ONE / 2,
    };
    /// Samples anywhere in their pixel (jittered patterns).
    pub const ANYWHERE: SampleSpread = SampleSpread {
        first: 0,
        last: ONE - 1,
    };

    /// The spread of `pattern`'s samples.
    pub fn of(pattern: &SamplePattern) -> SampleSpread {
        if pattern.samples() == 1 {
            SampleSpread::CENTRE
        } else {
            SampleSpread::ANYWHERE
        }
    }

    /// The pixels `lo..hi` (along one axis) whose sample can lie in the fixed-point range
    /// `min..=max`: pixel p's samples lie in `p * ONE + first..=p * ONE + last`.
    #[inline(always)]
    fn pixels(self, min: i64, max: i64) -> (i64, i64) {
        // The first p with p * ONE + last >= min, and one past the last p with
        // p * ONE + first <= max (arithmetic shifts: floor division, negatives included).
        let lo = (min - self.last + ONE - 1) >> SUBPIXEL_BITS;
        let hi = ((max - self.first) >> SUBPIXEL_BITS) + 1;
        (lo, hi)
    }
}

/// What setup needs to know of the framebuffer: its size in pixels and where in a pixel
/// its samples can lie.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Viewport {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Where the samples lie in their pixels.
    pub samples: SampleSpread,
}

/// A vertex in window space (x right, y down, in pixels).
#[derive(Clone, Copy, Debug)]
pub struct WindowVertex {
    /// Window x in pixels.
    pub x: f32,
    /// Window y in pixels (0 at the top).
    pub y: f32,
    /// Depth in [0, 1].
    pub z: f32,
    /// 1 / w_clip.
    pub q: f32,
}

/// Which triangles are discarded by their winding.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum CullMode {
    /// Draw both sides.
    #[default]
    None,
    /// Discard triangles that are clockwise in NDC (OpenGL's default front face is CCW).
    Back,
    /// Discard counter-clockwise ones.
    Front,
}

/// Depth comparison.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum DepthFunc {
    /// Pass if nearer.
    #[default]
    Less,
    /// Pass if nearer or equal.
    LessEqual,
    /// Always pass (depth is still written).
    Always,
}

impl DepthFunc {
    /// Whether a fragment at depth `z` passes against the `stored` depth.
    #[inline(always)]
    pub fn passes(self, z: f32, stored: f32) -> bool {
        match self {
            DepthFunc::Less => z < stored,
            DepthFunc::LessEqual => z <= stored,
            DepthFunc::Always => true,
        }
    }

    /// [`DepthFunc::passes`] for four lanes at once: bit l set where lane l passes.
    #[inline(always)]
    pub fn passes4(self, z: glam::Vec4, stored: glam::Vec4) -> u8 {
        match self {
            DepthFunc::Less => z.cmplt(stored).bitmask() as u8,
            DepthFunc::LessEqual => z.cmple(stored).bitmask() as u8,
            DepthFunc::Always => 0b1111,
        }
    }
}

/// `v` in fixed point, rounded half away from zero: `(v * ONE).round()`, written with a
/// truncating conversion because `f64::round` is a libm call in the baseline x86-64 code
/// (4 % of the 2-million-triangle frame). `v` is finite and at most [`MAX_WINDOW_COORD`]
/// in size (checked by the caller), so `x` and its fraction are exact.
#[inline(always)]
fn to_fixed(v: f32) -> i64 {
    let x = v as f64 * ONE as f64;
    let whole = x as i64;
    let fraction = x - whole as f64;
    if fraction >= 0.5 {
        whole + 1
    } else if fraction <= -0.5 {
        whole - 1
    } else {
        whole
    }
}

impl SetupTriangle {
    /// Sets up a triangle; `None` if it is degenerate (zero area after snapping), culled,
    /// or its bounds hold no sample of the `viewport` (outside it, or between two rows or
    /// columns of the pixels' samples). A triangle set up may still cover no sample (a
    /// diagonal sliver whose bounds hold one it misses).
    ///
    /// A triangle set up also appends its varyings divided by w_clip (for
    /// perspective-correct interpolation) to `qf`: one entry per varying of `varyings`
    /// (each vertex's values, all of one length), holding that varying at the triangle's
    /// three vertices in the triangle's order. A triangle that is not set up appends
    /// nothing.
    ///
    /// ```
    /// use texfilter::raster::{CullMode, SampleSpread, SetupTriangle, Viewport, WindowVertex};
    /// let v = |x, y, q| WindowVertex { x, y, z: 0.5, q };
    /// let uv = [[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]];
    /// let varyings = uv.each_ref().map(|a| &a[..]);
    /// let mut qf = Vec::new();
    /// let jittered = Viewport { width: 16, height: 16, samples: SampleSpread::ANYWHERE };
    /// let corners = [v(1.0, 1.0, 1.0), v(1.0, 9.0, 0.5), v(9.0, 1.0, 0.25)];
    /// let tri = SetupTriangle::new(corners, varyings, CullMode::None, jittered, 0, &mut qf);
    /// assert_eq!(tri.map(|t| t.bbox), Some([1, 1, 10, 10]));
    /// // u, then v, at each vertex times its 1/w, with the second and third vertices
    /// // swapped to make the triangle's area positive.
    /// assert_eq!(qf, [[0.0, 0.0, 0.5], [0.0, 0.25, 0.0]]);
    /// // Samples at the pixel centres: pixel 9's centre (9.5) is past x = 9.
    /// let centres = Viewport { samples: SampleSpread::CENTRE, ..jittered };
    /// let tri = SetupTriangle::new(corners, varyings, CullMode::None, centres, 0, &mut qf);
    /// assert_eq!(tri.map(|t| t.bbox), Some([1, 1, 9, 9]));
    /// // A triangle of zero area, and one between the centres 1.5 and 2.5: nothing set up,
    /// // nothing appended.
    /// let flat = [v(1.0, 1.0, 1.0), v(5.0, 5.0, 1.0), v(9.0, 9.0, 1.0)];
    /// let thin = [v(1.6, 1.0, 1.0), v(2.4, 1.0, 1.0), v(2.0, 9.0, 1.0)];
    /// assert!(SetupTriangle::new(flat, varyings, CullMode::None, centres, 0, &mut qf).is_none());
    /// assert!(SetupTriangle::new(thin, varyings, CullMode::None, centres, 0, &mut qf).is_none());
    /// assert_eq!(qf.len(), 4);
    /// // Jittered samples may lie anywhere in pixels 1 and 2.
    /// assert!(SetupTriangle::new(thin, varyings, CullMode::None, jittered, 0, &mut qf).is_some());
    /// ```
    pub fn new(
        v: [WindowVertex; 3],
        varyings: [&[f32]; 3],
        cull: CullMode,
        viewport: Viewport,
        draw: u32,
        qf: &mut Vec<[f32; 3]>,
    ) -> Option<Self> {
        // The guard band keeps real vertices within 4.5 x 16384 pixels; clipping in f32 can
        // still produce garbage far outside when the input spans huge magnitudes. Such a
        // triangle has no precision left: skip it rather than overflow the fixed point.
        if v.iter()
            .any(|p| !(p.x.abs() <= MAX_WINDOW_COORD && p.y.abs() <= MAX_WINDOW_COORD))
        {
            return None;
        }
        let mut x = v.map(|p| to_fixed(p.x));
        let mut y = v.map(|p| to_fixed(p.y));
        let orient = (x[1] - x[0]) * (y[2] - y[0]) - (y[1] - y[0]) * (x[2] - x[0]);
        if orient == 0 {
            return None;
        }
        // y points down in window space, so a negative orientation is CCW in NDC.
        let ccw = orient < 0;
        match cull {
            CullMode::Back if !ccw => return None,
            CullMode::Front if ccw => return None,
            _ => {}
        }
        let mut order = [0usize, 1, 2];
        if orient < 0 {
            order = [0, 2, 1];
            x = [x[0], x[2], x[1]];
            y = [y[0], y[2], y[1]];
        }
        let area = orient.abs();
        let (mut a, mut b, mut c, mut bias) = ([0i64; 3], [0i64; 3], [0i64; 3], [0i64; 3]);
        for i in 0..3 {
            let (j, k) = ((i + 1) % 3, (i + 2) % 3);
            // w_i(P) = orient(v_j, v_k, P)
            a[i] = -(y[k] - y[j]);
            b[i] = x[k] - x[j];
            c[i] = (y[k] - y[j]) * x[j] - (x[k] - x[j]) * y[j];
            let top = y[j] == y[k] && x[k] > x[j];
            let left = y[k] < y[j];
            bias[i] = if top || left { 0 } else { 1 };
        }
        let spread = viewport.samples;
        let (x0, x1) = spread.pixels(*x.iter().min()?, *x.iter().max()?);
        let (y0, y1) = spread.pixels(*y.iter().min()?, *y.iter().max()?);
        let (x0, x1) = (x0.max(0), x1.min(viewport.width as i64));
        let (y0, y1) = (y0.max(0), y1.min(viewport.height as i64));
        if x0 >= x1 || y0 >= y1 {
            return None;
        }
        let vo = order.map(|i| v[i]);
        let n = varyings[0].len();
        debug_assert!(
            varyings.iter().all(|f| f.len() == n),
            "one count for every vertex"
        );
        qf.extend((0..n).map(|k| order.map(|i| varyings[i][k] * v[i].q)));
        let inv_area = ONE as f64 / area as f64;
        Some(SetupTriangle {
            a,
            b,
            c,
            bias,
            bbox: [x0 as i32, y0 as i32, x1 as i32, y1 as i32],
            z: vo.map(|p| p.z),
            q: vo.map(|p| p.q),
            draw,
            dbdx: a.map(|ai| (ai as f64 * inv_area) as f32),
            dbdy: b.map(|bi| (bi as f64 * inv_area) as f32),
            inv_area: (1.0 / area as f64) as f32,
        })
    }

    /// Edge function values at fixed-point point (px, py).
    #[inline(always)]
    pub fn edges_at(&self, px: i64, py: i64) -> [i64; 3] {
        std::array::from_fn(|i| self.a[i] * px + self.b[i] * py + self.c[i])
    }

    /// Whether a sample anywhere in the pixels `x0..x1` x `y0..y1` can be inside: false
    /// when one edge is outside over the whole rectangle (its largest value there, at the
    /// corner its coefficients' signs point to, is below the top-left bias). Conservative:
    /// true does not mean a sample is inside.
    ///
    /// ```
    /// use texfilter::raster::{CullMode, SampleSpread, SetupTriangle, Viewport, WindowVertex};
    /// let v = |x, y| WindowVertex { x, y, z: 0.5, q: 1.0 };
    /// let viewport = Viewport { width: 64, height: 64, samples: SampleSpread::CENTRE };
    /// // A thin diagonal from the top left to the bottom right.
    /// let corners = [v(0.0, 0.0), v(64.0, 63.0), v(64.0, 64.0)];
    /// let tri = SetupTriangle::new(corners, [&[]; 3], CullMode::None, viewport, 0, &mut Vec::new())
    ///     .unwrap();
    /// assert!(tri.may_cover(0, 0, 16, 16)); // on the diagonal
    /// assert!(!tri.may_cover(32, 0, 64, 16)); // above it, inside its bounds
    /// assert!(!tri.may_cover(0, 48, 16, 64)); // below it
    /// ```
    pub fn may_cover(&self, x0: i32, y0: i32, x1: i32, y1: i32) -> bool {
        let (lx, hx) = (x0 as i64 * ONE, x1 as i64 * ONE - 1);
        let (ly, hy) = (y0 as i64 * ONE, y1 as i64 * ONE - 1);
        let reaches = |i: usize| {
            let x = if self.a[i] > 0 { hx } else { lx };
            let y = if self.b[i] > 0 { hy } else { ly };
            self.a[i] * x + self.b[i] * y + self.c[i] - self.bias[i] >= 0
        };
        reaches(0) && reaches(1) && reaches(2)
    }

    /// Whether edge values `w` are inside under the top-left rule.
    #[inline(always)]
    pub fn inside(&self, w: &[i64; 3]) -> bool {
        (w[0] - self.bias[0]) | (w[1] - self.bias[1]) | (w[2] - self.bias[2]) >= 0
    }

    /// Screen-space barycentrics from edge values.
    #[inline(always)]
    pub fn barycentrics(&self, w: &[i64; 3]) -> [f32; 3] {
        [
            w[0] as f32 * self.inv_area,
            w[1] as f32 * self.inv_area,
            w[2] as f32 * self.inv_area,
        ]
    }
}

/// The deterministic stratified jittered sample pattern.
///
/// Sample s of a pixel lies in stratum (s mod nx, s div nx) of an nx x ny grid
/// (nx * ny = samples per pixel, nx the largest divisor not above the square root),
/// jittered within it by a hash of (seed, quad, s). The four pixels of a 2x2 quad share
/// the offsets, so quad differences step exactly one pixel; the jitter changes from quad
/// to quad, so the pattern has no period. One sample per pixel sits at the pixel centre.
#[derive(Clone, Copy, Debug)]
pub struct SamplePattern {
    samples: u32,
    nx: u32,
    ny: u32,
    seed: u64,
}

impl SamplePattern {
    /// The pattern for `samples` samples per pixel.
    pub fn new(samples: u32, seed: u64) -> Self {
        let samples = samples.max(1);
        let mut nx = (samples as f64).sqrt() as u32;
        while samples % nx != 0 {
            nx -= 1;
        }
        SamplePattern {
            samples,
            nx,
            ny: samples / nx,
            seed,
        }
    }

    /// Samples per pixel.
    pub fn samples(&self) -> u32 {
        self.samples
    }

    /// The seed of the jitter.
    pub fn seed(&self) -> u64 {
        self.seed
    }

    /// Offset of sample `s` inside pixels of the quad containing pixel (x, y), in
    /// fixed-point units within [0, ONE).
    #[inline(always)]
    pub fn offset(&self, x: i32, y: i32, s: u32) -> (i64, i64) {
        self.offset_of_quad(self.quad_key(x, y), s)
    }

    /// The part of the jitter hash that depends on the quad alone (of the quad containing
    /// pixel (x, y)): a pass over a region reuses it for every sample, hashing once per quad
    /// and sample instead of four times.
    #[inline(always)]
    pub fn quad_key(&self, x: i32, y: i32) -> u64 {
        splitmix(splitmix(splitmix(self.seed) ^ (x >> 1) as u64) ^ (y >> 1) as u64)
    }

    /// [`SamplePattern::offset`] from the quad's [`SamplePattern::quad_key`].
    #[inline(always)]
    pub fn offset_of_quad(&self, key: u64, s: u32) -> (i64, i64) {
        if self.samples == 1 {
            return (ONE / 2, ONE / 2);
        }
        let h = splitmix(key ^ s as u64);
        let jx = (h >> 40) as f64 / (1u64 << 24) as f64;
        let jy = ((h >> 16) & 0xFF_FFFF) as f64 / (1u64 << 24) as f64;
        let sx = (s % self.nx) as f64;
        let sy = (s / self.nx) as f64;
        let ox = ((sx + jx) / self.nx as f64 * ONE as f64) as i64;
        let oy = ((sy + jy) / self.ny as f64 * ONE as f64) as i64;
        (ox.min(ONE - 1), oy.min(ONE - 1))
    }
}

#[inline(always)]
fn splitmix(mut z: u64) -> u64 {
    z = z.wrapping_add(0x9E37_79B9_7F4A_7C15);
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^ (z >> 31)
}

#[cfg(test)]
mod tests;
