//! `texfilter bench`: time whole frames per filter, the way a GL benchmark times a driver.
//!
//! A frame is clear + rasterize + shade + resolve: the scene is loaded, its texture decoded
//! and its mip pyramid built once, before timing (as a GL driver's texture upload), then
//! `frame.render()` runs `warmup` times (or more, for at least `warmup_ms`) untimed and
//! `frames` times timed. The median is reported because a shared machine's outliers
//! (another process, a page fault storm) only ever make frames slower; the median ignores
//! them where the mean would not.
//!
//! Threads come from a pool built for this run (`--threads`), never the global one, so the
//! count is exactly what was asked for, and `--threads 1,2,4` benches several counts in one
//! process.

use std::time::{Duration, Instant};

use anyhow::{Context, Result};
use clap::Args;
use texfilter::sampler::Filter;
use texfilter::scene::{RenderOptions, Scene};

use crate::args::{parse_pixel_filter, SceneArgs};

#[derive(Args, Debug)]
pub struct BenchArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Comma-separated filters to time [default: every filter].
    #[arg(long)]
    pub filters: Option<String>,
    /// Worker threads, or a comma-separated list of counts to bench one after the other
    /// (e.g. 1,2,4) [default: all cores].
    #[arg(long)]
    pub threads: Option<String>,
    /// Timed frames per filter (the median of these is reported).
    #[arg(long, default_value_t = 10)]
    pub frames: u32,
    /// Untimed frames per filter before timing (caches, page faults, CPU clocks).
    #[arg(long, default_value_t = 2)]
    pub warmup: u32,
    /// Keep rendering untimed frames until at least this many milliseconds of warm-up
    /// have passed (and `--warmup` frames): on a busy shared host a freshly started worker
    /// pool can take a while to share the work (measured at such a time: a 256x256
    /// trilinear frame on two threads took 1.39 ms after 3 warm-up frames, 0.73 ms after
    /// 300; on the same host when quieter, 0.7 to 0.8 ms either way), and short frames fill
    /// little time per frame. 0: count frames only.
    #[arg(long, default_value_t = 200)]
    pub warmup_ms: u64,
    /// Samples per pixel (512 with --filters bilinear and --pixel-filter gaussian times the
    /// supersampled reference of docs/design.md).
    #[arg(long, default_value_t = 1)]
    pub spp: u32,
    /// Pixel filter for the resolve: box, tent or gaussian.
    #[arg(long, default_value = "box")]
    pub pixel_filter: String,
    /// Render target: rgba8 (a GL-like 8-bit framebuffer, encoded per --color, as GL
    /// drivers are timed) or float (the linear float image with per-pixel texel counts and
    /// coverage, what `render` and the metrics use).
    #[arg(long, default_value = "rgba8")]
    pub render_target: String,
    /// Print one JSON array instead of a table.
    #[arg(long)]
    pub json: bool,
}

/// What a benched frame renders into.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Target {
    Rgba8,
    Float,
}

impl Target {
    fn name(self) -> &'static str {
        match self {
            Target::Rgba8 => "rgba8",
            Target::Float => "float",
        }
    }
}

/// Parses `--render-target`.
fn parse_target(s: &str) -> Result<Target> {
    match s.to_ascii_lowercase().as_str() {
        "rgba8" => Ok(Target::Rgba8),
        "float" => Ok(Target::Float),
        other => Err(texfilter::Error::invalid(format!(
            "unknown --render-target '{other}' (expected rgba8 or float)"
        ))
        .into()),
    }
}

