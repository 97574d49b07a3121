//! `texfilter score`: a texfilter render passed in as a file scores exactly what `compare`
//! measured for the same filter; an image of another scene scores lower; bad input exits 2.

use std::path::PathBuf;
use std::process::{Command, Output};

fn texfilter(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_texfilter"))
        .args(args)
        .output()
        .expect("texfilter runs")
}

fn ok(out: &Output) -> String {
    assert!(
        out.status.success(),
        "exit {:?}\nstderr: {}",
        out.status.code(),
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8(out.stdout.clone()).unwrap()
}

/// A fresh directory under the system's temporary directory, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir =
            std::env::temp_dir().join(format!("texfilter-score-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        std::fs::create_dir_all(&dir).unwrap();
        TempDir(dir)
    }
    fn path(&self, name: &str) -> String {
        self.0.join(name).to_str().unwrap().to_string()
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

const KEYS: [&str; 8] = [
    "psnr_covered",
    "psnr_all",
    "ssim",
    "ssim_all",
    "mae",
    "mae_all",
    "flip",
    "flip_all",
];

#[test]
fn a_texfilter_render_scores_what_compare_measured() {
    let dir = TempDir::new("same");
    let common = ["--scene", "rotated-plane", "--size", "96x80"];
    for filter in ["trilinear", "ewa"] {
        let png = dir.path(&format!("{filter}.png"));
        ok(&texfilter(
            &[&["render", "--filter", filter, "-o", &png][..], &common].concat(),
        ));
        let out_dir = dir.path(&format!("cmp-{filter}"));
        ok(&texfilter(
            &[
                &[
                    "compare",
                    "--filters",
                    filter,
                    "--spp",
                    "32",
                    "--out",
                    &out_dir,
                ][..],
                &common,
            ]
            .concat(),
        ));
        let score = ok(&texfilter(
            &[&["score", "--spp", "32", "--json", &png][..], &common].concat(),
        ));
        let score: serde_json::Value = serde_json::from_str(&score).unwrap();
        let metrics: serde_json::Value = serde_json::from_str(
            &std::fs::read_to_string(format!("{out_dir}/metrics.json")).unwrap(),
        )
        .unwrap();
        let measured = &metrics["filters"][0];
        assert_eq!(measured["filter"], filter);
        let scored = &score[0];
        for key in KEYS {
            assert!(measured[key].is_number(), "{key}: {}", measured[key]);
            assert_eq!(scored[key], measured[key], "{filter} {key}");
        }
    }
}

#[test]
fn another_scene_scores_lower_than_the_scene_itself() {
    let dir = TempDir::new("other");
    let (a, b) = (dir.path("grazing.png"), dir.path("tunnel.png"));
    ok(&texfilter(&[
        "render", "--size", "64x64", "--filter", "ewa", "-o", &a,
    ]));
    ok(&texfilter(&[
        "render", "--size", "64x64", "--scene", "tunnel", "-o", &b,
    ]));
    let score = ok(&texfilter(&[
        "score", "--size", "64x64", "--spp", "16", "--json", &a, &b,
    ]));
    let score: serde_json::Value = serde_json::from_str(&score).unwrap();
    let psnr = |i: usize| score[i]["psnr_all"].as_f64().unwrap();
    assert!(psnr(0) > psnr(1) + 5.0, "{} vs {}", psnr(0), psnr(1));
    assert!(score[0]["image"].as_str().unwrap().ends_with("grazing.png"));
}

#[test]
fn bad_images_exit_2_with_the_file_named() {
    let dir = TempDir::new("bad");
    let png = dir.path("small.png");
    ok(&texfilter(&["render", "--size", "32x32", "-o", &png]));
    let not_an_image = dir.path("notes.png");
    std::fs::write(&not_an_image, b"not a png").unwrap();
    for (args, needle) in [
        (vec!["score", "--size", "64x64", png.as_str()], "is 32x32"),
        (
            vec!["score", "--size", "32x32", not_an_image.as_str()],
            "notes.png",
        ),
        (
            vec!["score", "--size", "32x32", "/no/such/file.png"],
            "/no/such/file.png",
        ),
        (
            vec![
                "score",
                "--size",
                "32x32",
                "--pixel-filter",
                "sinc",
                png.as_str(),
            ],
            "sinc",
        ),
    ] {
        let out = texfilter(&args);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let stderr = String::from_utf8_lossy(&out.stderr);
        assert!(stderr.contains(needle), "{args:?}: {stderr}");
    }
}
