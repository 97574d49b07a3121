//! The footprint ellipse of a round pixel: the image of the unit circle under the footprint
//! Jacobian J = [duv_dx duv_dy] (in texels per pixel). Its semi-axes are J's singular values
//! sigma_major >= sigma_minor along the left singular vectors, the eigenvectors of
//! J J^T = [[A, B], [B, C]]. A leaf module: it imports nothing else of `sampler`.
//!
//! Unlike the derivative vectors (conjugate semi-diameters of the same ellipse, and its
//! axes only when they are perpendicular), the singular values are the ellipse's true
//! axes whatever the camera's roll: the shorter derivative overestimates the minor axis of
//! a sheared footprint, which then blurs.

use glam::{BVec4A, Vec2, Vec4};

use crate::lanes::per_lane;

/// The axes of the footprint ellipse, in the units of the Jacobian it came from.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FootprintEllipse {
    /// The larger singular value: the semi-major axis's length.
    pub sigma_major: f32,
    /// The smaller singular value (0 for a degenerate J): the semi-minor axis's length.
    pub sigma_minor: f32,
    /// Unit direction of the major axis.
    pub major: Vec2,
    /// Unit direction of the minor axis, `major.perp()`.
    pub minor: Vec2,
}

impl FootprintEllipse {
    /// What a Jacobian with a NaN or infinite entry gives: NaN axes along the coordinate
    /// axes (the filters then magnify, as for a NaN level of detail).
    pub const NON_FINITE: FootprintEllipse = FootprintEllipse {
        sigma_major: f32::NAN,
        sigma_minor: f32::NAN,
        major: Vec2::X,
        minor: Vec2::Y,
    };

    /// The semi-major axis as a vector.
    #[inline(always)]
    pub fn major_axis(&self) -> Vec2 {
        self.major * self.sigma_major
    }

    /// The semi-minor axis as a vector.
    #[inline(always)]
    pub fn minor_axis(&self) -> Vec2 {
        self.minor * self.sigma_minor
    }
}

/// sqrt(x^2 + y^2) for finite `x` and `y`: the square root in f64 of the f64 sum of the
/// squares (each exact there), rounded to f32. That is how glibc's `hypotf` computes it, so
/// the same bits as `f32::hypot` on Linux, but inline: the library call was 5 % of a
/// feline16 frame. (It is also the same on every platform, where `f32::hypot` is whatever
/// the platform's libm does.) No overflow or underflow: the squares of f32 values are
/// within f64's range.
#[inline(always)]
fn hypot(x: f32, y: f32) -> f32 {
    let (x, y) = (x as f64, y as f64);
    (x * x + y * y).sqrt() as f32
}

