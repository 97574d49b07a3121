//! Elliptical weighted average (Greene and Heckbert 1986; Heckbert's 1989 thesis), as
//! pbrt-v4 does it: Gaussian weights over the texture-space ellipse that a round pixel
//! footprint maps to.
//!
//! Two kernels ([`EwaKernel`]): pbrt's, over the ellipse of the derivative vectors (the
//! pixel as a disc of radius 1), and the reference's own pixel filter
//! ([`PixelFilter::Gaussian`]), over the footprint's true ellipse (the Jacobian's singular
//! values, `ellipse.rs`) scaled to the filter's radius.
//!
//! Steps: order the axes; clamp the eccentricity to `anisotropy_clamp` by enlarging the
//! minor axis (blur rather than alias, and bounded work); choose the level from the minor
//! axis; filter two levels and blend. Within a level the ellipse gets +1 texel of
//! reconstruction filter on both axes, so it never falls between texel centres.
//!
//! The texel loop (`ewa/walk.rs`, and `ewa/walk_avx2.rs` in AVX2) tests eight texels at a
//! time over a box sheared along the ellipse; both levels' geometry is worked out before
//! either walk. Its readable reference, one texel at a time in the same order, is
//! `ewa_sums_scalar` (built for the tests, which compare the walks to it bit for bit); a
//! quad's lanes ([`sample_quad_ewa`]) are tested against single lookups ([`sample_ewa`])
//! the same way.

use std::sync::LazyLock;

use glam::{Vec2, Vec4};

mod walk;
#[cfg(target_arch = "x86_64")]
mod walk_avx2;

use super::descriptor::{EwaKernel, FilterMode, Footprint, Sample, SamplerDescriptor, NO_SAMPLE};
use super::ellipse::footprint_ellipse;
use super::format::TexelRead;
use super::level;
use crate::lanes::lanes_in;
use crate::pixel_filter::PixelFilter;
use crate::texture::{Level, Texture};
#[cfg(test)]
pub(super) use walk::weights;
pub(super) use walk::{ellipse, Ellipse, EwaSums};
use walk::{AddressedTexels, RepeatTexels, Walk, WEIGHT_TABLE_SIZE};

/// The Gaussian kernel's level offset: its level is log2 of the true minor axis, minus half a
/// level, plus `lod_bias`. Chosen from the curves of quality against cost (256x256,
/// `--color linear`, PSNR over covered pixels against the 512 spp Gaussian reference,
/// `bench/mesa/quality.sh`): from offset 0 to -0.5 the two photographs gain 3.3 and 6.0 dB
/// (the pyramid's box blur is the larger error for them) and the checker scenes lose 0.5 to
/// 0.7 dB, for 1.7 times the texels; -1 gains little more (1 dB on one photograph, -0.4 on the
/// other) for another 1.7 times. docs/design.md gives the table.
pub const PIXEL_GAUSSIAN_LEVEL_OFFSET: f32 = -0.5;

/// Gaussian falloff exp(-alpha r^2): alpha 2 makes the pixel-space standard deviation 1/2
/// pixel, the same shape as the `gaussian` pixel filter of the reference.
const ALPHA: f32 = 2.0;

/// exp(-alpha r^2) - exp(-alpha), sampled over r^2 in [0, 1): zero at the ellipse's edge.
static WEIGHTS: LazyLock<[f32; WEIGHT_TABLE_SIZE]> = LazyLock::new(|| {
    std::array::from_fn(|i| {
        let r2 = i as f32 / (WEIGHT_TABLE_SIZE - 1) as f32;
        (-ALPHA * r2).exp() - (-ALPHA).exp()
    })
});

