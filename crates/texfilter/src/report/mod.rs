//! The comparison report: render every filter and the reference of a scene, measure them
//! ([`compare`]), and write the result as a directory of pictures, tables and a
//! self-contained page ([`write_report`]) or as a terminal table ([`format_table`]).
//!
//! The computation and the writing are separate so front ends (the CLI's `compare` and
//! `demo`, later Python) can add figures of their own ([`Comparison::extras`],
//! [`Comparison::lecture`]) before writing.

mod comparison;
mod files;
mod html;
mod measure;
mod options;
mod plot;
mod shimmer;
mod tables;

pub use comparison::{compare, score_outside, BiasCurve, Comparison, ExtraFigure, FigureRef};
pub use files::*;
pub use measure::{measure_filter, FilterMeasurement, OutsideImage};
pub use options::CompareOptions;
pub use shimmer::{
    animated_png, measure_along, measure_shimmer, temporal_error, CameraPath, FilterShimmer,
    Shimmer,
};
pub use tables::{
    format_table, metrics_csv, metrics_json, reference_summary, verdicts, CSV_COLUMNS,
};

use std::path::{Path, PathBuf};

use image::RgbaImage;

use crate::framebuffer::write_atomic;
use crate::viz;
use crate::{Error, Result};

/// Every file of the report with its bytes, in writing order (the page last, so a page
/// exists only when everything it shows does).
fn report_files(c: &Comparison) -> Result<Vec<(String, Vec<u8>)>> {
    let cs = c.color_space;
    let (w, h) = (c.reference.width, c.reference.height);
    let mut files: Vec<(String, RgbaImage)> = vec![
        (REFERENCE_FILE.into(), c.reference.to_rgba8(cs)),
        (MIP_LEVEL_FILE.into(), c.mip_level.to_rgba8(cs)),
        (
            MIP_LEVEL_CONTINUOUS_FILE.into(),
            c.mip_level_continuous.to_rgba8(cs),
        ),
    ];
    for e in &c.extras {
        files.push((e.file.clone(), e.image.clone()));
    }
    let cost_max = log_cost(
        c.filters
            .iter()
            .flat_map(|f| f.image.texels.iter())
            .copied()
            .max()
            .unwrap_or(0),
    );
    for f in &c.filters {
        files.push((render_file(f.filter), f.image.to_rgba8(cs)));
        files.push((error_file(f.filter), viz::heat_map(&f.flip_map, w, h, 1.0)));
        let cost: Vec<f32> = f.image.texels.iter().map(|&t| log_cost(t)).collect();
        files.push((cost_file(f.filter), viz::heat_map(&cost, w, h, cost_max)));
    }
    let crops: Vec<(String, RgbaImage)> = files
        .iter()
        .filter(|(name, _)| !name.starts_with("error-") && !name.starts_with("cost-"))
        .map(|(name, img)| (crop_file(name), enlarge_crop(img, c.crop, w)))
        .collect();
    files.extend(crops);
    let mut out = Vec::new();
    for (name, img) in files {
        out.push((name, png_bytes(&img)?));
    }
    if let Some(s) = &c.shimmer {
        out.push((
            REFERENCE_ANIMATION_FILE.into(),
            animated_png(&s.reference, ANIMATION_FPS)?,
        ));
        for f in &s.filters {
            out.push((
                animation_file(f.filter),
                animated_png(&f.frames, ANIMATION_FPS)?,
            ));
        }
    }
    out.push((PLOT_FILE.into(), plot::quality_vs_cost(c)?.into_bytes()));
    if !c.curves.is_empty() {
        out.push((BIAS_PLOT_FILE.into(), plot::bias_curves(c)?.into_bytes()));
    }
    out.push((JSON_FILE.into(), metrics_json(c)?.into_bytes()));
    out.push((CSV_FILE.into(), metrics_csv(c).into_bytes()));
    let names: Vec<String> = out.iter().map(|(n, _)| n.clone()).collect();
    out.push((PAGE_FILE.into(), html::page(c, &names).into_bytes()));
    Ok(out)
}

/// The cost picture's scale: log2(1 + texels), so 1 and 1000 texels both read.
fn log_cost(texels: u32) -> f32 {
    (1.0 + texels as f32).log2()
}

/// The crop `(x, y, w, h)` (in pixels of an image `base_width` wide) of `img`, scaled to
/// `img`'s own resolution, enlarged with nearest-neighbour to a fixed display size so each
/// pixel shows as a block.
fn enlarge_crop(img: &RgbaImage, crop: (u32, u32, u32, u32), base_width: u32) -> RgbaImage {
    let s = img.width() as f64 / base_width as f64;
    let scale = |v: u32| ((v as f64 * s).round() as u32).max(1);
    let x = scale(crop.0).min(img.width() - 1);
    let y = scale(crop.1).min(img.height() - 1);
    let cw = scale(crop.2).min(img.width() - x);
    let ch = scale(crop.3).min(img.height() - y);
    let view = image::imageops::crop_imm(img, x, y, cw, ch).to_image();
    let factor = (CROP_DISPLAY_WIDTH / crop.2).max(1);
    image::imageops::resize(
        &view,
        crop.2 * factor,
        crop.3 * factor,
        image::imageops::FilterType::Nearest,
    )
}

/// Width the crops are enlarged to (roughly; an integer factor of the crop's width).
const CROP_DISPLAY_WIDTH: u32 = 256;

fn png_bytes(img: &RgbaImage) -> Result<Vec<u8>> {
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .map_err(|e| Error::invalid(format!("cannot encode PNG: {e}")))?;
    Ok(bytes)
}

/// Writes the report into `dir` (created if missing; existing files of the same names are
/// replaced). Every file is written atomically; `index.html` comes last. Returns the
/// paths written.
pub fn write_report(dir: &Path, c: &Comparison) -> Result<Vec<PathBuf>> {
    let files = report_files(c)?;
    std::fs::create_dir_all(dir).map_err(|cause| Error::Io {
        path: dir.to_path_buf(),
        cause,
    })?;
    let mut written = Vec::new();
    for (name, bytes) in files {
        let path = dir.join(name);
        write_atomic(&path, &bytes)?;
        written.push(path);
    }
    Ok(written)
}
