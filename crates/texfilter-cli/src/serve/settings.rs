//! A render request's query parameters turned into the command line's validated types.
//!
//! The parameters are `texfilter render`'s flags with `_` for `-` (`lod_bias`,
//! `pixel_filter`, ...), validated by the same parsers, plus what only the explorer has:
//! the `error`, `flip` and `reference` views, the reference's own settings (`ref_spp`,
//! `ref_pixel_filter`), uploaded `texture` ids, and `client`/`seq` for newest-wins.
//! Unknown parameters are an error, so a typo does not silently render the default.

use std::collections::HashMap;

use texfilter::color::ColorSpace;
use texfilter::framebuffer::PixelFilter;
use texfilter::reference::ReferenceOptions;
use texfilter::sampler::Filter;
use texfilter::scene::View;
use texfilter::texture::DownsampleFilter;

use super::error::{ApiError, ApiResult};
use super::gate::Ticket;
use super::Limits;
use crate::args::{parse_pixel_filter, parse_size, parse_vec3, CameraOverride, Sampling};

/// Every parameter a render request may carry.
pub const PARAMETERS: [&str; 21] = [
    "scene",
    "texture",
    "mip_filter_kernel",
    "color",
    "size",
    "eye",
    "target",
    "fov",
    "filter",
    "view",
    "spp",
    "pixel_filter",
    "derivatives",
    "lod_formula",
    "lod_bias",
    "mip_level",
    "seed",
    "ref_spp",
    "ref_pixel_filter",
    "client",
    "seq",
];

/// What a request shows.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Shown {
    /// One of `texfilter render`'s views.
    Render(View),
    /// Per-pixel error against the reference: mean absolute 8-bit difference as a heat map.
    Error,
    /// The FLIP map against the reference (the report's error picture).
    Flip,
    /// The reference itself.
    Reference,
}

impl Shown {
    fn parse(s: &str) -> ApiResult<Self> {
        Ok(match s {
            "error" => Shown::Error,
            "flip" => Shown::Flip,
            "reference" => Shown::Reference,
            other => Shown::Render(other.parse::<View>().map_err(|e| {
                ApiError::bad_request(format!("view: {e} (or error, flip, reference)"))
            })?),
        })
    }
}

/// Which scene: a built-in name or an upload id, and an uploaded texture replacing its own.
#[derive(Clone, Debug, PartialEq, Eq)]
pub struct SceneChoice {
    pub scene: String,
    pub texture: Option<String>,
    pub color: ColorSpace,
    pub kernel: DownsampleFilter,
}

/// A validated render request.
#[derive(Clone, Debug)]
pub struct RenderRequest {
    pub choice: SceneChoice,
    pub camera: CameraOverride,
    pub size: Option<(u32, u32)>,
    pub filter: Filter,
    pub shown: Shown,
    pub spp: u32,
    pub pixel_filter: PixelFilter,
    pub sampling: Sampling,
    /// Every lookup at this mip level (`texfilter render --mip-level`), instead of the
    /// filter's own level choice.
    pub mip_level: Option<f32>,
    /// The reference's samples per pixel and pixel filter (size and seed are the render's).
    pub reference_spp: u32,
    pub reference_pixel_filter: PixelFilter,
    pub ticket: Ticket,
}

