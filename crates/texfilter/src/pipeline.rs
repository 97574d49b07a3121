//! The typed pipeline: programs (a vertex and a fragment stage), draw calls recorded into
//! a [`Frame`], and the renderer that runs them tile by tile.
//!
//! How a frame is rendered: the vertex stage runs once per vertex; triangles are clipped,
//! set up and binned into screen tiles. Each tile is then rendered on its own (in
//! parallel, with rayon), one *sample pass* at a time: pass s rasterizes every triangle at
//! the s-th sample position of each pixel into a one-sample colour and depth buffer for the
//! tile plus the pixel filter's margin, and the pass is gathered into the tile's pixels with
//! the pixel filter's weights. One pass is an ordinary aliased frame, so 2x2 quads, quad
//! derivatives and the depth test work per sample exactly as in a one-sample render, and
//! memory stays at one tile of samples whatever the sample count. Every pixel accumulates
//! its samples in a fixed order, so the image is bit-identical for any thread count.

use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Arc;

use glam::{Vec2, Vec4, Vec4Swizzles};
use rayon::prelude::*;

use crate::clip::{clip_triangle, ClipVertex};
use crate::framebuffer::{check_size, PixelFilter, RenderedImage};
use crate::mesh::Mesh;
use crate::raster::{CullMode, SamplePattern, SetupTriangle, WindowVertex, ONE};
use crate::sampler::{self, Footprint, Sample, SamplerDescriptor};
use crate::texture::Texture;
use crate::{Error, Result};

/// Most varyings (floats) a vertex stage may pass to the fragment stage.
pub const MAX_VARYINGS: usize = 16;

/// Screen tiles: width x height in pixels, and how many across and down.
///
/// The shape depends on the pixel filter's margin. With no margin (the box filter) tiles
/// are 64x16: the image is row-major, so a tile's rows are separate 4 KiB-apart runs of
/// the output, and each run costs cache-set and TLB pressure when it is first written;
/// wide short tiles write a quarter as many runs (measured: trilinear 1024x1024, one
/// thread, 47 -> 40 ms against 32x32). Wider filters render a margin around every tile,
/// which square tiles keep smallest: 32x32 (the 512-sample reference is 5-10 % slower at
/// 64x16).
#[derive(Clone, Copy, Debug)]
struct TileGrid {
    w: i32,
    h: i32,
    tiles_x: i32,
    tiles_y: i32,
}

impl TileGrid {
    fn new(width: i32, height: i32, margin: i32) -> Self {
        let (w, h) = if margin == 0 { (64, 16) } else { (32, 32) };
        TileGrid {
            w,
            h,
            tiles_x: (width + w - 1) / w,
            tiles_y: (height + h - 1) / h,
        }
    }

    fn count(&self) -> i32 {
        self.tiles_x * self.tiles_y
    }
}

/// Largest pixel-filter margin (pixels on each side whose samples reach a pixel).
const MAX_MARGIN: usize = 2;

/// The inputs of one vertex: its attributes.
pub struct VertexInput<'a> {
    mesh: &'a Mesh,
    index: usize,
}

impl VertexInput<'_> {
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

impl QuadFragment<'_> {
    /// The lanes to shade, in order.
    pub fn lanes(&self) -> impl Iterator<Item = usize> {
        crate::sampler::lanes_in(self.mask)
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
    #[inline]
    pub fn grad2(&self, l: usize, i: usize) -> Grad2 {
        Grad2 {
            value: Vec2::new(self.values[l][i], self.values[l][i + 1]),
            ddx: Vec2::new(self.ddx[l][i], self.ddx[l][i + 1]),
            ddy: Vec2::new(self.ddy[l][i], self.ddy[l][i + 1]),
        }
    }

    /// Counts `n` texels fetched for lane `l`.
    #[inline]
    pub fn add_texels(&mut self, l: usize, n: u32) {
        self.texels[l] += n;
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
        let mut out = [Vec4::ZERO; 4];
        for l in quad.lanes() {
            let mut frag = quad.fragment(l);
            out[l] = self.fragment(&mut frag);
            let texels = frag.texels;
            quad.add_texels(l, texels);
        }
        out
    }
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
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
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

/// Depth comparison.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum DepthFunc {
    /// Pass if nearer.
    #[default]
    Less,
    /// Pass if nearer or equal.
    LessEqual,
    /// Always pass (depth is still written).
    Always,
}

/// Fixed-function state of a draw call.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct DrawState {
    /// Depth testing (and writing); off: later fragments overwrite.
    pub depth_test: bool,
    /// The comparison when `depth_test` is on.
    pub depth_func: DepthFunc,
    /// Winding-based culling.
    pub cull: CullMode,
}

