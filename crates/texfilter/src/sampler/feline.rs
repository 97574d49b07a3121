//! Feline, "Fast Elliptical Lines for Anisotropic Texture Mapping" (McCormack, Perry, Farkas
//! and Jouppi 1999), the lecture's "line of blobs": the pixel is a Gaussian disc, which maps
//! to an ellipse in texture space; a line of isotropic probes along the ellipse's major
//! axis, each filtering the minor axis, approximates it.
//!
//! - The ellipse: the footprint Jacobian's singular values sigma_major >= sigma_minor and
//!   left singular vectors (`ellipse.rs`), its true axes whatever the camera's roll.
//! - The eccentricity is clamped by enlarging the minor axis, so that `anisotropy_clamp`
//!   (N, at most 16) probes spaced by at most m cover the line below:
//!   m = max(sigma_minor, 2 sigma_major / (N + 1)) (M / m at most (N + 1) / 2, within the
//!   clamp N); M = sigma_major. (Clamping M / m to N instead leaves probes up to 2 m apart
//!   at the clamp, a comb; measured, 256x256 against the 512 spp Gaussian reference, PSNR
//!   over covered pixels: grazing plane 25.48 -> 25.51 dB, rotated plane 25.21 -> 25.25.)
//! - Each probe is an isotropic (trilinear) lookup at lambda = log2(m) + bias, clamped as
//!   every filter's: a trilinear lookup's kernel has a standard deviation of about m / 2
//!   texels, the pixel's sigma (1/2 pixel) across the minor axis.
//! - n = ceil(2 M / m - 1) probes (at most N), evenly spaced on the segment of the major
//!   axis where a disc of radius m fits in the ellipse, |d| <= M - m: probe spacing
//!   2 (M - m) / (n - 1), at most m (overlapping probes, the paper's choice). One probe
//!   where M = m.
//! - Probe i at distance d_i from the centre weighs exp(-d_i^2 / (2 s^2)), s = sigma M
//!   texels with sigma the reference pixel filter's (`PixelFilter::GAUSSIAN_SIGMA`): the
//!   pixel's Gaussian along the major axis. The weights are normalized.
//!
//! Measured (same setting): the trilinear probes are sharper across the minor axis than the
//! pixel and alias on the checker planes; `lod_bias` +1 lifts feline16 from 25.5 to 36.1 dB
//! on the grazing plane (+0.5: 32.1, +1.5: 26.5), from 25.3 to 35.3 dB on the rotated
//! plane and from 26.8 to 37.0 dB in the tunnel (128x128, 256 spp). The default bias stays
//! 0: on photographs +1 costs far more than it gains on checkers (`bench/mesa/quality.sh`,
//! 256x256, `--color linear`: +1 moves the astronaut photograph from 38.7 to 31.7 dB and
//! the brick photograph from 45.1 to 33.6, the checker planes up by 7 to 8 dB).
//!
//! Lane by lane in a quad (the probes' count and weights differ lane by lane), after the
//! four lanes' ellipses and levels of detail are worked out side by side
//! ([`footprint_ellipses4`], `lod::log2_lanes`: the same bits). Within a lookup, where the
//! levels are filtered bilinearly in a power-of-two texture under `Repeat`, the probes'
//! coordinates eight at a time as the anisotropic filter's, tested bit for bit against the
//! probe-by-probe loop ([`sample_feline_scalar`]).

use glam::{Vec2, Vec4};
use wide::{f32x8, CmpLt};

use super::descriptor::{FilterMode, Footprint, Sample, SamplerDescriptor, NO_SAMPLE};
use super::ellipse::{footprint_ellipse, footprint_ellipses4, FootprintEllipse};
use super::format::TexelRead;
use super::isotropic::LevelChoice;
use super::{exp, lod, simd};
use crate::lanes::lanes_in;
use crate::pixel_filter::PixelFilter;
use crate::texture::Texture;

/// Most probes of a lookup (`anisotropy_clamp` is at most 16).
const MAX_PROBES: usize = 16;
// The probes are worked out and read eight at a time.
const _: () = assert!(MAX_PROBES % 8 == 0);
// The weights' exponentials, one per pair of probes, are worked out eight at once.
const _: () = assert!(MAX_PROBES.div_ceil(2) <= 8);

