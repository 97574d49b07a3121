//! A scene and how it is drawn: its geometry, projection, texture and clear colour, the
//! program that textures it (or shows its mip levels or cost), and the options of a
//! render.

use std::sync::Arc;

use glam::{Mat4, Vec4};

use crate::color::{rgba8_to_linear, ColorSpace};
use crate::framebuffer::{PixelFilter, RenderedImage};
use crate::mesh::Mesh;
use crate::pipeline::{
    Derivatives, DrawState, Fragment, Frame, Program, QuadFragment, RenderSettings, VertexInput,
};
use crate::sampler::nearest_level;
use crate::sampler::{self, AddressMode, Footprint, Sample, SamplerDescriptor};
use crate::sampler::{HotLookup, QuadSamples, ShortMethod};
use crate::texture::Texture;
use crate::viz::{level_color, level_color_continuous};
use crate::{Error, Result};

use super::camera::Camera;

/// How a scene's positions become clip coordinates.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Projection {
    /// Through a perspective camera.
    Camera(Camera),
    /// Positions are clip coordinates already (the homework's shape).
    Clip,
}

/// A textured scene: attribute 0 holds positions, attribute 1 texture coordinates (glTF
/// convention: v down).
#[derive(Clone)]
pub struct Scene {
    /// Name for reports.
    pub name: String,
    /// The geometry.
    pub mesh: Arc<Mesh>,
    /// The camera or clip-space geometry.
    pub projection: Projection,
    /// Clear colour as 8-bit RGBA (decoded with the texture's colour space).
    pub clear_color: [u8; 4],
    /// The texture.
    pub texture: Arc<Texture>,
    /// Address modes (u, v) of the scene's sampler.
    pub address_modes: (AddressMode, AddressMode),
    /// Size used when none is given.
    pub default_size: (u32, u32),
}

/// What a render writes per pixel.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum View {
    /// The filtered texture.
    #[default]
    Color,
    /// The rounded mip level, one colour per level.
    MipLevel,
    /// The continuous mip level, blended level colours.
    MipLevelContinuous,
    /// Texels fetched per pixel (the colour render; the caller maps its cost).
    Cost,
    /// The geometry in one constant colour (the homework's `fs_constant`); no texturing.
    Flat,
}

impl std::str::FromStr for View {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "color" | "colour" => Ok(View::Color),
            "mip-level" => Ok(View::MipLevel),
            "mip-level-continuous" => Ok(View::MipLevelContinuous),
            "cost" => Ok(View::Cost),
            "flat" => Ok(View::Flat),
            other => Err(Error::invalid(format!(
                "unknown view '{other}' (expected color, mip-level, mip-level-continuous, cost or flat)"
            ))),
        }
    }
}

/// The colour of [`View::Flat`] (linear RGBA).
pub(super) const FLAT_COLOR: Vec4 = Vec4::new(0.0, 0.3, 1.0, 1.0);

/// The scenes' program: `vs_texture_transform` and `fs_texture` (or a mip-level view) of
/// the starter API, with the uniforms resolved once instead of looked up by name per
/// fragment.
pub(crate) struct TexturedProgram {
    transform: Mat4,
    pub(super) texture: Arc<Texture>,
    pub(super) sampler: SamplerDescriptor,
    /// The sampler's method if its lookups are short, chosen once for every quad.
    pub(super) short_method: Option<ShortMethod>,
    /// The tile loop's copy for this draw, when one of them serves it (the colour and cost
    /// views only: the others map the lookups' results).
    pub(super) hot: Option<HotLookup>,
    pub(super) view: View,
}

impl Program for TexturedProgram {
    fn varying_count(&self) -> usize {
        2
    }

    fn vertex(&self, input: &VertexInput<'_>, varyings: &mut [f32]) -> Vec4 {
        let uv = input.attribute(1);
        varyings[0] = uv.x;
        varyings[1] = uv.y;
        self.transform * input.attribute(0)
    }

