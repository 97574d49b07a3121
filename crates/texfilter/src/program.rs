//! The programmable stages: what a vertex shader reads ([`VertexInput`]), what a fragment
//! shader sees ([`Fragment`], or a whole 2x2 [`QuadFragment`]), and the [`Program`] trait
//! that pairs the two (GLSL's vertex and fragment shaders).
//!
//! The rasterizer ([`crate::raster::quads`]) builds the fragments; the frame
//! ([`crate::pipeline::Frame`]) runs the vertex stage. Programs only read these types, so
//! a shader never depends on how the pixels were found.

use glam::{Vec2, Vec4};

use crate::lanes::{lanes_in, MAX_VARYINGS};
use crate::mesh::Mesh;
use crate::sampler::{self, Footprint, Sample, SamplerDescriptor};
use crate::texture::Texture;
use crate::{Error, Result};

/// The inputs of one vertex: its attributes.
pub struct VertexInput<'a> {
    mesh: &'a Mesh,
    index: usize,
}

impl<'a> VertexInput<'a> {
    /// Vertex `index` of `mesh`.
    pub(crate) fn new(mesh: &'a Mesh, index: usize) -> Self {
        VertexInput { mesh, index }
    }

    /// Attribute `i` of this vertex, missing components filled with (0, 0, 0, 1); an unset
    /// attribute reads (0, 0, 0, 1).
    #[inline]
    pub fn attribute(&self, i: usize) -> Vec4 {
        self.mesh
            .attribute(i)
            .map_or(Vec4::W, |a| a.get(self.index))
    }

    /// The vertex index.
    pub fn index(&self) -> usize {
        self.index
    }
}

/// A varying with its screen-space derivatives: what `texture(sampler, uv)` needs.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Grad2 {
    /// Value at the sample.
    pub value: Vec2,
    /// d/dx (one pixel right).
    pub ddx: Vec2,
    /// d/dy (one pixel down).
    pub ddy: Vec2,
}

/// What the fragment stage sees: interpolated varyings, their derivatives, the sample
/// position, and texture lookups that total their cost.
pub struct Fragment<'a> {
    /// Window position of the sample (pixel (x, y) covers [x, x+1) x [y, y+1)).
    pub position: Vec2,
    /// Window depth in [0, 1].
    pub depth: f32,
    values: &'a [f32],
    ddx: &'a [f32],
    ddy: &'a [f32],
    texels: u32,
}

impl Fragment<'_> {
    /// Varying `i`.
    #[inline]
    pub fn varying(&self, i: usize) -> f32 {
        self.values[i]
    }

    /// Varyings i and i+1 as a vector.
    #[inline]
    pub fn vec2(&self, i: usize) -> Vec2 {
        Vec2::new(self.values[i], self.values[i + 1])
    }

    /// Varyings i..i+3 as a vector.
    #[inline]
    pub fn vec4(&self, i: usize) -> Vec4 {
        Vec4::new(
            self.values[i],
            self.values[i + 1],
            self.values[i + 2],
            self.values[i + 3],
        )
    }

    /// d(varying i)/dx.
    pub fn ddx(&self, i: usize) -> f32 {
        self.ddx[i]
    }

    /// d(varying i)/dy.
    pub fn ddy(&self, i: usize) -> f32 {
        self.ddy[i]
    }

    /// Varyings i and i+1 with their derivatives.
    #[inline]
    pub fn grad2(&self, i: usize) -> Grad2 {
        Grad2 {
            value: self.vec2(i),
            ddx: Vec2::new(self.ddx[i], self.ddx[i + 1]),
            ddy: Vec2::new(self.ddy[i], self.ddy[i + 1]),
        }
    }

    /// GLSL `texture()`: filters with the derivatives carried by `uv`.
    #[inline]
    pub fn sample(&mut self, texture: &Texture, sampler: &SamplerDescriptor, uv: Grad2) -> Sample {
        self.sample_grad(texture, sampler, uv.value, uv.ddx, uv.ddy)
    }

    /// GLSL `textureGrad()`: explicit derivatives.
    #[inline]
    pub fn sample_grad(
        &mut self,
        texture: &Texture,
        sampler: &SamplerDescriptor,
        uv: Vec2,
        duv_dx: Vec2,
        duv_dy: Vec2,
    ) -> Sample {
        let s = sampler::sample(texture, sampler, &Footprint { uv, duv_dx, duv_dy });
        self.texels += s.texels;
        s
    }

    /// GLSL `textureLod()`: explicit level of detail.
    #[inline]
    pub fn sample_level(
        &mut self,
        texture: &Texture,
        sampler: &SamplerDescriptor,
        uv: Vec2,
        lod: f32,
    ) -> Sample {
        let s = sampler::sample_level(texture, sampler, uv, lod);
        self.texels += s.texels;
        s
    }

    /// Texels fetched by this fragment so far.
    pub fn texels(&self) -> u32 {
        self.texels
    }
}

