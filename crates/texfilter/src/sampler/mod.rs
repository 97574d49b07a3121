//! Sampler state and the texture filters: one lookup takes a texture, the sampler state and
//! a footprint (uv plus its screen-space derivatives) and returns a colour plus its cost.
//!
//! This page is the lookup as the math goes (pbrt-v4's `MIPMap::Filter` is the model):
//! the sampler state alone decides the filter, once ([`Method`]); the footprint gives that
//! filter's scale factors, they give the level of detail lambda, and lambda the levels it
//! reads. Each filter measures the footprint its own way, so those steps are in its file:
//!
//! | [`Method`]    | scale factors -> lambda                                     | file             |
//! |---------------|-------------------------------------------------------------|------------------|
//! | `Level0`      | none: level 0 whatever the footprint                        | `isotropic.rs`   |
//! | `Isotropic`   | rho = the longer derivative; lambda = log2 rho              | `isotropic.rs`   |
//! | `Anisotropic` | Pmax, Pmin; lambda = log2 max(Pmin, Pmax / clamp)           | `anisotropic.rs` |
//! | `Ewa`         | the ellipse's axes; lambda = log2 of the (clamped) minor    | `ewa.rs`         |
//! | `Feline`      | J's singular values; lambda = log2 of the (clamped) minor   | `feline.rs`      |
//!
//! lambda is then biased and clamped by the sampler (`lod.rs`), and the levels filtered
//! with nearest or bilinear lookups (`level.rs`), four or eight at a time where the texture
//! allows (`simd.rs`).
//!
//! Modules import downwards only: this page imports the filter families (`isotropic`,
//! `anisotropic`, `ewa`, `feline`; `anisotropic` and `feline` also use `isotropic`'s level
//! choice), and they import the leaves (`descriptor`: the types; `ellipse`, `lod`, `level`,
//! `simd`, `format`, and the crate-level `lanes`), never this page. The types are
//! re-exported here.
//!
//! Conventions (`docs/design.md`): uv in `[0, 1]` maps to the image, (0,0) at the top-left
//! texel's corner; the LOD rules follow the Vulkan "Texel Filtering" section; anisotropic
//! filtering follows EXT_texture_filter_anisotropic; EWA follows Heckbert as pbrt does it.

mod anisotropic;
mod descriptor;
mod ellipse;
mod ewa;
mod exp;
mod feline;
mod filter_name;
mod format;
mod isotropic;
mod isotropic_quad;
mod level;
mod lod;
mod simd;

use glam::Vec2;

use crate::cpu::dispatch;
use crate::texture::{TexelFormat, Texture};
use format::{with_format, TexelRead};

pub(crate) use crate::lanes::lanes_in;
pub use anisotropic::{anisotropic_probe_count, anisotropic_probes, AnisotropicProbes};
pub(crate) use descriptor::QuadSamples;
use descriptor::NO_SAMPLE;
pub use descriptor::{
    AddressMode, EwaKernel, FilterMode, Footprint, LodFormula, MipmapFilter, QuadFootprints,
    Sample, SamplerDescriptor, MAX_EWA_ECCENTRICITY,
};
pub use ellipse::{footprint_ellipse, FootprintEllipse};
pub use feline::{feline_probes, FelineProbes};
pub use filter_name::Filter;
pub use level::{fetch, wrap_coordinate};
pub use lod::{combined_scale_factor, level_of_detail, log2, nearest_level, scale_factors};

/// The filter that a sampler state selects ([`SamplerDescriptor::method`]): decided from
/// the state alone, once per call, and matched by both [`sample`] and [`sample_quad`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Method {
    /// No mipmaps, and one filter for magnification and minification (GL_NEAREST,
    /// GL_LINEAR): level 0 with `filter` whatever lambda is, so lambda is not computed.
    Level0 {
        /// The sampler's (common) magnification and minification filter.
        filter: FilterMode,
    },
    /// One level of detail from the footprint's longer derivative (measured by `formula`),
    /// then the mip mode's level choice: the mipmapped nearest and linear modes, and samplers
    /// without mipmaps whose magnification and minification filters differ (lambda still
    /// picks between those two).
    Isotropic {
        /// The sampler's scale-factor formula.
        formula: LodFormula,
    },
    /// EXT_texture_filter_anisotropic: isotropic probes along the major axis, up to `max`
    /// (a mipmapped sampler with `anisotropy_clamp > 1`; without mipmaps the clamp does not
    /// apply).
    Anisotropic {
        /// The sampler's `anisotropy_clamp` (more than 1).
        max: u16,
    },
    /// Elliptical weighted average (the sampler's `ewa`), its eccentricity clamped to `max`.
    Ewa {
        /// The sampler's `anisotropy_clamp`.
        max: u16,
    },
    /// Feline (the sampler's `feline`): Gaussian-weighted isotropic probes along the
    /// footprint ellipse's true major axis, its eccentricity and the probes clamped to `max`.
    Feline {
        /// The sampler's `anisotropy_clamp`.
        max: u16,
    },
}

