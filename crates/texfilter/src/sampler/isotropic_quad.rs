//! The quad forms of the isotropic lookups (`isotropic.rs`): four lanes at a time, each
//! lane the operations of the scalar form ([`super::isotropic::sample`] and
//! [`super::isotropic::sample_level0`]), and two quads stage by stage
//! ([`sample_quad_pair`]); the tests (`tests/quad.rs`) compare them bit for bit.

use glam::{BVec4A, Vec2, Vec4};

use super::descriptor::{
    FilterMode, MipmapFilter, QuadFootprints, QuadSamples, SamplerDescriptor, NO_SAMPLE,
};
use super::format::TexelRead;
use super::isotropic::LevelChoice;
use super::{lod, simd};
use crate::lanes::{lanes_in, per_lane};
use crate::texture::Texture;

/// [`super::isotropic::sample_level0`] with bilinear filtering for the lanes of a quad, four lookups side by
/// side ([`two_levels`] in level 0 alone): what [`sample_quad_levels`] gives for every lane
/// reading level 0 bilinearly and blending nothing, without its lane-by-lane level checks,
/// which those fixed choices always pass. Requires [`simd::repeats`]. `V3`: the caller is
/// x86-64-v3 code.
#[inline(always)]
pub(super) fn sample_quad_level0_bilinear<F: TexelRead, const V3: bool>(
    texture: &Texture,
    f: F,
    quad: &QuadFootprints,
) -> QuadSamples {
    let (c_hi, _) = two_levels::<F, V3>(texture, f, 0, None, quad.u, quad.v);
    QuadSamples {
        colors: simd::colors(&c_hi),
        texels: [4; 4],
        lods: [0.0; 4],
    }
}

/// [`sample_quad_level0_bilinear`] of two quads, side by side in one pass of the AVX2
/// kernel where it serves the texture ([`simd::bilinear4_two_quads`]), one after the other
/// otherwise; each quad's results are its own call's.
#[inline(always)]
pub(super) fn sample_quad_level0_bilinear_pair<F: TexelRead, const V3: bool>(
    texture: &Texture,
    f: F,
    quads: [&QuadFootprints; 2],
) -> [QuadSamples; 2] {
    #[cfg(target_arch = "x86_64")]
    if let Some((a, b)) = simd::bilinear4_two_quads::<V3>(
        texture.level(0),
        (quads[0].u, quads[0].v),
        (quads[1].u, quads[1].v),
    ) {
        let samples = |soa: &simd::Soa| QuadSamples {
            colors: simd::colors(soa),
            texels: [4; 4],
            lods: [0.0; 4],
        };
        return [samples(&a), samples(&b)];
    }
    [
        sample_quad_level0_bilinear::<F, V3>(texture, f, quads[0]),
        sample_quad_level0_bilinear::<F, V3>(texture, f, quads[1]),
    ]
}

/// [`super::isotropic::sample_level0`] with nearest filtering for the lanes of a quad: the four lanes'
/// coordinates, floors and wraps as vectors ([`simd::nearest4`]), then each lane's texel.
/// Requires [`simd::repeats`]. `V3`: the caller is x86-64-v3 code ([`simd::floor4`]).
#[inline(always)]
pub(super) fn sample_quad_level0_nearest<F: TexelRead, const V3: bool>(
    texture: &Texture,
    f: F,
    quad: &QuadFootprints,
) -> QuadSamples {
    let level = texture.level(0);
    let index = simd::nearest4::<V3>(level, quad.u, quad.v);
    // Every lane, masked or not: a masked coordinate lies in the level whatever the lane.
    // SAFETY: masked coordinates lie in the level.
    let colors = per_lane!(|l| unsafe { f.load(level, index[l] as usize) });
    QuadSamples {
        colors,
        texels: [1; 4],
        lods: [0.0; 4],
    }
}

