//! glTF 2.0 (.gltf with its buffers and images, or one .glb) meshes with their base
//! colour texture and its sampler.
//!
//! Why this file is long (~630 lines): the reader and the checks the gltf crate does not
//! make (buffer, view and accessor bounds, the GLB header, images without a source; each
//! against a fuzzing finding) sit beside the accessor code they guard, so that one reads
//! what is trusted next to where it is used.
//!
//! Every triangle primitive of the default scene (the first scene when none is marked
//! default) is drawn, with its nodes' transforms applied. glTF's texture coordinates
//! already follow our convention (v down). The scene has one texture: the base colour
//! texture of the first primitive whose material has one, read through the texture
//! coordinate set that material names; its sampler's wrap modes become the scene's
//! address modes. Its magFilter and minFilter come back in [`GltfScene::sampler`]: the
//! command line's `--filter` chooses the filter, since comparing filters is the point,
//! but a caller can render the way the file asks. Base colour factors, vertex colours and
//! lighting are ignored: texfilter shows the texture as it is filtered.
//!
//! The work is bounded by the input: buffers are the bytes of the files (or data URIs)
//! that hold them, each accessor is checked to lie inside its buffer view and its view
//! inside its buffer before it is read, each node is drawn at most once (glTF nodes form
//! trees), the mesh has at most [`geometry_limit`](super::geometry_limit)`(bytes of the
//! file and its buffers)` vertices and triangles, and images are bounded by their own
//! bytes ([`Texture::decode`]).

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Vec3};
use gltf::mesh::Mode;
use gltf::texture::{MagFilter, MinFilter, WrappingMode};
use gltf::Semantic;

use super::mesh_file::{load_texture, FileSystem, Files, Geometry};
use super::render::Scene;
use crate::color::ColorSpace;
use crate::sampler::{AddressMode, FilterMode, MipmapFilter, SamplerDescriptor};
use crate::texture::{DownsampleFilter, Texture, TextureLimits};
use crate::{Error, Result};

/// A scene from a glTF file and the sampler state the file asks for.
#[derive(Clone)]
pub struct GltfScene {
    /// The scene (its address modes are the sampler's wrap modes).
    pub scene: Scene,
    /// The texture's sampler as the file gives it: wrapS/wrapT as address modes,
    /// magFilter/minFilter as filter modes. Filters the file leaves open are trilinear
    /// (the glTF specification leaves the choice to the renderer). Other fields default.
    pub sampler: SamplerDescriptor,
}

/// Loads a .gltf or .glb file (textures decoded in `color_space`).
///
/// Errors name the file: unreadable or invalid glTF, missing buffers or images, no
/// triangles, a primitive without the texture coordinates it needs, or no base colour
/// texture anywhere.
pub fn load_gltf(path: &Path, color_space: ColorSpace) -> Result<GltfScene> {
    load_gltf_with(&FileSystem, path, color_space, None)
}

/// [`load_gltf`] reading the file, its buffers and its images from `files`.
pub fn load_gltf_in(files: &dyn Files, path: &Path, color_space: ColorSpace) -> Result<GltfScene> {
    load_gltf_with(files, path, color_space, None)
}

