//! Scenes: geometry with texture coordinates, a camera, a texture, a clear colour; the
//! built-in scenes of DESIGN.md; and rendering a scene with a chosen filter and view.

mod builtin;
mod file;
mod gltf_file;
mod mesh_file;
mod obj;

use std::sync::Arc;

use glam::{Mat4, Quat, Vec3, Vec4};

use crate::color::{rgba8_to_linear, ColorSpace};
use crate::framebuffer::{PixelFilter, RenderedImage};
use crate::mesh::Mesh;
use crate::pipeline::{
    Derivatives, DrawState, Fragment, Frame, Program, QuadFragment, RenderSettings, VertexInput,
};
use crate::sampler::nearest_level;
use crate::sampler::{self, AddressMode, Footprint, Sample, SamplerDescriptor};
use crate::texture::Texture;
use crate::viz::{level_color, level_color_continuous};
use crate::{Error, Result};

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

/// A perspective camera with gluLookAt / gluPerspective conventions.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub eye: Vec3,
    /// Point looked at.
    pub target: Vec3,
    /// Up direction (need not be orthogonal to the view direction).
    pub up: Vec3,
    /// Vertical field of view in degrees.
    pub fov_y_degrees: f32,
    /// Near plane distance.
    pub near: f32,
    /// Far plane distance.
    pub far: f32,
}

impl Camera {
    /// Checks that the camera defines a view: eye differs from target, up is not along the
    /// view direction, the field of view is in (0, 180), 0 < near < far.
    pub fn validate(&self) -> Result<()> {
        let dir = self.target - self.eye;
        if !dir.is_finite() || dir.length() < 1e-9 {
            return Err(Error::invalid(format!(
                "camera eye {} equals target {}: no view direction",
                self.eye, self.target
            )));
        }
        if dir.normalize().cross(self.up).length() < 1e-6 {
            return Err(Error::invalid(format!(
                "camera up {} is parallel to the view direction",
                self.up
            )));
        }
        if !(self.fov_y_degrees > 0.0 && self.fov_y_degrees < 180.0) {
            return Err(Error::invalid(format!(
                "field of view {} degrees out of range (0, 180)",
                self.fov_y_degrees
            )));
        }
        if !(self.near > 0.0 && self.far > self.near) {
            return Err(Error::invalid(format!(
                "near {} and far {} must satisfy 0 < near < far",
                self.near, self.far
            )));
        }
        Ok(())
    }

    /// projection * view for an image of the given aspect (width / height).
    pub fn view_projection(&self, aspect: f32) -> Mat4 {
        perspective(self.fov_y_degrees, aspect, self.near, self.far)
            * look_at(self.eye, self.target, self.up)
    }

    /// This camera turned by `degrees` about its view axis (counter-clockwise as seen).
    pub fn rolled(mut self, degrees: f32) -> Self {
        let axis = (self.target - self.eye).normalize();
        self.up = Quat::from_axis_angle(axis, -degrees.to_radians()) * self.up;
        self
    }
}

/// gluPerspective: right-handed eye space looking down -z, NDC depth in [-1, 1].
pub fn perspective(fov_y_degrees: f32, aspect: f32, near: f32, far: f32) -> Mat4 {
    let f = 1.0 / (fov_y_degrees.to_radians() * 0.5).tan();
    Mat4::from_cols(
        Vec4::new(f / aspect, 0.0, 0.0, 0.0),
        Vec4::new(0.0, f, 0.0, 0.0),
        Vec4::new(0.0, 0.0, (far + near) / (near - far), -1.0),
        Vec4::new(0.0, 0.0, 2.0 * far * near / (near - far), 0.0),
    )
}

/// gluLookAt: the eye at the origin looking down -z, `up` projected to +y.
pub fn look_at(eye: Vec3, target: Vec3, up: Vec3) -> Mat4 {
    let f = (target - eye).normalize();
    let s = f.cross(up).normalize();
    let u = s.cross(f);
    Mat4::from_cols(
        Vec4::new(s.x, u.x, -f.x, 0.0),
        Vec4::new(s.y, u.y, -f.y, 0.0),
        Vec4::new(s.z, u.z, -f.z, 0.0),
        Vec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    )
}

/// How a scene's positions become clip coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Through a perspective camera.
    Camera(Camera),
    /// Positions are clip coordinates already (the homework's shape).
    Clip,
}