/// The four lanes' lambdas (the `Length` formula, biased and clamped): [`super::isotropic::lambda`] and
/// [`lod::bias_and_clamp`] lane by lane, computed as vectors with the same operations in
/// the same order (one pass instead of four dependent chains). Lanes outside `mask` get
/// the lambda of rho^2 = 1.
#[inline(always)]
fn quad_lambdas(
    texture: &Texture,
    sampler: &SamplerDescriptor,
    quad: &QuadFootprints,
    mask: u8,
) -> Vec4 {
    let (w, h) = (texture.width() as f32, texture.height() as f32);
    // Each lane's `(duv_dx * size).length_squared()` and the same for d/dy, as `lambda`
    // computes them (x * x + y * y).
    let (dx_u, dx_v) = (quad.du_dx * w, quad.dv_dx * h);
    let (dy_u, dy_v) = (quad.du_dy * w, quad.dv_dy * h);
    let len_dx = dx_u * dx_u + dx_v * dx_v;
    let len_dy = dy_u * dy_u + dy_v * dy_v;
    // An unused lane: 1, which keeps it off log2's slow path for zero.
    let used = simd::lane_mask(mask);
    let rho2 = Vec4::select(used, simd::max_lanes(len_dx, len_dy), Vec4::ONE).to_array();
    let lambda = Vec4::splat(0.5) * Vec4::from_array(lod::log2_lanes(rho2));
    lod::bias_and_clamp4(lambda, sampler)
}

/// [`super::isotropic::lambda`] (the `Length` formula) and
/// [`super::isotropic::sample_at_lod`] for the lanes of a quad: the four
/// levels of detail computed together ([`quad_lambdas`]), then the lookups side by side
/// where they can be (`four_lane`: [`simd::repeats`], worked out by the caller).
#[inline(always)]
pub(super) fn sample_quad<F: TexelRead, const V3: bool>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    quad: &QuadFootprints,
    mask: u8,
    four_lane: bool,
) -> QuadSamples {
    debug_assert_eq!(four_lane, simd::repeats(sampler));
    let lambdas = quad_lambdas(texture, sampler, quad, mask);
    if let Some(levels) = QuadLevels::of::<V3>(texture, sampler, mask, lambdas, four_lane) {
        return levels.sample::<F, V3>(texture, f, sampler, quad);
    }
    sample_quad_lanes(texture, f, sampler, quad, mask, four_lane, lambdas)
}

/// [`sample_quad`] where the lanes' level choices are not one [`QuadLevels`]: lane by lane
/// (the lookups side by side where `four_lane` and the lanes share their finer level).
#[inline(always)]
fn sample_quad_lanes<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    quad: &QuadFootprints,
    mask: u8,
    four_lane: bool,
    lambdas: Vec4,
) -> QuadSamples {
    let lambdas = lambdas.to_array();
    let choices: [LevelChoice; 4] = per_lane!(|l| LevelChoice::new(texture, sampler, lambdas[l]));
    if four_lane {
        return sample_quad_levels(texture, f, sampler, quad, mask, choices);
    }
    let (u, v) = (quad.u.to_array(), quad.v.to_array());
    let mut out = [NO_SAMPLE; 4];
    for l in lanes_in(mask) {
        out[l] = choices[l].sample(texture, f, sampler, Vec2::new(u[l], v[l]));
    }
    QuadSamples::from_samples(&out)
}

