//! Isotropic filtering: one level of detail from the footprint's longer derivative, the mip
//! mode's choice of levels ([`LevelChoice`]), then nearest or bilinear lookups within the
//! chosen levels (GL_NEAREST and GL_LINEAR at level 0, the four `*_MIPMAP_*` modes).
//!
//! Each path has a scalar form that reads like the specification ([`lambda`],
//! [`sample_at_lod`], [`sample_level0`]) and a quad form ([`sample_quad`],
//! [`sample_quad_level0_linear`]) that does the same operations four lanes at a time; the
//! tests (`tests/quad.rs`) compare the two bit for bit.

use glam::{Vec2, Vec4};

use super::descriptor::{
    FilterMode, Footprint, LodFormula, MipmapFilter, Sample, SamplerDescriptor, NO_SAMPLE,
};
use super::format::TexelRead;
use super::{level, lod, simd};
use crate::lanes::{lanes_in, per_lane};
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

/// [`sample_level0`] with bilinear filtering for the lanes of a quad, four lookups side by
/// side. Requires [`simd::applies`].
#[inline(always)]
pub(super) fn sample_quad_level0_linear<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    footprints: &[Footprint; 4],
    mask: u8,
) -> [Sample; 4] {
    let fixed = LevelChoice::single(0, FilterMode::Linear, 0.0);
    sample_quad_levels(texture, f, sampler, footprints, mask, [fixed; 4])
}

/// [`sample_level0`] with nearest filtering for the lanes of a quad: the four lanes'
/// coordinates, floors and wraps as vectors ([`simd::nearest4`]), then each lane's texel.
/// Requires [`simd::applies`].
#[inline(always)]
pub(super) fn sample_quad_level0_nearest<F: TexelRead>(
    texture: &Texture,
    f: F,
    footprints: &[Footprint; 4],
    mask: u8,
) -> [Sample; 4] {
    let level = texture.level(0);
    let u = Vec4::from_array(footprints.map(|fp| fp.uv.x));
    let v = Vec4::from_array(footprints.map(|fp| fp.uv.y));
    let index = simd::nearest4(level, u, v);
    let mut out = [NO_SAMPLE; 4];
    for l in lanes_in(mask) {
        out[l] = Sample {
            // SAFETY: masked coordinates lie in the level.
            color: unsafe { f.load(level, index[l] as usize) },
            texels: 1,
            lod: 0.0,
        };
    }
    out
}

/// [`lambda`] (the `Length` formula) and [`sample_at_lod`] for the lanes of a quad: the four
/// levels of detail computed together (one vectorizable pass of [`lod::log2`]'s arithmetic
/// instead of four dependent chains), then the lookups side by side where they can be.
#[inline(always)]
pub(super) fn sample_quad<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    footprints: &[Footprint; 4],
    mask: u8,
) -> [Sample; 4] {
    let size = Vec2::new(texture.width() as f32, texture.height() as f32);
    let rho2: [f32; 4] = per_lane!(|l| {
        if mask & (1 << l) == 0 {
            1.0 // an unused lane: keep it off log2's slow path for zero
        } else {
            let (dx, dy) = (footprints[l].duv_dx * size, footprints[l].duv_dy * size);
            dx.length_squared().max(dy.length_squared())
        }
    });
    let log_rho2 = lod::log2_lanes(rho2);
    let lambdas: [f32; 4] = per_lane!(|l| lod::bias_and_clamp(0.5 * log_rho2[l], sampler));
    let linear = |m: FilterMode| m == FilterMode::Linear;
    if simd::applies(texture, sampler)
        && sampler.mipmap_filter == MipmapFilter::Linear
        && linear(sampler.min_filter)
        && linear(sampler.mag_filter)
    {
        if let Some(out) = sample_quad_trilinear(texture, f, footprints, mask, lambdas) {
            return out;
        }
    }
    let choices: [LevelChoice; 4] = per_lane!(|l| LevelChoice::new(texture, sampler, lambdas[l]));
    if simd::applies(texture, sampler) {
        return sample_quad_levels(texture, f, sampler, footprints, mask, choices);
    }
    let mut out = [NO_SAMPLE; 4];
    for l in lanes_in(mask) {
        out[l] = choices[l].sample(texture, f, sampler, footprints[l].uv);
    }
    out
}

