//! The starter-code facade: the small OpenGL-like API a graphics course hands out
//! (create a rasterizer, create objects, set vertex attributes and triangle indices,
//! create and use shader programs, set uniforms, clear, draw, save), on top of
//! [`crate::pipeline`].
//!
//! The lecture's homework, complete:
//!
//! ```
//! use glam::Vec4;
//! use texfilter::api::{fs_constant, vs_identity, Rasterizer};
//! let mut r = Rasterizer::new(640, 480, 1)?;
//! let program = r.create_shader_program(vs_identity(), fs_constant());
//! let shape = r.create_object();
//! r.set_vertex_attribs(shape, 0, &[
//!     Vec4::new(-0.8, 0.0, 0.0, 1.0),
//!     Vec4::new(-0.4, -0.8, 0.0, 1.0),
//!     Vec4::new(0.8, 0.8, 0.0, 1.0),
//!     Vec4::new(-0.4, -0.4, 0.0, 1.0),
//! ])?;
//! r.set_triangle_indices(shape, &[[0, 1, 3], [1, 2, 3]])?;
//! r.clear(Vec4::ONE);
//! r.use_shader_program(program)?;
//! r.set_uniform(program, "color", Vec4::new(0.0, 0.6, 1.0, 1.0))?;
//! r.draw_object(shape)?;
//! let image = r.render();
//! assert_eq!(image.pixel(0, 0), Vec4::ONE); // a corner stays clear
//! # Ok::<(), texfilter::Error>(())
//! ```
//!
//! Colours in shaders and uniforms are linear light; [`Rasterizer::save_png`] encodes
//! them to sRGB unless the output colour space is set to linear.

use std::path::Path;
use std::sync::Arc;

use glam::{Mat4, Vec2, Vec3, Vec4};

use crate::color::ColorSpace;
use crate::framebuffer::RenderedImage;
use crate::lanes::per_lane;
use crate::mesh::Mesh;
use crate::pipeline::{DepthFunc, DrawState, Frame, RenderSettings};
use crate::program::{shade_lanes, Fragment, Program, QuadFragment, VertexInput};
use crate::raster::CullMode;
use crate::sampler::{self, Footprint, Sample, SamplerDescriptor};
use crate::texture::Texture;
use crate::viz;
use crate::{Error, Result};

/// A uniform value.
#[derive(Clone, Debug)]
pub enum Uniform {
    /// `float`
    Float(f32),
    /// `vec2`
    Vec2(Vec2),
    /// `vec3`
    Vec3(Vec3),
    /// `vec4`
    Vec4(Vec4),
    /// `mat4`
    Mat4(Mat4),
    /// A texture with its sampler state (`sampler2D`).
    Texture(Arc<Texture>, SamplerDescriptor),
}

macro_rules! uniform_from {
    ($t:ty, $v:ident) => {
        impl From<$t> for Uniform {
            fn from(x: $t) -> Self {
                Uniform::$v(x)
            }
        }
    };
}
uniform_from!(f32, Float);
uniform_from!(Vec2, Vec2);
uniform_from!(Vec3, Vec3);
uniform_from!(Vec4, Vec4);
uniform_from!(Mat4, Mat4);

impl From<(Arc<Texture>, SamplerDescriptor)> for Uniform {
    fn from((t, s): (Arc<Texture>, SamplerDescriptor)) -> Self {
        Uniform::Texture(t, s)
    }
}

impl From<(Texture, SamplerDescriptor)> for Uniform {
    fn from((t, s): (Texture, SamplerDescriptor)) -> Self {
        Uniform::Texture(Arc::new(t), s)
    }
}

/// The uniforms of a program, by name. Reading an unset or mistyped uniform gives the GLSL
/// default (zero, or the identity matrix).
///
/// A program has a handful of uniforms and shaders read them per fragment (the built-in
/// texture shaders once per quad), so they are kept in a short list searched in order:
/// comparing a few short names costs less than hashing one.
#[derive(Clone, Debug, Default)]
pub struct Uniforms(Vec<(String, Uniform)>);