/// Frame-wide settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderSettings {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Samples per pixel (the fragment stage runs once per sample).
    pub samples_per_pixel: u32,
    /// How samples are resolved into pixels.
    pub pixel_filter: PixelFilter,
    /// Quad or analytic derivatives.
    pub derivatives: Derivatives,
    /// Seed of the sample pattern.
    pub seed: u64,
}

impl RenderSettings {
    /// One sample per pixel at its centre, box filter, quad derivatives.
    pub fn new(width: u32, height: u32) -> Self {
        RenderSettings {
            width,
            height,
            samples_per_pixel: 1,
            pixel_filter: PixelFilter::Box,
            derivatives: Derivatives::Quad,
            seed: 0,
        }
    }
}

/// One recorded draw call.
#[derive(Clone)]
pub struct DrawCall {
    /// The geometry.
    pub mesh: Arc<Mesh>,
    /// The program, with its uniforms as they were at the call.
    pub program: Arc<dyn Program>,
    /// Fixed-function state.
    pub state: DrawState,
    /// Vertices in the mesh (checked by [`Frame::draw`]).
    vertex_count: usize,
}

/// A frame: settings, clear colour and the draw calls, rendered by [`Frame::render`].
///
/// ```
/// use glam::Vec4;
/// use std::sync::Arc;
/// use texfilter::mesh::Mesh;
/// use texfilter::pipeline::{DrawState, FnProgram, Frame, RenderSettings};
/// let mut mesh = Mesh::new();
/// mesh.set_attribute(0, 2, vec![-1.0, -1.0, 3.0, -1.0, -1.0, 3.0]).unwrap();
/// mesh.set_indices(vec![[0, 1, 2]]);
/// let program = FnProgram::new(0, |v, _| v.attribute(0), |_| Vec4::ONE);
/// let mut frame = Frame::new(RenderSettings::new(8, 8)).unwrap();
/// frame.draw(Arc::new(mesh), Arc::new(program), DrawState::default()).unwrap();
/// let image = frame.render();
/// assert!(image.pixels.iter().all(|&p| p == Vec4::ONE)); // the triangle covers the screen
/// ```
#[derive(Clone)]
pub struct Frame {
    settings: RenderSettings,
    clear_color: Vec4,
    draws: Vec<DrawCall>,
}

impl Frame {
    /// An empty frame, cleared to transparent black. Errors on a size of 0 or above the
    /// limit, or 0 samples per pixel.
    pub fn new(settings: RenderSettings) -> Result<Self> {
        check_size(settings.width, settings.height)?;
        if settings.samples_per_pixel == 0 || settings.samples_per_pixel > 1 << 16 {
            return Err(Error::invalid(format!(
                "samples per pixel {} out of range (1 to 65536)",
                settings.samples_per_pixel
            )));
        }
        Ok(Frame {
            settings,
            clear_color: Vec4::ZERO,
            draws: Vec::new(),
        })
    }

    /// The settings.
    pub fn settings(&self) -> &RenderSettings {
        &self.settings
    }

    /// Clears colour and depth: earlier draws are discarded.
    pub fn clear(&mut self, color: Vec4) {
        self.clear_color = color;
        self.draws.clear();
    }

    /// Records a draw call after checking the mesh and the program.
    pub fn draw(
        &mut self,
        mesh: Arc<Mesh>,
        program: Arc<dyn Program>,
        state: DrawState,
    ) -> Result<()> {
        let vertex_count = mesh.validate()?;
        if program.varying_count() > MAX_VARYINGS {
            return Err(Error::invalid(format!(
                "program has {} varyings, at most {MAX_VARYINGS} are supported",
                program.varying_count()
            )));
        }
        self.draws.push(DrawCall {
            mesh,
            program,
            state,
            vertex_count,
        });
        Ok(())
    }

    /// Renders the frame.
    pub fn render(&self) -> RenderedImage {
        self.render_with_progress(&|_, _| {})
    }

    /// Renders, calling `progress(done, total)` as tiles complete (from worker threads).
    pub fn render_with_progress(&self, progress: &(dyn Fn(u64, u64) + Sync)) -> RenderedImage {
        let mut image = RenderedImage::default();
        self.render_into(&mut image, progress);
        image
    }

