//! The named filters of the command line (`docs/design.md`) and their sampler states.

use super::descriptor::{
    EwaKernel, FilterMode, MipmapFilter, SamplerDescriptor, MAX_EWA_ECCENTRICITY,
};
use crate::{Error, Result};

/// A named filter preset: what `--filter` takes.
///
/// ```
/// use texfilter::sampler::Filter;
/// assert_eq!("trilinear".parse::<Filter>().unwrap(), Filter::Trilinear);
/// assert_eq!("linear_mipmap_linear".parse::<Filter>().unwrap(), Filter::Trilinear);
/// assert_eq!("aniso16".parse::<Filter>().unwrap(), Filter::Anisotropic(16));
/// assert_eq!(Filter::Anisotropic(8).to_string(), "aniso8");
/// assert_eq!("ewa-gaussian".parse::<Filter>().unwrap(), Filter::Ewa(16)); // the same filter
/// assert_eq!("ewa-pbrt".parse::<Filter>().unwrap(), Filter::EwaPbrt(16));
/// // EWA's eccentricity clamp opens past the probes' 16, up to MAX_EWA_ECCENTRICITY = 64.
/// assert_eq!("ewa32".parse::<Filter>().unwrap(), Filter::Ewa(32));
/// assert_eq!(Filter::EwaPbrt(64).to_string(), "ewa-pbrt64");
/// assert!("ewa65".parse::<Filter>().is_err() && "feline32".parse::<Filter>().is_err());
/// assert_eq!("feline".parse::<Filter>().unwrap(), Filter::Feline(16));
/// assert_eq!(Filter::Feline(4).to_string(), "feline4");
/// assert!("bicubic".parse::<Filter>().is_err());
/// ```
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash)]
pub enum Filter {
    /// Nearest texel of level 0 (point sampling).
    Nearest,
    /// Bilinear at level 0.
    Bilinear,
    /// Nearest texel of the nearest level.
    NearestMipNearest,
    /// Bilinear within the nearest level (the lecture's "rounded level").
    BilinearMipNearest,
    /// Nearest texel in each of two levels, blended.
    NearestMipLinear,
    /// Bilinear in two levels, blended.
    Trilinear,
    /// Trilinear probes along the major axis, up to this many (2, 4, 8 or 16).
    Anisotropic(u16),
    /// Elliptical weighted average with the reference's pixel filter as its kernel
    /// ([`EwaKernel::PixelGaussian`]), this eccentricity clamp. Also named
    /// `ewa-gaussian`, its name while it was not yet the default.
    Ewa(u16),
    /// Elliptical weighted average with pbrt-v4's kernel ([`EwaKernel::Pbrt`], the
    /// default `ewa` before the measurements of `docs/design.md` chose the Gaussian), this
    /// eccentricity clamp.
    EwaPbrt(u16),
    /// Feline: Gaussian-weighted trilinear probes along the true major axis, up to this
    /// many (and this eccentricity).
    Feline(u16),
}

impl Filter {
    /// Every filter of `docs/design.md`, cheapest first.
    pub const ALL: [Filter; 16] = [
        Filter::Nearest,
        Filter::Bilinear,
        Filter::NearestMipNearest,
        Filter::BilinearMipNearest,
        Filter::NearestMipLinear,
        Filter::Trilinear,
        Filter::Anisotropic(2),
        Filter::Anisotropic(4),
        Filter::Anisotropic(8),
        Filter::Anisotropic(16),
        Filter::Ewa(16),
        Filter::EwaPbrt(16),
        Filter::Feline(2),
        Filter::Feline(4),
        Filter::Feline(8),
        Filter::Feline(16),
    ];

