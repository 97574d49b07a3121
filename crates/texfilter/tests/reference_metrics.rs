//! The error measures against hand-computed values on tiny images, the reference's
//! determinism and convergence, and the filter ranking the report exists to show.

use image::{Rgba, RgbaImage};
use texfilter::color::ColorSpace;
use texfilter::metrics::{self, mae, psnr, ssim_map};
use texfilter::reference::{self, ReferenceOptions};
use texfilter::report::CompareOptions;
use texfilter::sampler::Filter;
use texfilter::scene;

fn flat(w: u32, h: u32, v: u8) -> RgbaImage {
    RgbaImage::from_pixel(w, h, Rgba([v, v, v, 255]))
}

fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol
}

/// 2x2 grey 100; the test image differs by 10 in the red channel of pixel (0, 0).
fn one_channel_off() -> (RgbaImage, RgbaImage) {
    let a = flat(2, 2, 100);
    let mut b = a.clone();
    b.put_pixel(0, 0, Rgba([110, 100, 100, 255]));
    (a, b)
}

#[test]
fn psnr_matches_hand_computation() {
    let (a, b) = one_channel_off();
    // MSE = 10^2 / 12 channel values: 10 log10(255^2 * 12 / 100) = 38.9226 dB.
    let all = psnr(&a, &b, None).unwrap();
    assert!(close(all, 38.922616, 1e-5), "{all}");
    // Only pixel (0, 0): MSE = 100 / 3, 32.9020 dB.
    let mask = [true, false, false, false];
    let one = psnr(&a, &b, Some(&mask)).unwrap();
    assert!(close(one, 32.902016, 1e-5), "{one}");
    // The other three pixels are identical: infinite PSNR; an empty mask: undefined.
    assert_eq!(
        psnr(&a, &b, Some(&[false, true, true, true])).unwrap(),
        f64::INFINITY
    );
    assert!(psnr(&a, &b, Some(&[false; 4])).unwrap().is_nan());
}

#[test]
fn psnr_ignores_alpha() {
    let a = flat(2, 2, 100);
    let mut b = a.clone();
    b.put_pixel(1, 1, Rgba([100, 100, 100, 0]));
    assert_eq!(psnr(&a, &b, None).unwrap(), f64::INFINITY);
}

#[test]
fn mae_matches_hand_computation() {
    let (a, b) = one_channel_off();
    assert!(close(mae(&a, &b, None).unwrap(), 10.0 / 12.0, 1e-12));
    let mask = [true, false, false, false];
    assert!(close(mae(&a, &b, Some(&mask)).unwrap(), 10.0 / 3.0, 1e-12));
    // Sign does not matter.
    assert!(close(mae(&b, &a, None).unwrap(), 10.0 / 12.0, 1e-12));
}

#[test]
fn mismatched_sizes_are_errors_not_panics() {
    let a = flat(2, 2, 0);
    let b = flat(3, 2, 0);
    assert!(psnr(&a, &b, None).is_err());
    assert!(mae(&a, &b, None).is_err());
    assert!(ssim_map(&a, &b).is_err());
    assert!(metrics::flip_map(&a, &b).is_err());
    assert!(
        psnr(&a, &a, Some(&[true; 3])).is_err(),
        "mask of the wrong length"
    );
}

/// The SSIM constants for 8-bit values.
const C1: f64 = (0.01 * 255.0) * (0.01 * 255.0);
const C2: f64 = (0.03 * 255.0) * (0.03 * 255.0);

#[test]
fn ssim_of_flat_images_is_the_luminance_term() {
    // Zero variance everywhere: SSIM = (2 mx my + C1) / (mx^2 + my^2 + C1).
    let expect = (2.0 * 100.0 * 110.0 + C1) / (100.0f64.powi(2) + 110.0f64.powi(2) + C1);
    assert!(close(expect, 0.995476, 1e-6));
    let map = ssim_map(&flat(7, 5, 100), &flat(7, 5, 110)).unwrap();
    assert_eq!(map.len(), 35);
    for v in map {
        assert!(close(v, expect, 1e-9), "{v}");
    }
    let same = ssim_map(&flat(4, 4, 37), &flat(4, 4, 37)).unwrap();
    assert!(same.iter().all(|&v| close(v, 1.0, 1e-12)));
}

#[test]
fn ssim_at_the_centre_of_an_impulse() {
    // 11x11 grey 100, test image 200 at the centre: at the centre the whole 11x11 window
    // is inside the image. With w0 the window's centre weight (the normalized 1D Gaussian
    // of sigma 1.5 at 0, squared): my = 100 + 100 w0, var_y = w0 (1 - w0) 100^2, cov = 0.
    let a = flat(11, 11, 100);
    let mut b = a.clone();
    b.put_pixel(5, 5, Rgba([200, 200, 200, 255]));
    let g: f64 = (-5..=5).map(|k: i32| (-(k * k) as f64 / 4.5).exp()).sum();
    let w0 = (1.0 / g).powi(2);
    let my = 100.0 + 100.0 * w0;
    let var_y = w0 * (1.0 - w0) * 1e4;
    let expect = (2.0 * 100.0 * my + C1) / (1e4 + my * my + C1) * C2 / (var_y + C2);
    let map = ssim_map(&a, &b).unwrap();
    let centre = map[5 * 11 + 5];
    assert!(close(centre, expect, 1e-9), "{centre} vs {expect}");
    assert!(
        centre < 0.5,
        "an impulse is a large structural change: {centre}"
    );
}