    /// Renders into `image`, reusing its buffers (as a GL framebuffer is reused from frame
    /// to frame: no allocation and no page faults for the pixels after the first frame).
    pub fn render_into(&self, image: &mut RenderedImage, progress: &(dyn Fn(u64, u64) + Sync)) {
        let n = self.settings.width as usize * self.settings.height as usize;
        image.width = self.settings.width;
        image.height = self.settings.height;
        image.samples_per_pixel = self.settings.samples_per_pixel;
        image.filter_margin = self.settings.pixel_filter.margin();
        // Every element is overwritten by its tile; resizing only allocates on a new size.
        image.pixels.resize(n, Vec4::ZERO);
        image.texels.resize(n, 0);
        image.coverage.resize(n, 0);
        let writer = ImageWriter::new(image);
        let triangles = self.setup_triangles();
        let (w, h) = (self.settings.width as i32, self.settings.height as i32);
        let margin = self.settings.pixel_filter.margin();
        let grid = TileGrid::new(w, h, margin);
        let bins = bin_triangles(&triangles, &grid, margin);
        let total = grid.count() as u64;
        let done = AtomicU64::new(0);
        let weights = FilterTable::new(self.settings.pixel_filter);
        // Each worker reuses one pass buffer for all its tiles (no allocation per tile).
        (0..grid.count())
            .into_par_iter()
            .for_each_init(PassBuffer::default, |pass, t| {
                let rect = TileRect::new(&grid, t, w, h, margin);
                self.render_tile(
                    pass,
                    &rect,
                    &triangles,
                    &bins[t as usize],
                    &weights,
                    &writer,
                );
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            });
    }

    /// Vertex stage, clipping and setup for every draw, in draw order.
    fn setup_triangles(&self) -> Vec<SetupTriangle> {
        let (w, h) = (self.settings.width, self.settings.height);
        let mut out = Vec::new();
        for (d, draw) in self.draws.iter().enumerate() {
            let n = draw.program.varying_count();
            let vertices: Vec<ClipVertex> = (0..draw.vertex_count)
                .into_par_iter()
                .map(|i| {
                    let mut v = [0.0f32; MAX_VARYINGS];
                    let position = draw.program.vertex(
                        &VertexInput {
                            mesh: &draw.mesh,
                            index: i,
                        },
                        &mut v[..n],
                    );
                    ClipVertex {
                        position,
                        varyings: v,
                    }
                })
                .collect();
            for tri in draw.mesh.indices() {
                let cv = tri.map(|i| vertices[i as usize]);
                let poly = clip_triangle(&cv, n);
                let pv = poly.vertices();
                let window: Vec<WindowVertex> =
                    pv.iter().map(|v| to_window(v.position, w, h)).collect();
                for k in 1..pv.len().saturating_sub(1) {
                    let idx = [0, k, k + 1];
                    if let Some(t) = SetupTriangle::new(
                        idx.map(|i| window[i]),
                        idx.map(|i| &pv[i].varyings),
                        n,
                        draw.state.cull,
                        w,
                        h,
                        d as u32,
                    ) {
                        out.push(t);
                    }
                }
            }
        }
        out
    }

    fn render_tile(
        &self,
        pass: &mut PassBuffer,
        rect: &TileRect,
        triangles: &[SetupTriangle],
        bin: &[u32],
        weights: &FilterTable,
        out: &ImageWriter,
    ) {
        let s = &self.settings;
        let pattern = SamplePattern::new(s.samples_per_pixel, s.seed);
        pass.resize_for(rect);
        let render_pass = |pass: &mut PassBuffer| {
            for &ti in bin {
                let tri = &triangles[ti as usize];
                let draw = &self.draws[tri.draw as usize];
                rasterize_into(pass, tri, draw, s.derivatives);
            }
        };
        if pattern.samples() == 1 && s.pixel_filter == PixelFilter::Box {
            // One sample, box resolve: the pass is the tile (the region has no margin).
            pass.reset(self.clear_color, &pattern, 0);
            render_pass(pass);
            for (row, y) in (rect.y0..rect.y1).enumerate() {
                let src = row * pass.width..(row + 1) * pass.width;
                // SAFETY: this tile's own pixels; tiles are disjoint.
                let (pixels, texels, coverage) = unsafe { out.row(rect.x0, y, pass.width) };
                pixels.copy_from_slice(&pass.color[src.clone()]);
                texels.copy_from_slice(&pass.texels[src.clone()]);
                // A loop of its own: it vectorizes (a zip with the other arrays did not).
                for (c, &hit) in coverage.iter_mut().zip(&pass.hit[src]) {
                    *c = hit as u32;
                }
            }
            return;
        }
        let mut acc = TileAccumulator::new(rect, s.pixel_filter, weights);
        for sample in 0..pattern.samples() {
            pass.reset(self.clear_color, &pattern, sample);
            render_pass(pass);
            acc.gather(pass);
        }
        acc.finish(self.clear_color, rect, out);
    }
}

