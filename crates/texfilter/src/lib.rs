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
//! [`api`] (the course-starter-code facade).
#![warn(missing_docs)]

pub mod api;
pub mod clip;
pub mod color;
pub mod error;
pub mod framebuffer;
pub mod lanes;
pub mod mesh;
pub mod metrics;
pub mod pipeline;
pub mod program;
pub mod raster;
pub mod reference;
pub mod report;
pub mod resolve;
pub mod sampler;
pub mod scene;
pub mod texture;
mod tiling;
pub mod viz;

pub use error::{Error, Result};