/// A textured scene: attribute 0 holds positions, attribute 1 texture coordinates (glTF
/// convention: v down).
#[derive(Clone)]
pub struct Scene {
    /// Name for reports.
    pub name: String,
    /// The geometry.
    pub mesh: Arc<Mesh>,
    /// The camera or clip-space geometry.
    pub projection: Projection,
    /// Clear colour as 8-bit RGBA (decoded with the texture's colour space).
    pub clear_color: [u8; 4],
    /// The texture.
    pub texture: Arc<Texture>,
    /// Address modes (u, v) of the scene's sampler.
    pub address_modes: (AddressMode, AddressMode),
    /// Size used when none is given.
    pub default_size: (u32, u32),
}

/// What a render writes per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum View {
    /// The filtered texture.
    #[default]
    Color,
    /// The rounded mip level, one colour per level.
    MipLevel,
    /// The continuous mip level, blended level colours.
    MipLevelContinuous,
    /// Texels fetched per pixel (the colour render; the caller maps its cost).
    Cost,
    /// The geometry in one constant colour (the homework's `fs_constant`); no texturing.
    Flat,
}

impl std::str::FromStr for View {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "color" | "colour" => Ok(View::Color),
            "mip-level" => Ok(View::MipLevel),
            "mip-level-continuous" => Ok(View::MipLevelContinuous),
            "cost" => Ok(View::Cost),
            "flat" => Ok(View::Flat),
            other => Err(Error::invalid(format!(
                "unknown view '{other}' (expected color, mip-level, mip-level-continuous, cost or flat)"
            ))),
        }
    }
}

/// The colour of [`View::Flat`] (linear RGBA).
const FLAT_COLOR: Vec4 = Vec4::new(0.0, 0.3, 1.0, 1.0);

/// The scenes' program: `vs_texture_transform` and `fs_texture` (or a mip-level view) of
/// the starter API, with the uniforms resolved once instead of looked up by name per
/// fragment.
struct TexturedProgram {
    transform: Mat4,
    texture: Arc<Texture>,
    sampler: SamplerDescriptor,
    view: View,
}

impl Program for TexturedProgram {
    fn varying_count(&self) -> usize {
        2
    }

    fn vertex(&self, input: &VertexInput<'_>, varyings: &mut [f32]) -> Vec4 {
        let uv = input.attribute(1);
        varyings[0] = uv.x;
        varyings[1] = uv.y;
        self.transform * input.attribute(0)
    }

    fn fragment(&self, fragment: &mut Fragment<'_>) -> Vec4 {
        if self.view == View::Flat {
            return FLAT_COLOR;
        }
        let s = fragment.sample(&self.texture, &self.sampler, fragment.grad2(0));
        self.view_color(&s)
    }

    fn fragment_quad(&self, quad: &mut QuadFragment<'_>) -> [Vec4; 4] {
        if self.view == View::Flat {
            return [FLAT_COLOR; 4];
        }
        let footprints = sampler::lanes(|l| {
            let uv = quad.grad2(l, 0);
            Footprint {
                uv: uv.value,
                duv_dx: uv.ddx,
                duv_dy: uv.ddy,
            }
        });
        let samples = sampler::sample_quad(&self.texture, &self.sampler, &footprints, quad.mask);
        let mut out = [Vec4::ZERO; 4];
        for l in quad.lanes() {
            quad.add_texels(l, samples[l].texels);
            out[l] = self.view_color(&samples[l]);
        }
        out
    }
}

impl TexturedProgram {
    /// What the view shows for a lookup's result.
    #[inline(always)]
    fn view_color(&self, s: &Sample) -> Vec4 {
        match self.view {
            View::Color | View::Cost => s.color,
            View::MipLevel => level_color(nearest_level(s.lod, usize::MAX)),
            View::MipLevelContinuous => level_color_continuous(s.lod),
            View::Flat => FLAT_COLOR,
        }
    }
}

/// How to render a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Filter settings (address modes come from the scene).
    pub sampler: SamplerDescriptor,
    /// Samples per pixel.
    pub samples_per_pixel: u32,
    /// Resolve filter.
    pub pixel_filter: PixelFilter,
    /// Derivative mode.
    pub derivatives: Derivatives,
    /// Sample pattern seed.
    pub seed: u64,
    /// What to write.
    pub view: View,
}

impl RenderOptions {
    /// One sample per pixel, box resolve, quad derivatives, colour view.
    pub fn new(width: u32, height: u32, sampler: SamplerDescriptor) -> Self {
        RenderOptions {
            width,
            height,
            sampler,
            samples_per_pixel: 1,
            pixel_filter: PixelFilter::Box,
            derivatives: Derivatives::Quad,
            seed: 0,
            view: View::Color,
        }
    }
}

