//! `texfilter.Texture`: an image with its mip pyramid, from a file, a numpy array or the
//! built-in checker; its levels as numpy arrays; the batched lookups ([`crate::lookup`]).

use std::path::PathBuf;
use std::sync::Arc;

use glam::Vec4;
use numpy::{PyArrayDyn, PyArrayMethods, PyUntypedArrayMethods};
use pyo3::prelude::*;
use texfilter::color::{srgb_to_linear, ColorSpace};
use texfilter::texture::{
    DownsampleFilter, Level, TexelFormat, Texture, TextureLimits, DEFAULT_MAX_TEXTURE_SIDE,
};

use crate::arrays::{new_array, shape_text};
use crate::errors::{guard_lib, to_py, value_error};
use crate::image::png_bytes;
use crate::lookup;
use crate::sampler::PySampler;

/// A texture and its mip pyramid (level 0 is the image itself).
#[pyclass(name = "Texture", module = "texfilter", frozen, from_py_object)]
#[derive(Clone)]
pub struct PyTexture {
    pub texture: Arc<Texture>,
}

#[pymethods]
impl PyTexture {
    /// Reads an image file (PNG, JPEG, ...) as `texfilter render --texture` does.
    #[staticmethod]
    #[pyo3(signature = (path, color_space = "srgb", mip_filter = "box", max_size = DEFAULT_MAX_TEXTURE_SIDE))]
    fn from_file(
        py: Python<'_>,
        path: PathBuf,
        color_space: &str,
        mip_filter: &str,
        max_size: u32,
    ) -> PyResult<Self> {
        let space: ColorSpace = color_space.parse().map_err(to_py)?;
        let kernel: DownsampleFilter = mip_filter.parse().map_err(to_py)?;
        let limits = TextureLimits { max_side: max_size };
        let texture = py.detach(|| guard_lib(|| Texture::load(&path, space, kernel, limits)))?;
        Ok(PyTexture {
            texture: Arc::new(texture),
        })
    }

    /// A texture from an HxW, HxWx1, HxWx3 or HxWx4 array. uint8 keeps 8 bits per channel
    /// (decoded as `color_space`, sRGB unless told); uint16 and float32 are stored as
    /// float: uint16 divided by 65535 and decoded as `color_space` (sRGB unless told),
    /// float32 taken as linear unless `color_space="srgb"`. Alpha is always linear; a
    /// missing alpha is 1.
    #[staticmethod]
    #[pyo3(signature = (array, color_space = None, mip_filter = "box"))]
    fn from_numpy(
        array: &Bound<'_, PyAny>,
        color_space: Option<&str>,
        mip_filter: &str,
    ) -> PyResult<Self> {
        let kernel: DownsampleFilter = mip_filter.parse().map_err(to_py)?;
        let space = |default: ColorSpace| -> PyResult<ColorSpace> {
            color_space.map_or(Ok(default), |s| s.parse().map_err(to_py))
        };
        let texture = if let Ok(a) = array.cast::<PyArrayDyn<u8>>() {
            let (w, h, c, v) = channels(a)?;
            let space = space(ColorSpace::Srgb)?;
            let texels = (0..v.len() / c)
                .map(|i| rgba8(&v[i * c..i * c + c]))
                .collect();
            let base = Level::from_rgba8(w, h, texels, space).map_err(to_py)?;
            Texture::from_level(base, space, kernel)
        } else if let Ok(a) = array.cast::<PyArrayDyn<u16>>() {
            let (w, h, c, v) = channels(a)?;
            let v: Vec<f32> = v.iter().map(|&x| x as f32 / 65535.0).collect();
            float_texture(w, h, c, &v, space(ColorSpace::Srgb)?, kernel)?
        } else if let Ok(a) = array.cast::<PyArrayDyn<f32>>() {
            let (w, h, c, v) = channels(a)?;
            if let Some(i) = v.iter().position(|x| !x.is_finite()) {
                return Err(value_error(format!(
                    "array: texel {} holds {} (every value must be finite)",
                    i / c,
                    v[i]
                )));
            }
            float_texture(w, h, c, &v, space(ColorSpace::Linear)?, kernel)?
        } else {
            let dtype = array
                .getattr("dtype")
                .map(|d| d.to_string())
                .unwrap_or_else(|_| array.get_type().to_string());
            return Err(value_error(format!(
                "array: dtype {dtype} is not supported (expected uint8, uint16 or float32; \
                 convert with .astype(numpy.float32))"
            )));
        };
        Ok(PyTexture {
            texture: Arc::new(texture),
        })
    }

