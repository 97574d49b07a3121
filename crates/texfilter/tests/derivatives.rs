//! Quad and analytic derivatives against each other: equal where the mapping is affine,
//! equal to first order under perspective.

use std::sync::Arc;

use glam::{Mat4, Vec3, Vec4};
use texfilter::mesh::Mesh;
use texfilter::pipeline::{Derivatives, RenderSettings};
use texfilter::scene::look_at;

mod common;
use common::*;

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
