//! `texfilter bench` through the binary: the JSON contract (keys, one entry per filter, in
//! order) and exit code 2 on bad input. No timing is asserted: only that times are sane
//! numbers.

use std::process::{Command, Output};

fn texfilter(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_texfilter"))
        .args(args)
        .output()
        .expect("the texfilter binary runs")
}

/// Runs the binary, expects success, and parses stdout as JSON.
fn bench_json(args: &[&str]) -> serde_json::Value {
    let out = texfilter(args);
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    serde_json::from_slice(&out.stdout).expect("stdout is JSON")
}

const KEYS: [&str; 6] = [
    "filter",
    "median_ms",
    "mpix_per_s",
    "texels_per_pixel",
    "threads",
    "frames",
];

#[test]
fn json_has_one_entry_per_filter_with_every_key() {
    let v = bench_json(&[
        "bench",
        "--size",
        "32x24",
        "--frames",
        "2",
        "--warmup",
        "0",
        "--warmup-ms",
        "0",
        "--threads",
        "1",
        "--json",
        "--filters",
        "nearest,GL_LINEAR_MIPMAP_LINEAR,aniso4,ewa",
    ]);
    let entries = v.as_array().expect("a JSON array");
    let names: Vec<&str> = entries
        .iter()
        .map(|e| e["filter"].as_str().unwrap())
        .collect();
    assert_eq!(names, ["nearest", "trilinear", "aniso4", "ewa"]);
    for e in entries {
        for k in KEYS {
            assert!(e.get(k).is_some(), "entry {e} lacks key {k}");
        }
        assert_eq!(e["threads"], 1);
        assert_eq!(e["frames"], 2);
        let median = e["median_ms"].as_f64().unwrap();
        assert!(median > 0.0 && median.is_finite(), "{e}");
        // Mpixels/s is the pixel count over the median time, computed independently here.
        let mpix = 32.0 * 24.0 / (median * 1e3);
        assert!(
            (e["mpix_per_s"].as_f64().unwrap() - mpix).abs() <= 1e-6 * mpix,
            "{e}"
        );
    }
    // The default checker is 512x512 (docs/design.md), 8-bit: every level 512 >> i square at 4
    // bytes a texel, 10 levels: just under 4/3 of level 0.
    let e = &entries[0];
    assert_eq!(
        (e["texture_width"].as_u64(), e["texture_height"].as_u64()),
        (Some(512), Some(512))
    );
    let expected: u64 = (0..10).map(|i| (512u64 >> i).pow(2) * 4).sum();
    assert_eq!(e["pyramid_bytes"].as_u64(), Some(expected));
    let ratio = e["pyramid_over_rgba8"].as_f64().unwrap();
    assert!(
        (ratio - expected as f64 / (512.0 * 512.0 * 4.0)).abs() < 1e-9 && ratio < 4.0 / 3.0,
        "{ratio}"
    );
    // Nearest fetches one texel per covered pixel and the sky fetches none: (0, 1].
    let nearest = entries[0]["texels_per_pixel"].as_f64().unwrap();
    assert!(
        nearest > 0.0 && nearest <= 1.0,
        "nearest texels per pixel {nearest}"
    );
    // Trilinear fetches at most 8 per pixel; aniso4 at most 4 trilinear probes.
    let tri = entries[1]["texels_per_pixel"].as_f64().unwrap();
    let aniso = entries[2]["texels_per_pixel"].as_f64().unwrap();
    assert!(tri > nearest && tri <= 8.0, "trilinear {tri}");
    assert!(aniso >= tri && aniso <= 32.0, "aniso4 {aniso}");
}

#[test]
fn table_names_every_filter() {
    let out = texfilter(&[
        "bench",
        "--size",
        "16x16",
        "--frames",
        "1",
        "--filters",
        "bilinear,aniso2",
    ]);
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let text = String::from_utf8(out.stdout).unwrap();
    let rows: Vec<&str> = text
        .lines()
        .filter(|l| l.starts_with("bilinear") || l.starts_with("aniso2"))
        .collect();
    assert_eq!(rows.len(), 2, "table:\n{text}");
}

