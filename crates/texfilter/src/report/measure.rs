//! Measuring a filter: render a scene with it (timed), score the render against the
//! reference. Experiment code, so it lives on the report side; the error measures
//! themselves are in [`crate::metrics`].

use std::time::Instant;

use crate::framebuffer::RenderedImage;
use crate::metrics::{compare_images, ErrorMetrics};
use crate::sampler::Filter;
use crate::scene::{RenderOptions, Scene};
use crate::Result;

/// One filter measured against the reference.
#[derive(Clone, Debug)]
pub struct FilterMeasurement {
    /// The filter.
    pub filter: Filter,
    /// Its render.
    pub image: RenderedImage,
    /// Its errors.
    pub errors: ErrorMetrics,
    /// Its FLIP map (one value in [0, 1] per pixel).
    pub flip_map: Vec<f32>,
    /// Mean texels fetched per fully covered pixel.
    pub texels_per_pixel: f64,
    /// Milliseconds per frame: the median of the timed renders.
    pub ms_per_frame: f64,
    /// PSNR (dB, fully covered pixels) against each of the comparison's further
    /// references, in their order (`Comparison::other_references`).
    pub psnr_other: Vec<f64>,
}

/// Renders `scene` with `opts` (the filter's render options) `repeats` times (at least
/// once), timing each, and measures the render against `reference`.
pub fn measure_filter(
    scene: &Scene,
    filter: Filter,
    opts: &RenderOptions,
    reference: &RenderedImage,
    repeats: u32,
) -> Result<FilterMeasurement> {
    let frame = scene.frame(opts)?;
    let mut times = Vec::new();
    let mut image = None;
    for _ in 0..repeats.max(1) {
        let start = Instant::now();
        let rendered = frame.render();
        times.push(start.elapsed().as_secs_f64() * 1e3);
        image = Some(rendered);
    }
    let image = image.expect("rendered at least once");
    times.sort_by(f64::total_cmp);
    let covered = reference.fully_covered();
    let cs = scene.color_space();
    let (errors, flip_map) =
        compare_images(&reference.to_rgba8(cs), &image.to_rgba8(cs), &covered)?;
    Ok(FilterMeasurement {
        filter,
        texels_per_pixel: image.mean_texels(Some(&covered)),
        ms_per_frame: times[times.len() / 2],
        errors,
        flip_map,
        image,
        psnr_other: Vec::new(),
    })
}

/// An image rendered elsewhere (Mesa's `bench/mesa` output, a GPU's screenshot), scored
/// against the comparison's references like a filter: the report lists it under the
/// filters, with no cost (its renderer's count of texels is unknown).
#[derive(Clone, Debug)]
pub struct OutsideImage {
    /// What rendered it, as the table shows it (e.g. "mesa-llvmpipe aniso16").
    pub label: String,
    /// Its errors against the main reference.
    pub errors: ErrorMetrics,
    /// PSNR (dB, fully covered pixels) against each further reference.
    pub psnr_other: Vec<f64>,
}