/// Clip space to window space (y down, depth [-1, 1] to [0, 1]).
fn to_window(p: Vec4, width: u32, height: u32) -> WindowVertex {
    let q = 1.0 / p.w;
    let ndc = p.truncate() * q;
    WindowVertex {
        x: (ndc.x + 1.0) * 0.5 * width as f32,
        y: (1.0 - ndc.y) * 0.5 * height as f32,
        z: (ndc.z + 1.0) * 0.5,
        q,
    }
}

/// A tile and the region rendered for it (the tile plus the filter margin, aligned to
/// whole quads and clipped to the framebuffer).
struct TileRect {
    x0: i32,
    y0: i32,
    x1: i32,
    y1: i32,
    rx0: i32,
    ry0: i32,
    rx1: i32,
    ry1: i32,
}

impl TileRect {
    fn new(grid: &TileGrid, t: i32, w: i32, h: i32, margin: i32) -> Self {
        let (tx, ty) = (t % grid.tiles_x, t / grid.tiles_x);
        let (x0, y0) = (tx * grid.w, ty * grid.h);
        let (x1, y1) = ((x0 + grid.w).min(w), (y0 + grid.h).min(h));
        TileRect {
            x0,
            y0,
            x1,
            y1,
            rx0: ((x0 - margin).max(0)) & !1,
            ry0: ((y0 - margin).max(0)) & !1,
            rx1: (x1 + margin).min(w),
            ry1: (y1 + margin).min(h),
        }
    }

    fn region_width(&self) -> usize {
        (self.rx1 - self.rx0) as usize
    }

    fn region_len(&self) -> usize {
        self.region_width() * (self.ry1 - self.ry0) as usize
    }
}

fn bin_triangles(triangles: &[SetupTriangle], grid: &TileGrid, margin: i32) -> Vec<Vec<u32>> {
    let mut bins = vec![Vec::new(); grid.count() as usize];
    for (i, t) in triangles.iter().enumerate() {
        let [x0, y0, x1, y1] = t.bbox;
        let tx0 = ((x0 - margin).max(0) / grid.w).min(grid.tiles_x - 1);
        let ty0 = ((y0 - margin).max(0) / grid.h).min(grid.tiles_y - 1);
        let tx1 = ((x1 - 1 + margin) / grid.w).min(grid.tiles_x - 1);
        let ty1 = ((y1 - 1 + margin) / grid.h).min(grid.tiles_y - 1);
        for ty in ty0..=ty1 {
            for tx in tx0..=tx1 {
                bins[(ty * grid.tiles_x + tx) as usize].push(i as u32);
            }
        }
    }
    bins
}

/// One sample pass over a tile's region: a one-sample colour/depth buffer.
#[derive(Default)]
struct PassBuffer {
    rx0: i32,
    ry0: i32,
    rx1: i32,
    ry1: i32,
    width: usize,
    color: Vec<Vec4>,
    depth: Vec<f32>,
    hit: Vec<bool>,
    texels: Vec<u32>,
    /// This pass's sample offset of every quad of the region (hashing once per quad, not
    /// once per use).
    offsets: Vec<(i64, i64)>,
    quads_x: usize,
}

impl PassBuffer {
    /// Sizes the buffers for the region of `r` (contents are set by [`PassBuffer::reset`]).
    fn resize_for(&mut self, r: &TileRect) {
        let n = r.region_len();
        (self.rx0, self.ry0, self.rx1, self.ry1) = (r.rx0, r.ry0, r.rx1, r.ry1);
        self.width = r.region_width();
        self.color.resize(n, Vec4::ZERO);
        self.depth.resize(n, 1.0);
        self.hit.resize(n, false);
        self.texels.resize(n, 0);
    }

    /// Clears the buffers and computes the sample offsets of pass `sample`.
    fn reset(&mut self, clear: Vec4, pattern: &SamplePattern, sample: u32) {
        self.color.fill(clear);
        self.depth.fill(1.0);
        self.hit.fill(false);
        self.texels.fill(0);
        self.quads_x = self.width.div_ceil(2);
        let quads_y = ((self.ry1 - self.ry0) as usize).div_ceil(2);
        self.offsets.clear();
        for qy in 0..quads_y {
            for qx in 0..self.quads_x {
                let (x, y) = (self.rx0 + 2 * qx as i32, self.ry0 + 2 * qy as i32);
                self.offsets.push(pattern.offset(x, y, sample));
            }
        }
    }

    /// The sample offset of the quad holding pixel (x, y) (inside the region).
    #[inline(always)]
    fn offset(&self, x: i32, y: i32) -> (i64, i64) {
        let qx = ((x - self.rx0) >> 1) as usize;
        let qy = ((y - self.ry0) >> 1) as usize;
        self.offsets[qy * self.quads_x + qx]
    }
}

