//! The comparison report: render every filter and the reference of a scene, measure them
//! ([`compare`]), and write the result as a directory of pictures, tables and a
//! self-contained page ([`write_report`]) or as a terminal table ([`format_table`]).
//!
//! The computation and the writing are separate so front ends (the CLI's `compare` and
//! `demo`, later Python) can add figures of their own ([`Comparison::extras`],
//! [`Comparison::lecture`]) before writing.

mod html;
mod measure;
mod plot;

pub use measure::{measure_filter, FilterMeasurement};

use std::path::{Path, PathBuf};
use std::time::Instant;

use image::RgbaImage;

use crate::color::ColorSpace;
use crate::framebuffer::{write_atomic, RenderedImage};
use crate::pipeline::Derivatives;
use crate::reference::{self, ReferenceOptions};
use crate::sampler::{Filter, LodFormula, MipmapFilter, SamplerDescriptor};
use crate::scene::{RenderOptions, Scene, View};
use crate::viz;
use crate::{Error, Result};

/// File name of the reference render.
pub const REFERENCE_FILE: &str = "reference.png";
/// File name of the rounded mip-level view (bilinear-mip-nearest's level).
pub const MIP_LEVEL_FILE: &str = "mip-level.png";
/// File name of the continuous mip-level view (trilinear's level).
pub const MIP_LEVEL_CONTINUOUS_FILE: &str = "mip-level-continuous.png";
/// File name of the quality-vs-cost plot.
pub const PLOT_FILE: &str = "plot.svg";
/// File name of the metrics as JSON.
pub const JSON_FILE: &str = "metrics.json";
/// File name of the metrics as CSV.
pub const CSV_FILE: &str = "metrics.csv";
/// File name of the page.
pub const PAGE_FILE: &str = "index.html";

/// File name of a filter's render.
pub fn render_file(filter: Filter) -> String {
    format!("{filter}.png")
}

/// File name of a filter's error map (FLIP against the reference).
pub fn error_file(filter: Filter) -> String {
    format!("error-{filter}.png")
}

/// File name of a filter's cost map (texels fetched per pixel).
pub fn cost_file(filter: Filter) -> String {
    format!("cost-{filter}.png")
}

/// File name of the enlarged crop of the image written as `file`.
pub fn crop_file(file: &str) -> String {
    format!("crop-{file}")
}

/// What to compare and how.
#[derive(Clone, Debug, PartialEq)]
pub struct CompareOptions {
    /// The filters, in the order they are reported.
    pub filters: Vec<Filter>,
    /// The reference (its size is the size of every render).
    pub reference: ReferenceOptions,
    /// Derivatives of the filters' renders.
    pub derivatives: Derivatives,
    /// Scale-factor formula of the filters.
    pub lod_formula: LodFormula,
    /// Level-of-detail bias of the filters.
    pub lod_bias: f32,
    /// Renders timed per filter (the median is reported).
    pub timing_repeats: u32,
}

impl CompareOptions {
    /// Every filter of DESIGN.md against the default reference at the given size.
    pub fn new(width: u32, height: u32) -> Self {
        CompareOptions {
            filters: Filter::ALL.to_vec(),
            reference: ReferenceOptions::new(width, height),
            derivatives: Derivatives::Quad,
            lod_formula: LodFormula::default(),
            lod_bias: 0.0,
            timing_repeats: 3,
        }
    }

    /// The sampler of `filter` with these LOD settings.
    pub fn sampler(&self, filter: Filter) -> SamplerDescriptor {
        SamplerDescriptor {
            lod_formula: self.lod_formula,
            lod_bias: self.lod_bias,
            ..filter.sampler()
        }
    }

    /// The render options of `filter`: one sample per pixel at its centre, like a GPU.
    pub fn render_options(&self, filter: Filter, view: View) -> RenderOptions {
        RenderOptions {
            derivatives: self.derivatives,
            view,
            ..RenderOptions::new(
                self.reference.width,
                self.reference.height,
                self.sampler(filter),
            )
        }
    }

