//! The frame: draw calls recorded into a [`Frame`], and the renderer that runs them tile
//! by tile. The stages it drives live in their own modules: [`crate::program`] (the
//! programmable stages, re-exported here), [`crate::clip`], [`crate::raster`] (setup and
//! the per-quad loop), `tiling` (tiles and bins) and [`crate::resolve`].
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

use std::cell::RefCell;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::{Arc, Mutex};

use glam::Vec4;
use rayon::prelude::*;

use crate::clip::{clip_triangle, trivially_inside, trivially_outside, ClipVertex};
use crate::color::ColorSpace;
use crate::cpu::dispatch;
use crate::framebuffer::{
    check_size, Coverage, ImageWriter, PixelFilter, RenderedImage, Rgba8Frame, Rgba8Writer,
    TileRow, TileWriter,
};
use crate::mesh::Mesh;
use crate::raster::quads::{rasterize_into, PassBuffer};
use crate::raster::{CullMode, SamplePattern, SampleSpread, SetupTriangle, Viewport, WindowVertex};
use crate::resolve::{FilterTable, TileAccumulator};
use crate::tiling::{bin_triangles, Bins, SetupChunk, TileGrid, TileRect, TriangleList};
use crate::{Error, Result};

pub use crate::lanes::MAX_VARYINGS;
pub use crate::program::{
    Derivatives, FnProgram, Fragment, Grad2, Program, QuadFragment, VertexInput,
};
pub use crate::raster::DepthFunc;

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
    /// `program` itself when it is the scenes' textured program
    /// ([`Frame::draw_textured`]): the tile loop then calls its quad stage directly.
    #[cfg(feature = "scene")]
    textured: Option<Arc<crate::scene::TexturedProgram>>,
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
pub struct Frame {
    settings: RenderSettings,
    clear_color: Vec4,
    draws: Vec<DrawCall>,
    /// The last render's setup buffers, for the next render to reuse.
    scratch: Mutex<SetupScratch>,
}

impl Clone for Frame {
    /// The draws and settings; the copy starts with buffers of its own.
    fn clone(&self) -> Self {
        Frame {
            settings: self.settings,
            clear_color: self.clear_color,
            draws: self.draws.clone(),
            scratch: Mutex::default(),
        }
    }
}

