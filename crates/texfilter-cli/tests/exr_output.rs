//! `render -o *.exr`: the float image as rendered, bit for bit, which the 8-bit PNG cannot
//! show (bench/bitcheck.py compares builds by these files); the cost view's texel counts;
//! and EXR refused as a texture with the file named.

use std::path::PathBuf;
use std::process::{Command, Output};

use texfilter::color::ColorSpace;
use texfilter::framebuffer::PixelFilter;
use texfilter::sampler::Filter;
use texfilter::scene::{RenderOptions, View};

fn texfilter(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_texfilter"))
        .args(args)
        .output()
        .expect("texfilter runs")
}

fn temp(name: &str) -> PathBuf {
    std::env::temp_dir().join(format!("texfilter-exr-{}-{name}", std::process::id()))
}

/// `render` with `args` into `name` under the temp dir, read back by the `exr` crate: the
/// size and the RGBA floats, row-major.
fn render_exr(name: &str, args: &[&str]) -> ((usize, usize), Vec<[f32; 4]>) {
    let path = temp(name);
    let p = path.to_str().unwrap();
    let mut all = vec!["render", "-o", p];
    all.extend_from_slice(args);
    let o = texfilter(&all);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let image = exr::prelude::read_first_rgba_layer_from_file(
        &path,
        |size, _| {
            (
                size.width(),
                vec![[0.0f32; 4]; size.width() * size.height()],
            )
        },
        |(w, out): &mut (usize, Vec<[f32; 4]>), pos, (r, g, b, a): (f32, f32, f32, f32)| {
            out[pos.y() * *w + pos.x()] = [r, g, b, a];
        },
    )
    .expect("an OpenEXR file");
    std::fs::remove_file(&path).unwrap();
    let size = image.layer_data.size;
    let (_, pixels) = image.layer_data.channel_data.pixels;
    ((size.width(), size.height()), pixels)
}

/// The library's own float render of the grazing plane at 48x40, trilinear, 4 samples per
/// pixel with the tent filter (the command line's default seed, 1), in linear colour: what
/// the file must hold bit for bit.
fn library_render(view: View) -> texfilter::framebuffer::RenderedImage {
    let scene = texfilter::scene::builtin("grazing-plane", ColorSpace::Linear).unwrap();
    let opts = RenderOptions {
        samples_per_pixel: 4,
        pixel_filter: PixelFilter::Tent,
        view,
        seed: 1,
        ..RenderOptions::new(48, 40, Filter::Trilinear.sampler())
    };
    scene.render(&opts).unwrap()
}

const FLAGS: [&str; 10] = [
    "--size",
    "48x40",
    "--color",
    "linear",
    "--spp",
    "4",
    "--pixel-filter",
    "tent",
    "--filter",
    "trilinear",
];

#[test]
fn exr_holds_the_float_image_bit_for_bit() {
    let (size, pixels) = render_exr("color.EXR", &FLAGS);
    let expected = library_render(View::Color);
    assert_eq!(size, (48, 40));
    let got: Vec<u32> = pixels.iter().flatten().map(|v| v.to_bits()).collect();
    let want: Vec<u32> = expected
        .pixels
        .iter()
        .flat_map(|p| p.to_array())
        .map(f32::to_bits)
        .collect();
    assert!(got == want, "the file's floats are not the render's");
    // Floats an 8-bit PNG could not hold: the greys toward the horizon and the filtered
    // edges lie between the 256 codes (the sky, the alpha and the near checker lie on them).
    let off_code = pixels
        .iter()
        .flatten()
        .filter(|&&v| (v * 255.0 - (v * 255.0).round()).abs() > 1e-3)
        .count();
    assert!(off_code >= 100, "{off_code} values off the 8-bit codes");
}

#[test]
fn exr_of_the_cost_view_holds_texels_per_pixel() {
    let mut flags = FLAGS.to_vec();
    flags.extend(["--view", "cost"]);
    let (_, pixels) = render_exr("cost.exr", &flags);
    let expected = library_render(View::Cost);
    let mut distinct = std::collections::BTreeSet::new();
    assert_eq!(pixels.len(), expected.texels.len());
    for (p, &t) in pixels.iter().zip(&expected.texels) {
        assert_eq!(*p, [t as f32, t as f32, t as f32, 1.0]);
        distinct.insert(t);
    }
    assert!(
        distinct.len() > 3,
        "texel counts vary over the plane: {distinct:?}"
    );
}

#[test]
fn exr_is_refused_as_a_texture_and_bad_outputs_write_nothing() {
    let exr = temp("texture.exr");
    let o = texfilter(&["render", "--size", "8x8", "-o", exr.to_str().unwrap()]);
    assert!(o.status.success());
    let out = temp("from-exr.png");
    let o = texfilter(&[
        "render",
        "--texture",
        exr.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(exr.to_str().unwrap()) && stderr.contains("OpenEXR"),
        "{stderr}"
    );
    assert!(!out.exists());
    // Nor is it scored as a picture: `score` reads 8-bit images (an EXR's linear floats
    // would be scaled without encoding and scored wrongly).
    let o = texfilter(&["score", "--size", "8x8", exr.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(stderr.contains(exr.to_str().unwrap()), "{stderr}");
    std::fs::remove_file(&exr).unwrap();
    // An EXR into a folder that is not there: a failure while writing (exit 1, as for a
    // PNG: `main`'s codes), the path named, no file.
    let missing = temp("no-such-dir").join("x.exr");
    let o = texfilter(&["render", "--size", "8x8", "-o", missing.to_str().unwrap()]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("x.exr"), "{stderr}");
    assert!(!missing.exists());
}