impl SamplerDescriptor {
    /// The filter this state selects. `ewa` overrides the other fields, then `feline`; then a sampler with
    /// no level choice to make (no mipmaps, the same filter both ways) skips the level of
    /// detail; then anisotropy applies to mipmapped samplers; the rest are isotropic.
    ///
    /// ```
    /// use texfilter::sampler::{Filter, FilterMode, LodFormula, Method};
    /// assert_eq!(Filter::Bilinear.sampler().method(), Method::Level0 { filter: FilterMode::Linear });
    /// assert_eq!(Filter::Trilinear.sampler().method(), Method::Isotropic { formula: LodFormula::Length });
    /// assert_eq!(Filter::Anisotropic(8).sampler().method(), Method::Anisotropic { max: 8 });
    /// assert_eq!(Filter::Ewa(16).sampler().method(), Method::Ewa { max: 16 });
    /// assert_eq!(Filter::Feline(8).sampler().method(), Method::Feline { max: 8 });
    /// ```
    #[inline(always)]
    pub fn method(&self) -> Method {
        if self.ewa {
            Method::Ewa {
                max: self.anisotropy_clamp,
            }
        } else if self.feline {
            Method::Feline {
                max: self.anisotropy_clamp,
            }
        } else if self.mipmap_filter == MipmapFilter::None && self.mag_filter == self.min_filter {
            Method::Level0 {
                filter: self.mag_filter,
            }
        } else if self.anisotropy_clamp > 1 && self.mipmap_filter != MipmapFilter::None {
            Method::Anisotropic {
                max: self.anisotropy_clamp,
            }
        } else {
            Method::Isotropic {
                formula: self.lod_formula,
            }
        }
    }
}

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
    let method = sampler.method();
    dispatch!(
        with_format!(texture, f => finish(f, sample_raw(texture, f, sampler, method, footprint)))
    )
}

/// Filters at an explicit level of detail (GLSL `textureLod`): `lod` is lambda before the
/// sampler's bias and clamps. There is no footprint to be anisotropic about, so every
/// method filters isotropically here, as `textureLod` does.
pub fn sample_level(texture: &Texture, sampler: &SamplerDescriptor, uv: Vec2, lod: f32) -> Sample {
    let lambda = lod::bias_and_clamp(lod, sampler);
    dispatch!(
        with_format!(texture, f => finish(f, isotropic::sample_at_lod(texture, f, sampler, uv, lambda)))
    )
}

/// Four lookups at once, lane l at `footprints[l]` for the lanes set in `mask` (the others
/// return a zero sample): exactly what [`sample`] gives lane by lane, with the levels of
/// detail of the four lanes computed together and the lookups side by side where the
/// method has a quad path.
pub fn sample_quad(
    texture: &Texture,
    sampler: &SamplerDescriptor,
    footprints: &[Footprint; 4],
    mask: u8,
) -> [Sample; 4] {
    dispatch!(sample_quad_inline(texture, sampler, footprints, mask))
}

/// [`sample_quad`]'s work, compiled into each of its code levels.
///
/// Only the short lookups ([`ShortMethod`]) are inlined; the long ones (anisotropic, EWA,
/// Feline) are called out of line, [`sample_quad_long`], where a call costs little
/// against the lookup. Every caller of this compiled them into its own copy before, three
/// formats each, and that was much of the library's build time.
#[inline(always)]
fn sample_quad_inline(
    texture: &Texture,
    sampler: &SamplerDescriptor,
    footprints: &[Footprint; 4],
    mask: u8,
) -> [Sample; 4] {
    match ShortMethod::of(sampler) {
        Some(method) => with_format!(texture, f => {
            let quad = QuadFootprints::from_lanes(footprints);
            let out = sample_quad_raw_short(texture, f, sampler, method, &quad, mask);
            finish4(f, out.lane_samples(mask))
        }),
        None => sample_quad_long(texture, sampler, footprints, mask),
    }
}

