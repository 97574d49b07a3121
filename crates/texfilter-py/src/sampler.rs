//! `texfilter.Sampler`: a filter preset by the CLI's name, with any of wgpu's sampler
//! fields overridden by keyword. The names and their parsing are the library's
//! ([`Filter`]'s `FromStr`), so Python accepts exactly what `--filter` accepts.

use pyo3::prelude::*;
use texfilter::sampler::{
    AddressMode, EwaKernel, Filter, FilterMode, LodFormula, MipmapFilter, SamplerDescriptor,
};

use crate::errors::{to_py, value_error};

/// Sampler state: which texels a lookup reads and how it weighs them.
#[pyclass(name = "Sampler", module = "texfilter", frozen, eq, from_py_object)]
#[derive(Clone, PartialEq)]
pub struct PySampler {
    pub descriptor: SamplerDescriptor,
    /// The preset it started from (for `repr` and tables).
    pub filter: Filter,
}

#[pymethods]
impl PySampler {
    /// `Sampler(filter="trilinear", *, address_mode=..., lod_bias=..., max_anisotropy=...)`:
    /// the preset `filter` (any `texfilter render --filter` name), then each field given.
    #[new]
    #[pyo3(signature = (
        filter = "trilinear", *, address_mode = None, address_mode_u = None,
        address_mode_v = None, mag_filter = None, min_filter = None, mipmap_filter = None,
        lod_min_clamp = None, lod_max_clamp = None, lod_bias = None, max_anisotropy = None,
        anisotropy_clamp = None, border_color = None, lod_formula = None
    ))]
    #[allow(clippy::too_many_arguments)]
    fn new(
        filter: &str,
        address_mode: Option<&str>,
        address_mode_u: Option<&str>,
        address_mode_v: Option<&str>,
        mag_filter: Option<&str>,
        min_filter: Option<&str>,
        mipmap_filter: Option<&str>,
        lod_min_clamp: Option<f32>,
        lod_max_clamp: Option<f32>,
        lod_bias: Option<f32>,
        max_anisotropy: Option<i64>,
        anisotropy_clamp: Option<i64>,
        border_color: Option<[f32; 4]>,
        lod_formula: Option<&str>,
    ) -> PyResult<Self> {
        let preset: Filter = filter.parse().map_err(to_py)?;
        let mut d = preset.sampler();
        if let Some(m) = address_mode {
            d.address_mode_u = parse_address_mode(m, "address_mode")?;
            d.address_mode_v = d.address_mode_u;
        }
        if let Some(m) = address_mode_u {
            d.address_mode_u = parse_address_mode(m, "address_mode_u")?;
        }
        if let Some(m) = address_mode_v {
            d.address_mode_v = parse_address_mode(m, "address_mode_v")?;
        }
        if let Some(m) = mag_filter {
            d.mag_filter = parse_filter_mode(m, "mag_filter")?;
        }
        if let Some(m) = min_filter {
            d.min_filter = parse_filter_mode(m, "min_filter")?;
        }
        if let Some(m) = mipmap_filter {
            d.mipmap_filter = parse_mipmap_filter(m)?;
        }
        if let Some(v) = lod_min_clamp {
            d.lod_min_clamp = v;
        }
        if let Some(v) = lod_max_clamp {
            d.lod_max_clamp = v;
        }
        if let Some(v) = lod_bias {
            d.lod_bias = v;
        }
        if max_anisotropy.is_some() && anisotropy_clamp.is_some() {
            return Err(value_error(
                "give max_anisotropy or anisotropy_clamp (the same field), not both",
            ));
        }
        if let Some(v) = max_anisotropy.or(anisotropy_clamp) {
            d.anisotropy_clamp = u16::try_from(v).unwrap_or(0);
            if i64::from(d.anisotropy_clamp) != v {
                return Err(value_error(format!(
                    "anisotropy_clamp {v} out of range 1..=16 (1..={} for EWA)",
                    texfilter::sampler::MAX_EWA_ECCENTRICITY
                )));
            }
        }
        if let Some(c) = border_color {
            if c.iter().any(|v| !v.is_finite()) {
                return Err(value_error("border_color must be four finite numbers"));
            }
            d.border_color = c;
        }
        if let Some(f) = lod_formula {
            d.lod_formula = f.parse::<LodFormula>().map_err(to_py)?;
        }
        d.validate().map_err(to_py)?;
        Ok(PySampler {
            descriptor: d,
            filter: preset,
        })
    }

    /// `Sampler.at_mip_level(k)`: every lookup at mip level `k`, as GLSL's `textureLod`
    /// and `texfilter render --mip-level` (bilinear in the level, a fractional `k` blends two,
    /// 0 is bilinear without mipmaps; past the last level reads the last). NaN, infinite or
    /// negative `k` raises ValueError.
    #[staticmethod]
    fn at_mip_level(k: f32) -> PyResult<Self> {
        Ok(PySampler {
            descriptor: SamplerDescriptor::at_mip_level(k).map_err(to_py)?,
            filter: Filter::Trilinear,
        })
    }

    /// The preset's name (as `--filter` spells it).
    #[getter]
    fn filter(&self) -> String {
        self.filter.to_string()
    }
    #[getter]
    fn address_mode_u(&self) -> &'static str {
        address_mode_name(self.descriptor.address_mode_u)
    }
    #[getter]
    fn address_mode_v(&self) -> &'static str {
        address_mode_name(self.descriptor.address_mode_v)
    }
    #[getter]
    fn mag_filter(&self) -> &'static str {
        filter_mode_name(self.descriptor.mag_filter)
    }
    #[getter]
    fn min_filter(&self) -> &'static str {
        filter_mode_name(self.descriptor.min_filter)
    }
    #[getter]
    fn mipmap_filter(&self) -> &'static str {
        match self.descriptor.mipmap_filter {
            MipmapFilter::None => "none",
            MipmapFilter::Nearest => "nearest",
            MipmapFilter::Linear => "linear",
        }
    }
    #[getter]
    fn lod_min_clamp(&self) -> f32 {
        self.descriptor.lod_min_clamp
    }
    #[getter]
    fn lod_max_clamp(&self) -> f32 {
        self.descriptor.lod_max_clamp
    }
    #[getter]
    fn lod_bias(&self) -> f32 {
        self.descriptor.lod_bias
    }
    #[getter]
    fn anisotropy_clamp(&self) -> u16 {
        self.descriptor.anisotropy_clamp
    }
    /// The same field as `anisotropy_clamp` (the name OpenGL and Vulkan use).
    #[getter]
    fn max_anisotropy(&self) -> u16 {
        self.descriptor.anisotropy_clamp
    }
    #[getter]
    fn border_color(&self) -> [f32; 4] {
        self.descriptor.border_color
    }
    #[getter]
    fn lod_formula(&self) -> &'static str {
        match self.descriptor.lod_formula {
            LodFormula::Length => "length",
            LodFormula::MaxAbs => "max-abs",
            LodFormula::Min => "min",
            LodFormula::Mean => "mean",
        }
    }
    /// The elliptical weighted average (the `ewa` and `ewa-gaussian` presets).
    #[getter]
    fn ewa(&self) -> bool {
        self.descriptor.ewa
    }
    /// EWA's kernel: "pbrt" or "pixel-gaussian".
    #[getter]
    fn ewa_kernel(&self) -> &'static str {
        match self.descriptor.ewa_kernel {
            EwaKernel::Pbrt => "pbrt",
            EwaKernel::PixelGaussian => "pixel-gaussian",
        }
    }
    /// Feline probes (the `feline` presets).
    #[getter]
    fn feline(&self) -> bool {
        self.descriptor.feline
    }

    fn __repr__(&self) -> String {
        let d = &self.descriptor;
        format!(
            "Sampler(filter={:?}, address_mode_u={:?}, address_mode_v={:?}, mag_filter={:?}, \
             min_filter={:?}, mipmap_filter={:?}, lod_min_clamp={}, lod_max_clamp={}, \
             lod_bias={}, anisotropy_clamp={}, lod_formula={:?})",
            self.filter.to_string(),
            self.address_mode_u(),
            self.address_mode_v(),
            self.mag_filter(),
            self.min_filter(),
            self.mipmap_filter(),
            d.lod_min_clamp,
            d.lod_max_clamp,
            d.lod_bias,
            d.anisotropy_clamp,
            self.lod_formula()
        )
    }
}

