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
use texfilter::sampler::{Filter, LodFormula, SamplerDescriptor};
use texfilter::scene::{self, RenderOptions, Scene, View};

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
const PYRAMID_FILE: &str = "pyramid.png";
/// The lecture's "everything at level k" figures.
const SINGLE_LEVELS: [u32; 3] = [0, 2, 4];

fn level_file(k: u32) -> String {
    format!("level-{k}.png")
}

fn formula_file(formula: LodFormula) -> String {
    match formula {
        LodFormula::Min => "trilinear-lod-min.png".into(),
        LodFormula::Mean => "trilinear-lod-mean.png".into(),
        _ => render_file(Filter::Trilinear),
    }
}

/// One of the lecture's last two figures, measured: the file it is written as, its PSNR
/// (fully covered pixels) against the reference and, with a camera path, its temporal
/// error.
struct Measured {
    file: String,
    psnr: f64,
    temporal_error: Option<f64>,
}

/// Each setting (a level, a formula) measured, and the pictures to add to the report.
type Figures<K> = (Vec<(K, Measured)>, Vec<ExtraFigure>);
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
    let (levels, level_figures) = single_level_figures(&scene, &options, &c)?;
    let (formulas, formula_figures) = lod_formula_figures(&scene, &options, &c)?;
    c.extras.push(ExtraFigure {
        file: PYRAMID_FILE.into(),
        label: "the mip pyramid".into(),
        caption: format!(
            "the texture's {} levels, each half the size of the one before",
            scene.texture.level_count()
        ),
        image: texfilter::viz::pyramid_image(&scene.texture, cs),
    });
    c.extras.extend(level_figures);
    c.extras.extend(formula_figures);
    c.title = "texfilter demo: the lecture's texture filtering figures".into();
    c.lecture = lecture_figures(&c, high, a.spp);
    c.lecture.extend(last_two_figures(&levels, &formulas));
    c.notes = notes(&scene, &c, &box_ref)?;
    c.notes.extend(last_two_notes(&levels, &formulas));
    write_and_print(&a.out, &c)?;
    eprintln!("demo finished in {:.1} s", start.elapsed().as_secs_f64());
    Ok(())
}

/// PSNR (fully covered pixels) of `image` against `c`'s reference.
fn psnr_of(c: &Comparison, cs: ColorSpace, image: &RgbaImage) -> Result<f64> {
    let mask = c.reference.fully_covered();
    Ok(metrics::psnr(
        &c.reference.to_rgba8(cs),
        image,
        Some(&mask),
    )?)
}

/// "Everything at level k" for each of `SINGLE_LEVELS`: the render (every lookup at level
/// k, as textureLod) and its PSNR.
fn single_level_figures(
    scene: &Scene,
    options: &CompareOptions,
    c: &Comparison,
) -> Result<Figures<u32>> {
    let cs = scene.color_space();
    let (mut measured, mut figures) = (Vec::new(), Vec::new());
    for k in SINGLE_LEVELS {
        let opts = RenderOptions {
            sampler: SamplerDescriptor::at_mip_level(k as f32)?,
            ..options.render_options(Filter::Trilinear, View::Color)
        };
        let image = scene.render(&opts)?.to_rgba8(cs);
        let psnr = psnr_of(c, cs, &image)?;
        let downsampled = 1u32 << k;
        figures.push(ExtraFigure {
            file: level_file(k),
            label: format!("everything at level {k}"),
            caption: format!(
                "every lookup at level {k} (downsampled {downsampled}x): PSNR {psnr:.2} dB"
            ),
            image,
        });
        measured.push((
            k,
            Measured {
                file: level_file(k),
                psnr,
                temporal_error: None,
            },
        ));
    }
    Ok((measured, figures))
}

