//! Flags shared by the subcommands, and their validation into library types.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;
use glam::Vec3;
use texfilter::color::ColorSpace;
use texfilter::framebuffer::PixelFilter;
use texfilter::pipeline::Derivatives;
use texfilter::sampler::{Filter, LodFormula};
use texfilter::scene::{self, Scene};
use texfilter::texture::{DownsampleFilter, Texture, TextureLimits};

/// Which scene, with which texture, camera and size.
#[derive(Args, Clone, Debug)]
pub struct SceneArgs {
    /// Built-in scene (grazing-plane, rotated-plane, tunnel, homework, tessellated-plane[:N]:
    /// the grazing plane as N x N quads, default 1000) or a .toml, .obj,
    /// .gltf or .glb file.
    // (This doc comment is the flag's `--help` text, where `[:N]` must read as written, not
    // as an escaped intra-doc link.)
    #[allow(rustdoc::broken_intra_doc_links)]
    #[arg(long, default_value = "grazing-plane")]
    pub scene: String,
    /// Replace the scene's texture with this image file (PNG, JPEG, ...).
    #[arg(long)]
    pub texture: Option<PathBuf>,
    /// Largest texture side accepted.
    #[arg(long, default_value_t = texfilter::texture::DEFAULT_MAX_TEXTURE_SIDE)]
    pub max_texture_size: u32,
    /// How the mip pyramid is built: box or lanczos3.
    #[arg(long, default_value = "box")]
    pub mip_filter_kernel: String,
    /// Colour space of 8-bit textures and of the output: srgb or linear.
    #[arg(long, default_value = "srgb")]
    pub color: String,
    /// Image size WxH [default: the scene's, 256x256 for the planes].
    #[arg(long)]
    pub size: Option<String>,
    /// Camera eye position x,y,z (overrides the scene's).
    #[arg(long)]
    pub eye: Option<String>,
    /// Camera target x,y,z.
    #[arg(long)]
    pub target: Option<String>,
    /// Camera vertical field of view in degrees.
    #[arg(long)]
    pub fov: Option<f32>,
}

impl SceneArgs {
    /// The scene with every override applied, and the image size.
    pub fn load(&self) -> Result<(Scene, (u32, u32))> {
        let color: ColorSpace = self.color.parse()?;
        let scene = scene::open(&self.scene, color)?;
        let kernel: DownsampleFilter = self.mip_filter_kernel.parse()?;
        let texture = match &self.texture {
            Some(path) => {
                let limits = TextureLimits {
                    max_side: self.max_texture_size,
                };
                Some(Texture::load(path, color, kernel, limits)?)
            }
            None => None,
        };
        let camera = CameraOverride {
            eye: self
                .eye
                .as_deref()
                .map(parse_vec3)
                .transpose()
                .context("--eye")?,
            target: self
                .target
                .as_deref()
                .map(parse_vec3)
                .transpose()
                .context("--target")?,
            fov: self.fov,
        };
        let size = self.size.as_deref().map(parse_size).transpose()?;
        customize_scene(scene, color, texture, kernel, &camera, size)
    }
}

/// Camera values that replace the scene's (`--eye`, `--target`, `--fov`).
#[derive(Clone, Copy, Debug, Default, PartialEq)]
pub struct CameraOverride {
    pub eye: Option<Vec3>,
    pub target: Option<Vec3>,
    pub fov: Option<f32>,
}

impl CameraOverride {
    fn is_empty(&self) -> bool {
        self.eye.is_none() && self.target.is_none() && self.fov.is_none()
    }
}

/// The overrides of [`SceneArgs`] applied to a scene opened in `color`: the texture (already decoded
/// with `kernel`), or the scene's own texture rebuilt with `kernel` when that is not box;
/// the camera; the size (the scene's default when `None`). `texfilter render` and
/// `texfilter serve` both go through here, which is what makes their images identical.
pub fn customize_scene(
    mut scene: Scene,
    color: ColorSpace,
    texture: Option<Texture>,
    kernel: DownsampleFilter,
    camera: &CameraOverride,
    size: Option<(u32, u32)>,
) -> Result<(Scene, (u32, u32))> {
    if let Some(texture) = texture {
        scene = scene.with_texture(texture);
    } else if kernel != DownsampleFilter::Box {
        let base = scene.texture.level(0).clone();
        scene = scene.with_texture(Texture::from_level(base, color, kernel));
    }
    if !camera.is_empty() {
        let mut cam = scene
            .camera()
            .with_context(|| format!("scene '{}' has no camera to override", scene.name))?;
        if let Some(e) = camera.eye {
            cam.eye = e;
        }
        if let Some(t) = camera.target {
            cam.target = t;
        }
        if let Some(f) = camera.fov {
            cam.fov_y_degrees = f;
        }
        cam.validate()?;
        scene = scene.with_camera(cam);
    }
    let size = size.unwrap_or(scene.default_size);
    texfilter::framebuffer::check_size(size.0, size.1)?;
    Ok((scene, size))
}

