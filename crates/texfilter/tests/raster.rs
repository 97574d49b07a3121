//! The rasterizer core against independent computations: watertightness, perspective-
//! correct interpolation (ray-plane intersection), clipping (ray-triangle casting), the
//! homework shape (point-in-triangle), derivatives, determinism.

use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3, Vec4};
use texfilter::mesh::Mesh;
use texfilter::pipeline::{Derivatives, DrawState, FnProgram, Fragment, Frame, RenderSettings};
use texfilter::scene::{look_at, perspective};

/// Per-pixel recorders written from the fragment stage (which runs on worker threads).
struct Recorder {
    width: u32,
    count: Vec<AtomicU32>,
    values: Vec<[AtomicU32; 6]>,
}

impl Recorder {
    fn new(width: u32, height: u32) -> Arc<Self> {
        let n = (width * height) as usize;
        Arc::new(Recorder {
            width,
            count: (0..n).map(|_| AtomicU32::new(0)).collect(),
            values: (0..n)
                .map(|_| std::array::from_fn(|_| AtomicU32::new(0)))
                .collect(),
        })
    }

    fn index(&self, f: &Fragment<'_>) -> usize {
        (f.position.y as u32 * self.width + f.position.x as u32) as usize
    }

    fn record(&self, f: &Fragment<'_>, values: [f32; 6]) {
        let i = self.index(f);
        self.count[i].fetch_add(1, Ordering::Relaxed);
        for (slot, v) in self.values[i].iter().zip(values) {
            slot.store(v.to_bits(), Ordering::Relaxed);
        }
    }

    fn count(&self, x: u32, y: u32) -> u32 {
        self.count[(y * self.width + x) as usize].load(Ordering::Relaxed)
    }

    fn value(&self, x: u32, y: u32, k: usize) -> f32 {
        f32::from_bits(self.values[(y * self.width + x) as usize][k].load(Ordering::Relaxed))
    }
}

