//! The sampler state and the values a lookup takes and returns: a leaf module (it imports
//! no other part of `sampler`), so that every filter family can import these types from
//! here without importing the dispatch page (`sampler/mod.rs`) that imports the filters.
//!
//! The names follow wgpu's `SamplerDescriptor`; `docs/design.md` gives the conventions
//! (uv in `[0, 1]` maps to the image, (0, 0) at the top-left texel's corner).

use glam::{Vec2, Vec4};

/// How texels are combined within one mip level (wgpu's `FilterMode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum FilterMode {
    /// The texel containing the sample point.
    #[default]
    Nearest,
    /// Bilinear interpolation of the four nearest texel centres.
    Linear,
}

/// How mip levels are used when minifying.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum MipmapFilter {
    /// No mipmapping: minification reads level 0 (GL_NEAREST / GL_LINEAR min filters).
    #[default]
    None,
    /// The level nearest to lambda (the lecture's "rounded level").
    Nearest,
    /// Blend of the two levels around lambda (the lecture's "continuous level").
    Linear,
}

/// What happens to texture coordinates outside `[0, 1]` (wgpu's `AddressMode`).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum AddressMode {
    /// The texture tiles (GL_REPEAT).
    #[default]
    Repeat,
    /// The texture tiles, every other copy mirrored (GL_MIRRORED_REPEAT).
    MirrorRepeat,
    /// Coordinates clamp to the edge texels (GL_CLAMP_TO_EDGE).
    ClampToEdge,
    /// Texels outside the image read the border colour (GL_CLAMP_TO_BORDER).
    ClampToBorder,
}

/// Which formula turns the footprint into the scale factor rho.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum LodFormula {
    /// rho = max(|(du/dx, dv/dx)|, |(du/dy, dv/dy)|) in texels: the specification's
    /// exact vector lengths (the lecture's second formula).
    #[default]
    Length,
    /// rho = max(|du/dx|, |dv/dx|, |du/dy|, |dv/dy|) in texels (the lecture's first formula).
    MaxAbs,
    /// rho = min(|(du/dx, dv/dx)|, |(du/dy, dv/dy)|): the shorter direction's length, the
    /// lecture's "why not min?" (aliases along the longer direction; for the figure).
    Min,
    /// rho = (|(du/dx, dv/dx)| + |(du/dy, dv/dy)|) / 2: the mean of the two directions'
    /// lengths, the lecture's "or average?" (for the figure).
    Mean,
}

impl std::str::FromStr for LodFormula {
    type Err = crate::Error;
    fn from_str(s: &str) -> crate::Result<Self> {
        match s {
            "length" => Ok(LodFormula::Length),
            "max-abs" | "max_abs" => Ok(LodFormula::MaxAbs),
            "min" => Ok(LodFormula::Min),
            "mean" => Ok(LodFormula::Mean),
            other => Err(crate::Error::invalid(format!(
                "unknown lod formula '{other}' (expected length, max-abs, min or mean)"
            ))),
        }
    }
}

/// The weights of the elliptical weighted average ([`SamplerDescriptor::ewa_kernel`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum EwaKernel {
    /// pbrt-v4's: the ellipse of the derivative vectors (the pixel as a disc of radius
    /// 1 pixel), weights exp(-2 r^2) - exp(-2): a per-axis standard deviation of 0.37 pixel,
    /// sharper than the reference's pixel. Filter `ewa-pbrt`.
    Pbrt,
    /// The reference's own pixel filter ([`crate::framebuffer::PixelFilter::Gaussian`],
    /// sigma 0.5 pixel truncated at 1.5): the footprint's true ellipse (the Jacobian's
    /// singular values) scaled to the filter's radius, weights
    /// exp(-R^2 r^2 / (2 sigma^2)) - exp(-R^2 / (2 sigma^2)), the level from the true minor
    /// axis, half a level finer (`ewa.rs`: `PIXEL_GAUSSIAN_LEVEL_OFFSET`). The default, and
    /// filter `ewa` (docs/design.md says which measurements chose it).
    #[default]
    PixelGaussian,
}

