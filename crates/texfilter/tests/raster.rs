//! The rasterizer core against independent computations: watertightness, perspective-
//! correct interpolation (ray-plane intersection), clipping (ray-triangle casting), the
//! homework shape (point-in-triangle). Derivatives: `derivatives.rs`; determinism and bad
//! input: `robustness.rs`; what a frame keeps between renders: `kept_buffers.rs`.

use glam::{Mat4, Vec2, Vec3, Vec4};
use texfilter::mesh::Mesh;
use texfilter::pipeline::RenderSettings;

mod common;
use common::*;

#[test]
fn a_random_grid_mesh_covers_every_interior_pixel_exactly_once() {
    let (w, h) = (97u32, 83u32);
    let mut rng = Lcg(42);
    // 12 x 12 cells, plus a fan of 9 triangles around a shared vertex, off to the side.
    let (mut pts, mut tris) = jittered_grid(12, &mut rng);
    let centre = pts.len() as u32;
    pts.push(Vec2::new(0.9, 0.9));
    let ring: Vec<u32> = (0..9)
        .map(|k| {
            let a = k as f32 / 9.0 * std::f32::consts::TAU + 0.1;
            pts.push(Vec2::new(0.9, 0.9) + Vec2::new(a.cos(), a.sin()) * 0.07);
            pts.len() as u32 - 1
        })
        .collect();
    for k in 0..9 {
        tris.push([centre, ring[k], ring[(k + 1) % 9]]);
    }
    let rec = Recorder::new(w, h);
    let program = recording_program(rec.clone(), Mat4::IDENTITY);
    render(mesh_2d(&pts, tris), program, RenderSettings::new(w, h));
    // Independent check: pixel centres strictly inside the grid's square, in window space.
    let to_win = |p: Vec2| Vec2::new((p.x + 1.0) * 0.5 * w as f32, (1.0 - p.y) * 0.5 * h as f32);
    let (lo, hi) = (to_win(Vec2::new(-0.8, 0.8)), to_win(Vec2::new(0.8, -0.8)));
    let mut covered = 0;
    for y in 0..h {
        for x in 0..w {
            let c = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let inside =
                c.x > lo.x + 0.01 && c.x < hi.x - 0.01 && c.y > lo.y + 0.01 && c.y < hi.y - 0.01;
            let outside =
                c.x < lo.x - 0.01 || c.x > hi.x + 0.01 || c.y < lo.y - 0.01 || c.y > hi.y + 0.01;
            let fan_centre = to_win(Vec2::new(0.9, 0.9));
            let near_fan = (c - fan_centre).length() < 0.08 * 0.5 * w.max(h) as f32;
            if inside {
                assert_eq!(
                    rec.count(x, y),
                    1,
                    "pixel ({x}, {y}) covered {} times",
                    rec.count(x, y)
                );
                covered += 1;
            } else if outside && !near_fan {
                assert_eq!(rec.count(x, y), 0, "pixel ({x}, {y}) outside but covered");
            } else if near_fan {
                assert!(rec.count(x, y) <= 1, "fan pixel ({x}, {y}) covered twice");
            }
        }
    }
    assert!(covered > 5000);
    // The fan's interior (well inside the ring's inscribed circle) is covered exactly once.
    let fan_centre = to_win(Vec2::new(0.9, 0.9));
    for y in 0..h {
        for x in 0..w {
            let c = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let d = (c - fan_centre) / Vec2::new(w as f32, h as f32) * 2.0;
            if d.length() < 0.07 * (std::f32::consts::PI / 9.0).cos() - 0.01 {
                assert_eq!(rec.count(x, y), 1, "fan pixel ({x}, {y})");
            }
        }
    }
}

