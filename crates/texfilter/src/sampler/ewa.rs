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
//! Why this file is long (~630 lines): both kernels share the level geometry, the
//! eight-lane walk and its scalar twin (`ewa_sums_scalar`, which the tests compare it to
//! bit for bit); split, the walk's contract would be read apart from its two callers.
//!
//! The texel loop ([`Walk`]) tests eight texels per instruction (`wide::f32x8`) over a box
//! sheared along the ellipse; both levels' geometry is worked out before either walk. Its
//! readable reference, one texel at a time in the same order, is `ewa_sums_scalar` (built
//! for the tests, which compare the two bit for bit); a quad's lanes
//! ([`sample_quad_ewa`]) are tested against single lookups ([`sample_ewa`]) the same way.

use std::sync::LazyLock;

use glam::{Vec2, Vec4};
use wide::{f32x8, i32x8, CmpGe, CmpLt};

use super::descriptor::{EwaKernel, FilterMode, Footprint, Sample, SamplerDescriptor, NO_SAMPLE};
use super::ellipse::footprint_ellipse;
use super::format::TexelRead;
use super::level;
use crate::lanes::lanes_in;
use crate::pixel_filter::PixelFilter;
use crate::texture::{Level, Texture};

/// The Gaussian kernel's level offset: its level is log2 of the true minor axis, minus half a
/// level, plus `lod_bias`. Chosen from the curves of quality against cost (256x256,
/// `--color linear`, PSNR over covered pixels against the 512 spp Gaussian reference,
/// `bench/mesa/quality.sh`): from offset 0 to -0.5 the two photographs gain 3.3 and 6.0 dB
/// (the pyramid's box blur is the larger error for them) and the checker scenes lose 0.5 to
/// 0.7 dB, for 1.7 times the texels; -1 gains little more (1 dB on one photograph, -0.4 on the
/// other) for another 1.7 times. docs/design.md gives the table.
pub const PIXEL_GAUSSIAN_LEVEL_OFFSET: f32 = -0.5;

/// Entries of the weight table over r^2 in [0, 1).
const WEIGHT_TABLE_SIZE: usize = 128;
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

/// The implicit ellipse A s^2 + B s t + C t^2 < 1 in texel units of one level, for the
/// axes (given in texels) plus one texel of reconstruction filter, and the extents the walk
/// needs.
#[derive(Clone, Copy, Debug)]
pub(super) struct Ellipse {
    pub a: f32,
    pub b: f32,
    pub c: f32,
    /// Half the height of the bounding box, in texels.
    pub half_height: f32,
    /// Half the longest chord along a row; row tt's chord is centred at `-shear * tt`.
    pub half_chord: f32,
    pub shear: f32,
}

#[inline(always)]
pub(super) fn ellipse(axis0: Vec2, axis1: Vec2) -> Ellipse {
    let a = axis0.y * axis0.y + axis1.y * axis1.y + 1.0;
    let b = -2.0 * (axis0.x * axis0.y + axis1.x * axis1.y);
    let c = axis0.x * axis0.x + axis1.x * axis1.x + 1.0;
    let f = a * c - b * b * 0.25;
    let inv_f = 1.0 / f;
    // With A, B, C = a, b, c / f: the bounding box's half height 2 sqrt(A / (4AC - B^2)) is
    // sqrt(a); row tt's chord, A (ss + B tt / 2A)^2 < 1 - (C - B^2 / 4A) tt^2, is centred
    // at ss = -(b / 2a) tt, of half length at most 1 / sqrt(A) = sqrt(f / a). (Both
    // extents widened by a hair, so that rounding cannot drop a row or a column.)
    Ellipse {
        a: a * inv_f,
        b: b * inv_f,
        c: c * inv_f,
        half_height: a.sqrt() + 1e-3,
        half_chord: (f / a).sqrt() + 1e-3,
        shear: b / (2.0 * a),
    }
}

