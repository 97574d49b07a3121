//! `texfilter compare`: every filter and the supersampled reference of a scene, measured
//! and written as a report directory (pictures, metrics.json/csv, plot, index.html).
//!
//! Every flag, the scene and the output path are checked before anything is rendered or
//! the directory is created, so bad input writes nothing.

use std::path::{Path, PathBuf};

use anyhow::Result;
use clap::Args;
use texfilter::report::{self, CameraPath, CompareOptions, Comparison};
use texfilter::sampler::Filter;
use texfilter::scene::Scene;

use crate::args::{parse_pixel_filter, progress_bar, SamplingArgs, SceneArgs};

#[derive(Args, Debug)]
pub struct CompareArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub sampling: SamplingArgs,
    /// Comma-separated filters [default: all: nearest, bilinear, nearest-mip-nearest,
    /// bilinear-mip-nearest, nearest-mip-linear, trilinear, aniso2/4/8/16, ewa, ewa-pbrt,
    /// feline2/4/8/16].
    #[arg(long)]
    pub filters: Option<String>,
    /// Samples per pixel of the reference.
    #[arg(long, default_value_t = texfilter::reference::DEFAULT_SPP)]
    pub spp: u32,
    /// Pixel filter of the reference: box, tent or gaussian.
    #[arg(long, default_value = "gaussian")]
    pub pixel_filter: String,
    /// LOD biases at which each family of mipmapped filters is also measured, drawn as
    /// quality-against-cost curves (comma-separated, added to --lod-bias; "none": no curves).
    #[arg(long, default_value = "0,-0.5,-1,-1.5", allow_hyphen_values = true)]
    pub lod_bias_curve: String,
    /// Also render every filter and the reference along a camera path and measure their
    /// shimmer (temporal error): dolly, strafe or orbit. Needs a scene with a camera.
    #[arg(long)]
    pub camera_path: Option<String>,
    /// Frames along the camera path (2 to 1024).
    #[arg(long, default_value_t = 8)]
    pub frames: u32,
    /// Output directory (created; files of the same names are replaced).
    #[arg(long)]
    pub out: PathBuf,
}

/// A validated `compare` invocation.
pub struct Plan {
    pub scene: Scene,
    pub options: CompareOptions,
    /// The camera path and its frame count, when shimmer is measured.
    pub shimmer: Option<(CameraPath, u32)>,
    pub out: PathBuf,
}

/// Checks every input; renders nothing, writes nothing.
pub fn plan(a: &CompareArgs) -> Result<Plan> {
    let filters = match &a.filters {
        Some(list) => Filter::parse_list(list)?,
        None => Filter::ALL.to_vec(),
    };
    let pixel_filter = parse_pixel_filter(&a.pixel_filter)?;
    let sampling = a.sampling.parse()?;
    let (scene, (w, h)) = a.scene.load()?;
    let mut options = CompareOptions::new(w, h);
    options.filters = filters;
    options.reference.samples_per_pixel = a.spp;
    options.reference.pixel_filter = pixel_filter;
    options.reference.seed = sampling.seed;
    options.derivatives = sampling.derivatives;
    options.lod_formula = sampling.lod_formula;
    options.lod_bias = sampling.lod_bias;
    options.lod_bias_curve = parse_bias_list(&a.lod_bias_curve)?;
    options.validate()?;
    let shimmer = match &a.camera_path {
        Some(p) => Some((p.parse::<CameraPath>()?, a.frames)),
        None => None,
    };
    if let Some((path, frames)) = shimmer {
        check_camera_path(&scene, path, frames)?;
    }
    check_out_dir(&a.out)?;
    Ok(Plan {
        scene,
        options,
        shimmer,
        out: a.out.clone(),
    })
}