/// What a render's setup and binning fill, kept from one render of a frame to the next
/// (as a GL driver keeps its vertex and bin buffers): after the first render at a size,
/// rendering again allocates nothing for them. Fresh buffers for the 2-million-triangle
/// frame faulted in about 100 MB every frame, a quarter of its CPU time in the kernel.
#[derive(Default)]
struct SetupScratch {
    /// One draw's vertex stage outputs (reused draw after draw), [`run_vertex_stage`]'s
    /// layout.
    vertices: Vec<f32>,
    triangles: TriangleList,
    bins: Bins,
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
            scratch: Mutex::default(),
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
            #[cfg(feature = "scene")]
            textured: None,
        });
        Ok(())
    }

    /// [`Frame::draw`] for the scenes' textured program, whose quad stage the tile loop
    /// then calls directly, compiled into its own copies, instead of through `dyn Program`
    /// (the same bits: `the_direct_quad_stage_renders_what_the_dyn_program_renders`).
    #[cfg(feature = "scene")]
    pub(crate) fn draw_textured(
        &mut self,
        mesh: Arc<Mesh>,
        program: Arc<crate::scene::TexturedProgram>,
        state: DrawState,
    ) -> Result<()> {
        self.draw(mesh, program.clone(), state)?;
        if let Some(draw) = self.draws.last_mut() {
            draw.textured = Some(program);
        }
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
        self.render_tiles(&ImageWriter::new(image), progress);
    }

    /// Renders into a GL-like 8-bit frame, encoding the pixels with `encoding` (alpha
    /// linear) as their tiles finish: the same bytes as [`RenderedImage::to_rgba8`] of
    /// [`Frame::render`], without the float image or the per-pixel statistics (the texel
    /// total is kept). Reuses `frame`'s buffer as [`Frame::render_into`] does.
    ///
    /// ```
    /// use glam::Vec4;
    /// use std::sync::Arc;
    /// use texfilter::color::ColorSpace;
    /// use texfilter::framebuffer::Rgba8Frame;
    /// use texfilter::mesh::Mesh;
    /// use texfilter::pipeline::{DrawState, FnProgram, Frame, RenderSettings};
    /// let mut mesh = Mesh::new();
    /// mesh.set_attribute(0, 2, vec![-1.0, -1.0, 3.0, -1.0, -1.0, 3.0]).unwrap();
    /// mesh.set_indices(vec![[0, 1, 2]]);
    /// let program = FnProgram::new(0, |v, _| v.attribute(0), |_| Vec4::new(1.0, 0.5, 0.0, 1.0));
    /// let mut frame = Frame::new(RenderSettings::new(8, 8)).unwrap();
    /// frame.draw(Arc::new(mesh), Arc::new(program), DrawState::default()).unwrap();
    /// let mut out = Rgba8Frame::default();
    /// frame.render_rgba8_into(&mut out, ColorSpace::Linear, &|_, _| {});
    /// assert!(out.pixels.iter().all(|&p| p == [255, 128, 0, 255]));
    /// ```
    pub fn render_rgba8_into(
        &self,
        frame: &mut Rgba8Frame,
        encoding: ColorSpace,
        progress: &(dyn Fn(u64, u64) + Sync),
    ) {
        let n = self.settings.width as usize * self.settings.height as usize;
        frame.width = self.settings.width;
        frame.height = self.settings.height;
        frame.encoding = encoding;
        frame.pixels.resize(n, [0; 4]);
        let writer = Rgba8Writer::new(frame);
        self.render_tiles(&writer, progress);
        frame.texels = writer.texels();
    }

    /// Setup, binning, then every tile rendered (in parallel) into `writer`.
    fn render_tiles(&self, writer: &impl TileWriter, progress: &(dyn Fn(u64, u64) + Sync)) {
        // This frame's buffers; a render of it running at the same time on another thread
        // (or one that panicked and poisoned them) leaves them be and uses its own.
        let mut own = SetupScratch::default();
        let mut kept = self.scratch.try_lock().ok();
        let scratch = kept.as_deref_mut().unwrap_or(&mut own);
        self.setup_triangles(scratch);
        let (triangles, bins) = (&scratch.triangles, &mut scratch.bins);
        let (w, h) = (self.settings.width as i32, self.settings.height as i32);
        let margin = self.settings.pixel_filter.margin();
        let grid = TileGrid::new(w, h, margin);
        bin_triangles(triangles, &grid, bins);
        let bins = &*bins;
        let total = grid.count() as u64;
        let done = AtomicU64::new(0);
        let weights = FilterTable::new(self.settings.pixel_filter);
        // One tile a job (`with_max_len`): rayon's default splits the range into a few
        // runs per thread, which cannot be stolen once they run, so a thread whose run held
        // the tiles of the picture's busy part worked on while the other waited (the
        // spider's frame was 1.2 times as fast on two threads as on one, the plane's 1.7).
        (0..grid.count())
            .into_par_iter()
            .with_max_len(1)
            .for_each(|t| {
                let rect = TileRect::new(&grid, t);
                with_pass_buffer(|pass| {
                    self.render_tile(pass, &rect, triangles, bins.get(t), &weights, writer)
                });
                progress(done.fetch_add(1, Ordering::Relaxed) + 1, total);
            });
    }

    /// Vertex stage, clipping and setup for every draw, in draw order.
    ///
    /// Triangles are clipped and set up in parallel chunks, kept in order, so the
    /// list (and every image) is the same for any thread count; triangles inside the view
    /// volume skip the clipper's polygon (a 2-million-triangle frame spent a fifth of its
    /// time copying polygons and a tenth allocating window vertices one triangle at a time).
    fn setup_triangles(&self, scratch: &mut SetupScratch) {
        /// Triangles per parallel task: enough to amortize the task, few enough to balance.
        const CHUNK: usize = 4096;
        let s = &self.settings;
        let (w, h) = (s.width, s.height);
        let viewport = Viewport {
            width: w,
            height: h,
            samples: SampleSpread::of(&SamplePattern::new(s.samples_per_pixel, s.seed)),
        };
        let mut buffers = scratch.triangles.take_buffers();
        let out = &mut scratch.triangles;
        for (d, draw) in self.draws.iter().enumerate() {
            let n = draw.program.varying_count();
            let stride = 4 + n;
            run_vertex_stage(draw, n, &mut scratch.vertices);
            let vertices = &*scratch.vertices;
            // Vertex i's clip position and varyings.
            let vertex = |i: u32| {
                let v = &vertices[i as usize * stride..][..stride];
                (Vec4::from_slice(v), &v[4..])
            };
            let setup = |positions: [Vec4; 3], varyings: [&[f32]; 3], chunk: &mut SetupChunk| {
                let tri = SetupTriangle::new(
                    positions.map(|p| to_window(p, w, h)),
                    varyings,
                    draw.state.cull,
                    viewport,
                    d as u32,
                    &mut chunk.varyings,
                );
                chunk.triangles.extend(tri);
            };
            // One buffer per chunk of triangles, last frame's where there are enough.
            let indices = draw.mesh.indices();
            let count = indices.len().div_ceil(CHUNK);
            if buffers.len() < count {
                buffers.resize_with(count, SetupChunk::default);
            }
            let mut chunks: Vec<SetupChunk> = buffers.drain(buffers.len() - count..).collect();
            chunks
                .par_iter_mut()
                .zip(indices.par_chunks(CHUNK))
                .for_each(|(set_up, tris)| {
                    set_up.clear(n);
                    set_up.triangles.reserve(tris.len());
                    set_up.varyings.reserve(tris.len() * n);
                    for tri in tris {
                        let [v0, v1, v2] = tri.map(vertex);
                        let positions = [v0.0, v1.0, v2.0];
                        if trivially_inside(positions) {
                            setup(positions, [v0.1, v1.1, v2.1], set_up);
                            continue;
                        }
                        if trivially_outside(positions) {
                            continue;
                        }
                        let corners = [v0, v1, v2].map(|(p, v)| ClipVertex::new(p, v));
                        let poly = clip_triangle(&corners, n);
                        let pv = poly.vertices();
                        for k in 1..pv.len().saturating_sub(1) {
                            let corners = [&pv[0], &pv[k], &pv[k + 1]];
                            let varyings = corners.map(|v| &v.varyings[..n]);
                            setup(corners.map(|v| v.position), varyings, set_up);
                        }
                    }
                });
            for chunk in chunks {
                out.push_chunk(chunk);
            }
        }
        // Buffers this frame did not need, kept (empty) for a later one that does.
        for spare in buffers {
            out.push_chunk(spare);
        }
    }

    /// Renders one tile: every pass of its samples (clear, rasterize, shade), the resolve
    /// and the write-out, as x86-64-v3 code where the CPU has it ([`crate::cpu`]).
    fn render_tile(
        &self,
        pass: &mut PassBuffer,
        rect: &TileRect,
        triangles: &TriangleList,
        bin: Option<&[u32]>,
        weights: &FilterTable,
        out: &impl TileWriter,
    ) {
        dispatch!(self.render_tile_body(pass, rect, triangles, bin, weights, out))
    }

    /// Rasterizes and shades the tile's triangles `bin` into the pass buffer, as x86-64-v3
    /// code where the CPU has it.
    ///
    /// Out of line, with its own [`dispatch!`], although the tile loop around it is v3 code
    /// already: [`Frame::render_tile_body`] runs a pass from two places (one sample, or
    /// each of several) and is compiled once per [`TileWriter`], so a pass inlined into it
    /// put four copies of the rasterizer and the lookups into each code level's tile
    /// loop. Those copies were most of the library's build time. The call and the CPU
    /// check cost nothing next to a pass over a tile.
    #[inline(never)]
    fn render_pass(&self, pass: &mut PassBuffer, triangles: &TriangleList, bin: &[u32]) {
        dispatch!(const V3 => self.render_pass_body::<V3>(pass, triangles, bin))
    }

    /// [`Frame::render_pass`]'s work, compiled into each of its copies (`V3`: whether this
    /// is the x86-64-v3 copy, see [`dispatch!`]).
    ///
    /// (A method, not a closure: a closure is a function of its own, and one called twice
    /// may stay out of line, compiled for the baseline only, without its caller's v3
    /// features; closures cannot be marked `#[inline(always)]` on stable Rust.)
    #[inline(always)]
    fn render_pass_body<const V3: bool>(
        &self,
        pass: &mut PassBuffer,
        triangles: &TriangleList,
        bin: &[u32],
    ) {
        for (tri, qf) in triangles.in_bin(bin) {
            let draw = &self.draws[tri.draw as usize];
            let depth_test = draw.state.depth_test.then_some(draw.state.depth_func);
            #[cfg(feature = "scene")]
            if let Some(program) = &draw.textured {
                program.rasterize_into::<V3>(pass, tri, qf, depth_test, self.settings.derivatives);
                continue;
            }
            rasterize_into(
                pass,
                tri,
                qf,
                &*draw.program,
                depth_test,
                self.settings.derivatives,
            );
        }
    }

    /// [`Frame::render_tile`]'s work, compiled into each of its copies.
    #[inline(always)]
    fn render_tile_body<W: TileWriter>(
        &self,
        pass: &mut PassBuffer,
        rect: &TileRect,
        triangles: &TriangleList,
        bin: Option<&[u32]>,
        weights: &FilterTable,
        out: &W,
    ) {
        let s = &self.settings;
        let pattern = SamplePattern::new(s.samples_per_pixel, s.seed);
        pass.resize_for(rect.region());
        let Some(bin) = bin else {
            self.write_clear_tile(pass, rect, out);
            return;
        };
        if pattern.samples() == 1 && s.pixel_filter == PixelFilter::Box {
            // One sample, box resolve: the pass is the tile (the region has no margin).
            let per_pixel = W::READS_PIXEL_STATS;
            pass.reset(self.clear_color, &pattern, 0, per_pixel);
            self.render_pass(pass, triangles, bin);
            for (row, y) in (rect.y0..rect.y1).enumerate() {
                let row = pass_row(pass, row * pass.width..(row + 1) * pass.width, per_pixel);
                // SAFETY: this tile's own pixels; tiles are disjoint.
                unsafe { out.write_row(rect.x0, y, row) };
            }
            if !per_pixel {
                out.add_texels(pass.texel_total);
            }
            return;
        }
        let mut acc = TileAccumulator::new(rect, s.pixel_filter, weights);
        for sample in 0..pattern.samples() {
            pass.reset(self.clear_color, &pattern, sample, true);
            self.render_pass(pass, triangles, bin);
            acc.gather(pass);
        }
        acc.finish(self.clear_color, |y, pixels, texels, coverage| {
            let row = TileRow {
                pixels,
                texels,
                coverage: Coverage::Counts(coverage),
            };
            // SAFETY: this tile's own pixels; tiles are disjoint.
            unsafe { out.write_row(rect.x0, y, row) };
        });
    }

    /// Writes a tile that no triangle reaches, nor its pixel filter's margin: every sample
    /// in it is the clear colour, so every pixel is exactly that, with nothing covered and
    /// no texels fetched, and no pass is run. (The 512-sample reference ran every pass over
    /// the grazing plane's sky.)
    #[inline(always)]
    fn write_clear_tile<W: TileWriter>(&self, pass: &mut PassBuffer, rect: &TileRect, out: &W) {
        // One row of the (resized) pass buffer, written to each of the tile's rows.
        let width = (rect.x1 - rect.x0) as usize;
        pass.color[..width].fill(self.clear_color);
        pass.texels[..width].fill(0);
        pass.hit[..width].fill(false);
        for y in rect.y0..rect.y1 {
            let row = pass_row(pass, 0..width, W::READS_PIXEL_STATS);
            // SAFETY: this tile's own pixels; tiles are disjoint.
            unsafe { out.write_row(rect.x0, y, row) };
        }
    }
}

