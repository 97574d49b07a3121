//! The quality-vs-cost scatter plot (SVG, drawn with plotters): one labelled point per
//! filter, error against texels fetched per pixel on a log axis, in two panels (PSNR with
//! the reference's noise floor, and FLIP).

use plotters::prelude::*;

use super::comparison::Comparison;
use crate::{Error, Result};

const WIDTH: u32 = 1000;
const HEIGHT: u32 = 420;
const FONT: &str = "sans-serif";
/// Label font size as plotters takes it (its SVG writes about 0.8 of this).
const LABEL_FONT: u32 = 15;

/// A point: cost, value, label.
type Point = (f64, f64, String);

fn plot_error(e: impl std::fmt::Display) -> Error {
    Error::invalid(format!("cannot draw the plot: {e}"))
}

/// The plot as an SVG document.
pub fn quality_vs_cost(c: &Comparison) -> Result<String> {
    let points = |value: fn(&super::measure::FilterMeasurement) -> f64| -> Vec<Point> {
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
        .caption(title, (FONT, 20))
        .margin(14)
        .x_label_area_size(44)
        .y_label_area_size(56)
        .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
        .map_err(plot_error)?;
    chart
        .configure_mesh()
        .x_desc("texels fetched per pixel (log scale)")
        .y_desc(y_desc)
        .label_style((FONT, 15))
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
            let leader = vec![(0, 0), leader_end(label, offset)];
            EmptyElement::at((*x, *y))
                + PathElement::new(leader, RGBColor(160, 160, 160).stroke_width(1))
                + Circle::new((0, 0), 4, colour.filled())
                + Text::new(label.clone(), offset, (FONT, LABEL_FONT))
        }))
        .map_err(plot_error)?;
    Ok(())
}

/// The point of the label at `offset` nearest to its data point (the leader line's end;
/// the point itself when the label is right beside it).
fn leader_end(label: &str, (dx, dy): (i32, i32)) -> (i32, i32) {
    let (w, h) = label_size(label);
    let end = (0.clamp(dx, dx + w), 0.clamp(dy, dy + h));
    if end.0.abs() + end.1.abs() <= 10 {
        (0, 0)
    } else {
        end
    }
}

/// Estimated size in pixels of a label (average sans-serif glyph: 0.55 em).
fn label_size(label: &str) -> (i32, i32) {
    let em = LABEL_FONT as f64 * 0.8;
    (
        (label.chars().count() as f64 * em * 0.56).ceil() as i32,
        em.ceil() as i32 + 2,
    )
}

/// Label offsets (from each point, to the label's top-left corner) chosen greedily:
/// of right-above, right-below, left-above, left-below, right, left and further above or
/// below, the first that stays inside `bounds` (the plotting area: x0, y0, x1, y1) and
/// overlaps no point or earlier label; failing that, the one with the least overlap.
fn place_labels(
    points: &[Point],
    pixels: &[(i32, i32)],
    bounds: (i32, i32, i32, i32),
) -> Vec<(i32, i32)> {
    type Rect = (i32, i32, i32, i32);
    let overlap = |a: Rect, b: Rect| {
        let w = (a.2.min(b.2) - a.0.max(b.0)).max(0);
        let h = (a.3.min(b.3) - a.1.max(b.1)).max(0);
        (w * h) as i64
    };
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
            (8, -7),
            (-8 - w, -7),
            (-w / 2, -30),
            (-w / 2, 18),
            (7, -32),
            (7, 20),
            (-w / 2, -46),
            (-w / 2, 34),
        ];
        let rect = |(dx, dy): (i32, i32)| (px + dx, py + dy, px + dx + w, py + dy + h);
        let outside = |r: Rect| {
            let inside = (r.0.max(bounds.0) - r.0) + (r.2 - r.2.min(bounds.2));
            let above = (r.1.max(bounds.1) - r.1) + (r.3 - r.3.min(bounds.3));
            (inside + above) as i64 * 1000
        };
        let cost = |c: (i32, i32)| {
            let r = rect(c);
            outside(r) + taken.iter().map(|&t| overlap(r, t)).sum::<i64>()
        };
        let chosen = candidates
            .iter()
            .copied()
            .enumerate()
            .min_by_key(|&(i, c)| (cost(c), i))
            .map(|(_, c)| c)
            .unwrap_or(candidates[0]);
        taken.push(rect(chosen));
        out.push(chosen);
    }
    out
}

