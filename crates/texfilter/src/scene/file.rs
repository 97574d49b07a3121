//! Scene files (TOML): a mesh (a built-in scene or an OBJ/glTF file) with its texture,
//! colour space, camera, size, clear colour and address modes. Every field is documented
//! in `docs/scene-files.md`; unknown fields are errors so a misspelt one cannot be
//! silently ignored.
//!
//! Paths in the file are relative to the file's folder. The file's `texture` is loaded
//! before the mesh and replaces the mesh's own, so a glTF without a base colour texture or
//! an OBJ whose MTL is missing still works from a scene file.

use std::path::Path;
use std::sync::Arc;

use glam::Vec3;
use serde::Deserialize;

use super::builtin::{builtin, BUILTIN_SCENES};
use super::mesh_file::{load_texture as load_image, FileSystem, Files};
use super::render::{Projection, Scene};
use super::{gltf_file, obj};
use crate::color::ColorSpace;
use crate::sampler::AddressMode;
use crate::texture::{texel_limit, Texture, DEFAULT_MAX_TEXTURE_SIDE};
use crate::{Error, Result};

/// The file as written.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SceneFile {
    name: Option<String>,
    mesh: String,
    texture: Option<toml::Value>,
    color_space: Option<ColorSpace>,
    camera: Option<CameraFile>,
    size: Option<[u32; 2]>,
    clear_color: Option<Vec<u8>>,
    sampler: Option<SamplerFile>,
}

/// `[camera]`: any subset; the rest comes from the mesh's camera.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CameraFile {
    eye: Option<[f32; 3]>,
    target: Option<[f32; 3]>,
    up: Option<[f32; 3]>,
    fov: Option<f32>,
    near: Option<f32>,
    far: Option<f32>,
}

/// `[sampler]`: the address modes. Filters and LOD settings are the command line's
/// (`--filter`, `--lod-bias`, ...): comparing them is what texfilter is for.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SamplerFile {
    address_mode: Option<AddressMode>,
    address_mode_u: Option<AddressMode>,
    address_mode_v: Option<AddressMode>,
}

/// `texture = { checker = { ... } }`.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ProceduralTexture {
    checker: CheckerFile,
}

/// A procedural checkerboard; defaults are the `checker` texture's.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct CheckerFile {
    #[serde(default = "checker_size")]
    size: u32,
    #[serde(default = "checker_square")]
    square: u32,
    colors: Option<[Vec<u8>; 2]>,
}

fn checker_size() -> u32 {
    512
}

fn checker_square() -> u32 {
    8
}

/// Loads a scene file. `color_space` decodes its textures unless the file sets
/// `color_space`, which then wins (the file describes the scene).
pub fn load_scene_file(path: &Path, color_space: ColorSpace) -> Result<Scene> {
    load_scene_file_in(&FileSystem, path, color_space)
}

/// [`load_scene_file`] reading the scene file and every file it names from `files`.
///
/// The work is bounded by the input: a procedural checker has at most
/// [`texel_limit`]`(scene file bytes)` texels (2048x2048 for any file under 4 KiB), and
/// the mesh and image files it names are bounded by their own sizes (see
/// [`super::load_obj_in`], [`super::load_gltf_in`] and [`Texture::decode`]).
pub fn load_scene_file_in(
    files: &dyn Files,
    path: &Path,
    color_space: ColorSpace,
) -> Result<Scene> {
    let bytes = files
        .read(path)
        .map_err(|e| Error::file(path, format!("cannot read scene file: {e}")))?;
    let text = String::from_utf8(bytes)
        .map_err(|e| Error::file(path, format!("cannot read scene file: {e}")))?;
    let file: SceneFile = toml::from_str(&text).map_err(|e| toml_error(path, &text, &e))?;
    let folder = path.parent().unwrap_or(Path::new(""));
    let color_space = file.color_space.unwrap_or(color_space);
    let texture = match &file.texture {
        Some(t) => Some(Arc::new(load_texture(
            files,
            path,
            text.len(),
            folder,
            t,
            color_space,
        )?)),
        None => None,
    };
    let mut scene = load_mesh(files, path, folder, &file.mesh, color_space, texture)?;
    scene.name = file.name.clone().unwrap_or_else(|| stem(path));
    apply_settings(path, &file, &mut scene)?;
    Ok(scene)
}

/// The file's name without extension.
fn stem(path: &Path) -> String {
    path.file_stem()
        .map(|s| s.to_string_lossy().into_owned())
        .unwrap_or_default()
}

/// "FILE: line N: message" from a TOML error (one line; toml's own display spans
/// several).
fn toml_error(path: &Path, text: &str, e: &toml::de::Error) -> Error {
    let message = e
        .message()
        .lines()
        .map(str::trim)
        .filter(|l| !l.is_empty())
        .collect::<Vec<_>>()
        .join("; ");
    match e.span() {
        Some(span) => {
            let line = text[..span.start.min(text.len())].matches('\n').count() + 1;
            Error::file(path, format!("line {line}: {message}"))
        }
        None => Error::file(path, message),
    }
}

