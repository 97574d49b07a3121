//! The metrics as tables: JSON and CSV files, and the terminal table.

use std::collections::BTreeMap;

use crate::{Error, Result};

use super::comparison::Comparison;
use super::measure::FilterMeasurement;
use super::options::representatives;

#[derive(serde::Serialize)]
/// One row of `metrics.json` / `metrics.csv`.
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
    /// PSNR (covered) against each further reference, by its pixel filter's name.
    #[serde(skip_serializing_if = "BTreeMap::is_empty")]
    psnr_covered_vs: BTreeMap<String, Option<f64>>,
}

impl MetricsRow {
    fn new(f: &FilterMeasurement, c: &Comparison) -> Self {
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
            psnr_covered_vs: c
                .other_references
                .iter()
                .zip(&f.psnr_other)
                .map(|((pf, _), &v)| (pf.to_string(), finite(v)))
                .collect(),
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
        "filters": c.filters.iter().map(|f| MetricsRow::new(f, c)).collect::<Vec<_>>(),
        "outside_images": c.outside.iter().map(|o| serde_json::json!({
            "label": o.label,
            "psnr_covered": finite(o.errors.psnr_covered),
            "psnr_all": finite(o.errors.psnr_all),
            "ssim": finite(o.errors.ssim_covered),
            "mae": finite(o.errors.mae_covered),
            "flip": finite(o.errors.flip_covered),
            "psnr_covered_vs": c.other_references.iter().zip(&o.psnr_other)
                .map(|((pf, _), &v)| (pf.to_string(), serde_json::json!(finite(v))))
                .collect::<serde_json::Map<_, _>>(),
        })).collect::<Vec<_>>(),
        "verdicts": verdicts(c),
        "lod_bias_curves": c.curves.iter().map(|k| serde_json::json!({
            "filter": k.filter.to_string(),
            "points": k.points.iter().map(|&(bias, psnr, texels)| serde_json::json!({
                "lod_bias": bias,
                "psnr_covered": finite(psnr),
                "texels_per_pixel": texels,
            })).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
        "shimmer": c.shimmer.as_ref().map(|s| serde_json::json!({
            "camera_path": s.path.to_string(),
            "frames": s.reference.len(),
            "filters": s.filters.iter().map(|f| serde_json::json!({
                "filter": f.filter.to_string(),
                "temporal_error": finite(f.temporal_error),
                "mean_psnr": finite(f.mean_psnr),
            })).collect::<Vec<_>>(),
        })),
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

/// `metrics.csv`: one row per filter, [`CSV_COLUMNS`] then `psnr_covered_vs_<filter>` for
/// each further reference; infinite PSNR is `inf`, undefined values are empty.
pub fn metrics_csv(c: &Comparison) -> String {
    let mut header: Vec<String> = CSV_COLUMNS.iter().map(|s| s.to_string()).collect();
    for (pf, _) in &c.other_references {
        header.push(format!("psnr_covered_vs_{pf}"));
    }
    let mut out = header.join(",") + "\n";
    for f in &c.filters {
        let r = MetricsRow::new(f, c);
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
        let cells: Vec<String> = nums
            .iter()
            .chain(&f.psnr_other)
            .map(|&v| csv_number(v))
            .collect();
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
pub(super) fn cell(v: f64, decimals: usize) -> String {
    if v.is_nan() {
        "-".into()
    } else if v.is_infinite() {
        "inf".into()
    } else {
        format!("{v:.decimals$}")
    }
}

/// The table's header and one row of strings per filter (shared by terminal and page):
/// the errors against the main reference, cost, and PSNR against each further reference.
pub(super) fn table_rows(c: &Comparison) -> (Vec<String>, Vec<Vec<String>>) {
    let mut header: Vec<String> = [
        "filter",
        "PSNR cov",
        "PSNR all",
        "SSIM",
        "MAE",
        "FLIP",
        "texels/px",
        "ms/frame",
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for (pf, _) in &c.other_references {
        header.push(format!("PSNR {pf}"));
    }
    let rows = c
        .filters
        .iter()
        .map(|f| {
            let e = &f.errors;
            let mut row = vec![
                f.filter.to_string(),
                cell(e.psnr_covered, 2),
                cell(e.psnr_all, 2),
                cell(e.ssim_covered, 4),
                cell(e.mae_covered, 2),
                cell(e.flip_covered, 4),
                cell(f.texels_per_pixel, 1),
                cell(f.ms_per_frame, 1),
            ];
            row.extend(f.psnr_other.iter().map(|&v| cell(v, 2)));
            row
        })
        .chain(c.outside.iter().map(|o| {
            let e = &o.errors;
            let mut row = vec![
                format!("{} (outside)", o.label),
                cell(e.psnr_covered, 2),
                cell(e.psnr_all, 2),
                cell(e.ssim_covered, 4),
                cell(e.mae_covered, 2),
                cell(e.flip_covered, 4),
                "-".into(),
                "-".into(),
            ];
            row.extend(o.psnr_other.iter().map(|&v| cell(v, 2)));
            row
        }))
        .collect();
    (header, rows)
}

/// In words: which filter scores best against each reference, and which pairs of filters
/// change order when the reference's pixel filter changes (a verdict that hinges on the
/// kernel). Empty when there is no further reference.
pub fn verdicts(c: &Comparison) -> Vec<String> {
    if c.other_references.is_empty() {
        return Vec::new();
    }
    // One filter per family, so the sentences compare kinds of filter, not clamps.
    let kinds: Vec<_> = c.filters.iter().map(|f| f.filter).collect();
    let idx = representatives(&kinds);
    if idx.len() < 2 {
        return Vec::new();
    }
    let main = c.reference_options.pixel_filter;
    // Column k: 0 is the main reference, k > 0 the (k-1)-th further one.
    let score = |i: usize, k: usize| {
        let f = &c.filters[i];
        if k == 0 {
            f.errors.psnr_covered
        } else {
            f.psnr_other[k - 1]
        }
    };
    let name = |k: usize| {
        if k == 0 {
            main.to_string()
        } else {
            c.other_references[k - 1].0.to_string()
        }
    };
    let mut out = Vec::new();
    for k in 0..=c.other_references.len() {
        let mut order = idx.clone();
        order.sort_by(|&a, &b| score(b, k).total_cmp(&score(a, k)));
        let top: Vec<String> = order
            .iter()
            .take(3)
            .map(|&i| format!("{} {} dB", c.filters[i].filter, cell(score(i, k), 2)))
            .collect();
        out.push(format!(
            "Against the {} reference the best are {}.",
            name(k),
            top.join(", ")
        ));
    }
    for k in 1..=c.other_references.len() {
        let mut flips = Vec::new();
        for (n, &a) in idx.iter().enumerate() {
            for &b in &idx[n + 1..] {
                let (m, o) = (score(a, 0) - score(b, 0), score(a, k) - score(b, k));
                if m * o < 0.0 {
                    let (win_main, win_other) = if m > 0.0 { (a, b) } else { (b, a) };
                    flips.push(format!(
                        "{} beats {} against the {main} reference ({} vs {} dB) but not against the {} one ({} vs {} dB)",
                        c.filters[win_main].filter,
                        c.filters[win_other].filter,
                        cell(score(win_main, 0), 2),
                        cell(score(win_other, 0), 2),
                        name(k),
                        cell(score(win_main, k), 2),
                        cell(score(win_other, k), 2),
                    ));
                }
            }
        }
        if flips.is_empty() {
            out.push(format!(
                "The {} reference ranks the mipmapped filters in the same order as the {main} one.",
                name(k)
            ));
        } else {
            let shown = flips.len().min(4);
            out.push(format!(
                "What changes with the {} reference: {}{}.",
                name(k),
                flips[..shown].join("; "),
                if flips.len() > shown {
                    format!("; and {} more pairs", flips.len() - shown)
                } else {
                    String::new()
                }
            ));
        }
    }
    out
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
    let mut out = line(header.clone());
    for row in rows {
        out += &line(row);
    }
    out += &reference_summary(c);
    out.push('\n');
    for v in verdicts(c) {
        out += &v;
        out.push('\n');
    }
    if let Some(first) = c.curves.first() {
        out += "\nPSNR cov (texels/px) at LOD bias";
        for &(bias, _, _) in &first.points {
            out += &format!("  {bias:+.1}");
        }
        out.push('\n');
        for k in &c.curves {
            out += &format!("{:<22}", k.filter.to_string());
            for &(_, psnr, texels) in &k.points {
                out += &format!("  {} ({})", cell(psnr, 2), cell(texels, 1));
            }
            out.push('\n');
        }
    }
    if let Some(s) = &c.shimmer {
        out += &format!(
            "\nshimmer along the {} path, {} frames (temporal error: RMS 8-bit levels of the \
             frame-to-frame change against the reference's; lower is steadier)\n",
            s.path,
            s.reference.len()
        );
        out += &format!(
            "{:<22}{:>16}{:>16}\n",
            "filter", "temporal error", "mean PSNR cov"
        );
        for f in &s.filters {
            out += &format!(
                "{:<22}{:>16}{:>16}\n",
                f.filter.to_string(),
                cell(f.temporal_error, 2),
                cell(f.mean_psnr, 2)
            );
        }
    }
    out
}