/// A grid of `n` x `n` cells over NDC [-0.8, 0.8]^2, interior vertices jittered (by up to
/// 1/8 cell each way, which keeps every cell convex), each cell cut along a random diagonal
/// into two triangles of random winding: both orientations must work.
fn jittered_grid(n: u32, rng: &mut Lcg) -> (Vec<Vec2>, Vec<[u32; 3]>) {
    let mut pts = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let mut p = Vec2::new(i as f32, j as f32) / n as f32 * 1.6 - 0.8;
            if i > 0 && i < n && j > 0 && j < n {
                p += (Vec2::new(rng.next(), rng.next()) - 0.5) * (1.6 / n as f32) * 0.25;
            }
            pts.push(p);
        }
    }
    let mut tris = Vec::new();
    for j in 0..n {
        for i in 0..n {
            let v = |a: u32, b: u32| b * (n + 1) + a;
            let (a, b, c, d) = (v(i, j), v(i + 1, j), v(i + 1, j + 1), v(i, j + 1));
            let (t1, t2) = if rng.next() < 0.5 {
                ([a, b, c], [a, c, d])
            } else {
                ([a, b, d], [b, c, d])
            };
            for t in [t1, t2] {
                tris.push(if rng.next() < 0.5 {
                    t
                } else {
                    [t[0], t[2], t[1]]
                });
            }
        }
    }
    (pts, tris)
}

/// Cells a quarter of a pixel across: most triangles hold no pixel centre, and at one
/// sample per pixel setup drops them (`SampleSpread::CENTRE`); the rest must still cover
/// every sample of the grid's inside exactly once. Jittered samples (4 per pixel) may lie
/// anywhere in a pixel, and no triangle may be dropped for lying between centres.
#[test]
fn a_grid_of_cells_smaller_than_a_pixel_covers_every_sample_inside_once() {
    let (w, h) = (61u32, 47u32);
    let mut rng = Lcg(7);
    let (pts, tris) = jittered_grid(200, &mut rng);
    let to_win = |p: Vec2| Vec2::new((p.x + 1.0) * 0.5 * w as f32, (1.0 - p.y) * 0.5 * h as f32);
    let (lo, hi) = (to_win(Vec2::new(-0.8, 0.8)), to_win(Vec2::new(0.8, -0.8)));
    assert!((hi.x - lo.x) / 200.0 < 0.25 && (hi.y - lo.y) / 200.0 < 0.25);
    let mesh = mesh_2d(&pts, tris);
    for spp in [1, 4] {
        let rec = Recorder::new(w, h);
        let program = recording_program(rec.clone(), Mat4::IDENTITY);
        let settings = RenderSettings {
            samples_per_pixel: spp,
            ..RenderSettings::new(w, h)
        };
        render(mesh.clone(), program, settings);
        let mut inside = 0;
        for y in 0..h {
            for x in 0..w {
                // The pixel's square, whose samples all lie in it, against the grid's.
                let (p0, p1) = (
                    Vec2::new(x as f32, y as f32),
                    Vec2::new(x as f32 + 1.0, y as f32 + 1.0),
                );
                let count = rec.count(x, y);
                if p0.cmpgt(lo + 0.01).all() && p1.cmplt(hi - 0.01).all() {
                    assert_eq!(count, spp, "pixel ({x}, {y}) at {spp} spp: {count} samples");
                    inside += 1;
                } else if p1.cmplt(lo - 0.01).any() || p0.cmpgt(hi + 0.01).any() {
                    assert_eq!(count, 0, "pixel ({x}, {y}) outside, {count} samples");
                }
            }
        }
        assert!(inside > 1500, "{inside} pixels inside");
    }
}

#[test]
fn interpolation_is_perspective_correct() {
    let (w, h) = (160u32, 120u32);
    // A plane y = 0 from z = -1 to z = -8 carrying (u, v) = (x, z) / 4 + offset.
    let corners = [
        Vec3::new(-3.0, 0.0, -1.0),
        Vec3::new(3.0, 0.0, -1.0),
        Vec3::new(3.0, 0.0, -8.0),
        Vec3::new(-3.0, 0.0, -8.0),
    ];
    let uv_of = |p: Vec3| Vec2::new(p.x / 4.0 + 0.5, p.z / 4.0 + 2.0);
    let mut mesh = Mesh::new();
    mesh.set_attribute(0, 3, corners.iter().flat_map(|p| p.to_array()).collect())
        .unwrap();
    mesh.set_attribute(
        1,
        2,
        corners.iter().flat_map(|&p| uv_of(p).to_array()).collect(),
    )
    .unwrap();
    mesh.set_indices(vec![[0, 1, 2], [0, 2, 3]]);
    let cam = camera(
        Vec3::new(0.0, 1.5, 0.5),
        Vec3::new(0.0, 0.0, -4.0),
        60.0,
        w,
        h,
    );
    let rec = Recorder::new(w, h);
    render(
        mesh,
        recording_program(rec.clone(), cam.transform),
        RenderSettings::new(w, h),
    );
    let mut checked = 0;
    for y in 0..h {
        for x in 0..w {
            if rec.count(x, y) == 0 {
                continue;
            }
            let dir = (cam.ray)(Vec2::new(x as f32 + 0.5, y as f32 + 0.5));
            let t = -cam.eye.y / dir.y;
            let hit = cam.eye + dir * t;
            let expect = uv_of(hit);
            let got = Vec2::new(rec.value(x, y, 0), rec.value(x, y, 1));
            assert!(
                (got - expect).abs().max_element() < 1e-4,
                "pixel ({x}, {y}): {got} vs {expect}"
            );
            checked += 1;
        }
    }
    assert!(checked > 4000, "{checked}");
}

