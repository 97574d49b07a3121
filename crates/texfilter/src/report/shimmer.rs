//! Shimmer: the error a player sees. A still frame hides how aliasing crawls when the
//! camera moves; this renders each filter and the reference along a camera path and
//! measures the flicker the filter has and the reference does not.
//!
//! The temporal error of a filter is the mean over frame pairs of the RMS difference (in
//! 8-bit levels, RGB) between its frame-to-frame change and the reference's, over the
//! pixels fully covered in both reference frames. A filter that moves exactly like the
//! reference scores 0, however blurred its still frames are; one that aliases scores its
//! crawling. Beside it: the mean per-frame PSNR against the reference.

use std::io::Cursor;

use glam::Quat;
use image::RgbaImage;

use crate::metrics;
use crate::reference;
use crate::sampler::Filter;
use crate::scene::{Camera, RenderOptions, Scene, View};
use crate::{Error, Result};

use super::options::CompareOptions;

/// How the camera moves between frames.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum CameraPath {
    /// Forward along the view direction, by a quarter of the eye-target distance.
    Dolly,
    /// Sideways, by a quarter of the eye-target distance.
    Strafe,
    /// Around the target about the up axis, by 10 degrees.
    Orbit,
}

impl CameraPath {
    /// Every path, by name.
    pub const ALL: [CameraPath; 3] = [CameraPath::Dolly, CameraPath::Strafe, CameraPath::Orbit];

    /// The `frames` cameras of this path from `start` (frame 0 is `start`); the whole
    /// path is covered whatever the frame count.
    ///
    /// ```
    /// use glam::Vec3;
    /// use texfilter::report::CameraPath;
    /// use texfilter::scene::Camera;
    /// let start = Camera { eye: Vec3::ZERO, target: Vec3::new(0.0, 0.0, -8.0), up: Vec3::Y,
    ///     fov_y_degrees: 60.0, near: 0.1, far: 100.0 };
    /// let path = CameraPath::Dolly.cameras(start, 3);
    /// assert_eq!(path[0], start);
    /// assert_eq!(path[2].eye, Vec3::new(0.0, 0.0, -2.0)); // a quarter of 8, forward
    /// ```
    pub fn cameras(self, start: Camera, frames: u32) -> Vec<Camera> {
        let offset = start.target - start.eye;
        let distance = offset.length();
        let forward = offset / distance;
        let right = forward.cross(start.up).normalize();
        (0..frames)
            .map(|i| {
                let t = if frames > 1 {
                    i as f32 / (frames - 1) as f32
                } else {
                    0.0
                };
                match self {
                    CameraPath::Dolly => {
                        let d = forward * (0.25 * distance * t);
                        Camera {
                            eye: start.eye + d,
                            target: start.target + d,
                            ..start
                        }
                    }
                    CameraPath::Strafe => {
                        let d = right * (0.25 * distance * t);
                        Camera {
                            eye: start.eye + d,
                            target: start.target + d,
                            ..start
                        }
                    }
                    CameraPath::Orbit => {
                        let turn =
                            Quat::from_axis_angle(start.up.normalize(), (10.0 * t).to_radians());
                        Camera {
                            eye: start.target - turn * offset,
                            ..start
                        }
                    }
                }
            })
            .collect()
    }
}

impl std::str::FromStr for CameraPath {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "dolly" => Ok(CameraPath::Dolly),
            "strafe" => Ok(CameraPath::Strafe),
            "orbit" => Ok(CameraPath::Orbit),
            other => Err(Error::invalid(format!(
                "unknown camera path '{other}' (expected dolly, strafe or orbit)"
            ))),
        }
    }
}

impl std::fmt::Display for CameraPath {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            CameraPath::Dolly => "dolly",
            CameraPath::Strafe => "strafe",
            CameraPath::Orbit => "orbit",
        })
    }
}