/// The ellipse that the unit circle of screen space maps to under J = [`dx` `dy`] (columns:
/// the footprint's derivatives, in texels): J's singular values and left singular vectors.
///
/// Closed form, stable where it matters: J is first scaled by its largest entry (no
/// overflow or underflow in the squares); sigma_major^2 = (A + C)/2 + hypot((A - C)/2, B);
/// sigma_minor = |det J| / sigma_major (not the difference of the two nearly equal terms,
/// which cancels for a degenerate J); the major direction from the eigenvector row
/// without cancellation. A nearly isotropic J gives nearly equal values and some
/// orthonormal pair; an isotropic one gives the coordinate axes; a zero J zero values.
///
/// ```
/// use glam::Vec2;
/// use texfilter::sampler::footprint_ellipse;
/// let e = footprint_ellipse(Vec2::new(3.0, 0.0), Vec2::new(0.0, -1.0));
/// assert!((e.sigma_major - 3.0).abs() < 1e-6 && (e.sigma_minor - 1.0).abs() < 1e-6);
/// assert_eq!(e.major.abs(), Vec2::X);
/// // A sheared J: the derivatives are 1 and 1.41 long, the true minor axis 0.62.
/// let e = footprint_ellipse(Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0));
/// assert!((e.sigma_minor - 0.618034).abs() < 1e-5 && (e.sigma_major - 1.618034).abs() < 1e-5);
/// ```
#[inline(always)]
pub fn footprint_ellipse(dx: Vec2, dy: Vec2) -> FootprintEllipse {
    if !(dx.is_finite() && dy.is_finite()) {
        return FootprintEllipse::NON_FINITE;
    }
    let scale = dx.abs().max(dy.abs()).max_element();
    if scale == 0.0 {
        return FootprintEllipse {
            sigma_major: 0.0,
            sigma_minor: 0.0,
            major: Vec2::X,
            minor: Vec2::Y,
        };
    }
    let (x, y) = (dx / scale, dy / scale);
    // J J^T = dx dx^T + dy dy^T.
    let a = x.x * x.x + y.x * y.x;
    let b = x.x * x.y + y.x * y.y;
    let c = x.y * x.y + y.y * y.y;
    let half_diff = 0.5 * (a - c);
    let d = hypot(half_diff, b);
    let lambda_major = 0.5 * (a + c) + d;
    let sigma_major = lambda_major.sqrt();
    let det = (x.x * y.y - x.y * y.x).abs();
    let sigma_minor = if sigma_major > 0.0 {
        (det / sigma_major).min(sigma_major)
    } else {
        0.0
    };
    // (J J^T - lambda I) v = 0: v = (lambda - C, B) = (half_diff + d, B), or
    // (B, lambda - A) = (B, d - half_diff); take the one whose first sum has no cancellation.
    let v = if half_diff >= 0.0 {
        Vec2::new(half_diff + d, b)
    } else {
        Vec2::new(b, d - half_diff)
    };
    let len = v.length();
    let major = if len > 0.0 && len.is_finite() {
        v / len
    } else {
        Vec2::X
    };
    FootprintEllipse {
        sigma_major: sigma_major * scale,
        sigma_minor: sigma_minor * scale,
        major,
        minor: major.perp(),
    }
}

/// [`footprint_ellipse`] of four Jacobians (lane k: `dx[k]`, `dy[k]`) side by side, the
/// same operations lane by lane in SoA vectors: the same bits (tested). Why: one ellipse is
/// a chain of divisions and square roots that its lookup waits on; a Feline quad needs four,
/// and one at a time they were a long serial stretch of each lookup (four side by side:
/// feline16 5 % fewer instructions and about 15 % less time, README "Performance").
#[inline(always)]
pub(crate) fn footprint_ellipses4(dx: [Vec2; 4], dy: [Vec2; 4]) -> [FootprintEllipse; 4] {
    let (xx, xy) = (Vec4::from(dx.map(|v| v.x)), Vec4::from(dx.map(|v| v.y)));
    let (yx, yy) = (Vec4::from(dy.map(|v| v.x)), Vec4::from(dy.map(|v| v.y)));
    let finite = |v: Vec4| v.abs().cmplt(Vec4::INFINITY);
    let all_finite = finite(xx) & finite(xy) & finite(yx) & finite(yy);
    // maxps(a, b) is glam's scalar `max` (`if a > b { a } else { b }`) in every lane.
    let scale = xx.abs().max(yx.abs()).max(xy.abs().max(yy.abs()));
    let (xx, xy, yx, yy) = (xx / scale, xy / scale, yx / scale, yy / scale);
    let a = xx * xx + yx * yx;
    let b = xx * xy + yx * yy;
    let c = xy * xy + yy * yy;
    let half_diff = Vec4::splat(0.5) * (a - c);
    let d = Vec4::from(per_lane!(|k| hypot(half_diff[k], b[k])));
    let lambda_major = Vec4::splat(0.5) * (a + c) + d;
    let sigma_major = lambda_major.sqrt();
    let det = (xx * yy - xy * yx).abs();
    let sigma_minor = Vec4::select(
        sigma_major.cmpgt(Vec4::ZERO),
        (det / sigma_major).min(sigma_major),
        Vec4::ZERO,
    );
    let no_cancel = half_diff.cmpge(Vec4::ZERO);
    let vx = Vec4::select(no_cancel, half_diff + d, b);
    let vy = Vec4::select(no_cancel, b, d - half_diff);
    let len = (vx * vx + vy * vy).sqrt();
    let unit = len.cmpgt(Vec4::ZERO) & finite(len);
    let major_x = Vec4::select(unit, vx / len, Vec4::ONE);
    let major_y = Vec4::select(unit, vy / len, Vec4::ZERO);
    let (sigma_major, sigma_minor) = (sigma_major * scale, sigma_minor * scale);
    let zero: BVec4A = scale.cmpeq(Vec4::ZERO);
    per_lane!(|k| {
        if !all_finite.test(k) {
            FootprintEllipse::NON_FINITE
        } else if zero.test(k) {
            FootprintEllipse {
                sigma_major: 0.0,
                sigma_minor: 0.0,
                major: Vec2::X,
                minor: Vec2::Y,
            }
        } else {
            let major = Vec2::new(major_x[k], major_y[k]);
            FootprintEllipse {
                sigma_major: sigma_major[k],
                sigma_minor: sigma_minor[k],
                major,
                minor: major.perp(),
            }
        }
    })
}

