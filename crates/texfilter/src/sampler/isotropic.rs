//! Isotropic filtering: one level of detail from the footprint's longer derivative, the mip
//! mode's choice of levels ([`LevelChoice`]), then nearest or bilinear lookups within the
//! chosen levels (GL_NEAREST and GL_LINEAR at level 0, the four `*_MIPMAP_*` modes).
//!
//! Each path has a scalar form here that reads like the specification ([`lambda`],
//! [`sample_at_lod`], [`sample_level0`]) and a quad form in `isotropic_quad.rs`
//! (`sample_quad`, `sample_quad_level0_bilinear`) that does the same operations four lanes
//! at a time; the tests (`tests/quad.rs`) compare the two bit for bit.

use glam::Vec2;

use super::descriptor::{
    FilterMode, Footprint, LodFormula, MipmapFilter, Sample, SamplerDescriptor,
};
use super::format::TexelRead;
use super::{level, lod};
use crate::texture::Texture;

/// lambda of an isotropic lookup: log2 of the scale factor rho (the longer derivative in
/// level-0 texels, measured by `formula`), biased and clamped.
#[inline(always)]
pub(super) fn lambda(
    texture: &Texture,
    sampler: &SamplerDescriptor,
    formula: LodFormula,
    footprint: &Footprint,
) -> f32 {
    match formula {
        // log2(max(|a|, |b|)) = log2(max(|a|^2, |b|^2)) / 2: no square roots.
        LodFormula::Length => {
            let size = Vec2::new(texture.width() as f32, texture.height() as f32);
            let (dx, dy) = (footprint.duv_dx * size, footprint.duv_dy * size);
            let rho2 = dx.length_squared().max(dy.length_squared());
            lod::bias_and_clamp(0.5 * lod::log2(rho2), sampler)
        }
        LodFormula::MaxAbs | LodFormula::Min | LodFormula::Mean => {
            let (rho_x, rho_y) = lod::scale_factors(texture, footprint, formula);
            lod::level_of_detail(lod::combined_scale_factor(formula, rho_x, rho_y), sampler)
        }
    }
}

/// Isotropic lookup over a footprint: [`lambda`], then [`sample_at_lod`].
#[inline(always)]
pub(super) fn sample<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    formula: LodFormula,
    footprint: &Footprint,
) -> Sample {
    let lambda = lambda(texture, sampler, formula, footprint);
    sample_at_lod(texture, f, sampler, footprint.uv, lambda)
}

/// Isotropic lookup at a final lambda: the magnification/minification switch, then the
/// mip mode's level choice.
#[inline(always)]
pub(super) fn sample_at_lod<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    uv: Vec2,
    lambda: f32,
) -> Sample {
    LevelChoice::new(texture, sampler, lambda).sample(texture, f, sampler, uv)
}

/// Level 0 with one filter, no level of detail: what a sampler without mipmaps whose
/// magnification and minification filters agree reads whatever lambda is (the hot path of
/// the nearest and bilinear references).
#[inline(always)]
pub(super) fn sample_level0<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    filter: FilterMode,
    uv: Vec2,
) -> Sample {
    let (color, texels) = level::filter(texture.level(0), f, sampler, filter, uv);
    Sample {
        color,
        texels,
        lod: 0.0,
    }
}

/// Which levels a lookup at one lambda reads, with which filter and blend: the
/// magnification/minification switch and the mip mode's level choice, decided once so the
/// probes of an anisotropic lookup share it.
#[derive(Clone, Copy, Debug)]
pub(super) struct LevelChoice {
    /// The finer (or only) level.
    pub(super) hi: usize,
    /// The coarser level and its blend weight; weight 0 reads `hi` alone.
    pub(super) lo: usize,
    pub(super) delta: f32,
    pub(super) filter: FilterMode,
    /// The lod reported for the mip-level views.
    pub(super) lod: f32,
}

impl LevelChoice {
    /// One level, no blend.
    #[inline(always)]
    fn single(level: usize, filter: FilterMode, lod: f32) -> Self {
        LevelChoice {
            hi: level,
            lo: level,
            delta: 0.0,
            filter,
            lod,
        }
    }

    /// Whether the coarser level is blended in (else `hi` alone is read).
    #[inline(always)]
    pub(super) fn blends(&self) -> bool {
        !(self.delta == 0.0 || self.lo == self.hi)
    }

    /// The choice at `lambda` (already biased and clamped).
    #[inline(always)]
    pub(super) fn new(texture: &Texture, sampler: &SamplerDescriptor, lambda: f32) -> Self {
        let single = LevelChoice::single;
        if lambda.is_nan() || lambda <= 0.0 {
            // Magnification (also NaN lambda, e.g. zero derivatives): level 0.
            return single(0, sampler.mag_filter, 0.0);
        }
        let last = texture.level_count() - 1;
        match sampler.mipmap_filter {
            MipmapFilter::None => single(0, sampler.min_filter, 0.0),
            MipmapFilter::Nearest => {
                let d = lod::nearest_level(lambda, last);
                single(d, sampler.min_filter, d as f32)
            }
            MipmapFilter::Linear => {
                let (hi, lo, delta) = lod::linear_levels(lambda, last);
                LevelChoice {
                    hi,
                    lo,
                    delta,
                    filter: sampler.min_filter,
                    lod: lambda.min(last as f32),
                }
            }
        }
    }

    /// The lookup at `uv` in the chosen levels, raw units.
    #[inline(always)]
    pub(super) fn sample<F: TexelRead>(
        &self,
        texture: &Texture,
        f: F,
        sampler: &SamplerDescriptor,
        uv: Vec2,
    ) -> Sample {
        let (c_hi, n_hi) = level::filter(texture.level(self.hi), f, sampler, self.filter, uv);
        if !self.blends() {
            return Sample {
                color: c_hi,
                texels: n_hi,
                lod: self.lod,
            };
        }
        let (c_lo, n_lo) = level::filter(texture.level(self.lo), f, sampler, self.filter, uv);
        Sample {
            color: c_hi.lerp(c_lo, self.delta),
            texels: n_hi + n_lo,
            lod: self.lod,
        }
    }
}