    fn fragment(&self, fragment: &mut Fragment<'_>) -> Vec4 {
        if self.view == View::Flat {
            return FLAT_COLOR;
        }
        let s = fragment.sample(&self.texture, &self.sampler, fragment.grad2(0));
        self.view_color(&s)
    }

    /// The program drawn through `dyn Program` (the views other than colour, and tests),
    /// not the tile loop's direct stage. The lookups go through [`sampler::sample_quad`],
    /// which chooses its code level itself; compiling them into this path as well was
    /// another copy of them in the library's build.
    fn fragment_quad(&self, quad: &mut QuadFragment<'_>) -> [Vec4; 4] {
        if self.view == View::Flat {
            return [FLAT_COLOR; 4];
        }
        let footprints = crate::lanes::per_lane!(|l| {
            let uv = quad.grad2(l, 0);
            Footprint {
                uv: uv.value,
                duv_dx: uv.ddx,
                duv_dy: uv.ddy,
            }
        });
        let (texture, sampler, mask) = (&self.texture, &self.sampler, quad.mask);
        let samples =
            QuadSamples::from_samples(&sampler::sample_quad(texture, sampler, &footprints, mask));
        let (out, texels) = self.view_colors(mask, &samples);
        // Only the shaded lanes' counts (`sample_quad` gives 0 for the others).
        quad.add_texels4(texels);
        out
    }
}

impl TexturedProgram {
    /// What the view shows for the lanes in `mask` of a quad's lookups, and their texel
    /// counts (the other lanes' are unspecified: the renderer does not read them).
    #[inline(always)]
    pub(super) fn view_colors(&self, mask: u8, samples: &QuadSamples) -> ([Vec4; 4], [u32; 4]) {
        if matches!(self.view, View::Color | View::Cost) {
            return (samples.colors, samples.texels);
        }
        let samples_of_lanes = samples.lane_samples(mask);
        let mut out = [Vec4::ZERO; 4];
        for l in crate::lanes::lanes_in(mask) {
            out[l] = self.view_color(&samples_of_lanes[l]);
        }
        (out, samples.texels)
    }

    /// What the view shows for a lookup's result.
    #[inline(always)]
    fn view_color(&self, s: &Sample) -> Vec4 {
        match self.view {
            View::Color | View::Cost => s.color,
            View::MipLevel => level_color(nearest_level(s.lod, usize::MAX)),
            View::MipLevelContinuous => level_color_continuous(s.lod),
            View::Flat => FLAT_COLOR,
        }
    }
}

/// How to render a scene.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Image width.
    pub width: u32,
    /// Image height.
    pub height: u32,
    /// Filter settings (address modes come from the scene).
    pub sampler: SamplerDescriptor,
    /// Samples per pixel.
    pub samples_per_pixel: u32,
    /// Resolve filter.
    pub pixel_filter: PixelFilter,
    /// Derivative mode.
    pub derivatives: Derivatives,
    /// Sample pattern seed.
    pub seed: u64,
    /// What to write.
    pub view: View,
}

impl RenderOptions {
    /// One sample per pixel, box resolve, quad derivatives, colour view.
    pub fn new(width: u32, height: u32, sampler: SamplerDescriptor) -> Self {
        RenderOptions {
            width,
            height,
            sampler,
            samples_per_pixel: 1,
            pixel_filter: PixelFilter::Box,
            derivatives: Derivatives::Quad,
            seed: 0,
            view: View::Color,
        }
    }
}

impl Scene {
    /// The frame that renders this scene with `opts` (not yet rendered).
    pub fn frame(&self, opts: &RenderOptions) -> Result<Frame> {
        let (mut frame, program, state) = self.frame_parts(opts)?;
        frame.draw_textured(self.mesh.clone(), Arc::new(program), state)?;
        Ok(frame)
    }

