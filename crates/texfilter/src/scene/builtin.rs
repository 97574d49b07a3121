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

/// The grazing plane cut into N x N quads (`tessellated-plane:N`, N from 1 to
/// [`MAX_TESSELLATION`]; plain `tessellated-plane` is [`DEFAULT_TESSELLATION`]): the same
/// picture as `grazing-plane` from 2 N^2 triangles, to time the rasterizer with many
/// triangles. (Not in [`BUILTIN_SCENES`], the list the tests and reports render each of:
/// its default is two million triangles.)
pub const TESSELLATED: &str = "tessellated-plane";
/// Quads per side of plain `tessellated-plane` (2 million triangles).
pub const DEFAULT_TESSELLATION: u32 = 1000;
/// Most quads per side (8 million triangles).
pub const MAX_TESSELLATION: u32 = 2000;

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
            if let Some(n) = tessellation(other)? {
                let mesh = tessellated_plane_mesh(n);
                return Ok(checker_scene(other, mesh, grazing_camera(), texture));
            }
            return Err(Error::invalid(format!(
            "unknown scene '{other}' (built-in scenes: {}, {TESSELLATED}[:N]; or a .toml, .obj, .gltf or .glb file)",
            BUILTIN_SCENES.join(", ")
        )));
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

/// N of a `tessellated-plane[:N]` name, `None` for other names; an error for a bad N.
fn tessellation(name: &str) -> Result<Option<u32>> {
    let Some(rest) = name.strip_prefix(TESSELLATED) else {
        return Ok(None);
    };
    if rest.is_empty() {
        return Ok(Some(DEFAULT_TESSELLATION));
    }
    let Some(n) = rest.strip_prefix(':') else {
        return Ok(None);
    };
    match n.parse::<u32>() {
        Ok(n) if (1..=MAX_TESSELLATION).contains(&n) => Ok(Some(n)),
        _ => Err(Error::invalid(format!(
            "scene '{name}': N must be a whole number from 1 to {MAX_TESSELLATION}"
        ))),
    }
}

/// [`grazing_plane_mesh`] cut into `n` x `n` quads of two triangles each, wound as its two
/// are; (u, v) = (x/2, z/2) as there. Vertex (i, j) lies at x = -50 + 100 i / n,
/// z = -50 + 100 j / n (the edges exactly at +-50).
pub fn tessellated_plane_mesh(n: u32) -> Mesh {
    let side = n + 1;
    let coordinate = |i: u32| {
        if i == n {
            50.0
        } else {
            -50.0 + 100.0 * (i as f32 / n as f32)
        }
    };
    let mut positions = Vec::with_capacity(3 * (side * side) as usize);
    let mut uvs = Vec::with_capacity(2 * (side * side) as usize);
    for j in 0..side {
        for i in 0..side {
            let (x, z) = (coordinate(i), coordinate(j));
            positions.extend_from_slice(&[x, 0.0, z]);
            uvs.extend_from_slice(&[x / 2.0, z / 2.0]);
        }
    }
    let mut indices = Vec::with_capacity(2 * (n * n) as usize);
    for j in 0..n {
        for i in 0..n {
            // Corners as the plane's: (x0, z0), (x1, z0), (x1, z1), (x0, z1).
            let a = j * side + i;
            let (b, c, d) = (a + 1, a + side + 1, a + side);
            indices.push([a, b, c]);
            indices.push([a, c, d]);
        }
    }
    let mut mesh = Mesh::new();
    mesh.set_attribute(0, 3, positions).expect("3 components");
    mesh.set_attribute(1, 2, uvs).expect("2 components");
    mesh.set_indices(indices);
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

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::Filter;
    use crate::scene::RenderOptions;

    #[test]
    fn one_quad_tessellation_is_the_grazing_plane() {
        // The same triangles, corner by corner (positions and uvs; vertex numbering differs).
        let corners = |m: &Mesh| -> Vec<[[f32; 5]; 3]> {
            let (p, t) = (m.attribute(0).unwrap(), m.attribute(1).unwrap());
            let corner = |i: u32| {
                let (p, t) = (p.get(i as usize), t.get(i as usize));
                [p.x, p.y, p.z, t.x, t.y]
            };
            m.indices().iter().map(|tri| tri.map(corner)).collect()
        };
        assert_eq!(
            corners(&tessellated_plane_mesh(1)),
            corners(&grazing_plane_mesh())
        );
    }

    #[test]
    fn tessellation_counts_and_names() {
        let m = tessellated_plane_mesh(7);
        assert_eq!(m.indices().len(), 2 * 49);
        assert_eq!(
            tessellation(TESSELLATED).unwrap(),
            Some(DEFAULT_TESSELLATION)
        );
        assert_eq!(tessellation("tessellated-plane:12").unwrap(), Some(12));
        assert_eq!(tessellation("grazing-plane").unwrap(), None);
        for bad in [
            "tessellated-plane:0",
            "tessellated-plane:x",
            "tessellated-plane:2001",
        ] {
            assert!(builtin(bad, ColorSpace::Srgb).is_err(), "{bad} accepted");
        }
        assert!(builtin("tessellated-planes", ColorSpace::Srgb).is_err());
    }

    #[test]
    fn tessellated_plane_draws_the_grazing_plane() {
        // The same surface from 2 x 24^2 triangles: the same pixels covered, colours within
        // the interpolation's rounding (the edge functions differ, not the geometry).
        let opts = RenderOptions::new(96, 64, Filter::Trilinear.sampler());
        let whole = builtin("grazing-plane", ColorSpace::Linear)
            .unwrap()
            .render(&opts)
            .unwrap();
        let cut = builtin("tessellated-plane:24", ColorSpace::Linear)
            .unwrap()
            .render(&opts)
            .unwrap();
        assert_eq!(whole.coverage, cut.coverage);
        assert!(whole.coverage.iter().filter(|&&c| c > 0).count() > 96 * 20);
        let worst = whole
            .pixels
            .iter()
            .zip(&cut.pixels)
            .map(|(a, b)| (*a - *b).abs().max_element())
            .fold(0.0f32, f32::max);
        assert!(worst < 1e-3, "largest difference {worst}");
    }
}