/// One 2x2 quad handed to the fragment stage (lane l is pixel (l & 1, l >> 1) of the
/// quad). `mask` holds the lanes that passed coverage and the depth test: only they are
/// shaded and written. With quad derivatives every lane's varyings are interpolated (the
/// others are a GPU's helper lanes, there for the differences); with analytic derivatives
/// only the masked lanes' values are set, so read only those.
pub struct QuadFragment<'a> {
    /// Lanes to shade: bit l set for lane l (read by the renderer before the call:
    /// changing it does not change which lanes are written).
    pub mask: u8,
    /// Window position of each lane's sample.
    pub positions: [Vec2; 4],
    /// Window depth of each lane.
    pub depth: [f32; 4],
    varyings: usize,
    values: &'a [[f32; MAX_VARYINGS]; 4],
    ddx: &'a [[f32; MAX_VARYINGS]; 4],
    ddy: &'a [[f32; MAX_VARYINGS]; 4],
    texels: [u32; 4],
}

impl<'a> QuadFragment<'a> {
    /// A quad for the fragment stage: lanes `mask` to shade, their sample positions and
    /// depths, and the first `varyings` interpolated varyings with their derivatives.
    #[inline(always)]
    pub(crate) fn new(
        mask: u8,
        positions: [Vec2; 4],
        depth: [f32; 4],
        varyings: usize,
        values: &'a [[f32; MAX_VARYINGS]; 4],
        ddx: &'a [[f32; MAX_VARYINGS]; 4],
        ddy: &'a [[f32; MAX_VARYINGS]; 4],
    ) -> Self {
        QuadFragment {
            mask,
            positions,
            depth,
            varyings,
            values,
            ddx,
            ddy,
            texels: [0; 4],
        }
    }

    /// The lanes to shade, in order.
    #[inline(always)]
    pub fn lanes(&self) -> crate::lanes::LanesIn {
        lanes_in(self.mask)
    }

    /// Texels fetched so far by each lane.
    #[inline(always)]
    pub fn texels(&self) -> [u32; 4] {
        self.texels
    }

    /// Lane `l` as a single [`Fragment`] (its texel count starts at 0; add it back with
    /// [`QuadFragment::add_texels`]).
    pub fn fragment(&self, l: usize) -> Fragment<'_> {
        let n = self.varyings;
        Fragment {
            position: self.positions[l],
            depth: self.depth[l],
            values: &self.values[l][..n],
            ddx: &self.ddx[l][..n],
            ddy: &self.ddy[l][..n],
            texels: 0,
        }
    }

    /// Varyings i and i+1 of lane `l` with their derivatives (i + 1 below
    /// [`MAX_VARYINGS`]; past the program's varying count they read 0).
    #[inline(always)]
    pub fn grad2(&self, l: usize, i: usize) -> Grad2 {
        Grad2 {
            value: Vec2::new(self.values[l][i], self.values[l][i + 1]),
            ddx: Vec2::new(self.ddx[l][i], self.ddx[l][i + 1]),
            ddy: Vec2::new(self.ddy[l][i], self.ddy[l][i + 1]),
        }
    }

    /// Counts `n` texels fetched for lane `l`.
    #[inline(always)]
    pub fn add_texels(&mut self, l: usize, n: u32) {
        self.texels[l] += n;
    }

    /// Counts `n[l]` texels fetched for each lane l: one four-lane add, so the renderer's
    /// loads of the counts right after the call read one store, not four (a load spanning
    /// several smaller stores cannot be forwarded from them, and stalls).
    #[inline(always)]
    pub(crate) fn add_texels4(&mut self, n: [u32; 4]) {
        for (t, n) in self.texels.iter_mut().zip(n) {
            *t += n;
        }
    }
}