/// Pixels `src` of a one-sample pass as a tile row: with their texel counts and hits, or
/// colours only for a writer that reads neither ([`TileWriter::READS_PIXEL_STATS`]).
#[inline(always)]
fn pass_row(pass: &PassBuffer, src: std::ops::Range<usize>, per_pixel: bool) -> TileRow<'_> {
    if !per_pixel {
        return TileRow::colors_only(&pass.color[src]);
    }
    TileRow {
        pixels: &pass.color[src.clone()],
        texels: &pass.texels[src.clone()],
        coverage: Coverage::Hits(&pass.hit[src]),
    }
}

thread_local! {
    /// Each thread's pass buffer, kept from tile to tile and from frame to frame: a frame
    /// allocates nothing for its passes once its threads have rendered one of its size.
    /// (`for_each_init` made one per rayon job, and a 256x256 frame splits into dozens.)
    static PASS_BUFFER: RefCell<PassBuffer> = RefCell::new(PassBuffer::default());
}

/// Runs `f` on this thread's pass buffer, or on a new one when it is in use (a frame
/// rendered from inside a tile's shader: not done by the library, but not ruled out).
fn with_pass_buffer(f: impl FnOnce(&mut PassBuffer)) {
    PASS_BUFFER.with(|cell| match cell.try_borrow_mut() {
        Ok(mut pass) => f(&mut pass),
        Err(_) => f(&mut PassBuffer::default()),
    })
}

