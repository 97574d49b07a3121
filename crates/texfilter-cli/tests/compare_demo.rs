//! `texfilter compare` and `texfilter demo` end to end: the report is written and the
//! table printed; bad input exits 2 and writes nothing.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

fn texfilter(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_texfilter"))
        .args(args)
        .output()
        .expect("texfilter runs")
}

/// A fresh path under the system's temporary directory, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("texfilter-cli-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        TempDir(dir)
    }
    fn arg(&self) -> &str {
        self.0.to_str().unwrap()
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

/// Width and height from a PNG's IHDR chunk.
fn png_size(path: &Path) -> (u32, u32) {
    let bytes = std::fs::read(path).unwrap();
    assert_eq!(&bytes[1..4], b"PNG", "{} is not a PNG", path.display());
    let be = |i: usize| u32::from_be_bytes(bytes[i..i + 4].try_into().unwrap());
    (be(16), be(20))
}

#[test]
fn compare_writes_the_report_and_prints_the_table() {
    let out = TempDir::new("compare");
    let o = texfilter(&[
        "compare",
        "--scene",
        "grazing-plane",
        "--filters",
        "trilinear,aniso16,ewa",
        "--spp",
        "4",
        "--size",
        "48x32",
        "--out",
        out.arg(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    let stdout = String::from_utf8_lossy(&o.stdout);
    for f in ["trilinear", "aniso16", "ewa"] {
        assert!(
            stdout.lines().any(|l| l.starts_with(f)),
            "{f} missing:\n{stdout}"
        );
    }
    assert!(
        !stdout.contains("nearest"),
        "only the filters asked for:\n{stdout}"
    );
    assert!(stdout.contains("noise floor"), "{stdout}");
    for f in [
        "index.html",
        "metrics.json",
        "metrics.csv",
        "plot.svg",
        "reference.png",
    ] {
        assert!(out.0.join(f).is_file(), "{f} missing");
    }
    assert_eq!(png_size(&out.0.join("ewa.png")), (48, 32));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.0.join("metrics.json")).unwrap())
            .unwrap();
    assert_eq!(json["filters"].as_array().unwrap().len(), 3);
    assert_eq!(json["reference"]["samples_per_pixel"], 4);
}

#[test]
fn compare_pixel_filter_and_seed_reach_the_reference() {
    let out = TempDir::new("compare-box");
    let o = texfilter(&[
        "compare",
        "--filters",
        "nearest",
        "--spp",
        "2",
        "--size",
        "16x16",
        "--pixel-filter",
        "box",
        "--seed",
        "7",
        "--out",
        out.arg(),
    ]);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.0.join("metrics.json")).unwrap())
            .unwrap();
    assert_eq!(json["reference"]["pixel_filter"], "box");
    assert_eq!(json["reference"]["seed"], 7);
}

/// Runs `compare` with `extra` flags that must be refused: exit 2, one clear line naming
/// `expect`, and the output directory not created.
fn refused(name: &str, extra: &[&str], expect: &str) {
    let out = TempDir::new(name);
    let mut args = vec!["compare", "--out", out.arg()];
    for (flag, default) in [("--spp", "2"), ("--size", "16x16")] {
        if !extra.contains(&flag) {
            args.extend([flag, default]);
        }
    }
    args.extend_from_slice(extra);
    let o = texfilter(&args);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{name}: {stderr}");
    assert!(
        stderr.contains(expect),
        "{name}: expected '{expect}' in: {stderr}"
    );
    assert!(!stderr.contains("panicked"), "{stderr}");
    assert!(!out.0.exists(), "{name}: output directory was created");
}

#[test]
fn compare_refuses_bad_input_and_writes_nothing() {
    refused("filter", &["--filters", "trilinear,bicubic"], "bicubic");
    refused("scene", &["--scene", "no-such-scene"], "no-such-scene");
    refused("pixel-filter", &["--pixel-filter", "lanczos"], "lanczos");
    refused("spp", &["--spp", "0"], "samples per pixel");
    refused("size", &["--size", "0x16"], "0x16");
    refused("size-big", &["--size", "99999x16"], "99999x16");
    refused(
        "eye",
        &["--eye", "0,0.5,-10", "--target", "0,0.5,-10"],
        "eye",
    );
    refused(
        "texture",
        &["--texture", "/no/such/texture.png"],
        "/no/such/texture.png",
    );
}

