//! What the OBJ and glTF loaders share: where they read files ([`Files`]), collecting
//! triangles from several meshes into one [`Mesh`] within a budget set by the input,
//! checking them, and the camera that frames a mesh that comes without one.

use std::collections::HashMap;
use std::path::{Component, Path, PathBuf};
use std::sync::Arc;

use glam::Vec3;

use super::camera::Camera;
use super::render::{Projection, Scene};
use crate::color::ColorSpace;
use crate::mesh::Mesh;
use crate::sampler::AddressMode;
use crate::texture::{DownsampleFilter, Texture, TextureLimits};
use crate::{Error, Result};

/// Clear colour of mesh files: the built-in scenes' sky, RGB (64, 128, 192).
pub(crate) const MESH_FILE_CLEAR: [u8; 4] = [64, 128, 192, 255];

/// Image size of mesh files when none is given.
pub(crate) const MESH_FILE_SIZE: (u32, u32) = (256, 256);

/// Where the loaders read the files a scene names: the file system ([`FileSystem`]) or
/// files held in memory ([`MemoryFiles`]: tests, fuzzing, embedding).
pub trait Files {
    /// The bytes of the file at `path`.
    fn read(&self, path: &Path) -> std::io::Result<Vec<u8>>;
}

/// The file system.
#[derive(Clone, Copy, Debug, Default)]
pub struct FileSystem;

impl Files for FileSystem {
    fn read(&self, path: &Path) -> std::io::Result<Vec<u8>> {
        std::fs::read(path)
    }
}

/// Files held in memory, by path. Paths compare without their `.` components
/// (`./a.png` is `a.png`); a path that is not there reads as [`std::io::ErrorKind::NotFound`].
#[derive(Clone, Debug, Default)]
pub struct MemoryFiles {
    files: HashMap<PathBuf, Vec<u8>>,
}

impl MemoryFiles {
    /// No files.
    pub fn new() -> Self {
        Self::default()
    }

    /// Adds (or replaces) the file at `path`.
    pub fn insert(&mut self, path: impl AsRef<Path>, bytes: impl Into<Vec<u8>>) {
        self.files.insert(normalize(path.as_ref()), bytes.into());
    }
}

impl Files for MemoryFiles {
    fn read(&self, path: &Path) -> std::io::Result<Vec<u8>> {
        self.files.get(&normalize(path)).cloned().ok_or_else(|| {
            std::io::Error::new(std::io::ErrorKind::NotFound, "no such file in memory")
        })
    }
}

/// `path` without `.` components.
fn normalize(path: &Path) -> PathBuf {
    path.components()
        .filter(|c| !matches!(c, Component::CurDir))
        .collect()
}

/// The image file at `path`, decoded with the default [`TextureLimits`] and the texel
/// budget of [`crate::texture::texel_limit`].
pub(crate) fn load_texture(
    files: &dyn Files,
    path: &Path,
    color_space: ColorSpace,
) -> Result<Texture> {
    let bytes = files
        .read(path)
        .map_err(|e| Error::file(path, format!("cannot open texture: {e}")))?;
    Texture::decode(
        &bytes,
        path,
        color_space,
        DownsampleFilter::Box,
        TextureLimits::default(),
    )
}

/// The fewest vertices, and triangles, a mesh file may always produce whatever its size
/// (2^20 of each: 32 MiB of geometry).
pub const GEOMETRY_FLOOR: usize = 1 << 20;

/// The most vertices, and the most triangles, a loader builds from `input_bytes` bytes of
/// files (mesh file, buffers): `max(GEOMETRY_FLOOR, input_bytes)`.
///
/// No mesh file needs more: an OBJ vertex or triangle takes at least two bytes of text, a
/// glTF vertex at least 14 bytes of buffer and a triangle at least one index byte. Only
/// glTF instancing (many nodes drawing one mesh) could go past it, and it is what a small
/// file would use to ask for gigabytes: 2^20 vertices and triangles are 32 MiB.
pub fn geometry_limit(input_bytes: usize) -> usize {
    GEOMETRY_FLOOR.max(input_bytes)
}

/// Triangles gathered from a file: positions (xyz), uvs in our convention (v down) and
/// indices into them, at most `limit` vertices and `limit` triangles
/// ([`geometry_limit`]).
pub(crate) struct Geometry {
    positions: Vec<f32>,
    uvs: Vec<f32>,
    indices: Vec<[u32; 3]>,
    limit: usize,
}

impl Geometry {
    /// No triangles yet, for a file (and its buffers) of `input_bytes` bytes.
    pub(crate) fn for_input(input_bytes: usize) -> Self {
        Geometry {
            positions: Vec::new(),
            uvs: Vec::new(),
            indices: Vec::new(),
            limit: geometry_limit(input_bytes),
        }
    }

    /// Errors when `vertices` and `triangles` more would pass the limit.
    pub(crate) fn check_room(
        &self,
        file: &Path,
        what: &str,
        vertices: usize,
        triangles: usize,
    ) -> Result<()> {
        let v = self.vertex_count().saturating_add(vertices);
        let t = self.indices.len().saturating_add(triangles);
        if v > self.limit || t > self.limit {
            return Err(Error::file(
                file,
                format!(
                    "{what}: {v} vertices and {t} triangles in all, above the limit of {} \
                     for this file's size (max(2^20, its bytes))",
                    self.limit
                ),
            ));
        }
        Ok(())
    }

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
        self.check_room(file, what, positions.len(), triangles.len())?;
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
