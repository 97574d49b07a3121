//! The report directory of a small scene: every file is there, metrics.json parses and
//! holds every filter, the page references only files that exist.

use std::collections::BTreeSet;
use std::path::{Path, PathBuf};

use texfilter::color::ColorSpace;
use texfilter::report::{
    self, compare, cost_file, crop_file, error_file, render_file, write_report, CompareOptions,
    Comparison,
};
use texfilter::sampler::Filter;
use texfilter::scene;

/// A fresh directory under the system's temporary directory, removed on drop.
struct TempDir(PathBuf);

impl TempDir {
    fn new(name: &str) -> Self {
        let dir = std::env::temp_dir().join(format!("texfilter-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&dir);
        TempDir(dir)
    }
}

impl Drop for TempDir {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.0);
    }
}

fn small_comparison() -> Comparison {
    let scene = scene::builtin("grazing-plane", ColorSpace::Srgb).unwrap();
    let mut opts = CompareOptions::new(64, 64);
    opts.reference.samples_per_pixel = 4;
    opts.timing_repeats = 1;
    compare(&scene, &opts, &|_, _, _| {}).unwrap()
}

/// Every file the report must hold for `filters`.
fn expected_files(filters: &[Filter]) -> Vec<String> {
    let mut names: Vec<String> = [
        report::REFERENCE_FILE,
        report::MIP_LEVEL_FILE,
        report::MIP_LEVEL_CONTINUOUS_FILE,
        report::PLOT_FILE,
        report::JSON_FILE,
        report::CSV_FILE,
        report::PAGE_FILE,
    ]
    .iter()
    .map(|s| s.to_string())
    .collect();
    for &f in filters {
        names.push(render_file(f));
        names.push(error_file(f));
        names.push(cost_file(f));
        names.push(crop_file(&render_file(f)));
    }
    names.push(crop_file(report::REFERENCE_FILE));
    names
}

/// The values of every `src="..."` and `href="..."` attribute of `html`.
fn referenced(html: &str) -> Vec<String> {
    let mut out = Vec::new();
    for attr in ["src=\"", "href=\""] {
        let mut rest = html;
        while let Some(i) = rest.find(attr) {
            rest = &rest[i + attr.len()..];
            let end = rest.find('"').expect("attribute closed");
            out.push(rest[..end].to_string());
            rest = &rest[end..];
        }
    }
    out
}

fn png_size(path: &Path) -> (u32, u32) {
    image::image_dimensions(path).unwrap()
}

#[test]
fn report_holds_every_file_and_the_page_only_links_existing_ones() {
    let c = small_comparison();
    let dir = TempDir::new("report");
    let written = write_report(&dir.0, &c).unwrap();
    let present: BTreeSet<String> = std::fs::read_dir(&dir.0)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert_eq!(
        written.len(),
        present.len(),
        "every written path is a file, once"
    );
    for name in expected_files(&Filter::ALL) {
        assert!(present.contains(&name), "missing {name}; have {present:?}");
    }
    assert!(
        !present.iter().any(|n| n.ends_with(".tmp")),
        "temporary files left: {present:?}"
    );
    for f in Filter::ALL {
        assert_eq!(png_size(&dir.0.join(render_file(f))), (64, 64));
        assert_eq!(png_size(&dir.0.join(error_file(f))), (64, 64));
    }

    let html = std::fs::read_to_string(dir.0.join(report::PAGE_FILE)).unwrap();
    let refs = referenced(&html);
    assert!(
        refs.len() > 4 * Filter::ALL.len(),
        "{} references",
        refs.len()
    );
    for r in &refs {
        assert!(
            !r.contains("://") && !r.starts_with('/'),
            "not relative: {r}"
        );
        assert!(present.contains(r), "page references missing file {r}");
    }
    for f in Filter::ALL {
        assert!(refs.contains(&render_file(f)), "page does not show {f}");
        assert!(
            refs.contains(&error_file(f)),
            "page does not show {f}'s error map"
        );
    }
    assert!(refs.iter().any(|r| r == report::PLOT_FILE));
    assert!(html.contains("image-rendering: pixelated"));
    assert!(!html.contains("<script"), "the page needs no scripts");
}

#[test]
fn metrics_json_and_csv_hold_every_filter() {
    let c = small_comparison();
    let json: serde_json::Value = serde_json::from_str(&report::metrics_json(&c).unwrap()).unwrap();
    assert_eq!(json["scene"], "grazing-plane");
    assert_eq!(json["width"], 64);
    let r = &json["reference"];
    assert_eq!(r["samples_per_pixel"], 4);
    assert_eq!(r["pixel_filter"], "gaussian");
    assert_eq!(r["seed"], 1);
    assert!(r["noise_floor_psnr"].as_f64().unwrap() > 5.0);
    let rows = json["filters"].as_array().unwrap();
    let names: Vec<&str> = rows.iter().map(|r| r["filter"].as_str().unwrap()).collect();
    let expect: Vec<String> = Filter::ALL.iter().map(|f| f.to_string()).collect();
    assert_eq!(names, expect);
    for row in rows {
        for key in report::CSV_COLUMNS.iter().skip(1) {
            assert!(
                row[key].is_number(),
                "{key} of {} is {}",
                row["filter"],
                row[key]
            );
        }
        let psnr = row["psnr_covered"].as_f64().unwrap();
        assert!(psnr > 0.0 && psnr < 100.0, "{psnr}");
        let ssim = row["ssim"].as_f64().unwrap();
        assert!((-1.0..=1.0).contains(&ssim));
    }
    // Nearest fetches one texel per pixel, trilinear eight where two levels are read.
    let texels = |name: &str| {
        rows.iter().find(|r| r["filter"] == name).unwrap()["texels_per_pixel"]
            .as_f64()
            .unwrap()
    };
    assert!((texels("nearest") - 1.0).abs() < 1e-9);
    assert!(texels("trilinear") > 4.0 && texels("trilinear") <= 8.0);

    // PSNR against the further references (box and tent by default), by name.
    for row in rows {
        for pf in ["box", "tent"] {
            let v = row["psnr_covered_vs"][pf].as_f64();
            assert!(v.is_some_and(|v| v > 0.0 && v < 100.0), "{pf}: {}", row);
        }
    }
    assert!(json["verdicts"].as_array().is_some_and(|v| !v.is_empty()));

    let csv = report::metrics_csv(&c);
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(
        lines[0],
        report::CSV_COLUMNS.join(",") + ",psnr_covered_vs_box,psnr_covered_vs_tent"
    );
    assert_eq!(lines.len(), 1 + Filter::ALL.len());
    for (line, f) in lines[1..].iter().zip(Filter::ALL) {
        let cells: Vec<&str> = line.split(',').collect();
        assert_eq!(cells.len(), report::CSV_COLUMNS.len() + 2);
        assert_eq!(cells[0], f.to_string());
        assert!(cells[1].parse::<f64>().is_ok(), "{line}");
    }
}

