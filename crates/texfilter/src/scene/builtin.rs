//! The built-in scenes, defined exactly as docs/design.md says so other renderers can
//! reproduce them.

use std::f32::consts::TAU;
use std::sync::Arc;

use glam::Vec3;

use super::camera::Camera;
use super::render::{Projection, Scene};
use crate::color::ColorSpace;
use crate::mesh::Mesh;
use crate::sampler::AddressMode;
use crate::texture::Texture;
use crate::{Error, Result};

/// Names of the built-in scenes.
pub const BUILTIN_SCENES: [&str; 4] = ["grazing-plane", "rotated-plane", "tunnel", "homework"];

/// The clear colour of docs/design.md: RGB (64, 128, 192), alpha 255.
const SKY: [u8; 4] = [64, 128, 192, 255];

/// The built-in scene `name`, with the default `checker` texture in `color_space`.
pub fn builtin(name: &str, color_space: ColorSpace) -> Result<Scene> {
    let texture = Arc::new(Texture::checker_default_in(color_space));
    let scene = match name {
        "grazing-plane" => checker_scene(name, grazing_plane_mesh(), grazing_camera(), texture),
        "rotated-plane" => checker_scene(
            name,
            grazing_plane_mesh(),
            grazing_camera().rolled(45.0),
            texture,
        ),
        "tunnel" => {
            let camera = Camera {
                eye: Vec3::new(0.0, 0.0, 0.0),
                target: Vec3::new(0.0, 0.0, -10.0),
                ..grazing_camera()
            };
            checker_scene(name, tunnel_mesh(64, 100.0), camera, texture)
        }
        "homework" => Scene {
            name: name.into(),
            mesh: Arc::new(homework_mesh()),
            projection: Projection::Clip,
            clear_color: [255, 255, 255, 255],
            texture,
            address_modes: (AddressMode::Repeat, AddressMode::Repeat),
            default_size: (640, 480),
        },
        other => {
            return Err(Error::invalid(format!(
            "unknown scene '{other}' (built-in scenes: {}; or a .toml, .obj, .gltf or .glb file)",
            BUILTIN_SCENES.join(", ")
        )))
        }
    };
    Ok(scene)
}

/// A 256x256 scene under the sky colour with repeat addressing.
fn checker_scene(name: &str, mesh: Mesh, camera: Camera, texture: Arc<Texture>) -> Scene {
    Scene {
        name: name.into(),
        mesh: Arc::new(mesh),
        projection: Projection::Camera(camera),
        clear_color: SKY,
        texture,
        address_modes: (AddressMode::Repeat, AddressMode::Repeat),
        default_size: (256, 256),
    }
}

/// The grazing plane's camera: eye (0,1,0), target (0,0.5,-10), fov 60, near 0.1, far 1000.
pub fn grazing_camera() -> Camera {
    Camera {
        eye: Vec3::new(0.0, 1.0, 0.0),
        target: Vec3::new(0.0, 0.5, -10.0),
        up: Vec3::Y,
        fov_y_degrees: 60.0,
        near: 0.1,
        far: 1000.0,
    }
}

/// Plane y = 0, x and z in [-50, 50], (u, v) = (x/2, z/2): two triangles.
pub fn grazing_plane_mesh() -> Mesh {
    let corners = [(-50.0, -50.0), (50.0, -50.0), (50.0, 50.0), (-50.0, 50.0)];
    let mut mesh = Mesh::new();
    let positions = corners.iter().flat_map(|&(x, z)| [x, 0.0, z]).collect();
    let uvs = corners
        .iter()
        .flat_map(|&(x, z)| [x / 2.0, z / 2.0])
        .collect();
    mesh.set_attribute(0, 3, positions).expect("3 components");
    mesh.set_attribute(1, 2, uvs).expect("2 components");
    mesh.set_indices(vec![[0, 1, 2], [0, 2, 3]]);
    mesh
}

/// The lecture's homework shape (clip coordinates), textured with (u, v) = the vertex's
/// (x, y) mapped to [0, 1], v down.
pub fn homework_mesh() -> Mesh {
    let v = [
        [-0.8, 0.0, 0.0, 1.0],
        [-0.4, -0.8, 0.0, 1.0],
        [0.8, 0.8, 0.0, 1.0],
        [-0.4, -0.4, 0.0, 1.0],
    ];
    let mut mesh = Mesh::new();
    mesh.set_attribute(0, 4, v.iter().flatten().copied().collect())
        .expect("4 components");
    let uv = v
        .iter()
        .flat_map(|p| [(p[0] + 1.0) / 2.0, (1.0 - p[1]) / 2.0])
        .collect();
    mesh.set_attribute(1, 2, uv).expect("2 components");
    mesh.set_indices(vec![[0, 1, 3], [1, 2, 3]]);
    mesh
}

/// The inside of a cylinder of radius 1 along -z from z = 0 to z = -length, `sides`
/// facets. u goes 4 times round the circumference, v along the axis at the same texel
/// scale (square checks).
pub fn tunnel_mesh(sides: u32, length: f32) -> Mesh {
    let repeats_around = 4.0;
    let period = TAU / repeats_around; // world units per texture repeat
    let mut positions = Vec::new();
    let mut uvs = Vec::new();
    for i in 0..=sides {
        let t = i as f32 / sides as f32;
        let (s, c) = (t * TAU).sin_cos();
        for z in [0.0, -length] {
            positions.extend_from_slice(&[c, s, z]);
            uvs.extend_from_slice(&[t * repeats_around, -z / period]);
        }
    }
    let mut indices = Vec::new();
    for i in 0..sides {
        let (a, b) = (2 * i, 2 * i + 2);
        indices.push([a, a + 1, b + 1]);
        indices.push([a, b + 1, b]);
    }
    let mut mesh = Mesh::new();
    mesh.set_attribute(0, 3, positions).expect("3 components");
    mesh.set_attribute(1, 2, uvs).expect("2 components");
    mesh.set_indices(indices);
    mesh
}