/// One filter's measurement; the first six fields are the documented JSON keys.
#[derive(Debug, serde::Serialize)]
pub struct BenchResult {
    pub filter: String,
    pub median_ms: f64,
    pub mpix_per_s: f64,
    /// Texels fetched per pixel, averaged over the whole image (sky pixels fetch none).
    pub texels_per_pixel: f64,
    pub threads: usize,
    pub frames: u32,
    pub min_ms: f64,
    pub max_ms: f64,
    pub warmup: u32,
    /// The warm-up floor asked for (`--warmup-ms`).
    pub warmup_ms: u64,
    /// Untimed frames actually rendered: `warmup`, or more to fill `warmup_ms`.
    pub warmup_frames: u32,
    pub spp: u32,
    /// The render target (rgba8 or float).
    pub target: Target,
    pub width: u32,
    pub height: u32,
    pub scene: String,
    pub color: String,
    /// Size of the scene's texture, level 0.
    pub texture_width: u32,
    pub texture_height: u32,
    /// Bytes the whole mip pyramid holds, as stored for sampling.
    pub pyramid_bytes: usize,
    /// `pyramid_bytes` over the bytes of level 0 as RGBA8 (4 per texel): the memory cost
    /// of the texel format and the pyramid together (a bare RGBA8 pyramid is 4/3).
    pub pyramid_over_rgba8: f64,
    /// Which code the hot paths ran: "x86-64-v3" or "portable" (`texfilter::cpu`).
    pub code: &'static str,
}

pub fn run(a: BenchArgs) -> Result<()> {
    let filters = match &a.filters {
        Some(list) => Filter::parse_list(list)?,
        None => Filter::ALL.to_vec(),
    };
    if filters.is_empty() {
        anyhow::bail!(texfilter::Error::invalid("--filters names no filter"));
    }
    if a.frames == 0 {
        anyhow::bail!(texfilter::Error::invalid("--frames must be at least 1"));
    }
    let thread_counts = match &a.threads {
        Some(list) => parse_thread_counts(list)?,
        None => vec![std::thread::available_parallelism().map_or(1, |n| n.get())],
    };
    parse_pixel_filter(&a.pixel_filter)?;
    let target = parse_target(&a.render_target)?;
    let (scene, (w, h)) = a.scene.load()?;
    let mut results = Vec::with_capacity(filters.len() * thread_counts.len());
    for &threads in &thread_counts {
        // A pool per count: the global pool's size is fixed once set, a local one is exact.
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .context("cannot start the worker threads")?;
        for &filter in &filters {
            results
                .push(pool.install(|| bench_filter(&scene, filter, (w, h), &a, target, threads))?);
        }
    }
    if a.json {
        println!("{}", serde_json::to_string_pretty(&results)?);
    } else {
        print!("{}", table(&results));
    }
    Ok(())
}

/// Builds the frame once, renders it untimed (`warmup` frames and at least `warmup_ms`),
/// then times `frames` renders. Runs on the current rayon pool (the caller installs it);
/// `threads` is that pool's size, for the record.
fn bench_filter(
    scene: &Scene,
    filter: Filter,
    (w, h): (u32, u32),
    a: &BenchArgs,
    target: Target,
    threads: usize,
) -> Result<BenchResult> {
    let opts = RenderOptions {
        samples_per_pixel: a.spp,
        pixel_filter: parse_pixel_filter(&a.pixel_filter)?,
        ..RenderOptions::new(w, h, filter.sampler())
    };
    let frame = scene.frame(&opts)?;
    // One image reused for every frame, as a GL framebuffer is: the first (warm-up or
    // timed) frame allocates it, later ones only overwrite it.
    let mut image = texfilter::framebuffer::RenderedImage::default();
    let mut rgba8 = texfilter::framebuffer::Rgba8Frame::default();
    let encoding = scene.color_space();
    let mut render = || match target {
        Target::Float => {
            frame.render_into(&mut image, &|_, _| {});
            std::hint::black_box(&image);
        }
        Target::Rgba8 => {
            frame.render_rgba8_into(&mut rgba8, encoding, &|_, _| {});
            std::hint::black_box(&rgba8);
        }
    };
    let warmup_start = Instant::now();
    let warmup_floor = Duration::from_millis(a.warmup_ms);
    let mut warmup_frames = 0;
    while warmup_frames < a.warmup || warmup_start.elapsed() < warmup_floor {
        render();
        warmup_frames += 1;
    }
    let mut times = Vec::with_capacity(a.frames as usize);
    for _ in 0..a.frames {
        let start = Instant::now();
        render();
        times.push(start.elapsed());
    }
    let texels_per_pixel = match target {
        Target::Float => image.mean_texels(None),
        Target::Rgba8 => rgba8.mean_texels(),
    };
    let tex = &scene.texture;
    let median_ms = ms(median(&mut times));
    Ok(BenchResult {
        filter: filter.to_string(),
        median_ms,
        mpix_per_s: (w as f64 * h as f64) / (median_ms * 1e3),
        texels_per_pixel,
        threads,
        frames: a.frames,
        min_ms: ms(*times.iter().min().expect("frames >= 1")),
        max_ms: ms(*times.iter().max().expect("frames >= 1")),
        warmup: a.warmup,
        warmup_ms: a.warmup_ms,
        warmup_frames,
        spp: a.spp,
        target,
        width: w,
        height: h,
        scene: scene.name.clone(),
        color: a.scene.color.to_ascii_lowercase(),
        texture_width: tex.width(),
        texture_height: tex.height(),
        pyramid_bytes: tex.bytes(),
        pyramid_over_rgba8: tex.bytes() as f64 / (4.0 * tex.width() as f64 * tex.height() as f64),
        code: texfilter::cpu::dispatch_name(),
    })
}