    /// The sampler state of this preset (repeat addressing, default LOD settings).
    pub fn sampler(self) -> SamplerDescriptor {
        let (mag, min, mip) = match self {
            Filter::Nearest => (FilterMode::Nearest, FilterMode::Nearest, MipmapFilter::None),
            Filter::Bilinear => (FilterMode::Linear, FilterMode::Linear, MipmapFilter::None),
            Filter::NearestMipNearest => (
                FilterMode::Nearest,
                FilterMode::Nearest,
                MipmapFilter::Nearest,
            ),
            Filter::BilinearMipNearest => (
                FilterMode::Linear,
                FilterMode::Linear,
                MipmapFilter::Nearest,
            ),
            Filter::NearestMipLinear => (
                FilterMode::Nearest,
                FilterMode::Nearest,
                MipmapFilter::Linear,
            ),
            Filter::Trilinear
            | Filter::Anisotropic(_)
            | Filter::Ewa(_)
            | Filter::EwaPbrt(_)
            | Filter::Feline(_) => (FilterMode::Linear, FilterMode::Linear, MipmapFilter::Linear),
        };
        let (anisotropy_clamp, ewa) = match self {
            Filter::Anisotropic(n) | Filter::Feline(n) => (n, false),
            Filter::Ewa(n) | Filter::EwaPbrt(n) => (n, true),
            _ => (1, false),
        };
        let ewa_kernel = match self {
            Filter::EwaPbrt(_) => EwaKernel::Pbrt,
            _ => EwaKernel::PixelGaussian,
        };
        SamplerDescriptor {
            mag_filter: mag,
            min_filter: min,
            mipmap_filter: mip,
            anisotropy_clamp,
            ewa,
            ewa_kernel,
            feline: matches!(self, Filter::Feline(_)),
            ..SamplerDescriptor::default()
        }
    }

    /// Parses a comma-separated list of filter names.
    pub fn parse_list(s: &str) -> Result<Vec<Filter>> {
        s.split(',')
            .map(str::trim)
            .filter(|t| !t.is_empty())
            .map(str::parse)
            .collect()
    }
}

impl std::str::FromStr for Filter {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        let name = s.trim().to_ascii_lowercase();
        let name = name.strip_prefix("gl_").unwrap_or(&name);
        Ok(match name {
            "nearest" | "point" => Filter::Nearest,
            "bilinear" | "linear" => Filter::Bilinear,
            "nearest-mip-nearest" | "nearest_mipmap_nearest" => Filter::NearestMipNearest,
            "bilinear-mip-nearest" | "linear_mipmap_nearest" => Filter::BilinearMipNearest,
            "nearest-mip-linear" | "nearest_mipmap_linear" => Filter::NearestMipLinear,
            "trilinear" | "linear_mipmap_linear" => Filter::Trilinear,
            "ewa" => Filter::Ewa(16),
            "ewa-gaussian" => Filter::Ewa(16),
            "ewa-pbrt" => Filter::EwaPbrt(16),
            "feline" => Filter::Feline(16),
            other => {
                // (Before the `ewa` prefix: "ewa-pbrt8" is not "ewa" + a number.)
                if let Some(n) = other.strip_prefix("ewa-gaussian") {
                    if let Ok(n @ 1..=MAX_EWA_ECCENTRICITY) = n.parse::<u16>() {
                        return Ok(Filter::Ewa(n));
                    }
                }
                if let Some(n) = other.strip_prefix("ewa-pbrt") {
                    if let Ok(n @ 1..=MAX_EWA_ECCENTRICITY) = n.parse::<u16>() {
                        return Ok(Filter::EwaPbrt(n));
                    }
                }
                if let Some(n) = other.strip_prefix("feline") {
                    if let Ok(n @ 1..=16) = n.parse::<u16>() {
                        return Ok(Filter::Feline(n));
                    }
                }
                if let Some(n) = other.strip_prefix("aniso") {
                    if let Ok(n @ (2 | 4 | 8 | 16)) = n.parse::<u16>() {
                        return Ok(Filter::Anisotropic(n));
                    }
                }
                if let Some(n) = other.strip_prefix("ewa") {
                    if let Ok(n @ 1..=MAX_EWA_ECCENTRICITY) = n.parse::<u16>() {
                        return Ok(Filter::Ewa(n));
                    }
                }
                return Err(Error::invalid(format!(
                    "unknown filter '{s}' (expected one of: {})",
                    Filter::ALL.map(|f| f.to_string()).join(", ")
                )));
            }
        })
    }
}

impl std::fmt::Display for Filter {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Filter::Nearest => write!(f, "nearest"),
            Filter::Bilinear => write!(f, "bilinear"),
            Filter::NearestMipNearest => write!(f, "nearest-mip-nearest"),
            Filter::BilinearMipNearest => write!(f, "bilinear-mip-nearest"),
            Filter::NearestMipLinear => write!(f, "nearest-mip-linear"),
            Filter::Trilinear => write!(f, "trilinear"),
            Filter::Anisotropic(n) => write!(f, "aniso{n}"),
            Filter::Ewa(16) => write!(f, "ewa"),
            Filter::Ewa(n) => write!(f, "ewa{n}"),
            Filter::EwaPbrt(16) => write!(f, "ewa-pbrt"),
            Filter::EwaPbrt(n) => write!(f, "ewa-pbrt{n}"),
            Filter::Feline(n) => write!(f, "feline{n}"),
        }
    }
}