impl Uniforms {
    /// Sets `name`.
    pub fn set(&mut self, name: &str, value: impl Into<Uniform>) {
        let value = value.into();
        match self.0.iter_mut().find(|(n, _)| n == name) {
            Some(slot) => slot.1 = value,
            None => self.0.push((name.to_string(), value)),
        }
    }

    /// The uniform called `name`, if set.
    #[inline]
    pub fn get(&self, name: &str) -> Option<&Uniform> {
        self.0.iter().find(|(n, _)| n == name).map(|(_, u)| u)
    }

    /// A `float` uniform.
    pub fn float(&self, name: &str) -> f32 {
        match self.get(name) {
            Some(Uniform::Float(v)) => *v,
            _ => 0.0,
        }
    }

    /// A `vec4` uniform.
    pub fn vec4(&self, name: &str) -> Vec4 {
        match self.get(name) {
            Some(Uniform::Vec4(v)) => *v,
            Some(Uniform::Vec3(v)) => v.extend(1.0),
            _ => Vec4::ZERO,
        }
    }

    /// A `mat4` uniform.
    pub fn mat4(&self, name: &str) -> Mat4 {
        match self.get(name) {
            Some(Uniform::Mat4(m)) => *m,
            _ => Mat4::IDENTITY,
        }
    }

    /// A texture uniform.
    pub fn texture(&self, name: &str) -> Option<(&Texture, &SamplerDescriptor)> {
        match self.get(name) {
            Some(Uniform::Texture(t, s)) => Some((t, s)),
            _ => None,
        }
    }
}

