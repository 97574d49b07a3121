//! Camera paths and shimmer for Python: the cameras of `texfilter compare --camera-path`
//! and its temporal error, so that a sweep along a path measures exactly what `compare`
//! measures (the same cameras, frame for frame, and the same arithmetic).

use pyo3::prelude::*;
use texfilter::color::ColorSpace;
use texfilter::report::{self, CameraPath};

use crate::errors::{guard_lib, to_py, value_error};
use crate::image::{rgba8_from, PyImage};
use crate::render::load_scene;

/// The most frames a path may have (as `compare --frames`).
const MAX_FRAMES: u32 = 1024;

/// A camera as (eye, target), the two things a path moves (the up vector and the field
/// of view stay the scene's).
type EyeTarget = ([f32; 3], [f32; 3]);

/// The `frames` cameras of `path` (dolly, strafe or orbit) from the scene's own camera,
/// as (eye, target) pairs that `render(..., eye=, target=)` takes: frame 0 is the
/// scene's camera.
#[pyfunction]
#[pyo3(signature = (scene = "grazing-plane", path = "dolly", frames = 8))]
pub fn camera_path(scene: &str, path: &str, frames: u32) -> PyResult<Vec<EyeTarget>> {
    let path: CameraPath = path.parse().map_err(to_py)?;
    if !(2..=MAX_FRAMES).contains(&frames) {
        return Err(value_error(format!(
            "{frames} frames: a camera path needs 2 to {MAX_FRAMES}"
        )));
    }
    let spec = load_scene(scene, "srgb", None, None, None, None, None)?;
    let start = spec.scene.camera().ok_or_else(|| {
        value_error(format!(
            "scene '{scene}' has no perspective camera: camera paths move a camera"
        ))
    })?;
    Ok(path
        .cameras(start, frames)
        .into_iter()
        .map(|c| (c.eye.to_array(), c.target.to_array()))
        .collect())
}

/// The temporal error of `frames` against `reference` (lists of Images or (H, W, 4) uint8
/// arrays) over `masks` ((H, W) bool arrays, one per reference frame): the mean over frame
/// pairs of the RMS of the frame-to-frame change's difference, in 8-bit levels over RGB,
/// as `texfilter compare --camera-path` reports it.
#[pyfunction]
pub fn temporal_error(
    py: Python<'_>,
    frames: Vec<Bound<'_, PyAny>>,
    reference: Vec<Bound<'_, PyAny>>,
    masks: Vec<Bound<'_, PyAny>>,
) -> PyResult<f64> {
    let eight = |list: &[Bound<'_, PyAny>], name: &str| -> PyResult<Vec<image::RgbaImage>> {
        list.iter()
            .enumerate()
            .map(|(i, f)| {
                // An Image is encoded in its own colour space, as `score` encodes it.
                let space = f
                    .cast::<PyImage>()
                    .map(|img| img.get().color_space)
                    .unwrap_or(ColorSpace::Srgb);
                rgba8_from(f, &format!("{name}[{i}]"), space)
            })
            .collect()
    };
    if masks.len() != reference.len() {
        return Err(value_error(format!(
            "{} masks for {} reference frames: one mask per frame",
            masks.len(),
            reference.len()
        )));
    }
    let frames = eight(&frames, "frames")?;
    let reference = eight(&reference, "reference")?;
    let masks: Vec<Vec<bool>> = masks
        .iter()
        .zip(&reference)
        .map(|(m, r)| crate::render::bool_mask(m, r.width(), r.height()))
        .collect::<PyResult<_>>()?;
    py.detach(|| guard_lib(|| report::temporal_error(&frames, &reference, &masks)))
}