/// [`load_gltf_in`] with the texture given: then the file need not have one.
pub(crate) fn load_gltf_with(
    files: &dyn Files,
    path: &Path,
    color_space: ColorSpace,
    texture: Option<Arc<Texture>>,
) -> Result<GltfScene> {
    let bytes = files
        .read(path)
        .map_err(|e| Error::file(path, format!("cannot open glTF file: {e}")))?;
    let invalid =
        |e: &dyn std::fmt::Display| Error::file(path, format!("not a valid glTF file: {e}"));
    // The gltf crate subtracts the 12-byte header from a GLB's length unchecked.
    if let Some(length) = bytes.get(8..12).filter(|_| bytes.starts_with(b"glTF")) {
        let length = u32::from_le_bytes([length[0], length[1], length[2], length[3]]);
        if length < 12 {
            return Err(invalid(&format!(
                "GLB length {length} is shorter than its 12-byte header"
            )));
        }
    }
    let gltf::Gltf { document, blob } =
        gltf::Gltf::from_slice_without_validation(&bytes).map_err(|e| invalid(&e))?;
    // gltf-json's validation indexes a primitive's POSITION accessor before checking the
    // index (a panic on a missing one): check it first.
    let json = document.into_json();
    for (m, mesh) in json.meshes.iter().enumerate() {
        for (p, primitive) in mesh.primitives.iter().enumerate() {
            let position = primitive
                .attributes
                .get(&gltf::json::validation::Checked::Valid(Semantic::Positions));
            if let Some(a) = position.filter(|a| a.value() >= json.accessors.len()) {
                return Err(invalid(&format!(
                    "meshes[{m}].primitives[{p}] POSITION names accessor {}, of {}",
                    a.value(),
                    json.accessors.len()
                )));
            }
        }
    }
    let document = gltf::Document::from_json(json).map_err(|e| invalid(&e))?;
    let base = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let buffers = load_buffers(files, path, &base, &document, blob)?;
    let input_bytes = buffers
        .iter()
        .map(Vec::len)
        .fold(bytes.len(), usize::saturating_add);
    drop(bytes);
    let file = GltfFile {
        files,
        document: &document,
        path,
        buffers,
        base,
    };
    let primitives = file.primitives(&document)?;
    let material_texture = primitives
        .iter()
        .find_map(|(p, _)| p.material().pbr_metallic_roughness().base_color_texture());
    let (texture, sampler) = match (texture, &material_texture) {
        (Some(t), _) => (t, SamplerDescriptor::default()),
        (None, Some(info)) => (
            Arc::new(file.texture(info.texture(), color_space)?),
            sampler_of(&info.texture().sampler()),
        ),
        (None, None) => {
            return Err(Error::file(
                path,
                "no material has a base colour texture (give the scene a texture in a .toml scene file)",
            ))
        }
    };
    let mut geometry = Geometry::for_input(input_bytes);
    for (primitive, transform) in &primitives {
        file.append_primitive(&mut geometry, primitive, *transform)?;
    }
    let address_modes = (sampler.address_mode_u, sampler.address_mode_v);
    let scene = geometry.into_scene(path, texture, address_modes)?;
    Ok(GltfScene { scene, sampler })
}

/// A parsed file with its buffers loaded.
struct GltfFile<'p> {
    files: &'p dyn Files,
    document: &'p gltf::Document,
    path: &'p Path,
    base: PathBuf,
    buffers: Vec<Vec<u8>>,
}

