//! `texfilter serve`: the interactive explorer. An HTTP server (axum on tokio) that ships
//! its page inside the binary ([`assets`]) and renders on request with the same code path
//! as `texfilter render` ([`settings`] turns a query into the CLI's validated types, and
//! [`crate::render`] renders them), so a frame in the browser is the PNG the command line
//! writes for the same settings.
//!
//! Modules, one per concern: [`settings`] (query parameters to render settings),
//! [`scenes`] (built-in and uploaded scenes, cached per colour space), [`references`]
//! (the supersampled reference, rendered in the background one at a time and cached per
//! view), [`gate`] (how many renders run at once, newest request wins), [`uploads`]
//! (multipart uploads and their caps), [`routes`] (the HTTP endpoints), [`error`] (JSON
//! errors).

mod assets;
mod error;
mod gate;
mod references;
mod routes;
mod scenes;
mod settings;
mod uploads;

use std::net::{IpAddr, SocketAddr};
use std::sync::Arc;
use std::time::Duration;

use anyhow::{Context, Result};
use clap::Args;

pub use routes::router;

/// `texfilter serve` flags.
#[derive(Args, Debug, Clone)]
pub struct ServeArgs {
    /// Address to listen on. Anything but a loopback address exposes the explorer (and
    /// its uploads) to the network: a warning is printed.
    #[arg(long, default_value = "127.0.0.1")]
    pub host: String,
    /// Port to listen on (0: any free port; the URL printed says which).
    #[arg(long, default_value_t = 8000)]
    pub port: u16,
    /// Open the page in the default browser (xdg-open).
    #[arg(long)]
    pub open: bool,
    /// Largest upload accepted, in MiB (all files of one upload together).
    #[arg(long, default_value_t = 16)]
    pub max_upload_mb: u32,
    /// Largest texture side accepted in uploads.
    #[arg(long, default_value_t = 4096)]
    pub max_upload_texture_size: u32,
    /// Most triangles accepted in an uploaded mesh.
    #[arg(long, default_value_t = 1_000_000)]
    pub max_upload_triangles: usize,
    /// Renders running at once; further requests wait (up to 4 per running render), beyond
    /// that they are answered 503 with Retry-After.
    #[arg(long, default_value_t = 2)]
    pub max_renders: usize,
}

/// Caps the server enforces, from the flags.
#[derive(Clone, Copy, Debug, serde::Serialize)]
pub struct Limits {
    pub max_upload_bytes: usize,
    pub max_texture_side: u32,
    pub max_triangles: usize,
    pub max_renders: usize,
    pub max_waiting: usize,
    /// Largest image side a request may ask for.
    pub max_image_side: u32,
    /// Most samples per pixel of a filter render.
    pub max_spp: u32,
    /// Most samples per pixel of a reference.
    pub max_reference_spp: u32,
    /// Uploads kept (each kind); the oldest is dropped beyond.
    pub max_uploads: usize,
}

impl Limits {
    pub fn from_args(a: &ServeArgs) -> Result<Self> {
        if a.max_renders == 0 {
            anyhow::bail!(texfilter::Error::invalid(
                "--max-renders must be at least 1"
            ));
        }
        if a.max_upload_mb == 0 || a.max_upload_mb > 1024 {
            anyhow::bail!(texfilter::Error::invalid(
                "--max-upload-mb out of range (1 to 1024)"
            ));
        }
        Ok(Limits {
            max_upload_bytes: a.max_upload_mb as usize * 1024 * 1024,
            max_texture_side: a.max_upload_texture_size,
            max_triangles: a.max_upload_triangles,
            max_renders: a.max_renders,
            max_waiting: 4 * a.max_renders,
            ..Limits::default()
        })
    }
}

impl Default for Limits {
    fn default() -> Self {
        Limits {
            max_upload_bytes: 16 * 1024 * 1024,
            max_texture_side: 4096,
            max_triangles: 1_000_000,
            max_renders: 2,
            max_waiting: 8,
            max_image_side: 2048,
            max_spp: 64,
            max_reference_spp: 1024,
            max_uploads: 4,
        }
    }
}

/// Everything the handlers share.
pub struct AppState {
    pub limits: Limits,
    pub scenes: scenes::Scenes,
    pub references: references::References,
    pub gate: gate::Gate,
    pub recent: routes::Recent,
}

