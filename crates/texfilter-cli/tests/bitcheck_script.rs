//! `bench/bitcheck.py`, the bit-identity check of two builds, on a small matrix: this binary
//! against itself is identical in every case; against a wrapper that changes the mip
//! choice (`--lod-bias 0.5`) the mipmapped filters' files differ and nearest's do not; a
//! baseline that writes PNG bytes for `*.exr` is refused unless `--png-only` is given.

use std::os::unix::fs::PermissionsExt;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};

const SCRIPT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../../bench/bitcheck.py");
const BIN: &str = env!("CARGO_BIN_EXE_texfilter");
/// Two scenes, two filters, two views, three option sets: 24 EXR cases and 12 PNG ones.
const MATRIX: [&str; 8] = [
    "--scenes",
    "grazing-plane,homework",
    "--filters",
    "nearest,trilinear",
    "--views",
    "color,cost",
    "--size",
    "64x48",
];

fn bitcheck(old: &str, new: &str, extra: &[&str]) -> Output {
    Command::new("python3")
        .arg(SCRIPT)
        .args([old, new])
        .args(MATRIX)
        .args(extra)
        .output()
        .expect("python3 runs bench/bitcheck.py")
}

fn scratch(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("texfilter-bitcheck-{}-{name}", std::process::id()));
    std::fs::create_dir_all(&d).unwrap();
    d
}

/// An executable script at `dir/name` with `body`.
fn script(dir: &Path, name: &str, body: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, body).unwrap();
    std::fs::set_permissions(&path, std::fs::Permissions::from_mode(0o755)).unwrap();
    path.to_str().unwrap().to_string()
}

fn text(b: &[u8]) -> String {
    String::from_utf8_lossy(b).into_owned()
}

#[test]
fn the_same_build_is_identical_everywhere() {
    let o = bitcheck(BIN, BIN, &[]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(
        text(&o.stdout).contains("36 identical, 0 different"),
        "{}",
        text(&o.stdout)
    );
}

#[test]
fn a_changed_build_is_caught_file_by_file() {
    let dir = scratch("biased");
    let biased = script(
        &dir,
        "texfilter-biased",
        &format!("#!/bin/sh\nexec {BIN} \"$@\" --lod-bias 0.5\n"),
    );
    let out = dir.join("renders");
    let o = bitcheck(BIN, &biased, &["--out", out.to_str().unwrap()]);
    let stdout = text(&o.stdout);
    assert_eq!(o.status.code(), Some(1), "{stdout}{}", text(&o.stderr));
    let different: Vec<&str> = stdout
        .lines()
        .filter_map(|l| l.strip_prefix("DIFFERENT "))
        .collect();
    // The biased level moves trilinear's colour in the homework scene in every
    // option set (its float image and its 8-bit one), and the texels it reads on the plane
    // (whose colour at this size is the uniform grey of its last levels); nearest reads
    // level 0 whatever the bias.
    for opt in ["srgb", "linear-1t", "analytic-4spp-tent"] {
        let mut expected = vec![format!("grazing-plane-trilinear-cost-{opt}.exr")];
        for ext in ["exr", "png"] {
            expected.push(format!("homework-trilinear-color-{opt}.{ext}"));
        }
        for name in expected {
            assert!(different.contains(&name.as_str()), "{name} in {stdout}");
        }
    }
    assert!(
        different.iter().all(|n| n.contains("-trilinear-")),
        "{stdout}"
    );
    // The files are kept for a look.
    assert!(out.join("new/homework-trilinear-color-srgb.png").exists());
    std::fs::remove_dir_all(&dir).unwrap();
}

#[test]
fn a_baseline_without_exr_output_needs_png_only() {
    let dir = scratch("png-baseline");
    // A build from before `render -o *.exr`: PNG bytes whatever the name.
    let old = script(
        &dir,
        "texfilter-png",
        &format!(
            "#!/usr/bin/env python3\nimport os, subprocess, sys\nargs = sys.argv[1:]\n\
             k = args.index('-o') + 1\nwant = args[k]\nargs[k] = want + '.tmp.png'\n\
             r = subprocess.run(['{BIN}', *args]).returncode\n\
             r == 0 and os.replace(args[k], want)\nsys.exit(r)\n"
        ),
    );
    let o = bitcheck(&old, BIN, &[]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stdout));
    assert!(
        text(&o.stderr).contains("--png-only"),
        "{}",
        text(&o.stderr)
    );
    let o = bitcheck(&old, BIN, &["--png-only"]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    assert!(text(&o.stdout).contains("12 identical, 0 different"));
    // A binary that is not there, or a render that fails, is an error, not a difference.
    let o = bitcheck("/nonexistent/texfilter", BIN, &[]);
    assert_eq!(o.status.code(), Some(2));
    let o = bitcheck(BIN, BIN, &["--filters", "no-such-filter"]);
    assert_eq!(o.status.code(), Some(2));
    assert!(
        text(&o.stderr).contains("renders failed"),
        "{}",
        text(&o.stderr)
    );
    // A binary that exits 0 and writes nothing, into a folder holding an earlier run's
    // files: an error, not "identical" over the stale files.
    let out = dir.join("reused");
    let o = bitcheck(BIN, BIN, &["--out", out.to_str().unwrap()]);
    assert!(o.status.success(), "{}", text(&o.stderr));
    let silent = script(&dir, "texfilter-silent", "#!/bin/sh\nexit 0\n");
    for png_only in [false, true] {
        let mut extra = vec!["--out", out.to_str().unwrap()];
        if png_only {
            extra.push("--png-only");
        }
        let o = bitcheck(BIN, &silent, &extra);
        assert_eq!(o.status.code(), Some(2), "{}", text(&o.stdout));
        assert!(text(&o.stderr).contains("wrote no"), "{}", text(&o.stderr));
    }
    // Nothing to compare, or two scenes that would share files, is a usage error.
    let o = bitcheck(BIN, BIN, &["--png-only", "--views", "cost"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stdout));
    let o = bitcheck(BIN, BIN, &["--scenes", "a/x.toml,b/x.toml"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o.stdout));
    assert!(
        text(&o.stderr).contains("share output files"),
        "{}",
        text(&o.stderr)
    );
    std::fs::remove_dir_all(&dir).unwrap();
}