/// Rasterizes one triangle into the pass buffer at sample `sample` of each pixel: quads,
/// coverage, depth test, interpolation and derivatives, then the fragment stage.
///
/// Per quad, the three edge functions are evaluated once at lane 0; their extremes over
/// the four lanes (lane offsets are whole pixels) decide "all outside" and "all inside"
/// with one compare per edge, so only quads on an edge test lanes one by one (coverage
/// stays exact: integer edge values). Barycentrics, depth and the varyings are then
/// computed for the four lanes as vectors: lane 0's barycentrics from its exact edge
/// values, the other lanes' by adding whole-pixel steps, within an ulp or so of their own.
fn rasterize_into(
    pass: &mut PassBuffer,
    tri: &SetupTriangle,
    draw: &DrawCall,
    derivatives: Derivatives,
) {
    let [bx0, by0, bx1, by1] = tri.bbox;
    let x0 = bx0.max(pass.rx0) & !1;
    let y0 = by0.max(pass.ry0) & !1;
    let x1 = bx1.min(pass.rx1);
    let y1 = by1.min(pass.ry1);
    let n = tri.varying_count;
    // Edge values relative to lane 0 and their extremes over the lanes, minus the
    // top-left bias: lane l is inside edge i iff w00[i] + offset[l][i] - bias[i] >= 0.
    let lane_offsets: [[i64; 3]; 4] = [
        [0; 3],
        tri.a.map(|a| a * ONE),
        tri.b.map(|b| b * ONE),
        std::array::from_fn(|i| (tri.a[i] + tri.b[i]) * ONE),
    ];
    let lowest: [i64; 3] =
        std::array::from_fn(|i| lane_offsets.iter().map(|o| o[i]).min().unwrap_or(0) - tri.bias[i]);
    let highest: [i64; 3] =
        std::array::from_fn(|i| lane_offsets.iter().map(|o| o[i]).max().unwrap_or(0) - tri.bias[i]);
    // Barycentric steps from lane 0 to the others (exact multiples of dbdx and dbdy).
    let lane_dx = Vec4::new(0.0, 1.0, 0.0, 1.0);
    let lane_dy = Vec4::new(0.0, 0.0, 1.0, 1.0);
    let db: [Vec4; 3] = std::array::from_fn(|i| lane_dx * tri.dbdx[i] + lane_dy * tri.dbdy[i]);
    let mut values = [[0.0f32; MAX_VARYINGS]; 4];
    let mut ddx = [[0.0f32; MAX_VARYINGS]; 4];
    let mut ddy = [[0.0f32; MAX_VARYINGS]; 4];
    for qy in (y0..y1).step_by(2) {
        // Lanes inside the bounding box and the region, by row and by column.
        let rows = (qy >= by0) as u8 | (((qy + 1 < y1) as u8) << 2);
        let row_mask = rows | (rows << 1);
        for qx in (x0..x1).step_by(2) {
            let (ox, oy) = pass.offset(qx, qy);
            let px = qx as i64 * ONE + ox;
            let py = qy as i64 * ONE + oy;
            let w00 = tri.edges_at(px, py);
            if (0..3).any(|i| w00[i] + highest[i] < 0) {
                continue; // every lane outside one edge
            }
            let cols = (qx >= bx0) as u8 | (((qx + 1 < x1) as u8) << 1);
            let bounds = row_mask & (cols | (cols << 2));
            let mut mask = if (0..3).all(|i| w00[i] + lowest[i] >= 0) {
                0b1111
            } else {
                let mut m = 0u8;
                for (l, o) in lane_offsets.iter().enumerate() {
                    let w: [i64; 3] = std::array::from_fn(|i| w00[i] + o[i]);
                    m |= (tri.inside(&w) as u8) << l;
                }
                m
            } & bounds;
            if mask == 0 {
                continue;
            }
            // Barycentrics of the four lanes: lane 0 exactly, the others by whole-pixel
            // steps; b[i] holds edge i's barycentric for lanes 0..4.
            let b0 = tri.barycentrics(&w00);
            let b: [Vec4; 3] = [0, 1, 2].map(|i| Vec4::splat(b0[i]) + db[i]);
            let z = (b[0] * tri.z[0] + b[1] * tri.z[1] + b[2] * tri.z[2]).to_array();
            let inv = Vec4::ONE / (b[0] * tri.q[0] + b[1] * tri.q[1] + b[2] * tri.q[2]);
            if derivatives == Derivatives::Quad {
                for k in 0..n {
                    let v = (b[0] * tri.qf[0][k] + b[1] * tri.qf[1][k] + b[2] * tri.qf[2][k]) * inv;
                    // d/dx within each row, d/dy within each column.
                    // (Arrays, not `Vec4` indexing: glam's `Index` is a match per access.)
                    let v_l = v.to_array();
                    let dx = (v.yyww() - v.xxzz()).to_array();
                    let dy = (v.zwzw() - v.xyxy()).to_array();
                    for l in 0..4 {
                        values[l][k] = v_l[l];
                        ddx[l][k] = dx[l];
                        ddy[l][k] = dy[l];
                    }
                }
            }
            let mut index = [0usize; 4];
            for l in 0..4 {
                if mask & (1 << l) == 0 {
                    continue;
                }
                let (x, y) = (qx + (l as i32 & 1), qy + (l as i32 >> 1));
                let idx = (y - pass.ry0) as usize * pass.width + (x - pass.rx0) as usize;
                if draw.state.depth_test
                    && !depth_passes(draw.state.depth_func, z[l], pass.depth[idx])
                {
                    mask &= !(1 << l);
                    continue;
                }
                if derivatives == Derivatives::Analytic {
                    let bl = b.map(|bi| bi.to_array()[l]);
                    let (v, dx, dy) = (&mut values[l], &mut ddx[l], &mut ddy[l]);
                    interpolate_analytic(tri, &bl, n, v, dx, dy);
                }
                index[l] = idx;
            }
            if mask == 0 {
                continue;
            }
            let (fx, fy) = (ox as f32 / ONE as f32, oy as f32 / ONE as f32);
            let positions = crate::sampler::lanes(|l| {
                Vec2::new(
                    (qx + (l as i32 & 1)) as f32 + fx,
                    (qy + (l as i32 >> 1)) as f32 + fy,
                )
            });
            let mut quad = QuadFragment {
                mask,
                positions,
                depth: z,
                varyings: n,
                values: &values,
                ddx: &ddx,
                ddy: &ddy,
                texels: [0; 4],
            };
            let colors = draw.program.fragment_quad(&mut quad);
            for l in 0..4 {
                if mask & (1 << l) == 0 {
                    continue;
                }
                let idx = index[l];
                pass.color[idx] = colors[l];
                pass.hit[idx] = true;
                pass.texels[idx] = pass.texels[idx].saturating_add(quad.texels[l]);
                if draw.state.depth_test {
                    pass.depth[idx] = z[l];
                }
            }
        }
    }
}