    /// The checker of docs/design.md: 512x512 texels, 8x8-texel black and white squares,
    /// or another size and square.
    #[staticmethod]
    #[pyo3(signature = (size = 512, square = 8, color_space = "srgb"))]
    fn checker(size: u32, square: u32, color_space: &str) -> PyResult<Self> {
        let space: ColorSpace = color_space.parse().map_err(to_py)?;
        if size > DEFAULT_MAX_TEXTURE_SIDE {
            return Err(value_error(format!(
                "checker size {size} above the largest texture side {DEFAULT_MAX_TEXTURE_SIDE}"
            )));
        }
        let t = Texture::checker(size, square, [255; 4], [0, 0, 0, 255], space).map_err(to_py)?;
        Ok(PyTexture {
            texture: Arc::new(t),
        })
    }

    #[getter]
    fn width(&self) -> u32 {
        self.texture.width()
    }
    #[getter]
    fn height(&self) -> u32 {
        self.texture.height()
    }
    /// Levels in the pyramid (down to 1x1).
    #[getter]
    fn level_count(&self) -> usize {
        self.texture.level_count()
    }
    /// "srgb" or "linear": how 8-bit texels decode, and how renders encode.
    #[getter]
    fn color_space(&self) -> &'static str {
        space_name(self.texture.color_space())
    }
    /// Storage: "rgba8unorm-srgb", "rgba8unorm" or "rgba32float".
    #[getter]
    fn format(&self) -> &'static str {
        match self.texture.format() {
            TexelFormat::Rgba8UnormSrgb => "rgba8unorm-srgb",
            TexelFormat::Rgba8Unorm => "rgba8unorm",
            TexelFormat::Rgba32Float => "rgba32float",
        }
    }
    /// The pyramid: one (h, w, 4) float32 array of linear RGBA per level.
    #[getter]
    fn levels<'py>(&self, py: Python<'py>) -> PyResult<Vec<Bound<'py, PyArrayDyn<f32>>>> {
        (0..self.texture.level_count())
            .map(|i| self.level(py, i as i64))
            .collect()
    }
    /// Level `i` as an (h, w, 4) float32 array of linear RGBA.
    fn level<'py>(&self, py: Python<'py>, i: i64) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
        let n = self.texture.level_count();
        let i = usize::try_from(i)
            .ok()
            .filter(|&i| i < n)
            .ok_or_else(|| value_error(format!("level {i} out of range (0 to {})", n - 1)))?;
        let level = self.texture.level(i);
        let texels: Vec<f32> = level.texels().iter().flat_map(|t| t.to_array()).collect();
        let shape = [level.height() as usize, level.width() as usize, 4];
        new_array(py, texels, &shape)
    }

    /// Filters the texture over N footprints (GLSL `textureGrad` per point): `uv`,
    /// `duv_dx`, `duv_dy` are (N, 2) arrays in normalized texture coordinates. Returns the
    /// (N, 4) float32 linear colours; with `texels=True` and/or `lod=True` a tuple that adds
    /// the texels fetched (N,) uint32 and the level of detail used (N,) float32. Runs on
    /// all cores with the GIL released; bit for bit what the Rust sampler gives.
    #[pyo3(signature = (sampler, uv, duv_dx, duv_dy, *, texels = false, lod = false))]
    #[allow(clippy::too_many_arguments)]
    fn sample<'py>(
        &self,
        py: Python<'py>,
        sampler: &PySampler,
        uv: &Bound<'py, PyAny>,
        duv_dx: &Bound<'py, PyAny>,
        duv_dy: &Bound<'py, PyAny>,
        texels: bool,
        lod: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let extras = lookup::Extras { texels, lod };
        lookup::sample(py, self, sampler, uv, duv_dx, duv_dy, extras)
    }

    /// Filters at explicit levels of detail (GLSL `textureLod`): `uv` (N, 2), `lod` a
    /// number or an (N,) array (before the sampler's bias and clamps). Returns like
    /// `sample`.
    #[pyo3(signature = (sampler, uv, lod, *, texels = false, return_lod = false))]
    fn sample_level<'py>(
        &self,
        py: Python<'py>,
        sampler: &PySampler,
        uv: &Bound<'py, PyAny>,
        lod: &Bound<'py, PyAny>,
        texels: bool,
        return_lod: bool,
    ) -> PyResult<Bound<'py, PyAny>> {
        let extras = lookup::Extras {
            texels,
            lod: return_lod,
        };
        lookup::sample_level(py, self, sampler, uv, lod, extras)
    }

    fn __repr__(&self) -> String {
        format!(
            "Texture({}x{}, {} levels, {})",
            self.width(),
            self.height(),
            self.level_count(),
            self.format()
        )
    }

    /// Level 0 as a PNG, for Jupyter.
    fn _repr_png_(&self, py: Python<'_>) -> PyResult<Vec<u8>> {
        let level = self.texture.level(0);
        let space = self.texture.color_space();
        py.detach(|| {
            guard_lib(|| {
                let texels = level.texels();
                let img = image::RgbaImage::from_fn(level.width(), level.height(), |x, y| {
                    let t = texels[(y * level.width() + x) as usize];
                    image::Rgba(texfilter::color::linear_to_rgba8(t, space))
                });
                png_bytes(&img)
            })
        })
    }
}

