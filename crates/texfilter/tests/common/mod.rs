//! Helpers shared by the rasterizer's integration tests: a program that records what
//! the fragment stage saw per pixel, a render call, test geometry.
#![allow(dead_code)] // each test file uses some of them

use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3, Vec4};
use texfilter::mesh::Mesh;
use texfilter::pipeline::{DrawState, FnProgram, Fragment, Frame, RenderSettings};
use texfilter::scene::{look_at, perspective};

/// Per-pixel recorders written from the fragment stage (which runs on worker threads).
pub struct Recorder {
    width: u32,
    count: Vec<AtomicU32>,
    values: Vec<[AtomicU32; 6]>,
}

impl Recorder {
    pub fn new(width: u32, height: u32) -> Arc<Self> {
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

    pub fn record(&self, f: &Fragment<'_>, values: [f32; 6]) {
        let i = self.index(f);
        self.count[i].fetch_add(1, Ordering::Relaxed);
        for (slot, v) in self.values[i].iter().zip(values) {
            slot.store(v.to_bits(), Ordering::Relaxed);
        }
    }

    pub fn count(&self, x: u32, y: u32) -> u32 {
        self.count[(y * self.width + x) as usize].load(Ordering::Relaxed)
    }

    pub fn value(&self, x: u32, y: u32, k: usize) -> f32 {
        f32::from_bits(self.values[(y * self.width + x) as usize][k].load(Ordering::Relaxed))
    }
}

/// A program passing attribute 1 (2 floats) through as varyings, recording per pixel the
/// fragment count, the varyings and their x/y derivatives.
pub fn recording_program(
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

pub fn render(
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
pub struct Lcg(pub u64);
impl Lcg {
    pub fn next(&mut self) -> f32 {
        self.0 = self
            .0
            .wrapping_mul(6364136223846793005)
            .wrapping_add(1442695040888963407);
        (self.0 >> 40) as f32 / (1u64 << 24) as f32
    }
}

pub fn mesh_2d(positions: &[Vec2], indices: Vec<[u32; 3]>) -> Mesh {
    let mut m = Mesh::new();
    m.set_attribute(0, 2, positions.iter().flat_map(|p| p.to_array()).collect())
        .unwrap();
    m.set_attribute(1, 2, vec![0.0; positions.len() * 2])
        .unwrap();
    m.set_indices(indices);
    m
}

/// A camera, its matrix, and a function giving the world ray through a window point.
pub struct TestCamera {
    pub eye: Vec3,
    pub transform: Mat4,
    pub ray: Box<dyn Fn(Vec2) -> Vec3>,
}

pub fn camera(eye: Vec3, target: Vec3, fov: f32, w: u32, h: u32) -> TestCamera {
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
