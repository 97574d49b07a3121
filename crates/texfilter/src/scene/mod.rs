//! Scenes: geometry with texture coordinates, a camera, a texture, a clear colour; the
//! built-in scenes of docs/design.md; and rendering a scene with a chosen filter and view.

mod builtin;
mod camera;
mod file;
mod gltf_file;
mod mesh_file;
mod obj;
mod render;
mod stages;

pub use camera::{look_at, perspective, Camera};
pub(crate) use render::TexturedProgram;
pub use render::{Projection, RenderOptions, Scene, View};

use crate::color::ColorSpace;
use crate::Result;

pub use builtin::{builtin, BUILTIN_SCENES};
pub use file::{load_scene_file, load_scene_file_in};
pub use gltf_file::{load_gltf, load_gltf_in, GltfScene};
pub use mesh_file::{
    framing_camera, geometry_limit, FileSystem, Files, MemoryFiles, GEOMETRY_FLOOR,
};
pub use obj::{load_obj, load_obj_in};

/// The scene `spec` names: a built-in scene, or a scene (.toml) or mesh (.obj, .gltf,
/// .glb) file. Textures are decoded in `color_space` (a scene file's own `color_space`
/// wins). Mesh files get a camera that frames their bounds ([`framing_camera`]).
///
/// A glTF file without a base colour texture is an error here even when the caller means
/// to replace the texture afterwards (as `--texture` does): give such a mesh its texture
/// in a scene file instead (`docs/scene-files.md`).
pub fn open(spec: &str, color_space: ColorSpace) -> Result<Scene> {
    if BUILTIN_SCENES.contains(&spec) {
        return builtin(spec, color_space);
    }
    let path = std::path::Path::new(spec);
    let ext = path
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("toml") => load_scene_file(path, color_space),
        Some("obj") => load_obj(path, color_space),
        Some("gltf" | "glb") => load_gltf(path, color_space).map(|g| g.scene),
        _ => builtin(spec, color_space),
    }
}
