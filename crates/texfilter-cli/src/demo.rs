//! `texfilter demo`: the lecture's figure set on the grazing plane, written as a
//! `compare` report with the lecture's extra figures (the high-resolution view, the box
//! reference) and a first section that shows them in the lecture's order.

use std::path::{Path, PathBuf};
use std::time::Instant;

use anyhow::Result;
use clap::Args;
use image::RgbaImage;
use texfilter::color::ColorSpace;
use texfilter::framebuffer::PixelFilter;
use texfilter::metrics;
use texfilter::report::{
    render_file, score_outside, CameraPath, CompareOptions, Comparison, ExtraFigure, FigureRef,
    MIP_LEVEL_CONTINUOUS_FILE, MIP_LEVEL_FILE, REFERENCE_FILE,
};
use texfilter::sampler::Filter;
use texfilter::scene::{self, RenderOptions, Scene};

use crate::args::parse_size;
use crate::compare::{
    check_camera_path, check_out_dir, compare_with_progress, shimmer_with_progress, write_and_print,
};

#[derive(Args, Debug)]
pub struct DemoArgs {
    /// Output directory (created; files of the same names are replaced).
    #[arg(long)]
    pub out: PathBuf,
    /// Samples per pixel of the references.
    #[arg(long, default_value_t = texfilter::reference::DEFAULT_SPP)]
    pub spp: u32,
    /// Image size WxH of the filters and references (the high-resolution view is 5 times
    /// larger on each side).
    #[arg(long, default_value = "256x256")]
    pub size: String,
    /// Frames of the dolly path along which shimmer is measured (0: no shimmer section).
    #[arg(long, default_value_t = 8)]
    pub frames: u32,
    /// Samples per pixel of the reference frames along the path.
    #[arg(long, default_value_t = 128)]
    pub path_spp: u32,
    /// A directory of images another renderer drew of the demo's scene (every *.png in it,
    /// the demo's size, sRGB): each is scored against the same references and listed under
    /// the filters, named by its file name. `bench/mesa/quality.sh` writes Mesa's into
    /// bench/mesa/out/demo-mesa.
    #[arg(long)]
    pub mesa_images: Option<PathBuf>,
}

/// The `*.png` files of `dir`, by name, each read and checked to be `w` x `h`.
fn read_outside_images(dir: &Path, w: u32, h: u32) -> Result<Vec<(String, RgbaImage)>> {
    let entries = std::fs::read_dir(dir)
        .map_err(|e| texfilter::Error::file(dir, format!("cannot read the directory: {e}")))?;
    let mut paths: Vec<PathBuf> = entries
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|x| x.eq_ignore_ascii_case("png")))
        .collect();
    paths.sort();
    if paths.is_empty() {
        anyhow::bail!(texfilter::Error::file(dir, "holds no .png image"));
    }
    paths
        .iter()
        .map(|p| {
            let label = p
                .file_stem()
                .unwrap_or_default()
                .to_string_lossy()
                .into_owned();
            Ok((label, crate::score::read_image(p, w, h)?))
        })
        .collect()
}

/// The filters measured in motion: the lecture's steps from aliasing to EWA.
const SHIMMER_FILTERS: [Filter; 7] = [
    Filter::Nearest,
    Filter::BilinearMipNearest,
    Filter::Trilinear,
    Filter::Anisotropic(16),
    Filter::Feline(16),
    Filter::Ewa(16),
    Filter::EwaPbrt(16),
];

/// The high-resolution view is this many times the size of the others on each side.
const HIGH_RES_SCALE: u32 = 5;
const HIGH_RES_FILE: &str = "high-resolution.png";
const BOX_REFERENCE_FILE: &str = "reference-box.png";

pub fn run(a: DemoArgs) -> Result<()> {
    let start = Instant::now();
    let (w, h) = parse_size(&a.size)?;
    let high = (w * HIGH_RES_SCALE, h * HIGH_RES_SCALE);
    texfilter::framebuffer::check_size(high.0, high.1)?;
    let scene = scene::builtin("grazing-plane", ColorSpace::Srgb)?;
    let mut options = CompareOptions::new(w, h);
    options.reference.samples_per_pixel = a.spp;
    options.validate()?;
    if a.frames != 0 {
        check_camera_path(&scene, CameraPath::Dolly, a.frames)?;
    }
    check_out_dir(&a.out)?;
    let outside = match &a.mesa_images {
        Some(dir) => read_outside_images(dir, w, h)?,
        None => Vec::new(),
    };

    let mut c = compare_with_progress(&scene, &options)?;
    for (label, image) in &outside {
        c.outside.push(score_outside(&c, label, image)?);
    }
    if a.frames != 0 {
        let mut path_options = options.clone();
        path_options.filters = SHIMMER_FILTERS.to_vec();
        path_options.reference.samples_per_pixel = a.path_spp;
        shimmer_with_progress(&scene, &path_options, (CameraPath::Dolly, a.frames), &mut c)?;
    }
    // The lecture's box reference is one of the comparison's further references.
    let box_ref = c
        .other_references
        .iter()
        .find(|(pf, _)| *pf == PixelFilter::Box)
        .map(|(_, r)| r.clone())
        .ok_or_else(|| anyhow::anyhow!("the comparison has no box reference"))?;
    let high_res = scene.render(&RenderOptions::new(
        high.0,
        high.1,
        Filter::Nearest.sampler(),
    ))?;
    let cs = scene.color_space();
    c.extras = vec![
        ExtraFigure {
            file: HIGH_RES_FILE.into(),
            label: "high resolution, point sampled".into(),
            caption: format!("{}x{}, nearest (click for full size)", high.0, high.1),
            image: high_res.to_rgba8(cs),
        },
        ExtraFigure {
            file: BOX_REFERENCE_FILE.into(),
            label: "reference, box".into(),
            caption: format!("{} spp, box pixel filter: the lecture's", a.spp),
            image: box_ref.to_rgba8(cs),
        },
    ];
    c.title = "texfilter demo: the lecture's texture filtering figures".into();
    c.lecture = lecture_figures(&c, high, a.spp);
    c.notes = notes(&scene, &c, &box_ref)?;
    write_and_print(&a.out, &c)?;
    eprintln!("demo finished in {:.1} s", start.elapsed().as_secs_f64());
    Ok(())
}

