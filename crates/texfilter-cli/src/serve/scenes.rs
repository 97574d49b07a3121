//! The scenes a request may name: the built-ins and what this server was sent
//! ([`uploads`](super::uploads)). Uploaded files live in memory only ([`MemoryFiles`]), so
//! no request can make the server read a path of its own. Opened scenes (texture decoded,
//! mip pyramid built) are cached per scene, texture, colour space and mip kernel.

use std::collections::VecDeque;
use std::path::Path;
use std::sync::{Arc, Mutex};

use texfilter::color::ColorSpace;
use texfilter::scene::{self, MemoryFiles, Scene, BUILTIN_SCENES};
use texfilter::texture::{DownsampleFilter, Texture, TextureLimits};

use super::error::{ApiError, ApiResult};
use super::settings::SceneChoice;
use super::Limits;
use crate::args::{customize_scene, CameraOverride};

/// Opened scenes kept, and at most this many bytes of their textures (mip pyramids
/// included) beyond the newest one.
const SCENE_CACHE: usize = 8;
const SCENE_CACHE_BYTES: usize = 512 << 20;

/// An uploaded mesh: its main file's name and every file of the upload.
pub struct MeshUpload {
    pub id: String,
    pub main: String,
    pub files: MemoryFiles,
}

/// An uploaded texture image.
pub struct TextureUpload {
    pub id: String,
    pub name: String,
    pub bytes: Vec<u8>,
}

#[derive(Default)]
struct Store {
    meshes: VecDeque<Arc<MeshUpload>>,
    textures: VecDeque<Arc<TextureUpload>>,
    next_id: u64,
    opened: VecDeque<(SceneChoice, Scene)>,
}

pub struct Scenes {
    limits: Limits,
    store: Mutex<Store>,
}

impl Scenes {
    pub fn new(limits: Limits) -> Self {
        Scenes {
            limits,
            store: Mutex::new(Store::default()),
        }
    }

    fn lock(&self) -> std::sync::MutexGuard<'_, Store> {
        self.store.lock().expect("scene store lock")
    }

    /// A fresh upload id with `prefix`.
    pub fn next_id(&self, prefix: &str) -> String {
        let mut s = self.lock();
        s.next_id += 1;
        format!("{prefix}-{}", s.next_id)
    }

    /// Keeps an upload (dropping the oldest of its kind beyond the limit).
    pub fn add_mesh(&self, m: MeshUpload) {
        let mut s = self.lock();
        s.meshes.push_back(Arc::new(m));
        while s.meshes.len() > self.limits.max_uploads {
            s.meshes.pop_front();
        }
    }

    pub fn add_texture(&self, t: TextureUpload) {
        let mut s = self.lock();
        s.textures.push_back(Arc::new(t));
        while s.textures.len() > self.limits.max_uploads {
            s.textures.pop_front();
        }
    }

    /// The scene as `texfilter render` builds it from the same flags: opened, texture
    /// replaced or rebuilt with the kernel, then the camera and size applied.
    pub fn resolve(
        &self,
        choice: &SceneChoice,
        camera: &CameraOverride,
        size: Option<(u32, u32)>,
    ) -> ApiResult<(Scene, (u32, u32))> {
        let base = self.opened(choice)?;
        Ok(customize_scene(
            base,
            choice.color,
            None,
            DownsampleFilter::Box,
            camera,
            size,
        )?)
    }

    /// The scene with its texture (from the cache when it was opened before).
    fn opened(&self, choice: &SceneChoice) -> ApiResult<Scene> {
        if let Some((_, scene)) = self.lock().opened.iter().find(|(c, _)| c == choice) {
            return Ok(scene.clone());
        }
        let scene = self.open(&choice.scene, choice.color)?;
        let texture = match &choice.texture {
            Some(id) => Some(self.texture(id, choice.color, choice.kernel)?),
            None => None,
        };
        let (scene, _) = customize_scene(
            scene,
            choice.color,
            texture,
            choice.kernel,
            &CameraOverride::default(),
            None,
        )?;
        let mut s = self.lock();
        s.opened.push_back((choice.clone(), scene.clone()));
        let bytes = |o: &VecDeque<(SceneChoice, Scene)>| -> usize {
            o.iter().map(|(_, scene)| scene.texture.bytes()).sum()
        };
        while s.opened.len() > SCENE_CACHE
            || (s.opened.len() > 1 && bytes(&s.opened) > SCENE_CACHE_BYTES)
        {
            s.opened.pop_front();
        }
        Ok(scene)
    }

    /// A built-in scene or an uploaded mesh, opened in `color`.
    pub fn open(&self, name: &str, color: ColorSpace) -> ApiResult<Scene> {
        if BUILTIN_SCENES.contains(&name) {
            return Ok(scene::builtin(name, color)?);
        }
        let mesh = self.lock().meshes.iter().find(|m| m.id == name).cloned();
        let Some(mesh) = mesh else {
            return Err(ApiError::bad_request(format!(
                "scene: unknown scene '{name}' (built-in scenes: {}; or the id of an upload \
                 still held: this server keeps the last {})",
                BUILTIN_SCENES.join(", "),
                self.limits.max_uploads
            )));
        };
        Ok(open_mesh(&mesh.files, &mesh.main, color)?)
    }

    /// An uploaded texture decoded in `color` with `kernel`.
    fn texture(&self, id: &str, color: ColorSpace, kernel: DownsampleFilter) -> ApiResult<Texture> {
        let t = self.lock().textures.iter().find(|t| t.id == id).cloned();
        let Some(t) = t else {
            return Err(ApiError::bad_request(format!(
                "texture: unknown texture '{id}' (not uploaded, or dropped: this server keeps \
                 the last {})",
                self.limits.max_uploads
            )));
        };
        Ok(decode_texture(
            &t.bytes,
            &t.name,
            color,
            kernel,
            &self.limits,
        )?)
    }
}

/// An uploaded mesh file read from `files` only, as `scene::open` reads it from disk.
pub fn open_mesh(files: &MemoryFiles, main: &str, color: ColorSpace) -> texfilter::Result<Scene> {
    let path = Path::new(main);
    if main.to_ascii_lowercase().ends_with(".obj") {
        scene::load_obj_in(files, path, color)
    } else {
        scene::load_gltf_in(files, path, color).map(|g| g.scene)
    }
}

/// Decodes an uploaded image with the server's texture cap.
pub fn decode_texture(
    bytes: &[u8],
    name: &str,
    color: ColorSpace,
    kernel: DownsampleFilter,
    limits: &Limits,
) -> texfilter::Result<Texture> {
    Texture::decode(
        bytes,
        Path::new(name),
        color,
        kernel,
        TextureLimits {
            max_side: limits.max_texture_side,
        },
    )
}