impl GltfFile<'_> {
    /// Every primitive of the default scene with its node's world transform.
    fn primitives<'d>(
        &self,
        document: &'d gltf::Document,
    ) -> Result<Vec<(gltf::Primitive<'d>, Mat4)>> {
        let scene = document
            .default_scene()
            .or_else(|| document.scenes().next())
            .ok_or_else(|| Error::file(self.path, "has no scene to draw"))?;
        // glTF nodes form trees: a node reached twice is a cycle or a shared child, and
        // drawing it again per path would make the work exponential in the nesting.
        let mut visited = vec![false; document.nodes().count()];
        let mut stack: Vec<_> = scene.nodes().map(|n| (n, Mat4::IDENTITY)).collect();
        let mut found = Vec::new();
        while let Some((node, parent)) = stack.pop() {
            if std::mem::replace(&mut visited[node.index()], true) {
                return Err(Error::file(
                    self.path,
                    format!(
                        "node {} is reached twice: the node hierarchy has a cycle or a shared child",
                        node.index()
                    ),
                ));
            }
            let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
            if let Some(mesh) = node.mesh() {
                found.extend(mesh.primitives().map(|p| (p, world)));
            }
            stack.extend(node.children().map(|c| (c, world)));
        }
        Ok(found)
    }

    /// Adds one primitive's triangles (points and lines are skipped).
    fn append_primitive(
        &self,
        geometry: &mut Geometry,
        primitive: &gltf::Primitive,
        transform: Mat4,
    ) -> Result<()> {
        let what = format!("primitive {}", primitive.index());
        let set = primitive
            .material()
            .pbr_metallic_roughness()
            .base_color_texture()
            .map_or(0, |info| info.tex_coord());
        self.check_accessors(&what, primitive, set)?;
        // The counts are checked against the buffers (or, for sparse accessors without a
        // view, bounded here) before the readers allocate them.
        let vertices = primitive.get(&Semantic::Positions).map_or(0, |a| a.count());
        let indices = primitive.indices().map_or(vertices, |a| a.count());
        geometry.check_room(self.path, &what, vertices, indices)?;
        let reader = primitive.reader(|b| self.buffers.get(b.index()).map(|d| &d[..]));
        let positions: Vec<[f32; 3]> = reader
            .read_positions()
            .ok_or_else(|| Error::file(self.path, format!("{what} has no readable POSITION")))?
            .map(|p| transform.transform_point3(Vec3::from(p)).to_array())
            .collect();
        let uvs: Vec<[f32; 2]> = reader
            .read_tex_coords(set)
            .ok_or_else(|| {
                Error::file(
                    self.path,
                    format!("{what} has no texture coordinates (TEXCOORD_{set})"),
                )
            })?
            .into_f32()
            .collect();
        let indices: Vec<u32> = match reader.read_indices() {
            Some(i) => i.into_u32().collect(),
            None => (0..positions.len() as u32).collect(),
        };
        let Some(triangles) = triangles(primitive.mode(), &indices) else {
            return Ok(());
        };
        geometry.append(self.path, &what, &positions, &uvs, &triangles)
    }

    /// Checks the type, count and stride of the accessors a primitive is read through (the
    /// gltf crate's readers assume them: they would misread, or panic on a stride shorter
    /// than an element).
    fn check_accessors(&self, what: &str, primitive: &gltf::Primitive, set: u32) -> Result<()> {
        use gltf::accessor::{DataType as T, Dimensions as D};
        let checks = [
            (
                "POSITION".to_string(),
                primitive.get(&Semantic::Positions),
                D::Vec3,
                &[T::F32][..],
            ),
            (
                format!("TEXCOORD_{set}"),
                primitive.get(&Semantic::TexCoords(set)),
                D::Vec2,
                &[T::F32, T::U8, T::U16][..],
            ),
            (
                "indices".to_string(),
                primitive.indices(),
                D::Scalar,
                &[T::U8, T::U16, T::U32][..],
            ),
        ];
        for (name, accessor, dimensions, types) in checks {
            let Some(a) = accessor else { continue };
            let bad = |m: String| {
                Error::file(
                    self.path,
                    format!("{what}: {name} accessor {}: {m}", a.index()),
                )
            };
            if a.count() == 0 {
                return Err(bad("no elements".into()));
            }
            if a.dimensions() != dimensions || !types.contains(&a.data_type()) {
                return Err(bad(format!(
                    "{:?} of {:?}, expected {dimensions:?} of {types:?}",
                    a.dimensions(),
                    a.data_type()
                )));
            }
            let stride = a.view().and_then(|v| v.stride());
            if let Some(st) = stride.filter(|&st| st < a.size()) {
                return Err(bad(format!(
                    "byte stride {st} smaller than its {}-byte elements",
                    a.size()
                )));
            }
            if let Some(view) = a.view() {
                self.check_range(&view, a.offset(), a.count(), a.size())
                    .map_err(bad)?;
            } else if a.sparse().is_none() {
                return Err(bad("no buffer view".into()));
            }
            if let Some(sparse) = a.sparse() {
                if sparse.count() == 0 || sparse.count() > a.count() {
                    return Err(bad(format!(
                        "{} sparse elements of {}",
                        sparse.count(),
                        a.count()
                    )));
                }
                let (indices, values) = (sparse.indices(), sparse.values());
                self.check_range(
                    &indices.view(),
                    indices.offset(),
                    sparse.count(),
                    indices.index_type().size(),
                )
                .map_err(|m| bad(format!("sparse indices: {m}")))?;
                self.check_range(&values.view(), values.offset(), sparse.count(), a.size())
                    .map_err(|m| bad(format!("sparse values: {m}")))?;
            }
        }
        Ok(())
    }

    /// Checks that `count` elements of `size` bytes from `offset` (at the view's stride)
    /// lie inside the buffer view, and the view inside its buffer's data.
    fn check_range(
        &self,
        view: &gltf::buffer::View,
        offset: usize,
        count: usize,
        size: usize,
    ) -> std::result::Result<(), String> {
        let stride = view.stride().unwrap_or(size);
        let end = count
            .checked_sub(1)
            .and_then(|n| n.checked_mul(stride))
            .and_then(|n| n.checked_add(offset))
            .and_then(|n| n.checked_add(size));
        if end.is_none_or(|end| end > view.length()) {
            return Err(format!(
                "{count} elements of {size} bytes from byte {offset} (stride {stride}) do not fit \
                 buffer view {} of {} bytes",
                view.index(),
                view.length()
            ));
        }
        self.view_bytes(view)?;
        Ok(())
    }

    /// The bytes of a buffer view.
    fn view_bytes(&self, view: &gltf::buffer::View) -> std::result::Result<&[u8], String> {
        view.offset()
            .checked_add(view.length())
            .and_then(|end| {
                self.buffers
                    .get(view.buffer().index())?
                    .get(view.offset()..end)
            })
            .ok_or_else(|| {
                format!(
                    "buffer view {} (bytes {} to {} of buffer {}) out of range",
                    view.index(),
                    view.offset(),
                    view.offset().saturating_add(view.length()),
                    view.buffer().index()
                )
            })
    }

    /// Decodes a texture's image: an external file, a buffer view (GLB) or a data URI.
    fn texture(&self, texture: gltf::Texture, color_space: ColorSpace) -> Result<Texture> {
        let image = texture.source();
        let what = format!("image {}", image.index());
        let bad = |m: &dyn std::fmt::Display| Error::file(self.path, format!("{what}: {m}"));
        // From the JSON: `Image::source` panics on an image with neither a uri nor a
        // bufferView, or a bufferView without a mimeType (the gltf crate's validation lets
        // both through). The image's own bytes tell its format.
        let json = &self.document.as_json().images[image.index()];
        match (&json.buffer_view, &json.uri) {
            (Some(view), _) => {
                let view = self
                    .document
                    .views()
                    .nth(view.value())
                    .ok_or_else(|| bad(&"no such buffer view"))?;
                let bytes = self.view_bytes(&view).map_err(|m| bad(&m))?;
                self.decode(&what, bytes, color_space)
            }
            (None, Some(uri)) => match resolve_uri(&self.base, uri) {
                Ok(Resolved::File(file)) => load_texture(self.files, &file, color_space),
                Ok(Resolved::Data(bytes)) => self.decode(&what, &bytes, color_space),
                Err(m) => Err(bad(&m)),
            },
            (None, None) => Err(bad(&"has neither a uri nor a bufferView")),
        }
    }

    /// Decodes an image held in the file (a buffer view or a data URI).
    fn decode(&self, what: &str, bytes: &[u8], color_space: ColorSpace) -> Result<Texture> {
        Texture::decode(
            bytes,
            self.path,
            color_space,
            DownsampleFilter::Box,
            TextureLimits::default(),
        )
        .map_err(|e| match e {
            Error::File { message, .. } => Error::file(self.path, format!("{what}: {message}")),
            e => Error::file(self.path, format!("{what}: {e}")),
        })
    }
}

