//! The metrics as tables: JSON and CSV files, and the terminal table.

use crate::{Error, Result};

use super::comparison::Comparison;
use super::measure::FilterMeasurement;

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
pub(super) fn cell(v: f64, decimals: usize) -> String {
    if v.is_nan() {
        "-".into()
    } else if v.is_infinite() {
        "inf".into()
    } else {
        format!("{v:.decimals$}")
    }
}

/// The table's header and one row of strings per filter (shared by terminal and page).
pub(super) fn table_rows(c: &Comparison) -> (Vec<&'static str>, Vec<Vec<String>>) {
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