#[cfg(test)]
mod tests {
    use super::{footprint_ellipse, footprint_ellipses4, hypot, FootprintEllipse};
    use glam::Vec2;

    /// Finite f32 pairs of every magnitude, and of nearby magnitudes (where the sum of the
    /// squares rounds).
    fn pairs() -> impl Iterator<Item = (f32, f32)> {
        let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
        std::iter::from_fn(move || {
            s ^= s << 13;
            s ^= s >> 7;
            s ^= s << 17;
            let x = f32::from_bits(s as u32);
            let y = if s & (1 << 40) != 0 {
                f32::from_bits((s >> 32) as u32)
            } else {
                f32::from_bits((x.to_bits() & 0xff80_0000) | ((s >> 41) as u32 & 0x7f_ffff))
            };
            Some((x, y))
        })
        .filter(|(x, y)| x.is_finite() && y.is_finite())
        .take(1_000_000)
    }

    /// Against the f64 `hypot` rounded to f32: the same float, or (where the f64 sum of
    /// the squares rounds across a rounding boundary of the f32 result) its neighbour, and
    /// that rarely. Overflowing results are infinite in both.
    #[test]
    fn hypot_is_the_f64_hypot_rounded_or_its_neighbour() {
        let (mut total, mut neighbours) = (0, 0);
        for (x, y) in pairs() {
            let (ours, wide) = (hypot(x, y), (x as f64).hypot(y as f64) as f32);
            let apart = ours.to_bits().abs_diff(wide.to_bits());
            assert!(apart <= 1, "hypot({x:e}, {y:e}) = {ours:e}, not {wide:e}");
            total += 1;
            neighbours += apart;
        }
        assert!(
            neighbours * 10_000 < total,
            "{neighbours} of {total} one ulp off"
        );
        assert_eq!(hypot(3.0, -4.0), 5.0);
        assert_eq!(hypot(-1e30, 1e-30), 1e30);
        assert_eq!(hypot(3e38, 3e38), f32::INFINITY);
        assert_eq!(hypot(0.0, -0.0).to_bits(), 0.0f32.to_bits());
    }

    /// The bits glibc's `hypotf` gives (the claim that kept feline and EWA bit-identical
    /// when the library call was replaced).
    #[cfg(all(target_os = "linux", target_env = "gnu"))]
    #[test]
    fn hypot_is_glibcs_hypotf_bit_for_bit() {
        for (x, y) in pairs() {
            assert_eq!(
                hypot(x, y).to_bits(),
                x.hypot(y).to_bits(),
                "hypot({x:e}, {y:e})"
            );
        }
    }

    /// Every field's bits (so that -0 and +0, and NaNs, count as different).
    fn bits(e: &FootprintEllipse) -> [u32; 6] {
        [
            e.sigma_major.to_bits(),
            e.sigma_minor.to_bits(),
            e.major.x.to_bits(),
            e.major.y.to_bits(),
            e.minor.x.to_bits(),
            e.minor.y.to_bits(),
        ]
    }