/// The reference's pixel filter over r^2 in [0, 1) of an ellipse scaled to its radius R:
/// the weight at R r pixels from the centre, exp(-R^2 r^2 / (2 sigma^2)) - exp(-R^2 /
/// (2 sigma^2)) (alpha = R^2 / (2 sigma^2) = 4.5), exactly `PixelFilter::weight_1d`.
static PIXEL_GAUSSIAN_WEIGHTS: LazyLock<[f32; WEIGHT_TABLE_SIZE]> = LazyLock::new(|| {
    std::array::from_fn(|i| {
        let r2 = i as f32 / (WEIGHT_TABLE_SIZE - 1) as f32;
        PixelFilter::Gaussian.weight_1d(PixelFilter::GAUSSIAN_RADIUS * r2.sqrt())
    })
});

/// A kernel's weight table, how much its ellipse is scaled from the footprint's (radius 1
/// pixel) to the kernel's support, and the offset of its level from log2 of the minor axis.
#[derive(Clone, Copy)]
pub(super) struct Kernel {
    table: &'static [f32; WEIGHT_TABLE_SIZE],
    scale: f32,
    level_offset: f32,
}

impl Kernel {
    /// The kernel of `kind`.
    #[inline(always)]
    pub(super) fn of(kind: EwaKernel) -> Kernel {
        match kind {
            EwaKernel::Pbrt => Kernel {
                table: &WEIGHTS,
                scale: 1.0,
                level_offset: 0.0,
            },
            EwaKernel::PixelGaussian => Kernel {
                table: &PIXEL_GAUSSIAN_WEIGHTS,
                scale: PixelFilter::GAUSSIAN_RADIUS,
                level_offset: PIXEL_GAUSSIAN_LEVEL_OFFSET,
            },
        }
    }
}

/// EWA lookup; magnification (the major axis within one texel) falls back to the sampler's
/// magnification filter.
#[inline(always)]
pub(super) fn sample_ewa<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    fp: &Footprint,
) -> Sample {
    prepare(texture, sampler, fp).sample(texture, f, sampler, fp.uv)
}

/// [`sample_ewa`] for the lanes of a quad set in `mask` (the others return a zero sample),
/// bit for bit: every lane's level geometry is worked out before any walk, so that the
/// chains of divisions and square roots of the (up to) eight walks overlap.
#[inline(always)]
pub(super) fn sample_quad_ewa<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    footprints: &[Footprint; 4],
    mask: u8,
) -> [Sample; 4] {
    // (Loops, not closures, here and below: a closure is a function of its own, and one
    // left out of line would be compiled without the v3 features: see `crate::cpu`.)
    let mut prepared: [Option<Prepared>; 4] = [None, None, None, None];
    for l in lanes_in(mask) {
        prepared[l] = Some(prepare(texture, sampler, &footprints[l]));
    }
    let mut out = [NO_SAMPLE; 4];
    for (l, p) in prepared.iter().enumerate() {
        if let Some(p) = p {
            out[l] = p.sample(texture, f, sampler, footprints[l].uv);
        }
    }
    out
}

/// An EWA lookup before its texel walks.
enum Prepared {
    /// The major axis within one texel: the magnification filter.
    Magnify,
    /// The finer level's walk, and the coarser one's if it is blended in.
    Walks {
        hi: (usize, LevelWalk),
        lo: Option<(usize, LevelWalk)>,
        delta: f32,
        lod: f32,
    },
}

