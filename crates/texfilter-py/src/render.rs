//! Scenes, renders, references and metrics: `texfilter.render`, `reference`, `score` and
//! `compare`, with the CLI's flags as keywords and its defaults, so that
//! `texfilter.render(scene="grazing-plane", filter="aniso16")` is pixel for pixel
//! `texfilter render --scene grazing-plane --filter aniso16`.

use std::path::PathBuf;

use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyDict;
use texfilter::color::ColorSpace;
use texfilter::framebuffer::PixelFilter;
use texfilter::metrics::compare_images;
use texfilter::reference::{self as refs, ReferenceOptions};
use texfilter::report::{self, CompareOptions};
use texfilter::sampler::{Filter, LodFormula, SamplerDescriptor};
use texfilter::scene::{self, RenderOptions, Scene, View};
use texfilter::Error;

use crate::errors::{guard_lib, to_py, value_error};
use crate::image::{rgba8_from, PyImage};
use crate::sampler::PySampler;
use crate::texture::PyTexture;

/// Which scene, with which texture, camera and size (the CLI's `SceneArgs`).
#[derive(FromPyObject)]
pub enum TextureArg {
    Texture(PyTexture),
    Path(PathBuf),
}

/// A scene ready to render, and the image size.
pub struct SceneSpec {
    pub scene: Scene,
    pub size: (u32, u32),
}

/// The scene `spec` (a built-in name or a .toml/.obj/.gltf/.glb file) with the overrides
/// applied as `texfilter render` applies them.
#[allow(clippy::too_many_arguments)]
pub fn load_scene(
    spec: &str,
    color: &str,
    texture: Option<TextureArg>,
    size: Option<(u32, u32)>,
    eye: Option<[f32; 3]>,
    target: Option<[f32; 3]>,
    fov: Option<f32>,
) -> PyResult<SceneSpec> {
    let space: ColorSpace = color.parse().map_err(to_py)?;
    let mut scene = guard_lib(|| scene::open(spec, space))?;
    match texture {
        Some(TextureArg::Texture(t)) => {
            scene.texture = t.texture.clone();
        }
        Some(TextureArg::Path(p)) => {
            let t = guard_lib(|| {
                texfilter::texture::Texture::load(
                    &p,
                    space,
                    texfilter::texture::DownsampleFilter::Box,
                    texfilter::texture::TextureLimits::default(),
                )
            })?;
            scene = scene.with_texture(t);
        }
        None => {}
    }
    if eye.is_some() || target.is_some() || fov.is_some() {
        let mut cam = scene
            .camera()
            .ok_or_else(|| value_error(format!("scene '{spec}' has no camera to override")))?;
        if let Some(e) = eye {
            cam.eye = e.into();
        }
        if let Some(t) = target {
            cam.target = t.into();
        }
        if let Some(f) = fov {
            cam.fov_y_degrees = f;
        }
        cam.validate().map_err(to_py)?;
        scene = scene.with_camera(cam);
    }
    let size = size.unwrap_or(scene.default_size);
    texfilter::framebuffer::check_size(size.0, size.1).map_err(to_py)?;
    Ok(SceneSpec { scene, size })
}

/// A filter given by name or as a `Sampler`.
#[derive(FromPyObject)]
pub enum FilterArg {
    Sampler(PySampler),
    Name(String),
}

impl FilterArg {
    /// The sampler state and the preset's name; `lod_bias` and `lod_formula` apply to a
    /// name (as the CLI's flags do) and are errors next to a `Sampler`, which has its own.
    fn resolve(
        self,
        lod_bias: Option<f32>,
        lod_formula: Option<&str>,
    ) -> PyResult<(SamplerDescriptor, Filter)> {
        match self {
            FilterArg::Sampler(s) => {
                if lod_bias.is_some() || lod_formula.is_some() {
                    return Err(value_error(
                        "lod_bias and lod_formula belong in the Sampler when filter is a Sampler",
                    ));
                }
                Ok((s.descriptor, s.filter))
            }
            FilterArg::Name(n) => {
                let filter: Filter = n.parse().map_err(to_py)?;
                let bias = lod_bias.unwrap_or(0.0);
                if !bias.is_finite() {
                    return Err(value_error("lod_bias must be finite"));
                }
                let formula: LodFormula = lod_formula.unwrap_or("length").parse().map_err(to_py)?;
                Ok((
                    SamplerDescriptor {
                        lod_bias: bias,
                        lod_formula: formula,
                        ..filter.sampler()
                    },
                    filter,
                ))
            }
        }
    }
}

