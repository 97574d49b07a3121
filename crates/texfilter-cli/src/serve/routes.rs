//! The HTTP endpoints. Every answer of `/api/*` is JSON, or a PNG for `/api/render`; every
//! error is a 4xx (or 503 under load) with `{"error": ...}`. Work that takes milliseconds
//! or more runs on the blocking pool, behind the [`Gate`](super::gate::Gate).
//!
//! - `GET /` (and `/app.js`, `/style.css`): the page.
//! - `GET /api/info`: filters, views, scenes with their cameras, presets' vocabulary, caps.
//! - `GET /api/render?...`: the frame as PNG; headers `X-Render-Ms`,
//!   `X-Texels-Per-Pixel`, `X-Image-Size`.
//! - `GET /api/reference?...`: starts (or reports) the reference of that view.
//! - `GET /api/metrics?...`: PSNR, FLIP, SSIM, MAE and texels per pixel against the
//!   reference, as `texfilter compare` measures them.
//! - `GET /api/camera-path?path=orbit&frames=16&...`: the cameras of a path.
//! - `POST /api/upload`: multipart files, see [`uploads`](super::uploads).

use std::collections::{HashMap, VecDeque};
use std::sync::{Arc, Mutex};
use std::time::{Duration, Instant};

use axum::extract::rejection::QueryRejection;
use axum::extract::{DefaultBodyLimit, Query, State};
use axum::http::{header, HeaderValue, StatusCode};
use axum::response::{IntoResponse, Response};
use axum::routing::{get, post};
use axum::{Json, Router};
use texfilter::framebuffer::RenderedImage;
use texfilter::metrics;
use texfilter::report::CameraPath;
use texfilter::sampler::Filter;
use texfilter::scene::{Scene, View, BUILTIN_SCENES};

use super::assets;
use super::error::{ApiError, ApiResult};
use super::gate::superseded;
use super::references::{self, Status};
use super::settings::{as_color, RenderRequest, Shown};
use super::AppState;
use crate::render::{picture, render_options};

/// A request that has not finished after this long is answered 408 (slow clients).
const REQUEST_TIMEOUT: Duration = Duration::from_secs(60);

/// Colour renders kept for the metrics of the frame just shown.
const RECENT_RENDERS: usize = 4;

/// Top of the error view's scale: a mean absolute difference of this many 8-bit levels
/// (or more) is the hottest colour.
pub const ERROR_VIEW_MAX: f32 = 64.0;

pub fn router(app: Arc<AppState>) -> Router {
    let upload_limit = app.limits.max_upload_bytes + 256 * 1024;
    Router::new()
        .route("/", get(|| async { assets::page() }))
        .route("/app.js", get(|| async { assets::script() }))
        .route("/style.css", get(|| async { assets::style() }))
        .route("/api/info", get(info))
        .route("/api/render", get(render))
        .route("/api/reference", get(reference))
        .route("/api/metrics", get(metrics_of))
        .route("/api/camera-path", get(camera_path))
        .route(
            "/api/upload",
            post(super::uploads::upload).layer(DefaultBodyLimit::max(upload_limit)),
        )
        .fallback(|| async { ApiError::new(StatusCode::NOT_FOUND, "no such endpoint") })
        .method_not_allowed_fallback(|| async {
            ApiError::new(StatusCode::METHOD_NOT_ALLOWED, "method not allowed here")
        })
        .layer(tower_http::timeout::TimeoutLayer::with_status_code(
            StatusCode::REQUEST_TIMEOUT,
            REQUEST_TIMEOUT,
        ))
        .with_state(app)
}

/// The query, or a JSON 400.
fn query(
    q: Result<Query<HashMap<String, String>>, QueryRejection>,
) -> ApiResult<HashMap<String, String>> {
    q.map(|Query(q)| q)
        .map_err(|e| ApiError::bad_request(format!("malformed query: {}", e.body_text())))
}

/// Runs `work` on the blocking pool once the gate lets the request in.
async fn gated<T: Send + 'static>(
    app: &Arc<AppState>,
    req: &RenderRequest,
    work: impl FnOnce(&AppState) -> ApiResult<T> + Send + 'static,
) -> ApiResult<T> {
    let permit = app.gate.enter(&req.ticket).await?;
    let app = app.clone();
    tokio::task::spawn_blocking(move || {
        let _slot = permit;
        work(&app)
    })
    .await
    .map_err(|_| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, "render task failed"))?
}