#[inline(always)]
fn depth_passes(func: DepthFunc, z: f32, stored: f32) -> bool {
    match func {
        DepthFunc::Less => z < stored,
        DepthFunc::LessEqual => z <= stored,
        DepthFunc::Always => true,
    }
}

/// Perspective-correct interpolation: f = sum(b_i q_i f_i) / sum(b_i q_i).
#[inline(always)]
fn interpolate(tri: &SetupTriangle, b: &[f32; 3], n: usize, out: &mut [f32; MAX_VARYINGS]) {
    let c = b[0] * tri.q[0] + b[1] * tri.q[1] + b[2] * tri.q[2];
    let inv = 1.0 / c;
    for (k, o) in out.iter_mut().enumerate().take(n) {
        *o = (b[0] * tri.qf[0][k] + b[1] * tri.qf[1][k] + b[2] * tri.qf[2][k]) * inv;
    }
}

/// Values and their exact screen derivatives: with a = sum(b_i q_i f_i) and c = sum(b_i q_i)
/// both affine in (x, y), d(a/c)/dx = (da/dx - f dc/dx) / c.
#[inline(always)]
fn interpolate_analytic(
    tri: &SetupTriangle,
    b: &[f32; 3],
    n: usize,
    out: &mut [f32; MAX_VARYINGS],
    ddx: &mut [f32; MAX_VARYINGS],
    ddy: &mut [f32; MAX_VARYINGS],
) {
    interpolate(tri, b, n, out);
    let c = b[0] * tri.q[0] + b[1] * tri.q[1] + b[2] * tri.q[2];
    let inv = 1.0 / c;
    let dcdx = tri.dbdx[0] * tri.q[0] + tri.dbdx[1] * tri.q[1] + tri.dbdx[2] * tri.q[2];
    let dcdy = tri.dbdy[0] * tri.q[0] + tri.dbdy[1] * tri.q[1] + tri.dbdy[2] * tri.q[2];
    for k in 0..n {
        let dadx =
            tri.dbdx[0] * tri.qf[0][k] + tri.dbdx[1] * tri.qf[1][k] + tri.dbdx[2] * tri.qf[2][k];
        let dady =
            tri.dbdy[0] * tri.qf[0][k] + tri.dbdy[1] * tri.qf[1][k] + tri.dbdy[2] * tri.qf[2][k];
        ddx[k] = (dadx - out[k] * dcdx) * inv;
        ddy[k] = (dady - out[k] * dcdy) * inv;
    }
}