/// The axes, levels and level geometry of an EWA lookup.
#[inline(always)]
fn prepare(texture: &Texture, sampler: &SamplerDescriptor, fp: &Footprint) -> Prepared {
    let size = Vec2::new(texture.width() as f32, texture.height() as f32);
    let max_aniso = sampler.anisotropy_clamp.max(1) as f32;
    let kernel = Kernel::of(sampler.ewa_kernel);
    let (major, minor, minor_len) = match sampler.ewa_kernel {
        EwaKernel::Pbrt => {
            // Compute the ellipse axes in level-0 texels, major first.
            let (mut major, mut minor) = (fp.duv_dx * size, fp.duv_dy * size);
            if major.length_squared() < minor.length_squared() {
                std::mem::swap(&mut major, &mut minor);
            }
            let major_len = major.length();
            let mut minor_len = minor.length();
            if major_len.is_nan() || major_len <= 1.0 || major_len.is_infinite() {
                return Prepared::Magnify;
            }
            // Clamp the eccentricity: enlarge the minor axis (a zero minor axis becomes
            // major/max).
            if minor_len * max_aniso < major_len {
                let target = major_len / max_aniso;
                minor = if minor_len > 0.0 {
                    minor * (target / minor_len)
                } else {
                    major.perp().normalize() * target
                };
                minor_len = target;
            }
            (major, minor, minor_len)
        }
        EwaKernel::PixelGaussian => {
            // The true axes: the Jacobian's singular values and directions.
            let e = footprint_ellipse(fp.duv_dx * size, fp.duv_dy * size);
            let major_len = e.sigma_major;
            if major_len.is_nan() || major_len <= 1.0 || major_len.is_infinite() {
                return Prepared::Magnify;
            }
            // Clamp the eccentricity: enlarge the minor axis.
            let minor_len = e.sigma_minor.max(major_len / max_aniso);
            (e.major * major_len, e.minor * minor_len, minor_len)
        }
    };
    // Choose the level from the minor axis, then filter two levels and blend.
    let lod = super::lod::bias_and_clamp(minor_len.log2() + kernel.level_offset, sampler).max(0.0);
    let last = texture.level_count() - 1;
    let (hi, lo, delta) = super::lod::linear_levels(lod, last);
    // Both levels' geometry first: two independent chains of divisions and square roots
    // the core can overlap, rather than one exposed before each level's walk.
    let (major_uv, minor_uv) = (major / size, minor / size);
    // (Two calls, not a closure: see `sample_quad_ewa`.)
    let walk_hi = LevelWalk::new(
        texture.level(hi),
        sampler,
        kernel,
        fp.uv,
        major_uv,
        minor_uv,
    );
    let blends = !(delta == 0.0 || hi == lo);
    let lo = if blends {
        let walk_lo = LevelWalk::new(
            texture.level(lo),
            sampler,
            kernel,
            fp.uv,
            major_uv,
            minor_uv,
        );
        Some((lo, walk_lo))
    } else {
        None
    };
    let hi = (hi, walk_hi);
    Prepared::Walks {
        hi,
        lo,
        delta,
        lod: if blends { lod } else { lod.min(last as f32) },
    }
}

impl Prepared {
    /// The lookup at `uv`: the walks, normalized and blended.
    #[inline(always)]
    fn sample<F: TexelRead>(
        &self,
        texture: &Texture,
        f: F,
        sampler: &SamplerDescriptor,
        uv: Vec2,
    ) -> Sample {
        let Prepared::Walks { hi, lo, delta, lod } = self else {
            let (color, texels) =
                level::filter(texture.level(0), f, sampler, sampler.mag_filter, uv);
            return Sample {
                color,
                texels,
                lod: 0.0,
            };
        };
        let (c_hi, n_hi) = hi.1.color(texture.level(hi.0), f, sampler, uv);
        let Some((lo, walk_lo)) = lo else {
            return Sample {
                color: c_hi,
                texels: n_hi,
                lod: *lod,
            };
        };
        let (c_lo, n_lo) = walk_lo.color(texture.level(*lo), f, sampler, uv);
        Sample {
            color: c_hi.lerp(c_lo, *delta),
            texels: n_hi + n_lo,
            lod: *lod,
        }
    }
}

/// Every texel centre inside the ellipse, weighted by the Gaussian table (for tests).
#[cfg(test)]
pub(super) fn ewa_sums<F: TexelRead>(
    l: &Level,
    f: F,
    sampler: &SamplerDescriptor,
    uv: Vec2,
    major_uv: Vec2,
    minor_uv: Vec2,
) -> EwaSums {
    let kernel = Kernel::of(EwaKernel::Pbrt);
    LevelWalk::new(l, sampler, kernel, uv, major_uv, minor_uv).sums(l, f, sampler)
}