/// [`sample_quad`] of two quads at once, stage by stage: both quads' levels of detail,
/// then both level choices, then both lookups, each quad's exactly as [`sample_quad`]
/// computes it (the same functions, so the same bits).
///
/// Why: a trilinear quad is one long chain (derivatives, log2, level choice, texel
/// coordinates, gathers, lerps) of some 550 instructions, longer than the core's reorder
/// window, so consecutive quads barely overlapped and the core waited on each chain's
/// latencies. Two quads' stages side by side give it two independent chains to overlap.
#[inline(always)]
pub(super) fn sample_quad_pair<F: TexelRead, const V3: bool>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    quads: [&QuadFootprints; 2],
    masks: [u8; 2],
    four_lane: bool,
) -> [QuadSamples; 2] {
    debug_assert_eq!(four_lane, simd::repeats(sampler));
    // (Written out, not `map`: an array's `map` can stay out of line.)
    let lambda_a = quad_lambdas(texture, sampler, quads[0], masks[0]);
    let lambda_b = quad_lambdas(texture, sampler, quads[1], masks[1]);
    let a = QuadLevels::of::<V3>(texture, sampler, masks[0], lambda_a, four_lane);
    let b = QuadLevels::of::<V3>(texture, sampler, masks[1], lambda_b, four_lane);
    #[cfg(target_arch = "x86_64")]
    if let (Some(a), Some(b)) = (&a, &b) {
        if let Some(pair) = QuadLevels::bilinear_pair::<V3>(texture, sampler, [a, b], quads) {
            return pair;
        }
    }
    macro_rules! lookups {
        ($levels:expr, $k:expr, $lambdas:expr) => {
            match $levels {
                Some(levels) => levels.sample::<F, V3>(texture, f, sampler, quads[$k]),
                None => sample_quad_lanes(
                    texture, f, sampler, quads[$k], masks[$k], four_lane, $lambdas,
                ),
            }
        };
    }
    [lookups!(a, 0, lambda_a), lookups!(b, 1, lambda_b)]
}

/// [`LevelChoice::new`] of a quad's four lanes, worked out as vectors, when every lane set
/// in the quad's mask reads the same finer level `hi` (else the constructors return `None`
/// and the caller takes the general path); for a sampler whose minifying and magnifying
/// filters are the same, so that one lookup serves every lane.
///
/// Why: the four lanes' level choices, blend tests and uniformity check were about 200
/// instructions a quad, branch by branch (and the mip-nearest modes, which had no vector
/// form, cost more than trilinear). The same values as `LevelChoice::new`, so the same
/// results: the quad tests compare `sample_quad` with `sample` bit for bit.
struct QuadLevels {
    hi: usize,
    /// The lanes of the mask that blend in level `hi + 1`, as bits and as a vector mask.
    blending: u8,
    blending_lanes: BVec4A,
    /// Each lane's blend weight of level `hi + 1` (read only where blending).
    delta: Vec4,
    /// The lod each lane reports.
    lods: Vec4,
}

impl QuadLevels {
    /// The quad's level choices as one [`QuadLevels`], where the sampler's filters allow
    /// it (`four_lane`, one filter both ways) and the lanes share their finer level; `None`
    /// sends the quad lane by lane.
    #[inline(always)]
    fn of<const V3: bool>(
        texture: &Texture,
        sampler: &SamplerDescriptor,
        mask: u8,
        lambdas: Vec4,
        four_lane: bool,
    ) -> Option<Self> {
        if !four_lane || sampler.min_filter != sampler.mag_filter {
            return None;
        }
        match sampler.mipmap_filter {
            MipmapFilter::Linear => QuadLevels::mip_linear::<V3>(texture, mask, lambdas),
            MipmapFilter::Nearest => QuadLevels::mip_nearest(texture, mask, lambdas),
            MipmapFilter::None => None,
        }
    }

    /// The lookups in the chosen levels, with the sampler's filter (both ways the same,
    /// as [`QuadLevels::of`] requires).
    #[inline(always)]
    fn sample<F: TexelRead, const V3: bool>(
        &self,
        texture: &Texture,
        f: F,
        sampler: &SamplerDescriptor,
        quad: &QuadFootprints,
    ) -> QuadSamples {
        match sampler.min_filter {
            FilterMode::Linear => self.bilinear::<F, V3>(texture, f, quad),
            FilterMode::Nearest => self.nearest::<F, V3>(texture, f, quad),
        }
    }

