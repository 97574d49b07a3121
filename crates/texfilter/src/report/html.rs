//! `index.html`: one self-contained page (inline CSS, no scripts, no fonts, no network;
//! images by relative path) showing every picture of the report at the same size with
//! labels, the enlarged crops, the metrics table and the plot.

use std::fmt::Write;

use super::comparison::{Comparison, FigureRef};
use super::files::{
    animation_file, cost_file, crop_file, error_file, render_file, BIAS_PLOT_FILE, CSV_FILE,
    JSON_FILE, MIP_LEVEL_CONTINUOUS_FILE, MIP_LEVEL_FILE, PLOT_FILE, REFERENCE_ANIMATION_FILE,
    REFERENCE_FILE,
};
use super::measure::FilterMeasurement;
use super::tables::{cell, reference_summary, table_rows, verdicts};
use crate::color::linear_to_rgba8;
use crate::viz;

/// Display width of every picture (CSS pixels), whatever its resolution.
const DISPLAY: u32 = 256;

const STYLE: &str = "
body { font-family: system-ui, -apple-system, 'Segoe UI', Roboto, Helvetica, Arial, sans-serif;
       margin: 24px auto; max-width: 1400px; padding: 0 16px; color: #222; line-height: 1.45; }
h1 { font-size: 26px; margin-bottom: 4px; }
h2 { font-size: 20px; margin-top: 36px; border-bottom: 1px solid #ddd; padding-bottom: 4px; }
p.meta { color: #555; margin-top: 0; }
p.note { max-width: 900px; }
.grid { display: flex; flex-wrap: wrap; gap: 18px 14px; }
figure { margin: 0; width: 256px; }
figure.crop { width: auto; }
figure img { display: block; background: #eee; }
img.px { image-rendering: pixelated; image-rendering: crisp-edges; }
figcaption { font-size: 13px; margin-top: 4px; color: #333; }
figcaption b { font-size: 14px; }
figcaption .num { color: #666; font-variant-numeric: tabular-nums; }
.frame { position: relative; }
.outline { position: absolute; border: 2px solid #ff2d55; box-sizing: border-box; pointer-events: none; }
.legend { display: flex; align-items: center; gap: 8px; font-size: 13px; margin: 6px 0 12px; }
.bar { width: 260px; height: 14px; border: 1px solid #aaa; }
.swatch { display: inline-block; width: 14px; height: 14px; border: 1px solid #888; vertical-align: middle; margin: 0 2px 0 8px; }
table { border-collapse: collapse; font-size: 14px; font-variant-numeric: tabular-nums; }
th, td { padding: 4px 10px; border-bottom: 1px solid #e4e4e4; text-align: right; }
th { background: #f4f4f4; }
td:first-child, th:first-child { text-align: left; font-family: ui-monospace, Menlo, Consolas, monospace; }
td.best { font-weight: 700; color: #0a6b2d; }
img.plot { max-width: 100%; height: auto; border: 1px solid #eee; }
";

/// Escapes text for HTML content and attribute values.
fn esc(s: &str) -> String {
    s.replace('&', "&amp;")
        .replace('<', "&lt;")
        .replace('>', "&gt;")
        .replace('"', "&quot;")
}

/// The page. `files` are the report's other files (to link the ones present).
pub fn page(c: &Comparison, files: &[String]) -> String {
    let mut h = String::new();
    let r = &c.reference_options;
    let _ = write!(
        h,
        "<!doctype html>\n<html lang=\"en\">\n<head>\n<meta charset=\"utf-8\">\n\
         <meta name=\"viewport\" content=\"width=device-width, initial-scale=1\">\n\
         <title>{}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n<h1>{}</h1>\n\
         <p class=\"meta\">Scene <b>{}</b>, {}x{} pixels, {} colour. {}.</p>\n",
        esc(&c.title),
        esc(&c.title),
        esc(&c.scene_name),
        r.width,
        r.height,
        match c.color_space {
            crate::color::ColorSpace::Srgb => "sRGB",
            crate::color::ColorSpace::Linear => "linear",
        },
        esc(&capitalize(&reference_summary(c)))
    );
    for n in &c.notes {
        let _ = writeln!(h, "<p class=\"note\">{}</p>", esc(n));
    }
    if !c.lecture.is_empty() {
        h += "<h2>The lecture's figures</h2>\n<div class=\"grid\">\n";
        for f in &c.lecture {
            h += &figure_ref(c, f);
        }
        h += "</div>\n";
    }
    section_renders(&mut h, c);
    section_crops(&mut h, c);
    section_errors(&mut h, c);
    section_mip_levels(&mut h, c);
    section_cost(&mut h, c);
    section_shimmer(&mut h, c);
    section_metrics(&mut h, c, files);
    h += "</body>\n</html>\n";
    h
}

fn capitalize(s: &str) -> String {
    let mut chars = s.chars();
    match chars.next() {
        Some(f) => f.to_uppercase().collect::<String>() + chars.as_str(),
        None => String::new(),
    }
}

/// Display height for an image of `w` x `h` shown `DISPLAY` wide.
fn display_height(w: u32, h: u32) -> u32 {
    ((DISPLAY as f64 * h as f64 / w.max(1) as f64).round() as u32).max(1)
}

/// The pixel size of the report file `file` (renders share the reference's; extras have
/// their own).
fn file_size(c: &Comparison, file: &str) -> (u32, u32) {
    c.extras
        .iter()
        .find(|e| e.file == file)
        .map(|e| e.image.dimensions())
        .unwrap_or((c.reference.width, c.reference.height))
}

/// An `<img>` shown `DISPLAY` wide: pixelated when enlarged, smooth when reduced (and
/// then a link to the full-size file).
fn img(file: &str, (w, h): (u32, u32), alt: &str) -> String {
    let class = if w <= DISPLAY { " class=\"px\"" } else { "" };
    let tag = format!(
        "<img{class} src=\"{}\" width=\"{DISPLAY}\" height=\"{}\" alt=\"{}\">",
        esc(file),
        display_height(w, h),
        esc(alt)
    );
    if w > DISPLAY {
        format!("<a href=\"{}\" title=\"full size\">{tag}</a>", esc(file))
    } else {
        tag
    }
}

/// A figure with label, caption and, for the reference, the crop window outlined.
fn figure(c: &Comparison, file: &str, label: &str, caption: &str) -> String {
    let size = file_size(c, file);
    let mut body = img(file, size, label);
    let is_render = size == (c.reference.width, c.reference.height);
    if file == REFERENCE_FILE && is_render {
        let (x, y, cw, ch) = c.crop;
        let pct = |v: u32, of: u32| 100.0 * v as f64 / of as f64;
        let (w, h) = size;
        body = format!(
            "<div class=\"frame\">{body}<div class=\"outline\" style=\"left:{:.2}%;top:{:.2}%;\
             width:{:.2}%;height:{:.2}%\"></div></div>",
            pct(x, w),
            pct(y, h),
            pct(cw, w),
            pct(ch, h)
        );
    }
    let caption = if caption.is_empty() {
        String::new()
    } else {
        format!("<br>{caption}")
    };
    format!(
        "<figure>{body}<figcaption><b>{}</b>{caption}</figcaption></figure>\n",
        esc(label)
    )
}

fn figure_ref(c: &Comparison, f: &FigureRef) -> String {
    figure(c, &f.file, &f.label, &esc(&f.caption))
}

/// "PSNR 23.1 dB · FLIP 0.12 · 4.0 texels/px" for a filter's caption.
fn numbers(f: &FilterMeasurement) -> String {
    format!(
        "<span class=\"num\">PSNR {} dB &middot; FLIP {} &middot; {} texels/px</span>",
        cell(f.errors.psnr_covered, 2),
        cell(f.errors.flip_covered, 3),
        cell(f.texels_per_pixel, 1)
    )
}

fn section_renders(h: &mut String, c: &Comparison) {
    let r = &c.reference_options;
    *h += "<h2>Every filter</h2>\n<p class=\"note\">Each filter at one sample per pixel, beside \
           the reference. Numbers are over the fully covered pixels, against the reference; the \
           red box marks the crop enlarged below.</p>\n<div class=\"grid\">\n";
    *h += &figure(
        c,
        REFERENCE_FILE,
        "reference",
        &format!(
            "{} spp, {} pixel filter, bilinear at level 0",
            r.samples_per_pixel, r.pixel_filter
        ),
    );
    for e in &c.extras {
        *h += &figure(c, &e.file, &e.label, &esc(&e.caption));
    }
    for f in &c.filters {
        *h += &figure(
            c,
            &render_file(f.filter),
            &f.filter.to_string(),
            &numbers(f),
        );
    }
    *h += "</div>\n";
}

fn crop_figure(file: &str, label: &str) -> String {
    format!(
        "<figure class=\"crop\"><img class=\"px\" src=\"{}\" alt=\"{}\"><figcaption><b>{}</b>\
         </figcaption></figure>\n",
        esc(&crop_file(file)),
        esc(label),
        esc(label)
    )
}

fn section_crops(h: &mut String, c: &Comparison) {
    let (x, y, w, hh) = c.crop;
    let _ = write!(
        h,
        "<h2>Where the filters differ most, enlarged</h2>\n<p class=\"note\">Pixels ({x}, {y}) to ({}, {}), \
         where the filters disagree most, each pixel drawn as a block (images of a higher \
         resolution show the same region at their own resolution).</p>\n<div class=\"grid\">\n",
        x + w - 1,
        y + hh - 1
    );
    *h += &crop_figure(REFERENCE_FILE, "reference");
    for e in &c.extras {
        *h += &crop_figure(&e.file, &e.label);
    }
    for f in &c.filters {
        *h += &crop_figure(&render_file(f.filter), &f.filter.to_string());
    }
    *h += &crop_figure(MIP_LEVEL_FILE, "mip level (rounded)");
    *h += &crop_figure(MIP_LEVEL_CONTINUOUS_FILE, "mip level (continuous)");
    *h += "</div>\n";
}

/// A CSS gradient through the heat map's colours.
fn heat_gradient() -> String {
    let stops: Vec<String> = (0..=10)
        .map(|i| {
            let [r, g, b] = viz::heat_color(i as f32 / 10.0);
            format!("rgb({r},{g},{b})")
        })
        .collect();
    format!("linear-gradient(to right, {})", stops.join(", "))
}

fn legend(low: &str, high: &str) -> String {
    format!(
        "<div class=\"legend\">{}<div class=\"bar\" style=\"background:{}\"></div>{}</div>\n",
        esc(low),
        heat_gradient(),
        esc(high)
    )
}

fn section_errors(h: &mut String, c: &Comparison) {
    *h += "<h2>Error against the reference (FLIP)</h2>\n<p class=\"note\">The per-pixel \
           NVIDIA FLIP difference to the reference, a perceptual error in [0, 1].</p>\n";
    *h += &legend("0 (no visible difference)", "1");
    *h += "<div class=\"grid\">\n";
    for f in &c.filters {
        let label = format!("{}: mean {}", f.filter, cell(f.errors.flip_covered, 4));
        *h += &figure(c, &error_file(f.filter), &label, "");
    }
    *h += "</div>\n";
}

fn section_mip_levels(h: &mut String, c: &Comparison) {
    *h += "<h2>Mip levels</h2>\n<p class=\"note\">Which level of the pyramid each pixel reads: \
           rounded (nearest-level mipmapping, the lecture's bands) and continuous (trilinear \
           blends the two levels around it).</p>\n<div class=\"legend\">level";
    for level in 0..c.texture_levels {
        let [r, g, b, _] = linear_to_rgba8(viz::level_color(level), c.color_space);
        let _ = write!(
            h,
            "<span class=\"swatch\" style=\"background:rgb({r},{g},{b})\"></span>{level}"
        );
    }
    *h += "</div>\n<div class=\"grid\">\n";
    *h += &figure(
        c,
        MIP_LEVEL_FILE,
        "mip level, rounded",
        "bilinear-mip-nearest",
    );
    *h += &figure(
        c,
        MIP_LEVEL_CONTINUOUS_FILE,
        "mip level, continuous",
        "trilinear",
    );
    *h += "</div>\n";
}

fn section_cost(h: &mut String, c: &Comparison) {
    let max = c
        .filters
        .iter()
        .flat_map(|f| f.image.texels.iter())
        .copied()
        .max()
        .unwrap_or(0);
    *h += "<h2>Cost: texels fetched per pixel</h2>\n<p class=\"note\">One scale for every \
           filter, logarithmic so that one texel and hundreds both read.</p>\n";
    *h += &legend("0", &format!("{max} texels"));
    *h += "<div class=\"grid\">\n";
    for f in &c.filters {
        let label = format!("{}: {} per pixel", f.filter, cell(f.texels_per_pixel, 1));
        *h += &figure(c, &cost_file(f.filter), &label, "");
    }
    *h += "</div>\n";
}

/// The filters along the camera path: animations (they loop) and the temporal error.
fn section_shimmer(h: &mut String, c: &Comparison) {
    let Some(s) = &c.shimmer else {
        return;
    };
    *h += &format!(
        "<h2>In motion: shimmer along the {} path</h2>\n<p class=\"note\">{} frames of the \
         camera moving, each filter beside the reference. A still frame hides how aliasing \
         crawls; the temporal error measures it: the RMS difference (8-bit levels) between a \
         filter's frame-to-frame change and the reference's, over the pixels covered in both \
         frames, averaged over the frame pairs. Zero means the filter moves exactly like the \
         reference, however blurred its still frames; aliasing scores its flicker.</p>\n",
        s.path,
        s.reference.len()
    );
    let (w, hh) = (c.reference.width, c.reference.height);
    *h += "<div class=\"grid\">\n";
    *h += &format!(
        "<figure>{}<figcaption><b>reference</b></figcaption></figure>\n",
        img(REFERENCE_ANIMATION_FILE, (w, hh), "reference, animated")
    );
    for f in &s.filters {
        *h += &format!(
            "<figure>{}<figcaption><b>{}</b><br>temporal error {} · mean PSNR {} dB</figcaption></figure>\n",
            img(&animation_file(f.filter), (w, hh), &format!("{}, animated", f.filter)),
            esc(&f.filter.to_string()),
            cell(f.temporal_error, 2),
            cell(f.mean_psnr, 2)
        );
    }
    *h += "</div>\n";
}

/// Index of the best finite value of each numeric column (`higher` says which way).
fn best(c: &Comparison, value: fn(&FilterMeasurement) -> f64, higher: bool) -> Option<usize> {
    let mut best: Option<(usize, f64)> = None;
    for (i, f) in c.filters.iter().enumerate() {
        let v = value(f);
        if v.is_nan() {
            continue;
        }
        let better = match best {
            None => true,
            Some((_, b)) => (higher && v > b) || (!higher && v < b),
        };
        if better {
            best = Some((i, v));
        }
    }
    best.map(|b| b.0)
}

fn section_metrics(h: &mut String, c: &Comparison, files: &[String]) {
    let (header, rows) = table_rows(c);
    *h += "<h2>Metrics</h2>\n<p class=\"note\">Against the reference. PSNR of the 8-bit values \
           over the fully covered pixels (cov) and the whole image (all); SSIM, mean absolute \
           error (8-bit levels) and mean FLIP over the fully covered pixels; texels fetched per \
           fully covered pixel; milliseconds per frame (median of the timed renders). Best in \
           bold. Rows marked (outside) are images another renderer drew of the same scene \
           (Mesa's, from bench/mesa), scored against the same references.</p>\n<table>\n<tr>";
    for col in &header {
        let _ = write!(h, "<th>{}</th>", esc(col));
    }
    *h += "</tr>\n";
    let bests: [Option<usize>; 5] = [
        best(c, |f| f.errors.psnr_covered, true),
        best(c, |f| f.errors.psnr_all, true),
        best(c, |f| f.errors.ssim_covered, true),
        best(c, |f| f.errors.mae_covered, false),
        best(c, |f| f.errors.flip_covered, false),
    ];
    for (i, row) in rows.iter().enumerate() {
        *h += "<tr>";
        for (j, v) in row.iter().enumerate() {
            let is_best = (1..=5).contains(&j) && bests[j - 1] == Some(i);
            let class = if is_best { " class=\"best\"" } else { "" };
            let _ = write!(h, "<td{class}>{}</td>", esc(v));
        }
        *h += "</tr>\n";
    }
    *h += "</table>\n";
    for v in verdicts(c) {
        let _ = writeln!(h, "<p class=\"verdict\">{}</p>", esc(&v));
    }
    *h += "<p>";
    let links: Vec<String> = [JSON_FILE, CSV_FILE]
        .iter()
        .filter(|f| files.iter().any(|n| n == *f))
        .map(|f| format!("<a href=\"{f}\">{f}</a>"))
        .collect();
    let _ = writeln!(h, "Data: {}.</p>", links.join(", "));
    let _ = write!(
        h,
        "<h2>Quality against cost</h2>\n<p class=\"note\">One point per filter: its error \
         against the texels it fetched per pixel. Further left is cheaper; higher PSNR and \
         lower FLIP are better. The dashed line is the reference's own noise floor: no filter \
         can be measured as closer to the truth than that.</p>\n<img class=\"plot\" src=\"{PLOT_FILE}\" \
         alt=\"quality against cost\" width=\"1000\" height=\"420\">\n"
    );
    if let Some(first) = c.curves.first() {
        let biases: Vec<String> = first
            .points
            .iter()
            .map(|p| format!("{:+.1}", p.0))
            .collect();
        let _ = write!(
            h,
            "<p class=\"note\">The same, as curves: each family of mipmapped filters at LOD \
             biases {}. A negative bias reads finer levels: sharper, more texels, and past some \
             point aliasing. Where a curve lies above another at the same cost, its filter is \
             the better buy; its best point is where it turns down.</p>\n<img class=\"plot\" \
             src=\"{BIAS_PLOT_FILE}\" alt=\"quality against cost over LOD biases\" \
             width=\"1000\" height=\"480\">\n<table>\n<tr><th>filter</th>",
            biases.join(", ")
        );
        for b in &biases {
            let _ = write!(h, "<th>bias {b}</th>");
        }
        *h += "</tr>\n";
        for k in &c.curves {
            let _ = write!(h, "<tr><td>{}</td>", esc(&k.filter.to_string()));
            for &(_, psnr, texels) in &k.points {
                let _ = write!(h, "<td>{} dB, {}/px</td>", cell(psnr, 2), cell(texels, 1));
            }
            *h += "</tr>\n";
        }
        *h += "</table>\n";
    }
}
