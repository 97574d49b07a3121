//! Elliptical weighted average (Greene and Heckbert 1986; Heckbert's 1989 thesis), as
//! pbrt-v4 does it: Gaussian weights over the texture-space ellipse that a round pixel
//! footprint maps to.
//!
//! Steps: order the axes; clamp the eccentricity to `anisotropy_clamp` by enlarging the
//! minor axis (blur rather than alias, and bounded work); choose the level from the minor
//! axis; filter two levels and blend. Within a level the ellipse gets +1 texel of
//! reconstruction filter on both axes, so it never falls between texel centres.

use std::sync::LazyLock;

use glam::{Vec2, Vec4};

use super::format::TexelRead;
use super::{level, FilterMode, Footprint, Sample, SamplerDescriptor};
use crate::texture::{Level, Texture};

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

/// The Gaussian weight at squared ellipse radius `r2` (r2 < 1 inside), from `table`
/// (pass `&WEIGHTS` once per loop: each access of the lazy static checks its state).
#[inline(always)]
fn weight(table: &[f32; WEIGHT_TABLE_SIZE], r2: f32) -> f32 {
    // r2 is in [0, 1) up to rounding: the clamp keeps the index in the table.
    let i = ((r2 * WEIGHT_TABLE_SIZE as f32) as i32).clamp(0, WEIGHT_TABLE_SIZE as i32 - 1);
    // SAFETY: clamped to the table.
    unsafe { *table.get_unchecked(i as usize) }
}

/// EWA lookup; magnification (the major axis within one texel) falls back to the sampler's
/// magnification filter.
pub(super) fn sample_ewa<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    fp: &Footprint,
) -> Sample {
    let size = Vec2::new(texture.width() as f32, texture.height() as f32);
    // Compute the ellipse axes in level-0 texels, major first.
    let (mut major, mut minor) = (fp.duv_dx * size, fp.duv_dy * size);
    if major.length_squared() < minor.length_squared() {
        std::mem::swap(&mut major, &mut minor);
    }
    let major_len = major.length();
    let mut minor_len = minor.length();
    if major_len.is_nan() || major_len <= 1.0 || major_len.is_infinite() {
        let (color, texels) =
            level::filter(texture.level(0), f, sampler, sampler.mag_filter, fp.uv);
        return Sample {
            color,
            texels,
            lod: 0.0,
        };
    }
    // Clamp the eccentricity: enlarge the minor axis (a zero minor axis becomes major/max).
    let max_aniso = sampler.anisotropy_clamp.max(1) as f32;
    if minor_len * max_aniso < major_len {
        let target = major_len / max_aniso;
        minor = if minor_len > 0.0 {
            minor * (target / minor_len)
        } else {
            major.perp().normalize() * target
        };
        minor_len = target;
    }
    // Choose the level from the minor axis, then filter two levels and blend.
    let lod = super::lod::bias_and_clamp(minor_len.log2(), sampler).max(0.0);
    let last = texture.level_count() - 1;
    let (hi, lo, delta) = super::lod::linear_levels(lod, last);
    let (c_hi, n_hi) = ewa_level(
        texture.level(hi),
        f,
        sampler,
        fp.uv,
        major / size,
        minor / size,
    );
    if delta == 0.0 || hi == lo {
        return Sample {
            color: c_hi,
            texels: n_hi,
            lod: lod.min(last as f32),
        };
    }
    let (c_lo, n_lo) = ewa_level(
        texture.level(lo),
        f,
        sampler,
        fp.uv,
        major / size,
        minor / size,
    );
    Sample {
        color: c_hi.lerp(c_lo, delta),
        texels: n_hi + n_lo,
        lod,
    }
}

/// The implicit ellipse A s^2 + B s t + C t^2 < 1 in texel units of one level, for the
/// axes (given in normalized uv) plus one texel of reconstruction filter.
#[derive(Clone, Copy, Debug)]
pub(super) struct Ellipse {
    pub a: f32,
    pub b: f32,
    pub c: f32,
    /// Half extents of the bounding box, in texels.
    pub half_width: f32,
    pub half_height: f32,
}

pub(super) fn ellipse(axis0: Vec2, axis1: Vec2) -> Ellipse {
    let a = axis0.y * axis0.y + axis1.y * axis1.y + 1.0;
    let b = -2.0 * (axis0.x * axis0.y + axis1.x * axis1.y);
    let c = axis0.x * axis0.x + axis1.x * axis1.x + 1.0;
    let inv_f = 1.0 / (a * c - b * b * 0.25);
    let (a, b, c) = (a * inv_f, b * inv_f, c * inv_f);
    // Bounding box of A s^2 + B s t + C t^2 = 1.
    let det = 4.0 * a * c - b * b;
    Ellipse {
        a,
        b,
        c,
        half_width: 2.0 * (c / det).sqrt(),
        half_height: 2.0 * (a / det).sqrt(),
    }
}

