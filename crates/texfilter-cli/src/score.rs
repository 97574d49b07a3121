//! `texfilter score`: images rendered elsewhere (a GPU's screenshot, Mesa's output from
//! `bench/mesa`, another renderer) scored against texfilter's supersampled reference of the
//! same scene, with the same metrics as `compare`. This is how a user tests their own
//! driver's filtering.
//!
//! Every image is read and checked (a PNG or other image file, the size of the scene's
//! render) before the reference is rendered, so a bad file fails fast and writes nothing.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use image::RgbaImage;
use texfilter::metrics::{compare_images, ErrorMetrics};
use texfilter::reference::{self, ReferenceOptions};

use crate::args::{parse_pixel_filter, progress_bar, SceneArgs};

#[derive(Args, Debug)]
pub struct ScoreArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Samples per pixel of the reference.
    #[arg(long, default_value_t = texfilter::reference::DEFAULT_SPP)]
    pub spp: u32,
    /// Pixel filter of the reference: box, tent or gaussian.
    #[arg(long, default_value = "gaussian")]
    pub pixel_filter: String,
    /// Seed of the reference's sample pattern.
    #[arg(long, default_value_t = texfilter::reference::DEFAULT_SEED)]
    pub seed: u64,
    /// Print JSON (one object per image, the keys of `compare`'s metrics.json) instead of
    /// a table.
    #[arg(long)]
    pub json: bool,
    /// The images to score: 8-bit RGB(A), the size of the scene's render, encoded as the
    /// scene's colour space (sRGB unless `--color linear`), as `texfilter render` writes.
    #[arg(required = true)]
    pub images: Vec<PathBuf>,
}

/// One scored image.
#[derive(serde::Serialize)]
struct Scored {
    image: String,
    psnr_covered: Option<f64>,
    psnr_all: Option<f64>,
    ssim: Option<f64>,
    ssim_all: Option<f64>,
    mae: Option<f64>,
    mae_all: Option<f64>,
    flip: Option<f64>,
    flip_all: Option<f64>,
}

impl Scored {
    fn new(image: String, e: &ErrorMetrics) -> Self {
        let f = |v: f64| v.is_finite().then_some(v);
        Scored {
            image,
            psnr_covered: f(e.psnr_covered),
            psnr_all: f(e.psnr_all),
            ssim: f(e.ssim_covered),
            ssim_all: f(e.ssim_all),
            mae: f(e.mae_covered),
            mae_all: f(e.mae_all),
            flip: f(e.flip_covered),
            flip_all: f(e.flip_all),
        }
    }
}

/// Reads `path` as 8-bit RGBA of size `w` x `h`.
pub(crate) fn read_image(path: &PathBuf, w: u32, h: u32) -> Result<RgbaImage> {
    let img = image::open(path)
        .map_err(|e| texfilter::Error::file(path, format!("cannot read the image: {e}")))?
        .to_rgba8();
    if img.dimensions() != (w, h) {
        anyhow::bail!(texfilter::Error::file(
            path,
            format!(
                "is {}x{}, the scene renders {w}x{h} (pass --size {}x{})",
                img.width(),
                img.height(),
                img.width(),
                img.height()
            )
        ));
    }
    Ok(img)
}

pub fn run(a: ScoreArgs) -> Result<()> {
    let pixel_filter = parse_pixel_filter(&a.pixel_filter)?;
    let (scene, (w, h)) = a.scene.load()?;
    let mut opts = ReferenceOptions::new(w, h);
    opts.samples_per_pixel = a.spp;
    opts.pixel_filter = pixel_filter;
    opts.seed = a.seed;
    let images = a
        .images
        .iter()
        .map(|p| read_image(p, w, h))
        .collect::<Result<Vec<_>>>()?;
    let bar = progress_bar("reference", 0);
    let reference = reference::render(&scene, &opts, &|done, total| {
        bar.set_length(total);
        bar.set_position(done);
    })?;
    bar.finish_and_clear();
    let cs = scene.color_space();
    let reference8 = reference.to_rgba8(cs);
    let covered = reference.fully_covered();
    let mut rows = Vec::new();
    for (path, img) in a.images.iter().zip(&images) {
        let (errors, _) = compare_images(&reference8, img, &covered)?;
        rows.push(Scored::new(path.display().to_string(), &errors));
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&rows)?);
        return Ok(());
    }
    let cell = |v: Option<f64>, d: usize| match v {
        Some(v) => format!("{v:.d$}"),
        None => "-".into(),
    };
    println!(
        "{:<40} {:>9} {:>9} {:>7} {:>7} {:>7}",
        "image", "PSNR cov", "PSNR all", "SSIM", "MAE", "FLIP"
    );
    for r in &rows {
        println!(
            "{:<40} {:>9} {:>9} {:>7} {:>7} {:>7}",
            r.image,
            cell(r.psnr_covered, 2),
            cell(r.psnr_all, 2),
            cell(r.ssim, 4),
            cell(r.mae, 2),
            cell(r.flip, 4)
        );
    }
    eprintln!(
        "reference: {} spp, {} pixel filter, seed {}; {} fully covered pixels",
        opts.samples_per_pixel,
        opts.pixel_filter,
        opts.seed,
        covered.iter().filter(|&&c| c).count()
    );
    Ok(())
}
