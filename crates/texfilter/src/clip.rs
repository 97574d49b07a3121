//! Clipping in homogeneous coordinates (Sutherland-Hodgman against planes of clip space).
//!
//! Triangles crossing the near plane (or w <= 0) are clipped, never dropped or drawn
//! inverted. The far plane is clipped too. Instead of clipping to the side planes, a guard
//! band of +-[`GUARD_BAND`] in NDC keeps window coordinates small enough for the
//! rasterizer's fixed-point arithmetic (at most 4.5 x 16384 pixels x 2^12 sub-pixel units
//! = 2^28.2, so edge functions stay below 2^60 in i64); everything inside it is rasterized and scissored.

use glam::Vec4;

use crate::lanes::MAX_VARYINGS;

/// Half-width of the guard band in NDC units.
pub const GUARD_BAND: f32 = 8.0;

/// Smallest w kept: points closer to the eye plane than this are clipped away.
const W_EPSILON: f32 = 1e-6;

/// A vertex as the clipper takes and makes it: clip position and its varyings. (The vertex
/// stage writes a flat buffer sized to the program; only the triangles the clipper cuts are
/// copied into these.)
#[derive(Clone, Copy, Debug)]
pub struct ClipVertex {
    /// Clip-space position (x, y, z, w).
    pub position: Vec4,
    /// Varyings (only the first `n` of [`clip_triangle`] used).
    pub varyings: [f32; MAX_VARYINGS],
}

impl ClipVertex {
    /// A vertex at clip position `position` with `varyings` (at most [`MAX_VARYINGS`];
    /// the rest are 0).
    ///
    /// ```
    /// use texfilter::clip::ClipVertex;
    /// use glam::Vec4;
    /// let v = ClipVertex::new(Vec4::W, &[0.25, 0.5]);
    /// assert_eq!((v.position, &v.varyings[..3]), (Vec4::W, &[0.25, 0.5, 0.0][..]));
    /// ```
    pub fn new(position: Vec4, varyings: &[f32]) -> Self {
        let mut v = [0.0; MAX_VARYINGS];
        v[..varyings.len()].copy_from_slice(varyings);
        ClipVertex {
            position,
            varyings: v,
        }
    }
}

/// Most vertices a triangle can have after clipping against 7 planes.
pub const MAX_CLIPPED: usize = 3 + 7;

/// Signed distances to the clip planes; inside where >= 0.
fn plane_distances(p: Vec4) -> [f32; 7] {
    let g = GUARD_BAND;
    [
        p.w - W_EPSILON,
        p.z + p.w, // near: z >= -w
        p.w - p.z, // far: z <= w
        g * p.w - p.x,
        g * p.w + p.x,
        g * p.w - p.y,
        g * p.w + p.y,
    ]
}

/// Polygon storage without allocation.
#[derive(Clone, Copy)]
pub struct Polygon {
    vertices: [ClipVertex; MAX_CLIPPED],
    len: usize,
}

impl Polygon {
    /// The vertices.
    pub fn vertices(&self) -> &[ClipVertex] {
        &self.vertices[..self.len]
    }

    fn push(&mut self, v: ClipVertex) {
        self.vertices[self.len] = v;
        self.len += 1;
    }
}

/// Whether [`clip_triangle`] returns `tri` unchanged: finite positions, every vertex inside
/// every plane (the common case, which callers with many small triangles test first, to
/// skip building a [`Polygon`]: copying its ten vertices was a fifth of a 2-million-triangle
/// frame).
#[inline]
pub fn trivially_inside(positions: [Vec4; 3]) -> bool {
    positions.iter().all(|p| p.is_finite())
        && positions
            .iter()
            .all(|&p| plane_distances(p).iter().all(|&x| x >= 0.0))
}

/// Whether [`clip_triangle`] returns an empty polygon without clipping: a non-finite
/// position, or every vertex outside one plane. Callers test it before building the
/// polygon's copies of the vertices (most of a 2-million-triangle frame's clipped triangles
/// lie wholly behind the eye or past the guard band).
#[inline]
pub fn trivially_outside(positions: [Vec4; 3]) -> bool {
    if positions.iter().any(|p| !p.is_finite()) {
        return true;
    }
    let d = positions.map(plane_distances);
    (0..7).any(|k| d.iter().all(|dv| dv[k] < 0.0))
}

/// Clips triangle `tri` (with `n` varyings); returns the convex polygon inside the view
/// volume (empty when culled). Non-finite positions give an empty polygon.
pub fn clip_triangle(tri: &[ClipVertex; 3], n: usize) -> Polygon {
    let empty = Polygon {
        vertices: [tri[0]; MAX_CLIPPED],
        len: 0,
    };
    if trivially_outside(tri.each_ref().map(|v| v.position)) {
        return empty;
    }
    let mut poly = empty;
    tri.iter().for_each(|v| poly.push(*v));
    for plane in 0..7 {
        let verts = poly.vertices();
        // A plane every vertex is inside leaves the polygon as it is (the loop below would
        // copy each vertex in order): skipped, with its copy of the polygon. (This is also
        // the trivial accept: inside every plane, the triangle itself.)
        if verts
            .iter()
            .all(|v| plane_distances(v.position)[plane] >= 0.0)
        {
            continue;
        }
        let mut out = empty;
        for (i, a) in verts.iter().enumerate() {
            let b = &verts[(i + 1) % verts.len()];
            let da = plane_distances(a.position)[plane];
            let db = plane_distances(b.position)[plane];
            if da >= 0.0 {
                out.push(*a);
            }
            if (da >= 0.0) != (db >= 0.0) {
                let t = da / (da - db);
                out.push(lerp_vertex(a, b, t, n));
            }
        }
        poly = out;
        if poly.len < 3 {
            return empty;
        }
    }
    poly
}