    /// GL's `*_MIPMAP_LINEAR`. Per lane this is `LevelChoice::new`: lambda NaN or <= 0
    /// magnifies (level 0, no blend, lod 0); lambda at or past the last level reads the
    /// last alone; otherwise levels floor(lambda) and the next, blended by lambda -
    /// floor(lambda), the lod lambda itself (`lod::linear_levels`).
    #[inline(always)]
    fn mip_linear<const V3: bool>(texture: &Texture, mask: u8, l: Vec4) -> Option<Self> {
        let last = texture.level_count() - 1;
        // `lod::linear_levels` caps the last level at 64 (a pyramid has at most 32).
        let top_level = last.min(64);
        let valid = l.cmpgt(Vec4::ZERO); // NaN compares false
        let top = l.cmpge(Vec4::splat(top_level as f32)) & valid;
        let below = valid & !top;
        let floor = simd::floor4::<V3>(l);
        let delta = l - floor;
        let blending_lanes = below & delta.cmpne(Vec4::ZERO);
        // Each lane's level: floor(lambda) below the top, the top level at or past it, 0
        // when magnifying (selected with masks: branches here were a fifth of the lookup's
        // cost; per-lane integer masks, 28 instructions a quad). Integers in
        // [0, top_level], exactly as `linear_levels` converts them.
        let level = Vec4::select(
            below,
            floor,
            Vec4::select(top, Vec4::splat(top_level as f32), Vec4::ZERO),
        );
        let hi = uniform_level(level, mask)?;
        Some(QuadLevels {
            hi,
            blending: blending_lanes.bitmask() as u8 & mask,
            blending_lanes,
            delta,
            lods: Vec4::select(valid, l.min(Vec4::splat(last as f32)), Vec4::ZERO),
        })
    }

    /// GL's `*_MIPMAP_NEAREST`. Per lane this is `LevelChoice::new`: lambda NaN or <= 0
    /// magnifies (level 0, lod 0); otherwise the level `lod::nearest_level` rounds lambda
    /// to, ceil(lambda + 1/2) - 1 within [0, last], which is also the lod. No blends.
    #[inline(always)]
    fn mip_nearest(texture: &Texture, mask: u8, l: Vec4) -> Option<Self> {
        let last = (texture.level_count() - 1) as f32;
        // (NaN compares false.)
        let valid = l.cmpgt(Vec4::ZERO);
        // Integers in [0, last] (infinity rounds to the last level, as the saturating
        // `as usize` of `nearest_level` does), so the conversion below is exact.
        let d = ((l + Vec4::splat(0.5)).ceil() - Vec4::ONE).max(Vec4::ZERO);
        let level = Vec4::select(valid, d.min(Vec4::splat(last)), Vec4::ZERO);
        let hi = uniform_level(level, mask)?;
        Some(QuadLevels {
            hi,
            blending: 0,
            blending_lanes: BVec4A::FALSE,
            delta: Vec4::ZERO,
            lods: level,
        })
    }

    /// Bilinear lookups in the chosen levels, side by side ([`two_levels`]), then the
    /// blend where the lanes blend.
    #[inline(always)]
    fn bilinear<F: TexelRead, const V3: bool>(
        &self,
        texture: &Texture,
        f: F,
        quad: &QuadFootprints,
    ) -> QuadSamples {
        let (hi, blending) = (self.hi, self.blending);
        let (c_hi, c_lo) = two_levels::<F, V3>(
            texture,
            f,
            hi,
            (blending != 0).then_some(hi + 1),
            quad.u,
            quad.v,
        );
        let soa = match c_lo {
            Some(c_lo) => {
                // The blended lanes take the mix, the others their finer level alone.
                let mixed = simd::lerp4(&c_hi, &c_lo, self.delta);
                per_lane!(|c| Vec4::select(self.blending_lanes, mixed[c], c_hi[c]))
            }
            None => c_hi,
        };
        QuadSamples {
            colors: simd::colors(&soa),
            // 8 where blending, 4 otherwise.
            texels: BILINEAR_TEXELS[(blending & 15) as usize],
            lods: self.lods.to_array(),
        }
    }