impl RenderRequest {
    /// Validates the query; every error names its parameter.
    pub fn parse(q: &HashMap<String, String>, limits: &Limits) -> ApiResult<Self> {
        if let Some(unknown) = q.keys().find(|k| !PARAMETERS.contains(&k.as_str())) {
            return Err(ApiError::bad_request(format!(
                "unknown parameter '{unknown}' (expected: {})",
                PARAMETERS.join(", ")
            )));
        }
        let get = |k: &str| q.get(k).map(|v| v.trim()).filter(|v| !v.is_empty());
        let or = |k: &str, d: &'static str| get(k).unwrap_or(d);
        let choice = SceneChoice {
            scene: or("scene", "grazing-plane").to_string(),
            texture: get("texture").map(str::to_string),
            color: or("color", "srgb").parse().map_err(named("color"))?,
            kernel: or("mip_filter_kernel", "box")
                .parse()
                .map_err(named("mip_filter_kernel"))?,
        };
        let camera = CameraOverride {
            eye: get("eye")
                .map(parse_vec3)
                .transpose()
                .map_err(anyhow_named("eye"))?,
            target: get("target")
                .map(parse_vec3)
                .transpose()
                .map_err(anyhow_named("target"))?,
            fov: get("fov").map(|f| number::<f32>("fov", f)).transpose()?,
        };
        let size = get("size")
            .map(parse_size)
            .transpose()
            .map_err(anyhow_named("size"))?;
        if let Some((w, h)) = size {
            if w.max(h) > limits.max_image_side {
                return Err(ApiError::bad_request(format!(
                    "size: {w}x{h} above this server's limit of {0}x{0}",
                    limits.max_image_side
                )));
            }
        }
        let spp = get("spp")
            .map(|s| number::<u32>("spp", s))
            .transpose()?
            .unwrap_or(1);
        if !(1..=limits.max_spp).contains(&spp) {
            return Err(ApiError::bad_request(format!(
                "spp: {spp} out of range (1 to {})",
                limits.max_spp
            )));
        }
        let reference_spp = get("ref_spp")
            .map(|s| number::<u32>("ref_spp", s))
            .transpose()?
            .unwrap_or(texfilter::reference::DEFAULT_SPP);
        if !(1..=limits.max_reference_spp).contains(&reference_spp) {
            return Err(ApiError::bad_request(format!(
                "ref_spp: {reference_spp} out of range (1 to {})",
                limits.max_reference_spp
            )));
        }
        let lod_bias = get("lod_bias")
            .map(|s| number::<f32>("lod_bias", s))
            .transpose()?
            .unwrap_or(0.0);
        let sampling = crate::args::SamplingArgs {
            derivatives: or("derivatives", "quad").to_string(),
            lod_formula: or("lod_formula", "length").to_string(),
            lod_bias,
            seed: get("seed")
                .map(|s| number::<u64>("seed", s))
                .transpose()?
                .unwrap_or(1),
            threads: None,
        }
        .parse()?;
        let mip_level = get("mip_level")
            .map(|s| number::<f32>("mip_level", s))
            .transpose()?;
        if let Some(k) = mip_level {
            texfilter::sampler::SamplerDescriptor::at_mip_level(k).map_err(named("mip_level"))?;
        }
        let ticket = Ticket {
            client: get("client").map(|c| c.chars().take(64).collect()),
            seq: get("seq")
                .map(|s| number::<u64>("seq", s))
                .transpose()?
                .unwrap_or(0),
        };
        Ok(RenderRequest {
            choice,
            camera,
            size,
            filter: or("filter", "trilinear").parse().map_err(named("filter"))?,
            shown: Shown::parse(or("view", "color"))?,
            spp,
            pixel_filter: parse_pixel_filter(or("pixel_filter", "box"))
                .map_err(anyhow_named("pixel_filter"))?,
            sampling,
            mip_level,
            reference_spp,
            reference_pixel_filter: parse_pixel_filter(or("ref_pixel_filter", "gaussian"))
                .map_err(anyhow_named("ref_pixel_filter"))?,
            ticket,
        })
    }

    /// The reference's options at `size`.
    pub fn reference_options(&self, (w, h): (u32, u32)) -> ReferenceOptions {
        ReferenceOptions {
            samples_per_pixel: self.reference_spp,
            pixel_filter: self.reference_pixel_filter,
            seed: self.sampling.seed,
            ..ReferenceOptions::new(w, h)
        }
    }
}

/// Maps a library error to a 400 naming parameter `k`.
fn named(k: &'static str) -> impl Fn(texfilter::Error) -> ApiError {
    move |e| ApiError::bad_request(format!("{k}: {e}"))
}

/// Maps a CLI parser's error to a 400 naming parameter `k`.
fn anyhow_named(k: &'static str) -> impl Fn(anyhow::Error) -> ApiError {
    move |e| ApiError::bad_request(format!("{k}: {e:#}"))
}

/// A number parameter, or an error naming it.
fn number<T: std::str::FromStr>(name: &str, s: &str) -> ApiResult<T> {
    s.parse()
        .map_err(|_| ApiError::bad_request(format!("{name}: '{s}' is not a valid number")))
}

/// The colour-view request of the same settings (what the metrics measure).
pub fn as_color(r: &RenderRequest) -> RenderRequest {
    RenderRequest {
        shown: Shown::Render(View::Color),
        ..r.clone()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn query(pairs: &[(&str, &str)]) -> HashMap<String, String> {
        pairs
            .iter()
            .map(|(k, v)| (k.to_string(), v.to_string()))
            .collect()
    }

    #[test]
    fn defaults_are_the_cli_defaults() {
        let r = RenderRequest::parse(&query(&[]), &Limits::default()).unwrap();
        assert_eq!(r.filter, Filter::Trilinear);
        assert_eq!(r.shown, Shown::Render(View::Color));
        assert_eq!(r.spp, 1);
        assert_eq!(r.pixel_filter, PixelFilter::Box);
        assert_eq!(r.sampling.seed, 1);
        assert_eq!(r.choice.scene, "grazing-plane");
    }

    #[test]
    fn errors_name_the_parameter() {
        for (k, v) in [
            ("filter", "bicubic"),
            ("view", "x"),
            ("size", "12"),
            ("size", "4096x4096"),
            ("eye", "1,2"),
            ("fov", "wide"),
            ("spp", "0"),
            ("lod_bias", "nan"),
            ("derivatives", "magic"),
            ("color", "cmyk"),
            ("bogus", "1"),
        ] {
            let e = RenderRequest::parse(&query(&[(k, v)]), &Limits::default()).unwrap_err();
            assert_eq!(e.status, axum::http::StatusCode::BAD_REQUEST);
            let m = e.message.to_lowercase();
            assert!(m.contains(k) || m.contains("lod-bias"), "{k}={v}: {m}");
        }
    }
}