/// EWA at one level: the normalized weighted average and the texels fetched.
fn ewa_level<F: TexelRead>(
    l: &Level,
    f: F,
    sampler: &SamplerDescriptor,
    uv: Vec2,
    major_uv: Vec2,
    minor_uv: Vec2,
) -> (Vec4, u32) {
    let sums = ewa_sums(l, f, sampler, uv, major_uv, minor_uv);
    if sums.weight_sum > 0.0 {
        (sums.weighted / sums.weight_sum, sums.texels)
    } else {
        // Unreachable for finite input (a radius >= 1 ellipse holds a texel centre); kept
        // so that non-finite footprints return a value instead of NaN.
        let (c, n) = level::filter(l, f, sampler, FilterMode::Linear, uv);
        (c, sums.texels + n)
    }
}

/// Unnormalized sums of one level's EWA loop.
#[derive(Clone, Copy, Debug)]
pub(super) struct EwaSums {
    pub weighted: Vec4,
    pub weight_sum: f32,
    pub texels: u32,
}

/// Every texel centre inside the ellipse, weighted by the Gaussian table.
pub(super) fn ewa_sums<F: TexelRead>(
    l: &Level,
    f: F,
    sampler: &SamplerDescriptor,
    uv: Vec2,
    major_uv: Vec2,
    minor_uv: Vec2,
) -> EwaSums {
    let res = Vec2::new(l.width() as f32, l.height() as f32);
    // Texel centres at integer coordinates.
    let st = uv * res - Vec2::splat(0.5);
    let (mut axis0, mut axis1) = (major_uv * res, minor_uv * res);
    // Bound the work where the level was clamped (the top of the pyramid, lod_max_clamp):
    // after the eccentricity clamp the major axis spans at most 2 * anisotropy_clamp
    // texels at the level chosen from the minor axis; cap the axes just above that.
    let cap = 2.0 * sampler.anisotropy_clamp.max(1) as f32 + 1.0;
    let longest = axis0.length().max(axis1.length());
    if longest > cap {
        axis0 *= cap / longest;
        axis1 *= cap / longest;
    }
    let e = ellipse(axis0, axis1);
    let s0 = (st.x - e.half_width).ceil() as i32;
    let s1 = (st.x + e.half_width).floor() as i32;
    let t0 = (st.y - e.half_height).ceil() as i32;
    let t1 = (st.y + e.half_height).floor() as i32;
    let table: &[f32; WEIGHT_TABLE_SIZE] = &WEIGHTS;
    let mut sums = EwaSums {
        weighted: Vec4::ZERO,
        weight_sum: 0.0,
        texels: 0,
    };
    let (w, h) = (l.width() as i32, l.height() as i32);
    // Power-of-two repeat (the common case) wraps with masks; other modes per texel.
    // (Measured: a branch-free body, or solving each row's span, was slower.)
    let masked = super::simd::applies_to_level(l, sampler);
    for it in t0..=t1 {
        let tt = it as f32 - st.y;
        let row = RowTerms {
            s0,
            s1,
            st_x: st.x,
            b: e.b * tt,
            c: e.c * tt * tt,
        };
        if masked {
            let start = (it & (h - 1)) as usize * w as usize;
            // SAFETY: masked coordinates lie in the level.
            row.add(&mut sums, &e, table, |is| unsafe {
                f.load(l, start + (is & (w - 1)) as usize)
            });
        } else {
            row.add(&mut sums, &e, table, |is| {
                level::fetch_raw(l, f, sampler, is, it)
            });
        }
    }
    sums
}

/// One row of the ellipse's bounding box: texel columns `s0..=s1`, and the row's terms of
/// r2 = A ss^2 + (B tt) ss + C tt^2 worked out once.
struct RowTerms {
    s0: i32,
    s1: i32,
    st_x: f32,
    b: f32,
    c: f32,
}

impl RowTerms {
    /// Adds the row's texels inside the ellipse, fetched by `texel(column)`, to `sums`.
    #[inline(always)]
    fn add(
        &self,
        sums: &mut EwaSums,
        e: &Ellipse,
        table: &[f32; WEIGHT_TABLE_SIZE],
        texel: impl Fn(i32) -> Vec4,
    ) {
        for is in self.s0..=self.s1 {
            let ss = is as f32 - self.st_x;
            let r2 = e.a * ss * ss + self.b * ss + self.c;
            if r2 < 1.0 {
                let wt = weight(table, r2);
                sums.weighted += texel(is) * wt;
                sums.weight_sum += wt;
                sums.texels += 1;
            }
        }
    }
}