async fn info(State(app): State<Arc<AppState>>) -> ApiResult<Json<serde_json::Value>> {
    // Building the scenes (meshes, checker pyramids) is work: once per process.
    static SCENES: std::sync::OnceLock<Vec<serde_json::Value>> = std::sync::OnceLock::new();
    let scenes = match SCENES.get() {
        Some(s) => s.clone(),
        None => {
            let mut scenes = Vec::new();
            for name in BUILTIN_SCENES {
                let s = texfilter::scene::builtin(name, texfilter::color::ColorSpace::Srgb)?;
                scenes.push(scene_json(name, &s));
            }
            SCENES.get_or_init(|| scenes).clone()
        }
    };
    Ok(Json(serde_json::json!({
        "filters": Filter::ALL.map(|f| f.to_string()),
        "views": ["color", "mip-level", "mip-level-continuous", "cost", "error", "flip", "reference"],
        "scenes": scenes,
        "derivatives": ["quad", "analytic"],
        "lod_formulas": ["length", "max-abs", "min", "mean"],
        "colors": ["srgb", "linear"],
        "pixel_filters": ["box", "tent", "gaussian"],
        "mip_filter_kernels": ["box", "lanczos3"],
        "camera_paths": CameraPath::ALL.map(|p| p.to_string()),
        "reference_spp": texfilter::reference::DEFAULT_SPP,
        "error_view_max": ERROR_VIEW_MAX,
        "limits": app.limits,
    })))
}

/// A scene's name, camera and default size for the page.
pub fn scene_json(id: &str, s: &Scene) -> serde_json::Value {
    let camera = s.camera().map(|c| {
        serde_json::json!({
            "eye": c.eye.to_array(), "target": c.target.to_array(), "fov": c.fov_y_degrees
        })
    });
    serde_json::json!({
        "id": id, "name": s.name, "camera": camera,
        "size": [s.default_size.0, s.default_size.1],
        "triangles": s.mesh.indices().len(),
        "texture": [s.texture.width(), s.texture.height()],
    })
}

/// One frame: the picture and what it cost.
struct Frame {
    png: Vec<u8>,
    /// Milliseconds to encode the PNG.
    encode_ms: f64,
    size: (u32, u32),
    ms: f64,
    texels_per_pixel: f64,
    /// What the heat map's top colour stands for, for the page's legend.
    legend: Option<String>,
}

async fn render(
    State(app): State<Arc<AppState>>,
    q: Result<Query<HashMap<String, String>>, QueryRejection>,
) -> ApiResult<Response> {
    let req = RenderRequest::parse(&query(q)?, &app.limits)?;
    let r = req.clone();
    let frame = gated(&app, &req, move |app| render_frame(app, &r)).await?;
    let mut response = (
        [
            (header::CONTENT_TYPE, "image/png"),
            (header::CACHE_CONTROL, "no-store"),
        ],
        frame.png,
    )
        .into_response();
    let h = response.headers_mut();
    let mut put = |name: &'static str, v: String| {
        if let Ok(v) = HeaderValue::from_str(&v) {
            h.insert(name, v);
        }
    };
    put("x-render-ms", format!("{:.2}", frame.ms));
    put("x-encode-ms", format!("{:.2}", frame.encode_ms));
    put(
        "x-texels-per-pixel",
        format!("{:.3}", frame.texels_per_pixel),
    );
    if let Some(legend) = frame.legend {
        put("x-legend", legend);
    }
    put("x-image-size", format!("{}x{}", frame.size.0, frame.size.1));
    Ok(response)
}

/// Renders what the request shows (on the blocking pool).
fn render_frame(app: &AppState, req: &RenderRequest) -> ApiResult<Frame> {
    if app.gate.superseded(&req.ticket) {
        return Err(superseded());
    }
    let (scene, size) = app.scenes.resolve(&req.choice, &req.camera, req.size)?;
    let mut legend = match req.shown {
        Shown::Error => Some(format!("mean |error| 0 to {ERROR_VIEW_MAX} levels of 255")),
        Shown::Flip => Some("FLIP 0 to 1".to_string()),
        _ => None,
    };
    let (pixels, ms, texels_per_pixel) = match req.shown {
        Shown::Render(view) => {
            let (image, ms) = render_view(app, req, &scene, size, view)?;
            if view == View::Cost {
                let max = image.texels.iter().copied().max().unwrap_or(0).max(1);
                legend = Some(format!("texels per pixel 0 to {max}"));
            }
            (picture(&scene, view, &image), ms, image.mean_texels(None))
        }
        Shown::Reference => {
            let reference = ready_reference(app, req, &scene, size)?;
            (
                reference.to_rgba8(scene.color_space()),
                0.0,
                reference.mean_texels(None),
            )
        }
        Shown::Error | Shown::Flip => {
            let reference = ready_reference(app, req, &scene, size)?;
            let (image, ms) = render_view(app, req, &scene, size, View::Color)?;
            let cs = scene.color_space();
            let (r8, t8) = (reference.to_rgba8(cs), image.to_rgba8(cs));
            let map = if req.shown == Shown::Flip {
                let flip = metrics::flip_map(&r8, &t8)?;
                texfilter::viz::heat_map(&flip, size.0, size.1, 1.0)
            } else {
                let err = error_map(&r8, &t8);
                texfilter::viz::heat_map(&err, size.0, size.1, ERROR_VIEW_MAX)
            };
            (map, ms, image.mean_texels(None))
        }
    };
    let start = Instant::now();
    let png = encode_png(&pixels)?;
    Ok(Frame {
        png,
        encode_ms: start.elapsed().as_secs_f64() * 1e3,
        size,
        ms,
        texels_per_pixel,
        legend,
    })
}