/// The pixel filter's 1D weight tabulated by signed distance in fixed-point units, made once
/// per frame (positions are integers in those units, so the table is exact).
struct FilterTable {
    weights: Vec<f32>,
    origin: i64,
}

impl FilterTable {
    fn new(filter: PixelFilter) -> Self {
        if filter == PixelFilter::Box {
            // The box path never reads the table.
            return FilterTable {
                weights: Vec::new(),
                origin: 0,
            };
        }
        let origin = (filter.margin() as i64 + 1) * ONE;
        let weights = (0..=2 * origin)
            .map(|d| filter.weight_1d((d - origin) as f32 / ONE as f32))
            .collect();
        FilterTable { weights, origin }
    }

    #[inline(always)]
    fn weight(&self, d: i64) -> f32 {
        self.weights[(d + self.origin) as usize]
    }
}

/// The tile's pixels as they accumulate filtered samples, pass after pass.
struct TileAccumulator<'a> {
    x0: i32,
    y0: i32,
    width: usize,
    height: usize,
    margin: i32,
    filter: PixelFilter,
    weights: &'a FilterTable,
    color: Vec<Vec4>,
    weight_sum: Vec<f32>,
    texels: Vec<u32>,
    coverage: Vec<u32>,
    /// Per-pass scratch: each region quad's 1D weights in x and y.
    quad_weights: Vec<[[f32; 2 * MAX_MARGIN + 1]; 2]>,
}

impl<'a> TileAccumulator<'a> {
    fn new(r: &TileRect, filter: PixelFilter, weights: &'a FilterTable) -> Self {
        let margin = filter.margin();
        let (width, height) = ((r.x1 - r.x0) as usize, (r.y1 - r.y0) as usize);
        TileAccumulator {
            x0: r.x0,
            y0: r.y0,
            width,
            height,
            margin,
            filter,
            weights,
            color: vec![Vec4::ZERO; width * height],
            weight_sum: vec![0.0; width * height],
            texels: vec![0; width * height],
            coverage: vec![0; width * height],
            quad_weights: Vec::new(),
        }
    }

    fn gather(&mut self, pass: &PassBuffer) {
        // The pixel's own samples: cost, coverage, and the whole box filter.
        for ty in 0..self.height {
            let y = self.y0 + ty as i32;
            let own_row = (y - pass.ry0) as usize * pass.width + (self.x0 - pass.rx0) as usize;
            for tx in 0..self.width {
                let (i, own) = (ty * self.width + tx, own_row + tx);
                self.texels[i] = self.texels[i].saturating_add(pass.texels[own]);
                self.coverage[i] += pass.hit[own] as u32;
                if self.filter == PixelFilter::Box {
                    self.color[i] += pass.color[own];
                    self.weight_sum[i] += 1.0;
                }
            }
        }
        if self.filter != PixelFilter::Box {
            self.splat(pass);
        }
    }

    /// Wider filters: each pixel gathers the samples of the pixels within the margin,
    /// weighted by the separable w(dx) w(dy). The 1D weights depend only on a quad's sample
    /// offset, so they are tabulated once per quad and pass; every pixel adds its
    /// contributions in the same order on any thread.
    fn splat(&mut self, pass: &PassBuffer) {
        let m = self.margin;
        debug_assert!(m as usize <= MAX_MARGIN);
        // Weights of each region quad's sample towards targets at offset t = -m..=m
        // (target = sample pixel + t): the sample lies at -t + offset - 1/2 from it.
        self.quad_weights.clear();
        for &(ox, oy) in &pass.offsets {
            let mut w = [[0.0f32; 2 * MAX_MARGIN + 1]; 2];
            for t in -m..=m {
                w[0][(t + m) as usize] = self.weights.weight(-(t as i64) * ONE + ox - ONE / 2);
                w[1][(t + m) as usize] = self.weights.weight(-(t as i64) * ONE + oy - ONE / 2);
            }
            self.quad_weights.push(w);
        }
        for ty in 0..self.height {
            let y = self.y0 + ty as i32;
            let (ny0, ny1) = ((y - m).max(pass.ry0), (y + m + 1).min(pass.ry1));
            for tx in 0..self.width {
                let x = self.x0 + tx as i32;
                let (nx0, nx1) = ((x - m).max(pass.rx0), (x + m + 1).min(pass.rx1));
                let i = ty * self.width + tx;
                if m == 1 && nx1 - nx0 == 3 && ny1 - ny0 == 3 {
                    // The common case (tent and Gaussian, away from the image border):
                    // the same sum with constant bounds, which the compiler unrolls.
                    let (c, wsum) = self.gather_3x3(pass, x, y);
                    self.color[i] += c;
                    self.weight_sum[i] += wsum;
                    continue;
                }
                let mut c = Vec4::ZERO;
                let mut wsum = 0.0;
                for ny in ny0..ny1 {
                    let row = (ny - pass.ry0) as usize;
                    let qrow = (row >> 1) * pass.quads_x;
                    let jy = (y - ny + m) as usize;
                    for nx in nx0..nx1 {
                        let col = (nx - pass.rx0) as usize;
                        let qw = &self.quad_weights[qrow + (col >> 1)];
                        let w = qw[0][(x - nx + m) as usize] * qw[1][jy];
                        c += pass.color[row * pass.width + col] * w;
                        wsum += w;
                    }
                }
                self.color[i] += c;
                self.weight_sum[i] += wsum;
            }
        }
    }