/// Largest eccentricity clamp of an EWA sampler (`ewa64`). Past 16 only the photographs'
/// horizon rows change: measured on the grazing plane at 256x256, `ewa32` lifts the
/// astronaut photograph 1.6 dB over `ewa` for 13 % more texels, and the checker not at all
/// (docs/design.md, "Choosing the defaults from the curves").
pub const MAX_EWA_ECCENTRICITY: u16 = 64;

/// Everything that decides how a lookup filters, with wgpu's field names.
/// Which filter the fields select is [`SamplerDescriptor::method`], on the dispatch page
/// (`sampler/mod.rs`).
///
/// ```
/// use texfilter::sampler::{Filter, SamplerDescriptor, MipmapFilter};
/// let trilinear: SamplerDescriptor = Filter::Trilinear.sampler();
/// assert_eq!(trilinear.mipmap_filter, MipmapFilter::Linear);
/// assert_eq!(trilinear.anisotropy_clamp, 1);
/// ```
#[derive(Clone, Copy, Debug, PartialEq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(default)
)]
pub struct SamplerDescriptor {
    /// Address mode along u.
    pub address_mode_u: AddressMode,
    /// Address mode along v.
    pub address_mode_v: AddressMode,
    /// Filter when lambda <= 0.
    pub mag_filter: FilterMode,
    /// Filter within a level when lambda > 0.
    pub min_filter: FilterMode,
    /// How levels are chosen and blended.
    pub mipmap_filter: MipmapFilter,
    /// Lowest level of detail (default 0).
    pub lod_min_clamp: f32,
    /// Highest level of detail (default 32).
    pub lod_max_clamp: f32,
    /// Added to lambda before clamping (default 0).
    pub lod_bias: f32,
    /// Largest anisotropy ratio filtered (1 = isotropic, up to 16; an EWA sampler's
    /// eccentricity clamp goes up to [`MAX_EWA_ECCENTRICITY`]).
    pub anisotropy_clamp: u16,
    /// Colour of texels outside the image with [`AddressMode::ClampToBorder`] (linear RGBA).
    pub border_color: [f32; 4],
    /// Scale-factor formula for lambda.
    pub lod_formula: LodFormula,
    /// Elliptical weighted average instead of the GPU-style probes
    /// (`anisotropy_clamp` then bounds the ellipse's eccentricity).
    pub ewa: bool,
    /// The weights and ellipse of the elliptical weighted average (with `ewa`).
    pub ewa_kernel: EwaKernel,
    /// Feline (McCormack et al. 1999) instead of the GPU-style probes: isotropic probes
    /// along the ellipse's true major axis, Gaussian-weighted (`anisotropy_clamp` bounds
    /// the eccentricity and the probes; `ewa` overrides it).
    pub feline: bool,
}

impl Default for SamplerDescriptor {
    fn default() -> Self {
        SamplerDescriptor {
            address_mode_u: AddressMode::Repeat,
            address_mode_v: AddressMode::Repeat,
            mag_filter: FilterMode::Linear,
            min_filter: FilterMode::Linear,
            mipmap_filter: MipmapFilter::Linear,
            lod_min_clamp: 0.0,
            lod_max_clamp: 32.0,
            lod_bias: 0.0,
            anisotropy_clamp: 1,
            border_color: [0.0, 0.0, 0.0, 0.0],
            lod_formula: LodFormula::Length,
            ewa: false,
            ewa_kernel: EwaKernel::PixelGaussian,
            feline: false,
        }
    }
}

