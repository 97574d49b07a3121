//! Level of detail: scale factors from the footprint, lambda with bias and clamps, and the
//! level choice of each mip mode (Vulkan "Texel Filtering", OpenGL 4.6 section 8.14).

use super::{Footprint, SamplerDescriptor};
use crate::texture::Texture;

/// Which formula turns the footprint into the scale factor rho.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum LodFormula {
    /// rho = max(|(du/dx, dv/dx)|, |(du/dy, dv/dy)|) in texels: the specification's
    /// exact vector lengths (the lecture's second formula).
    #[default]
    Length,
    /// rho = max(|du/dx|, |dv/dx|, |du/dy|, |dv/dy|) in texels (the lecture's first formula).
    MaxAbs,
}

impl std::str::FromStr for LodFormula {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<Self> {
        match s {
            "length" => Ok(LodFormula::Length),
            "max-abs" | "max_abs" => Ok(LodFormula::MaxAbs),
            other => Err(crate::Error::invalid(format!(
                "unknown lod formula '{other}' (expected length or max-abs)"
            ))),
        }
    }
}

/// The scale factors (rho_x, rho_y) of the footprint in level-0 texels.
pub fn scale_factors(texture: &Texture, fp: &Footprint, formula: LodFormula) -> (f32, f32) {
    let size = glam::Vec2::new(texture.width() as f32, texture.height() as f32);
    let (dx, dy) = (fp.duv_dx * size, fp.duv_dy * size);
    match formula {
        LodFormula::Length => (dx.length(), dy.length()),
        LodFormula::MaxAbs => (dx.abs().max_element(), dy.abs().max_element()),
    }
}

/// lambda = log2(rho) + bias, clamped to [lod_min_clamp, lod_max_clamp].
///
/// ```
/// use texfilter::sampler::{level_of_detail, SamplerDescriptor};
/// let s = SamplerDescriptor { lod_bias: 0.5, lod_max_clamp: 3.0, ..Default::default() };
/// assert_eq!(level_of_detail(4.0, &s), 2.5);
/// assert_eq!(level_of_detail(64.0, &s), 3.0);
/// assert_eq!(level_of_detail(0.25, &s), 0.0); // lod_min_clamp 0
/// ```
pub fn level_of_detail(rho: f32, sampler: &SamplerDescriptor) -> f32 {
    bias_and_clamp(rho.log2(), sampler)
}

/// Adds the bias and applies the clamps (NaN stays NaN: treated as magnification).
pub fn bias_and_clamp(lambda_base: f32, sampler: &SamplerDescriptor) -> f32 {
    let l = lambda_base + sampler.lod_bias;
    if l.is_nan() {
        return l;
    }
    l.clamp(sampler.lod_min_clamp, sampler.lod_max_clamp)
}

/// Nearest mip level: ceil(lambda + 1/2) - 1 (rounds halves down), within [0, last].
pub fn nearest_level(lambda: f32, last: usize) -> usize {
    let d = (lambda + 0.5).ceil() - 1.0;
    (d.max(0.0) as usize).min(last)
}

/// Linear mip mode: the finer level floor(lambda), the coarser one above it, and the blend
/// weight of the coarser; all clamped to the pyramid.
pub fn linear_levels(lambda: f32, last: usize) -> (usize, usize, f32) {
    let lambda = lambda.max(0.0);
    if lambda >= last as f32 {
        return (last, last, 0.0);
    }
    let hi = lambda.floor();
    (hi as usize, hi as usize + 1, lambda - hi)
}