/// Parses "N" or "N,M,...": thread counts, each at least 1.
fn parse_thread_counts(list: &str) -> Result<Vec<usize>> {
    let bad =
        || texfilter::Error::invalid(format!("--threads '{list}' is not a list of counts >= 1"));
    let counts: Vec<usize> = list
        .split(',')
        .map(|t| t.trim().parse::<usize>().map_err(|_| bad()))
        .collect::<Result<_, _>>()?;
    if counts.contains(&0) {
        return Err(bad().into());
    }
    Ok(counts)
}

/// The median (mean of the middle two for an even count). `times` must not be empty.
fn median(times: &mut [Duration]) -> Duration {
    times.sort();
    let n = times.len();
    if n % 2 == 1 {
        times[n / 2]
    } else {
        (times[n / 2 - 1] + times[n / 2]) / 2
    }
}

fn ms(d: Duration) -> f64 {
    d.as_secs_f64() * 1e3
}

/// The human-readable table: one row per filter and thread count, columns aligned.
fn table(results: &[BenchResult]) -> String {
    let Some(first) = results.first() else {
        return String::new();
    };
    let mut out = format!(
        "{} {}x{}, {} colour, {} spp, {} target, {} code, median of {} frames after at least {} \
         warm-up frames and {} ms\n",
        first.scene,
        first.width,
        first.height,
        first.color,
        first.spp,
        first.target.name(),
        first.code,
        first.frames,
        first.warmup,
        first.warmup_ms
    );
    let name_w = results
        .iter()
        .map(|r| r.filter.len())
        .max()
        .unwrap_or(6)
        .max(6);
    out += &format!(
        "{:<name_w$}  {:>7}  {:>10}  {:>10}  {:>10}  {:>10}\n",
        "filter", "threads", "median ms", "min ms", "Mpix/s", "texels/px"
    );
    for r in results {
        out += &format!(
            "{:<name_w$}  {:>7}  {:>10.2}  {:>10.2}  {:>10.1}  {:>10.2}\n",
            r.filter, r.threads, r.median_ms, r.min_ms, r.mpix_per_s, r.texels_per_pixel
        );
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn thread_counts_parse_and_reject_zero() {
        assert_eq!(parse_thread_counts("3").unwrap(), [3]);
        assert_eq!(parse_thread_counts("1, 2,4").unwrap(), [1, 2, 4]);
        for bad in ["0", "1,0", "", "two", "1,,2", "-1"] {
            assert!(parse_thread_counts(bad).is_err(), "{bad:?} accepted");
        }
    }

    #[test]
    fn median_of_odd_and_even_counts() {
        let d = Duration::from_millis;
        assert_eq!(median(&mut [d(5), d(1), d(3)]), d(3));
        assert_eq!(median(&mut [d(4), d(1), d(2), d(100)]), d(3));
    }
}