/// Ray-triangle intersection (Moller-Trumbore); the hit's distance along the view axis.
fn ray_hits(orig: Vec3, dir: Vec3, tri: [Vec3; 3], forward: Vec3, near: f32) -> bool {
    let (e1, e2) = (tri[1] - tri[0], tri[2] - tri[0]);
    let p = dir.cross(e2);
    let det = e1.dot(p);
    if det.abs() < 1e-12 {
        return false;
    }
    let s = orig - tri[0];
    let u = s.dot(p) / det;
    let q = s.cross(e1);
    let v = dir.dot(q) / det;
    let t = e2.dot(q) / det;
    u >= 0.0 && v >= 0.0 && u + v <= 1.0 && (dir * t).dot(forward) > near
}

fn clipping_case(tri: [Vec3; 3]) {
    let (w, h) = (120u32, 90u32);
    let eye = Vec3::new(0.0, 0.0, 0.0);
    let target = Vec3::new(0.0, 0.0, -1.0);
    let cam = camera(eye, target, 70.0, w, h);
    let mut mesh = Mesh::new();
    mesh.set_attribute(0, 3, tri.iter().flat_map(|p| p.to_array()).collect())
        .unwrap();
    mesh.set_attribute(1, 2, vec![0.0; 6]).unwrap();
    mesh.set_indices(vec![[0, 1, 2]]);
    let rec = Recorder::new(w, h);
    render(
        mesh,
        recording_program(rec.clone(), cam.transform),
        RenderSettings::new(w, h),
    );
    let forward = (target - eye).normalize();
    let mut drawn = 0;
    let mut edge_pixels = 0;
    for y in 0..h {
        for x in 0..w {
            let c = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let expect = ray_hits(eye, (cam.ray)(c), tri, forward, 0.1);
            let got = rec.count(x, y) == 1;
            assert!(rec.count(x, y) <= 1);
            drawn += got as u32;
            if got != expect {
                // Allowed only on an edge: a nearby point (within the fixed-point snap) agrees.
                let d = 1.0 / 64.0;
                let near_edge =
                    [(-d, 0.0), (d, 0.0), (0.0, -d), (0.0, d)]
                        .iter()
                        .any(|&(dx, dy)| {
                            ray_hits(eye, (cam.ray)(c + Vec2::new(dx, dy)), tri, forward, 0.1)
                                == got
                        });
                assert!(
                    near_edge,
                    "pixel ({x}, {y}): drawn {got}, ray cast {expect}"
                );
                edge_pixels += 1;
            }
        }
    }
    assert!(drawn > 500, "{drawn}");
    assert!(edge_pixels < 20, "{edge_pixels}");
}

#[test]
fn a_triangle_with_one_vertex_behind_the_camera_is_clipped_not_dropped() {
    clipping_case([
        Vec3::new(-2.0, -1.0, -3.0),
        Vec3::new(2.0, -1.0, -3.0),
        Vec3::new(0.0, -0.5, 4.0),
    ]);
}

#[test]
fn a_triangle_with_two_vertices_behind_the_camera_is_clipped_not_inverted() {
    clipping_case([
        Vec3::new(-0.5, -0.8, -4.0),
        Vec3::new(3.0, -1.0, 2.0),
        Vec3::new(-3.0, 1.0, 5.0),
    ]);
}