/// The lecture's figures in its order.
fn lecture_figures(c: &Comparison, high: (u32, u32), spp: u32) -> Vec<FigureRef> {
    let (w, h) = (c.reference.width, c.reference.height);
    let fig = |file: &str, label: &str, caption: String| FigureRef {
        file: file.into(),
        label: label.into(),
        caption,
    };
    let filter_fig = |f: Filter, label: &str| fig(&render_file(f), label, psnr_caption(c, f));
    vec![
        fig(
            HIGH_RES_FILE,
            "high resolution",
            format!("{}x{}, point sampled", high.0, high.1),
        ),
        filter_fig(Filter::Nearest, "point sampling"),
        fig(
            BOX_REFERENCE_FILE,
            "supersampled, box",
            format!("{w}x{h}, {spp} spp, box pixel filter (the lecture's)"),
        ),
        fig(
            REFERENCE_FILE,
            "supersampled, gaussian",
            format!("{w}x{h}, {spp} spp, gaussian pixel filter: the reference of the metrics"),
        ),
        fig(
            MIP_LEVEL_FILE,
            "mip level, rounded",
            "one colour per level".into(),
        ),
        fig(
            MIP_LEVEL_CONTINUOUS_FILE,
            "mip level, continuous",
            "colours blended between levels".into(),
        ),
        filter_fig(Filter::BilinearMipNearest, "nearest-level mipmapping"),
        filter_fig(Filter::Trilinear, "trilinear"),
        filter_fig(Filter::Anisotropic(16), "anisotropic 16x"),
        filter_fig(Filter::Feline(16), "line of Gaussian blobs (Feline)"),
        filter_fig(Filter::Ewa(16), "EWA, the pixel's Gaussian"),
    ]
}

fn psnr_caption(c: &Comparison, f: Filter) -> String {
    match c.filters.iter().find(|m| m.filter == f) {
        Some(m) => format!(
            "{f}: PSNR {:.2} dB, {:.1} texels/px",
            m.errors.psnr_covered, m.texels_per_pixel
        ),
        None => f.to_string(),
    }
}

/// PSNR (fully covered pixels) of filter `f`'s render against `reference`.
fn psnr_against(
    scene: &Scene,
    c: &Comparison,
    f: Filter,
    reference: &texfilter::framebuffer::RenderedImage,
) -> Result<f64> {
    let cs = scene.color_space();
    let m = c
        .filters
        .iter()
        .find(|m| m.filter == f)
        .ok_or_else(|| anyhow::anyhow!("filter {f} was not measured"))?;
    let mask = reference.fully_covered();
    Ok(metrics::psnr(
        &reference.to_rgba8(cs),
        &m.image.to_rgba8(cs),
        Some(&mask),
    )?)
}

/// The page's explanation, with the measured numbers that back it.
fn notes(
    scene: &Scene,
    c: &Comparison,
    box_ref: &texfilter::framebuffer::RenderedImage,
) -> Result<Vec<String>> {
    let tri = Filter::Trilinear;
    let aniso = Filter::Anisotropic(16);
    let box_tri = psnr_against(scene, c, tri, box_ref)?;
    let box_aniso = psnr_against(scene, c, aniso, box_ref)?;
    let gauss_tri = psnr_against(scene, c, tri, &c.reference)?;
    let gauss_aniso = psnr_against(scene, c, aniso, &c.reference)?;
    Ok(vec![
        "The grazing plane of docs/design.md: a 512x512 checkerboard repeated every 2 units on a \
         plane seen at a grazing angle, so the texture is minified more and more, and more \
         along the view direction than across it, towards the horizon. Point sampling \
         aliases into moire; mipmapping removes it by reading prefiltered levels but blurs \
         along the horizon, since one isotropic level must cover an elongated footprint; \
         anisotropic filtering and EWA follow the footprint's shape."
            .into(),
        format!(
            "Why the box reference still shows moire: it is signal, not noise. The arcs stay \
             the same at 512, 2048 and 8192 samples, because a box pixel filter passes much of \
             the checkerboard's detail above the pixel rate, and the pixel grid turns that \
             detail into moire however many samples average it. A reference with moire \
             rewards the filters that keep that detail: against the box reference trilinear \
             scores {box_tri:.2} dB and anisotropic 16x {box_aniso:.2} dB (PSNR, fully covered \
             pixels); against the gaussian one (standard deviation 0.5 pixel), which removes \
             most detail above the pixel rate, {gauss_tri:.2} and {gauss_aniso:.2} dB. Every \
             metric below is against the gaussian reference."
        ),
    ])
}
