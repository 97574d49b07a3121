//! glTF 2.0 (.gltf with its buffers and images, or one .glb) meshes with their base
//! colour texture and its sampler.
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

use std::io::Cursor;
use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Mat4, Vec3};
use gltf::mesh::Mode;
use gltf::texture::{MagFilter, MinFilter, WrappingMode};
use gltf::Semantic;

use super::mesh_file::Geometry;
use super::render::Scene;
use crate::color::ColorSpace;
use crate::sampler::{AddressMode, FilterMode, MipmapFilter, SamplerDescriptor};
use crate::texture::{DownsampleFilter, Texture, TextureLimits, DEFAULT_MAX_TEXTURE_SIDE};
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
    load_gltf_with(path, color_space, None)
}

/// [`load_gltf`] with the texture given: then the file need not have one.
pub(crate) fn load_gltf_with(
    path: &Path,
    color_space: ColorSpace,
    texture: Option<Arc<Texture>>,
) -> Result<GltfScene> {
    let gltf::Gltf { document, blob } = gltf::Gltf::open(path).map_err(|e| match e {
        gltf::Error::Io(e) => Error::file(path, format!("cannot open glTF file: {e}")),
        e => Error::file(path, format!("not a valid glTF file: {e}")),
    })?;
    let base = path.parent().unwrap_or(Path::new("")).to_path_buf();
    let file = GltfFile {
        path,
        buffers: load_buffers(path, &base, &document, blob)?,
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
    let mut geometry = Geometry::default();
    for (primitive, transform) in &primitives {
        file.append_primitive(&mut geometry, primitive, *transform)?;
    }
    let address_modes = (sampler.address_mode_u, sampler.address_mode_v);
    let scene = geometry.into_scene(path, texture, address_modes)?;
    Ok(GltfScene { scene, sampler })
}

/// A parsed file with its buffers loaded.
struct GltfFile<'p> {
    path: &'p Path,
    base: PathBuf,
    buffers: Vec<gltf::buffer::Data>,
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
        let max_depth = document.nodes().count();
        let mut stack: Vec<_> = scene.nodes().map(|n| (n, Mat4::IDENTITY, 0)).collect();
        let mut found = Vec::new();
        while let Some((node, parent, depth)) = stack.pop() {
            if depth > max_depth {
                return Err(Error::file(self.path, "the node hierarchy has a cycle"));
            }
            let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
            if let Some(mesh) = node.mesh() {
                found.extend(mesh.primitives().map(|p| (p, world)));
            }
            stack.extend(node.children().map(|c| (c, world, depth + 1)));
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
        let reader = primitive.reader(|b| self.buffers.get(b.index()).map(|d| &d.0[..]));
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
        }
        Ok(())
    }

    /// Decodes a texture's image: an external file, a buffer view (GLB) or a data URI.
    fn texture(&self, texture: gltf::Texture, color_space: ColorSpace) -> Result<Texture> {
        let image = texture.source();
        let what = format!("image {}", image.index());
        match image.source() {
            gltf::image::Source::Uri { uri, .. } if !uri.contains(':') => {
                let file = self.base.join(percent_decode(uri).ok_or_else(|| {
                    Error::file(self.path, format!("{what}: malformed URI '{uri}'"))
                })?);
                Texture::load(
                    &file,
                    color_space,
                    DownsampleFilter::Box,
                    TextureLimits::default(),
                )
            }
            gltf::image::Source::View { view, .. } => {
                let bytes = self
                    .buffers
                    .get(view.buffer().index())
                    .and_then(|b| b.0.get(view.offset()..view.offset() + view.length()))
                    .ok_or_else(|| {
                        Error::file(self.path, format!("{what}: buffer view out of range"))
                    })?;
                self.decode(&what, bytes, color_space)
            }
            source => {
                let data = gltf::image::Data::from_source(source, Some(&self.base), &self.buffers)
                    .map_err(|e| Error::file(self.path, format!("{what}: {e}")))?;
                let rgba = rgba_of(data)
                    .ok_or_else(|| Error::file(self.path, format!("{what}: unsupported format")))?;
                self.check_side(&what, rgba.width(), rgba.height())?;
                Texture::from_rgba8(&rgba, color_space).map_err(|e| Error::file(self.path, e))
            }
        }
    }

    /// Decodes an image held in a buffer.
    fn decode(&self, what: &str, bytes: &[u8], color_space: ColorSpace) -> Result<Texture> {
        let bad = |e: &dyn std::fmt::Display| Error::file(self.path, format!("{what}: {e}"));
        let reader = || {
            image::ImageReader::new(Cursor::new(bytes))
                .with_guessed_format()
                .map_err(|e| bad(&e))
        };
        let (w, h) = reader()?.into_dimensions().map_err(|e| bad(&e))?;
        self.check_side(what, w, h)?;
        let img = reader()?.decode().map_err(|e| bad(&e))?;
        Texture::from_rgba8(&img.to_rgba8(), color_space).map_err(|e| bad(&e))
    }

    /// The texture size limit of [`TextureLimits::default`].
    fn check_side(&self, what: &str, w: u32, h: u32) -> Result<()> {
        if w > DEFAULT_MAX_TEXTURE_SIDE || h > DEFAULT_MAX_TEXTURE_SIDE {
            return Err(Error::file(
                self.path,
                format!(
                    "{what} is {w}x{h}, above the limit of {DEFAULT_MAX_TEXTURE_SIDE} per side"
                ),
            ));
        }
        Ok(())
    }
}

/// Loads the buffers, first checking that external buffer files exist so the error can
/// name them (the gltf crate's own message does not).
fn load_buffers(
    path: &Path,
    base: &Path,
    document: &gltf::Document,
    blob: Option<Vec<u8>>,
) -> Result<Vec<gltf::buffer::Data>> {
    for buffer in document.buffers() {
        if let gltf::buffer::Source::Uri(uri) = buffer.source() {
            if uri.contains(':') {
                continue; // data: or file: URIs, read by the gltf crate
            }
            let decoded = percent_decode(uri).ok_or_else(|| {
                Error::file(
                    path,
                    format!("buffer {}: malformed URI '{uri}'", buffer.index()),
                )
            })?;
            let file = base.join(decoded);
            if let Err(e) = std::fs::metadata(&file) {
                return Err(Error::file(
                    &file,
                    format!(
                        "cannot read buffer {} of {}: {e}",
                        buffer.index(),
                        path.display()
                    ),
                ));
            }
        }
    }
    gltf::import_buffers(document, Some(base), blob)
        .map_err(|e| Error::file(path, format!("cannot load buffers: {e}")))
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

/// 8-bit image data decoded by the gltf crate as RGBA8 (`None` for 16-bit and float).
fn rgba_of(data: gltf::image::Data) -> Option<image::RgbaImage> {
    use gltf::image::Format;
    let (w, h, px) = (data.width, data.height, data.pixels);
    let img: image::DynamicImage = match data.format {
        Format::R8 => image::GrayImage::from_raw(w, h, px)?.into(),
        Format::R8G8 => image::GrayAlphaImage::from_raw(w, h, px)?.into(),
        Format::R8G8B8 => image::RgbImage::from_raw(w, h, px)?.into(),
        Format::R8G8B8A8 => image::RgbaImage::from_raw(w, h, px)?.into(),
        _ => return None,
    };
    Some(img.to_rgba8())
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
