//! Shimmer: camera paths move the camera as documented, the temporal error separates an
//! aliasing filter from a prefiltered one on the grazing plane, and the animations are
//! animated PNGs with one frame per camera position.

use glam::Vec3;
use texfilter::color::ColorSpace;
use texfilter::report::{animated_png, measure_along, measure_shimmer, CameraPath, CompareOptions};
use texfilter::sampler::{Filter, LodFormula};
use texfilter::scene::{self, Camera, View};

fn start() -> Camera {
    Camera {
        eye: Vec3::new(1.0, 2.0, 3.0),
        target: Vec3::new(1.0, 1.0, -5.0),
        up: Vec3::Y,
        fov_y_degrees: 50.0,
        near: 0.1,
        far: 100.0,
    }
}

#[test]
fn paths_move_the_camera_as_documented() {
    let s = start();
    let distance = (s.target - s.eye).length();
    let forward = (s.target - s.eye) / distance;
    for path in CameraPath::ALL {
        let cams = path.cameras(s, 5);
        assert_eq!(cams.len(), 5);
        assert_eq!(cams[0], s, "{path}: frame 0 is the start");
        for c in &cams {
            assert_eq!(
                (c.up, c.fov_y_degrees, c.near, c.far),
                (s.up, s.fov_y_degrees, s.near, s.far)
            );
        }
        let last = cams[4];
        match path {
            CameraPath::Dolly => {
                let moved = last.eye - s.eye;
                assert!(
                    (moved - forward * 0.25 * distance).length() < 1e-5,
                    "{moved}"
                );
                assert!((last.target - s.target - moved).length() < 1e-5);
            }
            CameraPath::Strafe => {
                let moved = last.eye - s.eye;
                assert!((moved.length() - 0.25 * distance).abs() < 1e-4);
                assert!(moved.dot(forward).abs() < 1e-4, "sideways");
                assert!((last.target - s.target - moved).length() < 1e-5);
            }
            CameraPath::Orbit => {
                assert_eq!(last.target, s.target);
                assert!(((last.eye - last.target).length() - distance).abs() < 1e-4);
                // 10 degrees about the up axis: measured in the plane across it.
                let flat = |v: Vec3| (v - s.up * v.dot(s.up)).normalize();
                let (a, b) = (flat(s.eye - s.target), flat(last.eye - last.target));
                let angle = a.dot(b).clamp(-1.0, 1.0).acos().to_degrees();
                assert!(((last.eye - s.eye).dot(s.up)).abs() < 1e-4, "height kept");
                assert!((angle - 10.0).abs() < 0.01, "{angle}");
            }
        }
        // Evenly spaced: every step moves the eye the same distance.
        let steps: Vec<f32> = cams
            .windows(2)
            .map(|w| (w[1].eye - w[0].eye).length())
            .collect();
        assert!(
            steps.iter().all(|d| (d - steps[0]).abs() < 1e-4),
            "{path}: {steps:?}"
        );
        assert!(steps[0] > 0.0);
    }
    assert!("spiral".parse::<CameraPath>().is_err());
    assert_eq!("orbit".parse::<CameraPath>().unwrap(), CameraPath::Orbit);
}

#[test]
fn point_sampling_shimmers_more_than_trilinear_on_the_grazing_plane() {
    let scene = scene::builtin("grazing-plane", ColorSpace::Srgb).unwrap();
    let mut opts = CompareOptions::new(96, 96);
    opts.filters = vec![Filter::Nearest, Filter::Trilinear];
    opts.reference.samples_per_pixel = 32;
    let s = measure_shimmer(&scene, &opts, CameraPath::Dolly, 4, &|_, _| {}).unwrap();
    assert_eq!(s.reference.len(), 4);
    let (nearest, trilinear) = (&s.filters[0], &s.filters[1]);
    assert_eq!(nearest.frames.len(), 4);
    assert!(
        nearest.temporal_error > 3.0 * trilinear.temporal_error,
        "nearest {} vs trilinear {}",
        nearest.temporal_error,
        trilinear.temporal_error
    );
    assert!(trilinear.mean_psnr > nearest.mean_psnr + 5.0);
    // The frames really move: consecutive reference frames differ.
    assert_ne!(s.reference[0], s.reference[1]);
}

#[test]
fn trilinear_from_the_min_direction_shimmers_more_than_from_the_max() {
    // The lecture's "why max, not min or average?": a level from the shorter direction
    // under-filters the longer one and aliases, which moves. `measure_along` measures a
    // sampler setting against a measured path's reference, as the path's own filters are
    // measured: the default (length = max) reproduces trilinear's own number.
    let scene = scene::builtin("grazing-plane", ColorSpace::Srgb).unwrap();
    let mut opts = CompareOptions::new(96, 96);
    opts.filters = vec![Filter::Trilinear];
    opts.reference.samples_per_pixel = 32;
    let s = measure_shimmer(&scene, &opts, CameraPath::Dolly, 4, &|_, _| {}).unwrap();
    let with = |formula| {
        let mut r = opts.render_options(Filter::Trilinear, View::Color);
        r.sampler.lod_formula = formula;
        measure_along(&scene, &s, &r).unwrap()
    };
    let max = with(LodFormula::Length);
    assert_eq!(max.0, s.filters[0].temporal_error);
    assert_eq!(max.1, s.filters[0].mean_psnr);
    let (mean, min) = (with(LodFormula::Mean), with(LodFormula::Min));
    assert!(
        min.0 > mean.0 && mean.0 > max.0,
        "temporal error: min {} mean {} max {}",
        min.0,
        mean.0,
        max.0
    );
    assert!(min.1 < max.1, "mean PSNR: min {} max {}", min.1, max.1);
}

#[test]
fn a_scene_without_a_camera_or_too_few_frames_is_an_error() {
    let homework = scene::builtin("homework", ColorSpace::Srgb).unwrap();
    let opts = CompareOptions::new(32, 32);
    let e = measure_shimmer(&homework, &opts, CameraPath::Orbit, 4, &|_, _| {}).unwrap_err();
    assert!(e.to_string().contains("no perspective camera"), "{e}");
    let plane = scene::builtin("grazing-plane", ColorSpace::Srgb).unwrap();
    let e = measure_shimmer(&plane, &opts, CameraPath::Dolly, 1, &|_, _| {}).unwrap_err();
    assert!(e.to_string().contains("2 to 1024"), "{e}");
}

#[test]
fn animations_are_animated_pngs_with_every_frame() {
    let frames: Vec<image::RgbaImage> = (0..5u8)
        .map(|i| image::RgbaImage::from_pixel(6, 4, image::Rgba([i * 40, 0, 0, 255])))
        .collect();
    let bytes = animated_png(&frames, 4).unwrap();
    // Walk the chunks: one acTL announcing 5 frames, 5 fcTL, the first frame in IDAT.
    let mut i = 8;
    let (mut actl, mut fctl, mut fdat) = (None, 0, 0);
    while i + 8 <= bytes.len() {
        let n = u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap()) as usize;
        match &bytes[i + 4..i + 8] {
            b"acTL" => actl = Some(u32::from_be_bytes(bytes[i + 8..i + 12].try_into().unwrap())),
            b"fcTL" => fctl += 1,
            b"fdAT" => fdat += 1,
            _ => {}
        }
        i += 12 + n;
    }
    assert_eq!((actl, fctl, fdat), (Some(5), 5, 4));
    // A plain decoder still reads the first frame.
    let first = image::load_from_memory(&bytes).unwrap().to_rgba8();
    assert_eq!(first, frames[0]);
    assert!(animated_png(&[], 4).is_err());
}