/// A program passing attribute 1 (2 floats) through as varyings, recording per pixel the
/// fragment count, the varyings and their x/y derivatives.
fn recording_program(
    rec: Arc<Recorder>,
    transform: Mat4,
) -> FnProgram<
    impl Fn(&texfilter::pipeline::VertexInput<'_>, &mut [f32]) -> Vec4 + Send + Sync,
    impl Fn(&mut Fragment<'_>) -> Vec4 + Send + Sync,
> {
    FnProgram::new(
        2,
        move |v, out| {
            let a = v.attribute(1);
            out[0] = a.x;
            out[1] = a.y;
            transform * v.attribute(0)
        },
        move |f| {
            rec.record(
                f,
                [
                    f.varying(0),
                    f.varying(1),
                    f.ddx(0),
                    f.ddx(1),
                    f.ddy(0),
                    f.ddy(1),
                ],
            );
            Vec4::ONE
        },
    )
}

fn render(
    mesh: Mesh,
    program: impl texfilter::pipeline::Program + 'static,
    settings: RenderSettings,
) -> texfilter::framebuffer::RenderedImage {
    let mut frame = Frame::new(settings).unwrap();
    frame
        .draw(Arc::new(mesh), Arc::new(program), DrawState::default())
        .unwrap();
    frame.render()
}

/// Small deterministic generator for test geometry.
struct Lcg(u64);
impl Lcg {
    fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

fn mesh_2d(positions: &[Vec2], indices: Vec<[u32; 3]>) -> Mesh {
    let mut m = Mesh::new();
    m.set_attribute(0, 2, positions.iter().flat_map(|p| p.to_array()).collect())
        .unwrap();
    m.set_attribute(1, 2, vec![0.0; positions.len() * 2])
        .unwrap();
    m.set_indices(indices);
    m
}

#[test]
fn a_random_grid_mesh_covers_every_interior_pixel_exactly_once() {
    let (w, h) = (97u32, 83u32);
    let n = 12; // 12 x 12 cells
    let mut rng = Lcg(42);
    // Grid in NDC over [-0.8, 0.8]^2; interior vertices jittered, boundary straight.
    let mut pts = Vec::new();
    for j in 0..=n {
        for i in 0..=n {
            let mut p = Vec2::new(i as f32, j as f32) / n as f32 * 1.6 - 0.8;
            if i > 0 && i < n && j > 0 && j < n {
                // Up to 1/8 cell each way keeps every cell convex, so both diagonals are valid.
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
            // Random diagonal and random winding: both orientations must work.
            let (t1, t2) = if rng.next() < 0.5 {
                ([a, b, c], [a, c, d])
            } else {
                ([a, b, d], [b, c, d])
            };
            tris.push(if rng.next() < 0.5 {
                t1
            } else {
                [t1[0], t1[2], t1[1]]
            });
            tris.push(if rng.next() < 0.5 {
                t2
            } else {
                [t2[0], t2[2], t2[1]]
            });
        }
    }
    // Plus a fan of 9 triangles around a shared vertex, off to the side of the grid.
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

/// A camera, its matrix, and a function giving the world ray through a window point.
struct TestCamera {
    eye: Vec3,
    transform: Mat4,
    ray: Box<dyn Fn(Vec2) -> Vec3>,
}

fn camera(eye: Vec3, target: Vec3, fov: f32, w: u32, h: u32) -> TestCamera {
    let aspect = w as f32 / h as f32;
    let transform = perspective(fov, aspect, 0.1, 100.0) * look_at(eye, target, Vec3::Y);
    // Independent ray construction from the camera basis.
    let f = (target - eye).normalize();
    let r = f.cross(Vec3::Y).normalize();
    let u = r.cross(f);
    let t = (fov.to_radians() / 2.0).tan();
    let ray = Box::new(move |p: Vec2| {
        let ndc = Vec2::new(p.x / w as f32 * 2.0 - 1.0, 1.0 - p.y / h as f32 * 2.0);
        (f + r * ndc.x * t * aspect + u * ndc.y * t).normalize()
    });
    TestCamera {
        eye,
        transform,
        ray,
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

/// glOrtho(-s, s, -s, s, near, far).
fn orthographic(s: f32, near: f32, far: f32) -> Mat4 {
    Mat4::from_cols(
        Vec4::new(1.0 / s, 0.0, 0.0, 0.0),
        Vec4::new(0.0, 1.0 / s, 0.0, 0.0),
        Vec4::new(0.0, 0.0, -2.0 / (far - near), 0.0),
        Vec4::new(0.0, 0.0, -(far + near) / (far - near), 1.0),
    )
}

fn plane_derivatives(derivatives: Derivatives, transform: Mat4, w: u32, h: u32) -> Arc<Recorder> {
    let corners = [
        Vec3::new(-1.0, 0.0, -1.0),
        Vec3::new(1.0, 0.0, -1.0),
        Vec3::new(1.0, 0.0, -3.0),
        Vec3::new(-1.0, 0.0, -3.0),
    ];
    let mut mesh = Mesh::new();
    mesh.set_attribute(0, 3, corners.iter().flat_map(|p| p.to_array()).collect())
        .unwrap();
    mesh.set_attribute(
        1,
        2,
        corners
            .iter()
            .flat_map(|p| [p.x * 0.5 + 0.5, -p.z])
            .collect(),
    )
    .unwrap();
    mesh.set_indices(vec![[0, 1, 2], [0, 2, 3]]);
    let rec = Recorder::new(w, h);
    let mut settings = RenderSettings::new(w, h);
    settings.derivatives = derivatives;
    render(mesh, recording_program(rec.clone(), transform), settings);
    rec
}

#[test]
fn quad_and_analytic_derivatives_agree_exactly_when_affine() {
    let (w, h) = (64u32, 64u32);
    // Orthographic view from above, rotated: an affine mapping.
    let ortho = orthographic(1.5, 0.1, 10.0)
        * look_at(
            Vec3::new(0.0, 5.0, -2.0),
            Vec3::new(0.0, 0.0, -2.0),
            Vec3::new(0.3, 0.0, -1.0),
        );
    let q = plane_derivatives(Derivatives::Quad, ortho, w, h);
    let a = plane_derivatives(Derivatives::Analytic, ortho, w, h);
    let mut n = 0;
    for y in 0..h {
        for x in 0..w {
            if q.count(x, y) == 1 {
                for k in 2..6 {
                    let (qv, av) = (q.value(x, y, k), a.value(x, y, k));
                    // Equal in exact arithmetic; f32 rounding of the values (~0.5) allows ~1e-7 each.
                    assert!((qv - av).abs() <= 1e-6, "({x},{y}) d{k}: {qv} vs {av}");
                }
                n += 1;
            }
        }
    }
    assert!(n > 1000);
}

fn perspective_derivative_error(w: u32) -> f32 {
    let cam = camera(
        Vec3::new(0.0, 1.0, 0.0),
        Vec3::new(0.0, 0.0, -2.0),
        60.0,
        w,
        w,
    );
    let q = plane_derivatives(Derivatives::Quad, cam.transform, w, w);
    let a = plane_derivatives(Derivatives::Analytic, cam.transform, w, w);
    let mut worst = 0.0f32;
    for y in 0..w {
        for x in 0..w {
            if q.count(x, y) == 1 && a.count(x, y) == 1 {
                // Relative error of the v derivative along y (the strongly varying one).
                let (qv, av) = (q.value(x, y, 5), a.value(x, y, 5));
                worst = worst.max(((qv - av) / av).abs());
            }
        }
    }
    worst
}

#[test]
fn quad_derivatives_agree_with_analytic_ones_to_first_order_in_perspective() {
    // A forward difference over one pixel differs from the derivative by O(pixel size):
    // doubling the resolution halves the relative error.
    let coarse = perspective_derivative_error(64);
    let fine = perspective_derivative_error(128);
    assert!(coarse < 0.2, "coarse {coarse}");
    assert!(coarse > 1e-4, "perspective must differ: {coarse}");
    let ratio = coarse / fine;
    assert!(
        (1.6..2.5).contains(&ratio),
        "error ratio {ratio} (coarse {coarse}, fine {fine})"
    );
}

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
