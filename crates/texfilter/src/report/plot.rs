//! The quality-vs-cost scatter plot (SVG, drawn with plotters): one labelled point per
//! filter, error against texels fetched per pixel on a log axis, in two panels (PSNR with
//! the reference's noise floor, and FLIP).

use plotters::prelude::*;

use super::Comparison;
use crate::{Error, Result};

const WIDTH: u32 = 1000;
const HEIGHT: u32 = 420;
const FONT: &str = "sans-serif";

/// A point: cost, value, label.
type Point = (f64, f64, String);

fn plot_error(e: impl std::fmt::Display) -> Error {
    Error::invalid(format!("cannot draw the plot: {e}"))
}

/// The plot as an SVG document.
pub fn quality_vs_cost(c: &Comparison) -> Result<String> {
    let points = |value: fn(&crate::metrics::FilterMeasurement) -> f64| -> Vec<Point> {
        c.filters
            .iter()
            .map(|f| (f.texels_per_pixel, value(f), f.filter.to_string()))
            .filter(|(x, y, _)| x.is_finite() && *x > 0.0 && y.is_finite())
            .collect()
    };
    let psnr = points(|f| f.errors.psnr_covered);
    let flip = points(|f| f.errors.flip_covered);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let (left, right) = root.split_horizontally(WIDTH / 2);
        let floor = c.noise_floor_psnr.is_finite().then_some(c.noise_floor_psnr);
        panel(
            &left,
            "PSNR, fully covered pixels (higher is better)",
            "PSNR (dB)",
            &psnr,
            floor,
        )?;
        panel(
            &right,
            "FLIP, fully covered pixels (lower is better)",
            "mean FLIP",
            &flip,
            None,
        )?;
        root.present().map_err(plot_error)?;
    }
    Ok(svg)
}

/// The value range of `points` (and `extra`), padded by a tenth on each side.
fn value_range(points: &[Point], extra: Option<f64>) -> (f64, f64) {
    let ys = points.iter().map(|p| p.1).chain(extra);
    let lo = ys.clone().fold(f64::INFINITY, f64::min);
    let hi = ys.fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.1).max(1e-3);
    (lo - pad, hi + pad)
}

fn cost_range(points: &[Point]) -> (f64, f64) {
    let lo = points.iter().map(|p| p.0).fold(f64::INFINITY, f64::min);
    let hi = points.iter().map(|p| p.0).fold(0.0, f64::max);
    if !lo.is_finite() {
        return (0.5, 10.0);
    }
    (lo * 0.6, hi * 1.8)
}

/// One panel: the points with their labels, and a dashed horizontal line at `line`.
fn panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, plotters::coord::Shift>,
    title: &str,
    y_desc: &str,
    points: &[Point],
    line: Option<f64>,
) -> Result<()> {
    let (x0, x1) = cost_range(points);
    let (y0, y1) = value_range(points, line);
    let mut chart = ChartBuilder::on(area)
        .caption(title, (FONT, 17))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(56)
        .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc("texels fetched per pixel (log scale)")
        .y_desc(y_desc)
        .label_style((FONT, 13))
        .light_line_style(RGBColor(246, 246, 246))
        .draw()
        .map_err(plot_error)?;
    if let Some(v) = line {
        // The noise floor: a dashed grey line (even segments of a log-spaced path).
        let grey = RGBColor(140, 140, 140);
        let n = 60;
        let step = (x1 / x0).powf(1.0 / n as f64);
        let segments = (0..n).step_by(2).map(|i| {
            let a = x0 * step.powi(i);
            PathElement::new(vec![(a, v), (a * step, v)], grey.stroke_width(1))
        });
        chart.draw_series(segments).map_err(plot_error)?;
        let label = Text::new(
            "reference noise floor".to_string(),
            (x0 * step, v),
            (FONT, 12).into_font().color(&grey),
        );
        chart
            .draw_series(std::iter::once(label))
            .map_err(plot_error)?;
    }
    let colour = RGBColor(31, 119, 180);
    let pixels: Vec<(i32, i32)> = points
        .iter()
        .map(|(x, y, _)| chart.backend_coord(&(*x, *y)))
        .collect();
    let (xr, yr) = chart.plotting_area().get_pixel_range();
    let offsets = place_labels(points, &pixels, (xr.start, yr.start, xr.end, yr.end));
    chart
        .draw_series(points.iter().zip(offsets).map(|((x, y, label), offset)| {
            EmptyElement::at((*x, *y))
                + Circle::new((0, 0), 4, colour.filled())
                + Text::new(label.clone(), offset, (FONT, 12))
        }))
        .map_err(plot_error)?;
    Ok(())
}

/// Estimated size in pixels of a 12-pixel sans-serif label.
fn label_size(label: &str) -> (i32, i32) {
    ((label.chars().count() as f64 * 6.7).ceil() as i32, 13)
}

/// Label offsets (from each point, to the label's top-left corner) chosen greedily so
/// labels overlap neither each other nor the points: the first of right-above,
/// right-below, left-above, left-below, right, left, further above or below that is free
/// and inside `bounds` (the plotting area, x0, y0, x1, y1), else right-above.
fn place_labels(
    points: &[Point],
    pixels: &[(i32, i32)],
    bounds: (i32, i32, i32, i32),
) -> Vec<(i32, i32)> {
    type Rect = (i32, i32, i32, i32);
    let overlaps = |a: Rect, b: Rect| a.0 < b.2 && b.0 < a.2 && a.1 < b.3 && b.1 < a.3;
    let mut taken: Vec<Rect> = pixels
        .iter()
        .map(|&(x, y)| (x - 5, y - 5, x + 5, y + 5))
        .collect();
    let mut out = Vec::new();
    for ((_, _, label), &(px, py)) in points.iter().zip(pixels) {
        let (w, h) = label_size(label);
        let candidates = [
            (7, -16),
            (7, 4),
            (-7 - w, -16),
            (-7 - w, 4),
            (8, -6),
            (-8 - w, -6),
            (-w / 2, -30),
            (-w / 2, 18),
            (-w / 2, -44),
            (-w / 2, 32),
        ];
        let rect = |(dx, dy): (i32, i32)| (px + dx, py + dy, px + dx + w, py + dy + h);
        let inside =
            |r: Rect| r.0 >= bounds.0 && r.2 <= bounds.2 && r.1 >= bounds.1 && r.3 <= bounds.3;
        let chosen = candidates
            .iter()
            .copied()
            .find(|&c| inside(rect(c)) && !taken.iter().any(|&t| overlaps(rect(c), t)))
            .unwrap_or(candidates[0]);
        taken.push(rect(chosen));
        out.push(chosen);
    }
    out
}