/// What a URI of the file names.
enum Resolved {
    /// A file (relative URIs are relative to the glTF file's folder).
    File(PathBuf),
    /// The bytes of a base64 data URI.
    Data(Vec<u8>),
}

/// Resolves a buffer's or image's URI: a relative reference (percent-decoded), a
/// `file://` URI, or a base64 `data:` URI (decoded: its bytes are three quarters of its
/// text).
fn resolve_uri(base: &Path, uri: &str) -> std::result::Result<Resolved, String> {
    if let Some(data) = uri.strip_prefix("data:") {
        let (header, payload) = data
            .split_once(',')
            .ok_or_else(|| "data URI without a ','".to_string())?;
        if !header.ends_with(";base64") {
            return Err("only base64 data URIs are supported".into());
        }
        return base64_decode(payload)
            .map(Resolved::Data)
            .ok_or_else(|| "malformed base64 in data URI".into());
    }
    if let Some(path) = uri.strip_prefix("file://") {
        return Ok(Resolved::File(PathBuf::from(path)));
    }
    if uri.contains(':') {
        return Err(format!("unsupported URI '{uri}'"));
    }
    let decoded = percent_decode(uri).ok_or_else(|| format!("malformed URI '{uri}'"))?;
    Ok(Resolved::File(base.join(decoded)))
}