#[test]
fn bad_input_exits_2() {
    for args in [
        &["bench", "--size", "16x16", "--filters", "bicubic"][..],
        &["bench", "--size", "16x16", "--frames", "0"],
        &["bench", "--size", "16x16", "--threads", "0"],
        &["bench", "--size", "16x16", "--threads", "2,0"],
        &["bench", "--size", "0x16"],
        &["bench", "--size", "16x16", "--color", "cmyk"],
        &["bench", "--size", "16x16", "--spp", "0"],
        &["bench", "--size", "16x16", "--pixel-filter", "lanczos"],
        &["bench", "--size", "16x16", "--render-target", "rgba16"],
    ] {
        let out = texfilter(args);
        assert_eq!(
            out.status.code(),
            Some(2),
            "{args:?}: {}",
            String::from_utf8_lossy(&out.stderr)
        );
        assert!(out.stdout.is_empty(), "{args:?} printed results");
        assert!(!out.stderr.is_empty(), "{args:?} gave no message");
    }
}

#[test]
fn supersampled_frames_fetch_per_sample() {
    // Bilinear fetches 4 texels per covered sample: with 4 samples per pixel a covered
    // pixel costs 16, so the whole-image mean lies in (4, 16] when geometry covers a
    // good part of the image (the plane covers about half of it).
    let v = bench_json(&[
        "bench",
        "--size",
        "16x16",
        "--frames",
        "1",
        "--filters",
        "bilinear",
        "--spp",
        "4",
        "--pixel-filter",
        "gaussian",
        "--json",
    ]);
    let t = v[0]["texels_per_pixel"].as_f64().unwrap();
    assert!(
        t > 4.0 && t <= 16.0,
        "bilinear at 4 spp: {t} texels per pixel"
    );
    assert_eq!(v[0]["spp"], 4);
}

#[test]
fn thread_list_gives_one_entry_per_count_and_filter() {
    let v = bench_json(&[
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
        "nearest,trilinear",
        "--threads",
        "1,2",
        "--json",
    ]);
    let got: Vec<(String, u64)> = v
        .as_array()
        .unwrap()
        .iter()
        .map(|e| {
            (
                e["filter"].as_str().unwrap().to_string(),
                e["threads"].as_u64().unwrap(),
            )
        })
        .collect();
    let want = [
        ("nearest", 1),
        ("trilinear", 1),
        ("nearest", 2),
        ("trilinear", 2),
    ];
    assert_eq!(got, want.map(|(f, t)| (f.to_string(), t)));
    // The frames are the same whatever the thread count: so is their cost.
    assert_eq!(v[0]["texels_per_pixel"], v[2]["texels_per_pixel"]);
}

#[test]
fn both_render_targets_count_the_same_texels() {
    // The RGBA8 target keeps only the frame's texel total; its mean per pixel must equal the
    // float target's mean of per-pixel counts, for one sample and for a supersampled frame.
    for spp in ["1", "4"] {
        let run = |target: &str| {
            let v = bench_json(&[
                "bench",
                "--size",
                "37x29",
                "--frames",
                "1",
                "--warmup",
                "0",
                "--warmup-ms",
                "0",
                "--filters",
                "trilinear,aniso4",
                "--spp",
                spp,
                "--pixel-filter",
                "tent",
                "--render-target",
                target,
                "--json",
            ]);
            v.as_array()
                .unwrap()
                .iter()
                .map(|e| {
                    assert_eq!(e["target"], target);
                    e["texels_per_pixel"].as_f64().unwrap()
                })
                .collect::<Vec<_>>()
        };
        let (rgba8, float) = (run("rgba8"), run("float"));
        assert_eq!(rgba8, float, "spp {spp}");
        assert!(rgba8.iter().all(|&t| t > 1.0), "{rgba8:?}");
    }
}

/// `--warmup` frames are a count; `--warmup-ms` a floor on the warm-up's length that adds
/// frames when the count alone is shorter (a 16x16 frame takes microseconds, so 300 ms of
/// warm-up is many of them), and the JSON says how many ran.
#[test]
fn warmup_renders_the_frames_asked_and_more_to_fill_the_time_floor() {
    let run = |warmup: &str, warmup_ms: &str| {
        let v = bench_json(&[
            "bench",
            "--size",
            "16x16",
            "--frames",
            "1",
            "--threads",
            "1",
            "--json",
            "--filters",
            "nearest",
            "--warmup",
            warmup,
            "--warmup-ms",
            warmup_ms,
        ]);
        let e = &v.as_array().expect("a JSON array")[0];
        assert_eq!(e["warmup"], warmup.parse::<u64>().unwrap(), "{e}");
        assert_eq!(e["warmup_ms"], warmup_ms.parse::<u64>().unwrap(), "{e}");
        e["warmup_frames"]
            .as_u64()
            .expect("warmup_frames is a count")
    };
    assert_eq!(run("0", "0"), 0);
    assert_eq!(run("3", "0"), 3);
    assert!(run("2", "300") > 2);
}

