//! `render --mip-level K` and `--lod-formula min|mean` from the command line: level 0 is
//! bilinear without mipmaps (the same PNG), bad levels exit 2 with the flag named.

use std::process::{Command, Output};

fn texfilter(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_texfilter"))
        .args(args)
        .output()
        .expect("texfilter runs")
}

/// The PNG `render` writes with `extra` flags (48x40 unless `extra` sets `--size`).
fn render_to(name: &str, extra: &[&str]) -> Vec<u8> {
    let path = std::env::temp_dir().join(format!(
        "texfilter-levels-{name}-{}.png",
        std::process::id()
    ));
    let p = path.to_str().unwrap();
    let mut args = vec!["render", "-o", p];
    if !extra.contains(&"--size") {
        args.extend(["--size", "48x40"]);
    }
    args.extend_from_slice(extra);
    let o = texfilter(&args);
    assert!(
        o.status.success(),
        "{name}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    let bytes = std::fs::read(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    bytes
}

#[test]
fn mip_level_zero_renders_what_bilinear_renders() {
    assert_eq!(
        render_to("level0", &["--mip-level", "0"]),
        render_to("bilinear", &["--filter", "bilinear"])
    );
    // Level 2 and the formulas give other pictures (at 128x128, where the plane's near
    // rows read levels finer than the checker's grey level 4).
    let level2 = render_to("level2", &["--mip-level", "2"]);
    assert_ne!(level2, render_to("level0b", &["--mip-level", "0"]));
    let at = |name, formula| render_to(name, &["--size", "128x128", "--lod-formula", formula]);
    let max = at("max", "length");
    assert_ne!(at("min", "min"), max);
    assert_ne!(at("mean", "mean"), max);
}

#[test]
fn bad_mip_levels_exit_2_and_write_nothing() {
    for (k, expect) in [
        ("-1", "mip level -1"),
        ("nan", "mip level NaN"),
        ("inf", "mip level inf"),
    ] {
        let path =
            std::env::temp_dir().join(format!("texfilter-bad-level-{}.png", std::process::id()));
        let o = texfilter(&["render", "--mip-level", k, "-o", path.to_str().unwrap()]);
        let stderr = String::from_utf8_lossy(&o.stderr);
        assert_eq!(o.status.code(), Some(2), "{k}: {stderr}");
        assert!(
            stderr.contains("--mip-level") && stderr.contains(expect),
            "{k}: {stderr}"
        );
        assert!(!path.exists());
    }
    let o = texfilter(&[
        "render",
        "--mip-level",
        "2",
        "--filter",
        "ewa",
        "-o",
        "/tmp/x.png",
    ]);
    assert_eq!(o.status.code(), Some(2));
}