    /// [`Scene::frame`] with the scenes' program handed to `wrap` and drawn as any
    /// program is, through `dyn Program` (the level-of-detail view, and tests that shade
    /// it other ways).
    fn frame_with(
        &self,
        opts: &RenderOptions,
        wrap: impl FnOnce(TexturedProgram) -> Arc<dyn Program>,
    ) -> Result<Frame> {
        let (mut frame, program, state) = self.frame_parts(opts)?;
        frame.draw(self.mesh.clone(), wrap(program), state)?;
        Ok(frame)
    }

    /// The cleared frame, the scenes' program and the draw state for `opts`.
    fn frame_parts(&self, opts: &RenderOptions) -> Result<(Frame, TexturedProgram, DrawState)> {
        opts.sampler.validate()?;
        let settings = RenderSettings {
            width: opts.width,
            height: opts.height,
            samples_per_pixel: opts.samples_per_pixel,
            pixel_filter: opts.pixel_filter,
            derivatives: opts.derivatives,
            seed: opts.seed,
        };
        let mut frame = Frame::new(settings)?;
        let transform = match self.projection {
            Projection::Camera(c) => {
                c.validate()?;
                c.view_projection(opts.width as f32 / opts.height as f32)
            }
            Projection::Clip => Mat4::IDENTITY,
        };
        let sampler = SamplerDescriptor {
            address_mode_u: self.address_modes.0,
            address_mode_v: self.address_modes.1,
            ..opts.sampler
        };
        let program = TexturedProgram {
            transform,
            texture: self.texture.clone(),
            sampler,
            short_method: ShortMethod::of(&sampler),
            hot: match opts.view {
                View::Color | View::Cost => HotLookup::of(&self.texture, ShortMethod::of(&sampler)),
                _ => None,
            },
            view: opts.view,
        };
        frame.clear(self.clear_color_linear());
        let state = DrawState {
            depth_test: true,
            ..DrawState::default()
        };
        Ok((frame, program, state))
    }

    /// Renders the scene.
    pub fn render(&self, opts: &RenderOptions) -> Result<RenderedImage> {
        Ok(self.frame(opts)?.render())
    }

    /// The clear colour in the renderer's numbers.
    pub fn clear_color_linear(&self) -> Vec4 {
        rgba8_to_linear(self.clear_color, self.texture.color_space())
    }

    /// The colour space renders of this scene are written in (the texture's).
    pub fn color_space(&self) -> ColorSpace {
        self.texture.color_space()
    }

    /// Replaces the texture.
    pub fn with_texture(mut self, texture: Texture) -> Self {
        self.texture = Arc::new(texture);
        self
    }

    /// Replaces the camera (no effect on clip-space scenes).
    pub fn with_camera(mut self, camera: Camera) -> Self {
        if let Projection::Camera(_) = self.projection {
            self.projection = Projection::Camera(camera);
        }
        self
    }

    /// The camera, if the scene has one.
    pub fn camera(&self) -> Option<Camera> {
        match self.projection {
            Projection::Camera(c) => Some(c),
            Projection::Clip => None,
        }
    }
}

/// The scenes' program with each lookup's level of detail as its colour (red; alpha 1),
/// for [`Scene::level_of_detail`]. Shaded fragment by fragment (the trait's default
/// `fragment_quad`), which gives what the quad path gives (the test below).
struct LodProgram(TexturedProgram);

impl Program for LodProgram {
    fn varying_count(&self) -> usize {
        self.0.varying_count()
    }
    fn vertex(&self, input: &VertexInput<'_>, varyings: &mut [f32]) -> Vec4 {
        self.0.vertex(input, varyings)
    }
    fn fragment(&self, fragment: &mut Fragment<'_>) -> Vec4 {
        let s = fragment.sample(&self.0.texture, &self.0.sampler, fragment.grad2(0));
        Vec4::new(s.lod, 0.0, 0.0, 1.0)
    }
}

