//! What the OBJ and glTF loaders share: collecting triangles from several meshes into one
//! [`Mesh`], checking them, and the camera that frames a mesh that comes without one.

use std::path::Path;
use std::sync::Arc;

use glam::Vec3;

use super::camera::Camera;
use super::render::{Projection, Scene};
use crate::mesh::Mesh;
use crate::sampler::AddressMode;
use crate::texture::Texture;
use crate::{Error, Result};

/// Clear colour of mesh files: the built-in scenes' sky, RGB (64, 128, 192).
pub(crate) const MESH_FILE_CLEAR: [u8; 4] = [64, 128, 192, 255];

/// Image size of mesh files when none is given.
pub(crate) const MESH_FILE_SIZE: (u32, u32) = (256, 256);

/// Triangles gathered from a file: positions (xyz), uvs in our convention (v down) and
/// indices into them.
#[derive(Default)]
pub(crate) struct Geometry {
    positions: Vec<f32>,
    uvs: Vec<f32>,
    indices: Vec<[u32; 3]>,
}

impl Geometry {
    /// Vertices gathered so far (the offset the next part's indices get).
    pub(crate) fn vertex_count(&self) -> usize {
        self.positions.len() / 3
    }

    /// Appends one part: `positions` and `uvs` per vertex, `triangles` indexing them
    /// (relative to this part). `what` names the part in error messages.
    pub(crate) fn append(
        &mut self,
        file: &Path,
        what: &str,
        positions: &[[f32; 3]],
        uvs: &[[f32; 2]],
        triangles: &[[u32; 3]],
    ) -> Result<()> {
        if positions.len() != uvs.len() {
            return Err(Error::file(
                file,
                format!(
                    "{what}: {} positions but {} texture coordinates",
                    positions.len(),
                    uvs.len()
                ),
            ));
        }
        let finite = positions.iter().flatten().chain(uvs.iter().flatten());
        if let Some(bad) = finite.copied().find(|v| !v.is_finite()) {
            return Err(Error::file(
                file,
                format!("{what}: non-finite coordinate {bad}"),
            ));
        }
        let n = positions.len() as u32;
        if let Some(t) = triangles.iter().find(|t| t.iter().any(|&i| i >= n)) {
            return Err(Error::file(
                file,
                format!("{what}: triangle {t:?} indexes past its {n} vertices"),
            ));
        }
        let base = u32::try_from(self.vertex_count())
            .map_err(|_| Error::file(file, "more than 2^32 vertices"))?;
        self.positions.extend(positions.iter().flatten());
        self.uvs.extend(uvs.iter().flatten());
        self.indices
            .extend(triangles.iter().map(|t| t.map(|i| i + base)));
        Ok(())
    }

    /// The scene of this geometry: named after the file, the sky clear colour, a camera
    /// that frames the bounds ([`framing_camera`]).
    pub(crate) fn into_scene(
        self,
        file: &Path,
        texture: Arc<Texture>,
        address_modes: (AddressMode, AddressMode),
    ) -> Result<Scene> {
        if self.indices.is_empty() {
            return Err(Error::file(file, "contains no triangles"));
        }
        let (min, max) = self.bounds();
        let camera = framing_camera(min, max).ok_or_else(|| {
            Error::file(file, "all vertices are at one point: nothing to look at")
        })?;
        let mut mesh = Mesh::new();
        mesh.set_attribute(0, 3, self.positions)
            .and_then(|()| mesh.set_attribute(1, 2, self.uvs))
            .map_err(|e| Error::file(file, e))?;
        mesh.set_indices(self.indices);
        mesh.validate().map_err(|e| Error::file(file, e))?;
        let name = file
            .file_stem()
            .map(|s| s.to_string_lossy().into_owned())
            .unwrap_or_else(|| file.display().to_string());
        Ok(Scene {
            name,
            mesh: Arc::new(mesh),
            projection: Projection::Camera(camera),
            clear_color: MESH_FILE_CLEAR,
            texture,
            address_modes,
            default_size: MESH_FILE_SIZE,
        })
    }

    /// Axis-aligned bounds of the vertices that triangles use.
    fn bounds(&self) -> (Vec3, Vec3) {
        let mut min = Vec3::splat(f32::INFINITY);
        let mut max = Vec3::splat(f32::NEG_INFINITY);
        for &i in self.indices.iter().flatten() {
            let p = Vec3::from_slice(&self.positions[i as usize * 3..][..3]);
            min = min.min(p);
            max = max.max(p);
        }
        (min, max)
    }
}

/// A camera for a mesh that comes without one: it looks at the centre of the bounds from
/// the +z side, 20 degrees above the horizontal, far enough that the bounding sphere fits
/// the 60 degree vertical field of view; near and far enclose the sphere with room to
/// spare. `None` when the bounds are a single point (no distance to frame).
pub fn framing_camera(min: Vec3, max: Vec3) -> Option<Camera> {
    let centre = (min + max) * 0.5;
    let radius = (max - min).length() * 0.5;
    if !(radius > 0.0 && radius.is_finite()) {
        return None;
    }
    let fov_y_degrees = 60.0f32;
    let distance = radius / (fov_y_degrees.to_radians() * 0.5).sin();
    let elevation = 20.0f32.to_radians();
    let direction = Vec3::new(0.0, elevation.sin(), elevation.cos());
    Some(Camera {
        eye: centre + direction * distance,
        target: centre,
        up: Vec3::Y,
        fov_y_degrees,
        near: (distance - radius) * 0.5,
        far: (distance + radius) * 2.0,
    })
}
