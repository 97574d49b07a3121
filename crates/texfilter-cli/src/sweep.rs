//! `texfilter sweep SWEEP.toml`: every combination of a TOML sweep file measured against
//! the reference, as one table, by the Python package's `texfilter.sweep`.
//!
//! Why this hands over to Python instead of sweeping here: a sweep's reason to exist is
//! scaling out on Ray, whose client is Python, and its table is a DataFrame written as
//! Parquet or CSV. One implementation keeps the command line, `texfilter-sweep` and
//! `texfilter.sweep()` from drifting apart: this runs `PYTHON -m texfilter` with the same
//! arguments, where PYTHON is `--python`, else `$TEXFILTER_PYTHON`, else `python3`, and
//! says how to install the package when that interpreter lacks it.

use std::path::PathBuf;
use std::process::Command;

use anyhow::{bail, Context, Result};
use clap::Args;

/// Arguments of `texfilter sweep`.
#[derive(Args, Debug)]
pub struct SweepArgs {
    /// The sweep file (TOML: textures, filters, scenes, sizes, camera_paths, frames, spp,
    /// pixel_filter, seed, color, backend, address, workers, max_retries, out; see
    /// docs/python.md).
    pub sweep_file: PathBuf,
    /// Where the tasks run: local (all cores, the default) or ray.
    #[arg(long, value_parser = ["local", "ray"])]
    pub backend: Option<String>,
    /// A Ray cluster's address (default: a local Ray started for the run).
    #[arg(long)]
    pub address: Option<String>,
    /// Write the table here (.csv, or .parquet with pandas and pyarrow).
    #[arg(long)]
    pub out: Option<PathBuf>,
    /// The Python interpreter that has the texfilter package (default: $TEXFILTER_PYTHON,
    /// else python3).
    #[arg(long)]
    pub python: Option<PathBuf>,
}

/// The interpreter to run: the flag, the environment, or `python3`.
fn interpreter(a: &SweepArgs) -> PathBuf {
    a.python
        .clone()
        .or_else(|| std::env::var_os("TEXFILTER_PYTHON").map(PathBuf::from))
        .unwrap_or_else(|| PathBuf::from("python3"))
}

pub fn run(a: SweepArgs) -> Result<()> {
    if !a.sweep_file.is_file() {
        bail!(texfilter::Error::file(&a.sweep_file, "no such sweep file"));
    }
    let python = interpreter(&a);
    let has_package = Command::new(&python)
        .args(["-c", "import texfilter.sweeps"])
        .output()
        .with_context(|| {
            texfilter::Error::invalid(format!(
                "cannot run {} (texfilter sweep runs the Python package: set --python or \
                 TEXFILTER_PYTHON to an interpreter that has it)",
                python.display()
            ))
        })?;
    if !has_package.status.success() {
        bail!(texfilter::Error::invalid(format!(
            "{} has no texfilter package (texfilter sweep runs it: pip install ./python, \
             or set --python or TEXFILTER_PYTHON to the interpreter that has it)",
            python.display()
        )));
    }
    let mut cmd = Command::new(&python);
    cmd.args(["-m", "texfilter"]).arg(&a.sweep_file);
    if let Some(b) = &a.backend {
        cmd.args(["--backend", b]);
    }
    if let Some(addr) = &a.address {
        cmd.args(["--address", addr]);
    }
    if let Some(out) = &a.out {
        cmd.arg("--out").arg(out);
    }
    let status = cmd
        .status()
        .with_context(|| format!("cannot run {}", python.display()))?;
    match status.code() {
        Some(0) => Ok(()),
        // The Python side has printed its message (bad input exits 2 there too).
        Some(code) => std::process::exit(code),
        None => bail!("{} was killed by a signal", python.display()),
    }
}
