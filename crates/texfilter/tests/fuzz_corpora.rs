//! Replays the fuzz corpora (`fuzz/corpus/TARGET/`) and every saved crash input
//! (`fuzz/regressions/TARGET/`) through the fuzz targets' own entry functions
//! (`fuzz/entry.rs`), on stable and without libFuzzer: an input that once crashed, hung
//! or ran out of memory fails `cargo test` if it does again. `fuzz/README.md` says how
//! the corpora were made.

#[path = "../../../fuzz/entry.rs"]
mod entry;

use std::path::{Path, PathBuf};

/// The fuzz folder of the repository.
fn fuzz_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../fuzz")
}

/// Every file of `fuzz/{corpus,regressions}/target/` (sorted, so a failure names the
/// same input every run).
fn inputs(target: &str) -> Vec<PathBuf> {
    let mut files = Vec::new();
    for kind in ["corpus", "regressions"] {
        let Ok(entries) = std::fs::read_dir(fuzz_dir().join(kind).join(target)) else {
            continue;
        };
        for entry in entries {
            let path = entry.unwrap().path();
            if path.is_file() {
                files.push(path);
            }
        }
    }
    files.sort();
    files
}

/// Runs `entry` on every input of `target` (it must return, not panic), and checks that
/// the target has a corpus at all.
fn replay(target: &str, entry: fn(&[u8])) {
    let files = inputs(target);
    assert!(
        !files.is_empty(),
        "no corpus for fuzz target {target} under {}",
        fuzz_dir().display()
    );
    for path in files {
        let bytes = std::fs::read(&path).unwrap();
        let outcome = std::panic::catch_unwind(|| entry(&bytes));
        assert!(outcome.is_ok(), "fuzz input {} panics", path.display());
    }
}

#[test]
fn obj_mtl_corpus() {
    replay("obj_mtl", entry::obj_mtl);
}

#[test]
fn gltf_corpus() {
    replay("gltf", entry::gltf);
}

#[test]
fn scene_toml_corpus() {
    replay("scene_toml", entry::scene_toml);
}

#[test]
fn texture_decode_corpus() {
    replay("texture_decode", entry::texture_decode);
}

#[test]
fn pipeline_corpus() {
    replay("pipeline", entry::pipeline);
}