/// "0,-0.5,-1" -> biases; "none" or "" -> no curve. Each a finite number in [-16, 16].
pub fn parse_bias_list(s: &str) -> Result<Vec<f32>> {
    let s = s.trim();
    if s.is_empty() || s == "none" {
        return Ok(Vec::new());
    }
    s.split(',')
        .map(|v| {
            let b: f32 = v.trim().parse().map_err(|_| {
                texfilter::Error::invalid(format!("--lod-bias-curve: '{v}' is not a number"))
            })?;
            if !(b.is_finite() && (-16.0..=16.0).contains(&b)) {
                anyhow::bail!(texfilter::Error::invalid(format!(
                    "--lod-bias-curve: {b} out of range (-16 to 16)"
                )));
            }
            Ok(b)
        })
        .collect()
}

/// A camera path needs a perspective camera and 2 to 1024 frames.
pub fn check_camera_path(scene: &Scene, path: CameraPath, frames: u32) -> Result<()> {
    if !(2..=1024).contains(&frames) {
        anyhow::bail!(texfilter::Error::invalid(format!(
            "--frames {frames} out of range (2 to 1024)"
        )));
    }
    if scene.camera().is_none() {
        anyhow::bail!(texfilter::Error::invalid(format!(
            "--camera-path {path}: scene '{}' has no perspective camera to move",
            scene.name
        )));
    }
    Ok(())
}

/// Measures shimmer along `path` with a progress bar and adds it to the comparison.
pub fn shimmer_with_progress(
    scene: &Scene,
    options: &CompareOptions,
    (path, frames): (CameraPath, u32),
    c: &mut Comparison,
) -> Result<()> {
    let bar = progress_bar(&format!("{path} path"), 0);
    let shimmer = report::measure_shimmer(scene, options, path, frames, &|done, total| {
        bar.set_length(total);
        bar.set_position(done);
    })?;
    bar.finish_and_clear();
    c.shimmer = Some(shimmer);
    Ok(())
}

/// The output must be a directory or not exist yet (its parent is created as needed).
pub fn check_out_dir(out: &Path) -> Result<()> {
    if out.exists() && !out.is_dir() {
        anyhow::bail!(texfilter::Error::file(
            out,
            "exists and is not a directory (--out takes a directory)"
        ));
    }
    if out.as_os_str().is_empty() {
        anyhow::bail!(texfilter::Error::invalid("--out is empty"));
    }
    Ok(())
}

/// Runs [`report::compare`] with a progress bar per stage on stderr.
pub fn compare_with_progress(scene: &Scene, options: &CompareOptions) -> Result<Comparison> {
    let bar = progress_bar(&scene.name, 0);
    let result = report::compare(scene, options, &|stage, done, total| {
        if bar.message() != stage {
            bar.set_message(stage.to_string());
            bar.set_style(stage_style(if stage == "filters" {
                "filters"
            } else {
                "tiles"
            }));
            bar.reset();
        }
        bar.set_length(total);
        bar.set_position(done);
    });
    bar.finish_and_clear();
    Ok(result?)
}

/// The bar's look, counting `unit`.
fn stage_style(unit: &str) -> indicatif::ProgressStyle {
    indicatif::ProgressStyle::with_template(&format!(
        "{{msg:>24}} [{{bar:40}}] {{pos}}/{{len}} {unit}, {{elapsed}}"
    ))
    .expect("valid template")
    .progress_chars("=> ")
}

/// Writes the report and prints the table and where it went.
pub fn write_and_print(out: &Path, c: &Comparison) -> Result<()> {
    let written = report::write_report(out, c)?;
    print!("{}", report::format_table(c));
    eprintln!(
        "wrote {} files to {} (open {})",
        written.len(),
        out.display(),
        out.join(report::PAGE_FILE).display()
    );
    Ok(())
}

pub fn run(a: CompareArgs) -> Result<()> {
    let plan = plan(&a)?;
    let mut comparison = compare_with_progress(&plan.scene, &plan.options)?;
    if let Some(path) = plan.shimmer {
        shimmer_with_progress(&plan.scene, &plan.options, path, &mut comparison)?;
    }
    write_and_print(&plan.out, &comparison)
}