#[test]
fn terminal_table_lists_every_filter_and_the_noise_floor() {
    let c = small_comparison();
    let table = report::format_table(&c);
    for f in Filter::ALL {
        assert!(
            table
                .lines()
                .any(|l| l.split_whitespace().next() == Some(&f.to_string())),
            "{f} missing from\n{table}"
        );
    }
    assert!(table.contains("noise floor"), "{table}");
    assert!(
        table.contains("4 spp") && table.contains("gaussian"),
        "{table}"
    );
}

#[test]
fn crop_lies_on_the_ground_below_the_horizon() {
    let c = small_comparison();
    let (x, y, w, h) = c.crop;
    assert!(
        x + w <= 64 && y + h <= 64 && w >= 8 && h >= 1,
        "{:?}",
        c.crop
    );
    let covered = c.reference.fully_covered();
    let centre = ((y + h / 2) * 64 + x + w / 2) as usize;
    assert!(
        covered[centre],
        "crop {:?} centre is not on the plane",
        c.crop
    );
    // docs/design.md: the far edge lands near 47.4 % of the height, so the plane starts there.
    assert!(
        y as f64 >= 0.45 * 64.0,
        "crop {:?} reaches into the sky",
        c.crop
    );
}

#[test]
fn writing_under_a_file_fails_cleanly() {
    let c = small_comparison();
    let dir = TempDir::new("report-file");
    std::fs::create_dir_all(&dir.0).unwrap();
    let file = dir.0.join("not-a-dir");
    std::fs::write(&file, b"x").unwrap();
    let err = write_report(&file.join("out"), &c).unwrap_err();
    assert!(err.to_string().contains("not-a-dir"), "{err}");
}

#[test]
fn bad_options_are_refused_before_rendering() {
    let scene = scene::builtin("grazing-plane", ColorSpace::Srgb).unwrap();
    let mut opts = CompareOptions::new(16, 16);
    opts.filters.clear();
    assert!(compare(&scene, &opts, &|_, _, _| panic!("rendered")).is_err());
    let mut opts = CompareOptions::new(16, 16);
    opts.reference.samples_per_pixel = 0;
    assert!(compare(&scene, &opts, &|_, _, _| panic!("rendered")).is_err());
    let mut opts = CompareOptions::new(16, 16);
    opts.lod_bias = f32::NAN;
    assert!(compare(&scene, &opts, &|_, _, _| panic!("rendered")).is_err());
}

#[test]
fn verdicts_say_what_changes_with_the_reference_kernel() {
    // The grazing plane at 96x96: anisotropic 16x keeps detail that a Gaussian pixel
    // removes and a box keeps, so it scores far higher against the box reference, and its
    // order against trilinear flips (docs/design.md, "The brief's expectations that did not
    // hold").
    let scene = scene::builtin("grazing-plane", ColorSpace::Srgb).unwrap();
    let mut opts = CompareOptions::new(96, 96);
    opts.filters = vec![
        Filter::Trilinear,
        Filter::Anisotropic(4),
        Filter::Anisotropic(16),
    ];
    opts.reference.samples_per_pixel = 64;
    opts.timing_repeats = 1;
    let c = report::compare(&scene, &opts, &|_, _, _| {}).unwrap();
    assert_eq!(c.other_references.len(), 2);
    let aniso = &c.filters[2];
    let vs_box = aniso.psnr_other[0];
    assert!(
        vs_box > aniso.errors.psnr_covered + 1.0,
        "{vs_box} vs {}",
        aniso.errors.psnr_covered
    );
    let v = report::verdicts(&c);
    // The best against each of the three references, then what changes with each further one.
    assert_eq!(v.len(), 3 + 2, "{v:?}");
    assert!(
        v[0].starts_with("Against the gaussian reference the best are trilinear"),
        "{v:?}"
    );
    // aniso4 is left out: one filter per family, the largest clamp.
    assert!(v.iter().all(|s| !s.contains("aniso4")), "{v:?}");
    assert!(
        v[3].contains("trilinear beats aniso16 against the gaussian reference")
            && v[3].contains("not against the box one"),
        "{}",
        v[3]
    );
    // No further reference: no verdicts.
    let mut one = opts.clone();
    one.other_references.clear();
    one.filters = vec![Filter::Trilinear];
    let c = report::compare(&scene, &one, &|_, _, _| {}).unwrap();
    assert!(c.other_references.is_empty() && report::verdicts(&c).is_empty());
}