/// PNG with fast compression: lossless like the CLI's file, a few milliseconds sooner on
/// screen.
fn encode_png(img: &image::RgbaImage) -> ApiResult<Vec<u8>> {
    use image::codecs::png::{CompressionType, FilterType, PngEncoder};
    let mut png = Vec::new();
    let encoder =
        PngEncoder::new_with_quality(&mut png, CompressionType::Fast, FilterType::Adaptive);
    img.write_with_encoder(encoder)
        .map_err(|e| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, format!("PNG: {e}")))?;
    Ok(png)
}

/// Per pixel, the mean absolute difference of R, G and B in 8-bit levels.
pub fn error_map(reference: &image::RgbaImage, test: &image::RgbaImage) -> Vec<f32> {
    reference
        .pixels()
        .zip(test.pixels())
        .map(|(a, b)| {
            (0..3)
                .map(|c| (a.0[c] as f32 - b.0[c] as f32).abs())
                .sum::<f32>()
                / 3.0
        })
        .collect()
}

/// Renders a `texfilter render` view, timed; colour renders are kept for the metrics.
fn render_view(
    app: &AppState,
    req: &RenderRequest,
    scene: &Scene,
    size: (u32, u32),
    view: View,
) -> ApiResult<(Arc<RenderedImage>, f64)> {
    let key = render_key(req, scene, size);
    if view == View::Color {
        if let Some(hit) = recent(app)
            .lock()
            .expect("recent lock")
            .iter()
            .find(|r| r.0 == key)
        {
            return Ok((hit.1.clone(), hit.2));
        }
    }
    let mut opts = render_options(
        req.filter,
        view,
        req.spp,
        req.pixel_filter,
        &req.sampling,
        size,
    );
    if let Some(k) = req.mip_level {
        // As `texfilter render --mip-level`: validated when the request was parsed.
        opts.sampler = texfilter::sampler::SamplerDescriptor::at_mip_level(k)?;
    }
    let frame = scene.frame(&opts)?;
    let start = Instant::now();
    let image = Arc::new(frame.render());
    let ms = start.elapsed().as_secs_f64() * 1e3;
    if view == View::Color {
        let mut r = recent(app).lock().expect("recent lock");
        r.push_back((key, image.clone(), ms));
        while r.len() > RECENT_RENDERS {
            r.pop_front();
        }
    }
    Ok((image, ms))
}

/// Recent colour renders by [`render_key`], with their milliseconds.
pub type Recent = Mutex<VecDeque<(String, Arc<RenderedImage>, f64)>>;

fn recent(app: &AppState) -> &Recent {
    &app.recent
}

/// Everything a colour render depends on.
fn render_key(req: &RenderRequest, scene: &Scene, size: (u32, u32)) -> String {
    format!(
        "{:?}|{:?}|{size:?}|{}|{}|{:?}|{:?}",
        req.choice,
        scene.camera(),
        req.filter,
        req.spp,
        req.pixel_filter,
        req.sampling
    )
}

/// The reference's key for this request's view.
fn reference_key(req: &RenderRequest, scene: &Scene, size: (u32, u32)) -> references::Key {
    references::key(
        &format!("{:?}", req.choice),
        scene,
        &req.reference_options(size),
    )
}