/// Feline lookup: the Gaussian-weighted isotropic lookups at the probes of
/// [`feline_probes`], all in the levels that lambda chooses.
#[inline(always)]
pub(super) fn sample_feline<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    footprint: &Footprint,
) -> Sample {
    sample_feline_probes(
        texture,
        f,
        sampler,
        &feline_probes(texture, sampler, footprint),
    )
}

/// Feline lookups of a quad's lanes in `mask` (the others [`NO_SAMPLE`]), each exactly
/// [`sample_feline`]: every lane's probes first, then every lane's texels. Why: a lane's
/// setup (ellipse, probe count, weights) is one long chain of divisions, square roots and
/// exponentials that its own texel loop waits on; four chains side by side, the core
/// overlaps them instead of running one at a time between texel loops.
#[inline(always)]
pub(super) fn sample_quad_feline<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    footprints: &[Footprint; 4],
    mask: u8,
) -> [Sample; 4] {
    let size = texel_size(texture);
    let ellipses = footprint_ellipses4(
        footprints.each_ref().map(|fp| fp.duv_dx * size),
        footprints.each_ref().map(|fp| fp.duv_dy * size),
    );
    // The level of detail as `lod::level_of_detail`, the four logarithms at once.
    let small = ellipses.each_ref().map(|e| clamped_minor(e, sampler));
    let log2_small = lod::log2_lanes(small);
    let mut probes = [None; 4];
    for l in lanes_in(mask) {
        let lambda = lod::bias_and_clamp(log2_small[l], sampler);
        let (fp, e) = (&footprints[l], &ellipses[l]);
        probes[l] = Some(probes_of_ellipse(size, sampler, fp, e, small[l], lambda));
    }
    // (Over the options, not `lanes_in` again: 0.8 % fewer instructions a feline16 frame.)
    let mut out = [NO_SAMPLE; 4];
    for (o, p) in out.iter_mut().zip(&probes) {
        if let Some(p) = p {
            *o = sample_feline_probes(texture, f, sampler, p);
        }
    }
    out
}

/// The lookup at `probes` (see [`sample_feline`]).
#[inline(always)]
fn sample_feline_probes<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    probes: &FelineProbes,
) -> Sample {
    let levels = LevelChoice::new(texture, sampler, probes.lambda);
    if probes.count == 1 {
        // Exactly the isotropic lookup at lambda.
        return levels.sample(texture, f, sampler, probes.position(0));
    }
    if levels.filter == FilterMode::Linear && simd::applies(texture, sampler) {
        return sample_feline_eight(texture, f, &levels, probes);
    }
    sample_feline_scalar(texture, f, sampler, &levels, probes)
}

/// The weighted probes with their coordinates eight at a time (bilinear levels, a
/// power-of-two texture, `Repeat`), each probe's texels and lerps in probe order as
/// [`sample_feline_scalar`] adds them: the same bits.
#[inline(always)]
fn sample_feline_eight<F: TexelRead>(
    texture: &Texture,
    f: F,
    levels: &LevelChoice,
    probes: &FelineProbes,
) -> Sample {
    let hi = simd::RepeatLevel::new(texture.level(levels.hi));
    let lo = simd::RepeatLevel::new(texture.level(levels.lo));
    let mut color = Vec4::ZERO;
    for chunk in 0..probes.count.div_ceil(8) {
        let n = (probes.count - 8 * chunk).min(8);
        // Probe i at center + direction * offset i, as `FelineProbes::position` (offsets
        // past the count are zero).
        let eight = &probes.offsets[8 * chunk..8 * chunk + 8];
        let offset = f32x8::from(<[f32; 8]>::try_from(eight).expect("eight"));
        let u = f32x8::splat(probes.center.x) + f32x8::splat(probes.direction.x) * offset;
        let v = f32x8::splat(probes.center.y) + f32x8::splat(probes.direction.y) * offset;
        let c_hi = hi.corners8(u, v);
        if levels.blends() {
            let c_lo = lo.corners8(u, v);
            // Vec4::lerp's arithmetic, its 1 - delta worked out once.
            let (delta, one_delta) = (levels.delta, 1.0 - levels.delta);
            for k in 0..n {
                let (a, b) = (hi.bilinear_at(f, &c_hi, k), lo.bilinear_at(f, &c_lo, k));
                color += (a * one_delta + b * delta) * probes.weights[8 * chunk + k];
            }
        } else {
            for k in 0..n {
                color += hi.bilinear_at(f, &c_hi, k) * probes.weights[8 * chunk + k];
            }
        }
    }
    let per_probe = if levels.blends() { 8 } else { 4 };
    Sample {
        color,
        texels: per_probe * probes.count as u32,
        lod: levels.lod,
    }
}

