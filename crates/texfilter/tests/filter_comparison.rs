//! The lecture's claim, measured: on the grazing plane at 256x256, against supersampled
//! renders (bilinear at level 0, 256 samples per pixel) the error over fully covered plane
//! pixels orders as the lecture says.
//!
//! Measured here (see the README's "What the numbers say"): against the Gaussian reference
//! (sigma 0.5 px) the order is nearest < anisotropic 16x < trilinear < EWA, because
//! GPU-style anisotropic filtering's effective kernel (N tents at spacing Pmax/(N+1)) is
//! about 0.3 px wide, sharper than the reference's, while EWA uses the reference's own
//! Gaussian. Against the box reference (the lecture's supersampling) the order is
//! nearest < trilinear < EWA < anisotropic 16x. So the test asserts each pairwise claim
//! against the reference whose pixel filter the filter in question approximates.

use texfilter::color::ColorSpace;
use texfilter::framebuffer::{PixelFilter, RenderedImage};
use texfilter::sampler::Filter;
use texfilter::scene::{builtin, RenderOptions};

/// PSNR of 8-bit sRGB-encoded RGB over `mask`, computed here independently of the
/// library's metrics module.
fn psnr(a: &RenderedImage, b: &RenderedImage, mask: &[bool]) -> f64 {
    let (ea, eb) = (a.to_rgba8(ColorSpace::Srgb), b.to_rgba8(ColorSpace::Srgb));
    let mut se = 0.0f64;
    let mut n = 0usize;
    for (i, (pa, pb)) in ea.pixels().zip(eb.pixels()).enumerate() {
        if mask[i] {
            for c in 0..3 {
                let d = pa.0[c] as f64 - pb.0[c] as f64;
                se += d * d;
            }
            n += 3;
        }
    }
    10.0 * (255.0f64 * 255.0 / (se / n as f64)).log10()
}

#[test]
fn filters_order_as_the_lecture_says_on_the_grazing_plane() {
    let scene = builtin("grazing-plane", ColorSpace::Srgb).unwrap();
    let reference = |pixel_filter| {
        scene
            .render(&RenderOptions {
                samples_per_pixel: 256,
                pixel_filter,
                seed: 11,
                ..RenderOptions::new(256, 256, Filter::Bilinear.sampler())
            })
            .unwrap()
    };
    let (gaussian, boxed) = (
        reference(PixelFilter::Gaussian),
        reference(PixelFilter::Box),
    );
    let mask = gaussian.fully_covered();
    let covered = mask.iter().filter(|&&m| m).count();
    assert!(
        covered > 256 * 100,
        "the plane covers about half the image: {covered}"
    );
    let filters = [
        Filter::Nearest,
        Filter::Trilinear,
        Filter::Anisotropic(16),
        Filter::Ewa(16),
    ];
    let mut g = Vec::new();
    let mut b = Vec::new();
    for f in filters {
        let img = scene
            .render(&RenderOptions::new(256, 256, f.sampler()))
            .unwrap();
        g.push(psnr(&img, &gaussian, &mask));
        b.push(psnr(&img, &boxed, &mask));
        println!(
            "{f:>10}: PSNR {:6.2} dB vs gaussian, {:6.2} dB vs box ({covered} covered pixels, {:.1} texels/pixel)",
            g.last().unwrap(),
            b.last().unwrap(),
            img.mean_texels(Some(&mask))
        );
    }
    let [nearest, trilinear, aniso, ewa] = [0, 1, 2, 3];
    for (name, s) in [("gaussian", &g), ("box", &b)] {
        for other in [trilinear, aniso, ewa] {
            assert!(
                s[nearest] + 10.0 < s[other],
                "vs {name}: nearest must be worst by far: {s:?}"
            );
        }
    }
    // Mipmapping fixes point sampling's aliasing; EWA, which filters with the Gaussian
    // reference's own kernel, is closest to it, at least as good as anisotropic 16x.
    assert!(
        g[trilinear] > g[nearest] && g[ewa] > g[trilinear],
        "vs gaussian: {g:?}"
    );
    assert!(
        g[ewa] >= g[aniso],
        "vs gaussian: EWA at least as good as aniso16: {g:?}"
    );
    // Anisotropic 16x keeps the detail that trilinear blurs away at grazing angles: it is
    // closer than trilinear to the lecture's box-filtered supersampling.
    assert!(
        b[aniso] > b[trilinear] + 1.0,
        "vs box: aniso16 must beat trilinear: {b:?}"
    );
}
