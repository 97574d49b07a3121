//! The comparison: every filter of a scene and its reference rendered, measured and
//! gathered ([`compare`]), with the figures the page shows.

use std::time::Instant;

use image::RgbaImage;

use crate::color::ColorSpace;
use crate::framebuffer::{PixelFilter, RenderedImage};
use crate::reference::{self, ReferenceOptions};
use crate::sampler::{Filter, MipmapFilter};
use crate::scene::{Scene, View};
use crate::Result;

use super::measure::{measure_filter, FilterMeasurement, OutsideImage};
use super::options::CompareOptions;
use super::shimmer::Shimmer;

/// An image a front end adds to the report (the demo's high-resolution view, the box
/// reference): written as `file`, shown with `label` and `caption`.
#[derive(Clone, Debug)]
pub struct ExtraFigure {
    /// File name inside the report directory (PNG).
    pub file: String,
    /// Short label under the image.
    pub label: String,
    /// One-sentence explanation.
    pub caption: String,
    /// The picture (8-bit, any size: it is shown at the size of the others).
    pub image: RgbaImage,
}

/// A figure of the page's first section: a file of the report with a label and caption.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct FigureRef {
    /// File name inside the report directory.
    pub file: String,
    /// Short label under the image.
    pub label: String,
    /// One-sentence explanation (may be empty).
    pub caption: String,
}

/// Everything a report shows.
#[derive(Clone, Debug)]
pub struct Comparison {
    /// Title of the page.
    pub title: String,
    /// The scene's name.
    pub scene_name: String,
    /// Colour space the images are encoded in.
    pub color_space: ColorSpace,
    /// How the reference was rendered.
    pub reference_options: ReferenceOptions,
    /// The reference.
    pub reference: RenderedImage,
    /// Milliseconds the reference took.
    pub reference_ms: f64,
    /// PSNR (fully covered pixels) between the reference and one with another seed.
    pub noise_floor_psnr: f64,
    /// Further references (same samples and seed, other pixel filters) that every filter is
    /// also scored against (`FilterMeasurement::psnr_other`).
    pub other_references: Vec<(PixelFilter, RenderedImage)>,
    /// Every filter, measured.
    pub filters: Vec<FilterMeasurement>,
    /// The rounded mip level of bilinear-mip-nearest.
    pub mip_level: RenderedImage,
    /// The continuous mip level of trilinear.
    pub mip_level_continuous: RenderedImage,
    /// Levels of the scene's texture pyramid (for the mip-level legend).
    pub texture_levels: usize,
    /// Region (x, y, width, height) of the enlarged crops.
    pub crop: (u32, u32, u32, u32),
    /// Extra images, written and shown beside the rest.
    pub extras: Vec<ExtraFigure>,
    /// If set, a first section of the page showing these figures in this order.
    pub lecture: Vec<FigureRef>,
    /// Paragraphs of plain text shown under the title.
    pub notes: Vec<String>,
    /// Quality against cost of each family's filter as its LOD bias changes.
    pub curves: Vec<BiasCurve>,
    /// The filters along a camera path, if measured (`report::measure_shimmer`).
    pub shimmer: Option<Shimmer>,
    /// Images rendered elsewhere, scored against the same references
    /// (`report::score_outside`), listed under the filters.
    pub outside: Vec<OutsideImage>,
}

/// One filter measured at several LOD biases.
#[derive(Clone, Debug, PartialEq)]
pub struct BiasCurve {
    /// The filter.
    pub filter: Filter,
    /// `(lod bias, PSNR over the fully covered pixels, texels per fully covered pixel)`,
    /// in the order of `CompareOptions::lod_bias_curve`.
    pub points: Vec<(f32, f64, f64)>,
}

/// Progress of [`compare`]: `(stage, done, total)`, called from worker threads.
pub type Progress<'a> = &'a (dyn Fn(&str, u64, u64) + Sync);

