//! `texfilter.Image`: a render (or reference) with its per-pixel statistics, as numpy
//! arrays, a PNG file, or inline in Jupyter.

use std::path::PathBuf;
use std::sync::OnceLock;

use numpy::PyArrayDyn;
use pyo3::prelude::*;
use texfilter::color::ColorSpace;
use texfilter::framebuffer::RenderedImage;
use texfilter::scene::{RenderOptions, Scene};

use crate::arrays::new_array;
use crate::errors::{guard_lib, to_py, value_error};
use crate::texture::space_name;

/// A rendered image in linear light, with what each pixel cost and covered.
#[pyclass(name = "Image", module = "texfilter", frozen)]
pub struct PyImage {
    pub image: RenderedImage,
    /// How `rgba8` and PNGs encode it (the scene's texture's colour space).
    pub color_space: ColorSpace,
    /// What made it, for `repr`: "grazing-plane trilinear 256x256".
    pub label: String,
    /// The scene and options of a filter's render, for its level of detail per pixel
    /// (computed on first use: a second, one-lookup-per-pixel render).
    pub lod_source: Option<(Scene, RenderOptions)>,
    pub lod: OnceLock<Vec<f32>>,
}

impl PyImage {
    /// An image with no level of detail to report (a reference, a rasterizer's frame).
    pub fn new(image: RenderedImage, color_space: ColorSpace, label: String) -> Self {
        PyImage {
            image,
            color_space,
            label,
            lod_source: None,
            lod: OnceLock::new(),
        }
    }

    fn shape(&self, channels: Option<usize>) -> Vec<usize> {
        let mut s = vec![self.image.height as usize, self.image.width as usize];
        s.extend(channels);
        s
    }

    /// The image as 8-bit RGBA in `space` (the PNG's pixels).
    pub fn rgba8_image(&self, space: ColorSpace) -> image::RgbaImage {
        self.image.to_rgba8(space)
    }
}

