//! The run-time choice of code (`texfilter::cpu`) through the binary: the x86-64-v3 code
//! and the baseline code (forced with `TEXFILTER_DISPATCH=portable`) render the same bytes
//! for every filter family, colour space and resolve, and `bench --json` says which code
//! ran. scripts/tests.d/25-old-cpu.sh checks the same on emulated CPUs without and with
//! AVX2.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh directory for this test's files.
fn temp_dir(test: &str) -> PathBuf {
    let dir =
        std::env::temp_dir().join(format!("texfilter-dispatch-{test}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).expect("a temp dir");
    dir
}

/// Runs the binary, forcing the baseline code when `portable`.
fn texfilter(args: &[&str], portable: bool) -> Output {
    let mut cmd = Command::new(env!("CARGO_BIN_EXE_texfilter"));
    cmd.args(args).env_remove("TEXFILTER_DISPATCH");
    if portable {
        cmd.env("TEXFILTER_DISPATCH", "portable");
    }
    let out = cmd.output().expect("the texfilter binary runs");
    assert!(
        out.status.success(),
        "{args:?} (portable: {portable}): {}",
        String::from_utf8_lossy(&out.stderr)
    );
    out
}

/// Whether this CPU runs the v3 code, asked independently of the library (this test is
/// compiled for baseline x86-64, so the macro really asks the CPU).
fn cpu_has_v3() -> bool {
    #[cfg(target_arch = "x86_64")]
    {
        std::is_x86_feature_detected!("avx")
            && std::is_x86_feature_detected!("avx2")
            && std::is_x86_feature_detected!("fma")
            && std::is_x86_feature_detected!("sse3")
            && std::is_x86_feature_detected!("ssse3")
            && std::is_x86_feature_detected!("sse4.1")
            && std::is_x86_feature_detected!("xsave")
            && std::is_x86_feature_detected!("cmpxchg16b")
            && std::is_x86_feature_detected!("movbe")
            && std::is_x86_feature_detected!("bmi1")
            && std::is_x86_feature_detected!("bmi2")
            && std::is_x86_feature_detected!("lzcnt")
            && std::is_x86_feature_detected!("f16c")
            && std::is_x86_feature_detected!("popcnt")
            && std::is_x86_feature_detected!("sse4.2")
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        false
    }
}

fn render(dir: &Path, name: &str, args: &[&str], portable: bool) -> Vec<u8> {
    let path = dir.join(format!(
        "{name}-{}.png",
        if portable { "portable" } else { "auto" }
    ));
    let path_str = path.to_str().expect("a UTF-8 temp path");
    let mut all = vec!["render", "--size", "96x64", "-o", path_str];
    all.extend_from_slice(args);
    texfilter(&all, portable);
    let img = image::open(&path).expect("the render is a PNG").to_rgba8();
    img.into_raw()
}

#[test]
fn both_codes_render_the_same_bytes() {
    if !cpu_has_v3() {
        // Both runs would take the baseline code: the comparison would prove nothing.
        eprintln!("dispatch_cli: this CPU lacks x86-64-v3; both renders run the baseline code");
    }
    let dir = temp_dir("render");
    let cases: &[(&str, &[&str])] = &[
        ("nearest", &["--filter", "nearest"]),
        ("bilinear", &["--filter", "bilinear", "--color", "linear"]),
        // The AVX2 two-level gathers (linear 8-bit) and the sRGB table path.
        (
            "trilinear-linear",
            &["--filter", "trilinear", "--color", "linear"],
        ),
        ("trilinear-srgb", &["--filter", "trilinear"]),
        (
            "aniso16",
            &["--filter", "aniso16", "--scene", "rotated-plane"],
        ),
        // The walk's texel and weight gathers, and the lane sums.
        ("ewa", &["--filter", "ewa", "--color", "linear"]),
        ("ewa-pbrt", &["--filter", "ewa-pbrt", "--scene", "tunnel"]),
        ("feline16", &["--filter", "feline16"]),
        // The wide resolve (paired AVX taps) and the per-quad jitter.
        (
            "gaussian",
            &[
                "--filter",
                "trilinear",
                "--spp",
                "8",
                "--pixel-filter",
                "gaussian",
            ],
        ),
        (
            "mip-levels",
            &["--filter", "trilinear", "--view", "mip-level-continuous"],
        ),
    ];
    for (name, args) in cases {
        let auto = render(&dir, name, args, false);
        let portable = render(&dir, name, args, true);
        assert!(
            auto == portable,
            "{name}: the two codes rendered different bytes"
        );
        // Not a blank picture: the comparison would then prove little.
        assert!(
            auto.chunks(4).any(|p| p != &auto[..4]),
            "{name} is one colour"
        );
    }
    let _ = std::fs::remove_dir_all(&dir);
}

#[test]
fn bench_says_which_code_ran() {
    let code = |portable: bool| {
        let out = texfilter(
            &[
                "bench",
                "--size",
                "16x16",
                "--frames",
                "1",
                "--warmup",
                "0",
                "--warmup-ms",
                "0",
                "--filters",
                "trilinear",
                "--json",
            ],
            portable,
        );
        let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("JSON");
        v[0]["code"].as_str().expect("a code key").to_string()
    };
    assert_eq!(code(true), "portable");
    let expected = if cpu_has_v3() {
        "x86-64-v3"
    } else {
        "portable"
    };
    assert_eq!(code(false), expected);
}
