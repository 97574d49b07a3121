//! Textures: texel storage and the mip pyramid. How each level is made from the one
//! above is in `texture/pyramid.rs`; reading image files with
//! limits that follow the file's size is `texture/decode.rs`.
//!
//! Storage decision: 8-bit sources (every image file, the procedural checker) keep every
//! level in 8 bits per channel, as a GPU does: [`TexelFormat::Rgba8UnormSrgb`] for sRGB
//! colour (decoded to linear per fetch through a 256-entry table, so filtering still
//! happens in linear light) and [`TexelFormat::Rgba8Unorm`] for linear data. A pyramid
//! then costs 4/3 of the RGBA8 level 0, and four texels share a 16-byte cache slot that an
//! f32 texel fills alone (a 512x512 level 0 is 1 MiB instead of 4 MiB: it stays in L2).
//! Levels are averaged in f32 from the exact (unrounded) level above and rounded once.
//! Float sources ([`Level::new`]) keep [`TexelFormat::Rgba32Float`]: exact, 4x the bytes.

mod decode;
mod pyramid;
mod storage;

pub use decode::{texel_limit, TextureLimits, TEXELS_PER_FILE_BYTE, TEXEL_FLOOR};
pub use pyramid::DownsampleFilter;
pub use storage::{Level, TexelFormat, Texture, DEFAULT_MAX_TEXTURE_SIDE};