impl SamplerDescriptor {
    /// Every lookup at mip level `k`, as GLSL's `textureLod(k)` with a trilinear sampler
    /// (the lecture's "everything at level k"): bilinear within the level, a fractional `k`
    /// blended between the two levels around it, and `k` = 0 is exactly bilinear at level
    /// 0. Both lod clamps are `k`, so lambda is `k` whatever the footprint. A `k` beyond the
    /// texture's last level reads the last level, as GL clamps; NaN, infinite or negative
    /// `k` is an error.
    ///
    /// ```
    /// use texfilter::sampler::SamplerDescriptor;
    /// let s = SamplerDescriptor::at_mip_level(2.5).unwrap();
    /// assert_eq!((s.lod_min_clamp, s.lod_max_clamp), (2.5, 2.5));
    /// assert!(SamplerDescriptor::at_mip_level(-1.0).is_err());
    /// assert!(SamplerDescriptor::at_mip_level(f32::NAN).is_err());
    /// ```
    pub fn at_mip_level(k: f32) -> crate::Result<Self> {
        if !(k.is_finite() && k >= 0.0) {
            return Err(crate::Error::invalid(format!(
                "mip level {k}: must be a finite number >= 0 (0 is the full-size level)"
            )));
        }
        Ok(SamplerDescriptor {
            lod_min_clamp: k,
            lod_max_clamp: k,
            ..SamplerDescriptor::default()
        })
    }

    /// Checks the ranges that the filters rely on.
    ///
    /// ```
    /// use texfilter::sampler::{Filter, SamplerDescriptor, MAX_EWA_ECCENTRICITY};
    /// let ewa = SamplerDescriptor { anisotropy_clamp: MAX_EWA_ECCENTRICITY, ..Filter::Ewa(16).sampler() };
    /// assert!(ewa.validate().is_ok());
    /// let probes = SamplerDescriptor { anisotropy_clamp: 32, ..Filter::Anisotropic(16).sampler() };
    /// assert!(probes.validate().is_err()); // the GPU-style probes stop at 16, as EXT's do
    /// ```
    pub fn validate(&self) -> crate::Result<()> {
        // EWA walks every texel of its ellipse, so its clamp bounds work and blur, not a
        // probe count: it may open further than the probes' 16.
        let max = if self.ewa { MAX_EWA_ECCENTRICITY } else { 16 };
        if !(1..=max).contains(&self.anisotropy_clamp) {
            return Err(crate::Error::invalid(format!(
                "anisotropy_clamp {} out of range 1..={max}",
                self.anisotropy_clamp
            )));
        }
        let ordered = self.lod_min_clamp <= self.lod_max_clamp; // false for NaN too
        if !ordered || !self.lod_bias.is_finite() {
            return Err(crate::Error::invalid(format!(
                "lod clamps [{}, {}] and bias {} must be ordered and finite",
                self.lod_min_clamp, self.lod_max_clamp, self.lod_bias
            )));
        }
        Ok(())
    }
}

/// A pixel's footprint in texture space: the sample point and its screen derivatives, all
/// in normalized texture coordinates (1 = the texture's width or height).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct Footprint {
    /// Sample point.
    pub uv: Vec2,
    /// d(uv)/dx: change of uv one pixel to the right.
    pub duv_dx: Vec2,
    /// d(uv)/dy: change of uv one pixel down.
    pub duv_dy: Vec2,
}

/// A quad's four footprints side by side: lane l of each vector is lane l's (the lanes of
/// `crate::lanes`).
///
/// Why: the quad lookups compute with the lanes as vectors (four levels of detail at once,
/// four coordinates floored and wrapped at once), and the rasterizer interpolates them as
/// vectors; passing [`Footprint`]s between the two took each lane's values apart and put
/// them back together, about a tenth of a nearest frame's instructions.
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct QuadFootprints {
    /// u of each lane's sample point.
    pub u: Vec4,
    /// v of each lane's sample point.
    pub v: Vec4,
    /// du/dx of each lane.
    pub du_dx: Vec4,
    /// dv/dx of each lane.
    pub dv_dx: Vec4,
    /// du/dy of each lane.
    pub du_dy: Vec4,
    /// dv/dy of each lane.
    pub dv_dy: Vec4,
}

