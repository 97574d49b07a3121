//! The fixed-point snap, the sample pattern and the sample spread against independent
//! computations, the four-lane depth test against the scalar one, and the raster loop's
//! row spans and quad coverage against their definitions.

use super::quads::lanes_inside;
use super::spans::{interior_run, quad_span};
use super::*;

fn hash4(a: u64, b: u64, c: u64, d: u64) -> u64 {
    splitmix(splitmix(splitmix(splitmix(a) ^ b) ^ c) ^ d)
}

#[test]
fn offsets_from_quad_keys_equal_the_whole_hash() {
    // The pattern as defined: one hash of (seed, quad, sample), then the stratum.
    let reference = |p: &SamplePattern, seed: u64, x: i32, y: i32, s: u32| -> (i64, i64) {
        if p.samples() == 1 {
            return (ONE / 2, ONE / 2);
        }
        let h = hash4(seed, (x >> 1) as u64, (y >> 1) as u64, s as u64);
        let jx = (h >> 40) as f64 / (1u64 << 24) as f64;
        let jy = ((h >> 16) & 0xFF_FFFF) as f64 / (1u64 << 24) as f64;
        let (nx, ny) = (p.nx as f64, p.ny as f64);
        let ox = (((s % p.nx) as f64 + jx) / nx * ONE as f64) as i64;
        let oy = (((s / p.nx) as f64 + jy) / ny * ONE as f64) as i64;
        (ox.min(ONE - 1), oy.min(ONE - 1))
    };
    for (samples, seed) in [(1, 0), (4, 1), (512, 7), (6, 0xDEAD_BEEF)] {
        let p = SamplePattern::new(samples, seed);
        for (x, y) in [(0, 0), (3, 5), (-7, 12), (1023, 4000), (-2, -3)] {
            for s in [0, 1, samples / 2, samples - 1] {
                assert_eq!(
                    p.offset(x, y, s),
                    reference(&p, seed, x, y, s),
                    "{samples} spp at ({x}, {y}), sample {s}"
                );
            }
        }
    }
}

#[test]
fn fixed_point_rounds_as_f64_round() {
    // Halves, values just beside them, both signs, and the range's ends.
    let step = 1.0 / ONE as f32;
    let mut values = vec![0.0f32, -0.0, MAX_WINDOW_COORD, -MAX_WINDOW_COORD];
    for base in [0.0f32, 1.0, 7.0, 1000.0, 65535.0, 131071.0] {
        for k in -3..=3 {
            let v = base + (k as f32 + 0.5) * step;
            values.extend([
                v,
                -v,
                f32::from_bits(v.to_bits() + 1),
                f32::from_bits(v.to_bits() - 1),
            ]);
        }
    }
    let mut seed = 1u32;
    for _ in 0..100_000 {
        seed = seed.wrapping_mul(1664525).wrapping_add(1013904223);
        values.push((seed as f32 / u32::MAX as f32 - 0.5) * 2.0 * MAX_WINDOW_COORD);
    }
    for v in values {
        let expected = (v as f64 * ONE as f64).round() as i64;
        assert_eq!(to_fixed(v), expected, "{v}");
    }
}

#[test]
fn four_lane_depth_test_agrees_with_the_scalar_one() {
    let values = [0.0, 0.25, 0.5, 1.0, f32::NAN, -0.0, f32::INFINITY];
    for func in [DepthFunc::Less, DepthFunc::LessEqual, DepthFunc::Always] {
        for (i, &z) in values.iter().enumerate() {
            let zs = glam::Vec4::new(z, values[(i + 1) % 7], values[(i + 3) % 7], 0.5);
            let stored = glam::Vec4::new(values[(i + 2) % 7], z, values[(i + 3) % 7], 0.25);
            let expected = (0..4).fold(0u8, |m, l| {
                m | (func.passes(zs.to_array()[l], stored.to_array()[l]) as u8) << l
            });
            assert_eq!(func.passes4(zs, stored), expected, "{func:?} {zs} {stored}");
        }
    }
}

