//! The native half of the `texfilter` Python package (`texfilter._native`): textures and
//! samplers as Python classes, the batched lookup, renders, references, metrics and the
//! starter-style rasterizer. The Python half (`python/texfilter/`) adds what is easier in
//! Python: dicts and DataFrames, sweeps over Ray, the command line.
//!
//! Two rules hold for every function here:
//! - Errors are Python exceptions with the library's message (the CLI's): bad input is a
//!   `ValueError`, a missing file a `FileNotFoundError` (module `errors`).
//! - No panic crosses into Python: every call into the library runs under
//!   `errors::guard`, which turns a panic into a `RuntimeError`.
//!
//! Long work (lookups, renders, metrics) releases the GIL and runs on rayon's pool.

mod arrays;
mod errors;
mod image;
mod lookup;
mod motion;
mod raster;
mod render;
mod sampler;
mod texture;

use pyo3::prelude::*;

/// The extension module.
/// Whether this CPU runs this build (1) or lacks instructions it was compiled for (0):
/// `texfilter/__init__.py` calls it through ctypes before importing the module, since the
/// module's initialization itself may use those instructions. Scalar code only
/// (`texfilter::cpu::runs_this_build`).
#[no_mangle]
pub extern "C" fn texfilter_runs_this_build() -> i32 {
    texfilter::cpu::runs_this_build() as i32
}

/// What `texfilter/__init__.py` raises when [`texfilter_runs_this_build`] says 0: a static,
/// NUL-terminated string (`texfilter::cpu::UNSUPPORTED_CPU`).
#[no_mangle]
pub extern "C" fn texfilter_unsupported_cpu_message() -> *const std::ffi::c_char {
    texfilter::cpu::UNSUPPORTED_CPU_NUL.as_ptr().cast()
}

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<texture::PyTexture>()?;
    m.add_class::<sampler::PySampler>()?;
    m.add_class::<image::PyImage>()?;
    m.add_class::<raster::PyRasterizer>()?;
    m.add_function(wrap_pyfunction!(render::render, m)?)?;
    m.add_function(wrap_pyfunction!(render::reference, m)?)?;
    m.add_function(wrap_pyfunction!(render::score, m)?)?;
    m.add_function(wrap_pyfunction!(render::compare, m)?)?;
    m.add_function(wrap_pyfunction!(motion::camera_path, m)?)?;
    m.add_function(wrap_pyfunction!(motion::temporal_error, m)?)?;
    m.add_function(wrap_pyfunction!(lookup::sample_pointwise, m)?)?;
    m.add_function(wrap_pyfunction!(sampler::filter_names, m)?)?;
    m.add_function(wrap_pyfunction!(render::scene_names, m)?)?;
    m.add_function(wrap_pyfunction!(threads, m)?)?;
    m.add("DEFAULT_SPP", texfilter::reference::DEFAULT_SPP)?;
    m.add("DEFAULT_SEED", texfilter::reference::DEFAULT_SEED)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    Ok(())
}

/// Worker threads the batched calls use (rayon's pool: all cores unless
/// `RAYON_NUM_THREADS` says otherwise).
#[pyfunction]
fn threads() -> usize {
    rayon::current_num_threads()
}
