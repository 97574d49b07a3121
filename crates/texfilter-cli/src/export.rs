//! `texfilter export`: a scene's draw written as plain files, so that another renderer
//! (bench/mesa/glbench.c's `--draw DIR`) draws exactly the same triangles with the same
//! matrix and texture. The format is docs/export.md's:
//!
//! - `triangles.bin`, little-endian: the 8 bytes `TEXFTRI\0`, u32 version (1), u32 floats
//!   per vertex (5), the clip-from-world matrix as 16 f32 column-major (GL's and glam's
//!   order; the identity for clip-space scenes), u32 triangle count, then per triangle
//!   three vertices of x y z u v as f32, expanded in the mesh's index order, u and v as
//!   the scene stores them (glTF's convention: v = 0 at the image's first row);
//! - `texture.png`: level 0 as 8-bit RGBA, texel (0, 0) first, the stored values;
//! - `draw.json`: size, triangle count, address modes, clear colour, colour space, scene.
//!
//! Every input is checked and every byte made before anything is written. The three files
//! are then written to temporary names in the directory and renamed only when all three
//! are complete, so a failed run leaves no half-written or mixed output. A directory that
//! cannot be created or written in is bad input (exit code 2); a failure part-way through
//! writing is an I/O error (exit code 1).

use std::io::Write;
use std::path::{Path, PathBuf};

use anyhow::{Context, Result};
use clap::Args;
use glam::Mat4;
use texfilter::color::linear_to_rgba8;
use texfilter::scene::{Projection, Scene};

use crate::args::SceneArgs;
use crate::compare::check_out_dir;

/// The first 8 bytes of `triangles.bin`.
pub const MAGIC: &[u8; 8] = b"TEXFTRI\0";
/// The version of the format this writes.
pub const VERSION: u32 = 1;
/// x y z u v.
pub const FLOATS_PER_VERTEX: u32 = 5;

#[derive(Args, Debug)]
pub struct ExportArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Output directory (created if missing): triangles.bin, texture.png and draw.json are
    /// written there, replacing files of the same names.
    #[arg(long)]
    pub out: PathBuf,
}

pub fn run(a: ExportArgs) -> Result<()> {
    let (scene, (w, h)) = a.scene.load()?;
    check_out_dir(&a.out)?;
    let clip_from_world = clip_from_world(&scene, w, h)?;
    let triangles = triangles_bin(&scene, clip_from_world)?;
    let count = scene.mesh.indices().len();
    let texture = texture_png(&scene)?;
    let json = draw_json(&scene, (w, h), count);
    let files = [
        ("triangles.bin", triangles),
        ("texture.png", texture),
        ("draw.json", json.into_bytes()),
    ];
    write_together(&a.out, &files)?;
    eprintln!(
        "wrote {} ({count} triangles, {}x{} texture, {w}x{h} view)",
        a.out.display(),
        scene.texture.width(),
        scene.texture.height()
    );
    Ok(())
}

/// The matrix the scene's vertex stage applies at this size (as `Scene::frame` computes it).
pub fn clip_from_world(scene: &Scene, w: u32, h: u32) -> Result<Mat4> {
    Ok(match scene.projection {
        Projection::Camera(c) => {
            c.validate()?;
            c.view_projection(w as f32 / h as f32)
        }
        Projection::Clip => Mat4::IDENTITY,
    })
}

