//! `texfilter.Rasterizer`: the course starter code's API (`texfilter::api::Rasterizer`)
//! with the built-in shaders by name, so the lecture's homework runs in a notebook.
//! Objects and programs are plain ints on the Python side.

use glam::{Mat4, Vec2, Vec3, Vec4};
use pyo3::prelude::*;
use texfilter::api::{self, FragmentShader, Object, ProgramId, Rasterizer, Uniform, VertexShader};
use texfilter::color::ColorSpace;
use texfilter::pipeline::RenderSettings;

use crate::arrays::{f32_array, shape_text, values};
use crate::errors::{guard_lib, to_py, value_error};
use crate::image::PyImage;
use crate::sampler::PySampler;
use crate::texture::PyTexture;
use numpy::PyUntypedArrayMethods;

/// The built-in vertex shaders.
pub const VERTEX_SHADERS: [&str; 6] = [
    "vs_identity",
    "vs_transform",
    "vs_color",
    "vs_color_transform",
    "vs_texture",
    "vs_texture_transform",
];

/// The built-in fragment shaders.
pub const FRAGMENT_SHADERS: [&str; 5] = [
    "fs_constant",
    "fs_identity",
    "fs_texture",
    "fs_texture_mip_level",
    "fs_texture_mip_level_continuous",
];

/// A framebuffer with objects, shader programs and draw state (OpenGL-like).
#[pyclass(name = "Rasterizer", module = "texfilter", unsendable)]
pub struct PyRasterizer {
    inner: Rasterizer,
    objects: Vec<Object>,
    programs: Vec<ProgramId>,
    output: ColorSpace,
}

#[pymethods]
impl PyRasterizer {
    /// `Rasterizer(width, height, spp=1, pixel_filter="box", derivatives="quad", seed=0)`.
    #[new]
    #[pyo3(signature = (width, height, spp = 1, *, pixel_filter = "box", derivatives = "quad", seed = 0))]
    fn new(
        width: u32,
        height: u32,
        spp: u32,
        pixel_filter: &str,
        derivatives: &str,
        seed: u64,
    ) -> PyResult<Self> {
        let mut settings = RenderSettings::new(width, height);
        settings.samples_per_pixel = spp;
        settings.pixel_filter = pixel_filter.parse().map_err(to_py)?;
        settings.derivatives = derivatives.parse().map_err(to_py)?;
        settings.seed = seed;
        Ok(PyRasterizer {
            inner: guard_lib(|| Rasterizer::with_settings(settings))?,
            objects: Vec::new(),
            programs: Vec::new(),
            output: ColorSpace::Srgb,
        })
    }

    /// A new, empty object; returns its id.
    fn create_object(&mut self) -> usize {
        self.objects.push(self.inner.create_object());
        self.objects.len() - 1
    }

    /// Sets vertex attribute `index` of `object`: an (N, k) array, k = 1 to 4 floats per
    /// vertex (attribute 0 is the position, as vec4 clip coordinates or vec3).
    fn set_vertex_attribs(
        &mut self,
        py: Python<'_>,
        object: usize,
        index: usize,
        data: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let o = self.object(object)?;
        let a = f32_array(py, data, "data")?;
        let shape = a.shape().to_vec();
        let v = values(&a)?;
        if v.iter().any(|x| !x.is_finite()) {
            return Err(value_error("data: every value must be finite"));
        }
        let r = match shape.as_slice() {
            [_] => self.inner.set_vertex_attribs(o, index, &v),
            [_, 1] => self.inner.set_vertex_attribs(o, index, &v),
            [_, 2] => self.inner.set_vertex_attribs(o, index, &rows::<2>(&v)),
            [_, 3] => self.inner.set_vertex_attribs(o, index, &rows::<3>(&v)),
            [_, 4] => self.inner.set_vertex_attribs(o, index, &rows::<4>(&v)),
            _ => {
                return Err(value_error(format!(
                    "data must have shape (N,) or (N, k) with k = 1 to 4, got {}",
                    shape_text(&shape)
                )))
            }
        };
        r.map_err(to_py)
    }

    /// Sets the triangles of `object`: an (M, 3) array of vertex indices.
    fn set_triangle_indices(&mut self, object: usize, indices: Vec<[i64; 3]>) -> PyResult<()> {
        let o = self.object(object)?;
        let tris = indices
            .iter()
            .map(|t| {
                let i = |v: i64| {
                    u32::try_from(v)
                        .map_err(|_| value_error(format!("vertex index {v} is out of range")))
                };
                Ok([i(t[0])?, i(t[1])?, i(t[2])?])
            })
            .collect::<PyResult<Vec<_>>>()?;
        self.inner.set_triangle_indices(o, &tris).map_err(to_py)
    }

    /// A program of two built-in shaders by name (`vs_identity`, `fs_constant`, ...);
    /// returns its id.
    fn create_shader_program(&mut self, vertex: &str, fragment: &str) -> PyResult<usize> {
        let (v, f) = (vertex_shader(vertex)?, fragment_shader(fragment)?);
        self.programs.push(self.inner.create_shader_program(v, f));
        Ok(self.programs.len() - 1)
    }

    /// Makes `program` the one `draw_object` uses.
    fn use_shader_program(&mut self, program: usize) -> PyResult<()> {
        let p = self.program(program)?;
        self.inner.use_shader_program(p).map_err(to_py)
    }