/// How fragments are shaded and resolved.
#[derive(Args, Clone, Debug)]
pub struct SamplingArgs {
    /// Derivatives for the level of detail: quad (GPU-style differences) or analytic.
    #[arg(long, default_value = "quad")]
    pub derivatives: String,
    /// Scale-factor formula: length (the specification's: the longer direction), max-abs
    /// (the lecture's other: the largest component), min (the shorter direction) or mean
    /// (of the two directions' lengths); min and mean answer the lecture's "why max?".
    #[arg(long, default_value = "length")]
    pub lod_formula: String,
    /// Level-of-detail bias added to lambda.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub lod_bias: f32,
    /// Seed of the sample pattern.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// Worker threads [default: all cores]. Output does not depend on it.
    #[arg(long)]
    pub threads: Option<usize>,
}

/// The validated sampling flags.
#[derive(Clone, Debug)]
pub struct Sampling {
    pub derivatives: Derivatives,
    pub lod_formula: LodFormula,
    pub lod_bias: f32,
    pub seed: u64,
}

impl SamplingArgs {
    pub fn parse(&self) -> Result<Sampling> {
        if !self.lod_bias.is_finite() {
            anyhow::bail!(texfilter::Error::invalid("--lod-bias must be finite"));
        }
        if let Some(n) = self.threads {
            if n == 0 {
                anyhow::bail!(texfilter::Error::invalid("--threads must be at least 1"));
            }
            rayon::ThreadPoolBuilder::new()
                .num_threads(n)
                .build_global()
                .ok();
        }
        Ok(Sampling {
            derivatives: self.derivatives.parse()?,
            lod_formula: self.lod_formula.parse()?,
            lod_bias: self.lod_bias,
            seed: self.seed,
        })
    }
}

/// Applies the LOD flags to a filter preset.
pub fn sampler_for(filter: Filter, s: &Sampling) -> texfilter::sampler::SamplerDescriptor {
    texfilter::sampler::SamplerDescriptor {
        lod_formula: s.lod_formula,
        lod_bias: s.lod_bias,
        ..filter.sampler()
    }
}

/// Parses "WxH".
pub fn parse_size(s: &str) -> Result<(u32, u32)> {
    let bad = || texfilter::Error::invalid(format!("size '{s}' is not WxH (e.g. 256x256)"));
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let w: u32 = w.trim().parse().map_err(|_| bad())?;
    let h: u32 = h.trim().parse().map_err(|_| bad())?;
    texfilter::framebuffer::check_size(w, h)?;
    Ok((w, h))
}

/// Parses "x,y,z".
pub fn parse_vec3(s: &str) -> Result<Vec3> {
    let parts: Vec<f32> = s
        .split(',')
        .map(|p| p.trim().parse::<f32>())
        .collect::<Result<_, _>>()
        .map_err(|_| texfilter::Error::invalid(format!("'{s}' is not three numbers x,y,z")))?;
    match parts.as_slice() {
        &[x, y, z] if x.is_finite() && y.is_finite() && z.is_finite() => Ok(Vec3::new(x, y, z)),
        _ => Err(
            texfilter::Error::invalid(format!("'{s}' is not three finite numbers x,y,z")).into(),
        ),
    }
}

/// Parses the pixel filter name.
pub fn parse_pixel_filter(s: &str) -> Result<PixelFilter> {
    Ok(s.parse()?)
}

/// A progress bar on stderr for work that takes more than a moment (hidden when stderr is
/// not a terminal, so logs stay clean).
pub fn progress_bar(message: &str, total: u64) -> indicatif::ProgressBar {
    let bar = indicatif::ProgressBar::new(total);
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "{msg:>24} [{bar:40}] {pos}/{len} tiles, {elapsed}",
        )
        .expect("valid template")
        .progress_chars("=> "),
    );
    bar.set_message(message.to_string());
    bar
}