/// The weighted probes one by one, each an isotropic lookup in `levels`, summed in probe
/// order: the readable reference of [`sample_feline_eight`] and the path for any other
/// filter, texture or address mode.
#[inline(always)]
pub(super) fn sample_feline_scalar<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    levels: &LevelChoice,
    probes: &FelineProbes,
) -> Sample {
    let mut color = Vec4::ZERO;
    let mut texels = 0;
    for i in 0..probes.count {
        let s = levels.sample(texture, f, sampler, probes.position(i));
        color += s.color * probes.weights[i];
        texels += s.texels;
    }
    Sample {
        color,
        texels,
        lod: levels.lod,
    }
}

/// Where a Feline lookup looks, with which weights, at which level of detail.
#[derive(Clone, Copy, Debug)]
pub struct FelineProbes {
    center: Vec2,
    /// The major axis's unit direction in uv per texel (the direction divided by the
    /// texture's size), so that probe i lies at `center + direction * offsets[i]`.
    direction: Vec2,
    count: usize,
    /// Distance of each probe from the centre along the major axis, in level-0 texels
    /// (zero past the count).
    offsets: [f32; MAX_PROBES],
    /// Normalized weights.
    weights: [f32; MAX_PROBES],
    /// The ellipse's semi-major axis M in level-0 texels.
    pub sigma_major: f32,
    /// The ellipse's semi-minor axis m in level-0 texels, after the eccentricity clamp.
    pub sigma_minor: f32,
    /// lambda = log2(m), biased and clamped.
    pub lambda: f32,
}

impl FelineProbes {
    /// How many probes there are.
    #[inline(always)]
    pub fn count(&self) -> usize {
        self.count
    }

    /// Probe `i`'s position in uv.
    #[inline(always)]
    pub fn position(&self, i: usize) -> Vec2 {
        self.center + self.direction * self.offsets[i]
    }

    /// Probe `i`'s distance from the centre along the major axis, in level-0 texels.
    #[inline(always)]
    pub fn offset(&self, i: usize) -> f32 {
        self.offsets[i]
    }

    /// Probe `i`'s normalized weight.
    #[inline(always)]
    pub fn weight(&self, i: usize) -> f32 {
        self.weights[i]
    }
}

/// The probes of a Feline lookup (the module's page gives the formulas).
///
/// ```
/// use glam::Vec2;
/// use texfilter::sampler::{feline_probes, Filter, Footprint};
/// use texfilter::texture::Texture;
/// let tex = Texture::checker_default(); // 512 x 512
/// // 8 by 2 texels: M / m = 4, 2 * 4 - 1 = 7 probes 2 texels apart at level 1.
/// let fp = Footprint { uv: Vec2::splat(0.5), duv_dx: Vec2::new(8.0 / 512.0, 0.0), duv_dy: Vec2::new(0.0, 2.0 / 512.0) };
/// let p = feline_probes(&tex, &Filter::Feline(16).sampler(), &fp);
/// assert_eq!(p.count(), 7);
/// assert!((p.lambda - 1.0).abs() < 1e-6);
/// assert!((p.offset(1) - p.offset(0) - 2.0).abs() < 1e-5);
/// let total: f32 = (0..7).map(|i| p.weight(i)).sum();
/// assert!((total - 1.0).abs() < 1e-6);
/// ```
#[inline(always)]
pub fn feline_probes(
    texture: &Texture,
    sampler: &SamplerDescriptor,
    footprint: &Footprint,
) -> FelineProbes {
    let size = texel_size(texture);
    let e = footprint_ellipse(footprint.duv_dx * size, footprint.duv_dy * size);
    let small = clamped_minor(&e, sampler);
    let lambda = lod::level_of_detail(small, sampler);
    probes_of_ellipse(size, sampler, footprint, &e, small, lambda)
}

/// N: the most probes a lookup takes (`anisotropy_clamp`, within 1..=16).
#[inline(always)]
fn probe_limit(sampler: &SamplerDescriptor) -> u16 {
    sampler.anisotropy_clamp.clamp(1, MAX_PROBES as u16)
}