/// [`sample_quad`] for the long methods (those [`ShortMethod::of`] leaves out), once per
/// code level.
#[inline(never)]
fn sample_quad_long(
    texture: &Texture,
    sampler: &SamplerDescriptor,
    footprints: &[Footprint; 4],
    mask: u8,
) -> [Sample; 4] {
    dispatch!(with_format!(texture, f => {
        finish4(f, sample_quad_raw_long(texture, f, sampler, footprints, mask))
    }))
}

/// [`finish`] for the four lanes of a quad's lookups as vectors.
#[inline(always)]
fn finish_quad<F: TexelRead>(f: F, mut out: QuadSamples) -> QuadSamples {
    // (A loop, not `map`: `map` on arrays was left out of line, 7 % of a frame.)
    for c in &mut out.colors {
        *c = f.finish(*c);
    }
    out
}

/// [`finish`] for four lanes.
#[inline(always)]
fn finish4<F: TexelRead>(f: F, mut out: [Sample; 4]) -> [Sample; 4] {
    // (A loop, not `map`: `map` on arrays was left out of line, 7 % of a frame.)
    for s in &mut out {
        s.color = f.finish(s.color);
    }
    out
}

/// [`sample_quad_inline`] for the methods whose lookups read a few texels (nearest,
/// bilinear, the isotropic mip modes), and [`sample_quad_long`], out of line, for the others
/// (anisotropic, EWA, Feline): for a caller that compiles this into a larger loop (the tile
/// loop's direct quad stage, `raster::quads::QuadStage`), where a call costs little against
/// a long lookup (with the long lookups' code inlined as well, compiling the library's
/// unit tests had not finished after 24 minutes).
///
/// It takes the quad's footprints as vectors, as the rasterizer interpolates them, and the
/// method chosen once per draw (`method`: [`ShortMethod::of`] of `sampler`), and returns
/// the lanes as vectors too: choosing the method per quad, and taking the lanes apart and
/// back together on both sides, were about a fifth of a nearest frame's instructions. Only
/// the lanes in `mask` are meaningful ([`QuadSamples`]).
#[inline(always)]
pub(crate) fn sample_quad_short_inline(
    texture: &Texture,
    sampler: &SamplerDescriptor,
    method: Option<ShortMethod>,
    quad: &QuadFootprints,
    mask: u8,
) -> QuadSamples {
    match method {
        Some(method) => with_format!(texture, f => {
            finish_quad(f, sample_quad_raw_short(texture, f, sampler, method, quad, mask))
        }),
        None => QuadSamples::from_samples(&sample_quad_long(texture, sampler, &quad.lanes(), mask)),
    }
}

/// The short lookups drawn most, each of which the tile loop compiles a raster loop of its
/// own for, with the method and the texel format fixed at compile time
/// ([`sample_quad_hot`]): GL_NEAREST, GL_LINEAR and the isotropic mip modes on an
/// [`TexelFormat::Rgba8Unorm`] texture whose four-lane lookups serve the sampler.
///
/// Why: [`sample_quad_short_inline`] matches the method, the format and the mip mode
/// again for every quad, and in a loop that large those loop-invariant branches stayed in
/// it, with the sampler's fields reloaded from the stack: about 50 of a nearest quad's 370
/// instructions.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum HotLookup {
    /// GL_NEAREST: [`HotLookup::NEAREST`].
    Nearest,
    /// GL_LINEAR: [`HotLookup::BILINEAR`].
    Bilinear,
    /// The `Length` formula's isotropic lookups: the mip modes (trilinear among them), and
    /// samplers without mipmaps whose two filters differ: [`HotLookup::ISOTROPIC`].
    Isotropic,
}

impl HotLookup {
    /// [`HotLookup::Nearest`] as [`sample_quad_hot`]'s parameter (a `u8`: an enum cannot
    /// be a const parameter on stable Rust).
    pub(crate) const NEAREST: u8 = 0;
    /// [`HotLookup::Bilinear`] as [`sample_quad_hot`]'s parameter.
    pub(crate) const BILINEAR: u8 = 1;
    /// [`HotLookup::Isotropic`] as [`sample_quad_hot`]'s parameter.
    pub(crate) const ISOTROPIC: u8 = 2;

