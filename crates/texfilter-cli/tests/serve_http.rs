//! `texfilter serve` over HTTP: the binary is started on a free loopback port and every
//! endpoint is exercised with a plain HTTP/1.1 client. Renders are checked pixel for
//! pixel against `texfilter render` run with the same settings, metrics against
//! `texfilter compare`, errors for their status and JSON body.
//!
//! Why this file is long: one file per server keeps one HTTP client; it is the client
//! (about 150 lines) and a test per endpoint group.

/// The fuzz targets' fixtures (a quad as glTF with its buffer and image), included as the
/// core's corpus replay includes them; only some are used here.
#[path = "../../../fuzz/entry.rs"]
#[allow(dead_code)]
mod entry;

use std::io::{BufRead, BufReader, Read, Write};
use std::net::TcpStream;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

/// A running server, killed when dropped.
struct Server {
    child: Child,
    addr: String,
    stderr: PathBuf,
}

impl Server {
    fn start(args: &[&str]) -> Server {
        let stderr = temp_dir("serve-stderr").join(format!("stderr-{}.txt", rand_tag()));
        let mut child = Command::new(env!("CARGO_BIN_EXE_texfilter"))
            .args(["serve", "--port", "0"])
            .args(args)
            .stdout(Stdio::piped())
            .stderr(std::fs::File::create(&stderr).unwrap())
            .spawn()
            .expect("start texfilter serve");
        let mut line = String::new();
        BufReader::new(child.stdout.take().unwrap())
            .read_line(&mut line)
            .unwrap();
        let url = line
            .split_whitespace()
            .find(|w| w.starts_with("http://"))
            .unwrap_or_else(|| panic!("no URL in {line:?}"));
        let addr = url
            .trim_start_matches("http://")
            .trim_end_matches('/')
            .to_string();
        Server {
            child,
            addr,
            stderr,
        }
    }

    fn get(&self, path: &str) -> Response {
        self.request("GET", path, &[], &[])
    }

    fn request(&self, method: &str, path: &str, headers: &[(&str, &str)], body: &[u8]) -> Response {
        let mut s = TcpStream::connect(&self.addr).unwrap();
        s.set_read_timeout(Some(Duration::from_secs(120))).unwrap();
        let mut head = format!(
            "{method} {path} HTTP/1.1\r\nHost: {}\r\nConnection: close\r\nContent-Length: {}\r\n",
            self.addr,
            body.len()
        );
        for (k, v) in headers {
            head.push_str(&format!("{k}: {v}\r\n"));
        }
        head.push_str("\r\n");
        s.write_all(head.as_bytes()).unwrap();
        // The server may answer (413) before reading all of a large body.
        let _ = s.write_all(body);
        let mut raw = Vec::new();
        let _ = s.read_to_end(&mut raw);
        Response::parse(&raw)
    }

    /// Uploads `files` as multipart/form-data.
    fn upload(&self, files: &[(&str, &[u8])]) -> Response {
        let boundary = "----texfilter-test-boundary";
        let mut body = Vec::new();
        for (name, bytes) in files {
            body.extend_from_slice(
                format!(
                    "--{boundary}\r\nContent-Disposition: form-data; name=\"file\"; \
                     filename=\"{name}\"\r\nContent-Type: application/octet-stream\r\n\r\n"
                )
                .as_bytes(),
            );
            body.extend_from_slice(bytes);
            body.extend_from_slice(b"\r\n");
        }
        body.extend_from_slice(format!("--{boundary}--\r\n").as_bytes());
        let ct = format!("multipart/form-data; boundary={boundary}");
        self.request("POST", "/api/upload", &[("Content-Type", &ct)], &body)
    }

    fn stderr(&self) -> String {
        std::fs::read_to_string(&self.stderr).unwrap_or_default()
    }
}

impl Drop for Server {
    fn drop(&mut self) {
        let _ = self.child.kill();
        let _ = self.child.wait();
    }
}

struct Response {
    status: u16,
    headers: Vec<(String, String)>,
    body: Vec<u8>,
}

impl Response {
    fn parse(raw: &[u8]) -> Response {
        let split = raw
            .windows(4)
            .position(|w| w == b"\r\n\r\n")
            .unwrap_or_else(|| panic!("no HTTP head in {:?}", String::from_utf8_lossy(raw)));
        let head = String::from_utf8_lossy(&raw[..split]).to_string();
        let mut lines = head.lines();
        let status = lines.next().unwrap().split_whitespace().nth(1).unwrap();
        let headers = lines
            .filter_map(|l| l.split_once(':'))
            .map(|(k, v)| (k.trim().to_ascii_lowercase(), v.trim().to_string()))
            .collect();
        Response {
            status: status.parse().unwrap(),
            headers,
            body: raw[split + 4..].to_vec(),
        }
    }