impl Scene {
    /// The frame that renders this scene with `opts` (not yet rendered).
    pub fn frame(&self, opts: &RenderOptions) -> Result<Frame> {
        self.frame_with(opts, |program| Arc::new(program))
    }

    /// [`Scene::frame`] with the scenes' program handed to `wrap` (tests shade it other
    /// ways).
    fn frame_with(
        &self,
        opts: &RenderOptions,
        wrap: impl FnOnce(TexturedProgram) -> Arc<dyn Program>,
    ) -> Result<Frame> {
        opts.sampler.validate()?;
        let settings = RenderSettings {
            width: opts.width,
            height: opts.height,
            samples_per_pixel: opts.samples_per_pixel,
            pixel_filter: opts.pixel_filter,
            derivatives: opts.derivatives,
            seed: opts.seed,
        };
        let mut frame = Frame::new(settings)?;
        let transform = match self.projection {
            Projection::Camera(c) => {
                c.validate()?;
                c.view_projection(opts.width as f32 / opts.height as f32)
            }
            Projection::Clip => Mat4::IDENTITY,
        };
        let program = TexturedProgram {
            transform,
            texture: self.texture.clone(),
            sampler: SamplerDescriptor {
                address_mode_u: self.address_modes.0,
                address_mode_v: self.address_modes.1,
                ..opts.sampler
            },
            view: opts.view,
        };
        frame.clear(self.clear_color_linear());
        let state = DrawState {
            depth_test: true,
            ..DrawState::default()
        };
        frame.draw(self.mesh.clone(), wrap(program), state)?;
        Ok(frame)
    }

    /// Renders the scene.
    pub fn render(&self, opts: &RenderOptions) -> Result<RenderedImage> {
        Ok(self.frame(opts)?.render())
    }

    /// The clear colour in the renderer's numbers.
    pub fn clear_color_linear(&self) -> Vec4 {
        rgba8_to_linear(self.clear_color, self.texture.color_space())
    }

    /// The colour space renders of this scene are written in (the texture's).
    pub fn color_space(&self) -> ColorSpace {
        self.texture.color_space()
    }

    /// Replaces the texture.
    pub fn with_texture(mut self, texture: Texture) -> Self {
        self.texture = Arc::new(texture);
        self
    }

    /// Replaces the camera (no effect on clip-space scenes).
    pub fn with_camera(mut self, camera: Camera) -> Self {
        if let Projection::Camera(_) = self.projection {
            self.projection = Projection::Camera(camera);
        }
        self
    }

    /// The camera, if the scene has one.
    pub fn camera(&self) -> Option<Camera> {
        match self.projection {
            Projection::Camera(c) => Some(c),
            Projection::Clip => None,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::Filter;

    /// The scenes' program shaded fragment by fragment: the trait's default
    /// `fragment_quad`, which calls `fragment` per lane.
    struct PerFragment(TexturedProgram);

    impl Program for PerFragment {
        fn varying_count(&self) -> usize {
            self.0.varying_count()
        }
        fn vertex(&self, input: &VertexInput<'_>, varyings: &mut [f32]) -> Vec4 {
            self.0.vertex(input, varyings)
        }
        fn fragment(&self, fragment: &mut Fragment<'_>) -> Vec4 {
            self.0.fragment(fragment)
        }
    }

    #[test]
    fn quad_shading_equals_fragment_by_fragment_shading() {
        // `TexturedProgram::fragment_quad` (four lookups together) must give exactly the
        // image and the texel counts of its own `fragment` run lane by lane.
        let scene = builtin::builtin("tunnel", ColorSpace::Srgb).unwrap();
        for derivatives in [Derivatives::Quad, Derivatives::Analytic] {
            for (filter, view) in [
                (Filter::Trilinear, View::Color),
                (Filter::Bilinear, View::Color),
                (Filter::Anisotropic(16), View::Color),
                (Filter::Ewa(16), View::Color),
                (Filter::Trilinear, View::MipLevelContinuous),
            ] {
                let opts = RenderOptions {
                    derivatives,
                    view,
                    ..RenderOptions::new(67, 45, filter.sampler())
                };
                let quads = scene.frame(&opts).unwrap().render();
                let lanes = scene
                    .frame_with(&opts, |program| Arc::new(PerFragment(program)))
                    .unwrap()
                    .render();
                assert!(
                    quads == lanes,
                    "{filter:?} {view:?} {derivatives:?}: quad shading differs"
                );
                assert!(quads.texels.iter().any(|&t| t > 0));
            }
        }
    }
}