/// Renders a scene with one filter: `texfilter render` as a function.
#[pyfunction]
#[pyo3(signature = (
    scene = "grazing-plane", filter = FilterArg::Name("trilinear".into()), *, size = None,
    texture = None, eye = None, target = None, fov = None, color = "srgb", spp = 1,
    pixel_filter = "box", derivatives = "quad", lod_bias = None, lod_formula = None,
    seed = 1, view = "color"
))]
#[allow(clippy::too_many_arguments)]
pub fn render(
    py: Python<'_>,
    scene: &str,
    filter: FilterArg,
    size: Option<(u32, u32)>,
    texture: Option<TextureArg>,
    eye: Option<[f32; 3]>,
    target: Option<[f32; 3]>,
    fov: Option<f32>,
    color: &str,
    spp: u32,
    pixel_filter: &str,
    derivatives: &str,
    lod_bias: Option<f32>,
    lod_formula: Option<&str>,
    seed: u64,
    view: &str,
) -> PyResult<PyImage> {
    let (sampler, preset) = filter.resolve(lod_bias, lod_formula)?;
    let view: View = view.parse().map_err(to_py)?;
    let pixel_filter: PixelFilter = pixel_filter.parse().map_err(to_py)?;
    let derivatives = derivatives.parse().map_err(to_py)?;
    let spec = load_scene(scene, color, texture, size, eye, target, fov)?;
    let (w, h) = spec.size;
    let opts = RenderOptions {
        samples_per_pixel: spp,
        pixel_filter,
        derivatives,
        seed,
        view,
        ..RenderOptions::new(w, h, sampler)
    };
    let image = py.detach(|| guard_lib(|| spec.scene.render(&opts)))?;
    let label = format!("{} {preset}", spec.scene.name);
    let mut out = PyImage::new(image, spec.scene.color_space(), label);
    out.lod_source = Some((spec.scene, opts));
    Ok(out)
}

/// The supersampled reference of a scene (`texfilter score`'s reference).
#[pyfunction]
#[pyo3(signature = (
    scene = "grazing-plane", *, size = None, texture = None, eye = None, target = None,
    fov = None, color = "srgb", spp = refs::DEFAULT_SPP, pixel_filter = "gaussian",
    seed = refs::DEFAULT_SEED
))]
#[allow(clippy::too_many_arguments)]
pub fn reference(
    py: Python<'_>,
    scene: &str,
    size: Option<(u32, u32)>,
    texture: Option<TextureArg>,
    eye: Option<[f32; 3]>,
    target: Option<[f32; 3]>,
    fov: Option<f32>,
    color: &str,
    spp: u32,
    pixel_filter: &str,
    seed: u64,
) -> PyResult<PyImage> {
    let pixel_filter: PixelFilter = pixel_filter.parse().map_err(to_py)?;
    let spec = load_scene(scene, color, texture, size, eye, target, fov)?;
    let mut opts = ReferenceOptions::new(spec.size.0, spec.size.1);
    opts.samples_per_pixel = spp;
    opts.pixel_filter = pixel_filter;
    opts.seed = seed;
    let image = py.detach(|| guard_lib(|| refs::render(&spec.scene, &opts, &|_, _| {})))?;
    let label = format!("{} reference", spec.scene.name);
    Ok(PyImage::new(image, spec.scene.color_space(), label))
}

/// The error measures of `image` against `reference` over `mask` (`texfilter score`'s
/// numbers, its JSON keys): both an `Image` or an (H, W, 4) uint8 array; `mask` an (H, W)
/// bool array, by default the reference's fully covered pixels (all pixels for an array).
#[pyfunction]
#[pyo3(signature = (image, reference, mask = None))]
pub fn score<'py>(
    py: Python<'py>,
    image: &Bound<'py, PyAny>,
    reference: &Bound<'py, PyAny>,
    mask: Option<&Bound<'py, PyAny>>,
) -> PyResult<Bound<'py, PyDict>> {
    // The reference's encoding rules: an Image encodes in its own colour space, and the
    // image under test is encoded the same way.
    let space = reference
        .cast::<PyImage>()
        .map(|r| r.get().color_space)
        .unwrap_or(ColorSpace::Srgb);
    let reference8 = rgba8_from(reference, "reference", space)?;
    let image8 = rgba8_from(image, "image", space)?;
    if reference8.dimensions() != image8.dimensions() {
        return Err(value_error(format!(
            "image is {}x{} but reference {}x{}",
            image8.width(),
            image8.height(),
            reference8.width(),
            reference8.height()
        )));
    }
    let (w, h) = reference8.dimensions();
    let mask: Vec<bool> = match mask {
        Some(m) => bool_mask(m, w, h)?,
        None => match reference.cast::<PyImage>() {
            Ok(r) => r.get().image.fully_covered(),
            Err(_) => vec![true; (w * h) as usize],
        },
    };
    let errors =
        py.detach(|| guard_lib(|| compare_images(&reference8, &image8, &mask).map(|(e, _)| e)))?;
    let d = PyDict::new(py);
    let f = |v: f64| v.is_finite().then_some(v);
    d.set_item("psnr_covered", f(errors.psnr_covered))?;
    d.set_item("psnr_all", f(errors.psnr_all))?;
    d.set_item("ssim", f(errors.ssim_covered))?;
    d.set_item("ssim_all", f(errors.ssim_all))?;
    d.set_item("mae", f(errors.mae_covered))?;
    d.set_item("mae_all", f(errors.mae_all))?;
    d.set_item("flip", f(errors.flip_covered))?;
    d.set_item("flip_all", f(errors.flip_all))?;
    Ok(d)
}