/// Trilinear (GL_LINEAR_MIPMAP_LINEAR) for the lanes of a quad when every lane set in
/// `mask` reads the same finer level: [`LevelChoice::new`] of the four `lambdas` (biased
/// and clamped) worked out as vectors, then [`sample_quad_levels`]'s lookups and blend;
/// `None` when the lanes' finer levels differ (the caller then takes the general path).
///
/// Why: the four lanes' level choices, blend tests and uniformity check were about 200
/// instructions a quad, branch by branch. Per lane this is `LevelChoice::new` with linear
/// filters both ways: lambda NaN or <= 0 magnifies (level 0, no blend, lod 0); lambda at or
/// past the last level reads the last alone; otherwise levels floor(lambda) and the next,
/// blended by lambda - floor(lambda), the lod lambda itself. The same values, so the same
/// results (the quad tests compare `sample_quad` with `sample` bit for bit).
#[inline(always)]
fn sample_quad_trilinear<F: TexelRead>(
    texture: &Texture,
    f: F,
    footprints: &[Footprint; 4],
    mask: u8,
    lambdas: [f32; 4],
) -> Option<[Sample; 4]> {
    let last = texture.level_count() - 1;
    // `lod::linear_levels` caps the last level at 64 (a pyramid has at most 32).
    let top_level = last.min(64);
    let l = Vec4::from_array(lambdas);
    let valid = l.cmpgt(Vec4::ZERO).bitmask() as u8; // NaN compares false
    let top = l.cmpge(Vec4::splat(top_level as f32)).bitmask() as u8 & valid;
    let below = valid & !top;
    let floor = l.floor();
    let delta = l - floor;
    let blending = below & delta.cmpne(Vec4::ZERO).bitmask() as u8 & mask;
    // (One cvttps2dq: `f32 as usize` is a saturating conversion, about a dozen
    // instructions a lane.)
    let floor = simd::to_i32x4(floor);
    let level: [usize; 4] = per_lane!(|k| {
        if below & (1 << k) != 0 {
            // An integer in [0, top_level) (as `linear_levels` converts it), so the
            // truncating conversion is exact.
            floor[k] as usize
        } else if top & (1 << k) != 0 {
            top_level
        } else {
            0
        }
    });
    let first = lanes_in(mask).next().unwrap_or(0);
    let hi = level[first];
    // (Loops, arrays and `per_lane!` rather than closures and `any`/`all`/`find` in this
    // file: see `lanes::per_lane` and `lanes::LanesIn`.)
    for k in lanes_in(mask) {
        if level[k] != hi {
            return None;
        }
    }
    let u = Vec4::from_array(per_lane!(|l| footprints[l].uv.x));
    let v = Vec4::from_array(per_lane!(|l| footprints[l].uv.y));
    let (c_hi, c_lo) = two_levels(texture, f, hi, (blending != 0).then_some(hi + 1), u, v);
    let hi_colors = simd::colors(&c_hi);
    let colors = match c_lo {
        Some(c_lo) => {
            let mixed = simd::colors(&simd::lerp4(&c_hi, &c_lo, delta));
            per_lane!(|k| {
                if blending & (1 << k) != 0 {
                    mixed[k]
                } else {
                    hi_colors[k]
                }
            })
        }
        None => hi_colors,
    };
    let lods = l.min(Vec4::splat(last as f32)).to_array();
    let mut out = [NO_SAMPLE; 4];
    for k in lanes_in(mask) {
        let blends = blending & (1 << k) != 0;
        out[k] = Sample {
            color: colors[k],
            texels: if blends { 8 } else { 4 },
            lod: if valid & (1 << k) != 0 { lods[k] } else { 0.0 },
        };
    }
    Some(out)
}

/// The lanes of a quad at their chosen levels: four lookups side by side ([`simd`]) where
/// every lane filters bilinearly from the same finer level (nearly every quad), lane by
/// lane ([`LevelChoice::sample`]) otherwise. Requires [`simd::applies`].
#[inline(always)]
fn sample_quad_levels<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    footprints: &[Footprint; 4],
    mask: u8,
    choices: [LevelChoice; 4],
) -> [Sample; 4] {
    let mut out = [NO_SAMPLE; 4];
    let first = lanes_in(mask).next().unwrap_or(0);
    let hi = choices[first].hi;
    let mut uniform = true;
    for l in lanes_in(mask) {
        uniform &= choices[l].hi == hi && choices[l].filter == FilterMode::Linear;
    }
    if !uniform {
        for l in lanes_in(mask) {
            out[l] = choices[l].sample(texture, f, sampler, footprints[l].uv);
        }
        return out;
    }
    let u = Vec4::from_array(per_lane!(|l| footprints[l].uv.x));
    let v = Vec4::from_array(per_lane!(|l| footprints[l].uv.y));
    // Lanes that blend in the coarser level (which is hi + 1 for all of them).
    let blends: [bool; 4] = per_lane!(|l| mask & (1 << l) != 0 && choices[l].blends());
    let mut lo = None;
    for l in (0..4).rev() {
        if blends[l] {
            lo = Some(choices[l].lo);
        }
    }
    let (c_hi, c_lo) = two_levels(texture, f, hi, lo, u, v);
    let colors = if let Some(c_lo) = c_lo {
        let delta = Vec4::from_array(per_lane!(|l| choices[l].delta));
        let (hi_colors, mixed) = (
            simd::colors(&c_hi),
            simd::colors(&simd::lerp4(&c_hi, &c_lo, delta)),
        );
        per_lane!(|l| if blends[l] { mixed[l] } else { hi_colors[l] })
    } else {
        simd::colors(&c_hi)
    };
    for l in lanes_in(mask) {
        out[l] = Sample {
            color: colors[l],
            texels: if blends[l] { 8 } else { 4 },
            lod: choices[l].lod,
        };
    }
    out
}

/// Bilinear lookups of the four lanes in level `hi` and, if given, level `lo`: both levels
/// in one eight-lane pass for linear 8-bit textures where the CPU has AVX2
/// ([`simd::bilinear4_two_levels`]), [`simd::bilinear4`] per level otherwise; the same
/// results either way.
#[inline(always)]
fn two_levels<F: TexelRead>(
    texture: &Texture,
    f: F,
    hi: usize,
    lo: Option<usize>,
    u: Vec4,
    v: Vec4,
) -> (simd::Soa, Option<simd::Soa>) {
    #[cfg(target_arch = "x86_64")]
    if let Some((c_hi, c_lo)) =
        simd::bilinear4_two_levels(texture.level(hi), lo.map(|l| texture.level(l)), u, v)
    {
        return (c_hi, lo.map(|_| c_lo));
    }
    let c_hi = simd::bilinear4(texture.level(hi), f, u, v);
    (c_hi, lo.map(|l| simd::bilinear4(texture.level(l), f, u, v)))
}