/// Decodes standard base64 (padding optional, no whitespace); `None` on any other byte.
fn base64_decode(text: &str) -> Option<Vec<u8>> {
    let text = text.trim_end_matches('=').as_bytes();
    let mut out = Vec::with_capacity(text.len() / 4 * 3 + 3);
    let (mut acc, mut bits) = (0u32, 0u32);
    for &c in text {
        let v = match c {
            b'A'..=b'Z' => c - b'A',
            b'a'..=b'z' => c - b'a' + 26,
            b'0'..=b'9' => c - b'0' + 52,
            b'+' => 62,
            b'/' => 63,
            _ => return None,
        };
        acc = (acc << 6) | v as u32;
        bits += 6;
        if bits >= 8 {
            bits -= 8;
            out.push((acc >> bits) as u8);
            acc &= (1 << bits) - 1;
        }
    }
    Some(out)
}

/// Loads the buffers: the GLB's binary chunk, files (errors name them) or data URIs.
/// Each must hold at least its `byteLength` bytes; it is padded to a multiple of 4, as the
/// gltf crate's import does.
fn load_buffers(
    files: &dyn Files,
    path: &Path,
    base: &Path,
    document: &gltf::Document,
    mut blob: Option<Vec<u8>>,
) -> Result<Vec<Vec<u8>>> {
    let mut buffers = Vec::new();
    for buffer in document.buffers() {
        let i = buffer.index();
        let bad = |m: &dyn std::fmt::Display| Error::file(path, format!("buffer {i}: {m}"));
        let mut data = match buffer.source() {
            gltf::buffer::Source::Bin => blob
                .take()
                .ok_or_else(|| bad(&"no binary chunk to hold it"))?,
            gltf::buffer::Source::Uri(uri) => match resolve_uri(base, uri).map_err(|m| bad(&m))? {
                Resolved::Data(bytes) => bytes,
                Resolved::File(file) => files.read(&file).map_err(|e| {
                    Error::file(
                        &file,
                        format!("cannot read buffer {i} of {}: {e}", path.display()),
                    )
                })?,
            },
        };
        if data.len() < buffer.length() {
            return Err(bad(&format!(
                "{} bytes, fewer than its byteLength {}",
                data.len(),
                buffer.length()
            )));
        }
        while data.len() % 4 != 0 {
            data.push(0);
        }
        buffers.push(data);
    }
    Ok(buffers)
}

/// Triangles of a primitive's index list, or `None` for points and lines.
fn triangles(mode: Mode, indices: &[u32]) -> Option<Vec<[u32; 3]>> {
    let n = indices.len();
    let tris = match mode {
        Mode::Triangles => indices
            .chunks_exact(3)
            .map(|t| [t[0], t[1], t[2]])
            .collect(),
        // Every other strip triangle swaps two vertices to keep the winding.
        Mode::TriangleStrip => (0..n.saturating_sub(2))
            .map(|i| match i % 2 {
                0 => [indices[i], indices[i + 1], indices[i + 2]],
                _ => [indices[i + 1], indices[i], indices[i + 2]],
            })
            .collect(),
        Mode::TriangleFan => (1..n.saturating_sub(1))
            .map(|i| [indices[0], indices[i], indices[i + 1]])
            .collect(),
        Mode::Points | Mode::Lines | Mode::LineLoop | Mode::LineStrip => return None,
    };
    Some(tris)
}