/// An (H, W) bool array (or anything numpy makes one of) as a mask.
pub fn bool_mask(m: &Bound<'_, PyAny>, w: u32, h: u32) -> PyResult<Vec<bool>> {
    let np = m.py().import("numpy")?;
    let a = np.call_method1("asarray", (m, "bool"))?;
    let a = a
        .cast::<PyArrayDyn<bool>>()
        .map_err(|_| value_error("mask must be an (H, W) bool array"))?;
    let shape = a.shape().to_vec();
    if shape != [h as usize, w as usize] {
        return Err(value_error(format!(
            "mask must have shape ({h}, {w}), got {}",
            crate::arrays::shape_text(&shape)
        )));
    }
    Ok(a.readonly().as_array().iter().copied().collect())
}

/// `texfilter compare` as a function: every filter (or `filters`) and the reference,
/// measured; returns `metrics.json` as a string (the Python side parses it) and writes the
/// report directory when `out` is given.
#[pyfunction]
#[pyo3(signature = (
    scene = "grazing-plane", *, filters = None, size = None, texture = None, eye = None,
    target = None, fov = None, color = "srgb", spp = refs::DEFAULT_SPP,
    pixel_filter = "gaussian", derivatives = "quad", lod_bias = 0.0, lod_formula = "length",
    lod_bias_curve = None, seed = refs::DEFAULT_SEED, out = None
))]
#[allow(clippy::too_many_arguments)]
pub fn compare(
    py: Python<'_>,
    scene: &str,
    filters: Option<Vec<String>>,
    size: Option<(u32, u32)>,
    texture: Option<TextureArg>,
    eye: Option<[f32; 3]>,
    target: Option<[f32; 3]>,
    fov: Option<f32>,
    color: &str,
    spp: u32,
    pixel_filter: &str,
    derivatives: &str,
    lod_bias: f32,
    lod_formula: &str,
    lod_bias_curve: Option<Vec<f32>>,
    seed: u64,
    out: Option<PathBuf>,
) -> PyResult<String> {
    let spec = load_scene(scene, color, texture, size, eye, target, fov)?;
    let mut options = CompareOptions::new(spec.size.0, spec.size.1);
    if let Some(list) = filters {
        options.filters = list
            .iter()
            .map(|f| f.parse::<Filter>())
            .collect::<Result<_, Error>>()
            .map_err(to_py)?;
    }
    options.reference.samples_per_pixel = spp;
    options.reference.pixel_filter = pixel_filter.parse().map_err(to_py)?;
    options.reference.seed = seed;
    options.derivatives = derivatives.parse().map_err(to_py)?;
    options.lod_formula = lod_formula.parse().map_err(to_py)?;
    if !lod_bias.is_finite() {
        return Err(value_error("lod_bias must be finite"));
    }
    options.lod_bias = lod_bias;
    if let Some(curve) = lod_bias_curve {
        options.lod_bias_curve = curve;
    }
    options.validate().map_err(to_py)?;
    if let Some(dir) = &out {
        if dir.exists() && !dir.is_dir() {
            return Err(to_py(Error::file(
                dir,
                "exists and is not a directory (out takes a directory)",
            )));
        }
    }
    py.detach(|| {
        guard_lib(|| {
            let c = report::compare(&spec.scene, &options, &|_, _, _| {})?;
            if let Some(dir) = &out {
                report::write_report(dir, &c)?;
            }
            report::metrics_json(&c)
        })
    })
}

/// The built-in scenes' names.
#[pyfunction]
pub fn scene_names() -> Vec<&'static str> {
    scene::BUILTIN_SCENES.to_vec()
}
