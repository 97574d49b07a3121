//! The EWA texel walk: the implicit ellipse of one level, and the loop that weights every
//! texel centre inside it, eight lanes at a time (`wide::f32x8`).
//!
//! The walk covers a box sheared along the ellipse, row-major; lane k starts at the box's
//! texel k and steps eight texels on, so a tilted ellipse wastes few lanes. Its readable
//! reference, one texel at a time in the same order, is `ewa_sums_scalar` (in `ewa.rs`,
//! built for the tests, which compare the two bit for bit). On an AVX2 CPU the 8-bit
//! power-of-two `Repeat` case takes the same loop in 256-bit intrinsics (`walk_avx2.rs`).

use glam::{Vec2, Vec4};
use wide::{f32x8, i32x8, CmpGe, CmpLt};

use crate::sampler::descriptor::SamplerDescriptor;
use crate::sampler::format::TexelRead;
use crate::sampler::level;
use crate::texture::Level;

/// Entries of the weight tables over r^2 in [0, 1).
pub(super) const WEIGHT_TABLE_SIZE: usize = 128;

/// The implicit ellipse A s^2 + B s t + C t^2 < 1 in texel units of one level, for the
/// axes (given in texels) plus one texel of reconstruction filter, and the extents the walk
/// needs.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Ellipse {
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
pub(crate) fn ellipse(axis0: Vec2, axis1: Vec2) -> Ellipse {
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
pub(crate) struct EwaSums {
    pub weighted: Vec4,
    pub weight_sum: f32,
    pub texels: u32,
}

/// Where a [`Walk`] reads its texels: the eight at columns `s`, rows `t` (integer-valued
/// floats), raw and SoA, zero in the lanes outside `inside`.
///
/// (A trait, not a closure: a closure is a function of its own, and the walk's was left
/// out of line, compiled without the v3 features: see `crate::cpu`.)
pub(super) trait WalkTexels {
    fn texels(&self, s: f32x8, t: f32x8, inside: f32x8) -> [f32x8; 4];
}

/// A power-of-two level under `Repeat`: coordinates wrap with masks.
pub(super) struct RepeatTexels<'a, F> {
    l: &'a Level,
    f: F,
    x_mask: i32x8,
    y_mask: i32x8,
    shift: i32,
}

impl<'a, F> RepeatTexels<'a, F> {
    /// The texels of `l`, which must have power-of-two sides.
    #[inline(always)]
    pub(super) fn new(l: &'a Level, f: F) -> Self {
        RepeatTexels {
            l,
            f,
            x_mask: i32x8::splat(l.width() as i32 - 1),
            y_mask: i32x8::splat(l.height() as i32 - 1),
            shift: l.width().trailing_zeros() as i32,
        }
    }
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
pub(super) struct AddressedTexels<'a, F> {
    pub(super) l: &'a Level,
    pub(super) f: F,
    pub(super) sampler: &'a SamplerDescriptor,
}

impl<F: TexelRead> WalkTexels for AddressedTexels<'_, F> {
    #[inline(always)]
    fn texels(&self, s: f32x8, t: f32x8, inside: f32x8) -> [f32x8; 4] {
        let (s, t) = (to_column(s).to_array(), to_column(t).to_array());
        let (l, f, sampler) = (self.l, self.f, self.sampler);
        crate::sampler::format::soa8(inside, |k| level::fetch_raw(l, f, sampler, s[k], t[k]))
    }
}

/// The texels the ellipse may cover, walked eight at a time: the rows of its bounding box,
/// and in each row the columns of the widest chord, centred on the row's chord (a box
/// sheared along the ellipse, so a tilted ellipse wastes few lanes).
///
/// Why eight lanes: one texel at a time spent most of its time on the unpredictable
/// "inside the ellipse?" branch (two mispredictions a row) and on one long chain of
/// additions; eight lanes with the outside ones weighted zero have neither.
pub(super) struct Walk {
    /// First row, and the number of rows and of columns per row.
    pub(super) t0: i32,
    pub(super) rows: i32,
    /// (Row `t`'s first column is `ceil(st.x - e.shear * (t - st.y) - e.half_chord)`.)
    pub(super) columns: i32,
}

/// The walk's eight lanes at its start, and their step.
pub(super) struct WalkLanes {
    pub(super) row: f32x8,
    pub(super) column: f32x8,
    pub(super) step_row: f32x8,
    pub(super) step_column: f32x8,
    pub(super) columns: f32x8,
    /// Steps of eight texels.
    pub(super) steps: i64,
}

impl Walk {
    pub(super) fn new(e: &Ellipse, st: Vec2) -> Walk {
        let t0 = (st.y - e.half_height).ceil() as i32;
        let t1 = (st.y + e.half_height).floor() as i32;
        Walk {
            t0,
            rows: (t1 as i64 - t0 as i64 + 1).clamp(0, i32::MAX as i64) as i32,
            // An interval of length 2h holds at most floor(2h) + 1 integers.
            columns: (2.0 * e.half_chord) as i32 + 1,
        }
    }

    /// Where the lanes start and how they step: lane k starts at texel k of the walk
    /// (row-major): row k / columns, column k % columns, and steps 8 texels on. Rows and
    /// columns are kept in floats (exact for these small integers) so that the path to r2
    /// has no conversions.
    #[inline(always)]
    pub(super) fn lanes(&self) -> WalkLanes {
        let columns = f32x8::splat(self.columns as f32);
        let k = f32x8::from([0.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 7.0]);
        let row = ((k + f32x8::splat(0.5)) / columns).floor();
        let step_row = (8.5 / self.columns as f32).floor();
        WalkLanes {
            row,
            column: k - row * columns,
            step_row: f32x8::splat(step_row),
            step_column: f32x8::splat(8.0 - step_row * self.columns as f32),
            columns,
            steps: (self.rows as i64 * self.columns as i64 + 7) / 8,
        }
    }

    /// The weighted sums over the texels inside the ellipse, read from `texels`.
    #[inline(always)]
    pub(super) fn sums(
        &self,
        e: &Ellipse,
        st: Vec2,
        table: &[f32; WEIGHT_TABLE_SIZE],
        texels: impl WalkTexels,
    ) -> EwaSums {
        let WalkLanes {
            mut row,
            mut column,
            step_row,
            step_column,
            columns,
            steps,
        } = self.lanes();
        let (a, b, c) = (f32x8::splat(e.a), f32x8::splat(e.b), f32x8::splat(e.c));
        let (st_x, st_y) = (f32x8::splat(st.x), f32x8::splat(st.y));
        let shear = f32x8::splat(e.shear);
        let left = f32x8::splat(st.x - e.half_chord);
        let top = f32x8::splat(self.t0 as f32);
        let mut weighted = [f32x8::ZERO; 4];
        let mut weight_sum = f32x8::ZERO;
        let mut count = f32x8::ZERO;
        for _ in 0..steps {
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
            weighted: crate::sampler::simd::sum_lanes4(weighted),
            weight_sum: crate::sampler::simd::sum_lanes(weight_sum),
            // (Exact: at most 2^24 texels a lane.)
            texels: crate::sampler::simd::sum_lanes(count) as u32,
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
pub(crate) fn weights(table: &[f32; WEIGHT_TABLE_SIZE], r2: f32x8, inside: f32x8) -> f32x8 {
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