/// glTF sampler state as ours.
fn sampler_of(s: &gltf::texture::Sampler) -> SamplerDescriptor {
    let mut d = SamplerDescriptor {
        address_mode_u: address_mode(s.wrap_s()),
        address_mode_v: address_mode(s.wrap_t()),
        ..SamplerDescriptor::default()
    };
    if let Some(mag) = s.mag_filter() {
        d.mag_filter = match mag {
            MagFilter::Nearest => FilterMode::Nearest,
            MagFilter::Linear => FilterMode::Linear,
        };
    }
    if let Some(min) = s.min_filter() {
        (d.min_filter, d.mipmap_filter) = min_filter(min);
    }
    d
}

/// glTF wrap mode as our address mode.
fn address_mode(w: WrappingMode) -> AddressMode {
    match w {
        WrappingMode::Repeat => AddressMode::Repeat,
        WrappingMode::MirroredRepeat => AddressMode::MirrorRepeat,
        WrappingMode::ClampToEdge => AddressMode::ClampToEdge,
    }
}

/// glTF (OpenGL) minification filter as within-level filter and mipmap filter.
fn min_filter(m: MinFilter) -> (FilterMode, MipmapFilter) {
    use FilterMode::{Linear as L, Nearest as N};
    match m {
        MinFilter::Nearest => (N, MipmapFilter::None),
        MinFilter::Linear => (L, MipmapFilter::None),
        MinFilter::NearestMipmapNearest => (N, MipmapFilter::Nearest),
        MinFilter::LinearMipmapNearest => (L, MipmapFilter::Nearest),
        MinFilter::NearestMipmapLinear => (N, MipmapFilter::Linear),
        MinFilter::LinearMipmapLinear => (L, MipmapFilter::Linear),
    }
}

/// Decodes %XX escapes of a relative URI; `None` when they are malformed or not UTF-8.
fn percent_decode(uri: &str) -> Option<String> {
    let bytes = uri.as_bytes();
    let mut out = Vec::with_capacity(bytes.len());
    let mut i = 0;
    while i < bytes.len() {
        if bytes[i] == b'%' {
            let hex = std::str::from_utf8(bytes.get(i + 1..i + 3)?).ok()?;
            out.push(u8::from_str_radix(hex, 16).ok()?);
            i += 3;
        } else {
            out.push(bytes[i]);
            i += 1;
        }
    }
    String::from_utf8(out).ok()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn percent_decoding() {
        assert_eq!(percent_decode("a%20b.png").as_deref(), Some("a b.png"));
        assert_eq!(percent_decode("plain.bin").as_deref(), Some("plain.bin"));
        assert_eq!(percent_decode("bad%2"), None);
        assert_eq!(percent_decode("bad%FF"), None); // not UTF-8
    }

    #[test]
    fn base64_decoding() {
        assert_eq!(base64_decode("aGVsbG8=").as_deref(), Some(&b"hello"[..]));
        assert_eq!(base64_decode("aGVsbG8").as_deref(), Some(&b"hello"[..]));
        assert_eq!(base64_decode("").as_deref(), Some(&b""[..]));
        assert_eq!(
            base64_decode("+/+/").as_deref(),
            Some(&[0xfb, 0xff, 0xbf][..])
        );
        assert_eq!(base64_decode("a b"), None);
    }

    #[test]
    fn strips_and_fans_keep_winding() {
        let strip = triangles(Mode::TriangleStrip, &[0, 1, 2, 3]).unwrap();
        assert_eq!(strip, vec![[0, 1, 2], [2, 1, 3]]);
        let fan = triangles(Mode::TriangleFan, &[0, 1, 2, 3]).unwrap();
        assert_eq!(fan, vec![[0, 1, 2], [0, 2, 3]]);
        assert!(triangles(Mode::Lines, &[0, 1]).is_none());
    }

    #[test]
    fn min_filters_map_to_mip_modes() {
        assert_eq!(
            min_filter(MinFilter::NearestMipmapLinear),
            (FilterMode::Nearest, MipmapFilter::Linear)
        );
        assert_eq!(
            min_filter(MinFilter::Linear),
            (FilterMode::Linear, MipmapFilter::None)
        );
    }
}
