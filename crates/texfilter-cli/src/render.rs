//! `texfilter render`: one scene, one filter, one PNG.

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use texfilter::sampler::Filter;
use texfilter::scene::{RenderOptions, View};

use crate::args::{parse_pixel_filter, progress_bar, sampler_for, SamplingArgs, SceneArgs};

#[derive(Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    #[command(flatten)]
    pub sampling: SamplingArgs,
    /// Texture filter: nearest, bilinear, nearest-mip-nearest, bilinear-mip-nearest,
    /// nearest-mip-linear, trilinear, aniso2/4/8/16, ewa (the pixel's Gaussian; also
    /// ewa-gaussian), ewa-pbrt (pbrt-v4's kernel), feline2/4/8/16 (feline = feline16; OpenGL
    /// names accepted).
    #[arg(long, default_value = "trilinear")]
    pub filter: String,
    /// Every lookup at this mip level (textureLod: bilinear in the level, a fractional level
    /// blends two; 0 is the full-size level; beyond the last level reads the last), instead
    /// of the filter's own choice: the lecture's "everything at level k".
    #[arg(long, conflicts_with = "filter", allow_negative_numbers = true)]
    pub mip_level: Option<f32>,
    /// Samples per pixel (supersampling; the fragment stage runs per sample).
    #[arg(long, default_value_t = 1)]
    pub spp: u32,
    /// Pixel filter for the resolve: box, tent or gaussian.
    #[arg(long, default_value = "box")]
    pub pixel_filter: String,
    /// What to write: color, mip-level, mip-level-continuous, cost, or flat (one constant
    /// colour, as the homework asks).
    #[arg(long, default_value = "color")]
    pub view: String,
    /// Output PNG.
    #[arg(short, long)]
    pub output: PathBuf,
}

pub fn run(a: RenderArgs) -> Result<()> {
    let filter: Filter = a.filter.parse()?;
    let view: View = a.view.parse()?;
    let pixel_filter = parse_pixel_filter(&a.pixel_filter)?;
    let sampling = a.sampling.parse()?;
    let fixed_level = a
        .mip_level
        .map(texfilter::sampler::SamplerDescriptor::at_mip_level)
        .transpose()
        .map_err(|e| anyhow::anyhow!("--mip-level: {e}"))?;
    let (scene, (w, h)) = a.scene.load()?;
    let sampler = match fixed_level {
        Some(s) => s,
        None => sampler_for(filter, &sampling),
    };
    let label = match a.mip_level {
        Some(k) => format!("mip level {k}"),
        None => filter.to_string(),
    };
    let opts = RenderOptions {
        samples_per_pixel: a.spp,
        pixel_filter,
        derivatives: sampling.derivatives,
        seed: sampling.seed,
        view,
        ..RenderOptions::new(w, h, sampler)
    };
    let frame = scene.frame(&opts)?;
    let bar = progress_bar(&format!("{} {label}", scene.name), 0);
    let image = frame.render_with_progress(&|done, total| {
        bar.set_length(total);
        bar.set_position(done);
    });
    bar.finish_and_clear();
    match view {
        View::Cost => {
            let texels: Vec<f32> = image.texels.iter().map(|&t| t as f32).collect();
            let max = texels.iter().copied().fold(1.0, f32::max);
            let map = texfilter::viz::heat_map(&texels, w, h, max);
            texfilter::framebuffer::save_png(&map, &a.output)?;
        }
        _ => image.save_png(&a.output, scene.color_space())?,
    }
    eprintln!(
        "wrote {} ({}x{}, {}, {:.1} texels per pixel)",
        a.output.display(),
        w,
        h,
        label,
        image.mean_texels(None)
    );
    Ok(())
}