    /// Two quads' bilinear lookups in one pass of the AVX2 kernel
    /// ([`simd::bilinear4_two_quads`]), where both read the same one level and blend
    /// nothing (the mip-nearest modes nearly everywhere, trilinear where it magnifies);
    /// `None` otherwise. Each quad's results are its own [`QuadLevels::bilinear`]'s: the
    /// kernel's lanes do the arithmetic of a one-level pass, whose upper half repeats the
    /// lower one's coordinates and is thrown away.
    ///
    /// Why: one pass for two quads instead of two half-used ones. The level-0 bilinear
    /// filter had this pairing and the mip-nearest one did not, so that
    /// bilinear-mip-nearest, which reads as many texels, took 1.9 times bilinear's time on
    /// the grazing plane, and 66 % more instructions.
    #[cfg(target_arch = "x86_64")]
    #[inline(always)]
    fn bilinear_pair<const V3: bool>(
        texture: &Texture,
        sampler: &SamplerDescriptor,
        [a, b]: [&QuadLevels; 2],
        quads: [&QuadFootprints; 2],
    ) -> Option<[QuadSamples; 2]> {
        if sampler.min_filter != FilterMode::Linear
            || a.blending != 0
            || b.blending != 0
            || a.hi != b.hi
        {
            return None;
        }
        let (ca, cb) = simd::bilinear4_two_quads::<V3>(
            texture.level(a.hi),
            (quads[0].u, quads[0].v),
            (quads[1].u, quads[1].v),
        )?;
        let samples = |levels: &QuadLevels, soa: &simd::Soa| QuadSamples {
            colors: simd::colors(soa),
            texels: BILINEAR_TEXELS[0],
            lods: levels.lods.to_array(),
        };
        Some([samples(a, &ca), samples(b, &cb)])
    }

    /// Nearest lookups in the chosen levels, the four lanes' texel indices as vectors
    /// ([`simd::nearest4`]), then the blend where the lanes blend (as
    /// [`LevelChoice::sample`] blends).
    #[inline(always)]
    fn nearest<F: TexelRead, const V3: bool>(
        &self,
        texture: &Texture,
        f: F,
        quad: &QuadFootprints,
    ) -> QuadSamples {
        let (hi, blending) = (self.hi, self.blending);
        let texels_of = |level: usize| {
            let level = texture.level(level);
            let index = simd::nearest4::<V3>(level, quad.u, quad.v);
            // Every lane, masked or not: a masked coordinate lies in the level whatever
            // the lane. SAFETY: `nearest4` wraps every lane into the level.
            per_lane!(|l| unsafe { f.load(level, index[l] as usize) })
        };
        let mut colors = texels_of(hi);
        if blending != 0 {
            let (lo, delta) = (texels_of(hi + 1), self.delta.to_array());
            for l in lanes_in(blending) {
                colors[l] = colors[l].lerp(lo[l], delta[l]);
            }
        }
        QuadSamples {
            colors,
            // 2 where blending, 1 otherwise.
            texels: NEAREST_TEXELS[(blending & 15) as usize],
            lods: self.lods.to_array(),
        }
    }
}

/// The level every lane of `mask` reads (the first such lane's), or `None` when they
/// differ; `level` holds each lane's level, a whole number (one vector compare).
#[inline(always)]
fn uniform_level(level: Vec4, mask: u8) -> Option<usize> {
    // Lane 0 straight from the register where it is in the mask (nearly every quad):
    // indexing the stored array waited on the store, 6 % of a trilinear frame's time.
    let hi = if mask & 1 != 0 {
        level.x
    } else {
        level.to_array()[(mask.trailing_zeros() & 3) as usize]
    };
    let same = level.cmpeq(Vec4::splat(hi)).bitmask() as u8;
    debug_assert!((0.0..=64.0).contains(&hi) && hi.fract() == 0.0);
    // SAFETY: every lane of `level` is a whole number in [0, 64] (the constructors'
    // selects give every lane one, masked or not), which converts exactly. (`as usize`
    // saturates: 14 instructions a quad for its range and NaN tests; this is one.)
    let hi = unsafe { hi.to_int_unchecked::<u32>() } as usize;
    (same & mask == mask).then_some(hi)
}