/// `SampleSpread::pixels` against walking the pixels one by one: pixel p is in range
/// iff one of its possible sample positions `p * ONE + first..=p * ONE + last` lies in
/// `min..=max`. Negative extents, extents ending exactly on a centre, and extents
/// between two centres included.
#[test]
fn spread_pixels_are_those_whose_sample_can_lie_in_the_extent() {
    let mut s = 0x2545_F491_4F6C_DD1Du64;
    let mut next = |range: i64| {
        s = splitmix(s);
        (s % range as u64) as i64
    };
    let h = ONE / 2;
    let mut cases: Vec<(i64, i64)> = (0..20_000)
        .map(|_| {
            let min = next(12 * ONE) - 6 * ONE;
            (min, min + next(3 * ONE))
        })
        .collect();
    // On a centre, one unit either side of one, and between two.
    cases.extend([
        (h, h),
        (h + 1, ONE + h - 1),
        (-ONE + h, -ONE + h),
        (h - 1, h - 1),
    ]);
    cases.extend([
        (ONE + h + 1, 2 * ONE + h - 1),
        (-3 * ONE, -3 * ONE),
        (0, ONE - 1),
    ]);
    for spread in [SampleSpread::CENTRE, SampleSpread::ANYWHERE] {
        let mut empty = 0;
        for &(min, max) in &cases {
            let hits: Vec<i64> = (-8..=8)
                .filter(|p| p * ONE + spread.first <= max && p * ONE + spread.last >= min)
                .collect();
            let (lo, hi) = spread.pixels(min, max);
            match (hits.first(), hits.last()) {
                (Some(&a), Some(&b)) => {
                    assert_eq!((lo, hi), (a, b + 1), "{spread:?} {min} {max}")
                }
                _ => {
                    assert!(lo >= hi, "{spread:?} {min} {max}: {lo}..{hi} but no pixel");
                    empty += 1;
                }
            }
        }
        // Samples anywhere: every extent meets a pixel. Centres: many lie between two.
        if spread == SampleSpread::ANYWHERE {
            assert_eq!(empty, 0);
        } else {
            assert!(empty > 1000, "{empty} extents between centres");
        }
    }
}

/// The spread setup assumes for a pattern holds every offset the passes use.
#[test]
fn every_sample_offset_lies_within_its_patterns_spread() {
    for samples in [1, 2, 4, 5, 16, 512] {
        let pattern = SamplePattern::new(samples, 7);
        let spread = SampleSpread::of(&pattern);
        for (x, y) in [(0, 0), (2, 0), (6, 10), (-4, 8), (1000, 2)] {
            for s in 0..samples {
                let (ox, oy) = pattern.offset(x, y, s);
                for o in [ox, oy] {
                    assert!(
                        (spread.first..=spread.last).contains(&o),
                        "{samples} spp: {o}"
                    );
                }
            }
        }
    }
}

#[test]
fn pattern_is_stratified() {
    let p = SamplePattern::new(16, 7);
    let mut seen = [false; 16];
    for s in 0..16 {
        let (ox, oy) = p.offset(10, 20, s);
        let cell = (ox * 4 / ONE + 4 * (oy * 4 / ONE)) as usize;
        assert!(!seen[cell], "two samples in stratum {cell}");
        seen[cell] = true;
    }
    // Same quad, same offsets; next quad, different.
    assert_eq!(p.offset(10, 20, 3), p.offset(11, 21, 3));
    assert_ne!(p.offset(10, 20, 3), p.offset(12, 20, 3));
}

#[test]
fn strata_for_non_square_counts() {
    let p = SamplePattern::new(512, 0);
    assert_eq!((p.nx, p.ny), (16, 32));
    let p = SamplePattern::new(7, 0);
    assert_eq!((p.nx, p.ny), (1, 7));
}

/// A small deterministic generator (the crate has no random-number dependency).
struct Lcg(u64);
impl Lcg {
    fn next(&mut self, range: i64) -> i64 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        ((self.0 >> 33) as i64).rem_euclid(2 * range + 1) - range
    }
}

/// Each lane's edge-value offsets from lane 0 for edge coefficients `a` and `b` (lane l
/// is pixel (l & 1, l >> 1) of the quad), as the raster loop defines them.
fn lane_offsets(a: &[i64; 3], b: &[i64; 3]) -> [[i64; 3]; 4] {
    [
        [0; 3],
        a.map(|a| a * ONE),
        b.map(|b| b * ONE),
        std::array::from_fn(|i| (a[i] + b[i]) * ONE),
    ]
}

