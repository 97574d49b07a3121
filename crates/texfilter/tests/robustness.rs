//! Determinism (any thread count gives the same bits), bad and wild geometry (errors or
//! skipped triangles, never a panic), and the resolve against a recomputed filter sum.

use std::sync::Arc;

use glam::{Mat4, Vec2, Vec4};
use texfilter::mesh::Mesh;
use texfilter::pipeline::{DrawState, FnProgram, Frame, RenderSettings};

mod common;
use common::*;

#[test]
fn a_frame_is_bit_identical_on_one_and_on_two_threads() {
    use texfilter::framebuffer::PixelFilter;
    use texfilter::sampler::Filter;
    use texfilter::scene::{builtin, RenderOptions};
    let scene = builtin("grazing-plane", texfilter::color::ColorSpace::Srgb).unwrap();
    let opts = RenderOptions {
        samples_per_pixel: 8,
        pixel_filter: PixelFilter::Gaussian,
        seed: 3,
        ..RenderOptions::new(96, 80, Filter::Anisotropic(16).sampler())
    };
    let frame = scene.frame(&opts).unwrap();
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| frame.render())
    };
    let (one, two, three) = (run(1), run(2), run(3));
    assert!(one == two && two == three);
    assert!(
        one.pixels.iter().any(|p| p.x > 0.1 && p.x < 0.9),
        "a real picture"
    );
}

#[test]
fn bad_geometry_is_an_error_or_skipped_never_a_panic() {
    let mut m = Mesh::new();
    assert!(m.set_attribute(0, 5, vec![0.0; 5]).is_err());
    assert!(m.set_attribute(0, 2, vec![0.0; 5]).is_err());
    m.set_attribute(1, 2, vec![0.0; 6]).unwrap();
    m.set_indices(vec![[0, 1, 2]]);
    assert!(m.validate().unwrap_err().to_string().contains("position"));
    m.set_attribute(0, 2, vec![0.0; 8]).unwrap();
    assert!(m
        .validate()
        .unwrap_err()
        .to_string()
        .contains("attribute 1"));
    assert!(Frame::new(RenderSettings::new(0, 10)).is_err());
    assert!(Frame::new(RenderSettings::new(16385, 10)).is_err());
    // NaN and infinite positions: the triangle is skipped, the other drawn.
    let pts = [
        Vec2::new(f32::NAN, 0.0),
        Vec2::new(1.0, 0.0),
        Vec2::new(0.0, 1.0),
        Vec2::new(f32::INFINITY, 0.0),
        Vec2::new(-1.0, -1.0),
        Vec2::new(1.0, -1.0),
        Vec2::new(-1.0, 1.0),
    ];
    let mesh = mesh_2d(&pts, vec![[0, 1, 2], [3, 1, 2], [4, 5, 6]]);
    let rec = Recorder::new(32, 32);
    render(
        mesh,
        recording_program(rec.clone(), Mat4::IDENTITY),
        RenderSettings::new(32, 32),
    );
    assert_eq!(rec.count(2, 30), 1);
    assert_eq!(rec.count(30, 2), 0);
}

#[test]
fn wild_clip_coordinates_never_panic_or_overflow() {
    // Tests build with overflow checks: any fixed-point overflow in setup or edge
    // functions would panic here. Coordinates span tiny and huge magnitudes, w of both
    // signs and near zero, on the largest framebuffer width allowed.
    let mut rng = Lcg(7);
    let mut wild = || {
        let mag = [1e-8f32, 1e-3, 0.5, 1.0, 3.0, 1e3, 1e8, 1e30][(rng.next() * 8.0) as usize % 8];
        (rng.next() * 2.0 - 1.0) * mag
    };
    let n = 3000;
    let positions: Vec<f32> = (0..n * 4).map(|_| wild()).collect();
    let mut mesh = Mesh::new();
    mesh.set_attribute(0, 4, positions).unwrap();
    mesh.set_attribute(1, 2, vec![0.5; n * 2]).unwrap();
    mesh.set_indices(
        (0..n as u32 / 3)
            .map(|t| [3 * t, 3 * t + 1, 3 * t + 2])
            .collect(),
    );
    for (w, h) in [(64, 48), (16384, 8), (8, 16384)] {
        let rec = Recorder::new(w, h);
        render(
            mesh.clone(),
            recording_program(rec, Mat4::IDENTITY),
            RenderSettings::new(w, h),
        );
    }
}

#[test]
fn supersampled_pixels_are_the_filter_weighted_mean_of_their_neighbourhood() {
    // Every sample's colour is a known function of its position; each pixel must be the
    // pixel filter's weighted mean of the samples within its support, recomputed here
    // from the public sample pattern (interior pixels and the image border take different
    // code paths in the resolve).
    use texfilter::framebuffer::PixelFilter;
    use texfilter::raster::{SamplePattern, ONE};
    let color_at = |p: Vec2| Vec4::new(p.x / 40.0, p.y / 30.0, (p.x * p.y).sin(), 1.0);
    let (w, h) = (40u32, 30u32);
    for filter in [PixelFilter::Box, PixelFilter::Tent, PixelFilter::Gaussian] {
        for spp in [1u32, 4, 6] {
            let mut mesh = Mesh::new();
            mesh.set_attribute(0, 2, vec![-1.0, -1.0, 3.0, -1.0, -1.0, 3.0])
                .unwrap();
            mesh.set_indices(vec![[0, 1, 2]]);
            let program = FnProgram::new(0, |v, _| v.attribute(0), move |f| color_at(f.position));
            let settings = RenderSettings {
                samples_per_pixel: spp,
                pixel_filter: filter,
                seed: 11,
                ..RenderSettings::new(w, h)
            };
            let mut frame = Frame::new(settings).unwrap();
            frame
                .draw(Arc::new(mesh), Arc::new(program), DrawState::default())
                .unwrap();
            let image = frame.render();
            let pattern = SamplePattern::new(spp, 11);
            let m = filter.margin();
            for y in 0..h as i32 {
                for x in 0..w as i32 {
                    let (mut sum, mut wsum) = (Vec4::ZERO, 0.0f32);
                    for ny in (y - m).max(0)..=(y + m).min(h as i32 - 1) {
                        for nx in (x - m).max(0)..=(x + m).min(w as i32 - 1) {
                            for s in 0..spp {
                                let (ox, oy) = pattern.offset(nx, ny, s);
                                let p = Vec2::new(
                                    nx as f32 + ox as f32 / ONE as f32,
                                    ny as f32 + oy as f32 / ONE as f32,
                                );
                                let weight = if filter == PixelFilter::Box {
                                    ((nx, ny) == (x, y)) as u32 as f32
                                } else {
                                    filter.weight_1d(p.x - (x as f32 + 0.5))
                                        * filter.weight_1d(p.y - (y as f32 + 0.5))
                                };
                                sum += color_at(p) * weight;
                                wsum += weight;
                            }
                        }
                    }
                    let expected = sum / wsum;
                    let got = image.pixel(x as u32, y as u32);
                    assert!(
                        (got - expected).abs().max_element() < 1e-5,
                        "{filter:?} {spp} spp pixel ({x}, {y}): {got} vs {expected}"
                    );
                }
            }
        }
    }
}
