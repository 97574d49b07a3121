//! Lookups per second of each filter's sampling kernel (`texfilter::sampler::sample`).
//!
//! Every filter sees the same fixed set of footprints over the default 512x512 checker, so
//! the numbers compare kernels, not workloads. The set is a deterministic mix of what a
//! frame of the grazing plane asks for: magnified footprints (fractions of a texel),
//! isotropic ones from 1 to 32 texels, and anisotropic ones of ratio 2, 4, 8 and 16 at
//! assorted angles (the probes and the ellipse follow any direction, so axis-aligned cases
//! alone would flatter nothing but would hide the general path's cost).
//!
//! Run: `cargo bench -p texfilter --bench sampling` (about half a minute); criterion
//! reports time per batch and "thrpt" in elements (lookups) per second.

use std::hint::black_box;
use std::time::Duration;

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use glam::{Vec2, Vec4};
use texfilter::sampler::{sample, Filter, Footprint};
use texfilter::texture::Texture;

/// Side of the default checker, in texels (docs/design.md).
const SIDE: f32 = 512.0;

/// A small deterministic generator (64-bit LCG, Knuth's constants): the same footprints on
/// every machine and every run, with no dependency.
struct Lcg(u64);

impl Lcg {
    /// Uniform in [0, 1).
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

/// A footprint at `uv` whose derivative vectors are `major` and `minor` texels long, the
/// major one at `angle` radians, the two perpendicular.
fn footprint(uv: Vec2, major: f32, minor: f32, angle: f32) -> Footprint {
    let dir = Vec2::from_angle(angle);
    Footprint {
        uv,
        duv_dx: dir * major / SIDE,
        duv_dy: dir.perp() * minor / SIDE,
    }
}

/// The fixed mix: 32 magnified, 64 isotropic, 4 x 64 anisotropic (ratios 2, 4, 8, 16)
/// = 352 footprints, at pseudo-random positions (uv over several repeats) and angles.
fn footprints() -> Vec<Footprint> {
    let mut rng = Lcg(0x7e5f_11e7);
    let uv = |rng: &mut Lcg| Vec2::new(rng.next() * 4.0 - 2.0, rng.next() * 4.0 - 2.0);
    let mut out = Vec::new();
    for _ in 0..32 {
        let size = 0.1 + 0.8 * rng.next(); // under one texel per pixel: magnified
        let p = uv(&mut rng);
        out.push(footprint(p, size, size, rng.next() * std::f32::consts::TAU));
    }
    for _ in 0..64 {
        let size = 2f32.powf(rng.next() * 5.0); // 1 to 32 texels
        let p = uv(&mut rng);
        out.push(footprint(p, size, size, rng.next() * std::f32::consts::TAU));
    }
    for ratio in [2.0, 4.0, 8.0, 16.0] {
        for _ in 0..64 {
            let minor = 0.5 + 3.5 * rng.next();
            let p = uv(&mut rng);
            out.push(footprint(
                p,
                minor * ratio,
                minor,
                rng.next() * std::f32::consts::TAU,
            ));
        }
    }
    out
}

fn bench_filters(c: &mut Criterion) {
    let texture = Texture::checker_default();
    let set = footprints();
    let mut group = c.benchmark_group("sample");
    group.throughput(Throughput::Elements(set.len() as u64));
    for filter in Filter::ALL {
        let sampler = filter.sampler();
        group.bench_function(filter.to_string(), |b| {
            b.iter(|| {
                let mut acc = Vec4::ZERO;
                for fp in &set {
                    acc += sample(&texture, &sampler, black_box(fp)).color;
                }
                black_box(acc)
            })
        });
    }
    group.finish();
}

criterion_group! {
    name = benches;
    // Modest times so `cargo bench -p texfilter` finishes in about half a minute.
    config = Criterion::default()
        .warm_up_time(Duration::from_millis(500))
        .measurement_time(Duration::from_secs(2))
        .sample_size(30);
    targets = bench_filters
}
criterion_main!(benches);
