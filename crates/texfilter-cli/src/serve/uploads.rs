//! `POST /api/upload`: a mesh (OBJ with its MTL and textures, glTF with its buffers and
//! images, or GLB) or a texture image, as multipart files.
//!
//! Files are kept in memory under their base names only, and meshes read their companions
//! from there ([`MemoryFiles`]): a file that names `../../etc/passwd` finds nothing. An
//! upload is checked once when it arrives, so its errors show on the page at once: bytes
//! over the cap (413), a texture side over the cap, more triangles than the cap, or a file
//! the loaders reject (400, with the loader's message naming the file).

use std::sync::Arc;

use axum::extract::multipart::MultipartRejection;
use axum::extract::{Multipart, State};
use axum::http::StatusCode;
use axum::Json;
use texfilter::color::ColorSpace;
use texfilter::scene::MemoryFiles;
use texfilter::texture::DownsampleFilter;

use super::error::{ApiError, ApiResult};
use super::routes::scene_json;
use super::scenes::{decode_texture, open_mesh, MeshUpload, TextureUpload};
use super::AppState;

/// Files of one upload at most.
const MAX_FILES: usize = 64;

const MESH_EXTENSIONS: [&str; 3] = ["obj", "gltf", "glb"];
const IMAGE_EXTENSIONS: [&str; 12] = [
    "png", "jpg", "jpeg", "bmp", "gif", "tga", "tif", "tiff", "webp", "hdr", "qoi", "ico",
];

/// The base name of an uploaded file (what a mesh's references are resolved against).
pub fn base_name(name: &str) -> Option<String> {
    let base = name.rsplit(['/', '\\']).next()?.trim();
    (!base.is_empty() && base != "." && base != "..").then(|| base.to_string())
}

fn extension(name: &str) -> String {
    name.rsplit_once('.')
        .map(|(_, e)| e.to_ascii_lowercase())
        .unwrap_or_default()
}

fn too_large(limit: usize) -> ApiError {
    ApiError::new(
        StatusCode::PAYLOAD_TOO_LARGE,
        format!(
            "upload too large: this server accepts at most {} MiB per upload",
            limit / (1024 * 1024)
        ),
    )
}

/// Reads every file of the form, within the byte cap.
async fn read_files(mut form: Multipart, limit: usize) -> ApiResult<Vec<(String, Vec<u8>)>> {
    let mut files = Vec::new();
    let mut total = 0usize;
    loop {
        let field = form.next_field().await.map_err(|e| {
            if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
                too_large(limit)
            } else {
                ApiError::bad_request(format!("malformed upload: {}", e.body_text()))
            }
        })?;
        let Some(field) = field else { break };
        let Some(name) = field.file_name().and_then(base_name) else {
            continue;
        };
        let bytes = field.bytes().await.map_err(|e| {
            if e.status() == StatusCode::PAYLOAD_TOO_LARGE {
                too_large(limit)
            } else {
                ApiError::bad_request(format!("malformed upload: {}", e.body_text()))
            }
        })?;
        total += bytes.len();
        if total > limit {
            return Err(too_large(limit));
        }
        if files.len() == MAX_FILES {
            return Err(ApiError::bad_request(format!(
                "upload has more than {MAX_FILES} files"
            )));
        }
        files.push((name, bytes.to_vec()));
    }
    if files.is_empty() {
        return Err(ApiError::bad_request(
            "upload has no file (send multipart/form-data with file fields)",
        ));
    }
    Ok(files)
}

pub async fn upload(
    State(app): State<Arc<AppState>>,
    form: Result<Multipart, MultipartRejection>,
) -> ApiResult<Json<serde_json::Value>> {
    let form =
        form.map_err(|e| ApiError::bad_request(format!("malformed upload: {}", e.body_text())))?;
    let files = read_files(form, app.limits.max_upload_bytes).await?;
    let app2 = app.clone();
    tokio::task::spawn_blocking(move || accept(&app2, files))
        .await
        .map_err(|_| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, "upload task failed"))?
        .map(Json)
}

/// Checks an upload and keeps it: a mesh when a file is OBJ/glTF/GLB, else a texture.
fn accept(app: &AppState, files: Vec<(String, Vec<u8>)>) -> ApiResult<serde_json::Value> {
    let limits = &app.limits;
    let main = files
        .iter()
        .find(|(n, _)| MESH_EXTENSIONS.contains(&extension(n).as_str()))
        .map(|(n, _)| n.clone());
    if let Some(main) = main {
        let mut memory = MemoryFiles::new();
        for (name, bytes) in files {
            memory.insert(name, bytes);
        }
        let scene = open_mesh(&memory, &main, ColorSpace::Srgb)?;
        let triangles = scene.mesh.indices().len();
        if triangles > limits.max_triangles {
            return Err(ApiError::bad_request(format!(
                "{main}: {triangles} triangles, above this server's limit of {}",
                limits.max_triangles
            )));
        }
        let (w, h) = (scene.texture.width(), scene.texture.height());
        if w.max(h) > limits.max_texture_side {
            return Err(ApiError::bad_request(format!(
                "{main}: texture {w}x{h} above this server's limit of {0}x{0}",
                limits.max_texture_side
            )));
        }
        let id = app.scenes.next_id("upload");
        let info = scene_json(&id, &scene);
        app.scenes.add_mesh(MeshUpload {
            id: id.clone(),
            main,
            files: memory,
        });
        return Ok(serde_json::json!({ "kind": "scene", "scene": info }));
    }
    let (name, bytes) = files
        .into_iter()
        .find(|(n, _)| IMAGE_EXTENSIONS.contains(&extension(n).as_str()))
        .ok_or_else(|| {
            ApiError::bad_request(format!(
                "no mesh (.{}) or image (.{}) among the uploaded files",
                MESH_EXTENSIONS.join(", ."),
                IMAGE_EXTENSIONS.join(", .")
            ))
        })?;
    let texture = decode_texture(
        &bytes,
        &name,
        ColorSpace::Srgb,
        DownsampleFilter::Box,
        limits,
    )?;
    let id = app.scenes.next_id("texture");
    let info = serde_json::json!({
        "kind": "texture", "id": id, "name": name,
        "size": [texture.width(), texture.height()],
    });
    app.scenes.add_texture(TextureUpload { id, name, bytes });
    Ok(info)
}

#[cfg(test)]
mod tests {
    use super::base_name;

    #[test]
    fn base_names_drop_folders() {
        assert_eq!(base_name("../../etc/passwd").as_deref(), Some("passwd"));
        assert_eq!(base_name("C:\\x\\a.png").as_deref(), Some("a.png"));
        assert_eq!(base_name("a/.."), None);
        assert_eq!(base_name(""), None);
    }
}