impl QuadFootprints {
    /// The four footprints as vectors.
    ///
    /// ```
    /// use glam::{Vec2, Vec4};
    /// use texfilter::sampler::{Footprint, QuadFootprints};
    /// let lane = |l: f32| Footprint {
    ///     uv: Vec2::new(l, 10.0 + l),
    ///     duv_dx: Vec2::splat(0.5),
    ///     duv_dy: Vec2::ZERO,
    /// };
    /// let quad = QuadFootprints::from_lanes(&[lane(0.0), lane(1.0), lane(2.0), lane(3.0)]);
    /// assert_eq!(quad.v, Vec4::new(10.0, 11.0, 12.0, 13.0));
    /// assert_eq!(quad.lane(2), lane(2.0));
    /// ```
    #[inline(always)]
    pub fn from_lanes(footprints: &[Footprint; 4]) -> Self {
        // (Macros, not closures: see `crate::lanes::per_lane`.)
        macro_rules! lanes {
            ($($field:ident).+) => {
                Vec4::new(
                    footprints[0].$($field).+,
                    footprints[1].$($field).+,
                    footprints[2].$($field).+,
                    footprints[3].$($field).+,
                )
            };
        }
        QuadFootprints {
            u: lanes!(uv.x),
            v: lanes!(uv.y),
            du_dx: lanes!(duv_dx.x),
            dv_dx: lanes!(duv_dx.y),
            du_dy: lanes!(duv_dy.x),
            dv_dy: lanes!(duv_dy.y),
        }
    }

    /// Lane `l`'s footprint (`l` below 4).
    #[inline(always)]
    pub fn lane(&self, l: usize) -> Footprint {
        macro_rules! at {
            ($v:expr) => {
                $v.to_array()[l & 3]
            };
        }
        Footprint {
            uv: Vec2::new(at!(self.u), at!(self.v)),
            duv_dx: Vec2::new(at!(self.du_dx), at!(self.dv_dx)),
            duv_dy: Vec2::new(at!(self.du_dy), at!(self.dv_dy)),
        }
    }

    /// The four footprints, lane by lane.
    #[inline(always)]
    pub fn lanes(&self) -> [Footprint; 4] {
        [self.lane(0), self.lane(1), self.lane(2), self.lane(3)]
    }
}

/// The result of a lookup.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sample {
    /// Filtered linear RGBA.
    pub color: Vec4,
    /// Texels fetched to make it (the cost measure).
    pub texels: u32,
    /// The level of detail used (continuous; 0 when magnifying), for the mip-level views.
    pub lod: f32,
}

/// A quad's four lookups as the quad paths produce them: colours, texel counts and levels
/// of detail of lanes 0..4, meaningful only for the lanes in the caller's mask (the others
/// hold whatever the vector arithmetic gave them: [`QuadSamples::lane_samples`] sets them to
/// [`NO_SAMPLE`] for the public lookups).
///
/// Why: a [`Sample`] per lane, each set behind a test of its mask bit, was most of what a
/// nearest lookup cost after the texel loads; the renderer reads only the masked lanes.
#[derive(Clone, Copy, Debug)]
pub(crate) struct QuadSamples {
    pub colors: [Vec4; 4],
    pub texels: [u32; 4],
    pub lods: [f32; 4],
}

impl QuadSamples {
    /// The lanes of `samples` as they are.
    #[inline(always)]
    pub(crate) fn from_samples(samples: &[Sample; 4]) -> Self {
        macro_rules! lanes {
            ($field:ident) => {
                [
                    samples[0].$field,
                    samples[1].$field,
                    samples[2].$field,
                    samples[3].$field,
                ]
            };
        }
        QuadSamples {
            colors: lanes!(color),
            texels: lanes!(texels),
            lods: lanes!(lod),
        }
    }

    /// The lanes in `mask` as samples, the others [`NO_SAMPLE`].
    #[inline(always)]
    pub(crate) fn lane_samples(&self, mask: u8) -> [Sample; 4] {
        let mut out = [NO_SAMPLE; 4];
        for l in crate::lanes::lanes_in(mask) {
            out[l] = Sample {
                color: self.colors[l],
                texels: self.texels[l],
                lod: self.lods[l],
            };
        }
        out
    }
}

/// What a lane outside a quad's mask returns.
pub(super) const NO_SAMPLE: Sample = Sample {
    color: Vec4::ZERO,
    texels: 0,
    lod: 0.0,
};