/// One filter along the path.
#[derive(Clone, Debug)]
pub struct FilterShimmer {
    /// The filter.
    pub filter: Filter,
    /// Mean over frame pairs of the RMS error of its frame-to-frame change (8-bit levels).
    pub temporal_error: f64,
    /// Mean over frames of the PSNR (dB, fully covered pixels) against the reference.
    pub mean_psnr: f64,
    /// Its frames, encoded in the scene's colour space.
    pub frames: Vec<RgbaImage>,
}

/// Every filter and the reference along one camera path.
#[derive(Clone, Debug)]
pub struct Shimmer {
    /// The path.
    pub path: CameraPath,
    /// The reference's frames.
    pub reference: Vec<RgbaImage>,
    /// Each reference frame's fully covered pixels.
    pub masks: Vec<Vec<bool>>,
    /// Each filter, in the order of the options.
    pub filters: Vec<FilterShimmer>,
}

/// One more sampler setting along a measured path (`shimmer`'s cameras, reference frames and
/// masks): renders `scene` with `opts` at each camera of the path and returns (temporal
/// error, mean PSNR over the fully covered pixels), as [`measure_shimmer`] measures its
/// filters. The demo measures trilinear with the min and mean LOD formulas this way.
pub fn measure_along(scene: &Scene, shimmer: &Shimmer, opts: &RenderOptions) -> Result<(f64, f64)> {
    let start = scene.camera().ok_or_else(|| {
        Error::invalid(format!("scene '{}' has no perspective camera", scene.name))
    })?;
    let cameras = shimmer.path.cameras(start, shimmer.reference.len() as u32);
    let cs = scene.color_space();
    let mut images = Vec::new();
    for &camera in &cameras {
        images.push(scene.clone().with_camera(camera).render(opts)?.to_rgba8(cs));
    }
    let mut psnr_sum = 0.0;
    for ((r, f), m) in shimmer.reference.iter().zip(&images).zip(&shimmer.masks) {
        psnr_sum += metrics::psnr(r, f, Some(m))?;
    }
    let temporal = temporal_error(&images, &shimmer.reference, &shimmer.masks)?;
    Ok((temporal, psnr_sum / images.len().max(1) as f64))
}

/// Renders the reference and every filter of `opts` along `path` in `frames` frames
/// (at least 2) and measures their shimmer. `progress(done, total)` counts frames.
pub fn measure_shimmer(
    scene: &Scene,
    opts: &CompareOptions,
    path: CameraPath,
    frames: u32,
    progress: &(dyn Fn(u64, u64) + Sync),
) -> Result<Shimmer> {
    opts.validate()?;
    if !(2..=1024).contains(&frames) {
        return Err(Error::invalid(format!(
            "{frames} frames: a camera path needs 2 to 1024"
        )));
    }
    let start = scene.camera().ok_or_else(|| {
        Error::invalid(format!(
            "scene '{}' has no perspective camera: camera paths move a camera",
            scene.name
        ))
    })?;
    let cameras = path.cameras(start, frames);
    let cs = scene.color_space();
    let total = frames as u64 * (opts.filters.len() as u64 + 1);
    let mut done = 0;
    let mut reference = Vec::new();
    let mut masks = Vec::new();
    for &camera in &cameras {
        let moved = scene.clone().with_camera(camera);
        let r = reference::render(&moved, &opts.reference, &|_, _| {})?;
        masks.push(r.fully_covered());
        reference.push(r.to_rgba8(cs));
        done += 1;
        progress(done, total);
    }
    let mut filters = Vec::new();
    for &filter in &opts.filters {
        let mut images = Vec::new();
        for &camera in &cameras {
            let moved = scene.clone().with_camera(camera);
            images.push(
                moved
                    .render(&opts.render_options(filter, View::Color))?
                    .to_rgba8(cs),
            );
            done += 1;
            progress(done, total);
        }
        let mut psnr_sum = 0.0;
        for ((r, f), m) in reference.iter().zip(&images).zip(&masks) {
            psnr_sum += metrics::psnr(r, f, Some(m))?;
        }
        filters.push(FilterShimmer {
            filter,
            temporal_error: temporal_error(&images, &reference, &masks)?,
            mean_psnr: psnr_sum / frames as f64,
            frames: images,
        });
    }
    Ok(Shimmer {
        path,
        reference,
        masks,
        filters,
    })
}