/// Runs `draw`'s vertex stage (its program has `n` varyings) into `out`: each vertex's clip
/// position then its varyings, 4 + n floats a vertex.
///
/// Sized to the program, not to the most varyings a program may have: 80 bytes a vertex
/// wrote and read back 80 MB a frame for the 1-million-vertex plane, where its 2
/// varyings need 24. `out` is reused from draw to draw and frame to frame (resizing it to
/// the same length writes nothing); each chunk is zeroed just before its vertices run.
fn run_vertex_stage(draw: &DrawCall, n: usize, out: &mut Vec<f32>) {
    /// Vertices per parallel task: a small mesh's run on this thread, without waking the
    /// others for a few microseconds of work.
    const CHUNK: usize = 4096;
    let stride = 4 + n;
    out.resize(draw.vertex_count * stride, 0.0);
    out.par_chunks_mut(CHUNK * stride)
        .enumerate()
        .for_each(|(c, chunk)| {
            // Zeros where a program leaves a varying unwritten, as in a fresh buffer (one
            // fill a chunk: a fill of each vertex's few varyings was a call to memset).
            chunk.fill(0.0);
            for (j, v) in chunk.chunks_exact_mut(stride).enumerate() {
                let (position, varyings) = v.split_at_mut(4);
                let input = VertexInput::new(&draw.mesh, c * CHUNK + j);
                position.copy_from_slice(&draw.program.vertex(&input, varyings).to_array());
            }
        });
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