/// Texels each lane reads for every set of blending lanes (bit l: lane l blends two
/// levels): `per_level` where a lane reads one level, twice that where it blends. One
/// load, where shifting lane by lane was 14 instructions a quad.
const fn texels_by_blend(per_level: u32) -> [[u32; 4]; 16] {
    let mut table = [[0; 4]; 16];
    let mut bits = 0;
    while bits < 16 {
        let mut l = 0;
        while l < 4 {
            table[bits][l] = per_level << ((bits >> l) & 1);
            l += 1;
        }
        bits += 1;
    }
    table
}

/// [`texels_by_blend`] for bilinear lookups (4 texels a level) and nearest ones (1).
const BILINEAR_TEXELS: [[u32; 4]; 16] = texels_by_blend(4);
const NEAREST_TEXELS: [[u32; 4]; 16] = texels_by_blend(1);

/// The lanes of a quad at their chosen levels: four lookups side by side ([`simd`]) where
/// every lane filters bilinearly from the same finer level (nearly every quad), lane by
/// lane ([`LevelChoice::sample`]) otherwise. Requires [`simd::repeats`].
#[inline(always)]
fn sample_quad_levels<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    quad: &QuadFootprints,
    mask: u8,
    choices: [LevelChoice; 4],
) -> QuadSamples {
    let first = lanes_in(mask).next().unwrap_or(0);
    let hi = choices[first].hi;
    let mut uniform = true;
    for l in lanes_in(mask) {
        uniform &= choices[l].hi == hi && choices[l].filter == FilterMode::Linear;
    }
    if !uniform {
        let (u, v) = (quad.u.to_array(), quad.v.to_array());
        let mut out = [NO_SAMPLE; 4];
        for l in lanes_in(mask) {
            out[l] = choices[l].sample(texture, f, sampler, Vec2::new(u[l], v[l]));
        }
        return QuadSamples::from_samples(&out);
    }
    let (u, v) = (quad.u, quad.v);
    // Lanes that blend in the coarser level (which is hi + 1 for all of them).
    let blends: [bool; 4] = per_lane!(|l| mask & (1 << l) != 0 && choices[l].blends());
    let mut lo = None;
    for l in (0..4).rev() {
        if blends[l] {
            lo = Some(choices[l].lo);
        }
    }
    let (c_hi, c_lo) = two_levels::<F, false>(texture, f, hi, lo, u, v);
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
    QuadSamples {
        colors,
        texels: per_lane!(|l| if blends[l] { 8 } else { 4 }),
        lods: per_lane!(|l| choices[l].lod),
    }
}

/// Bilinear lookups of the four lanes in level `hi` and, if given, level `lo`: both levels
/// in one eight-lane pass for linear 8-bit textures where the CPU has AVX2
/// ([`simd::bilinear4_two_levels`]), [`simd::bilinear4`] per level otherwise; the same
/// results either way.
#[inline(always)]
fn two_levels<F: TexelRead, const V3: bool>(
    texture: &Texture,
    f: F,
    hi: usize,
    lo: Option<usize>,
    u: Vec4,
    v: Vec4,
) -> (simd::Soa, Option<simd::Soa>) {
    #[cfg(target_arch = "x86_64")]
    if let Some((c_hi, c_lo)) =
        simd::bilinear4_two_levels::<V3>(texture.level(hi), lo.map(|l| texture.level(l)), u, v)
    {
        return (c_hi, lo.map(|_| c_lo));
    }
    let c_hi = simd::bilinear4(texture.level(hi), f, u, v);
    (c_hi, lo.map(|l| simd::bilinear4(texture.level(l), f, u, v)))
}