    fn header(&self, name: &str) -> Option<&str> {
        self.headers
            .iter()
            .find(|(k, _)| k == name)
            .map(|(_, v)| v.as_str())
    }

    fn json(&self) -> serde_json::Value {
        assert_eq!(
            self.header("content-type"),
            Some("application/json"),
            "status {}: {}",
            self.status,
            String::from_utf8_lossy(&self.body)
        );
        serde_json::from_slice(&self.body).unwrap()
    }

    fn png(&self) -> image::RgbaImage {
        assert_eq!(self.status, 200, "{}", String::from_utf8_lossy(&self.body));
        assert_eq!(self.header("content-type"), Some("image/png"));
        image::load_from_memory(&self.body).unwrap().to_rgba8()
    }
}

fn rand_tag() -> String {
    use std::sync::atomic::{AtomicU32, Ordering};
    static N: AtomicU32 = AtomicU32::new(0);
    format!(
        "{}-{}",
        std::process::id(),
        N.fetch_add(1, Ordering::SeqCst)
    )
}

fn temp_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!("texfilter-serve-{}-{test}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenes")
}

/// `texfilter render ARGS -o OUT`, decoded.
fn cli_render(args: &[String], out: &Path) -> image::RgbaImage {
    let o = Command::new(env!("CARGO_BIN_EXE_texfilter"))
        .arg("render")
        .args(args)
        .arg("-o")
        .arg(out)
        .output()
        .unwrap();
    assert!(
        o.status.success(),
        "render {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    image::open(out).unwrap().to_rgba8()
}

/// CLI flags and the same settings as a query: `--lod-bias v` is `lod_bias=v`.
fn flags_and_query(settings: &[(&str, &str)]) -> (Vec<String>, String) {
    let mut flags = Vec::new();
    let mut query = Vec::new();
    for (k, v) in settings {
        flags.push(format!("--{}", k.replace('_', "-")));
        flags.push(v.to_string());
        query.push(format!("{k}={}", v.replace(',', "%2C")));
    }
    (flags, query.join("&"))
}

#[test]
fn renders_are_bit_identical_to_the_cli() {
    let server = Server::start(&[]);
    let dir = temp_dir("identical");
    let cases: Vec<Vec<(&str, &str)>> = vec![
        vec![("filter", "trilinear"), ("size", "64x48")],
        vec![
            ("filter", "nearest"),
            ("size", "40x40"),
            ("view", "mip-level"),
        ],
        vec![("filter", "aniso8"), ("size", "48x48"), ("view", "cost")],
        vec![("filter", "ewa"), ("size", "48x32"), ("lod_bias", "-1.5")],
        vec![
            ("filter", "feline4"),
            ("size", "32x32"),
            ("view", "mip-level-continuous"),
            ("derivatives", "analytic"),
            ("lod_formula", "max-abs"),
        ],
        vec![
            ("filter", "ewa-pbrt"),
            ("size", "32x32"),
            ("color", "linear"),
            ("spp", "4"),
            ("pixel_filter", "tent"),
            ("seed", "7"),
        ],
        vec![
            ("scene", "tunnel"),
            ("filter", "bilinear-mip-nearest"),
            ("size", "40x30"),
            ("mip_filter_kernel", "lanczos3"),
        ],
        vec![
            ("scene", "rotated-plane"),
            ("filter", "aniso16"),
            ("size", "36x36"),
            ("eye", "0.5,2,1"),
            ("target", "0,0,-6"),
            ("fov", "45"),
        ],
        vec![
            ("scene", "homework"),
            ("filter", "trilinear"),
            ("size", "64x48"),
        ],
        // The lecture's last two figures: everything at one level, D from the min.
        vec![("mip_level", "2"), ("size", "48x40")],
        vec![
            ("mip_level", "1.5"),
            ("size", "48x40"),
            ("view", "mip-level-continuous"),
        ],
        vec![("lod_formula", "min"), ("size", "64x64")],
        vec![("lod_formula", "mean"), ("size", "64x64")],
    ];
    for (i, case) in cases.iter().enumerate() {
        let (flags, query) = flags_and_query(case);
        let expected = cli_render(&flags, &dir.join(format!("{i}.png")));
        let got = server.get(&format!("/api/render?{query}")).png();
        assert_eq!(got.dimensions(), expected.dimensions(), "{case:?}");
        assert!(
            got == expected,
            "{case:?}: the server's image differs from the CLI's"
        );
    }
    // The cost view's legend names the top of its scale: one texel a pixel for nearest,
    // two bilinear lookups of four for trilinear.
    for (filter, top) in [("nearest", 1), ("trilinear", 8)] {
        let r = server.get(&format!("/api/render?size=32x32&view=cost&filter={filter}"));
        assert_eq!(r.status, 200);
        let legend = r.header("x-legend").unwrap();
        assert_eq!(legend, format!("texels per pixel 0 to {top}"), "{filter}");
    }
    assert!(server
        .get("/api/render?size=32x32")
        .header("x-legend")
        .is_none());
    // The settings matter (the comparison above could not pass on constant images).
    let a = server.get("/api/render?size=48x48&filter=nearest").png();
    let b = server.get("/api/render?size=48x48&filter=ewa").png();
    assert!(a != b);
}

/// A `w` x `h` RGB gradient as PNG bytes.
fn gradient_png(w: u32, h: u32) -> Vec<u8> {
    let img = image::RgbaImage::from_fn(w, h, |x, y| {
        image::Rgba([
            (x * 255 / w.max(1)) as u8,
            (y * 255 / h.max(1)) as u8,
            90,
            255,
        ])
    });
    let mut bytes = Vec::new();
    img.write_to(
        &mut std::io::Cursor::new(&mut bytes),
        image::ImageFormat::Png,
    )
    .unwrap();
    bytes
}

#[test]
fn uploads_render_like_the_cli_and_never_read_server_paths() {
    let server = Server::start(&[]);
    let dir = temp_dir("uploads");
    // A texture: the server's render equals `render --texture`.
    let png = gradient_png(64, 32);
    std::fs::write(dir.join("grad.png"), &png).unwrap();
    let r = server.upload(&[("grad.png", &png)]);
    assert_eq!(r.status, 200);
    let t = r.json();
    assert_eq!(t["kind"], "texture");
    assert_eq!(t["size"], serde_json::json!([64, 32]));
    let id = t["id"].as_str().unwrap();
    let got = server
        .get(&format!("/api/render?size=40x40&filter=ewa&texture={id}"))
        .png();
    let tex = dir.join("grad.png").display().to_string();
    let expected = cli_render(
        &["--size", "40x40", "--filter", "ewa", "--texture", &tex].map(String::from),
        &dir.join("t.png"),
    );
    assert!(got == expected, "uploaded texture renders differently");

    // An OBJ with its MTL and texture.
    let files: Vec<(String, Vec<u8>)> = ["quad.obj", "quad.mtl", "tiles.png"]
        .iter()
        .map(|n| (n.to_string(), std::fs::read(examples().join(n)).unwrap()))
        .collect();
    let refs: Vec<(&str, &[u8])> = files.iter().map(|(n, b)| (n.as_str(), &b[..])).collect();
    let r = server.upload(&refs);
    assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
    let scene = r.json()["scene"].clone();
    assert_eq!(scene["triangles"], 2);
    let id = scene["id"].as_str().unwrap();
    let got = server
        .get(&format!(
            "/api/render?size=48x48&filter=trilinear&scene={id}"
        ))
        .png();
    let obj = examples().join("quad.obj").display().to_string();
    let expected = cli_render(
        &["--size", "48x48", "--filter", "trilinear", "--scene", &obj].map(String::from),
        &dir.join("o.png"),
    );
    assert!(got == expected, "uploaded OBJ renders differently");

    // An OBJ whose material points at a server path finds nothing: it gets the checker
    // (the loader's rule for a mesh without a readable texture is an error naming it).
    let obj =
        b"mtllib /etc/evil.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n";
    let r = server.upload(&[("x.obj", obj)]);
    let body = String::from_utf8_lossy(&r.body).to_string();
    assert!(!body.contains("root:"), "{body}");
    // A scene name that is a path is not opened either.
    let r = server.get("/api/render?scene=%2Fetc%2Fpasswd");
    assert_eq!(r.status, 400);
    assert!(r.json()["error"]
        .as_str()
        .unwrap()
        .contains("unknown scene"));
    let r = server.get("/api/render?scene=..%2F..%2Fexamples%2Fscenes%2Fquad.obj");
    assert_eq!(r.status, 400);
    // A mip level the CLI refuses is a 400 naming the parameter.
    for k in ["-1", "nan", "x"] {
        let r = server.get(&format!("/api/render?mip_level={k}"));
        assert_eq!(r.status, 400, "{k}");
        let e = r.json()["error"].as_str().unwrap().to_string();
        assert!(e.contains("mip_level"), "{e}");
    }
}

#[test]
fn upload_caps_are_enforced_with_clear_errors() {
    let server = Server::start(&[
        "--max-upload-mb",
        "1",
        "--max-upload-texture-size",
        "64",
        "--max-upload-triangles",
        "1",
    ]);
    // Bytes.
    let big = vec![7u8; 1536 * 1024];
    let r = server.upload(&[("big.png", &big)]);
    assert_eq!(r.status, 413);
    assert!(r.json()["error"].as_str().unwrap().contains("1 MiB"));
    // Texture side.
    let r = server.upload(&[("wide.png", &gradient_png(128, 8))]);
    assert_eq!(r.status, 400);
    let e = r.json()["error"].as_str().unwrap().to_string();
    assert!(e.contains("wide.png") && e.contains("64"), "{e}");
    // Triangles.
    let files: Vec<(String, Vec<u8>)> = ["quad.obj", "quad.mtl", "tiles.png"]
        .iter()
        .map(|n| (n.to_string(), std::fs::read(examples().join(n)).unwrap()))
        .collect();
    let refs: Vec<(&str, &[u8])> = files.iter().map(|(n, b)| (n.as_str(), &b[..])).collect();
    let r = server.upload(&refs);
    assert_eq!(r.status, 400);
    let e = r.json()["error"].as_str().unwrap().to_string();
    assert!(e.contains("2 triangles") && e.contains("limit of 1"), "{e}");
    // Corrupt files name themselves.
    let r = server.upload(&[("broken.png", b"not a png at all")]);
    assert_eq!(r.status, 400);
    assert!(r.json()["error"].as_str().unwrap().contains("broken.png"));
    // Nothing usable, nothing at all, not multipart.
    let r = server.upload(&[("notes.txt", b"hello")]);
    assert_eq!(r.status, 400);
    assert!(r.json()["error"].as_str().unwrap().contains("no mesh"));
    assert_eq!(server.upload(&[]).status, 400);
    let r = server.request(
        "POST",
        "/api/upload",
        &[("Content-Type", "text/plain")],
        b"x",
    );
    assert_eq!(r.status, 400);
    assert!(r.json()["error"]
        .as_str()
        .unwrap()
        .contains("malformed upload"));
}

#[test]
fn malformed_requests_get_4xx_json() {
    let server = Server::start(&[]);
    for (path, status, needle) in [
        ("/api/render?filter=bicubic", 400, "filter"),
        ("/api/render?view=sepia", 400, "view"),
        ("/api/render?size=9999x9999", 400, "size"),
        ("/api/render?size=0x10", 400, "size"),
        ("/api/render?eye=1%2C2", 400, "eye"),
        (
            "/api/render?eye=0%2C0.5%2C-10&target=0%2C0.5%2C-10",
            400,
            "target",
        ),
        ("/api/render?fov=200", 400, "field of view"),
        ("/api/render?spp=100000", 400, "spp"),
        ("/api/render?lod_bias=inf", 400, "lod-bias"),
        ("/api/render?seed=-1", 400, "seed"),
        ("/api/render?texture=texture-99", 400, "texture"),
        ("/api/render?frobnicate=1", 400, "unknown parameter"),
        ("/api/render?scene=homework&eye=1%2C1%2C1", 400, "no camera"),
        ("/api/metrics?ref_spp=0", 400, "ref_spp"),
        ("/api/camera-path?path=spiral", 400, "path"),
        ("/api/camera-path?scene=homework", 400, "no camera"),
        ("/api/camera-path?frames=1", 400, "frames"),
        ("/api/nothing", 404, "no such endpoint"),
    ] {
        let r = server.get(path);
        assert_eq!(
            r.status,
            status,
            "{path}: {}",
            String::from_utf8_lossy(&r.body)
        );
        let e = r.json()["error"].as_str().unwrap().to_string();
        assert!(e.contains(needle), "{path}: {e}");
    }
    let r = server.request("GET", "/api/render?filter=%zz", &[], &[]);
    assert_eq!(r.status, 400);
    assert!(r.json()["error"].is_string());
    let r = server.request("DELETE", "/api/render", &[], &[]);
    assert_eq!(r.status, 405);
    assert!(r.json()["error"].is_string());
    // Still serving after all that.
    assert_eq!(server.get("/api/render?size=16x16").status, 200);
}

#[test]
fn page_is_served_from_the_binary_without_network_references() {
    let server = Server::start(&[]);
    for (path, ty) in [
        ("/", "text/html"),
        ("/app.js", "text/javascript"),
        ("/style.css", "text/css"),
    ] {
        let r = server.get(path);
        assert_eq!(r.status, 200);
        assert!(r.header("content-type").unwrap().starts_with(ty));
        let text = String::from_utf8(r.body).unwrap();
        assert!(
            !text.contains("http://") && !text.contains("https://"),
            "{path} names a URL"
        );
    }
    let page = String::from_utf8(server.get("/").body).unwrap();
    assert!(page.contains("texfilter explorer") && page.contains("/app.js"));
    let info = server.get("/api/info").json();
    let filters: Vec<&str> = info["filters"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    for f in [
        "nearest",
        "trilinear",
        "aniso16",
        "ewa",
        "ewa-pbrt",
        "feline16",
    ] {
        assert!(filters.contains(&f), "{f}");
    }
    let grazing = &info["scenes"][0];
    assert_eq!(grazing["id"], "grazing-plane");
    assert_eq!(grazing["camera"]["fov"], 60.0);
}

#[test]
fn reference_metrics_match_compare_and_error_views_wait_for_it() {
    let server = Server::start(&[]);
    let q = "size=32x32&ref_spp=16&filter=aniso4";
    // Before the reference: the error views answer 409 with its progress.
    let r = server.get(&format!("/api/render?{q}&view=flip"));
    assert_eq!(r.status, 409);
    let state = r.json()["reference"]["state"].as_str().unwrap().to_string();
    assert!(["queued", "running"].contains(&state.as_str()));
    let start = Instant::now();
    loop {
        let r = server.get(&format!("/api/reference?{q}")).json();
        if r["reference"]["state"] == "ready" {
            break;
        }
        let p = r["reference"]["progress"].as_f64().unwrap();
        assert!((0.0..=1.0).contains(&p));
        assert!(
            start.elapsed() < Duration::from_secs(120),
            "reference never finished"
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let m = server.get(&format!("/api/metrics?{q}")).json();
    // `texfilter compare` measures the same filter against the same reference.
    let out = temp_dir("compare").join("report");
    let o = Command::new(env!("CARGO_BIN_EXE_texfilter"))
        .args([
            "compare",
            "--size",
            "32x32",
            "--spp",
            "16",
            "--filters",
            "aniso4",
        ])
        .args(["--lod-bias-curve", "none", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let c: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("metrics.json")).unwrap()).unwrap();
    let f = &c["filters"][0];
    assert_eq!(m["errors"]["psnr_covered"], f["psnr_covered"]);
    assert_eq!(m["errors"]["flip_covered"], f["flip"]);
    assert_eq!(m["errors"]["ssim_covered"], f["ssim"]);
    assert_eq!(m["texels_per_pixel"], f["texels_per_pixel"]);
    // Now the error views render, at the requested size.
    for view in ["flip", "error", "reference"] {
        let img = server.get(&format!("/api/render?{q}&view={view}")).png();
        assert_eq!(img.dimensions(), (32, 32), "{view}");
    }
    let flip = server.get(&format!("/api/render?{q}&view=flip")).png();
    let error = server.get(&format!("/api/render?{q}&view=error")).png();
    assert!(flip != error);
}

#[test]
fn newest_request_of_a_client_wins() {
    let server = Server::start(&[]);
    let ok = server.get("/api/render?size=16x16&client=c1&seq=5");
    assert_eq!(ok.status, 200);
    assert!(ok.header("x-render-ms").is_some());
    assert_eq!(ok.header("x-image-size"), Some("16x16"));
    let stale = server.get("/api/render?size=16x16&client=c1&seq=3");
    assert_eq!(stale.status, 409);
    assert!(stale.json()["error"]
        .as_str()
        .unwrap()
        .contains("superseded"));
    // Another client is not affected.
    assert_eq!(
        server.get("/api/render?size=16x16&client=c2&seq=1").status,
        200
    );
}

#[test]
fn camera_path_starts_at_the_scene_camera() {
    let server = Server::start(&[]);
    let p = server
        .get("/api/camera-path?path=dolly&frames=4&eye=0%2C1%2C0&target=0%2C0.5%2C-10")
        .json();
    let cams = p["cameras"].as_array().unwrap();
    assert_eq!(cams.len(), 4);
    assert_eq!(cams[0]["eye"], serde_json::json!([0.0, 1.0, 0.0]));
    assert_ne!(cams[3]["eye"], cams[0]["eye"]);
}

#[test]
fn loopback_by_default_warning_otherwise_and_clean_ctrl_c() {
    let server = Server::start(&[]);
    assert!(server.addr.starts_with("127.0.0.1:"), "{}", server.addr);
    assert!(!server.stderr().contains("warning"));
    let open = Server::start(&["--host", "0.0.0.0"]);
    std::thread::sleep(Duration::from_millis(200));
    assert!(open.stderr().contains("warning"), "{}", open.stderr());
    drop(open);
    // SIGINT stops it with success.
    let mut server = server;
    let pid = server.child.id().to_string();
    assert!(Command::new("kill")
        .args(["-INT", &pid])
        .status()
        .unwrap()
        .success());
    let start = Instant::now();
    let status = loop {
        if let Some(s) = server.child.try_wait().unwrap() {
            break s;
        }
        assert!(
            start.elapsed() < Duration::from_secs(10),
            "did not stop on Ctrl-C"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    assert!(status.success(), "{status:?}");
    assert!(server.stderr().contains("stopping"));
}

#[test]
fn a_client_that_never_finishes_its_headers_is_disconnected() {
    let server = Server::start(&[]);
    let mut s = TcpStream::connect(&server.addr).unwrap();
    s.write_all(b"GET / HTTP/1.1\r\nHost: x\r\n").unwrap();
    s.set_read_timeout(Some(Duration::from_secs(60))).unwrap();
    let mut buf = [0u8; 64];
    // The server closes the connection (a read of 0 bytes, or a reset) instead of waiting.
    match s.read(&mut buf) {
        Ok(0) => {}
        Ok(n) => panic!("answered {:?}", String::from_utf8_lossy(&buf[..n])),
        Err(e) => assert_eq!(e.kind(), std::io::ErrorKind::ConnectionReset, "{e}"),
    }
    // And it still serves others.
    assert_eq!(server.get("/api/info").status, 200);
}

#[test]
fn a_port_in_use_or_bad_flags_exit_with_code_2() {
    let server = Server::start(&[]);
    let port = server.addr.rsplit(':').next().unwrap().to_string();
    for args in [
        vec!["serve", "--port", port.as_str()],
        vec!["serve", "--port", "0", "--max-renders", "0"],
    ] {
        let o = Command::new(env!("CARGO_BIN_EXE_texfilter"))
            .args(&args)
            .output()
            .unwrap();
        assert_eq!(o.status.code(), Some(2), "{args:?}");
        let e = String::from_utf8_lossy(&o.stderr);
        assert!(
            e.contains("cannot listen") || e.contains("--max-renders"),
            "{e}"
        );
    }
}

#[test]
fn uploaded_gltf_with_its_buffer_and_image_renders_like_the_cli() {
    let server = Server::start(&[]);
    let dir = temp_dir("gltf");
    let buffer = entry::quad_buffer();
    let files: [(&str, &[u8]); 3] = [
        ("q.gltf", entry::QUAD_GLTF.as_bytes()),
        ("b.bin", &buffer),
        ("t.png", &entry::TINY_PNG),
    ];
    for (name, bytes) in files {
        std::fs::write(dir.join(name), bytes).unwrap();
    }
    let r = server.upload(&files);
    assert_eq!(r.status, 200, "{}", String::from_utf8_lossy(&r.body));
    let scene = r.json()["scene"].clone();
    assert_eq!(scene["triangles"], 2);
    let id = scene["id"].as_str().unwrap();
    let got = server
        .get(&format!("/api/render?size=40x40&filter=aniso4&scene={id}"))
        .png();
    let gltf = dir.join("q.gltf").display().to_string();
    let expected = cli_render(
        &["--size", "40x40", "--filter", "aniso4", "--scene", &gltf].map(String::from),
        &dir.join("g.png"),
    );
    assert!(got == expected, "uploaded glTF renders differently");
    // Without its buffer the upload is refused, naming what is missing.
    let r = server.upload(&files[..1]);
    assert_eq!(r.status, 400);
    assert!(r.json()["error"].as_str().unwrap().contains("q.gltf"));
}