/// Every preset name, cheapest first (what `--filters` defaults to).
#[pyfunction]
pub fn filter_names() -> Vec<String> {
    Filter::ALL.iter().map(|f| f.to_string()).collect()
}

/// wgpu's spellings with `-` or `_`: repeat, mirror-repeat, clamp-to-edge, clamp-to-border.
fn parse_address_mode(s: &str, field: &str) -> PyResult<AddressMode> {
    Ok(match s.to_ascii_lowercase().replace('_', "-").as_str() {
        "repeat" => AddressMode::Repeat,
        "mirror-repeat" | "mirrored-repeat" => AddressMode::MirrorRepeat,
        "clamp-to-edge" | "clamp" => AddressMode::ClampToEdge,
        "clamp-to-border" | "border" => AddressMode::ClampToBorder,
        _ => {
            return Err(value_error(format!(
                "unknown {field} '{s}' (expected repeat, mirror-repeat, clamp-to-edge or clamp-to-border)"
            )))
        }
    })
}

fn address_mode_name(m: AddressMode) -> &'static str {
    match m {
        AddressMode::Repeat => "repeat",
        AddressMode::MirrorRepeat => "mirror-repeat",
        AddressMode::ClampToEdge => "clamp-to-edge",
        AddressMode::ClampToBorder => "clamp-to-border",
    }
}

fn parse_filter_mode(s: &str, field: &str) -> PyResult<FilterMode> {
    match s.to_ascii_lowercase().as_str() {
        "nearest" => Ok(FilterMode::Nearest),
        "linear" => Ok(FilterMode::Linear),
        _ => Err(value_error(format!(
            "unknown {field} '{s}' (expected nearest or linear)"
        ))),
    }
}

fn filter_mode_name(m: FilterMode) -> &'static str {
    match m {
        FilterMode::Nearest => "nearest",
        FilterMode::Linear => "linear",
    }
}

fn parse_mipmap_filter(s: &str) -> PyResult<MipmapFilter> {
    match s.to_ascii_lowercase().as_str() {
        "none" => Ok(MipmapFilter::None),
        "nearest" => Ok(MipmapFilter::Nearest),
        "linear" => Ok(MipmapFilter::Linear),
        _ => Err(value_error(format!(
            "unknown mipmap_filter '{s}' (expected none, nearest or linear)"
        ))),
    }
}