    /// Checks everything that can be checked before rendering.
    pub fn validate(&self) -> Result<()> {
        if self.filters.is_empty() {
            return Err(Error::invalid("no filters to compare"));
        }
        let r = &self.reference;
        crate::framebuffer::check_size(r.width, r.height)?;
        if !(1..=1 << 16).contains(&r.samples_per_pixel) {
            return Err(Error::invalid(format!(
                "reference samples per pixel {} out of range (1 to 65536)",
                r.samples_per_pixel
            )));
        }
        if !self.lod_bias.is_finite() {
            return Err(Error::invalid("LOD bias must be finite"));
        }
        for &f in &self.filters {
            self.sampler(f).validate()?;
        }
        Ok(())
    }
}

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
    let total = opts.filters.len() as u64;
    let mut filters = Vec::new();
    for (i, &f) in opts.filters.iter().enumerate() {
        progress("filters", i as u64, total);
        let render = opts.render_options(f, View::Color);
        filters.push(measure_filter(
            scene,
            f,
            &render,
            &reference,
            opts.timing_repeats,
        )?);
    }
    progress("filters", total, total);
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
        filters,
        mip_level,
        mip_level_continuous,
        texture_levels: scene.texture.level_count(),
        crop,
        extras: Vec::new(),
        lecture: Vec::new(),
        notes: Vec::new(),
    })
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
    out.push((PLOT_FILE.into(), plot::quality_vs_cost(c)?.into_bytes()));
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

/// One row of `metrics.json` / `metrics.csv`.
#[derive(serde::Serialize)]
struct MetricsRow {
    filter: String,
    psnr_covered: f64,
    psnr_all: f64,
    ssim: f64,
    ssim_all: f64,
    mae: f64,
    mae_all: f64,
    flip: f64,
    flip_all: f64,
    texels_per_pixel: f64,
    ms_per_frame: f64,
}

impl MetricsRow {
    fn new(f: &FilterMeasurement) -> Self {
        let e = &f.errors;
        MetricsRow {
            filter: f.filter.to_string(),
            psnr_covered: e.psnr_covered,
            psnr_all: e.psnr_all,
            ssim: e.ssim_covered,
            ssim_all: e.ssim_all,
            mae: e.mae_covered,
            mae_all: e.mae_all,
            flip: e.flip_covered,
            flip_all: e.flip_all,
            texels_per_pixel: f.texels_per_pixel,
            ms_per_frame: f.ms_per_frame,
        }
    }
}

/// `metrics.json`: the scene, the reference (with its noise floor) and one object per
/// filter. Undefined or infinite numbers (no covered pixel, identical images) are null.
pub fn metrics_json(c: &Comparison) -> Result<String> {
    let r = &c.reference_options;
    let covered = c.reference.fully_covered().iter().filter(|&&b| b).count();
    let value = serde_json::json!({
        "scene": c.scene_name,
        "width": r.width,
        "height": r.height,
        "color_space": c.color_space,
        "reference": {
            "samples_per_pixel": r.samples_per_pixel,
            "pixel_filter": r.pixel_filter,
            "seed": r.seed,
            "noise_floor_seed": r.noise_floor_seed(),
            "noise_floor_psnr": finite(c.noise_floor_psnr),
            "ms": c.reference_ms,
            "covered_pixels": covered,
        },
        "filters": c.filters.iter().map(MetricsRow::new).collect::<Vec<_>>(),
    });
    serde_json::to_string_pretty(&value)
        .map_err(|e| Error::invalid(format!("cannot write metrics as JSON: {e}")))
}

fn finite(v: f64) -> Option<f64> {
    v.is_finite().then_some(v)
}

/// The columns of `metrics.csv` (and the keys of each filter in `metrics.json`).
pub const CSV_COLUMNS: [&str; 11] = [
    "filter",
    "psnr_covered",
    "psnr_all",
    "ssim",
    "ssim_all",
    "mae",
    "mae_all",
    "flip",
    "flip_all",
    "texels_per_pixel",
    "ms_per_frame",
];

