//! # texfilter
//!
//! A CPU rasterizer for textured triangle meshes built around texture filtering done right:
//! every filter of a graphics course's texture-filtering lecture (nearest, bilinear, mip
//! pyramids, nearest-level and trilinear mipmapping, GPU-style anisotropic, EWA), a
//! supersampled ground truth to measure them against, and the pictures and numbers that
//! show the difference.
//!
//! The stages, top to bottom (one module each): [`texture`] (images and mip pyramids),
//! [`sampler`] (sampler state and filters), [`clip`] and [`raster`] (clipping, fixed-point
//! rasterization in 2x2 quads), [`pipeline`] (typed programs, frames, the renderer),
//! [`api`] (the course-starter-code facade); [`batch`] runs many lookups at once on all cores.
#![warn(missing_docs)]

pub mod api;
pub mod batch;
pub mod clip;
pub mod color;
pub mod cpu;
pub mod error;
pub mod framebuffer;
pub mod lanes;
pub mod mesh;
#[cfg(feature = "metrics")]
pub mod metrics;
pub mod pipeline;
pub mod pixel_filter;
pub mod program;
pub mod raster;
#[cfg(feature = "metrics")]
pub mod reference;
#[cfg(feature = "report")]
pub mod report;
pub mod resolve;
pub mod sampler;
#[cfg(feature = "scene")]
pub mod scene;
pub mod texture;
mod tiling;
pub mod viz;

pub use error::{Error, Result};

/// Everything a course's starter code needs, in one `use`:
///
/// ```
/// use texfilter::prelude::*;
///
/// let mut r = Rasterizer::new(64, 64, 1)?;
/// let program = r.create_shader_program(vs_texture(), fs_texture());
/// let quad = r.create_object();
/// r.set_vertex_attribs(quad, 0, &[
///     Vec4::new(-1.0, -1.0, 0.0, 1.0), Vec4::new(1.0, -1.0, 0.0, 1.0),
///     Vec4::new(1.0, 1.0, 0.0, 1.0), Vec4::new(-1.0, 1.0, 0.0, 1.0),
/// ])?;
/// r.set_vertex_attribs(quad, 1, &[
///     Vec2::new(0.0, 1.0), Vec2::new(1.0, 1.0), Vec2::new(1.0, 0.0), Vec2::new(0.0, 0.0),
/// ])?;
/// r.set_triangle_indices(quad, &[[0, 1, 2], [0, 2, 3]])?;
/// let checker = Texture::checker_default();
/// r.use_shader_program(program)?;
/// r.set_uniform(program, "tex", (checker, Filter::Trilinear.sampler()))?;
/// r.draw_object(quad)?;
/// let image = r.render();
/// assert_eq!(image.pixel(0, 0), Vec4::ONE); // the checker's top-left texel is white
/// # Ok::<(), texfilter::Error>(())
/// ```
pub mod prelude {
    pub use crate::api::*;
    pub use crate::color::ColorSpace;
    pub use crate::framebuffer::{PixelFilter, RenderedImage};
    pub use crate::pipeline::{Derivatives, RenderSettings};
    pub use crate::sampler::{AddressMode, Filter, FilterMode, MipmapFilter, SamplerDescriptor};
    pub use crate::texture::Texture;
    pub use crate::{Error, Result};
    pub use glam::{Mat4, Vec2, Vec3, Vec4};
}
