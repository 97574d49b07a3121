//! Sampler state and the texture filters: one lookup takes a texture, the sampler state and
//! a footprint (uv plus its screen-space derivatives) and returns a colour plus its cost.
//!
//! The lookup reads like the math (pbrt-v4's `MIPMap::Filter` is the model):
//! footprint -> scale factors -> level of detail -> dispatch to the filter. The per-level
//! helpers (texel with address modes, bilinear, EWA) live in its private modules `level` and `ewa`;
//! the types in `descriptor`, a leaf that the other modules import instead of this one.
//!
//! Conventions (`docs/design.md`): uv in `[0, 1]` maps to the image, (0,0) at the top-left texel's
//! corner; the LOD rules follow the Vulkan "Texel Filtering" section; anisotropic filtering
//! follows EXT_texture_filter_anisotropic; EWA follows Heckbert as pbrt does it.

mod descriptor;
mod ewa;
mod filter_name;
mod format;
mod level;
mod lod;
mod quad_lanes;
mod simd;

use glam::{Vec2, Vec4};
use wide::f32x8;

use crate::texture::Texture;
use format::{with_format, TexelRead};

use descriptor::NO_SAMPLE;
pub use descriptor::{
    AddressMode, FilterMode, Footprint, LodFormula, MipmapFilter, Sample, SamplerDescriptor,
};
pub use filter_name::Filter;
pub use level::{fetch, wrap_coordinate};
pub use lod::{level_of_detail, log2, nearest_level, scale_factors};
pub(crate) use quad_lanes::{lanes, lanes_in};

/// Filters `texture` over `footprint` as `sampler` says (GLSL `textureGrad`).
///
/// ```
/// use glam::Vec2;
/// use texfilter::sampler::{sample, Filter, Footprint};
/// use texfilter::texture::Texture;
/// let tex = Texture::checker_default();
/// // A footprint 8 texels wide: the 8x8 squares average to grey at level 3.
/// let fp = Footprint { uv: Vec2::splat(0.3), duv_dx: Vec2::new(8.0 / 512.0, 0.0), duv_dy: Vec2::new(0.0, 8.0 / 512.0) };
/// let s = sample(&tex, &Filter::Trilinear.sampler(), &fp);
/// assert!((s.lod - 3.0).abs() < 1e-5);
/// assert_eq!(s.texels, 4); // lambda exactly 3: one bilinear lookup
/// ```
pub fn sample(texture: &Texture, sampler: &SamplerDescriptor, footprint: &Footprint) -> Sample {
    with_format!(texture, f => finish(f, sample_raw(texture, f, sampler, footprint)))
}

/// Filters at an explicit level of detail (GLSL `textureLod`): `lod` is lambda before the
/// sampler's bias and clamps.
pub fn sample_level(texture: &Texture, sampler: &SamplerDescriptor, uv: Vec2, lod: f32) -> Sample {
    let lambda = lod::bias_and_clamp(lod, sampler);
    with_format!(texture, f => finish(f, sample_at_lod(texture, f, sampler, uv, lambda)))
}

/// Four lookups at once, lane l at `footprints[l]` for the lanes set in `mask` (the others
/// return a zero sample): exactly what [`sample`] gives lane by lane, with the isotropic
/// level of detail of the four lanes computed together (one vectorizable pass of
/// [`log2`]'s arithmetic instead of four dependent chains).
pub fn sample_quad(
    texture: &Texture,
    sampler: &SamplerDescriptor,
    footprints: &[Footprint; 4],
    mask: u8,
) -> [Sample; 4] {
    with_format!(texture, f => {
        let mut out = sample_quad_raw(texture, f, sampler, footprints, mask);
        // (A loop, not `map`: `map` on arrays was left out of line, 7 % of a frame.)
        for s in &mut out {
            s.color = f.finish(s.color);
        }
        out
    })
}