impl Scene {
    /// The level of detail (lambda, after the sampler's bias and clamps) of the lookup at
    /// each pixel's centre, row-major; NaN where the centre misses the geometry. One lookup
    /// per pixel whatever `opts.samples_per_pixel` says: the number the mip-level views
    /// draw as colours, for a front end that wants it as a number (the Python binding's
    /// `Image.mip_level`).
    pub fn level_of_detail(&self, opts: &RenderOptions) -> Result<Vec<f32>> {
        let opts = RenderOptions {
            samples_per_pixel: 1,
            pixel_filter: PixelFilter::Box,
            view: View::Color,
            ..*opts
        };
        let image = self
            .frame_with(&opts, |program| Arc::new(LodProgram(program)))?
            .render();
        Ok(image
            .pixels
            .iter()
            .zip(&image.coverage)
            .map(|(p, &c)| if c == 0 { f32::NAN } else { p.x })
            .collect())
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::Filter;

    /// The scenes' program shaded fragment by fragment: the trait's default
    /// `fragment_quad`, which calls `fragment` per lane.
    struct PerFragment(TexturedProgram);

    impl Program for PerFragment {
        fn varying_count(&self) -> usize {
            self.0.varying_count()
        }
        fn vertex(&self, input: &VertexInput<'_>, varyings: &mut [f32]) -> Vec4 {
            self.0.vertex(input, varyings)
        }
        fn fragment(&self, fragment: &mut Fragment<'_>) -> Vec4 {
            self.0.fragment(fragment)
        }
    }

    #[test]
    fn quad_shading_equals_fragment_by_fragment_shading() {
        // `TexturedProgram::fragment_quad` (four lookups together) must give exactly the
        // image and the texel counts of its own `fragment` run lane by lane.
        let scene = super::super::builtin("tunnel", ColorSpace::Srgb).unwrap();
        for derivatives in [Derivatives::Quad, Derivatives::Analytic] {
            for (filter, view) in [
                (Filter::Trilinear, View::Color),
                (Filter::Bilinear, View::Color),
                (Filter::Anisotropic(16), View::Color),
                (Filter::Ewa(16), View::Color),
                (Filter::Trilinear, View::MipLevelContinuous),
            ] {
                let opts = RenderOptions {
                    derivatives,
                    view,
                    ..RenderOptions::new(67, 45, filter.sampler())
                };
                let quads = scene.frame(&opts).unwrap().render();
                let lanes = scene
                    .frame_with(&opts, |program| Arc::new(PerFragment(program)))
                    .unwrap()
                    .render();
                assert!(
                    quads == lanes,
                    "{filter:?} {view:?} {derivatives:?}: quad shading differs"
                );
                assert!(quads.texels.iter().any(|&t| t > 0));
            }
        }
    }

    #[test]
    fn the_direct_quad_stage_renders_what_the_dyn_program_renders() {
        // `Scene::frame` hands the tile loop the textured program itself (its quad stage
        // compiled into the loop, or a `HotStage` for nearest, bilinear and the mip modes on
        // this linear texture, the mip modes shading their quads in pairs); drawn through
        // `dyn Program` instead, as any program is, the image, texel counts and coverage
        // must be the same bits. Every filter family, every mip mode, both derivative
        // modes, a multi-sample resolve and the views.
        let scene = super::super::builtin("tunnel", ColorSpace::Linear).unwrap();
        let filters = [
            Filter::Nearest,
            Filter::Bilinear,
            Filter::NearestMipNearest,
            Filter::BilinearMipNearest,
            Filter::NearestMipLinear,
            Filter::Trilinear,
            Filter::Anisotropic(16),
            Filter::Ewa(16),
            Filter::Feline(4),
        ];
        let mut compared = 0;
        for filter in filters {
            for derivatives in [Derivatives::Quad, Derivatives::Analytic] {
                for (spp, pixel_filter, view) in [
                    (1, PixelFilter::Box, View::Color),
                    (3, PixelFilter::Gaussian, View::Color),
                    (1, PixelFilter::Box, View::MipLevel),
                    (1, PixelFilter::Box, View::Flat),
                ] {
                    let opts = RenderOptions {
                        derivatives,
                        view,
                        samples_per_pixel: spp,
                        pixel_filter,
                        seed: 3,
                        ..RenderOptions::new(45, 37, filter.sampler())
                    };
                    let direct = scene.frame(&opts).unwrap().render();
                    let through_dyn = scene
                        .frame_with(&opts, |program| Arc::new(program))
                        .unwrap()
                        .render();
                    assert!(
                        direct == through_dyn,
                        "{filter:?} {derivatives:?} {spp} spp {view:?}: the two paths differ"
                    );
                    assert!(direct.coverage.iter().any(|&c| c > 0));
                    compared += 1;
                }
            }
        }
        assert_eq!(compared, 72);
    }

    #[test]
    fn the_hot_stages_serve_the_plain_filters_on_linear_8_bit_textures() {
        // Which draws the tile loop's own copies take (`HotStage`); the test above holds
        // their images to the generic stage's, through `dyn Program`.
        let hot = |space: ColorSpace, filter: Filter, view: View| {
            let scene = super::super::builtin("tunnel", space).unwrap();
            let opts = RenderOptions {
                view,
                ..RenderOptions::new(8, 8, filter.sampler())
            };
            scene.frame_parts(&opts).unwrap().1.hot
        };
        let linear = ColorSpace::Linear;
        assert_eq!(
            hot(linear, Filter::Nearest, View::Color),
            Some(HotLookup::Nearest)
        );
        assert_eq!(
            hot(linear, Filter::Bilinear, View::Cost),
            Some(HotLookup::Bilinear)
        );
        for filter in [
            Filter::Trilinear,
            Filter::BilinearMipNearest,
            Filter::NearestMipLinear,
        ] {
            assert_eq!(hot(linear, filter, View::Color), Some(HotLookup::Isotropic));
        }
        // Long lookups, sRGB texels and the views that map the lookups take the generic
        // stage.
        assert_eq!(hot(linear, Filter::Anisotropic(16), View::Color), None);
        assert_eq!(hot(linear, Filter::Ewa(16), View::Color), None);
        assert_eq!(hot(ColorSpace::Srgb, Filter::Trilinear, View::Color), None);
        assert_eq!(hot(linear, Filter::Trilinear, View::MipLevel), None);
        assert_eq!(hot(linear, Filter::Nearest, View::Flat), None);
    }

    #[test]
    fn level_of_detail_is_what_the_mip_level_view_draws() {
        // Independent of the new program: the mip-level view colours each pixel by the
        // rounded level of its lookup, so the numbers must round to the view's colours.
        let scene = super::super::builtin("grazing-plane", ColorSpace::Srgb).unwrap();
        for filter in [Filter::Trilinear, Filter::Anisotropic(16), Filter::Ewa(16)] {
            let opts = RenderOptions::new(64, 48, filter.sampler());
            let lod = scene.level_of_detail(&opts).unwrap();
            let view = scene
                .render(&RenderOptions {
                    view: View::MipLevel,
                    ..opts
                })
                .unwrap();
            assert_eq!(lod.len(), 64 * 48);
            let mut covered = 0;
            for (i, &l) in lod.iter().enumerate() {
                if view.coverage[i] == 0 {
                    assert!(l.is_nan(), "{filter}: sky pixel {i} has a level");
                    continue;
                }
                covered += 1;
                assert!(l >= 0.0, "{filter}: pixel {i} lod {l}");
                assert_eq!(view.pixels[i], level_color(nearest_level(l, usize::MAX)));
            }
            assert!(covered > 64 * 48 / 3);
            // The plane recedes: the far rows read coarser levels than the near ones.
            let row_mean = |y: usize| {
                let v: Vec<f32> = lod[y * 64..(y + 1) * 64]
                    .iter()
                    .copied()
                    .filter(|l| !l.is_nan())
                    .collect();
                v.iter().sum::<f32>() / v.len() as f32
            };
            assert!(row_mean(30) > row_mean(47) + 0.5, "{filter}");
        }
    }
}