fn lerp_vertex(a: &ClipVertex, b: &ClipVertex, t: f32, n: usize) -> ClipVertex {
    let mut v = ClipVertex {
        position: a.position.lerp(b.position, t),
        varyings: [0.0; MAX_VARYINGS],
    };
    for k in 0..n {
        v.varyings[k] = a.varyings[k] + (b.varyings[k] - a.varyings[k]) * t;
    }
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cv(x: f32, y: f32, z: f32, w: f32) -> ClipVertex {
        ClipVertex {
            position: Vec4::new(x, y, z, w),
            varyings: [0.0; MAX_VARYINGS],
        }
    }

    #[test]
    fn inside_triangle_is_unchanged() {
        let t = [
            cv(0.0, 0.0, 0.0, 1.0),
            cv(1.0, 0.0, 0.0, 1.0),
            cv(0.0, 1.0, 0.0, 1.0),
        ];
        assert_eq!(clip_triangle(&t, 0).vertices().len(), 3);
    }

    #[test]
    fn one_vertex_behind_the_eye_gives_a_quad_in_front() {
        let t = [
            cv(0.0, 0.0, 0.5, 1.0),
            cv(1.0, 0.0, 0.5, 1.0),
            cv(0.0, 0.0, -3.0, -1.0),
        ];
        let p = clip_triangle(&t, 0);
        assert_eq!(p.vertices().len(), 4);
        for v in p.vertices() {
            assert!(v.position.w > 0.0 && v.position.z >= -v.position.w - 1e-5);
        }
    }

    #[test]
    fn nan_positions_are_dropped() {
        let t = [
            cv(f32::NAN, 0.0, 0.0, 1.0),
            cv(1.0, 0.0, 0.0, 1.0),
            cv(0.0, 1.0, 0.0, 1.0),
        ];
        assert!(clip_triangle(&t, 0).vertices().is_empty());
    }

    /// Sutherland-Hodgman as the textbook states it: every plane in turn, no shortcut.
    fn clip_every_plane(tri: &[ClipVertex; 3], n: usize) -> Vec<ClipVertex> {
        if tri.iter().any(|v| !v.position.is_finite()) {
            return Vec::new();
        }
        let mut poly = tri.to_vec();
        for plane in 0..7 {
            let mut out = Vec::new();
            for (i, a) in poly.iter().enumerate() {
                let b = &poly[(i + 1) % poly.len()];
                let (da, db) = (
                    plane_distances(a.position)[plane],
                    plane_distances(b.position)[plane],
                );
                if da >= 0.0 {
                    out.push(*a);
                }
                if (da >= 0.0) != (db >= 0.0) {
                    out.push(lerp_vertex(a, b, da / (da - db), n));
                }
            }
            poly = out;
            if poly.len() < 3 {
                return Vec::new();
            }
        }
        poly
    }

    #[test]
    fn the_shortcuts_clip_exactly_as_every_plane_in_turn() {
        // Triangles around the view volume (behind the eye, past the guard band, across
        // the near and far planes, on them exactly): the skipped planes, the trivial
        // accept and `trivially_outside` give the textbook's polygon bit for bit.
        let h = |i: u32| {
            let v = i
                .wrapping_mul(2654435761)
                .wrapping_add(0x9e37_79b9)
                .wrapping_mul(2246822519);
            (v >> 8) as f32 / (1u32 << 24) as f32
        };
        let coordinate = |i: u32| match i % 7 {
            0 => 0.0,
            1 => 1.0,
            2 => -1.0,
            3 => GUARD_BAND,
            _ => (h(i) - 0.5) * 40.0,
        };
        let (mut clipped, mut outside, mut inside) = (0, 0, 0);
        for t in 0..20_000u32 {
            let tri: [ClipVertex; 3] = std::array::from_fn(|k| {
                let i = 13 * t + 4 * k as u32;
                let mut v = if t % 3 == 0 {
                    // Well inside (a third of them).
                    let w = 1.0 + h(i + 3);
                    cv(
                        (h(i) - 0.5) * w,
                        (h(i + 1) - 0.5) * w,
                        (h(i + 2) - 0.5) * w,
                        w,
                    )
                } else {
                    cv(
                        coordinate(i),
                        coordinate(i + 1),
                        coordinate(i + 2),
                        h(i + 3) * 4.0 - 1.0,
                    )
                };
                v.varyings[0] = h(i + 5);
                v
            });
            let want = clip_every_plane(&tri, 1);
            let got = clip_triangle(&tri, 1);
            let bits = |v: &ClipVertex| {
                (
                    v.position.to_array().map(f32::to_bits),
                    v.varyings[0].to_bits(),
                )
            };
            let (got_bits, want_bits): (Vec<_>, Vec<_>) = (
                got.vertices().iter().map(bits).collect(),
                want.iter().map(bits).collect(),
            );
            assert_eq!(
                got_bits,
                want_bits,
                "triangle {t}: {:?}",
                tri.map(|v| v.position)
            );
            let positions = tri.map(|v| v.position);
            if trivially_outside(positions) {
                assert!(want.is_empty(), "triangle {t} is not outside");
                outside += 1;
            } else if trivially_inside(positions) {
                inside += 1;
            } else if !want.is_empty() {
                clipped += 1;
            }
        }
        // Every kind was met.
        assert!(
            outside > 1000 && inside > 100 && clipped > 1000,
            "{outside} {inside} {clipped}"
        );
    }
}