    /// The 3x3 neighbourhood of pixel (x, y), all inside the pass region, weighted: what
    /// the general loop of [`TileAccumulator::splat`] computes for margin 1, in the same
    /// order (rows, then columns, ascending), so the same bits.
    #[inline(always)]
    fn gather_3x3(&self, pass: &PassBuffer, x: i32, y: i32) -> (Vec4, f32) {
        let mut c = Vec4::ZERO;
        let mut wsum = 0.0;
        for dy in 0..3 {
            let row = (y - 1 + dy - pass.ry0) as usize;
            let qrow = (row >> 1) * pass.quads_x;
            let jy = (2 - dy) as usize;
            for dx in 0..3 {
                let col = (x - 1 + dx - pass.rx0) as usize;
                let qw = &self.quad_weights[qrow + (col >> 1)];
                let w = qw[0][(2 - dx) as usize] * qw[1][jy];
                c += pass.color[row * pass.width + col] * w;
                wsum += w;
            }
        }
        (c, wsum)
    }

    /// Normalizes by the weights and writes the tile into the image.
    fn finish(self, clear: Vec4, rect: &TileRect, out: &ImageWriter) {
        for (row, y) in (rect.y0..rect.y1).enumerate() {
            let src = row * self.width..(row + 1) * self.width;
            // SAFETY: this tile's own pixels; tiles are disjoint.
            let (pixels, texels, coverage) = unsafe { out.row(rect.x0, y, self.width) };
            for (p, (&c, &w)) in pixels.iter_mut().zip(
                self.color[src.clone()]
                    .iter()
                    .zip(&self.weight_sum[src.clone()]),
            ) {
                *p = if w > 0.0 { c / w } else { clear };
            }
            texels.copy_from_slice(&self.texels[src.clone()]);
            coverage.copy_from_slice(&self.coverage[src]);
        }
    }
}

/// Write access to the output image for tiles rendered in parallel.
///
/// `unsafe` buys measured speed here: writing tiles in place removed a full-image copy and
/// a per-tile allocation every frame (7.6 % of a 1024x1024 trilinear frame in the profile).
/// It is sound because tiles are disjoint rectangles of the image, each written by exactly
/// one task, and the image outlives the parallel loop that holds the writer.
struct ImageWriter {
    pixels: *mut Vec4,
    texels: *mut u32,
    coverage: *mut u32,
    width: usize,
    len: usize,
}

// SAFETY: see the type's documentation: concurrent writers touch disjoint elements.
unsafe impl Sync for ImageWriter {}

impl ImageWriter {
    fn new(image: &mut RenderedImage) -> Self {
        ImageWriter {
            pixels: image.pixels.as_mut_ptr(),
            texels: image.texels.as_mut_ptr(),
            coverage: image.coverage.as_mut_ptr(),
            width: image.width as usize,
            len: image.pixels.len(),
        }
    }

    /// The `n` pixels of row `y` from column `x0`.
    ///
    /// # Safety
    /// No other live slice may overlap them (each tile asks only for its own rows).
    #[allow(clippy::mut_from_ref)]
    unsafe fn row(&self, x0: i32, y: i32, n: usize) -> (&mut [Vec4], &mut [u32], &mut [u32]) {
        let start = y as usize * self.width + x0 as usize;
        assert!(start + n <= self.len && x0 as usize + n <= self.width);
        // SAFETY: in bounds (asserted) and exclusive (the caller's contract).
        unsafe {
            (
                std::slice::from_raw_parts_mut(self.pixels.add(start), n),
                std::slice::from_raw_parts_mut(self.texels.add(start), n),
                std::slice::from_raw_parts_mut(self.coverage.add(start), n),
            )
        }
    }
}