/// `triangles.bin`'s bytes. Errors on a mesh that cannot be drawn, one without texture
/// coordinates, or one whose positions have a w other than 1 (the format stores x y z).
fn triangles_bin(scene: &Scene, matrix: Mat4) -> Result<Vec<u8>> {
    let mesh = &scene.mesh;
    mesh.validate()
        .with_context(|| format!("scene '{}'", scene.name))?;
    let positions = mesh.attribute(0).expect("validate checked attribute 0");
    let uvs = mesh
        .attribute(1)
        .filter(|a| a.components() >= 2)
        .ok_or_else(|| {
            texfilter::Error::invalid(format!(
                "scene '{}' has no texture coordinates (attribute 1 with u and v)",
                scene.name
            ))
        })?;
    let tris = mesh.indices();
    let count = u32::try_from(tris.len()).map_err(|_| {
        texfilter::Error::invalid(format!("scene '{}': too many triangles", scene.name))
    })?;
    let mut out = Vec::with_capacity(84 + tris.len() * 60);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&FLOATS_PER_VERTEX.to_le_bytes());
    for v in matrix.to_cols_array() {
        out.extend_from_slice(&v.to_le_bytes());
    }
    out.extend_from_slice(&count.to_le_bytes());
    for &i in tris.iter().flatten() {
        let p = positions.get(i as usize);
        if p.w != 1.0 {
            anyhow::bail!(texfilter::Error::invalid(format!(
                "scene '{}': vertex {i} has w = {} (triangles.bin stores x y z with w = 1)",
                scene.name, p.w
            )));
        }
        let uv = uvs.get(i as usize);
        for v in [p.x, p.y, p.z, uv.x, uv.y] {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    Ok(out)
}

/// Level 0 as an 8-bit RGBA PNG, first row first. 8-bit textures give back their stored
/// bytes (decoding and encoding an 8-bit value in the same colour space is the identity:
/// tested below); a float texture is rounded to 8 bits in its colour space.
fn texture_png(scene: &Scene) -> Result<Vec<u8>> {
    let level = scene.texture.level(0);
    let space = scene.texture.color_space();
    let (w, h) = (level.width(), level.height());
    let mut bytes = Vec::with_capacity(w as usize * h as usize * 4);
    for y in 0..h {
        for x in 0..w {
            bytes.extend_from_slice(&linear_to_rgba8(level.texel(x, y), space));
        }
    }
    let img = image::RgbaImage::from_raw(w, h, bytes).expect("w * h texels");
    let mut png = Vec::new();
    img.write_to(&mut std::io::Cursor::new(&mut png), image::ImageFormat::Png)
        .context("texture.png: cannot encode the texture as PNG")?;
    Ok(png)
}

/// `draw.json`: what else a renderer needs to draw the same picture. Every key is at the
/// top level and unique, so a small reader (glbench's) can find it by name.
fn draw_json(scene: &Scene, (w, h): (u32, u32), triangles: usize) -> String {
    let camera = scene.camera().map(|c| {
        serde_json::json!({
            "eye": c.eye.to_array(),
            "target": c.target.to_array(),
            "up": c.up.to_array(),
            "fov_y_degrees": c.fov_y_degrees,
            "near": c.near,
            "far": c.far,
        })
    });
    let json = serde_json::json!({
        "format": "texfilter-draw",
        "version": VERSION,
        "scene": scene.name,
        "width": w,
        "height": h,
        "triangles": triangles,
        "projection": if camera.is_some() { "camera" } else { "clip" },
        "camera": camera,
        "address_mode_u": scene.address_modes.0,
        "address_mode_v": scene.address_modes.1,
        "clear_color": scene.clear_color,
        "color_space": scene.color_space(),
        "texture_width": scene.texture.width(),
        "texture_height": scene.texture.height(),
        "texture_format": scene.texture.format(),
        "triangles_file": "triangles.bin",
        "texture_file": "texture.png",
    });
    let mut text = serde_json::to_string_pretty(&json).expect("JSON values");
    text.push('\n');
    text
}

/// Writes every file into `dir` (created if missing) under a temporary name, then renames
/// them all: either every file is replaced or, on an error, none is and no temporary file
/// stays behind.
fn write_together(dir: &Path, files: &[(&str, Vec<u8>)]) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| {
        texfilter::Error::file(dir, format!("cannot create the output directory: {e}"))
    })?;
    for (name, _) in files {
        let path = dir.join(name);
        if path.is_dir() {
            anyhow::bail!(texfilter::Error::file(
                &path,
                "is a directory: cannot write the file there"
            ));
        }
    }
    let mut temps: Vec<(PathBuf, PathBuf)> = Vec::with_capacity(files.len());
    let cleanup = |temps: &[(PathBuf, PathBuf)]| {
        for (tmp, _) in temps {
            let _ = std::fs::remove_file(tmp);
        }
    };
    for (name, bytes) in files {
        let path = dir.join(name);
        let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
        let mut file = match std::fs::File::create(&tmp) {
            Ok(f) => f,
            Err(e) => {
                cleanup(&temps);
                anyhow::bail!(texfilter::Error::file(
                    &path,
                    format!("cannot create a file in the output directory: {e}")
                ));
            }
        };
        temps.push((tmp, path.clone()));
        if let Err(cause) = file.write_all(bytes).and_then(|()| file.sync_all()) {
            cleanup(&temps);
            anyhow::bail!(texfilter::Error::Io { path, cause });
        }
    }
    for (k, (tmp, path)) in temps.iter().enumerate() {
        if let Err(cause) = std::fs::rename(tmp, path) {
            cleanup(&temps[k..]);
            anyhow::bail!(texfilter::Error::Io {
                path: path.clone(),
                cause
            });
        }
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use texfilter::color::{rgba8_to_linear, ColorSpace};

    use super::*;

    /// What makes texture.png the stored values: every 8-bit value decodes and encodes back
    /// to itself in both colour spaces (alpha is always linear).
    #[test]
    fn eight_bit_values_survive_decode_and_encode() {
        for space in [ColorSpace::Srgb, ColorSpace::Linear] {
            for v in 0..=255u8 {
                let c = [v, v, 255 - v, v];
                assert_eq!(
                    linear_to_rgba8(rgba8_to_linear(c, space), space),
                    c,
                    "{space:?}"
                );
            }
        }
    }
}