fn sample_quad_raw<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    footprints: &[Footprint; 4],
    mask: u8,
) -> [Sample; 4] {
    if sampler.ewa {
        return ewa::sample_quad_ewa(texture, f, sampler, footprints, mask);
    }
    let mut out = [NO_SAMPLE; 4];
    let anisotropic = sampler.anisotropy_clamp > 1 && sampler.mipmap_filter != MipmapFilter::None;
    let no_level_choice =
        sampler.mipmap_filter == MipmapFilter::None && sampler.mag_filter == sampler.min_filter;
    let vector = simd::applies(texture, sampler);
    if !sampler.ewa && no_level_choice && vector && sampler.mag_filter == FilterMode::Linear {
        // GL_LINEAR: four bilinear lookups in level 0.
        let fixed = LevelChoice::single(0, FilterMode::Linear, 0.0);
        return sample_quad_levels(texture, f, sampler, footprints, mask, [fixed; 4]);
    }
    if anisotropic && !sampler.ewa {
        return sample_quad_anisotropic(texture, f, sampler, footprints, mask);
    }
    let isotropic = !sampler.ewa
        && sampler.lod_formula == LodFormula::Length
        && !anisotropic
        && !no_level_choice;
    if !isotropic {
        for l in lanes_in(mask) {
            out[l] = sample_raw(texture, f, sampler, &footprints[l]);
        }
        return out;
    }
    // The `Length` branch of `sample_raw`, four lanes at a time.
    let size = Vec2::new(texture.width() as f32, texture.height() as f32);
    let rho2: [f32; 4] = lanes(|l| {
        if mask & (1 << l) == 0 {
            return 1.0; // an unused lane: keep it off log2's slow path for zero
        }
        let (dx, dy) = (footprints[l].duv_dx * size, footprints[l].duv_dy * size);
        dx.length_squared().max(dy.length_squared())
    });
    let log_rho2 = lod::log2_lanes(rho2);
    let choices: [LevelChoice; 4] = lanes(|l| {
        let lambda = lod::bias_and_clamp(0.5 * log_rho2[l], sampler);
        LevelChoice::new(texture, sampler, lambda)
    });
    if vector {
        return sample_quad_levels(texture, f, sampler, footprints, mask, choices);
    }
    for l in lanes_in(mask) {
        out[l] = choices[l].sample(texture, f, sampler, footprints[l].uv);
    }
    out
}

/// The lanes of a quad at their chosen levels: four lookups side by side ([`simd`]) where
/// every lane filters bilinearly from the same finer level (nearly every quad), lane by
/// lane otherwise. Requires [`simd::applies`].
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
    let uniform = (0..4).all(|l| {
        mask & (1 << l) == 0 || (choices[l].hi == hi && choices[l].filter == FilterMode::Linear)
    });
    if !uniform {
        for l in lanes_in(mask) {
            out[l] = choices[l].sample(texture, f, sampler, footprints[l].uv);
        }
        return out;
    }
    let u = Vec4::from_array(footprints.map(|fp| fp.uv.x));
    let v = Vec4::from_array(footprints.map(|fp| fp.uv.y));
    let c_hi = simd::bilinear4(texture.level(hi), f, u, v);
    // Lanes that blend in the coarser level (which is hi + 1 for all of them).
    let blends = |l: usize| mask & (1 << l) != 0 && choices[l].blends();
    let colors = if (0..4).any(blends) {
        let lo = choices[(0..4).find(|&l| blends(l)).expect("some lane blends")].lo;
        let c_lo = simd::bilinear4(texture.level(lo), f, u, v);
        let delta = Vec4::from_array(choices.map(|c| c.delta));
        let (hi_colors, mixed) = (
            simd::colors(&c_hi),
            simd::colors(&simd::lerp4(&c_hi, &c_lo, delta)),
        );
        lanes(|l| if blends(l) { mixed[l] } else { hi_colors[l] })
    } else {
        simd::colors(&c_hi)
    };
    for l in lanes_in(mask) {
        out[l] = Sample {
            color: colors[l],
            texels: if blends(l) { 8 } else { 4 },
            lod: choices[l].lod,
        };
    }
    out
}

/// A raw-unit sample converted to linear.
#[inline(always)]
fn finish<F: TexelRead>(f: F, mut s: Sample) -> Sample {
    s.color = f.finish(s.color);
    s
}