#[test]
fn quad_span_keeps_every_quad_not_wholly_outside() {
    // Against the definition, quad by quad: a quad outside the span must be outside one
    // edge at its largest lane value, for every sample offset in [0, ONE).
    let mut rng = Lcg(7);
    let mut trimmed = 0;
    for case in 0..20_000 {
        let scale = [ONE, 40 * ONE, 1 << 28][case % 3];
        let a: [i64; 3] = std::array::from_fn(|_| rng.next(scale));
        let b: [i64; 3] = std::array::from_fn(|_| rng.next(scale));
        let row_w: [i64; 3] = std::array::from_fn(|_| rng.next(scale * 64 * ONE));
        let highest: [i64; 3] = std::array::from_fn(|i| a[i].max(0) * ONE + b[i].max(0) * ONE);
        let jitter_max: [i64; 3] = std::array::from_fn(|i| (a[i].max(0) + b[i].max(0)) * (ONE - 1));
        let step = a.map(|a| 2 * ONE * a);
        let quads = 1 + rng.next(40).abs();
        let (first, end) = quad_span(&row_w, &step, &jitter_max, &highest, quads);
        assert!(0 <= first && first <= end && end <= quads.max(first));
        for k in 0..quads {
            let could_be_inside =
                (0..3).all(|i| row_w[i] + k * step[i] + jitter_max[i] + highest[i] >= 0);
            if could_be_inside {
                assert!((first..end).contains(&k), "case {case}: quad {k} dropped");
            } else if !(first..end).contains(&k) {
                trimmed += 1;
            }
        }
    }
    // The span must also do its job: most wholly-outside quads of long rows are skipped.
    assert!(trimmed > 100_000, "only {trimmed} quads trimmed");
}

#[test]
fn interior_run_is_exactly_the_wholly_inside_quads() {
    // Against the definition, quad by quad, for one offset shared by every quad: a quad is
    // in the run iff it lies within the bounds and all four lanes are inside every edge,
    // each lane tested as the raster loop tests it (`SetupTriangle::inside`).
    let mut rng = Lcg(11);
    let (mut inside, mut outside) = (0, 0);
    for case in 0..20_000 {
        let scale = [ONE, 40 * ONE, 1 << 28][case % 3];
        let a: [i64; 3] = std::array::from_fn(|_| rng.next(scale));
        let b: [i64; 3] = std::array::from_fn(|_| rng.next(scale));
        let bias: [i64; 3] = std::array::from_fn(|_| rng.next(2).abs().min(1));
        let row_w: [i64; 3] = std::array::from_fn(|_| rng.next(scale * 64 * ONE));
        let lane_offsets = lane_offsets(&a, &b);
        let lowest: [i64; 3] =
            std::array::from_fn(|i| lane_offsets.iter().map(|o| o[i]).min().unwrap_or(0) - bias[i]);
        let step = a.map(|a| 2 * ONE * a);
        let quads = 1 + rng.next(40).abs();
        let bounds = (rng.next(2).abs().min(1), quads - rng.next(2).abs().min(1));
        let (first, end) = interior_run(&row_w, &step, &lowest, bounds);
        assert!(first <= end, "case {case}: run {first}..{end}");
        for k in 0..quads {
            let lanes_inside = lane_offsets
                .iter()
                .all(|o| (0..3).all(|i| row_w[i] + k * step[i] + o[i] - bias[i] >= 0));
            let expected = lanes_inside && bounds.0 <= k && k < bounds.1;
            assert_eq!(
                (first..end).contains(&k),
                expected,
                "case {case}: quad {k}, run {first}..{end}, bounds {bounds:?}"
            );
            if expected {
                inside += 1;
            } else {
                outside += 1;
            }
        }
    }
    // Both kinds occur often enough to mean something.
    assert!(
        inside > 10_000 && outside > 10_000,
        "{inside} inside, {outside} outside"
    );
}