/// `metrics.csv`: one row per filter, [`CSV_COLUMNS`]; infinite PSNR is `inf`, undefined
/// values are empty.
pub fn metrics_csv(c: &Comparison) -> String {
    let mut out = CSV_COLUMNS.join(",") + "\n";
    for f in &c.filters {
        let r = MetricsRow::new(f);
        let nums = [
            r.psnr_covered,
            r.psnr_all,
            r.ssim,
            r.ssim_all,
            r.mae,
            r.mae_all,
            r.flip,
            r.flip_all,
            r.texels_per_pixel,
            r.ms_per_frame,
        ];
        let cells: Vec<String> = nums.iter().map(|&v| csv_number(v)).collect();
        out += &format!("{},{}\n", r.filter, cells.join(","));
    }
    out
}

fn csv_number(v: f64) -> String {
    if v.is_nan() {
        String::new()
    } else if v.is_infinite() {
        if v > 0.0 {
            "inf".into()
        } else {
            "-inf".into()
        }
    } else {
        format!("{v:.6}")
    }
}

/// A number for a table cell with `decimals` decimals ("inf", "-" for undefined).
fn cell(v: f64, decimals: usize) -> String {
    if v.is_nan() {
        "-".into()
    } else if v.is_infinite() {
        "inf".into()
    } else {
        format!("{v:.decimals$}")
    }
}

/// The table's header and one row of strings per filter (shared by terminal and page).
fn table_rows(c: &Comparison) -> (Vec<&'static str>, Vec<Vec<String>>) {
    let header = vec![
        "filter",
        "PSNR cov",
        "PSNR all",
        "SSIM",
        "MAE",
        "FLIP",
        "texels/px",
        "ms/frame",
    ];
    let rows = c
        .filters
        .iter()
        .map(|f| {
            let e = &f.errors;
            vec![
                f.filter.to_string(),
                cell(e.psnr_covered, 2),
                cell(e.psnr_all, 2),
                cell(e.ssim_covered, 4),
                cell(e.mae_covered, 2),
                cell(e.flip_covered, 4),
                cell(f.texels_per_pixel, 1),
                cell(f.ms_per_frame, 1),
            ]
        })
        .collect();
    (header, rows)
}

/// One line describing the reference and its noise floor.
pub fn reference_summary(c: &Comparison) -> String {
    let r = &c.reference_options;
    format!(
        "reference: {} spp, {} pixel filter, seed {}, rendered in {:.1} s; noise floor {} dB PSNR (against seed {})",
        r.samples_per_pixel,
        r.pixel_filter,
        r.seed,
        c.reference_ms / 1e3,
        cell(c.noise_floor_psnr, 2),
        r.noise_floor_seed()
    )
}

/// The metrics table for the terminal: aligned columns, errors over the fully covered
/// pixels except "PSNR all", and the reference line under it.
pub fn format_table(c: &Comparison) -> String {
    let (header, rows) = table_rows(c);
    let mut widths: Vec<usize> = header.iter().map(|h| h.len()).collect();
    for row in &rows {
        for (w, s) in widths.iter_mut().zip(row) {
            *w = (*w).max(s.len());
        }
    }
    let line = |cells: Vec<String>| -> String {
        let parts: Vec<String> = cells
            .iter()
            .enumerate()
            .map(|(i, s)| {
                if i == 0 {
                    format!("{s:<w$}", w = widths[i])
                } else {
                    format!("{s:>w$}", w = widths[i])
                }
            })
            .collect();
        parts.join("  ").trim_end().to_string() + "\n"
    };
    let mut out = line(header.iter().map(|s| s.to_string()).collect());
    for row in rows {
        out += &line(row);
    }
    out += &reference_summary(c);
    out.push('\n');
    out
}
