//! The ground truth of docs/design.md: the scene rendered through the pipeline's own stratified
//! jittered supersampling, every sample shaded with a bilinear lookup at level 0 (no mip
//! pyramid, so nothing is prefiltered), resolved with a pixel filter; and its noise floor.
//!
//! Using the pipeline itself (rather than a separate ray tracer) means the reference and
//! the filters share geometry, clipping, coverage and colour handling exactly: the only
//! difference measured is texture filtering.

use crate::framebuffer::{PixelFilter, RenderedImage};
use crate::metrics;
use crate::sampler::Filter;
use crate::scene::{RenderOptions, Scene, View};
use crate::Result;

/// Samples per pixel of the reference unless told otherwise (the lecture's 512).
pub const DEFAULT_SPP: u32 = 512;

/// Seed of the reference's sample pattern unless told otherwise.
pub const DEFAULT_SEED: u64 = 1;

/// How the reference is rendered.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct ReferenceOptions {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Samples per pixel (stratified and jittered).
    pub samples_per_pixel: u32,
    /// Resolve filter: gaussian ranks filters, box is the lecture's (see docs/design.md).
    pub pixel_filter: PixelFilter,
    /// Seed of the sample pattern: the same seed gives the same image.
    pub seed: u64,
}

impl ReferenceOptions {
    /// The defaults of docs/design.md at the given size: 512 samples, gaussian, seed 1.
    pub fn new(width: u32, height: u32) -> Self {
        ReferenceOptions {
            width,
            height,
            samples_per_pixel: DEFAULT_SPP,
            pixel_filter: PixelFilter::Gaussian,
            seed: DEFAULT_SEED,
        }
    }

    /// The render options of the reference: bilinear at level 0, `samples_per_pixel`
    /// samples. Derivatives do not matter: with no mip pyramid and the same filter for
    /// magnification and minification no level of detail is ever used.
    pub fn render_options(&self) -> RenderOptions {
        RenderOptions {
            samples_per_pixel: self.samples_per_pixel,
            pixel_filter: self.pixel_filter,
            seed: self.seed,
            view: View::Color,
            ..RenderOptions::new(self.width, self.height, Filter::Bilinear.sampler())
        }
    }

    /// The same reference with another seed.
    pub fn with_seed(self, seed: u64) -> Self {
        ReferenceOptions { seed, ..self }
    }

    /// The seed of the second reference that measures the noise floor: the next one (the
    /// pattern hashes the seed, so neighbouring seeds give unrelated jitter).
    pub fn noise_floor_seed(&self) -> u64 {
        self.seed.wrapping_add(1)
    }
}

/// Renders the reference of `scene`; `progress(done, total)` is called as tiles complete
/// (from worker threads) so a front end can draw a bar.
pub fn render(
    scene: &Scene,
    opts: &ReferenceOptions,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<RenderedImage> {
    Ok(scene
        .frame(&opts.render_options())?
        .render_with_progress(progress))
}

/// The noise floor of `reference` (rendered with `opts`): the PSNR over its fully covered
/// pixels between it and a second reference with another seed. A filter whose PSNR comes
/// near this number is as close to the truth as the reference can tell.
pub fn noise_floor(
    scene: &Scene,
    opts: &ReferenceOptions,
    reference: &RenderedImage,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<f64> {
    let other = render(scene, &opts.with_seed(opts.noise_floor_seed()), progress)?;
    let cs = scene.color_space();
    let mask = reference.fully_covered();
    metrics::psnr(&reference.to_rgba8(cs), &other.to_rgba8(cs), Some(&mask))
}