#[test]
fn quad_coverage_is_each_lane_tested_by_the_top_left_rule() {
    // Against `SetupTriangle::inside`, lane by lane, for edge values around zero (where the
    // bias decides) and up to the largest a frame can have.
    let mut rng = Lcg(13);
    let mut seen = [0u32; 16];
    for case in 0..50_000 {
        let scale = [4, ONE, 40 * ONE, 1 << 30][case % 4];
        let a: [i64; 3] = std::array::from_fn(|_| rng.next(scale));
        let b: [i64; 3] = std::array::from_fn(|_| rng.next(scale));
        let bias: [i64; 3] = std::array::from_fn(|_| rng.next(2).abs().min(1));
        let w00: [i64; 3] = std::array::from_fn(|_| rng.next(scale * ONE));
        let tri = SetupTriangle {
            a,
            b,
            c: [0; 3],
            bias,
            bbox: [0; 4],
            z: [0.0; 3],
            q: [1.0; 3],
            draw: 0,
            dbdx: [0.0; 3],
            dbdy: [0.0; 3],
            inv_area: 1.0,
        };
        let lane_offsets = lane_offsets(&a, &b);
        let biased: [[i64; 4]; 3] = std::array::from_fn(|i| lane_offsets.map(|o| o[i] - bias[i]));
        let mut expected = 0u8;
        for (l, o) in lane_offsets.iter().enumerate() {
            let w: [i64; 3] = std::array::from_fn(|i| w00[i] + o[i]);
            expected |= (tri.inside(&w) as u8) << l;
        }
        let mask = lanes_inside(&w00, &biased);
        assert_eq!(
            mask, expected,
            "case {case}: w00 {w00:?}, a {a:?}, b {b:?}, bias {bias:?}"
        );
        seen[mask as usize] += 1;
    }
    // Every mask occurs, each of them often enough to mean something.
    assert!(seen.iter().all(|&n| n > 20), "{seen:?}");
}

#[test]
fn may_cover_is_true_wherever_a_sample_is_inside() {
    // Random triangles over a 64x64 frame and random pixel rectangles: wherever a sample of
    // the rectangle (every pixel's centre and corners, and jittered positions) is inside the
    // triangle by the raster loop's own test, `may_cover` must say so.
    let mut rng = Lcg(17);
    let viewport = Viewport {
        width: 64,
        height: 64,
        samples: SampleSpread::ANYWHERE,
    };
    let (mut rejected, mut kept) = (0, 0);
    for case in 0..3000 {
        let coord = |rng: &mut Lcg| rng.next(48) as f32 + 32.0 + rng.next(100) as f32 / 101.0;
        let corners = [0; 3].map(|_| WindowVertex {
            x: coord(&mut rng),
            y: coord(&mut rng),
            z: 0.5,
            q: 1.0,
        });
        let Some(tri) = SetupTriangle::new(
            corners,
            [&[]; 3],
            CullMode::None,
            viewport,
            0,
            &mut Vec::new(),
        ) else {
            continue;
        };
        for _ in 0..8 {
            let (x0, y0) = (rng.next(32) + 32, rng.next(32) + 32);
            let (x1, y1) = (x0 + 1 + rng.next(16).abs(), y0 + 1 + rng.next(16).abs());
            let mut offsets = vec![(0, 0), (ONE / 2, ONE / 2), (ONE - 1, ONE - 1), (0, ONE - 1)];
            offsets
                .extend((0..4).map(|_| (rng.next(ONE / 2) + ONE / 2, rng.next(ONE / 2) + ONE / 2)));
            let covered = (x0..x1).any(|x| {
                (y0..y1).any(|y| {
                    offsets.iter().any(|&(ox, oy)| {
                        let w = tri.edges_at(x * ONE + ox.min(ONE - 1), y * ONE + oy.min(ONE - 1));
                        tri.inside(&w)
                    })
                })
            });
            let may = tri.may_cover(x0 as i32, y0 as i32, x1 as i32, y1 as i32);
            assert!(
                may || !covered,
                "case {case}: ({x0}, {y0})..({x1}, {y1}) dropped"
            );
            if may {
                kept += 1;
            } else {
                rejected += 1;
            }
        }
    }
    // It must also do its job: rectangles beside a triangle are left out.
    assert!(
        rejected > 3000 && kept > 3000,
        "{rejected} rejected, {kept} kept"
    );
}