    /// The hot lookup that serves `method` (the draw's [`ShortMethod::of`]) on `texture`,
    /// if one does.
    pub(crate) fn of(texture: &Texture, method: Option<ShortMethod>) -> Option<Self> {
        let method = method?;
        if !method.four_lane || texture.format() != TexelFormat::Rgba8Unorm {
            return None;
        }
        match method.family {
            ShortFamily::Level0 {
                filter: FilterMode::Nearest,
            } => Some(HotLookup::Nearest),
            ShortFamily::Level0 {
                filter: FilterMode::Linear,
            } => Some(HotLookup::Bilinear),
            ShortFamily::Isotropic {
                formula: LodFormula::Length,
            } => Some(HotLookup::Isotropic),
            ShortFamily::Isotropic { .. } => None,
        }
    }
}

/// [`sample_quad_short_inline`] for the draws that [`HotLookup::of`] gives `LOOKUP` for
/// ([`HotLookup::NEAREST`], [`HotLookup::BILINEAR`] or [`HotLookup::ISOTROPIC`]): the same
/// calls with the same arguments, so the same results, with the method and format chosen
/// when the caller is compiled. `V3`: the caller is x86-64-v3 code (`dispatch!`), so the
/// lookups use those instructions without asking the CPU each time.
#[inline(always)]
pub(crate) fn sample_quad_hot<const LOOKUP: u8, const V3: bool>(
    texture: &Texture,
    sampler: &SamplerDescriptor,
    quad: &QuadFootprints,
    mask: u8,
) -> QuadSamples {
    debug_assert_eq!(texture.format(), TexelFormat::Rgba8Unorm);
    type F0 = format::Unorm8;
    let f = format::Unorm8;
    let out = match LOOKUP {
        HotLookup::NEAREST => {
            isotropic_quad::sample_quad_level0_nearest::<F0, V3>(texture, f, quad)
        }
        HotLookup::BILINEAR => {
            isotropic_quad::sample_quad_level0_bilinear::<F0, V3>(texture, f, quad)
        }
        _ => isotropic_quad::sample_quad::<F0, V3>(texture, f, sampler, quad, mask, true),
    };
    finish_quad(f, out)
}

/// [`sample_quad_hot`] of two quads ([`HotLookup::ISOTROPIC`] side by side, stage by
/// stage: `isotropic_quad::sample_quad_pair`; the other lookups one quad after the other).
#[inline(always)]
pub(crate) fn sample_quad_hot_pair<const LOOKUP: u8, const V3: bool>(
    texture: &Texture,
    sampler: &SamplerDescriptor,
    quads: [&QuadFootprints; 2],
    masks: [u8; 2],
) -> [QuadSamples; 2] {
    debug_assert_eq!(texture.format(), TexelFormat::Rgba8Unorm);
    let f = format::Unorm8;
    if LOOKUP == HotLookup::BILINEAR {
        let [a, b] = isotropic_quad::sample_quad_level0_bilinear_pair::<format::Unorm8, V3>(
            texture, f, quads,
        );
        return [finish_quad(f, a), finish_quad(f, b)];
    }
    if LOOKUP != HotLookup::ISOTROPIC {
        return [
            sample_quad_hot::<LOOKUP, V3>(texture, sampler, quads[0], masks[0]),
            sample_quad_hot::<LOOKUP, V3>(texture, sampler, quads[1], masks[1]),
        ];
    }
    let [a, b] = isotropic_quad::sample_quad_pair::<format::Unorm8, V3>(
        texture, f, sampler, quads, masks, true,
    );
    [finish_quad(f, a), finish_quad(f, b)]
}

/// The methods of [`sample_quad_short_inline`] (those whose lookups read a few texels),
/// and whether the four-lane lookups serve the sampler ([`simd::repeats`]): worked out once
/// for all of a draw's quads.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct ShortMethod {
    family: ShortFamily,
    four_lane: bool,
}

/// The short methods.
#[derive(Clone, Copy, Debug, PartialEq)]
enum ShortFamily {
    Level0 { filter: FilterMode },
    Isotropic { formula: LodFormula },
}

impl ShortMethod {
    /// `sampler`'s method if it is one of these, `None` for the long lookups.
    #[inline(always)]
    pub(crate) fn of(sampler: &SamplerDescriptor) -> Option<Self> {
        let family = match sampler.method() {
            Method::Level0 { filter } => ShortFamily::Level0 { filter },
            Method::Isotropic { formula } => ShortFamily::Isotropic { formula },
            Method::Anisotropic { .. } | Method::Ewa { .. } | Method::Feline { .. } => return None,
        };
        let four_lane = simd::repeats(sampler);
        Some(ShortMethod { family, four_lane })
    }
}