/// [`sample`] in the format's raw units.
#[inline(always)]
fn sample_raw<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    footprint: &Footprint,
) -> Sample {
    if sampler.ewa {
        return ewa::sample_ewa(texture, f, sampler, footprint);
    }
    if sampler.mipmap_filter == MipmapFilter::None && sampler.mag_filter == sampler.min_filter {
        // No level choice to make: skip the level of detail (the reference's hot path).
        let (color, texels) = level::filter(
            texture.level(0),
            f,
            sampler,
            sampler.mag_filter,
            footprint.uv,
        );
        return Sample {
            color,
            texels,
            lod: 0.0,
        };
    }
    if sampler.anisotropy_clamp > 1 && sampler.mipmap_filter != MipmapFilter::None {
        return sample_anisotropic(texture, f, sampler, footprint);
    }
    let lambda = match sampler.lod_formula {
        // log2(max(|a|, |b|)) = log2(max(|a|^2, |b|^2)) / 2: no square roots.
        LodFormula::Length => {
            let size = Vec2::new(texture.width() as f32, texture.height() as f32);
            let (dx, dy) = (footprint.duv_dx * size, footprint.duv_dy * size);
            let rho2 = dx.length_squared().max(dy.length_squared());
            lod::bias_and_clamp(0.5 * log2(rho2), sampler)
        }
        LodFormula::MaxAbs => {
            let (rho_x, rho_y) = scale_factors(texture, footprint, sampler.lod_formula);
            level_of_detail(rho_x.max(rho_y), sampler)
        }
    };
    sample_at_lod(texture, f, sampler, footprint.uv, lambda)
}

/// Isotropic lookup at a final lambda: the magnification/minification switch, then the
/// mip mode's level choice.
#[inline(always)]
fn sample_at_lod<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    uv: Vec2,
    lambda: f32,
) -> Sample {
    LevelChoice::new(texture, sampler, lambda).sample(texture, f, sampler, uv)
}

/// Which levels a lookup at one lambda reads, with which filter and blend: the
/// magnification/minification switch and the mip mode's level choice, decided once so the
/// probes of an anisotropic lookup share it.
#[derive(Clone, Copy, Debug)]
struct LevelChoice {
    /// The finer (or only) level.
    hi: usize,
    /// The coarser level and its blend weight; weight 0 reads `hi` alone.
    lo: usize,
    delta: f32,
    filter: FilterMode,
    /// The lod reported for the mip-level views.
    lod: f32,
}

impl LevelChoice {
    /// One level, no blend.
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
    fn blends(&self) -> bool {
        !(self.delta == 0.0 || self.lo == self.hi)
    }