/// Renders the reference, its noise floor, every filter of `opts` and the mip-level views
/// of `scene`, and measures each filter against the reference.
pub fn compare(scene: &Scene, opts: &CompareOptions, progress: Progress) -> Result<Comparison> {
    opts.validate()?;
    let ref_opts = opts.reference;
    let start = Instant::now();
    let reference = reference::render(scene, &ref_opts, &|d, t| progress("reference", d, t))?;
    let reference_ms = start.elapsed().as_secs_f64() * 1e3;
    let noise_floor_psnr = reference::noise_floor(scene, &ref_opts, &reference, &|d, t| {
        progress("noise floor", d, t)
    })?;
    let mut other_references = Vec::new();
    for pf in opts.other_reference_filters() {
        let o = ReferenceOptions {
            pixel_filter: pf,
            ..ref_opts
        };
        let stage = format!("{pf} reference");
        let image = reference::render(scene, &o, &|d, t| progress(&stage, d, t))?;
        other_references.push((pf, image));
    }
    let others8: Vec<(RgbaImage, Vec<bool>)> = other_references
        .iter()
        .map(|(_, r)| (r.to_rgba8(scene.color_space()), r.fully_covered()))
        .collect();
    let total = opts.filters.len() as u64;
    let mut filters = Vec::new();
    for (i, &f) in opts.filters.iter().enumerate() {
        progress("filters", i as u64, total);
        let render = opts.render_options(f, View::Color);
        let mut m = measure_filter(scene, f, &render, &reference, opts.timing_repeats)?;
        let image8 = m.image.to_rgba8(scene.color_space());
        for (r8, mask) in &others8 {
            m.psnr_other
                .push(crate::metrics::psnr(r8, &image8, Some(mask))?);
        }
        filters.push(m);
    }
    progress("filters", total, total);
    let curves = bias_curves(scene, opts, &reference, &filters, progress)?;
    let mip_level =
        scene.render(&opts.render_options(Filter::BilinearMipNearest, View::MipLevel))?;
    let mip_level_continuous =
        scene.render(&opts.render_options(Filter::Trilinear, View::MipLevelContinuous))?;
    let crop = crop_region(&reference, &filters, scene.color_space());
    Ok(Comparison {
        title: format!("texfilter: {}", scene.name),
        scene_name: scene.name.clone(),
        color_space: scene.color_space(),
        reference_options: ref_opts,
        reference,
        reference_ms,
        noise_floor_psnr,
        other_references,
        filters,
        mip_level,
        mip_level_continuous,
        texture_levels: scene.texture.level_count(),
        crop,
        extras: Vec::new(),
        lecture: Vec::new(),
        notes: Vec::new(),
        curves,
        shimmer: None,
        outside: Vec::new(),
    })
}

/// Each representative filter at each bias of `opts.lod_bias_curve` (added to
/// `opts.lod_bias`): its PSNR against `reference` and its texels per pixel. Bias 0 is the
/// render already `measured`, not rendered again.
fn bias_curves(
    scene: &Scene,
    opts: &CompareOptions,
    reference: &RenderedImage,
    measured: &[FilterMeasurement],
    progress: Progress,
) -> Result<Vec<BiasCurve>> {
    let filters = if opts.lod_bias_curve.is_empty() {
        Vec::new()
    } else {
        opts.representative_filters()
    };
    let cs = scene.color_space();
    let reference8 = reference.to_rgba8(cs);
    let covered = reference.fully_covered();
    let total = (filters.len() * opts.lod_bias_curve.len()) as u64;
    let mut done = 0;
    let mut curves = Vec::new();
    for filter in filters {
        let mut points = Vec::new();
        for &bias in &opts.lod_bias_curve {
            progress("LOD bias curves", done, total);
            done += 1;
            if let Some(m) = measured.iter().find(|m| m.filter == filter && bias == 0.0) {
                points.push((bias, m.errors.psnr_covered, m.texels_per_pixel));
                continue;
            }
            let mut render = opts.render_options(filter, View::Color);
            render.sampler.lod_bias = opts.lod_bias + bias;
            let image = scene.render(&render)?;
            let psnr = crate::metrics::psnr(&reference8, &image.to_rgba8(cs), Some(&covered))?;
            points.push((bias, psnr, image.mean_texels(Some(&covered))));
        }
        curves.push(BiasCurve { filter, points });
    }
    progress("LOD bias curves", total, total);
    Ok(curves)
}