/// The name Python uses for a colour space.
pub fn space_name(s: ColorSpace) -> &'static str {
    match s {
        ColorSpace::Srgb => "srgb",
        ColorSpace::Linear => "linear",
    }
}

/// Width, height, channels and the values of an image array (HxW or HxWxC, C in 1, 3, 4).
fn channels<T: numpy::Element + Copy>(
    a: &Bound<'_, PyArrayDyn<T>>,
) -> PyResult<(u32, u32, usize, Vec<T>)> {
    let shape = a.shape().to_vec();
    let (h, w, c) = match *shape.as_slice() {
        [h, w] => (h, w, 1),
        [h, w, c @ (1 | 3 | 4)] => (h, w, c),
        _ => {
            return Err(value_error(format!(
                "array must have shape (H, W), (H, W, 1), (H, W, 3) or (H, W, 4), got {}",
                shape_text(&shape)
            )))
        }
    };
    let side = |n: usize| {
        u32::try_from(n)
            .ok()
            .filter(|&n| (1..=DEFAULT_MAX_TEXTURE_SIDE).contains(&n))
    };
    let (Some(w), Some(h)) = (side(w), side(h)) else {
        return Err(value_error(format!(
            "array of shape {}: each side must be 1 to {DEFAULT_MAX_TEXTURE_SIDE} texels",
            shape_text(&shape)
        )));
    };
    // `to_vec` copies any layout (strided views included) in logical order.
    let v = a.readonly().as_array().iter().copied().collect::<Vec<T>>();
    Ok((w, h, c, v))
}

/// One texel of 1 (grey), 3 (RGB) or 4 (RGBA) bytes as RGBA8.
fn rgba8(t: &[u8]) -> [u8; 4] {
    match *t {
        [g] => [g, g, g, 255],
        [r, g, b] => [r, g, b, 255],
        [r, g, b, a] => [r, g, b, a],
        _ => unreachable!("1, 3 or 4 channels by `channels`"),
    }
}

/// A float texture from values in [0, 1] (or any finite range for linear data), colour
/// channels decoded from `space`.
fn float_texture(
    w: u32,
    h: u32,
    c: usize,
    v: &[f32],
    space: ColorSpace,
    kernel: DownsampleFilter,
) -> PyResult<Texture> {
    let decode = |x: f32| match space {
        ColorSpace::Srgb => srgb_to_linear(x),
        ColorSpace::Linear => x,
    };
    let texels = v
        .chunks_exact(c)
        .map(|t| match *t {
            [g] => Vec4::new(decode(g), decode(g), decode(g), 1.0),
            [r, g, b] => Vec4::new(decode(r), decode(g), decode(b), 1.0),
            [r, g, b, a] => Vec4::new(decode(r), decode(g), decode(b), a),
            _ => unreachable!("1, 3 or 4 channels by `channels`"),
        })
        .collect();
    let base = Level::new(w, h, texels).map_err(to_py)?;
    Ok(Texture::from_level(base, space, kernel))
}