    /// The four-lane ellipse is the one-lane ellipse, bit for bit, lane by lane: random
    /// Jacobians of every magnitude and sign, mixed in one call with the cases the one-lane
    /// path branches on (NaN or infinite entries, zero, rank one, isotropic, half_diff's sign,
    /// signed zeros, subnormals), in every lane position.
    #[test]
    fn four_lane_ellipses_are_the_one_lane_ellipse_bit_for_bit() {
        let special = [
            (Vec2::ZERO, Vec2::ZERO),
            (Vec2::new(-0.0, 0.0), Vec2::new(0.0, -0.0)),
            (Vec2::new(f32::NAN, 1.0), Vec2::ONE),
            (Vec2::new(1.0, f32::NAN), Vec2::ONE),
            (Vec2::ONE, Vec2::new(f32::NAN, 1.0)),
            (Vec2::ONE, Vec2::new(2.0, f32::INFINITY)),
            (Vec2::new(0.5, -f32::INFINITY), Vec2::ONE),
            (Vec2::ONE, Vec2::new(f32::INFINITY, 0.0)),
            (Vec2::new(f32::NEG_INFINITY, 0.0), Vec2::ZERO),
            (Vec2::new(3.0, 4.0), Vec2::new(-6.0, -8.0)),
            (Vec2::new(0.0, 2.0), Vec2::new(-2.0, 0.0)),
            (Vec2::new(2.0, 0.0), Vec2::new(0.0, 2.0)),
            (Vec2::new(1.0, 0.0), Vec2::new(1.0, 1.0)),
            (Vec2::new(0.0, 1.0), Vec2::new(0.0, 3.0)),
            (Vec2::new(1e-45, 0.0), Vec2::new(0.0, 3e-45)),
            (Vec2::new(3e38, -3e38), Vec2::new(3e38, 3e38)),
            (Vec2::new(1e-30, 1e30), Vec2::new(-1e30, 1e-30)),
            (Vec2::new(0.25, 0.0), Vec2::new(0.0, 64.0)),
            (Vec2::new(64.0, 0.0), Vec2::new(0.0, 0.25)),
        ];
        let mut random = pairs();
        let mut next = |scale: f32| {
            let (a, b) = random.next().expect("enough pairs");
            // Mostly footprints of plausible sizes, with every magnitude mixed in.
            let squash = |x: f32| {
                if x.abs() > 1e-3 && x.abs() < 1e3 {
                    x
                } else {
                    x.signum() * (x.abs().log2().abs() + 1.0)
                }
            };
            Vec2::new(squash(a), squash(b)) * scale
        };
        let mut jacobians: Vec<(Vec2, Vec2)> = Vec::new();
        for &(dx, dy) in &special {
            for k in 0..4 {
                // The special case in lane k, random ones around it.
                let mut four: Vec<(Vec2, Vec2)> = (0..4).map(|_| (next(1.0), next(1.0))).collect();
                four[k] = (dx, dy);
                jacobians.extend(four);
            }
        }
        for i in 0..40_000 {
            let scale = [1.0, 1e-3, 1e3, 1e-20, 1e20][i % 5];
            jacobians.push((next(scale), next(scale)));
        }
        for (i, (a, b)) in pairs().take(40_000).enumerate() {
            // Raw random bits: every magnitude, no squashing.
            jacobians.push(if i % 2 == 0 {
                (Vec2::new(a, b), Vec2::new(b, a))
            } else {
                (Vec2::new(a, -b), Vec2::new(a * 0.5, b))
            });
        }
        for four in jacobians.chunks_exact(4) {
            let dx = [four[0].0, four[1].0, four[2].0, four[3].0];
            let dy = [four[0].1, four[1].1, four[2].1, four[3].1];
            let lanes = footprint_ellipses4(dx, dy);
            for k in 0..4 {
                let one = footprint_ellipse(dx[k], dy[k]);
                assert_eq!(
                    bits(&lanes[k]),
                    bits(&one),
                    "lane {k}: dx {:?} dy {:?}: {:?} against {one:?}",
                    dx[k],
                    dy[k],
                    lanes[k]
                );
            }
        }
    }
}