#[test]
fn flip_is_zero_for_identical_images_and_large_for_black_against_white() {
    let a = flat(16, 16, 0);
    let same = metrics::flip_map(&a, &a).unwrap();
    assert!(same.iter().all(|&v| v == 0.0));
    let b = flat(16, 16, 255);
    let diff = metrics::flip_map(&a, &b).unwrap();
    let mean = metrics::mean_over(&diff, None);
    assert!(mean > 0.5, "black against white: mean FLIP {mean}");
}

#[test]
fn reference_is_deterministic_and_seed_dependent() {
    let scene = scene::builtin("grazing-plane", ColorSpace::Srgb).unwrap();
    let opts = ReferenceOptions {
        samples_per_pixel: 4,
        ..ReferenceOptions::new(32, 32)
    };
    let a = reference::render(&scene, &opts, &|_, _| {}).unwrap();
    let b = reference::render(&scene, &opts, &|_, _| {}).unwrap();
    assert_eq!(a.pixels, b.pixels);
    let c =
        reference::render(&scene, &opts.with_seed(opts.noise_floor_seed()), &|_, _| {}).unwrap();
    assert_ne!(a.pixels, c.pixels);
    assert_eq!(a.samples_per_pixel, 4);
}

#[test]
fn reference_converges_as_samples_grow() {
    let scene = scene::builtin("grazing-plane", ColorSpace::Srgb).unwrap();
    let mut floors = Vec::new();
    for spp in [4, 16, 64] {
        let opts = ReferenceOptions {
            samples_per_pixel: spp,
            ..ReferenceOptions::new(64, 64)
        };
        let r = reference::render(&scene, &opts, &|_, _| {}).unwrap();
        floors.push(reference::noise_floor(&scene, &opts, &r, &|_, _| {}).unwrap());
    }
    println!("noise floor at 4, 16, 64 spp: {floors:?} dB");
    // Four times the samples halve the noise at least: +6 dB; ask for 3.
    assert!(floors[1] > floors[0] + 3.0, "{floors:?}");
    assert!(floors[2] > floors[1] + 3.0, "{floors:?}");
}

#[test]
fn progress_reaches_its_total() {
    let scene = scene::builtin("grazing-plane", ColorSpace::Srgb).unwrap();
    let opts = ReferenceOptions {
        samples_per_pixel: 2,
        ..ReferenceOptions::new(40, 40)
    };
    let last = std::sync::Mutex::new((0, 0));
    reference::render(&scene, &opts, &|d, t| {
        let mut l = last.lock().unwrap();
        if d > l.0 {
            *l = (d, t);
        }
    })
    .unwrap();
    let (done, total) = *last.lock().unwrap();
    assert!(total > 0 && done == total, "{done}/{total}");
}

/// PSNR over fully covered pixels of each filter against a gaussian reference.
fn ranking(scene_name: &str) -> Vec<(Filter, f64)> {
    let scene = scene::builtin(scene_name, ColorSpace::Srgb).unwrap();
    let opts = CompareOptions::new(128, 128);
    let ref_opts = ReferenceOptions {
        samples_per_pixel: 128,
        ..opts.reference
    };
    let reference = reference::render(&scene, &ref_opts, &|_, _| {}).unwrap();
    let filters = [Filter::Trilinear, Filter::Anisotropic(16), Filter::Ewa(16)];
    filters
        .iter()
        .map(|&f| {
            let render = opts.render_options(f, texfilter::scene::View::Color);
            let m = texfilter::report::measure_filter(&scene, f, &render, &reference, 1).unwrap();
            (f, m.errors.psnr_covered)
        })
        .collect()
}

/// EWA must beat trilinear by a clear margin against the gaussian reference on every
/// scene whose anisotropy runs in a different direction. (Anisotropic 16x is printed: with
/// the EXT_texture_filter_anisotropic rules it does not beat trilinear against this
/// reference, see docs/report.md.)
fn assert_ewa_beats_trilinear(scene_name: &str) {
    let r = ranking(scene_name);
    println!("{scene_name}, 128x128, gaussian reference at 128 spp, PSNR covered: {r:?}");
    let psnr = |f: Filter| r.iter().find(|x| x.0 == f).unwrap().1;
    let (tri, ewa) = (psnr(Filter::Trilinear), psnr(Filter::Ewa(16)));
    assert!(
        ewa > tri + 3.0,
        "{scene_name}: ewa {ewa:.2} dB, trilinear {tri:.2} dB"
    );
}

#[test]
fn ewa_beats_trilinear_on_the_grazing_plane() {
    assert_ewa_beats_trilinear("grazing-plane");
}

#[test]
fn ewa_beats_trilinear_on_the_rotated_plane() {
    assert_ewa_beats_trilinear("rotated-plane");
}

#[test]
fn ewa_beats_trilinear_in_the_tunnel() {
    assert_ewa_beats_trilinear("tunnel");
}