/// [`ewa_sums`] one texel at a time: the readable reference that the eight-lane walks
/// ([`Walk::sums`], and `walk_avx2.rs` where the CPU has AVX2) are tested against bit for
/// bit (`tests/ewa.rs`). Texel j of the sheared box (row-major, past its end up to a
/// multiple of eight) is the walk's lane j % 8; each
/// lane sums its own texels in order, and the eight lanes' sums are added pairwise as
/// `simd::sum_lanes` adds them. (Texel coordinates must fit in i32: `as` saturates where the
/// walk wraps or clamps.)
#[cfg(test)]
pub(super) fn ewa_sums_scalar<F: TexelRead>(
    l: &Level,
    f: F,
    sampler: &SamplerDescriptor,
    uv: Vec2,
    major_uv: Vec2,
    minor_uv: Vec2,
) -> EwaSums {
    ewa_sums_scalar_with(l, f, sampler, EwaKernel::Pbrt, uv, major_uv, minor_uv)
}

/// [`ewa_sums`] with `kernel`'s table and scale, eight lanes at a time (for tests).
#[cfg(test)]
pub(super) fn ewa_sums_with<F: TexelRead>(
    l: &Level,
    f: F,
    sampler: &SamplerDescriptor,
    kernel: EwaKernel,
    uv: Vec2,
    major_uv: Vec2,
    minor_uv: Vec2,
) -> EwaSums {
    LevelWalk::new(l, sampler, Kernel::of(kernel), uv, major_uv, minor_uv).sums(l, f, sampler)
}

/// [`ewa_sums_scalar`] with `kernel`'s table and scale (for tests).
#[cfg(test)]
pub(super) fn ewa_sums_scalar_with<F: TexelRead>(
    l: &Level,
    f: F,
    sampler: &SamplerDescriptor,
    kernel: EwaKernel,
    uv: Vec2,
    major_uv: Vec2,
    minor_uv: Vec2,
) -> EwaSums {
    let LevelWalk { st, e, walk, table } =
        LevelWalk::new(l, sampler, Kernel::of(kernel), uv, major_uv, minor_uv);
    let (mut weighted, mut weight_sum, mut texels) = ([Vec4::ZERO; 8], [0.0f32; 8], 0u32);
    let columns = walk.columns as i64;
    let total = walk.rows as i64 * columns;
    let left = st.x - e.half_chord;
    for j in 0..(total + 7) / 8 * 8 {
        let (row, column) = ((j / columns) as f32, (j % columns) as f32);
        // Row t's chord starts at the first column right of its centre minus the half chord.
        let t = walk.t0 as f32 + row;
        let tt = t - st.y;
        let s = (left - e.shear * tt).ceil() + column;
        let ss = s - st.x;
        let r2 = e.a * ss * ss + e.b * tt * ss + e.c * tt * tt;
        if r2 < 1.0 {
            let i = ((r2 * WEIGHT_TABLE_SIZE as f32) as i32).clamp(0, WEIGHT_TABLE_SIZE as i32 - 1);
            let w = table[i as usize];
            let texel = level::fetch_raw(l, f, sampler, s as i32, t as i32);
            let lane = (j % 8) as usize;
            weighted[lane] += Vec4::splat(w) * texel;
            weight_sum[lane] += w;
            texels += 1;
        }
    }
    let pairwise = |x: [Vec4; 8]| ((x[0] + x[1]) + (x[2] + x[3])) + ((x[4] + x[5]) + (x[6] + x[7]));
    let x = weight_sum;
    EwaSums {
        weighted: pairwise(weighted),
        weight_sum: ((x[0] + x[1]) + (x[2] + x[3])) + ((x[4] + x[5]) + (x[6] + x[7])),
        texels,
    }
}

/// One level's EWA: the lookup position in the level's texels, its ellipse and the walk.
struct LevelWalk {
    st: Vec2,
    e: Ellipse,
    walk: Walk,
    table: &'static [f32; WEIGHT_TABLE_SIZE],
}