/// Unnormalized sums of one level's EWA loop.
#[derive(Clone, Copy, Debug)]
pub(super) struct EwaSums {
    pub weighted: Vec4,
    pub weight_sum: f32,
    pub texels: u32,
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

/// [`ewa_sums`] one texel at a time: the readable reference that the eight-lane walk
/// ([`Walk::sums`]) is tested against bit for bit (`tests/ewa.rs`). Texel j of the sheared
/// box (row-major, past its end up to a multiple of eight) is the walk's lane j % 8; each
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
            let (x_mask, y_mask) = (
                i32x8::splat(l.width() as i32 - 1),
                i32x8::splat(l.height() as i32 - 1),
            );
            let shift = l.width().trailing_zeros() as i32;
            let texels = RepeatTexels {
                l,
                f,
                x_mask,
                y_mask,
                shift,
            };
            walk.sums(e, st, table, texels)
        } else {
            walk.sums(e, st, table, AddressedTexels { l, f, sampler })
        }
    }
}

/// Where a [`Walk`] reads its texels: the eight at columns `s`, rows `t` (integer-valued
/// floats), raw and SoA, zero in the lanes outside `inside`.
///
/// (A trait, not a closure: a closure is a function of its own, and the walk's was left
/// out of line, compiled without the v3 features: see `crate::cpu`.)
trait WalkTexels {
    fn texels(&self, s: f32x8, t: f32x8, inside: f32x8) -> [f32x8; 4];
}

/// A power-of-two level under `Repeat`: coordinates wrap with masks.
struct RepeatTexels<'a, F> {
    l: &'a Level,
    f: F,
    x_mask: i32x8,
    y_mask: i32x8,
    shift: i32,
}

impl<F: TexelRead> WalkTexels for RepeatTexels<'_, F> {
    #[inline(always)]
    fn texels(&self, s: f32x8, t: f32x8, inside: f32x8) -> [f32x8; 4] {
        // Any integer masks into the level, so no clamp (NaN or huge: i32::MIN).
        let (s, t) = (s.fast_trunc_int(), t.fast_trunc_int());
        let idx = ((t & self.y_mask) << self.shift) | (s & self.x_mask);
        // SAFETY: masked coordinates lie in the level.
        unsafe {
            self.f
                .load8(self.l, idx.to_array().map(|i| i as u32), inside)
        }
    }
}

/// Any level and address modes: texel by texel through the sampler's address modes.
struct AddressedTexels<'a, F> {
    l: &'a Level,
    f: F,
    sampler: &'a SamplerDescriptor,
}

impl<F: TexelRead> WalkTexels for AddressedTexels<'_, F> {
    #[inline(always)]
    fn texels(&self, s: f32x8, t: f32x8, inside: f32x8) -> [f32x8; 4] {
        let (s, t) = (to_column(s).to_array(), to_column(t).to_array());
        let (l, f, sampler) = (self.l, self.f, self.sampler);
        super::format::soa8(inside, |k| level::fetch_raw(l, f, sampler, s[k], t[k]))
    }
}

/// The texels the ellipse may cover, walked eight at a time: the rows of its bounding box,
/// and in each row the columns of the widest chord, centred on the row's chord (a box
/// sheared along the ellipse, so a tilted ellipse wastes few lanes).
///
/// Why eight lanes: one texel at a time spent most of its time on the unpredictable
/// "inside the ellipse?" branch (two mispredictions a row) and on one long chain of
/// additions; eight lanes with the outside ones weighted zero have neither.
struct Walk {
    /// First row, and the number of rows and of columns per row.
    t0: i32,
    rows: i32,
    /// (Row `t`'s first column is `ceil(st.x - e.shear * (t - st.y) - e.half_chord)`.)
    columns: i32,
}

impl Walk {
    fn new(e: &Ellipse, st: Vec2) -> Walk {
        let t0 = (st.y - e.half_height).ceil() as i32;
        let t1 = (st.y + e.half_height).floor() as i32;
        Walk {
            t0,
            rows: (t1 as i64 - t0 as i64 + 1).clamp(0, i32::MAX as i64) as i32,
            // An interval of length 2h holds at most floor(2h) + 1 integers.
            columns: (2.0 * e.half_chord) as i32 + 1,
        }
    }