#[pymethods]
impl PyImage {
    #[getter]
    fn width(&self) -> u32 {
        self.image.width
    }
    #[getter]
    fn height(&self) -> u32 {
        self.image.height
    }
    /// (H, W, 4) float32 linear RGBA, row 0 at the top.
    #[getter]
    fn color<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<f32>>> {
        let v: Vec<f32> = self
            .image
            .pixels
            .iter()
            .flat_map(|p| p.to_array())
            .collect();
        new_array(py, v, &self.shape(Some(4)))
    }
    /// (H, W, 4) uint8 RGBA encoded in `color_space` (default: the image's own, sRGB for
    /// the built-in scenes): exactly the pixels of the PNG `texfilter render` writes.
    #[pyo3(signature = (color_space = None))]
    fn rgba8<'py>(
        &self,
        py: Python<'py>,
        color_space: Option<&str>,
    ) -> PyResult<Bound<'py, PyArrayDyn<u8>>> {
        let space = match color_space {
            Some(s) => s.parse().map_err(to_py)?,
            None => self.color_space,
        };
        let img = self.rgba8_image(space);
        new_array(py, img.into_raw(), &self.shape(Some(4)))
    }
    /// (H, W) uint32: texels fetched per pixel (the cost view).
    #[getter]
    fn texels<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<u32>>> {
        new_array(py, self.image.texels.clone(), &self.shape(None))
    }
    /// (H, W) uint32: samples of the pixel that geometry covered.
    #[getter]
    fn coverage<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<u32>>> {
        new_array(py, self.image.coverage.clone(), &self.shape(None))
    }
    /// (H, W) bool: pixels whose whole filter support is on geometry (where the metrics'
    /// `*_covered` values are measured).
    #[getter]
    fn fully_covered<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyArrayDyn<bool>>> {
        new_array(py, self.image.fully_covered(), &self.shape(None))
    }
    /// (H, W) float32: the level of detail of the lookup at each pixel's centre (NaN
    /// where it misses the geometry), the number the mip-level view draws as a colour;
    /// None for images that are not a filter's render of a scene.
    #[getter]
    fn mip_level<'py>(&self, py: Python<'py>) -> PyResult<Option<Bound<'py, PyArrayDyn<f32>>>> {
        let Some((scene, opts)) = &self.lod_source else {
            return Ok(None);
        };
        let lod = match self.lod.get() {
            Some(l) => l.clone(),
            None => {
                let l = py.detach(|| guard_lib(|| scene.level_of_detail(opts)))?;
                self.lod.get_or_init(|| l).clone()
            }
        };
        Ok(Some(new_array(py, lod, &self.shape(None))?))
    }
    /// Mean texels per pixel over the fully covered pixels.
    #[getter]
    fn mean_texels(&self) -> f64 {
        self.image.mean_texels(Some(&self.image.fully_covered()))
    }
    #[getter]
    fn samples_per_pixel(&self) -> u32 {
        self.image.samples_per_pixel
    }
    #[getter]
    fn color_space(&self) -> &'static str {
        space_name(self.color_space)
    }
    /// Writes the PNG `texfilter render` would write.
    fn save_png(&self, py: Python<'_>, path: PathBuf) -> PyResult<()> {
        py.detach(|| guard_lib(|| self.image.save_png(&path, self.color_space)))
    }
    /// The PNG's bytes, for Jupyter.
    fn _repr_png_(&self, py: Python<'_>) -> PyResult<Vec<u8>> {
        py.detach(|| guard_lib(|| png_bytes(&self.rgba8_image(self.color_space))))
    }
    /// `numpy.asarray(image)` is the linear colour.
    #[pyo3(signature = (dtype = None, copy = None))]
    fn __array__<'py>(
        &self,
        py: Python<'py>,
        dtype: Option<Bound<'py, PyAny>>,
        copy: Option<bool>,
    ) -> PyResult<Bound<'py, PyAny>> {
        let _ = copy; // always a new array
        let a = self.color(py)?.into_any();
        match dtype {
            Some(d) => a.call_method1("astype", (d,)),
            None => Ok(a),
        }
    }
    fn __repr__(&self) -> String {
        format!(
            "Image({}, {}x{}, {} spp)",
            self.label, self.image.width, self.image.height, self.image.samples_per_pixel
        )
    }
}

/// An 8-bit RGBA image as PNG bytes.
pub fn png_bytes(img: &image::RgbaImage) -> texfilter::Result<Vec<u8>> {
    let mut out = Vec::new();
    image::DynamicImage::ImageRgba8(img.clone())
        .write_to(&mut std::io::Cursor::new(&mut out), image::ImageFormat::Png)
        .map_err(|e| texfilter::Error::invalid(format!("cannot encode PNG: {e}")))?;
    Ok(out)
}

/// An (H, W, 4) uint8 array, or an `Image` (its 8-bit pixels in `space`), as an image.
pub fn rgba8_from(
    obj: &Bound<'_, PyAny>,
    name: &str,
    space: ColorSpace,
) -> PyResult<image::RgbaImage> {
    if let Ok(img) = obj.cast::<PyImage>() {
        return Ok(img.get().rgba8_image(space));
    }
    let a = obj.cast::<PyArrayDyn<u8>>().map_err(|_| {
        value_error(format!(
            "{name} must be an Image or an (H, W, 4) uint8 array (as Image.rgba8() gives)"
        ))
    })?;
    use numpy::{PyArrayMethods, PyUntypedArrayMethods};
    let shape = a.shape().to_vec();
    let (h, w) = match *shape.as_slice() {
        [h, w, 4] if h > 0 && w > 0 => (h as u32, w as u32),
        _ => {
            return Err(value_error(format!(
                "{name} must have shape (H, W, 4), got {}",
                crate::arrays::shape_text(&shape)
            )))
        }
    };
    let v: Vec<u8> = a.readonly().as_array().iter().copied().collect();
    image::RgbaImage::from_raw(w, h, v).ok_or_else(|| value_error(format!("{name}: bad size")))
}
