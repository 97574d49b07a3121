//! GPU-style anisotropic filtering, after EXT_texture_filter_anisotropic: the longer
//! derivative vector is the major axis, N isotropic probes lie along it, each filtered at
//! the level of detail of the footprint's minor axis, and their mean is the result.
//!
//! The scale factors are the derivative vectors' lengths Pmax >= Pmin in texels, from which
//! N = min(ceil(Pmax / Pmin), anisotropy_clamp) ([`anisotropic_probe_count`]) and
//! lambda = log2(max(Pmin, Pmax / anisotropy_clamp)) ([`anisotropic_probes`] says why this
//! departs from the extension's log2(Pmax / N)); `docs/design.md` on anisotropic filtering.
//!
//! Paths, each with the readable one it is tested against bit for bit (`tests/anisotropic.rs`,
//! `tests/quad.rs`): the probes eight at a time ([`sample_probes`]) beside one by one
//! ([`sample_probes_scalar`]); a quad's lanes ([`sample_quad_anisotropic`]) beside one
//! lookup ([`sample_anisotropic`]).

use glam::{Vec2, Vec4};
use wide::f32x8;

use super::descriptor::{FilterMode, Footprint, Sample, SamplerDescriptor, NO_SAMPLE};
use super::format::TexelRead;
use super::isotropic::LevelChoice;
use super::{lod, simd};
use crate::lanes::{lanes_in, per_lane};
use crate::texture::Texture;

/// GPU-style anisotropic filtering (EXT_texture_filter_anisotropic): equally weighted
/// isotropic lookups at the probes of [`anisotropic_probes`].
#[inline(always)]
pub(super) fn sample_anisotropic<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    footprint: &Footprint,
) -> Sample {
    let probes = anisotropic_probes(texture, sampler, footprint);
    sample_probes(texture, f, sampler, &probes)
}

/// The probes' lookups, equally weighted, all at the levels that the probes' lambda
/// chooses: where those levels are filtered bilinearly in a power-of-two texture under
/// `Repeat` (nearly every lookup), the probes' coordinates eight at a time, else one by one
/// ([`sample_probes_scalar`], the readable reference that the eight-probe path is tested
/// against bit for bit).
#[inline(always)]
pub(super) fn sample_probes<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    probes: &AnisotropicProbes,
) -> Sample {
    // Every probe reads the same levels: choose them once.
    let levels = LevelChoice::new(texture, sampler, probes.lambda);
    if levels.filter == FilterMode::Linear && simd::applies(texture, sampler) {
        // The levels' geometry once, then bare bilinear lookups: the probes' coordinates
        // eight at a time ([`simd::RepeatLevel::corners8`]), then each probe's texels and
        // lerps in probe order, as the scalar path adds them, so the same bits. (In line
        // here: as a function of its own, the sRGB table's pointer was spilled in the inner
        // loop, 3 % more instructions in an aniso16 frame.)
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
    sample_probes_scalar(texture, f, sampler, &levels, probes)
}

/// The probes' lookups one by one, each an isotropic lookup in `levels`
/// ([`LevelChoice::sample`]), summed in probe order: the readable reference that the
/// eight-probe path of [`sample_probes`] is tested against bit for bit, and the path for
/// any other filter or address mode.
#[inline(always)]
pub(super) fn sample_probes_scalar<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    levels: &LevelChoice,
    probes: &AnisotropicProbes,
) -> Sample {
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
    #[inline(always)]
    pub fn count(&self) -> usize {
        self.count
    }

    /// Probe `i`'s position in uv: `center + major * ((i + 1) / (count + 1) - 1/2)`.
    #[inline(always)]
    pub fn position(&self, i: usize) -> Vec2 {
        self.center + self.major * PROBE_OFFSETS[self.count][i]
    }

    /// The probe positions in uv, in order.
    #[inline(always)]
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
#[inline(always)]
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
        lambda: lod::level_of_detail(rho, sampler),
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
pub(super) fn sample_quad_anisotropic<F: TexelRead>(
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
    let setups = per_lane!(|l| probes_from_lengths(sampler, &footprints[l], px[l], py[l]));
    // Unused lanes' rho is replaced by 1, off log2's slow path.
    let rho = per_lane!(|l| {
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
#[inline(always)]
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