/// The reference when it is ready; otherwise it is requested and the answer is 409 with
/// its progress (the page shows it and asks again).
fn ready_reference(
    app: &AppState,
    req: &RenderRequest,
    scene: &Scene,
    size: (u32, u32),
) -> ApiResult<Arc<RenderedImage>> {
    match request_reference(app, req, scene, size)? {
        Status::Ready(r) => Ok(r),
        other => Err(ApiError::new(
            StatusCode::CONFLICT,
            "the reference of this view is not ready yet",
        )
        .with_extra(serde_json::json!({ "reference": other.json() }))),
    }
}

fn request_reference(
    app: &AppState,
    req: &RenderRequest,
    scene: &Scene,
    size: (u32, u32),
) -> ApiResult<Status> {
    let opts = req.reference_options(size);
    let key = reference_key(req, scene, size);
    if let Some(s) = app.references.status(&key) {
        return Ok(s);
    }
    // Validate before queueing, so the worker never meets settings it cannot render.
    scene.frame(&opts.render_options())?;
    Ok(app.references.request(key, scene, opts))
}

async fn reference(
    State(app): State<Arc<AppState>>,
    q: Result<Query<HashMap<String, String>>, QueryRejection>,
) -> ApiResult<Json<serde_json::Value>> {
    let req = RenderRequest::parse(&query(q)?, &app.limits)?;
    let app2 = app.clone();
    let status = tokio::task::spawn_blocking(move || {
        let (scene, size) = app2.scenes.resolve(&req.choice, &req.camera, req.size)?;
        let status = request_reference(&app2, &req, &scene, size)?;
        Ok::<_, ApiError>(serde_json::json!({
            "reference": status.json(),
            "spp": req.reference_spp,
            "pixel_filter": req.reference_pixel_filter.to_string(),
            "size": [size.0, size.1],
        }))
    })
    .await
    .map_err(|_| ApiError::new(StatusCode::INTERNAL_SERVER_ERROR, "reference task failed"))??;
    Ok(Json(status))
}

async fn metrics_of(
    State(app): State<Arc<AppState>>,
    q: Result<Query<HashMap<String, String>>, QueryRejection>,
) -> ApiResult<Json<serde_json::Value>> {
    let req = as_color(&RenderRequest::parse(&query(q)?, &app.limits)?);
    let r = req.clone();
    let value = gated(&app, &req, move |app| {
        let (scene, size) = app.scenes.resolve(&r.choice, &r.camera, r.size)?;
        let reference = ready_reference(app, &r, &scene, size)?;
        let (image, ms) = render_view(app, &r, &scene, size, View::Color)?;
        let covered = reference.fully_covered();
        let cs = scene.color_space();
        let (errors, _) =
            metrics::compare_images(&reference.to_rgba8(cs), &image.to_rgba8(cs), &covered)?;
        Ok(serde_json::json!({
            "filter": r.filter.to_string(),
            "size": [size.0, size.1],
            "errors": errors,
            "texels_per_pixel": image.mean_texels(Some(&covered)),
            "texels_per_pixel_all": image.mean_texels(None),
            "render_ms": ms,
            "reference": {
                "samples_per_pixel": r.reference_spp,
                "pixel_filter": r.reference_pixel_filter.to_string(),
                "seed": r.sampling.seed,
            },
        }))
    })
    .await?;
    Ok(Json(value))
}

async fn camera_path(
    State(app): State<Arc<AppState>>,
    q: Result<Query<HashMap<String, String>>, QueryRejection>,
) -> ApiResult<Json<serde_json::Value>> {
    let mut q = query(q)?;
    let path: CameraPath = q
        .remove("path")
        .unwrap_or_else(|| "orbit".into())
        .parse()
        .map_err(|e: texfilter::Error| ApiError::bad_request(format!("path: {e}")))?;
    let frames: u32 = match q.remove("frames") {
        Some(f) => f
            .parse()
            .map_err(|_| ApiError::bad_request(format!("frames: '{f}' is not a number")))?,
        None => 16,
    };
    if !(2..=240).contains(&frames) {
        return Err(ApiError::bad_request(format!(
            "frames: {frames} out of range (2 to 240)"
        )));
    }
    let req = RenderRequest::parse(&q, &app.limits)?;
    let (scene, _) = app.scenes.resolve(&req.choice, &req.camera, req.size)?;
    let camera = scene.camera().ok_or_else(|| {
        ApiError::bad_request(format!("scene '{}' has no camera to move", scene.name))
    })?;
    let cameras: Vec<_> = path
        .cameras(camera, frames)
        .iter()
        .map(|c| serde_json::json!({"eye": c.eye.to_array(), "target": c.target.to_array(), "fov": c.fov_y_degrees}))
        .collect();
    Ok(Json(
        serde_json::json!({ "path": path.to_string(), "cameras": cameras }),
    ))
}
