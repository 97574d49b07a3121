//! The `texfilter` command line: a thin layer over the library. Raw flags are validated
//! into the library's typed options in one place ([`args`]); `main` maps errors to exit
//! codes (2 for bad input, 1 for failures while writing).

mod args;
mod bench;
mod compare;
mod demo;
mod export;
mod exr_file;
mod render;
mod score;
mod serve;
mod sweep;

use std::process::ExitCode;

use clap::{Parser, Subcommand};

/// Texture filtering done right: render textured triangles with any filter, compare the
/// filters against a supersampled reference, measure their cost.
#[derive(Parser)]
#[command(name = "texfilter", version, about, long_about = None)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene with one filter (or a visualization of it) to a PNG, or to OpenEXR (the float image) for an output named *.exr.
    Render(render::RenderArgs),
    /// Render every filter and the supersampled reference of a scene; write the report.
    Compare(compare::CompareArgs),
    /// The lecture's figure set on the grazing plane, with metrics: the main job.
    Demo(demo::DemoArgs),
    /// Time whole frames per filter (median of repeated frames).
    Bench(bench::BenchArgs),
    /// Score images rendered elsewhere (a GPU, Mesa, another renderer) against the
    /// supersampled reference of the same scene, with compare's metrics.
    Score(score::ScoreArgs),
    /// The interactive explorer in the browser: drag the camera, switch filters, compare.
    Serve(serve::ServeArgs),
    /// Measure every combination of a TOML sweep file (textures x scenes x sizes x camera
    /// paths x filters) as one table, locally or on Ray (runs the Python package's sweep).
    Sweep(sweep::SweepArgs),
    /// Write a scene's draw as files another renderer can draw exactly: the triangles with
    /// the clip-from-world matrix (triangles.bin), the texture (texture.png) and the rest
    /// (draw.json); bench/mesa's glbench draws them with --draw DIR.
    Export(export::ExportArgs),
}

fn main() -> ExitCode {
    // First, before any code that may use the instructions this build was compiled for
    // (a static message: no formatting code runs).
    if !texfilter::cpu::runs_this_build() {
        use std::io::Write;
        let mut err = std::io::stderr();
        let _ = err.write_all(b"texfilter: error: ");
        let _ = err.write_all(texfilter::cpu::UNSUPPORTED_CPU.as_bytes());
        let _ = err.write_all(b"\n");
        return ExitCode::from(1);
    }
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Render(a) => render::run(a),
        Command::Compare(a) => compare::run(a),
        Command::Demo(a) => demo::run(a),
        Command::Bench(a) => bench::run(a),
        Command::Score(a) => score::run(a),
        Command::Serve(a) => serve::run(a),
        Command::Sweep(a) => sweep::run(a),
        Command::Export(a) => export::run(a),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("texfilter: error: {e:#}");
            match e.downcast_ref::<texfilter::Error>() {
                Some(texfilter::Error::Io { .. }) => ExitCode::from(1),
                _ => ExitCode::from(2),
            }
        }
    }
}