    fn new(texture: &Texture, sampler: &SamplerDescriptor, lambda: f32) -> Self {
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

    #[inline(always)]
    fn sample<F: TexelRead>(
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

/// GPU-style anisotropic filtering (EXT_texture_filter_anisotropic): equally weighted
/// isotropic lookups at the probes of [`anisotropic_probes`].
fn sample_anisotropic<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    footprint: &Footprint,
) -> Sample {
    let probes = anisotropic_probes(texture, sampler, footprint);
    sample_probes(texture, f, sampler, &probes)
}

/// The probes' lookups, equally weighted.
#[inline(always)]
fn sample_probes<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    probes: &AnisotropicProbes,
) -> Sample {
    // Every probe reads the same levels: choose them once.
    let levels = LevelChoice::new(texture, sampler, probes.lambda);
    if levels.filter == FilterMode::Linear && simd::applies(texture, sampler) {
        // The common case: the levels' geometry once, then bare bilinear lookups.
        // The probes' coordinates eight at a time, then each probe's texels and lerps
        // (in probe order, as the general path below adds them).
        let hi = simd::RepeatLevel::new(texture.level(levels.hi));
        let lo = simd::RepeatLevel::new(texture.level(levels.lo));
        let mut color = Vec4::ZERO;
        let offsets = &PROBE_OFFSETS[probes.count];
        for chunk in 0..probes.count.div_ceil(8) {
            // Probe i at center + major * offset i, as `AnisotropicProbes::position`.
            let offset =
                f32x8::from(<[f32; 8]>::try_from(&offsets[8 * chunk..8 * chunk + 8]).expect("8"));
            let u = f32x8::splat(probes.center.x) + f32x8::splat(probes.major.x) * offset;
            let v = f32x8::splat(probes.center.y) + f32x8::splat(probes.major.y) * offset;
            let c_hi = hi.corners8(u, v);
            let n = (probes.count - 8 * chunk).min(8);
            if levels.blends() {
                let c_lo = lo.corners8(u, v);
                // Vec4::lerp's arithmetic, its 1 - delta worked out once.
                let (delta, one_delta) = (levels.delta, 1.0 - levels.delta);
                for k in 0..n {
                    let (a, b) = (hi.bilinear_at(f, &c_hi, k), lo.bilinear_at(f, &c_lo, k));
                    color += a * one_delta + b * delta;
                }
            } else {
                for k in 0..n {
                    color += hi.bilinear_at(f, &c_hi, k);
                }
            }
        }
        let per_probe = if levels.blends() { 8 } else { 4 };
        return Sample {
            color: color / probes.count as f32,
            texels: per_probe * probes.count as u32,
            lod: levels.lod,
        };
    }
    let mut color = Vec4::ZERO;
    let mut texels = 0;
    for uv in probes.positions() {
        let s = levels.sample(texture, f, sampler, uv);
        color += s.color;
        texels += s.texels;
    }
    Sample {
        color: color / probes.count as f32,
        texels,
        lod: levels.lod,
    }
}

/// Where the anisotropic filter looks, and at which level of detail.
#[derive(Clone, Copy, Debug)]
pub struct AnisotropicProbes {
    /// The footprint's centre and the major axis the probes lie on.
    center: Vec2,
    major: Vec2,
    count: usize,
    /// lambda = log2(max(Pmin, Pmax / anisotropy_clamp)), biased and clamped.
    pub lambda: f32,
}

impl AnisotropicProbes {
    /// How many probes there are.
    pub fn count(&self) -> usize {
        self.count
    }

    /// Probe `i`'s position in uv: `center + major * ((i + 1) / (count + 1) - 1/2)`.
    #[inline(always)]
    pub fn position(&self, i: usize) -> Vec2 {
        self.center + self.major * PROBE_OFFSETS[self.count][i]
    }

    /// The probe positions in uv, in order.
    pub fn positions(&self) -> impl ExactSizeIterator<Item = Vec2> + '_ {
        (0..self.count).map(|i| self.position(i))
    }
}

/// The probes of EXT_texture_filter_anisotropic. The longer derivative vector is the
/// major axis; N = min(ceil(Pmax/Pmin), anisotropy_clamp) probes lie on it at
/// uv + major * (i/(N+1) - 1/2), i = 1..N. They follow the derivative vector itself, so any
/// direction of anisotropy is handled, not only x or y.
///
/// The level of detail departs from the extension's lambda = log2(Pmax/N) on purpose:
/// with N rounded up, Pmax/N is smaller than Pmin (at a ratio of 1.01, N = 2 and lambda
/// drops almost a whole level), so each probe would filter less than the footprint's minor
/// axis and the detail across it aliases, with a visible seam wherever N steps. Here
/// lambda = log2(Pmax / min(Pmax/Pmin, anisotropy_clamp)) = log2(max(Pmin, Pmax/clamp)):
/// the same as the extension whenever the ratio is a whole number or clamped, continuous
/// in between. Measured (128x128, 128 spp Gaussian reference, PSNR over covered pixels):
/// grazing plane 20.6 -> 21.9 dB, rotated plane 18.1 -> 24.9 dB, tunnel 17.3 -> 22.6 dB.
#[inline]
pub fn anisotropic_probes(
    texture: &Texture,
    sampler: &SamplerDescriptor,
    footprint: &Footprint,
) -> AnisotropicProbes {
    let size = Vec2::new(texture.width() as f32, texture.height() as f32);
    let (px, py) = (
        (footprint.duv_dx * size).length(),
        (footprint.duv_dy * size).length(),
    );
    let (probes, rho) = probes_from_lengths(sampler, footprint, px, py);
    AnisotropicProbes {
        lambda: level_of_detail(rho, sampler),
        ..probes
    }
}