type VertexFn = dyn Fn(&Uniforms, &VertexInput<'_>, &mut [f32]) -> Vec4 + Send + Sync;
type FragmentFn = dyn Fn(&Uniforms, &mut Fragment<'_>) -> Vec4 + Send + Sync;
type QuadFn = dyn Fn(&Uniforms, &mut QuadFragment<'_>) -> [Vec4; 4] + Send + Sync;

/// A vertex shader: how many varyings it writes and the function.
#[derive(Clone)]
pub struct VertexShader {
    varyings: usize,
    run: Arc<VertexFn>,
}

impl VertexShader {
    /// A vertex shader writing `varyings` floats.
    pub fn new(
        varyings: usize,
        f: impl Fn(&Uniforms, &VertexInput<'_>, &mut [f32]) -> Vec4 + Send + Sync + 'static,
    ) -> Self {
        VertexShader {
            varyings,
            run: Arc::new(f),
        }
    }
}

/// A fragment shader: a function of one fragment, and optionally the same function over a
/// whole 2x2 quad.
///
/// The quad form is what makes the built-in shaders as fast as the scenes' own program:
/// one call per quad instead of per fragment, and texture lookups through
/// [`sampler::sample_quad`] (four lanes side by side). It must compute what the fragment
/// form computes for every lane; the tests compare the two bit for bit.
#[derive(Clone)]
pub struct FragmentShader {
    run: Arc<FragmentFn>,
    quad: Option<Arc<QuadFn>>,
}

impl FragmentShader {
    /// A fragment shader from a function (run once per fragment).
    pub fn new(f: impl Fn(&Uniforms, &mut Fragment<'_>) -> Vec4 + Send + Sync + 'static) -> Self {
        FragmentShader {
            run: Arc::new(f),
            quad: None,
        }
    }

    /// Adds the quad form of the shader: `f` returns the colours of the lanes in
    /// `quad.mask` (others are ignored) and counts their texels with
    /// [`QuadFragment::add_texels`], exactly as the per-fragment function would.
    pub fn with_quad(
        mut self,
        f: impl Fn(&Uniforms, &mut QuadFragment<'_>) -> [Vec4; 4] + Send + Sync + 'static,
    ) -> Self {
        self.quad = Some(Arc::new(f));
        self
    }

    /// Whether the shader has a quad form.
    pub fn has_quad_form(&self) -> bool {
        self.quad.is_some()
    }

    /// This shader without its quad form (every fragment through the per-fragment
    /// function): the slow path, for comparison.
    pub fn per_fragment(mut self) -> Self {
        self.quad = None;
        self
    }
}

/// Position from attribute 0, unchanged.
pub fn vs_identity() -> VertexShader {
    VertexShader::new(0, |_, v, _| v.attribute(0))
}

/// Position from attribute 0, times uniform `transform`.
pub fn vs_transform() -> VertexShader {
    VertexShader::new(0, |u, v, _| u.mat4("transform") * v.attribute(0))
}

/// Position from attribute 0; colour from attribute 1 passed on as varyings 0..4.
pub fn vs_color() -> VertexShader {
    VertexShader::new(4, |_, v, out| {
        out.copy_from_slice(&v.attribute(1).to_array());
        v.attribute(0)
    })
}

/// [`vs_color`] with uniform `transform`.
pub fn vs_color_transform() -> VertexShader {
    VertexShader::new(4, |u, v, out| {
        out.copy_from_slice(&v.attribute(1).to_array());
        u.mat4("transform") * v.attribute(0)
    })
}

/// Position from attribute 0; texture coordinates from attribute 1 as varyings 0..2.
pub fn vs_texture() -> VertexShader {
    VertexShader::new(2, |_, v, out| {
        out.copy_from_slice(&v.attribute(1).truncate().truncate().to_array());
        v.attribute(0)
    })
}

/// [`vs_texture`] with uniform `transform`.
pub fn vs_texture_transform() -> VertexShader {
    VertexShader::new(2, |u, v, out| {
        out.copy_from_slice(&v.attribute(1).truncate().truncate().to_array());
        u.mat4("transform") * v.attribute(0)
    })
}

/// Magenta: what the texture shaders return when `tex` is not set.
const NO_TEXTURE: Vec4 = Vec4::new(1.0, 0.0, 1.0, 1.0);

/// Uniform `color`.
pub fn fs_constant() -> FragmentShader {
    FragmentShader::new(|u, _| u.vec4("color")).with_quad(|u, _| [u.vec4("color"); 4])
}

/// The interpolated colour (varyings 0..4).
pub fn fs_identity() -> FragmentShader {
    FragmentShader::new(|_, f| f.vec4(0)).with_quad(|_, q| {
        let mut out = [Vec4::ZERO; 4];
        for l in q.lanes() {
            out[l] = q.fragment(l).vec4(0);
        }
        out
    })
}

/// Texture uniform `tex` sampled at varyings 0..2 with their derivatives (GLSL
/// `texture(tex, uv)`); magenta when `tex` is not set.
pub fn fs_texture() -> FragmentShader {
    FragmentShader::new(|u, f| match u.texture("tex") {
        Some((t, s)) => f.sample(t, s, f.grad2(0)).color,
        None => NO_TEXTURE,
    })
    .with_quad(|u, q| sample_tex_quad(u, q, |s| s.color))
}

/// The mip level that sampling `tex` uses at each fragment, as a colour: one distinct
/// colour per level ([`viz::level_color`]); `continuous` blends the two levels' colours
/// by the fractional level, as trilinear filtering blends the levels.
pub fn fs_texture_mip_level(continuous: bool) -> FragmentShader {
    let color = move |s: &Sample| {
        if continuous {
            viz::level_color_continuous(s.lod)
        } else {
            // The level a nearest-mip filter would use (halves round down).
            viz::level_color(crate::sampler::nearest_level(s.lod, usize::MAX))
        }
    };
    FragmentShader::new(move |u, f| match u.texture("tex") {
        Some((t, s)) => color(&f.sample(t, s, f.grad2(0))),
        None => NO_TEXTURE,
    })
    .with_quad(move |u, q| sample_tex_quad(u, q, color))
}

/// The quad form of the texture shaders: the four lanes' lookups of `tex` at varyings
/// 0..2 together, each lane's colour `color(sample)`.
#[inline(always)]
fn sample_tex_quad(
    u: &Uniforms,
    q: &mut QuadFragment<'_>,
    color: impl Fn(&Sample) -> Vec4,
) -> [Vec4; 4] {
    let Some((texture, sampler)) = u.texture("tex") else {
        return [NO_TEXTURE; 4];
    };
    let footprints = per_lane!(|l| {
        let uv = q.grad2(l, 0);
        Footprint {
            uv: uv.value,
            duv_dx: uv.ddx,
            duv_dy: uv.ddy,
        }
    });
    let samples = sampler::sample_quad(texture, sampler, &footprints, q.mask);
    let mut out = [Vec4::ZERO; 4];
    for l in q.lanes() {
        q.add_texels(l, samples[l].texels);
        out[l] = color(&samples[l]);
    }
    out
}

/// A vertex shader and a fragment shader with the program's uniforms.
#[derive(Clone)]
pub struct ShaderProgram {
    vertex: VertexShader,
    fragment: FragmentShader,
    uniforms: Uniforms,
}

impl ShaderProgram {
    /// A program with no uniforms set.
    pub fn new(vertex: VertexShader, fragment: FragmentShader) -> Self {
        ShaderProgram {
            vertex,
            fragment,
            uniforms: Uniforms::default(),
        }
    }

    /// Sets a uniform.
    pub fn set_uniform(&mut self, name: &str, value: impl Into<Uniform>) {
        self.uniforms.set(name, value);
    }
}

impl Program for ShaderProgram {
    fn varying_count(&self) -> usize {
        self.vertex.varyings
    }
    fn vertex(&self, input: &VertexInput<'_>, varyings: &mut [f32]) -> Vec4 {
        (self.vertex.run)(&self.uniforms, input, varyings)
    }
    fn fragment(&self, fragment: &mut Fragment<'_>) -> Vec4 {
        (self.fragment.run)(&self.uniforms, fragment)
    }
    fn fragment_quad(&self, quad: &mut QuadFragment<'_>) -> [Vec4; 4] {
        match &self.fragment.quad {
            Some(run) => run(&self.uniforms, quad),
            None => shade_lanes(self, quad),
        }
    }
}

/// Handle of an object made by [`Rasterizer::create_object`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Object(usize);

/// Handle of a program made by [`Rasterizer::create_shader_program`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ProgramId(usize);

/// Vertex attribute element types: float, vec2, vec3, vec4.
pub trait AttributeData: Copy {
    /// Floats per element.
    const COMPONENTS: usize;
    /// Appends the floats.
    fn push_to(self, out: &mut Vec<f32>);
}

impl AttributeData for f32 {
    const COMPONENTS: usize = 1;
    fn push_to(self, out: &mut Vec<f32>) {
        out.push(self);
    }
}

macro_rules! attribute_vec {
    ($t:ty, $n:expr) => {
        impl AttributeData for $t {
            const COMPONENTS: usize = $n;
            fn push_to(self, out: &mut Vec<f32>) {
                out.extend_from_slice(&self.to_array());
            }
        }
    };
}
attribute_vec!(Vec2, 2);
attribute_vec!(Vec3, 3);
attribute_vec!(Vec4, 4);

impl<const N: usize> AttributeData for [f32; N] {
    const COMPONENTS: usize = N;
    fn push_to(self, out: &mut Vec<f32>) {
        out.extend_from_slice(&self);
    }
}

/// The rasterizer of the starter code: a framebuffer, objects, programs and state.
pub struct Rasterizer {
    frame: Frame,
    objects: Vec<Mesh>,
    programs: Vec<ShaderProgram>,
    current: Option<ProgramId>,
    state: DrawState,
    output: ColorSpace,
}

impl Rasterizer {
    /// A `width` x `height` framebuffer with `samples_per_pixel` samples (box resolve).
    pub fn new(width: u32, height: u32, samples_per_pixel: u32) -> Result<Self> {
        let mut settings = RenderSettings::new(width, height);
        settings.samples_per_pixel = samples_per_pixel;
        Self::with_settings(settings)
    }

    /// A rasterizer with full control of the settings (pixel filter, derivatives, seed).
    pub fn with_settings(settings: RenderSettings) -> Result<Self> {
        Ok(Rasterizer {
            frame: Frame::new(settings)?,
            objects: Vec::new(),
            programs: Vec::new(),
            current: None,
            state: DrawState::default(),
            output: ColorSpace::Srgb,
        })
    }

    /// Creates an empty object.
    pub fn create_object(&mut self) -> Object {
        self.objects.push(Mesh::new());
        Object(self.objects.len() - 1)
    }

    /// Sets vertex attribute `index` of `object` (floats, vec2, vec3 or vec4 per vertex).
    pub fn set_vertex_attribs<T: AttributeData>(
        &mut self,
        object: Object,
        index: usize,
        data: &[T],
    ) -> Result<()> {
        let mut flat = Vec::with_capacity(data.len() * T::COMPONENTS);
        data.iter().for_each(|d| d.push_to(&mut flat));
        self.object_mut(object)?
            .set_attribute(index, T::COMPONENTS, flat)
    }

    /// Sets the triangles of `object` (checked when drawn).
    pub fn set_triangle_indices(&mut self, object: Object, indices: &[[u32; 3]]) -> Result<()> {
        self.object_mut(object)?.set_indices(indices.to_vec());
        Ok(())
    }

    fn object_mut(&mut self, object: Object) -> Result<&mut Mesh> {
        self.objects
            .get_mut(object.0)
            .ok_or_else(|| Error::invalid(format!("no object {}", object.0)))
    }

    /// Creates a program from a vertex and a fragment shader.
    pub fn create_shader_program(
        &mut self,
        vertex: VertexShader,
        fragment: FragmentShader,
    ) -> ProgramId {
        self.programs.push(ShaderProgram::new(vertex, fragment));
        ProgramId(self.programs.len() - 1)
    }

    /// Makes `program` the one that [`Rasterizer::draw_object`] uses.
    pub fn use_shader_program(&mut self, program: ProgramId) -> Result<()> {
        self.program_mut(program)?;
        self.current = Some(program);
        Ok(())
    }

    /// Sets uniform `name` of `program` (float, vec2/3/4, mat4, or texture with sampler).
    pub fn set_uniform(
        &mut self,
        program: ProgramId,
        name: &str,
        value: impl Into<Uniform>,
    ) -> Result<()> {
        self.program_mut(program)?.set_uniform(name, value);
        Ok(())
    }

    fn program_mut(&mut self, program: ProgramId) -> Result<&mut ShaderProgram> {
        self.programs
            .get_mut(program.0)
            .ok_or_else(|| Error::invalid(format!("no shader program {}", program.0)))
    }

    /// Turns depth testing on (with [`DepthFunc::Less`] unless set otherwise).
    pub fn enable_depth_test(&mut self) {
        self.state.depth_test = true;
    }

    /// Turns depth testing off.
    pub fn disable_depth_test(&mut self) {
        self.state.depth_test = false;
    }

    /// Sets the depth comparison.
    pub fn set_depth_func(&mut self, func: DepthFunc) {
        self.state.depth_func = func;
    }

    /// Sets back-face culling.
    pub fn set_cull_mode(&mut self, cull: CullMode) {
        self.state.cull = cull;
    }

    /// Sets how [`Rasterizer::save_png`] encodes (sRGB by default).
    pub fn set_output_color_space(&mut self, space: ColorSpace) {
        self.output = space;
    }

    /// Clears colour and depth.
    pub fn clear(&mut self, color: Vec4) {
        self.frame.clear(color);
    }

    /// Draws `object` with the current program and state (uniforms as they are now).
    pub fn draw_object(&mut self, object: Object) -> Result<()> {
        let program = self
            .current
            .ok_or_else(|| Error::invalid("draw_object: no shader program in use"))?;
        let mesh = self
            .objects
            .get(object.0)
            .ok_or_else(|| Error::invalid(format!("no object {}", object.0)))?
            .clone();
        let program = self.programs[program.0].clone();
        self.frame
            .draw(Arc::new(mesh), Arc::new(program), self.state)
    }

    /// Renders what was drawn since the last clear.
    pub fn render(&self) -> RenderedImage {
        self.frame.render()
    }

    /// Renders and writes a PNG (atomically).
    pub fn save_png(&self, path: impl AsRef<Path>) -> Result<()> {
        self.render().save_png(path.as_ref(), self.output)
    }
}