impl LevelWalk {
    /// The geometry at level `l` of a lookup at `uv` with the given axes (in uv).
    #[inline(always)]
    fn new(
        l: &Level,
        sampler: &SamplerDescriptor,
        kernel: Kernel,
        uv: Vec2,
        major_uv: Vec2,
        minor_uv: Vec2,
    ) -> Self {
        let res = Vec2::new(l.width() as f32, l.height() as f32);
        // Texel centres at integer coordinates.
        let st = uv * res - Vec2::splat(0.5);
        let (mut axis0, mut axis1) = (major_uv * res, minor_uv * res);
        // Bound the work where the level was clamped (the top of the pyramid,
        // lod_max_clamp): after the eccentricity clamp the major axis spans at most
        // 2 * anisotropy_clamp texels at the level chosen from the minor axis, and 2^-b
        // times that at a level b finer (b = the kernel's level offset + lod_bias < 0);
        // cap the axes just above that, following b up to one level finer. (The axes of the
        // footprint's pixel of radius 1; the kernel's scale to its own radius comes after.)
        // A cap that ignored b clipped the kernel of the finer levels where the eccentricity
        // clamp holds, at the horizon, and aliased there.
        let finer = (-(kernel.level_offset + sampler.lod_bias)).clamp(0.0, 1.0);
        let cap = (2.0 * sampler.anisotropy_clamp.max(1) as f32 + 1.0) * finer.exp2();
        let longest = axis0.length().max(axis1.length());
        if longest > cap {
            axis0 *= cap / longest;
            axis1 *= cap / longest;
        }
        if kernel.scale != 1.0 {
            axis0 *= kernel.scale;
            axis1 *= kernel.scale;
        }
        let e = ellipse(axis0, axis1);
        LevelWalk {
            st,
            e,
            walk: Walk::new(&e, st),
            table: kernel.table,
        }
    }

    /// The normalized weighted average and the texels fetched.
    #[inline(always)]
    fn color<F: TexelRead>(
        &self,
        l: &Level,
        f: F,
        sampler: &SamplerDescriptor,
        uv: Vec2,
    ) -> (Vec4, u32) {
        let sums = self.sums(l, f, sampler);
        if sums.weight_sum > 0.0 {
            (sums.weighted / sums.weight_sum, sums.texels)
        } else {
            // Unreachable for finite input (a radius >= 1 ellipse holds a texel centre);
            // kept so that non-finite footprints return a value instead of NaN.
            let (c, n) = level::filter(l, f, sampler, FilterMode::Linear, uv);
            (c, sums.texels + n)
        }
    }

    /// The walk's sums.
    #[inline(always)]
    fn sums<F: TexelRead>(&self, l: &Level, f: F, sampler: &SamplerDescriptor) -> EwaSums {
        let (e, st, walk) = (&self.e, self.st, &self.walk);
        let table = self.table;
        // Power-of-two repeat (the common case) wraps with masks; other modes per texel.
        if super::simd::applies_to_level(l, sampler) {
            #[cfg(target_arch = "x86_64")]
            if let Some(decode) = f.rgba8_decode() {
                if crate::cpu::has_v3() {
                    // SAFETY: the CPU has AVX2 (has_v3); the level is a power-of-two RGBA8
                    // level (`applies_to_level`, and the reader's format is the level's).
                    return unsafe { walk_avx2::repeat_rgba8_sums(walk, e, st, table, l, decode) };
                }
            }
            let texels = RepeatTexels::new(l, f);
            walk.sums(e, st, table, texels)
        } else {
            walk.sums(e, st, table, AddressedTexels { l, f, sampler })
        }
    }
}

/// The weight table (for tests).
#[cfg(test)]
pub(super) fn weight_table() -> &'static [f32; WEIGHT_TABLE_SIZE] {
    &WEIGHTS
}

/// The weight table of `kernel` (for tests).
#[cfg(test)]
pub(super) fn kernel_table(kernel: EwaKernel) -> &'static [f32; WEIGHT_TABLE_SIZE] {
    Kernel::of(kernel).table
}
