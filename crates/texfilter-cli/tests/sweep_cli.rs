//! `texfilter sweep`: what it says when it cannot run the Python package's sweep (a missing
//! sweep file, an interpreter that does not run, one without the package): exit 2, a
//! message that names the problem and the fix, no table written. That the sweep itself
//! gives the Python table is tested by the Python suite (`python/tests/test_sweep.py`),
//! where the package is installed.

use std::path::PathBuf;
use std::process::{Command, Output};

fn sweep(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_texfilter"))
        .arg("sweep")
        .args(args)
        .env_remove("TEXFILTER_PYTHON")
        .output()
        .expect("texfilter runs")
}

fn fails_with(out: &Output, needle: &str) {
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "stderr: {stderr}");
    assert!(stderr.contains(needle), "expected {needle:?} in: {stderr}");
}

/// A sweep file under the temporary directory, and where its table would go.
fn spec(name: &str) -> (PathBuf, PathBuf) {
    let dir = std::env::temp_dir().join(format!("texfilter-sweep-{name}-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let file = dir.join("sweep.toml");
    std::fs::write(
        &file,
        "filters = [\"trilinear\"]\nsizes = [[16, 16]]\nspp = 2\n",
    )
    .unwrap();
    (file, dir.join("table.csv"))
}

#[test]
fn a_missing_sweep_file_is_named() {
    fails_with(&sweep(&["no/such/sweep.toml"]), "no/such/sweep.toml");
}

#[test]
fn an_interpreter_that_does_not_run_is_named_with_the_fix() {
    let (file, out) = spec("noexe");
    let o = sweep(&[
        file.to_str().unwrap(),
        "--python",
        "/no/such/python3",
        "--out",
        out.to_str().unwrap(),
    ]);
    fails_with(&o, "/no/such/python3");
    fails_with(&o, "TEXFILTER_PYTHON");
    assert!(!out.exists());
}

#[test]
fn an_interpreter_without_the_package_says_how_to_install_it() {
    let (file, out) = spec("nopkg");
    // `false` runs and fails, as an interpreter that cannot import texfilter does.
    let o = sweep(&[
        file.to_str().unwrap(),
        "--python",
        "false",
        "--out",
        out.to_str().unwrap(),
    ]);
    fails_with(&o, "pip install ./python");
    assert!(!out.exists());
}

#[test]
fn a_bad_backend_is_refused_by_the_flag_parser() {
    let (file, _) = spec("backend");
    let o = sweep(&[file.to_str().unwrap(), "--backend", "dask"]);
    fails_with(&o, "dask");
}