/// The probes from the derivative vectors' lengths `px`, `py` in texels, and the scale
/// factor rho whose log2 is lambda (before bias and clamps); `lambda` is left at 0.
#[inline(always)]
fn probes_from_lengths(
    sampler: &SamplerDescriptor,
    footprint: &Footprint,
    px: f32,
    py: f32,
) -> (AnisotropicProbes, f32) {
    let (p_max, p_min, major) = if px >= py {
        (px, py, footprint.duv_dx)
    } else {
        (py, px, footprint.duv_dy)
    };
    let n = anisotropic_probe_count(p_max, p_min, sampler.anisotropy_clamp.min(16)) as usize;
    let max_ratio = sampler.anisotropy_clamp.clamp(1, 16) as f32;
    let probes = AnisotropicProbes {
        center: footprint.uv,
        major,
        count: n,
        lambda: 0.0,
    };
    // max(Pmin, Pmax / max_anisotropy): each probe filters at least the minor axis.
    (probes, p_max / (p_max / p_min).clamp(1.0, max_ratio))
}

/// [`sample_anisotropic`] for the lanes of a quad: the derivative lengths (square roots)
/// and the levels of detail (log2) of the four lanes computed together, then each lane's
/// probes. The same operations lane by lane, so the same bits.
#[inline(always)]
fn sample_quad_anisotropic<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    footprints: &[Footprint; 4],
    mask: u8,
) -> [Sample; 4] {
    let size = Vec2::new(texture.width() as f32, texture.height() as f32);
    // |d * size| = sqrt(x * x + y * y), as `Vec2::length`, four lanes per vector.
    let length = |d: [Vec2; 4]| {
        let (x, y) = (
            Vec4::from_array(d.map(|v| v.x * size.x)),
            Vec4::from_array(d.map(|v| v.y * size.y)),
        );
        (x * x + y * y).sqrt().to_array()
    };
    let px = length(footprints.map(|fp| fp.duv_dx));
    let py = length(footprints.map(|fp| fp.duv_dy));
    let setups = lanes(|l| probes_from_lengths(sampler, &footprints[l], px[l], py[l]));
    // Unused lanes' rho is replaced by 1, off log2's slow path.
    let rho = lanes(|l| {
        if mask & (1 << l) != 0 {
            setups[l].1
        } else {
            1.0
        }
    });
    let log_rho = lod::log2_lanes(rho);
    let mut out = [NO_SAMPLE; 4];
    for l in lanes_in(mask) {
        let probes = AnisotropicProbes {
            lambda: lod::bias_and_clamp(log_rho[l], sampler),
            ..setups[l].0
        };
        out[l] = sample_probes(texture, f, sampler, &probes);
    }
    out
}

/// `PROBE_OFFSETS[n][i]` = (i + 1)/(n + 1) - 1/2: where probe i of n lies along the major
/// axis, divided out once at compile time instead of once per probe.
const PROBE_OFFSETS: [[f32; 16]; 17] = {
    let mut table = [[0.0f32; 16]; 17];
    let mut n = 1;
    while n <= 16 {
        let mut i = 0;
        while i < n {
            table[n][i] = (i + 1) as f32 / (n + 1) as f32 - 0.5;
            i += 1;
        }
        n += 1;
    }
    table
};

/// N of EXT_texture_filter_anisotropic: min(ceil(Pmax/Pmin), max_anisotropy), at least 1.
#[inline]
pub fn anisotropic_probe_count(p_max: f32, p_min: f32, max_anisotropy: u16) -> u32 {
    let max = max_anisotropy.max(1) as u32;
    if p_max.is_nan() || p_max <= 0.0 || p_max.is_infinite() {
        return 1;
    }
    if p_min.is_nan() || p_min <= 0.0 {
        return max;
    }
    let ratio = (p_max / p_min).ceil();
    if ratio >= max as f32 {
        max
    } else {
        (ratio as u32).max(1)
    }
}

#[cfg(test)]
mod tests;