impl AppState {
    pub fn new(limits: Limits) -> Arc<Self> {
        Arc::new(AppState {
            limits,
            scenes: scenes::Scenes::new(limits),
            references: references::References::start(),
            gate: gate::Gate::new(limits.max_renders, limits.max_waiting),
            recent: Default::default(),
        })
    }
}

/// Whether `host` names only loopback addresses (then nothing outside this machine can
/// connect).
pub fn is_loopback(host: &str) -> bool {
    if host.eq_ignore_ascii_case("localhost") {
        return true;
    }
    host.trim_matches(['[', ']'])
        .parse::<IpAddr>()
        .is_ok_and(|ip| ip.is_loopback())
}

pub fn run(a: ServeArgs) -> Result<()> {
    let limits = Limits::from_args(&a)?;
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .worker_threads(2)
        .enable_all()
        .build()
        .context("cannot start the HTTP runtime")?;
    runtime.block_on(serve(a, limits))
}

async fn serve(a: ServeArgs, limits: Limits) -> Result<()> {
    let host = a.host.trim_matches(['[', ']']).to_string();
    let listener = tokio::net::TcpListener::bind((host.as_str(), a.port))
        .await
        .map_err(|e| {
            texfilter::Error::invalid(format!("cannot listen on {}:{}: {e}", a.host, a.port))
        })?;
    let addr: SocketAddr = listener.local_addr()?;
    if !is_loopback(&a.host) {
        eprintln!(
            "texfilter serve: warning: listening on {} — anyone who can reach this address can \
             use the explorer and upload files to it (the default, 127.0.0.1, is this machine only)",
            addr
        );
    }
    let url = match addr {
        SocketAddr::V6(v6) => format!("http://[{}]:{}/", v6.ip(), v6.port()),
        SocketAddr::V4(v4) => format!("http://{}:{}/", v4.ip(), v4.port()),
    };
    println!("texfilter explorer: {url}  (Ctrl-C stops it)");
    use std::io::Write;
    std::io::stdout().flush().ok();
    if a.open {
        if let Err(e) = std::process::Command::new("xdg-open").arg(&url).spawn() {
            eprintln!("texfilter serve: cannot open a browser (xdg-open: {e}); open {url}");
        }
    }
    let app = router(AppState::new(limits));
    serve_http(listener, app, async {
        tokio::signal::ctrl_c().await.ok();
        eprintln!("texfilter serve: stopping");
    })
    .await
}

/// A client must send its request headers within this time.
const HEADER_TIMEOUT: Duration = Duration::from_secs(10);

/// Open requests get this long to finish after Ctrl-C.
const SHUTDOWN_GRACE: Duration = Duration::from_secs(5);

/// Serves `app` on `listener` until `shutdown` resolves, with hyper's HTTP/1 and a header
/// read timeout: `axum::serve` sets none, so a client that never finished its headers
/// would hold its connection forever. (A request slower than a minute once its headers are
/// in is answered 408 by the router's timeout.) Then waits for open requests to finish.
async fn serve_http(
    listener: tokio::net::TcpListener,
    app: axum::Router,
    shutdown: impl std::future::Future<Output = ()>,
) -> Result<()> {
    use hyper_util::rt::{TokioIo, TokioTimer};
    let graceful = hyper_util::server::graceful::GracefulShutdown::new();
    tokio::pin!(shutdown);
    loop {
        let stream = tokio::select! {
            accepted = listener.accept() => match accepted {
                Ok((stream, _)) => stream,
                // Out of file descriptors and the like: wait, do not spin.
                Err(_) => {
                    tokio::time::sleep(Duration::from_millis(50)).await;
                    continue;
                }
            },
            () = &mut shutdown => break,
        };
        let service = hyper_util::service::TowerToHyperService::new(app.clone());
        let connection = hyper::server::conn::http1::Builder::new()
            .timer(TokioTimer::new())
            .header_read_timeout(HEADER_TIMEOUT)
            .serve_connection(TokioIo::new(stream), service);
        let connection = graceful.watch(connection);
        tokio::spawn(async move {
            let _ = connection.await;
        });
    }
    tokio::select! {
        () = graceful.shutdown() => {}
        () = tokio::time::sleep(SHUTDOWN_GRACE) => {}
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::is_loopback;

    #[test]
    fn loopback_hosts() {
        for h in ["127.0.0.1", "localhost", "::1", "[::1]", "127.0.0.2"] {
            assert!(is_loopback(h), "{h}");
        }
        for h in ["0.0.0.0", "192.168.1.4", "::", "example.org"] {
            assert!(!is_loopback(h), "{h}");
        }
    }
}