    /// The weighted sums over the texels inside the ellipse, read from `texels`.
    #[inline(always)]
    fn sums(
        &self,
        e: &Ellipse,
        st: Vec2,
        table: &[f32; WEIGHT_TABLE_SIZE],
        texels: impl WalkTexels,
    ) -> EwaSums {
        // Lane k starts at texel k of the walk (row-major): row k / columns, column
        // k % columns, and steps 8 texels on. Rows and columns are kept in floats (exact
        // for these small integers) so that the path to r2 has no conversions.
        let columns = f32x8::splat(self.columns as f32);
        let k = f32x8::from([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]);
        let mut row = ((k + f32x8::splat(0.5)) / columns).floor();
        let mut column = k - row * columns;
        let step_row = (8.5 / self.columns as f32).floor();
        let (step_row, step_column) = (
            f32x8::splat(step_row),
            f32x8::splat(8.0 - step_row * self.columns as f32),
        );
        let (a, b, c) = (f32x8::splat(e.a), f32x8::splat(e.b), f32x8::splat(e.c));
        let (st_x, st_y) = (f32x8::splat(st.x), f32x8::splat(st.y));
        let shear = f32x8::splat(e.shear);
        let left = f32x8::splat(st.x - e.half_chord);
        let top = f32x8::splat(self.t0 as f32);
        let mut weighted = [f32x8::ZERO; 4];
        let mut weight_sum = f32x8::ZERO;
        let mut count = f32x8::ZERO;
        let total = self.rows as i64 * self.columns as i64;
        for _ in 0..(total + 7) / 8 {
            let t = top + row;
            let tt = t - st_y;
            let s = (left - shear * tt).ceil() + column;
            let ss = s - st_x;
            let r2 = a * ss * ss + b * tt * ss + c * tt * tt;
            // (Lanes past the last row are beyond the box, outside the ellipse up to
            // rounding: tested like the others, and counted if found inside.)
            let inside = r2.cmp_lt(f32x8::ONE);
            let w = weights(table, r2, inside);
            let texel = texels.texels(s, t, inside);
            for (sum, channel) in weighted.iter_mut().zip(texel) {
                *sum += w * channel;
            }
            weight_sum += w;
            count += f32x8::ONE & inside;
            // Step 8 texels on: the column wraps into the next row at most once.
            column += step_column;
            row += step_row;
            let wrapped = column.cmp_ge(columns);
            column -= columns & wrapped;
            row += f32x8::ONE & wrapped;
        }
        EwaSums {
            weighted: super::simd::sum_lanes4(weighted),
            weight_sum: super::simd::sum_lanes(weight_sum),
            // (Exact: at most 2^24 texels a lane.)
            texels: super::simd::sum_lanes(count) as u32,
        }
    }
}

/// Integer-valued texel coordinates to i32, clamped to +-2^30 (far beyond any level, inside
/// i32) so that the conversion is defined for any input, NaN included.
#[inline(always)]
fn to_column(x: f32x8) -> i32x8 {
    const LIMIT: f32 = (1 << 30) as f32;
    x.fast_max(f32x8::splat(-LIMIT))
        .fast_min(f32x8::splat(LIMIT))
        .fast_trunc_int()
}

/// The table's weights at eight squared radii, in the lanes set in `inside`
/// (r2 < 1 there); zero in the others.
#[inline(always)]
pub(super) fn weights(table: &[f32; WEIGHT_TABLE_SIZE], r2: f32x8, inside: f32x8) -> f32x8 {
    // Inside, r2 is in [0, 1) up to rounding. The clamp is not redundant: a sampler that
    // skipped `validate` (anisotropy_clamp in the thousands) leaves axes of 10^4 texels,
    // whose quadric's rounding gives r2 down to about -2 inside.
    let i = (r2 * f32x8::splat(WEIGHT_TABLE_SIZE as f32))
        .fast_trunc_int()
        .max(i32x8::ZERO)
        .min(i32x8::splat(WEIGHT_TABLE_SIZE as i32 - 1));
    #[cfg(target_arch = "x86_64")]
    if crate::cpu::has_v3() {
        // SAFETY: the CPU has AVX2 (has_v3); every lane is clamped to the table (and
        // only the lanes inside are read); the wide and arch vector types have the same
        // size.
        return unsafe {
            use std::arch::x86_64::{__m256, __m256i, _mm256_mask_i32gather_ps, _mm256_setzero_ps};
            let i = std::mem::transmute::<i32x8, __m256i>(i);
            let mask = std::mem::transmute::<f32x8, __m256>(inside);
            std::mem::transmute::<__m256, f32x8>(_mm256_mask_i32gather_ps::<4>(
                _mm256_setzero_ps(),
                table.as_ptr(),
                i,
                mask,
            ))
        };
    }
    {
        // SAFETY: clamped to the table.
        let w = f32x8::from(
            i.to_array()
                .map(|i| unsafe { *table.get_unchecked(i as usize) }),
        );
        inside.blend(w, f32x8::ZERO)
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