    /// Sets uniform `name` of `program`: a number (float), 2 to 4 numbers (vec2-vec4), a
    /// 4x4 matrix (row-major, as numpy prints it), or a `(Texture, Sampler)` pair.
    fn set_uniform(
        &mut self,
        program: usize,
        name: &str,
        value: &Bound<'_, PyAny>,
    ) -> PyResult<()> {
        let p = self.program(program)?;
        let u = uniform(value)?;
        self.inner.set_uniform(p, name, u).map_err(to_py)
    }

    fn enable_depth_test(&mut self) {
        self.inner.enable_depth_test();
    }
    fn disable_depth_test(&mut self) {
        self.inner.disable_depth_test();
    }
    /// Sets how `render()` and `save_png` encode 8-bit pixels: "srgb" (default) or "linear".
    fn set_output_color_space(&mut self, space: &str) -> PyResult<()> {
        self.output = space.parse().map_err(to_py)?;
        self.inner.set_output_color_space(self.output);
        Ok(())
    }

    /// Clears colour (linear RGBA, default black) and depth.
    #[pyo3(signature = (color = [0.0, 0.0, 0.0, 1.0]))]
    fn clear(&mut self, color: [f32; 4]) -> PyResult<()> {
        if color.iter().any(|c| !c.is_finite()) {
            return Err(value_error("clear: colour must be four finite numbers"));
        }
        self.inner.clear(Vec4::from_array(color));
        Ok(())
    }

    /// Draws `object` with the current program.
    fn draw_object(&mut self, object: usize) -> PyResult<()> {
        let o = self.object(object)?;
        guard_lib(|| self.inner.draw_object(o))
    }

    /// Renders what was drawn since the last clear.
    fn render(&self, py: Python<'_>) -> PyResult<PyImage> {
        let inner = &self.inner;
        // (The rasterizer is not `Sync`, so the GIL stays held; the render itself runs on
        // rayon's pool.)
        let _ = py;
        let image = crate::errors::guard(|| Ok(inner.render()))?;
        Ok(PyImage::new(image, self.output, "rasterizer".into()))
    }

    /// Renders and writes a PNG.
    fn save_png(&self, path: std::path::PathBuf) -> PyResult<()> {
        guard_lib(|| self.inner.save_png(&path))
    }
}

impl PyRasterizer {
    fn object(&self, id: usize) -> PyResult<Object> {
        self.objects
            .get(id)
            .copied()
            .ok_or_else(|| value_error(format!("no object {id} ({} created)", self.objects.len())))
    }
    fn program(&self, id: usize) -> PyResult<ProgramId> {
        self.programs.get(id).copied().ok_or_else(|| {
            value_error(format!(
                "no shader program {id} ({} created)",
                self.programs.len()
            ))
        })
    }
}

/// Row-major floats as rows of `N`.
fn rows<const N: usize>(v: &[f32]) -> Vec<[f32; N]> {
    v.chunks_exact(N)
        .map(|c| c.try_into().expect("chunks of N"))
        .collect()
}

fn vertex_shader(name: &str) -> PyResult<VertexShader> {
    Ok(match name {
        "vs_identity" => api::vs_identity(),
        "vs_transform" => api::vs_transform(),
        "vs_color" => api::vs_color(),
        "vs_color_transform" => api::vs_color_transform(),
        "vs_texture" => api::vs_texture(),
        "vs_texture_transform" => api::vs_texture_transform(),
        _ => {
            return Err(value_error(format!(
                "unknown vertex shader '{name}' (expected one of: {})",
                VERTEX_SHADERS.join(", ")
            )))
        }
    })
}

fn fragment_shader(name: &str) -> PyResult<FragmentShader> {
    Ok(match name {
        "fs_constant" => api::fs_constant(),
        "fs_identity" => api::fs_identity(),
        "fs_texture" => api::fs_texture(),
        "fs_texture_mip_level" => api::fs_texture_mip_level(false),
        "fs_texture_mip_level_continuous" => api::fs_texture_mip_level(true),
        _ => {
            return Err(value_error(format!(
                "unknown fragment shader '{name}' (expected one of: {})",
                FRAGMENT_SHADERS.join(", ")
            )))
        }
    })
}

/// A Python value as a uniform.
fn uniform(value: &Bound<'_, PyAny>) -> PyResult<Uniform> {
    if let Ok((t, s)) = value.extract::<(PyTexture, PySampler)>() {
        return Ok(Uniform::Texture(t.texture.clone(), s.descriptor));
    }
    if let Ok(x) = value.extract::<f32>() {
        return finite(&[x]).map(|_| Uniform::Float(x));
    }
    let a = f32_array(value.py(), value, "uniform").map_err(|_| {
        value_error("uniform must be a number, 2 to 4 numbers, a 4x4 matrix or (Texture, Sampler)")
    })?;
    let shape = a.shape().to_vec();
    let v = values(&a)?;
    finite(&v)?;
    Ok(match shape.as_slice() {
        [2] => Uniform::Vec2(Vec2::from_slice(&v)),
        [3] => Uniform::Vec3(Vec3::from_slice(&v)),
        [4] => Uniform::Vec4(Vec4::from_slice(&v)),
        // numpy's rows are the matrix's rows; glam reads columns.
        [4, 4] => Uniform::Mat4(Mat4::from_cols_slice(&v).transpose()),
        _ => {
            return Err(value_error(format!(
                "uniform of shape {} (expected a number, 2 to 4 numbers, or 4x4)",
                shape_text(&shape)
            )))
        }
    })
}

fn finite(v: &[f32]) -> PyResult<()> {
    if v.iter().all(|x| x.is_finite()) {
        Ok(())
    } else {
        Err(value_error("uniform values must be finite"))
    }
}