#[test]
fn the_homework_shape_is_drawn_exactly() {
    use texfilter::api::{fs_constant, vs_identity, Rasterizer};
    let (w, h) = (640u32, 480u32);
    let v = [
        Vec4::new(-0.8, 0.0, 0.0, 1.0),
        Vec4::new(-0.4, -0.8, 0.0, 1.0),
        Vec4::new(0.8, 0.8, 0.0, 1.0),
        Vec4::new(-0.4, -0.4, 0.0, 1.0),
    ];
    let tris = [[0u32, 1, 3], [1, 2, 3]];
    let mut r = Rasterizer::new(w, h, 1).unwrap();
    let p = r.create_shader_program(vs_identity(), fs_constant());
    let obj = r.create_object();
    r.set_vertex_attribs(obj, 0, &v).unwrap();
    r.set_triangle_indices(obj, &tris).unwrap();
    r.clear(Vec4::ONE);
    r.use_shader_program(p).unwrap();
    let color = Vec4::new(0.0, 0.6, 1.0, 1.0);
    r.set_uniform(p, "color", color).unwrap();
    r.draw_object(obj).unwrap();
    let img = r.render();
    let win = |p: Vec4| Vec2::new((p.x + 1.0) * 0.5 * w as f32, (1.0 - p.y) * 0.5 * h as f32);
    // Signed distance-like margin of point c inside triangle (a, b, d): min over edges.
    let margin = |c: Vec2, t: [u32; 3]| {
        let p = t.map(|i| win(v[i as usize]));
        let area = (p[1] - p[0]).perp_dot(p[2] - p[0]);
        (0..3)
            .map(|i| {
                let (a, b) = (p[i], p[(i + 1) % 3]);
                (b - a).perp_dot(c - a) * area.signum() / (b - a).length()
            })
            .fold(f32::INFINITY, f32::min)
    };
    let mut inside_count = 0;
    for y in 0..h {
        for x in 0..w {
            let c = Vec2::new(x as f32 + 0.5, y as f32 + 0.5);
            let m = tris
                .iter()
                .map(|&t| margin(c, t))
                .fold(f32::NEG_INFINITY, f32::max);
            let px = img.pixel(x, y);
            if m > 1e-3 {
                assert_eq!(px, color, "({x}, {y}) inside but not coloured");
                inside_count += 1;
            } else if m < -1e-3 {
                // Strictly outside both triangles (the shared edge is inside via the other).
                let on_shared = tris.iter().any(|&t| margin(c, t) > -1e-3);
                if !on_shared {
                    assert_eq!(px, Vec4::ONE, "({x}, {y}) outside but coloured");
                }
            }
        }
    }
    assert!(inside_count > 10000, "{inside_count}");
}

#[test]
fn the_rgba8_target_holds_the_float_image_encoded() {
    // `render_rgba8_into` encodes each tile as it finishes; its bytes must be exactly the
    // float render's `to_rgba8`, and its texel total the float render's per-pixel counts
    // summed, for both encodings, one sample and supersampled with a margin, and a frame
    // reused at another size.
    use texfilter::color::ColorSpace;
    use texfilter::framebuffer::{PixelFilter, Rgba8Frame};
    use texfilter::sampler::Filter;
    use texfilter::scene::{builtin, RenderOptions};
    let mut out = Rgba8Frame::default();
    for (scene, encoding) in [
        ("grazing-plane", ColorSpace::Linear),
        ("tunnel", ColorSpace::Srgb),
        ("homework", ColorSpace::Srgb),
    ] {
        let scene = builtin(scene, encoding).unwrap();
        for filter in [Filter::Trilinear, Filter::Nearest, Filter::Anisotropic(4)] {
            for (size, spp, pixel_filter) in [
                ((131, 77), 1, PixelFilter::Box),
                ((40, 30), 4, PixelFilter::Gaussian),
            ] {
                let opts = RenderOptions {
                    samples_per_pixel: spp,
                    pixel_filter,
                    ..RenderOptions::new(size.0, size.1, filter.sampler())
                };
                let frame = scene.frame(&opts).unwrap();
                let float = frame.render();
                frame.render_rgba8_into(&mut out, encoding, &|_, _| {});
                let at = (&scene.name, filter, spp);
                assert_eq!((out.width, out.height), size, "{at:?}");
                assert!(
                    out.to_image() == float.to_rgba8(encoding),
                    "{at:?}: the bytes differ"
                );
                let texels: u64 = float.texels.iter().map(|&t| t as u64).sum();
                assert_eq!(out.texels, texels, "{at:?}");
                assert!(texels > 0);
            }
        }
    }
}