#[test]
fn compare_refuses_an_output_path_that_is_a_file() {
    let dir = TempDir::new("out-file");
    std::fs::create_dir_all(&dir.0).unwrap();
    let file = dir.0.join("report.html");
    std::fs::write(&file, b"keep me").unwrap();
    let o = texfilter(&[
        "compare",
        "--spp",
        "2",
        "--size",
        "16x16",
        "--out",
        file.to_str().unwrap(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("report.html") && stderr.contains("not a directory"),
        "{stderr}"
    );
    assert_eq!(std::fs::read(&file).unwrap(), b"keep me");
}

#[test]
fn demo_writes_the_lecture_figures() {
    let out = TempDir::new("demo");
    // An image "from another renderer": texfilter's own trilinear render of the demo's
    // scene, which must score exactly what the demo measures for trilinear.
    let outside = TempDir::new("demo-outside");
    std::fs::create_dir_all(&outside.0).unwrap();
    let png = outside.0.join("other-trilinear.png");
    let r = texfilter(&[
        "render",
        "--size",
        "32x32",
        "--filter",
        "trilinear",
        "-o",
        png.to_str().unwrap(),
    ]);
    assert!(r.status.success(), "{}", String::from_utf8_lossy(&r.stderr));
    let o = texfilter(&[
        "demo",
        "--out",
        out.arg(),
        "--spp",
        "4",
        "--size",
        "32x32",
        "--mesa-images",
        outside.arg(),
    ]);
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "{stderr}");
    assert!(stderr.contains("demo finished in"), "{stderr}");
    assert_eq!(png_size(&out.0.join("high-resolution.png")), (160, 160));
    for f in [
        "reference-box.png",
        "reference.png",
        "nearest.png",
        "bilinear-mip-nearest.png",
        "trilinear.png",
        "aniso16.png",
        "ewa.png",
        "mip-level.png",
        "mip-level-continuous.png",
        "level-0.png",
        "level-2.png",
        "level-4.png",
        "trilinear-lod-min.png",
        "trilinear-lod-mean.png",
    ] {
        assert_eq!(png_size(&out.0.join(f)), (32, 32), "{f}");
    }
    // The pyramid of the 512x512 checker: 512 + 256 + ... + 1 wide, 512 high.
    assert_eq!(png_size(&out.0.join("pyramid.png")), (1023, 512));
    // "Everything at level 0" is bilinear without mipmaps: the same image.
    assert_eq!(
        std::fs::read(out.0.join("level-0.png")).unwrap(),
        std::fs::read(out.0.join("bilinear.png")).unwrap()
    );
    let html = std::fs::read_to_string(out.0.join("index.html")).unwrap();
    assert!(html.contains("The lecture's figures"));
    assert!(html.contains("Everything at one level") && html.contains("Why D = max"));
    assert!(
        html.contains("signal, not noise"),
        "the box reference's moire is explained"
    );
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.0.join("metrics.json")).unwrap())
            .unwrap();
    assert_eq!(json["scene"], "grazing-plane");
    // Every filter of `Filter::ALL`.
    let filters = json["filters"].as_array().unwrap();
    assert_eq!(filters.len(), 16);
    // The outside image, listed by its file name, scores what the same render scores.
    let outside = &json["outside_images"][0];
    assert_eq!(outside["label"], "other-trilinear");
    let trilinear = filters.iter().find(|f| f["filter"] == "trilinear").unwrap();
    for key in ["psnr_covered", "ssim", "flip"] {
        assert_eq!(outside[key], trilinear[key], "{key}");
    }
    assert_eq!(
        outside["psnr_covered_vs"]["box"],
        trilinear["psnr_covered_vs"]["box"]
    );
    assert!(html.contains("other-trilinear (outside)"));
}

#[test]
fn demo_refuses_bad_outside_images_before_rendering() {
    let out = TempDir::new("demo-bad-outside");
    let dir = TempDir::new("demo-outside-bad");
    std::fs::create_dir_all(&dir.0).unwrap();
    let run = || texfilter(&["demo", "--out", out.arg(), "--mesa-images", dir.arg()]);
    let o = run();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains(dir.arg()) && stderr.contains("no .png"),
        "{stderr}"
    );
    // An image of the wrong size is named with its size.
    let png = dir.0.join("small.png");
    let r = texfilter(&["render", "--size", "8x8", "-o", png.to_str().unwrap()]);
    assert!(r.status.success());
    let o = run();
    let stderr = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(2), "{stderr}");
    assert!(
        stderr.contains("small.png") && stderr.contains("8x8"),
        "{stderr}"
    );
    assert!(!out.0.exists());
}

#[test]
fn demo_refuses_a_bad_size() {
    let out = TempDir::new("demo-bad");
    let o = texfilter(&["demo", "--out", out.arg(), "--size", "4000x4000"]);
    assert_eq!(
        o.status.code(),
        Some(2),
        "{}",
        String::from_utf8_lossy(&o.stderr)
    );
    assert!(!out.0.exists());
}