/// The mean over frame pairs (t-1, t) of the RMS difference, in 8-bit levels over RGB,
/// between `frames`' change and `reference`'s change, over the pixels that `masks[t-1]`
/// and `masks[t]` both hold. Frames of one sequence share a size.
///
/// ```
/// use image::RgbaImage;
/// use texfilter::report::temporal_error;
/// let grey = |v| RgbaImage::from_pixel(2, 1, image::Rgba([v, v, v, 255]));
/// let reference = [grey(100), grey(110)];
/// let mask = vec![vec![true; 2]; 2];
/// // Changing exactly like the reference, even from another level: no shimmer.
/// assert_eq!(temporal_error(&[grey(50), grey(60)], &reference, &mask).unwrap(), 0.0);
/// // Standing still where the reference brightens by 10: 10 levels of error.
/// assert_eq!(temporal_error(&[grey(50), grey(50)], &reference, &mask).unwrap(), 10.0);
/// ```
pub fn temporal_error(
    frames: &[RgbaImage],
    reference: &[RgbaImage],
    masks: &[Vec<bool>],
) -> Result<f64> {
    if frames.len() != reference.len() || frames.len() != masks.len() || frames.len() < 2 {
        return Err(Error::invalid(format!(
            "temporal error needs as many frames ({}) as reference frames ({}) and masks ({}), at least 2",
            frames.len(),
            reference.len(),
            masks.len()
        )));
    }
    let mut sum = 0.0;
    for t in 1..frames.len() {
        let (f0, f1, r0, r1) = (&frames[t - 1], &frames[t], &reference[t - 1], &reference[t]);
        if [f0, f1, r1]
            .iter()
            .any(|i| i.dimensions() != r0.dimensions())
        {
            return Err(Error::invalid("temporal error: frames of different sizes"));
        }
        let (mut sq, mut n) = (0.0f64, 0u64);
        let both = masks[t - 1].iter().zip(&masks[t]).map(|(&a, &b)| a && b);
        for (i, inside) in both.enumerate().take((r0.width() * r0.height()) as usize) {
            if !inside {
                continue;
            }
            for c in 0..3 {
                let k = i * 4 + c;
                let df = f1.as_raw()[k] as f64 - f0.as_raw()[k] as f64;
                let dr = r1.as_raw()[k] as f64 - r0.as_raw()[k] as f64;
                sq += (df - dr) * (df - dr);
                n += 1;
            }
        }
        sum += if n == 0 { 0.0 } else { (sq / n as f64).sqrt() };
    }
    Ok(sum / (frames.len() - 1) as f64)
}

/// The frames as an animated PNG (lossless, so the animation shows the filter's own
/// flicker and no palette's), looping, at `fps` frames per second.
pub fn animated_png(frames: &[RgbaImage], fps: u16) -> Result<Vec<u8>> {
    let first = frames
        .first()
        .ok_or_else(|| Error::invalid("an animation needs at least one frame"))?;
    let (w, h) = first.dimensions();
    let err = |e: png::EncodingError| Error::invalid(format!("cannot encode the animation: {e}"));
    let mut bytes = Vec::new();
    {
        let mut encoder = png::Encoder::new(Cursor::new(&mut bytes), w, h);
        encoder.set_color(png::ColorType::Rgba);
        encoder.set_depth(png::BitDepth::Eight);
        encoder.set_animated(frames.len() as u32, 0).map_err(err)?;
        encoder.set_frame_delay(1, fps.max(1)).map_err(err)?;
        let mut writer = encoder.write_header().map_err(err)?;
        for f in frames {
            if f.dimensions() != (w, h) {
                return Err(Error::invalid("animation frames of different sizes"));
            }
            writer.write_image_data(f.as_raw()).map_err(err)?;
        }
        writer.finish().map_err(err)?;
    }
    Ok(bytes)
}
