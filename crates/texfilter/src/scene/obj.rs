//! Wavefront OBJ meshes with the diffuse texture (`map_Kd`) of their MTL material.
//!
//! Faces are triangulated and every vertex gets one index (tobj's `triangulate` and
//! `single_index`). OBJ's v axis points up the image, ours (glTF's) down, so
//! v = 1 - v_obj. `map_Kd` paths are relative to the MTL file's folder, `mtllib` paths to
//! the OBJ's. A mesh whose materials name no `map_Kd` gets the `checker` texture: many OBJ
//! files come without materials, and a checker shows the mapping, which is what the
//! filters act on.
//!
//! The work is bounded by the input: the mesh has at most
//! [`geometry_limit`](super::geometry_limit)`(OBJ bytes)` vertices and triangles (tobj's
//! own buffers grow with the text), each material library is parsed once however often
//! `mtllib` names it, and the texture is bounded by its file ([`Texture::decode`]).

use std::cell::RefCell;
use std::collections::HashSet;
use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use super::mesh_file::{load_texture, FileSystem, Files, Geometry};
use super::render::Scene;
use crate::color::ColorSpace;
use crate::sampler::AddressMode;
use crate::texture::Texture;
use crate::{Error, Result};

/// Loads an OBJ file and the diffuse texture of its first textured material (textures
/// decoded in `color_space`). The camera frames the mesh; address modes are repeat.
pub fn load_obj(path: &Path, color_space: ColorSpace) -> Result<Scene> {
    load_obj_with(&FileSystem, path, color_space, None)
}

/// [`load_obj`] reading the OBJ file, its material libraries and its texture from
/// `files`.
pub fn load_obj_in(files: &dyn Files, path: &Path, color_space: ColorSpace) -> Result<Scene> {
    load_obj_with(files, path, color_space, None)
}

/// [`load_obj_in`] with the texture given: then the MTL files are not read at all.
pub(crate) fn load_obj_with(
    files: &dyn Files,
    path: &Path,
    color_space: ColorSpace,
    texture: Option<Arc<Texture>>,
) -> Result<Scene> {
    let (models, materials, libraries, obj_bytes) = read_obj(files, path, texture.is_none())?;
    let mut geometry = Geometry::for_input(obj_bytes);
    for model in &models {
        append_model(&mut geometry, path, model)?;
    }
    let texture = match texture {
        Some(t) => t,
        None => Arc::new(diffuse_texture(
            files,
            path,
            &models,
            materials,
            &libraries,
            color_space,
        )?),
    };
    geometry.into_scene(path, texture, (AddressMode::Repeat, AddressMode::Repeat))
}

/// A material library as the OBJ loaded it: its path and how many materials it gave
/// (tobj appends libraries' materials in `mtllib` order, so these ranges tell which file
/// a material came from), or why it failed.
struct Library {
    path: PathBuf,
    loaded: std::result::Result<usize, tobj::LoadError>,
}

type Materials = std::result::Result<Vec<tobj::Material>, tobj::LoadError>;

/// Parses the OBJ; records every material library it asks for (and reads them only when
/// `read_materials`). Also returns the OBJ's size in bytes.
fn read_obj(
    files: &dyn Files,
    path: &Path,
    read_materials: bool,
) -> Result<(Vec<tobj::Model>, Materials, Vec<Library>, usize)> {
    let text = files
        .read(path)
        .map_err(|e| Error::file(path, format!("cannot open OBJ file: {e}")))?;
    check_obj_indices(&text)
        .map_err(|m| Error::file(path, format!("not a valid OBJ file: {m}")))?;
    let folder = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let libraries = RefCell::new(Vec::new());
    let parsed = RefCell::new(HashSet::new());
    // The rest stays default; `..` keeps this compiling when another crate turns on
    // tobj's optional `merging` or `reordering` fields.
    #[allow(clippy::needless_update)]
    let options = tobj::LoadOptions {
        triangulate: true,
        single_index: true,
        ignore_points: true,
        ignore_lines: true,
        ..tobj::LoadOptions::default()
    };
    let (models, materials) = tobj::load_obj_buf(&mut Cursor::new(&text), &options, |mtl| {
        let full = folder.join(mtl);
        // A library named again adds nothing (its materials are there already): parsing
        // it once per `mtllib` would make the work the OBJ's size times the MTL's.
        let result = if !read_materials || !parsed.borrow_mut().insert(full.clone()) {
            Ok(Default::default())
        } else {
            read_mtl(files, &full)
        };
        libraries.borrow_mut().push(Library {
            path: full,
            loaded: result.as_ref().map(|(m, _)| m.len()).map_err(|&e| e),
        });
        result
    })
    .map_err(|e| Error::file(path, format!("not a valid OBJ file: {e}")))?;
    Ok((models, materials, libraries.into_inner(), text.len()))
}

/// A material library, parsed by tobj after [`check_mtl`].
fn read_mtl(files: &dyn Files, path: &Path) -> tobj::MTLLoadResult {
    let text = files
        .read(path)
        .map_err(|_| tobj::LoadError::OpenFileFailed)?;
    check_mtl(&text).map_err(|_| tobj::LoadError::MaterialParseError)?;
    tobj::load_mtl_buf(&mut Cursor::new(&text))
}