/// The crop window where the filters disagree most: the window (about a fifth of the
/// image wide, two thirds as tall) of fully covered pixels with the largest summed
/// standard deviation of the 8-bit values across the mipmapped filters (nearest and
/// bilinear alias everywhere and would only point at the far field). On a ground plane
/// this is the band below the horizon where mipmapping, anisotropic filtering and EWA part.
fn crop_region(
    reference: &RenderedImage,
    filters: &[FilterMeasurement],
    cs: ColorSpace,
) -> (u32, u32, u32, u32) {
    let (w, h) = (reference.width, reference.height);
    let cw = (w / 5).max(8).min(w);
    let ch = (cw * 2 / 3).max(1).min(h);
    let covered = reference.fully_covered();
    let mipmapped: Vec<&FilterMeasurement> = filters
        .iter()
        .filter(|f| f.filter.sampler().mipmap_filter != MipmapFilter::None)
        .collect();
    let chosen: Vec<&FilterMeasurement> = if mipmapped.len() >= 2 {
        mipmapped
    } else {
        filters.iter().collect()
    };
    let images: Vec<RgbaImage> = chosen.iter().map(|f| f.image.to_rgba8(cs)).collect();
    let spread = pixel_spread(&images, &covered, w, h);
    best_window(&spread, w, h, cw, ch)
}

/// Per pixel: the standard deviation across `images` (mean over RGB), 0 where not covered.
fn pixel_spread(images: &[RgbaImage], covered: &[bool], w: u32, h: u32) -> Vec<f64> {
    let n = images.len().max(1) as f64;
    (0..(w * h) as usize)
        .map(|i| {
            if !covered[i] {
                return 0.0;
            }
            (0..3)
                .map(|c| {
                    let vals = images.iter().map(|img| img.as_raw()[i * 4 + c] as f64);
                    let mean = vals.clone().sum::<f64>() / n;
                    (vals.map(|v| (v - mean) * (v - mean)).sum::<f64>() / n).sqrt()
                })
                .sum::<f64>()
                / 3.0
        })
        .collect()
}

/// The `cw` x `ch` window with the largest sum of `values` (a summed-area table).
fn best_window(values: &[f64], w: u32, h: u32, cw: u32, ch: u32) -> (u32, u32, u32, u32) {
    let (wu, hu) = (w as usize, h as usize);
    let mut sat = vec![0.0; (wu + 1) * (hu + 1)];
    for y in 0..hu {
        for x in 0..wu {
            sat[(y + 1) * (wu + 1) + x + 1] =
                values[y * wu + x] + sat[y * (wu + 1) + x + 1] + sat[(y + 1) * (wu + 1) + x]
                    - sat[y * (wu + 1) + x];
        }
    }
    let at = |x: usize, y: usize| sat[y * (wu + 1) + x];
    let (cwu, chu) = (cw as usize, ch as usize);
    let mut best = (f64::NEG_INFINITY, 0, 0);
    for y in 0..=hu - chu {
        for x in 0..=wu - cwu {
            let s = at(x + cwu, y + chu) - at(x, y + chu) - at(x + cwu, y) + at(x, y);
            if s > best.0 {
                best = (s, x, y);
            }
        }
    }
    (best.1 as u32, best.2 as u32, cw, ch)
}

/// Scores `image` (8-bit, encoded in the comparison's colour space, the reference's size)
/// against `c`'s references, as [`measure_filter`] scores a render.
pub fn score_outside(c: &Comparison, label: &str, image: &RgbaImage) -> Result<OutsideImage> {
    let covered = c.reference.fully_covered();
    let cs = c.color_space;
    let (errors, _) = crate::metrics::compare_images(&c.reference.to_rgba8(cs), image, &covered)?;
    // Each further reference over its own fully covered pixels, as `compare` scores the
    // filters.
    let psnr_other = c
        .other_references
        .iter()
        .map(|(_, r)| crate::metrics::psnr(&r.to_rgba8(cs), image, Some(&r.fully_covered())))
        .collect::<Result<Vec<_>>>()?;
    Ok(OutsideImage {
        label: label.to_string(),
        errors,
        psnr_other,
    })
}
