//! The batched lookups behind `Texture.sample` and `Texture.sample_level`: numpy arrays
//! in, [`texfilter::batch`] on all cores with the GIL released, numpy arrays out.

use glam::Vec4;
use numpy::{PyArray1, PyArrayDyn, PyArrayMethods};
use pyo3::prelude::*;
use pyo3::types::PyTuple;
use texfilter::batch::{sample_footprints_into, sample_levels, BatchOut};
use texfilter::sampler::{self, Footprint, Sample};

use crate::arrays::{new_array, points, scalars};
use crate::errors::{guard, guard_lib, value_error};
use crate::sampler::PySampler;
use crate::texture::PyTexture;

const NO_SAMPLE: Sample = Sample {
    color: Vec4::ZERO,
    texels: 0,
    lod: 0.0,
};

/// What the caller asked to get back besides the colours.
#[derive(Clone, Copy)]
pub struct Extras {
    pub texels: bool,
    pub lod: bool,
}

/// `texture.sample(sampler, uv, duv_dx, duv_dy)`: the footprints' lookups.
pub fn sample<'py>(
    py: Python<'py>,
    texture: &PyTexture,
    sampler: &PySampler,
    uv: &Bound<'py, PyAny>,
    duv_dx: &Bound<'py, PyAny>,
    duv_dy: &Bound<'py, PyAny>,
    extras: Extras,
) -> PyResult<Bound<'py, PyAny>> {
    let footprints = footprints(py, uv, duv_dx, duv_dy)?;
    let n = footprints.len();
    // The result arrays first, then the lookups write into them in parallel with the GIL
    // released: no list of samples between, nothing copied after (numpy's zeroed pages are
    // touched first by the workers that fill them).
    let colors = PyArray1::<f32>::zeros(py, 4 * n, false);
    let texels = extras.texels.then(|| PyArray1::<u32>::zeros(py, n, false));
    let lod = extras.lod.then(|| PyArray1::<f32>::zeros(py, n, false));
    // SAFETY: the arrays were created just above, are contiguous, and no other reference
    // to them exists until this function returns them; the slices do not outlive it.
    let out = unsafe {
        BatchOut {
            colors: colors
                .as_slice_mut()
                .map_err(|e| value_error(e.to_string()))?,
            texels: texels
                .as_ref()
                .map(|t| t.as_slice_mut())
                .transpose()
                .map_err(|e| value_error(e.to_string()))?,
            lod: lod
                .as_ref()
                .map(|l| l.as_slice_mut())
                .transpose()
                .map_err(|e| value_error(e.to_string()))?,
        }
    };
    let tex = &texture.texture;
    let desc = sampler.descriptor;
    py.detach(|| guard_lib(|| sample_footprints_into(tex, &desc, &footprints, out)))?;
    let colors = colors.reshape(vec![n, 4])?.into_any();
    if texels.is_none() && lod.is_none() {
        return Ok(colors);
    }
    let mut items = vec![colors];
    items.extend(texels.map(Bound::into_any));
    items.extend(lod.map(Bound::into_any));
    Ok(PyTuple::new(py, items)?.into_any())
}

/// `texture.sample_level(sampler, uv, lod)`: lookups at explicit levels of detail.
pub fn sample_level<'py>(
    py: Python<'py>,
    texture: &PyTexture,
    sampler: &PySampler,
    uv: &Bound<'py, PyAny>,
    lod: &Bound<'py, PyAny>,
    extras: Extras,
) -> PyResult<Bound<'py, PyAny>> {
    let uv = points(py, uv, "uv")?;
    let lod = lod_values(py, lod, uv.len())?;
    let tex = texture.texture.clone();
    let desc = sampler.descriptor;
    let out = py.detach(|| {
        guard_lib(|| {
            let mut out = vec![NO_SAMPLE; uv.len()];
            sample_levels(&tex, &desc, &uv, &lod, &mut out)?;
            Ok(out)
        })
    })?;
    results(py, out, extras)
}

/// The footprints' lookups one by one through `texfilter::sampler::sample`, on this
/// thread, with no batching: the independent path the tests hold the batch against.
/// Returns (colours, texels, lod) like `sample(..., texels=True, lod=True)`.
#[pyfunction]
pub fn sample_pointwise<'py>(
    py: Python<'py>,
    texture: &PyTexture,
    sampler: &PySampler,
    uv: &Bound<'py, PyAny>,
    duv_dx: &Bound<'py, PyAny>,
    duv_dy: &Bound<'py, PyAny>,
) -> PyResult<Bound<'py, PyAny>> {
    let footprints = footprints(py, uv, duv_dx, duv_dy)?;
    let out = guard(|| {
        Ok(footprints
            .iter()
            .map(|fp| sampler::sample(&texture.texture, &sampler.descriptor, fp))
            .collect::<Vec<_>>())
    })?;
    let extras = Extras {
        texels: true,
        lod: true,
    };
    results(py, out, extras)
}

/// Three (N, 2) arrays as N footprints.
fn footprints(
    py: Python<'_>,
    uv: &Bound<'_, PyAny>,
    duv_dx: &Bound<'_, PyAny>,
    duv_dy: &Bound<'_, PyAny>,
) -> PyResult<Vec<Footprint>> {
    let uv = points(py, uv, "uv")?;
    let dx = points(py, duv_dx, "duv_dx")?;
    let dy = points(py, duv_dy, "duv_dy")?;
    if dx.len() != uv.len() || dy.len() != uv.len() {
        return Err(value_error(format!(
            "uv, duv_dx and duv_dy must have the same number of rows, got {}, {} and {}",
            uv.len(),
            dx.len(),
            dy.len()
        )));
    }
    Ok(uv
        .iter()
        .zip(dx.iter().zip(&dy))
        .map(|(&uv, (&duv_dx, &duv_dy))| Footprint { uv, duv_dx, duv_dy })
        .collect())
}

/// `lod` as one value per lookup: a number for all, or an (N,) array.
fn lod_values(py: Python<'_>, lod: &Bound<'_, PyAny>, n: usize) -> PyResult<Vec<f32>> {
    if let Ok(v) = lod.extract::<f64>() {
        if !v.is_finite() {
            return Err(value_error(format!("lod {v} is not finite")));
        }
        return Ok(vec![v as f32; n]);
    }
    let v = scalars(py, lod, "lod")?;
    if v.len() != n {
        return Err(value_error(format!(
            "uv has {n} rows but lod {} values",
            v.len()
        )));
    }
    Ok(v)
}

/// The (N, 4) colours, and the (N,) texel counts and levels of detail when asked: one
/// array, or a tuple in that order.
fn results<'py>(py: Python<'py>, out: Vec<Sample>, extras: Extras) -> PyResult<Bound<'py, PyAny>> {
    let n = out.len();
    let colors: Vec<f32> = out.iter().flat_map(|s| s.color.to_array()).collect();
    let colors: Bound<'py, PyArrayDyn<f32>> = new_array(py, colors, &[n, 4])?;
    if !extras.texels && !extras.lod {
        return Ok(colors.into_any());
    }
    let mut items = vec![colors.into_any()];
    if extras.texels {
        let t: Vec<u32> = out.iter().map(|s| s.texels).collect();
        items.push(new_array(py, t, &[n])?.into_any());
    }
    if extras.lod {
        let l: Vec<f32> = out.iter().map(|s| s.lod).collect();
        items.push(new_array(py, l, &[n])?.into_any());
    }
    Ok(PyTuple::new(py, items)?.into_any())
}