/// The semi-minor axis m after the eccentricity clamp: M / m at most (N + 1) / 2 (NaN
/// stays NaN: f32::max of two NaNs).
#[inline(always)]
fn clamped_minor(e: &FootprintEllipse, sampler: &SamplerDescriptor) -> f32 {
    let max = probe_limit(sampler);
    e.sigma_minor.max(2.0 * e.sigma_major / (max as f32 + 1.0))
}

/// Level 0's size in texels: the scale from uv to texels.
#[inline(always)]
fn texel_size(texture: &Texture) -> Vec2 {
    Vec2::new(texture.width() as f32, texture.height() as f32)
}

/// [`feline_probes`] once the footprint's ellipse `e` (in level-0 texels of a texture of
/// `size`, [`texel_size`]), its clamped minor axis `small` ([`clamped_minor`]) and `lambda`
/// (the level of detail of `small`) are known.
#[inline(always)]
fn probes_of_ellipse(
    size: Vec2,
    sampler: &SamplerDescriptor,
    footprint: &Footprint,
    e: &FootprintEllipse,
    small: f32,
    lambda: f32,
) -> FelineProbes {
    let max = probe_limit(sampler);
    let big = e.sigma_major;
    let mut probes = FelineProbes {
        center: footprint.uv,
        direction: e.major / size,
        count: 1,
        offsets: [0.0; MAX_PROBES],
        weights: [0.0; MAX_PROBES],
        sigma_major: big,
        sigma_minor: small,
        lambda,
    };
    probes.weights[0] = 1.0;
    if !(big.is_finite() && small > 0.0 && big > small) {
        // Isotropic, degenerate or not finite: one probe at the centre.
        return probes;
    }
    let ratio = big / small;
    let n = (2.0 * ratio - 1.0).ceil().clamp(1.0, max as f32) as usize;
    if n == 1 {
        return probes;
    }
    // Probe i at d_i = h (2i - (n - 1)) / (n - 1), h = M - m; in units of the Gaussian's
    // s = sigma M: d_i / s = (2i - (n - 1)) / (n - 1) * (1 - m / M) / sigma (no squares of
    // huge axes).
    let sigma = PixelFilter::GAUSSIAN_SIGMA;
    let s = sigma * big;
    let h_over_s = (1.0 - small / big) / sigma;
    // Eight probes at a time, each lane the scalar arithmetic (so the same bits), probes
    // from n on zero: stored as whole vectors, so that the vector loads of
    // [`sample_feline_eight`] read them back without waiting (one load of eight floats
    // from eight scalar stores stalls until they retire).
    let mut t = [0.0f32; MAX_PROBES];
    let last = f32x8::splat((n - 1) as f32);
    for (k, (t8, offsets)) in t
        .chunks_exact_mut(8)
        .zip(probes.offsets.chunks_exact_mut(8))
        .enumerate()
    {
        let i =
            f32x8::from([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]) + f32x8::splat(8.0 * k as f32);
        let ti = (f32x8::splat(2.0) * i - last) / last * f32x8::splat(h_over_s);
        let ti = i.cmp_lt(f32x8::splat(n as f32)).blend(ti, f32x8::ZERO);
        t8.copy_from_slice(&ti.to_array());
        offsets.copy_from_slice(&(ti * f32x8::splat(s)).to_array());
    }
    // Probe n - 1 - i's t is exactly -t_i (the same integers negated, then the same division
    // and product), so its weight is probe i's: half the exponentials (they were 14 % of a
    // feline16 frame), at most eight, worked out at once (`exp::exp8`: `f32::exp`'s bits;
    // one call each were 7 % of a feline16 frame). -t t / 2 as the scalar `-0.5 * t * t`.
    let half = n.div_ceil(2);
    let t8 = f32x8::from(<[f32; 8]>::try_from(&t[..8]).expect("eight"));
    let w8 = exp::exp8((f32x8::splat(-0.5) * t8 * t8).to_array());
    for (i, &w) in w8[..half].iter().enumerate() {
        probes.weights[i] = w;
        probes.weights[n - 1 - i] = w;
    }
    let sum = probes.weights[..n].iter().fold(0.0f32, |sum, &w| sum + w);
    // Divided eight at a time (a division is correctly rounded in either form, so the same
    // bits; the zeros past n stay zero).
    for w in probes.weights.chunks_exact_mut(8) {
        let w8 = f32x8::from(<[f32; 8]>::try_from(&*w).expect("eight")) / f32x8::splat(sum);
        w.copy_from_slice(&w8.to_array());
    }
    probes.count = n;
    probes
}