/// Colours of the curves, one per filter family (a colour-blind-safe set).
const CURVE_COLOURS: [RGBColor; 8] = [
    RGBColor(0, 114, 178),
    RGBColor(213, 94, 0),
    RGBColor(0, 158, 115),
    RGBColor(204, 121, 167),
    RGBColor(230, 159, 0),
    RGBColor(86, 180, 233),
    RGBColor(120, 120, 120),
    RGBColor(0, 0, 0),
];

/// Quality against cost as the LOD bias changes: one curve per filter family, PSNR over
/// the fully covered pixels against texels per pixel (log scale); each curve starts at
/// bias 0 (labelled with the filter) and its last point is labelled with its bias.
pub fn bias_curves(c: &Comparison) -> Result<String> {
    let all: Vec<Point> = c
        .curves
        .iter()
        .flat_map(|k| k.points.iter().map(|&(_, p, t)| (t, p, String::new())))
        .filter(|(x, y, _)| x.is_finite() && *x > 0.0 && y.is_finite())
        .collect();
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (WIDTH, HEIGHT + 60)).into_drawing_area();
        root.fill(&WHITE).map_err(plot_error)?;
        let floor = c.noise_floor_psnr.is_finite().then_some(c.noise_floor_psnr);
        let (x0, x1) = cost_range(&all);
        let (y0, y1) = value_range(&all, floor);
        let mut chart = ChartBuilder::on(&root)
            .caption(
                "PSNR against cost as the LOD bias goes from 0 to sharper levels",
                (FONT, 20),
            )
            .margin(14)
            .x_label_area_size(44)
            .y_label_area_size(56)
            .build_cartesian_2d((x0..x1).log_scale(), y0..y1)
            .map_err(plot_error)?;
        chart
            .configure_mesh()
            .x_desc("texels fetched per pixel (log scale)")
            .y_desc("PSNR (dB), fully covered pixels")
            .label_style((FONT, 15))
            .light_line_style(RGBColor(246, 246, 246))
            .draw()
            .map_err(plot_error)?;
        if let Some(v) = floor {
            let grey = RGBColor(140, 140, 140);
            chart
                .draw_series(std::iter::once(PathElement::new(
                    vec![(x0, v), (x1, v)],
                    grey.stroke_width(1),
                )))
                .map_err(plot_error)?;
        }
        for (k, curve) in c.curves.iter().enumerate() {
            let colour = CURVE_COLOURS[k % CURVE_COLOURS.len()];
            let pts: Vec<(f64, f64)> = curve
                .points
                .iter()
                .map(|&(_, p, t)| (t, p))
                .filter(|(x, y)| x.is_finite() && *x > 0.0 && y.is_finite())
                .collect();
            chart
                .draw_series(LineSeries::new(pts.clone(), colour.stroke_width(2)))
                .map_err(plot_error)?
                .label(curve.filter.to_string())
                .legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 18, y)], colour.stroke_width(2))
                });
            chart
                .draw_series(pts.iter().map(|&p| Circle::new(p, 3, colour.filled())))
                .map_err(plot_error)?;
            if let (Some(&last), Some(&(bias, _, _))) = (pts.last(), curve.points.last()) {
                chart
                    .draw_series(std::iter::once(Text::new(
                        format!("{bias:+.1}"),
                        last,
                        (FONT, 12).into_font().color(&colour),
                    )))
                    .map_err(plot_error)?;
            }
        }
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::LowerRight)
            .background_style(WHITE.mix(0.8))
            .border_style(RGBColor(200, 200, 200))
            .label_font((FONT, 14))
            .draw()
            .map_err(plot_error)?;
        root.present().map_err(plot_error)?;
    }
    Ok(svg)
}