/// Trilinear with the level from the max (the default `length`), the mean and the min of
/// the two directions' lengths: the renders, PSNR and, along the demo's path, shimmer.
fn lod_formula_figures(
    scene: &Scene,
    options: &CompareOptions,
    c: &Comparison,
) -> Result<Figures<LodFormula>> {
    let cs = scene.color_space();
    let trilinear = c
        .filters
        .iter()
        .find(|m| m.filter == Filter::Trilinear)
        .ok_or_else(|| anyhow::anyhow!("the demo measures trilinear"))?;
    let shimmer_of_trilinear = c.shimmer.as_ref().and_then(|s| {
        s.filters
            .iter()
            .find(|f| f.filter == Filter::Trilinear)
            .map(|f| f.temporal_error)
    });
    let mut measured = vec![(
        LodFormula::Length,
        Measured {
            file: render_file(Filter::Trilinear),
            psnr: trilinear.errors.psnr_covered,
            temporal_error: shimmer_of_trilinear,
        },
    )];
    let mut figures = Vec::new();
    for formula in [LodFormula::Mean, LodFormula::Min] {
        let mut opts = options.render_options(Filter::Trilinear, View::Color);
        opts.sampler.lod_formula = formula;
        let image = scene.render(&opts)?.to_rgba8(cs);
        let psnr = psnr_of(c, cs, &image)?;
        let temporal_error = match &c.shimmer {
            Some(s) => Some(texfilter::report::measure_along(scene, s, &opts)?.0),
            None => None,
        };
        let name = if formula == LodFormula::Min {
            "min"
        } else {
            "mean"
        };
        let shimmer = temporal_error.map_or(String::new(), |t| format!(", shimmer {t:.1}"));
        figures.push(ExtraFigure {
            file: formula_file(formula),
            label: format!("trilinear, D = {name} of the two directions"),
            caption: format!("--lod-formula {name}: PSNR {psnr:.2} dB{shimmer}"),
            image,
        });
        measured.push((
            formula,
            Measured {
                file: formula_file(formula),
                psnr,
                temporal_error,
            },
        ));
    }
    Ok((measured, figures))
}

/// The lecture's last two figures for the first section: the pyramid and the scene at
/// levels 0, 2 and 4; trilinear with max, mean and min.
fn last_two_figures(
    levels: &[(u32, Measured)],
    formulas: &[(LodFormula, Measured)],
) -> Vec<FigureRef> {
    let mut out = vec![FigureRef {
        file: PYRAMID_FILE.into(),
        label: "the mip pyramid".into(),
        caption: "level 0 at the left, each level half the size of the one before".into(),
    }];
    for (k, m) in levels {
        out.push(FigureRef {
            file: m.file.clone(),
            label: format!("everything at level {k}"),
            caption: format!("downsampled {}x: PSNR {:.2} dB", 1u32 << k, m.psnr),
        });
    }
    for (formula, m) in formulas {
        let name = match formula {
            LodFormula::Min => "min",
            LodFormula::Mean => "mean",
            _ => "max",
        };
        let shimmer = m
            .temporal_error
            .map_or(String::new(), |t| format!(", shimmer {t:.1}"));
        out.push(FigureRef {
            file: m.file.clone(),
            label: format!("trilinear, D = {name}"),
            caption: format!("PSNR {:.2} dB{shimmer}", m.psnr),
        });
    }
    out
}

/// The sentences under the last two figures, with their numbers.
fn last_two_notes(levels: &[(u32, Measured)], formulas: &[(LodFormula, Measured)]) -> Vec<String> {
    let level_numbers: Vec<String> = levels
        .iter()
        .map(|(k, m)| format!("level {k} {:.2} dB", m.psnr))
        .collect();
    let of = |f: LodFormula| formulas.iter().find(|(g, _)| *g == f).map(|(_, m)| m);
    let describe = |f: LodFormula| {
        of(f).map_or(String::new(), |m| match m.temporal_error {
            Some(t) => format!("{:.2} dB, shimmer {t:.1}", m.psnr),
            None => format!("{:.2} dB", m.psnr),
        })
    };
    vec![
        format!(
            "Everything at one level (every lookup at level k, as GLSL's textureLod): {}. \
             Level 0 aliases in the distance, where a pixel covers many texels; coarser levels \
             blur the near rows, where a texel already covers a pixel; level 4 of this \
             checkerboard, whose squares are 8 texels wide, is a uniform grey. No single level \
             serves the whole image, so the level must follow the footprint, pixel by pixel.",
            level_numbers.join(", ")
        ),
        format!(
            "Why D = max and not min or average? Trilinear with D the max of the two \
             directions' lengths (the default): {}; their mean: {}; their min: {} (PSNR against \
             the reference; shimmer: the temporal error along the dolly path, lower is \
             steadier). Min aliases along the stretched direction, since one isotropic level \
             fine enough for the short direction under-filters the long one; max blurs across \
             it instead; mean sits between and does both a little. Only anisotropic filtering \
             (Feline, EWA) escapes the choice, by filtering each direction at its own size.",
            describe(LodFormula::Length),
            describe(LodFormula::Mean),
            describe(LodFormula::Min)
        ),
    ]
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