/// A shader program: the vertex stage and the fragment stage.
///
/// Write your own by implementing this trait, or from two closures with [`FnProgram`].
pub trait Program: Send + Sync {
    /// Number of varyings the vertex stage writes (at most [`MAX_VARYINGS`]).
    fn varying_count(&self) -> usize;
    /// Vertex stage: writes the varyings, returns the clip-space position.
    fn vertex(&self, input: &VertexInput<'_>, varyings: &mut [f32]) -> Vec4;
    /// Fragment stage: returns the linear RGBA colour of the sample.
    fn fragment(&self, fragment: &mut Fragment<'_>) -> Vec4;
    /// The fragment stage for a whole quad: the colours of the lanes in `quad.mask` (other
    /// lanes are ignored). The default runs [`Program::fragment`] lane by lane; a program
    /// overrides it to shade the four lanes together (one call per quad instead of per
    /// fragment, and lookups that share their setup). It must give what `fragment` gives.
    fn fragment_quad(&self, quad: &mut QuadFragment<'_>) -> [Vec4; 4] {
        shade_lanes(self, quad)
    }
}

/// The default quad stage: [`Program::fragment`] lane by lane, each lane's texels counted.
/// Programs that override [`Program::fragment_quad`] for some cases call it for the rest.
pub fn shade_lanes<P: Program + ?Sized>(program: &P, quad: &mut QuadFragment<'_>) -> [Vec4; 4] {
    let mut out = [Vec4::ZERO; 4];
    for l in quad.lanes() {
        let mut frag = quad.fragment(l);
        out[l] = program.fragment(&mut frag);
        let texels = frag.texels;
        quad.add_texels(l, texels);
    }
    out
}

/// A [`Program`] made of two closures.
///
/// ```
/// use glam::Vec4;
/// use texfilter::pipeline::FnProgram;
/// let red = FnProgram::new(0, |v, _| v.attribute(0), |_| Vec4::new(1.0, 0.0, 0.0, 1.0));
/// # let _ = red;
/// ```
pub struct FnProgram<V, F> {
    varyings: usize,
    vertex: V,
    fragment: F,
}

impl<V, F> FnProgram<V, F>
where
    V: Fn(&VertexInput<'_>, &mut [f32]) -> Vec4 + Send + Sync,
    F: Fn(&mut Fragment<'_>) -> Vec4 + Send + Sync,
{
    /// A program with `varyings` varyings.
    pub fn new(varyings: usize, vertex: V, fragment: F) -> Self {
        FnProgram {
            varyings,
            vertex,
            fragment,
        }
    }
}

impl<V, F> Program for FnProgram<V, F>
where
    V: Fn(&VertexInput<'_>, &mut [f32]) -> Vec4 + Send + Sync,
    F: Fn(&mut Fragment<'_>) -> Vec4 + Send + Sync,
{
    fn varying_count(&self) -> usize {
        self.varyings
    }
    fn vertex(&self, input: &VertexInput<'_>, varyings: &mut [f32]) -> Vec4 {
        (self.vertex)(input, varyings)
    }
    fn fragment(&self, fragment: &mut Fragment<'_>) -> Vec4 {
        (self.fragment)(fragment)
    }
}

/// How the fragment stage's derivatives are computed.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum Derivatives {
    /// Differences within each 2x2 quad (a GPU's fine dFdx/dFdy).
    #[default]
    Quad,
    /// The exact Jacobian of the perspective-correct interpolation at the sample.
    Analytic,
}

impl std::str::FromStr for Derivatives {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "quad" => Ok(Derivatives::Quad),
            "analytic" => Ok(Derivatives::Analytic),
            other => Err(Error::invalid(format!(
                "unknown derivatives '{other}' (expected quad or analytic)"
            ))),
        }
    }
}