/// Rejects the face and line indices tobj would overflow on: a relative (negative) index
/// reaching before the first element, or one past any element the file could define
/// (more than its size in bytes). tobj computes `2 * index` unchecked for texture
/// coordinates and normals.
fn check_obj_indices(text: &[u8]) -> std::result::Result<(), String> {
    let limit = text.len() as i64;
    let (mut v, mut vt, mut vn) = (0u64, 0u64, 0u64);
    for (n, line) in String::from_utf8_lossy(text).lines().enumerate() {
        let mut words = line.split_whitespace();
        match words.next() {
            Some("v") => v += 1,
            Some("vt") => vt += 1,
            Some("vn") => vn += 1,
            Some("f" | "l") => {
                for word in words {
                    for (kind, index) in word.split('/').enumerate() {
                        let Ok(i) = index.parse::<i64>() else {
                            continue; // tobj rejects it (or it is empty: no index)
                        };
                        let defined = [v, vt, vn].get(kind).copied().unwrap_or(0);
                        if i > limit || (i < 0 && i.unsigned_abs() > defined) {
                            return Err(format!("line {}: index {i} out of range", n + 1));
                        }
                    }
                }
            }
            _ => {}
        }
    }
    Ok(())
}

/// Rejects the colour statements tobj would panic on: `Ka`, `Kd`, `Ks` or `Ke` with fewer
/// than three numbers.
fn check_mtl(text: &[u8]) -> std::result::Result<(), String> {
    for (n, line) in String::from_utf8_lossy(text).lines().enumerate() {
        let mut words = line.split_whitespace();
        if let Some(k @ ("Ka" | "Kd" | "Ks" | "Ke")) = words.next() {
            if words.count() < 3 {
                return Err(format!("line {}: {k} needs three numbers", n + 1));
            }
        }
    }
    Ok(())
}

/// Adds one OBJ object to the geometry, flipping v.
fn append_model(geometry: &mut Geometry, path: &Path, model: &tobj::Model) -> Result<()> {
    let mesh = &model.mesh;
    let what = format!("object '{}'", model.name);
    if mesh.indices.is_empty() {
        return Ok(());
    }
    if mesh.texcoords.is_empty() {
        return Err(Error::file(
            path,
            format!(
                "{what} has no texture coordinates (vt): texfilter needs them to map the texture"
            ),
        ));
    }
    let positions: Vec<[f32; 3]> = mesh
        .positions
        .chunks_exact(3)
        .map(|p| [p[0], p[1], p[2]])
        .collect();
    let uvs: Vec<[f32; 2]> = mesh
        .texcoords
        .chunks_exact(2)
        .map(|t| [t[0], 1.0 - t[1]])
        .collect();
    let triangles: Vec<[u32; 3]> = mesh
        .indices
        .chunks_exact(3)
        .map(|t| [t[0], t[1], t[2]])
        .collect();
    geometry.append(path, &what, &positions, &uvs, &triangles)
}

/// The `map_Kd` texture of the first object's material that has one, or the `checker`
/// texture when no material has one.
fn diffuse_texture(
    files: &dyn Files,
    obj: &Path,
    models: &[tobj::Model],
    materials: Materials,
    libraries: &[Library],
    color_space: ColorSpace,
) -> Result<Texture> {
    if let Some(failed) = libraries.iter().find(|l| l.loaded.is_err()) {
        let why = failed.loaded.as_ref().err().map(|e| e.to_string());
        return Err(Error::file(
            &failed.path,
            format!(
                "cannot load material library of {}: {}",
                obj.display(),
                why.unwrap_or_default()
            ),
        ));
    }
    let materials = materials.map_err(|e| Error::file(obj, format!("material error: {e}")))?;
    let textured = models
        .iter()
        .filter_map(|m| m.mesh.material_id)
        .find_map(|id| Some((id, materials.get(id)?.diffuse_texture.as_deref()?)));
    let Some((id, map_kd)) = textured else {
        return Ok(Texture::checker_default_in(color_space));
    };
    let library = library_of(libraries, id).unwrap_or(obj);
    let folder = library.parent().unwrap_or(Path::new(""));
    let file = folder.join(texture_file_name(map_kd));
    load_texture(files, &file, color_space)
}

/// The MTL file material `id` came from.
fn library_of(libraries: &[Library], id: usize) -> Option<&Path> {
    let mut end = 0;
    for library in libraries {
        end += library.loaded.as_ref().copied().unwrap_or(0);
        if id < end {
            return Some(&library.path);
        }
    }
    None
}

/// The file name of a `map_Kd` statement: options such as `-bm 0.5` precede it (then the
/// name is the last word), and Windows exporters write backslashes.
fn texture_file_name(map_kd: &str) -> String {
    let name = if map_kd.starts_with('-') {
        map_kd.split_whitespace().last().unwrap_or(map_kd)
    } else {
        map_kd
    };
    name.replace('\\', "/")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn map_kd_options_and_backslashes() {
        assert_eq!(texture_file_name("tex\\wood.png"), "tex/wood.png");
        assert_eq!(texture_file_name("-bm 0.5 wood.png"), "wood.png");
        assert_eq!(texture_file_name("my wood.png"), "my wood.png");
    }
}
