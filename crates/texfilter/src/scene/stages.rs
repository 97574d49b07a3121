//! The scenes' program as the tile loop's quad stage ([`QuadStage`]): compiled into the
//! loop itself, through the program's own lookups, or through a [`HotStage`] whose
//! lookup is fixed at compile time (nearest, bilinear and the isotropic mip modes on a
//! linear 8-bit texture: [`HotLookup`]).

use glam::Vec4;

use super::render::{TexturedProgram, FLAT_COLOR};
use super::View;
use crate::pipeline::{Derivatives, Program, QuadFragment};
use crate::raster::quads::{rasterize_into, PassBuffer, QuadStage};
use crate::raster::{DepthFunc, SetupTriangle};
use crate::sampler::{self, HotLookup, QuadFootprints};

/// The tile loop calls the quad stage directly, compiled into its own copies
/// ([`crate::pipeline::Frame::draw_textured`]).
impl QuadStage for TexturedProgram {
    /// Not called: the program reads uv alone (`FOOTPRINTS_ONLY`). Out of line, through
    /// [`Program::fragment_quad`], so that the tile loop holds one copy of the lookups.
    fn shade(&self, quad: &mut QuadFragment<'_>) -> [Vec4; 4] {
        self.fragment_quad(quad)
    }

    /// The program reads varyings 0 and 1 (uv) and nothing else of the quad.
    const FOOTPRINTS_ONLY: bool = true;

    #[inline(always)]
    fn shade_footprints(&self, mask: u8, quad: &QuadFootprints) -> ([Vec4; 4], [u32; 4]) {
        if self.view == View::Flat {
            return ([FLAT_COLOR; 4], [0; 4]);
        }
        let (texture, sampler, method) = (&self.texture, &self.sampler, self.short_method);
        let samples = sampler::sample_quad_short_inline(texture, sampler, method, quad, mask);
        self.view_colors(mask, &samples)
    }
}

/// The textured program with its lookup fixed at compile time, `LOOKUP` one of the
/// [`HotLookup`] constants: what [`TexturedProgram::rasterize_into`] picks in the tile
/// loop's x86-64-v3 copy (`V3`, from `dispatch!`) for a draw whose [`TexturedProgram::hot`]
/// is set. Its own copy of the raster loop, with no branch per quad on the method, the
/// format or the view.
struct HotStage<'a, const LOOKUP: u8, const V3: bool>(&'a TexturedProgram);

impl<const LOOKUP: u8, const V3: bool> QuadStage for HotStage<'_, LOOKUP, V3> {
    /// Not called (`FOOTPRINTS_ONLY`), as for [`TexturedProgram`].
    fn shade(&self, quad: &mut QuadFragment<'_>) -> [Vec4; 4] {
        self.0.fragment_quad(quad)
    }

    const FOOTPRINTS_ONLY: bool = true;

    #[inline(always)]
    fn shade_footprints(&self, mask: u8, quad: &QuadFootprints) -> ([Vec4; 4], [u32; 4]) {
        let program = self.0;
        let samples =
            sampler::sample_quad_hot::<LOOKUP, V3>(&program.texture, &program.sampler, quad, mask);
        // The colour and cost views show the lookups as they are.
        (samples.colors, samples.texels)
    }

    /// The isotropic lookups (the mip modes, and samplers without mipmaps whose two filters
    /// differ) pair their quads stage by stage, bilinear in one pass of the AVX2 kernel
    /// (3.00 -> 2.67 ms a 1024x1024 frame); nearest does not (its lookups one after the
    /// other were no faster).
    const PAIRS: bool = LOOKUP != HotLookup::NEAREST;

    #[inline(always)]
    fn shade_footprints_pair(
        &self,
        masks: [u8; 2],
        quads: [&QuadFootprints; 2],
    ) -> [([Vec4; 4], [u32; 4]); 2] {
        let program = self.0;
        let [a, b] = sampler::sample_quad_hot_pair::<LOOKUP, V3>(
            &program.texture,
            &program.sampler,
            quads,
            masks,
        );
        [(a.colors, a.texels), (b.colors, b.texels)]
    }
}

impl TexturedProgram {
    /// Rasterizes one of this program's triangles into `pass` (the tile loop's call,
    /// compiled into its code levels): through a [`HotStage`] when one serves the draw,
    /// else through the program's own quad stage.
    #[inline(always)]
    pub(crate) fn rasterize_into<const V3: bool>(
        &self,
        pass: &mut PassBuffer,
        tri: &SetupTriangle,
        qf: &[[f32; 3]],
        depth_test: Option<DepthFunc>,
        derivatives: Derivatives,
    ) {
        macro_rules! hot {
            ($lookup:expr) => {
                rasterize_into(
                    pass,
                    tri,
                    qf,
                    &HotStage::<{ $lookup }, V3>(self),
                    depth_test,
                    derivatives,
                )
            };
        }
        // Only the v3 copy has hot stages: each is a raster loop of its own, and with them
        // in the baseline copy too the library took 2.3 times as long to compile as without
        // (119 s against 53 s, release); the baseline runs on CPUs older than 2013 to 2015
        // and where `TEXFILTER_DISPATCH=portable` asks for it. (The arms below are still
        // instantiated for `V3 = false`, unreachable; the compiler drops them early, as the
        // build time with this test in place, 67 s, shows.)
        let hot = if V3 { self.hot } else { None };
        match hot {
            Some(HotLookup::Nearest) => hot!(HotLookup::NEAREST),
            Some(HotLookup::Bilinear) => hot!(HotLookup::BILINEAR),
            Some(HotLookup::Isotropic) => hot!(HotLookup::ISOTROPIC),
            None => rasterize_into(pass, tri, qf, self, depth_test, derivatives),
        }
    }
}