/// `bench/ab.py`, the side-by-side timing of builds, run on this binary twice: one row per
/// filter and binary, the first binary's ratios exactly 1, the others' positive; and a
/// clear refusal of a single binary or of one that fails.
#[test]
fn ab_script_tables_every_filter_and_binary() {
    let script = concat!(env!("CARGO_MANIFEST_DIR"), "/../../bench/ab.py");
    let bin = env!("CARGO_BIN_EXE_texfilter");
    let ab = |args: &[&str]| {
        Command::new("python3")
            .arg(script)
            .args(args)
            .output()
            .expect("python3 runs bench/ab.py")
    };
    let bench = [
        "--",
        "--size",
        "16x16",
        "--filters",
        "nearest,trilinear",
        "--frames",
        "2",
        "--warmup",
        "0",
        "--warmup-ms",
        "0",
        "--threads",
        "1",
    ];
    let args: Vec<&str> = ["--rounds", "2", bin, bin]
        .iter()
        .chain(&bench)
        .copied()
        .collect();
    let out = ab(&args);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "stderr: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    let rows: Vec<Vec<&str>> = stdout
        .lines()
        .filter(|l| l.starts_with("nearest") || l.starts_with("trilinear"))
        .map(|l| l.split_whitespace().collect())
        .collect();
    assert_eq!(rows.len(), 4, "two filters x two binaries:\n{stdout}");
    for (k, row) in rows.iter().enumerate() {
        // filter, "(1t)", binary, median, ratio, fastest, ratio
        assert_eq!(row.len(), 7, "{row:?}");
        let n: Vec<f64> = [3, 4, 5, 6]
            .map(|i| row[i].parse().expect("a number"))
            .into();
        assert!(n.iter().all(|&x| x > 0.0 && x.is_finite()), "{row:?}");
        // Each build keeps its own runs, labelled by its place (the same path twice).
        assert!(row[2].starts_with(["1:", "2:"][k % 2]), "{row:?}");
        if k % 2 == 0 {
            assert_eq!(
                (n[1], n[3]),
                (1.0, 1.0),
                "the baseline's own ratios: {row:?}"
            );
        }
    }
    // One binary is not a comparison; a failing one stops the run with its error.
    let one: Vec<&str> = [bin].iter().chain(&bench).copied().collect();
    assert_eq!(ab(&one).status.code(), Some(2));
    let bad: Vec<&str> = ["--rounds", "1", bin, bin, "--", "--frames", "0"].to_vec();
    let out = ab(&bad);
    assert!(!out.status.success());
    assert!(String::from_utf8_lossy(&out.stderr).contains("exited 2"));
    // So does a binary that is not there.
    let missing: Vec<&str> = ["--rounds", "1", "/nonexistent/texfilter", bin].to_vec();
    let out = ab(&missing);
    assert!(!out.status.success());
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(
        stderr.contains("cannot run /nonexistent/texfilter"),
        "{stderr}"
    );
}

/// bench/mesa/hostload.py, which bench/mesa/run.sh's header uses to flag a run taken on a
/// busy host: its unit tests (bench/mesa/test_hostload.py), run here because run.sh itself
/// needs Mesa and is not part of the suite.
#[test]
fn host_load_of_a_mesa_run_is_tested() {
    let dir = concat!(env!("CARGO_MANIFEST_DIR"), "/../../bench/mesa");
    let out = Command::new("python3")
        .args([
            "-m",
            "unittest",
            "discover",
            "-s",
            dir,
            "-p",
            "test_hostload.py",
        ])
        .output()
        .expect("python3 runs");
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    assert!(stderr.contains("Ran 7 tests"), "{stderr}");
}
