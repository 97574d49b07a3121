//! The report's file names: what [`super::write_report`] writes and the page links to.

use crate::sampler::Filter;

/// File name of the reference render.
pub const REFERENCE_FILE: &str = "reference.png";
/// File name of the rounded mip-level view (bilinear-mip-nearest's level).
pub const MIP_LEVEL_FILE: &str = "mip-level.png";
/// File name of the continuous mip-level view (trilinear's level).
pub const MIP_LEVEL_CONTINUOUS_FILE: &str = "mip-level-continuous.png";
/// File name of the quality-vs-cost plot.
pub const PLOT_FILE: &str = "plot.svg";
/// File name of the quality-against-cost curves over LOD biases (SVG).
pub const BIAS_PLOT_FILE: &str = "quality-vs-bias.svg";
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

/// File name of a filter's animation along the camera path (animated PNG).
pub fn animation_file(filter: Filter) -> String {
    format!("anim-{filter}.png")
}

/// File name of the reference's animation along the camera path.
pub const REFERENCE_ANIMATION_FILE: &str = "anim-reference.png";

/// Frames per second of the animations.
pub const ANIMATION_FPS: u16 = 4;
