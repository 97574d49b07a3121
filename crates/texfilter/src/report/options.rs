//! What a comparison renders and how: the filters, the reference, the LOD settings.

use crate::framebuffer::PixelFilter;
use crate::pipeline::Derivatives;
use crate::reference::ReferenceOptions;
use crate::sampler::{Filter, LodFormula, SamplerDescriptor};
use crate::scene::{RenderOptions, View};
use crate::{Error, Result};

/// What to compare and how.
#[derive(Clone, Debug, PartialEq)]
pub struct CompareOptions {
    /// The filters, in the order they are reported.
    pub filters: Vec<Filter>,
    /// The reference (its size is the size of every render).
    pub reference: ReferenceOptions,
    /// Derivatives of the filters' renders.
    pub derivatives: Derivatives,
    /// Scale-factor formula of the filters.
    pub lod_formula: LodFormula,
    /// Level-of-detail bias of the filters.
    pub lod_bias: f32,
    /// Renders timed per filter (the median is reported).
    pub timing_repeats: u32,
    /// Pixel filters of further references that every filter is also scored against
    /// (PSNR over their fully covered pixels), so a verdict that hinges on the kernel shows.
    /// The main reference's own filter is skipped if listed.
    pub other_references: Vec<PixelFilter>,
    /// LOD biases (added to `lod_bias`) at which each family of mipmapped filters is also
    /// measured, to draw quality against cost as a curve: sharper levels cost more texels
    /// and may alias. Empty: no curves.
    pub lod_bias_curve: Vec<f32>,
}

impl CompareOptions {
    /// Every filter of docs/design.md against the default reference at the given size.
    pub fn new(width: u32, height: u32) -> Self {
        CompareOptions {
            filters: Filter::ALL.to_vec(),
            reference: ReferenceOptions::new(width, height),
            derivatives: Derivatives::Quad,
            lod_formula: LodFormula::default(),
            lod_bias: 0.0,
            timing_repeats: 3,
            other_references: vec![PixelFilter::Box, PixelFilter::Tent],
            lod_bias_curve: vec![0.0, -0.5, -1.0, -1.5],
        }
    }

    /// The sampler of `filter` with these LOD settings.
    pub fn sampler(&self, filter: Filter) -> SamplerDescriptor {
        SamplerDescriptor {
            lod_formula: self.lod_formula,
            lod_bias: self.lod_bias,
            ..filter.sampler()
        }
    }

    /// The render options of `filter`: one sample per pixel at its centre, like a GPU.
    pub fn render_options(&self, filter: Filter, view: View) -> RenderOptions {
        RenderOptions {
            derivatives: self.derivatives,
            view,
            ..RenderOptions::new(
                self.reference.width,
                self.reference.height,
                self.sampler(filter),
            )
        }
    }

    /// The further references' pixel filters, without the main one, each once.
    pub fn other_reference_filters(&self) -> Vec<PixelFilter> {
        let mut out: Vec<PixelFilter> = Vec::new();
        for &f in &self.other_references {
            if f != self.reference.pixel_filter && !out.contains(&f) {
                out.push(f);
            }
        }
        out
    }

    /// The filters that stand for their family in verdicts and curves
    /// (`representatives`).
    pub fn representative_filters(&self) -> Vec<Filter> {
        representatives(&self.filters)
            .into_iter()
            .map(|i| self.filters[i])
            .collect()
    }

    /// Checks everything that can be checked before rendering.
    pub fn validate(&self) -> Result<()> {
        if self.filters.is_empty() {
            return Err(Error::invalid("no filters to compare"));
        }
        let r = &self.reference;
        crate::framebuffer::check_size(r.width, r.height)?;
        if !(1..=1 << 16).contains(&r.samples_per_pixel) {
            return Err(Error::invalid(format!(
                "reference samples per pixel {} out of range (1 to 65536)",
                r.samples_per_pixel
            )));
        }
        if !self.lod_bias.is_finite() {
            return Err(Error::invalid("LOD bias must be finite"));
        }
        for &f in &self.filters {
            self.sampler(f).validate()?;
        }
        Ok(())
    }
}

/// Indices of the filters that stand for their family: the mipmapped ones (nearest and
/// bilinear alias against every reference alike), and of a family listed more than once
/// (`aniso2` to `aniso16`) the last one: the largest clamp.
pub(super) fn representatives(filters: &[Filter]) -> Vec<usize> {
    let family = |i: usize| std::mem::discriminant(&filters[i]);
    (0..filters.len())
        .filter(|&i| filters[i].sampler().mipmap_filter != crate::sampler::MipmapFilter::None)
        .filter(|&i| !(i + 1..filters.len()).any(|j| family(j) == family(i)))
        .collect()
}