/// [`sample`] in the format's raw units: the dispatch.
#[inline(always)]
fn sample_raw<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    method: Method,
    footprint: &Footprint,
) -> Sample {
    match method {
        Method::Level0 { filter } => {
            isotropic::sample_level0(texture, f, sampler, filter, footprint.uv)
        }
        Method::Isotropic { formula } => isotropic::sample(texture, f, sampler, formula, footprint),
        Method::Anisotropic { .. } => {
            anisotropic::sample_anisotropic(texture, f, sampler, footprint)
        }
        Method::Ewa { .. } => ewa::sample_ewa(texture, f, sampler, footprint),
        Method::Feline { .. } => feline::sample_feline(texture, f, sampler, footprint),
    }
}

/// Lane by lane, for a method with no quad path: `$lookup` for each lane of `$mask`, with
/// `$fp` its footprint (`&Footprint`) in `$footprints` (`[Footprint; 4]`, or
/// `quad` [`QuadFootprints`]), the other lanes [`NO_SAMPLE`]. (A macro, not a closure: a
/// closure is a function of its own, and one left out of line is compiled without the v3
/// features: see `crate::cpu`.)
macro_rules! each_lane {
    (quad $quad:expr, $mask:expr, |$fp:ident| $lookup:expr) => {{
        let mut out = [NO_SAMPLE; 4];
        for l in lanes_in($mask) {
            let $fp = &$quad.lane(l);
            out[l] = $lookup;
        }
        out
    }};
    ($footprints:expr, $mask:expr, |$fp:ident| $lookup:expr) => {{
        let mut out = [NO_SAMPLE; 4];
        for l in lanes_in($mask) {
            let $fp = &$footprints[l];
            out[l] = $lookup;
        }
        out
    }};
}

/// [`sample_quad_long`] in the format's raw units: each long method's quad path.
#[inline(always)]
fn sample_quad_raw_long<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    footprints: &[Footprint; 4],
    mask: u8,
) -> [Sample; 4] {
    match sampler.method() {
        Method::Level0 { .. } | Method::Isotropic { .. } => {
            unreachable!("the short methods take sample_quad_raw_short")
        }
        Method::Anisotropic { .. } => {
            anisotropic::sample_quad_anisotropic(texture, f, sampler, footprints, mask)
        }
        Method::Ewa { .. } => ewa::sample_quad_ewa(texture, f, sampler, footprints, mask),
        // Lane by lane (the probes' weights differ), every lane's setup first.
        Method::Feline { .. } => feline::sample_quad_feline(texture, f, sampler, footprints, mask),
    }
}

/// The short methods' quad lookups, in the format's raw units.
#[inline(always)]
fn sample_quad_raw_short<F: TexelRead>(
    texture: &Texture,
    f: F,
    sampler: &SamplerDescriptor,
    method: ShortMethod,
    quad: &QuadFootprints,
    mask: u8,
) -> QuadSamples {
    let four_lane = method.four_lane;
    match method.family {
        // GL_LINEAR: four bilinear lookups in level 0, side by side.
        ShortFamily::Level0 {
            filter: FilterMode::Linear,
        } if four_lane => isotropic_quad::sample_quad_level0_bilinear::<F, false>(texture, f, quad),
        // GL_NEAREST: four lanes' coordinates and wraps together.
        ShortFamily::Level0 {
            filter: FilterMode::Nearest,
        } if four_lane => isotropic_quad::sample_quad_level0_nearest::<F, false>(texture, f, quad),
        // A texture the four-lane lookups do not serve.
        ShortFamily::Level0 { filter } => QuadSamples::from_samples(&each_lane!(
            quad quad,
            mask,
            |fp| isotropic::sample_level0(texture, f, sampler, filter, fp.uv)
        )),
        ShortFamily::Isotropic {
            formula: LodFormula::Length,
        } => isotropic_quad::sample_quad::<F, false>(texture, f, sampler, quad, mask, four_lane),
        // The max-abs, min and mean formulas have no four-lane form.
        ShortFamily::Isotropic { formula } => QuadSamples::from_samples(&each_lane!(
            quad quad,
            mask,
            |fp| isotropic::sample(texture, f, sampler, formula, fp)
        )),
    }
}

/// A raw-unit sample converted to linear.
#[inline(always)]
fn finish<F: TexelRead>(f: F, mut s: Sample) -> Sample {
    s.color = f.finish(s.color);
    s
}

#[cfg(test)]
mod tests;
