//! `texfilter render`: one scene, one filter, one PNG (or OpenEXR of the float image).

use std::path::PathBuf;

use anyhow::Result;
use clap::Args;
use texfilter::color::{linear_to_rgba8, ColorSpace};
use texfilter::framebuffer::{PixelFilter, RenderedImage};
use texfilter::sampler::Filter;
use texfilter::scene::{RenderOptions, Scene, View};

use crate::args::{
    parse_pixel_filter, progress_bar, sampler_for, Sampling, SamplingArgs, SceneArgs,
};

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
    /// Output file: PNG (8-bit, encoded in the scene's colour space), or, named `*.exr`,
    /// OpenEXR of the float image as rendered, 32-bit linear RGBA (the cost view: texels
    /// per pixel in R, G and B) for exact comparisons and HDR tools.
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
    let mut opts = render_options(filter, view, a.spp, pixel_filter, &sampling, (w, h));
    if let Some(fixed) = fixed_level {
        opts.sampler = fixed;
    }
    let label = match a.mip_level {
        Some(k) => format!("mip level {k}"),
        None => filter.to_string(),
    };
    let frame = scene.frame(&opts)?;
    let bar = progress_bar(&format!("{} {label}", scene.name), 0);
    let image = frame.render_with_progress(&|done, total| {
        bar.set_length(total);
        bar.set_position(done);
    });
    bar.finish_and_clear();
    if crate::exr_file::is_exr(&a.output) {
        save_float_picture(view, &image, &a.output)?;
    } else {
        texfilter::framebuffer::save_png(&picture(&scene, view, &image), &a.output)?;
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

/// The render options of `texfilter render` for these validated flags (shared with
/// `texfilter serve`, so both render the same image for the same settings).
pub fn render_options(
    filter: Filter,
    view: View,
    spp: u32,
    pixel_filter: PixelFilter,
    sampling: &Sampling,
    (w, h): (u32, u32),
) -> RenderOptions {
    RenderOptions {
        samples_per_pixel: spp,
        pixel_filter,
        derivatives: sampling.derivatives,
        seed: sampling.seed,
        view,
        ..RenderOptions::new(w, h, sampler_for(filter, sampling))
    }
}

/// The 8-bit picture of a render as `texfilter render` writes it: the cost view as a heat
/// map of texels per pixel (scaled to the image's maximum), every other view encoded in
/// the scene's colour space.
pub fn picture(scene: &Scene, view: View, image: &RenderedImage) -> image::RgbaImage {
    match view {
        View::Cost => {
            let texels: Vec<f32> = image.texels.iter().map(|&t| t as f32).collect();
            let max = texels.iter().copied().fold(1.0, f32::max);
            texfilter::viz::heat_map(&texels, image.width, image.height, max)
        }
        _ => encode_parallel(image, scene.color_space()),
    }
}

/// The float picture of a render, as `texfilter render -o *.exr` writes it: the linear
/// colour as rendered, except the cost view, whose texels per pixel fill R, G and B (exact:
/// counts below 2^24), alpha 1.
fn save_float_picture(view: View, image: &RenderedImage, path: &std::path::Path) -> Result<()> {
    let counts: Vec<glam::Vec4>;
    let pixels = match view {
        View::Cost => {
            counts = image
                .texels
                .iter()
                .map(|&t| glam::Vec4::new(t as f32, t as f32, t as f32, 1.0))
                .collect();
            &counts
        }
        _ => &image.pixels,
    };
    crate::exr_file::save_exr(image.width, image.height, pixels, path)
}

/// [`RenderedImage::to_rgba8`] with the same bytes, bands of rows encoded in parallel (a
/// 4096x4096 frame has 16 million pixels to encode).
pub fn encode_parallel(image: &RenderedImage, encoding: ColorSpace) -> image::RgbaImage {
    use rayon::prelude::*;
    const BAND_ROWS: usize = 16;
    let w = image.width.max(1) as usize;
    let mut bytes = vec![0u8; image.pixels.len() * 4];
    bytes
        .par_chunks_mut(4 * w * BAND_ROWS)
        .zip(image.pixels.par_chunks(w * BAND_ROWS))
        .for_each(|(out, band)| {
            for (o, &c) in out.chunks_exact_mut(4).zip(band) {
                o.copy_from_slice(&linear_to_rgba8(c, encoding));
            }
        });
    image::RgbaImage::from_raw(image.width, image.height, bytes).expect("w * h * 4 bytes")
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parallel_encoding_equals_the_library_s() {
        let scene = texfilter::scene::builtin("grazing-plane", ColorSpace::Srgb).unwrap();
        for (w, h) in [(67, 45), (1, 9), (128, 1)] {
            let opts = RenderOptions::new(w, h, Filter::Trilinear.sampler());
            let image = scene.render(&opts).unwrap();
            for cs in [ColorSpace::Srgb, ColorSpace::Linear] {
                let expected = image.to_rgba8(cs);
                assert!(encode_parallel(&image, cs) == expected, "{w}x{h} {cs:?}");
            }
            assert!(picture(&scene, View::Color, &image) == image.to_rgba8(ColorSpace::Srgb));
        }
        // Every 8-bit boundary's neighbourhood, out-of-range values and NaN.
        let mut values = vec![f32::NAN, -1.0, -0.0, 0.0, 1.0, 2.0, f32::INFINITY];
        for i in 0..=100_000 {
            values.push(i as f32 / 100_000.0);
        }
        let pixels: Vec<glam::Vec4> = values
            .iter()
            .cycle()
            .take(values.len() * 3)
            .map(|&v| glam::Vec4::new(v, 1.0 - v, v * 0.5, v))
            .collect();
        let n = pixels.len() as u32;
        let image = RenderedImage {
            width: n / 3,
            height: 3,
            pixels,
            texels: vec![0; n as usize],
            coverage: vec![0; n as usize],
            samples_per_pixel: 1,
            filter_margin: 0,
        };
        for cs in [ColorSpace::Srgb, ColorSpace::Linear] {
            assert!(encode_parallel(&image, cs) == image.to_rgba8(cs), "{cs:?}");
        }
    }
}