/// `mesh`: a built-in scene name or an OBJ/glTF file relative to the scene file.
fn load_mesh(
    files: &dyn Files,
    path: &Path,
    folder: &Path,
    mesh: &str,
    color_space: ColorSpace,
    texture: Option<Arc<Texture>>,
) -> Result<Scene> {
    if BUILTIN_SCENES.contains(&mesh) {
        let mut scene = builtin(mesh, color_space)?;
        if let Some(t) = texture {
            scene.texture = t;
        }
        return Ok(scene);
    }
    let file = folder.join(mesh);
    let ext = file
        .extension()
        .map(|e| e.to_string_lossy().to_ascii_lowercase());
    match ext.as_deref() {
        Some("obj") => obj::load_obj_with(files, &file, color_space, texture),
        Some("gltf" | "glb") => {
            gltf_file::load_gltf_with(files, &file, color_space, texture).map(|g| g.scene)
        }
        _ => Err(Error::file(
            path,
            format!(
                "mesh '{mesh}' is neither a built-in scene ({}) nor an .obj, .gltf or .glb file",
                BUILTIN_SCENES.join(", ")
            ),
        )),
    }
}

/// `texture`: "checker", an image path, or `{ checker = { size, square, colors } }`
/// (whose texels [`texel_limit`] bounds by `file_bytes`, the scene file's size).
fn load_texture(
    files: &dyn Files,
    path: &Path,
    file_bytes: usize,
    folder: &Path,
    value: &toml::Value,
    color_space: ColorSpace,
) -> Result<Texture> {
    match value {
        toml::Value::String(s) if s == "checker" => Ok(Texture::checker_default_in(color_space)),
        toml::Value::String(s) => load_image(files, &folder.join(s), color_space),
        toml::Value::Table(table) => {
            let bad = |m: &dyn std::fmt::Display| Error::file(path, format!("texture: {m}"));
            let spec: ProceduralTexture = toml::Value::Table(table.clone())
                .try_into()
                .map_err(|e| bad(&e.message().trim_end()))?;
            let c = spec.checker;
            let [a, b] = match &c.colors {
                Some([a, b]) => [
                    rgba(path, "texture.checker.colors", a)?,
                    rgba(path, "texture.checker.colors", b)?,
                ],
                None => [[255; 4], [0, 0, 0, 255]],
            };
            if c.size > DEFAULT_MAX_TEXTURE_SIDE {
                return Err(bad(&format!(
                    "checker size {} above the limit of {DEFAULT_MAX_TEXTURE_SIDE}",
                    c.size
                )));
            }
            let budget = texel_limit(file_bytes);
            if c.size as u64 * c.size as u64 > budget {
                return Err(bad(&format!(
                    "checker size {} ({} texels) above the limit of {budget} texels for a \
                     scene file of {file_bytes} bytes (max(2048x2048, 1024 per byte): use an \
                     image file for a larger checker)",
                    c.size,
                    c.size as u64 * c.size as u64
                )));
            }
            Texture::checker(c.size, c.square, a, b, color_space).map_err(|e| bad(&e))
        }
        other => Err(Error::file(
            path,
            format!(
                "texture: expected \"checker\", an image path or {{ checker = {{ size, square, colors }} }}, got {}",
                other.type_str()
            ),
        )),
    }
}

/// An 8-bit colour of 3 (opaque) or 4 components.
fn rgba(path: &Path, field: &str, c: &[u8]) -> Result<[u8; 4]> {
    match *c {
        [r, g, b] => Ok([r, g, b, 255]),
        [r, g, b, a] => Ok([r, g, b, a]),
        _ => Err(Error::file(
            path,
            format!(
                "{field}: a colour has 3 or 4 components (0 to 255), got {}",
                c.len()
            ),
        )),
    }
}

/// Camera, size, clear colour and address modes, checked.
fn apply_settings(path: &Path, file: &SceneFile, scene: &mut Scene) -> Result<()> {
    if let Some(c) = &file.camera {
        apply_camera(path, c, &file.mesh, scene)?;
    }
    if let Some([w, h]) = file.size {
        crate::framebuffer::check_size(w, h)
            .map_err(|e| Error::file(path, format!("size: {e}")))?;
        scene.default_size = (w, h);
    }
    if let Some(c) = &file.clear_color {
        scene.clear_color = rgba(path, "clear_color", c)?;
    }
    if let Some(s) = &file.sampler {
        let (u, v) = &mut scene.address_modes;
        *u = s.address_mode_u.or(s.address_mode).unwrap_or(*u);
        *v = s.address_mode_v.or(s.address_mode).unwrap_or(*v);
    }
    Ok(())
}

/// `[camera]` over the mesh's camera, validated.
fn apply_camera(path: &Path, c: &CameraFile, mesh: &str, scene: &mut Scene) -> Result<()> {
    let Projection::Camera(mut cam) = scene.projection else {
        return Err(Error::file(
            path,
            format!("[camera]: mesh '{mesh}' is drawn in clip coordinates and has no camera"),
        ));
    };
    cam.eye = c.eye.map_or(cam.eye, Vec3::from);
    cam.target = c.target.map_or(cam.target, Vec3::from);
    cam.up = c.up.map_or(cam.up, Vec3::from);
    cam.fov_y_degrees = c.fov.unwrap_or(cam.fov_y_degrees);
    cam.near = c.near.unwrap_or(cam.near);
    cam.far = c.far.unwrap_or(cam.far);
    cam.validate()
        .map_err(|e| Error::file(path, format!("[camera]: {e}")))?;
    scene.projection = Projection::Camera(cam);
    Ok(())
}
