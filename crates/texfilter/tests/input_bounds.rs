//! Every loader's work is bounded by its input: small files that ask for gigabytes (a PNG
//! header claiming 16384x16384, a scene's huge checker, a glTF accessor or buffer larger
//! than its bytes, shared nodes nested deep, an OBJ index past anything) are errors that
//! say why, and the test measures what they allocated (peak and in all) with a counting
//! allocator. The rules are stated in `fuzz/README.md` and at `Texture::decode`,
//! `scene::geometry_limit` and the loaders.

/// The fuzz targets' shared fixtures (the quad's glTF buffer), included as the corpus
/// replay includes them; only some are used here.
#[path = "../../../fuzz/entry.rs"]
#[allow(dead_code)]
mod entry;

use std::alloc::{GlobalAlloc, Layout, System};
use std::path::Path;
use std::sync::atomic::{AtomicUsize, Ordering::Relaxed};
use std::sync::Mutex;

use texfilter::color::ColorSpace;
use texfilter::scene::{self, MemoryFiles};
use texfilter::texture::{texel_limit, DownsampleFilter, Texture, TextureLimits, TEXEL_FLOOR};

/// The system allocator, counting the bytes live now, their peak and all bytes ever
/// allocated.
struct Counting;

static LIVE: AtomicUsize = AtomicUsize::new(0);
static PEAK: AtomicUsize = AtomicUsize::new(0);
static TOTAL: AtomicUsize = AtomicUsize::new(0);

unsafe impl GlobalAlloc for Counting {
    unsafe fn alloc(&self, layout: Layout) -> *mut u8 {
        let p = unsafe { System.alloc(layout) };
        if !p.is_null() {
            let live = LIVE.fetch_add(layout.size(), Relaxed) + layout.size();
            PEAK.fetch_max(live, Relaxed);
            TOTAL.fetch_add(layout.size(), Relaxed);
        }
        p
    }

    unsafe fn dealloc(&self, p: *mut u8, layout: Layout) {
        unsafe { System.dealloc(p, layout) };
        LIVE.fetch_sub(layout.size(), Relaxed);
    }
}

#[global_allocator]
static ALLOCATOR: Counting = Counting;

/// One test at a time: the counters are global, so a test allocating on another thread
/// (building its fixture, or a big image it loads on purpose) would count towards the peak
/// being measured. Every test holds this for its whole body.
static ONE_AT_A_TIME: Mutex<()> = Mutex::new(());

fn one_at_a_time() -> std::sync::MutexGuard<'static, ()> {
    ONE_AT_A_TIME.lock().unwrap_or_else(|e| e.into_inner())
}

/// What `f` allocated: (peak above the bytes live before, bytes allocated in all). The
/// caller holds `one_at_a_time()`.
fn allocations<T>(f: impl FnOnce() -> T) -> (T, usize, usize) {
    let before = LIVE.load(Relaxed);
    PEAK.store(before, Relaxed);
    let total = TOTAL.load(Relaxed);
    let out = f();
    let peak = PEAK.load(Relaxed) - before;
    (out, peak, TOTAL.load(Relaxed) - total)
}

const MIB: usize = 1 << 20;

/// The error message of `result`, which must be an error.
fn error<T>(result: texfilter::Result<T>) -> String {
    match result {
        Ok(_) => panic!("expected an error"),
        Err(e) => e.to_string(),
    }
}

fn assert_mentions(message: &str, words: &[&str]) {
    for w in words {
        assert!(message.contains(w), "'{message}' should mention '{w}'");
    }
}

// ---------------------------------------------------------------- images

fn crc32(bytes: &[u8]) -> u32 {
    let mut crc = !0u32;
    for &b in bytes {
        crc ^= b as u32;
        for _ in 0..8 {
            crc = if crc & 1 == 1 {
                (crc >> 1) ^ 0xEDB8_8320
            } else {
                crc >> 1
            };
        }
    }
    !crc
}

fn png_chunk(out: &mut Vec<u8>, kind: &[u8; 4], data: &[u8]) {
    out.extend((data.len() as u32).to_be_bytes());
    let mut body = kind.to_vec();
    body.extend(data);
    out.extend(&body);
    out.extend(crc32(&body).to_be_bytes());
}

/// A PNG of about 1 KB whose header says `w` x `h` RGBA8 (its data is a stored deflate
/// block of zeros, far too short).
fn lying_png(w: u32, h: u32) -> Vec<u8> {
    let mut png = b"\x89PNG\r\n\x1a\n".to_vec();
    let mut ihdr = w.to_be_bytes().to_vec();
    ihdr.extend(h.to_be_bytes());
    ihdr.extend([8, 6, 0, 0, 0]);
    png_chunk(&mut png, b"IHDR", &ihdr);
    let mut idat = vec![0x78, 0x01, 0x00, 0x00, 0x04, 0xff, 0xfb];
    idat.extend([0u8; 1024]);
    png_chunk(&mut png, b"IDAT", &idat);
    png_chunk(&mut png, b"IEND", &[]);
    png
}

fn decode(bytes: &[u8]) -> texfilter::Result<Texture> {
    Texture::decode(
        bytes,
        Path::new("claims.png"),
        ColorSpace::Srgb,
        DownsampleFilter::Box,
        TextureLimits::default(),
    )
}

#[test]
fn the_texel_budget_follows_the_file_size() {
    let _serial = one_at_a_time();
    assert_eq!(texel_limit(0), TEXEL_FLOOR);
    assert_eq!(texel_limit(1024), 2048 * 2048);
    // A 16384x16384 texture needs a file of 256 KiB.
    assert_eq!(texel_limit(256 << 10), 16384 * 16384);
    assert!(texel_limit(usize::MAX) >= 16384 * 16384);
}

#[test]
fn a_1_kb_png_claiming_16384_squared_is_refused_before_decoding() {
    let _serial = one_at_a_time();
    for side in [16384, 4096] {
        let png = lying_png(side, side);
        assert!(png.len() < 1200);
        let (result, peak, _) = allocations(|| decode(&png));
        let message = error(result);
        assert_mentions(
            &message,
            &[
                "claims.png",
                &format!("{side}x{side}"),
                "above the limit",
                "texels",
            ],
        );
        assert!(peak < 20 * MIB, "{side}: peak {peak} bytes");
    }
    // Above the side limit it is the side that is refused.
    let message = error(decode(&lying_png(20000, 8)));
    assert_mentions(&message, &["20000x8", "per side"]);
}

#[test]
fn a_short_png_within_the_budget_is_a_decode_error() {
    let _serial = one_at_a_time();
    // 2048x2048 is inside the floor: the decoder starts, allocates the 16 MiB image and
    // finds the data short.
    let png = lying_png(2048, 2048);
    let (result, peak, _) = allocations(|| decode(&png));
    assert_mentions(&error(result), &["not a readable image"]);
    assert!(peak < 40 * MIB, "peak {peak} bytes");
}

#[test]
fn an_image_above_the_floor_loads_when_its_file_is_big_enough() {
    let _serial = one_at_a_time();
    // 2100x2100 texels, more than the 2048x2048 floor, from a PNG of noise (about 4 MB, so
    // far below 1024 texels a byte): real images are admitted.
    let img = image::GrayImage::from_fn(2100, 2100, |x, y| {
        image::Luma([(x.wrapping_mul(2654435761) ^ y.wrapping_mul(40503)).to_le_bytes()[1]])
    });
    let mut png = std::io::Cursor::new(Vec::new());
    img.write_to(&mut png, image::ImageFormat::Png).unwrap();
    let png = png.into_inner();
    assert!((png.len() as u64) * 1024 > 2100 * 2100);
    let tex = decode(&png).unwrap();
    assert_eq!((tex.width(), tex.height()), (2100, 2100));
}

// ---------------------------------------------------------------- scene files

#[test]
fn a_small_scene_file_cannot_ask_for_a_huge_checker() {
    let _serial = one_at_a_time();
    for size in [16384, 4096] {
        let toml = format!("mesh = \"quad\"\ntexture = {{ checker = {{ size = {size} }} }}\n");
        let mut files = MemoryFiles::new();
        files.insert("s.toml", toml.as_str());
        let (result, peak, _) = allocations(|| {
            scene::load_scene_file_in(&files, Path::new("s.toml"), ColorSpace::Srgb)
        });
        let message = error(result);
        assert_mentions(
            &message,
            &["s.toml", "checker size", "above the limit", "texels"],
        );
        assert!(peak < 4 * MIB, "{size}: peak {peak} bytes");
    }
}

// ---------------------------------------------------------------- glTF

/// A minimal glTF quad (as in `fuzz/entry.rs`) with a data URI buffer of the 96 bytes of
/// the quad, edited by `edit`.
fn gltf_with(edit: impl FnOnce(&mut serde_json::Value)) -> MemoryFiles {
    let mut doc: serde_json::Value = serde_json::from_str(QUAD).unwrap();
    doc["buffers"][0]["uri"] = serde_json::json!(format!(
        "data:application/octet-stream;base64,{}",
        base64(&entry::quad_buffer())
    ));
    edit(&mut doc);
    let mut files = MemoryFiles::new();
    files.insert("q.gltf", doc.to_string());
    files.insert("t.png", png_2x2());
    files
}

fn load_gltf(files: &MemoryFiles) -> (texfilter::Result<scene::GltfScene>, usize, usize) {
    allocations(|| scene::load_gltf_in(files, Path::new("q.gltf"), ColorSpace::Srgb))
}

#[test]
fn the_gltf_quad_of_these_tests_loads() {
    let _serial = one_at_a_time();
    let (result, _, _) = load_gltf(&gltf_with(|_| {}));
    assert!(result.is_ok(), "{}", error(result));
}

#[test]
fn a_gltf_accessor_larger_than_its_view_is_refused() {
    let _serial = one_at_a_time();
    let files = gltf_with(|doc| doc["accessors"][0]["count"] = serde_json::json!(1u64 << 31));
    let (result, peak, _) = load_gltf(&files);
    assert_mentions(
        &error(result),
        &["q.gltf", "POSITION accessor 0", "do not fit buffer view 0"],
    );
    assert!(peak < MIB, "peak {peak} bytes");
}

#[test]
fn a_gltf_buffer_shorter_than_its_byte_length_is_refused() {
    let _serial = one_at_a_time();
    let files = gltf_with(|doc| doc["buffers"][0]["byteLength"] = serde_json::json!(1u64 << 40));
    let (result, peak, _) = load_gltf(&files);
    assert_mentions(&error(result), &["buffer 0", "fewer than its byteLength"]);
    assert!(peak < MIB, "peak {peak} bytes");
}

#[test]
fn a_sparse_gltf_accessor_without_view_is_bounded_by_the_geometry_limit() {
    let _serial = one_at_a_time();
    // POSITION: 2^28 zero vertices with one sparse value (from the quad's own views): 3 GiB
    // of positions from 1 KB, were it read.
    let files = gltf_with(|doc| {
        doc["accessors"][0] = serde_json::json!({
            "componentType": 5126, "count": 1u64 << 28, "type": "VEC3",
            "min": [0, 0, 0], "max": [0, 0, 0],
            "sparse": {"count": 1,
                       "indices": {"bufferView": 2, "componentType": 5123},
                       "values": {"bufferView": 0}}
        });
        doc["accessors"][1]["count"] = serde_json::json!(1u64 << 28);
        doc["accessors"][1]
            .as_object_mut()
            .unwrap()
            .remove("bufferView");
        doc["accessors"][1]["sparse"] = doc["accessors"][0]["sparse"].clone();
        doc["accessors"][1]["sparse"]["values"]["bufferView"] = serde_json::json!(1);
    });
    let (result, peak, _) = load_gltf(&files);
    assert_mentions(
        &error(result),
        &["primitive 0", "above the limit", "vertices"],
    );
    assert!(peak < MIB, "peak {peak} bytes");
}

#[test]
fn shared_gltf_nodes_are_refused_instead_of_drawn_per_path() {
    let _serial = one_at_a_time();
    // 24 levels of nodes, each with the next as its child four times: 4^24 paths.
    let files = gltf_with(|doc| {
        let mut nodes: Vec<_> = (0..24)
            .map(|i| serde_json::json!({"children": [i + 1, i + 1, i + 1, i + 1]}))
            .collect();
        nodes.push(serde_json::json!({"mesh": 0}));
        doc["nodes"] = serde_json::json!(nodes);
    });
    let (result, peak, _) = load_gltf(&files);
    assert_mentions(
        &error(result),
        &["is reached twice", "cycle or a shared child"],
    );
    assert!(peak < MIB, "peak {peak} bytes");
}

#[test]
fn a_gltf_data_uri_image_claiming_16384_squared_is_refused() {
    let _serial = one_at_a_time();
    let files = gltf_with(|doc| {
        doc["images"][0]["uri"] = serde_json::json!(format!(
            "data:image/png;base64,{}",
            base64(&lying_png(16384, 16384))
        ));
    });
    let (result, peak, _) = load_gltf(&files);
    assert_mentions(
        &error(result),
        &["image 0", "16384x16384", "above the limit"],
    );
    assert!(peak < 20 * MIB, "peak {peak} bytes");
}

#[test]
fn a_glb_chunk_length_lie_is_refused() {
    let _serial = one_at_a_time();
    let mut glb = b"glTF".to_vec();
    glb.extend(2u32.to_le_bytes());
    glb.extend(1000u32.to_le_bytes());
    glb.extend(u32::MAX.to_le_bytes()); // the JSON chunk claims 4 GiB
    glb.extend(b"JSON{}  ");
    let mut files = MemoryFiles::new();
    files.insert("q.gltf", glb);
    let (result, peak, _) = load_gltf(&files);
    assert_mentions(&error(result), &["not a valid glTF"]);
    assert!(peak < MIB, "peak {peak} bytes");
}

// ---------------------------------------------------------------- OBJ

fn load_obj(obj: &str, mtl: &str) -> (texfilter::Result<scene::Scene>, usize, usize) {
    let mut files = MemoryFiles::new();
    files.insert("o.obj", obj);
    files.insert("o.mtl", mtl);
    files.insert("t.png", png_2x2());
    allocations(|| scene::load_obj_in(&files, Path::new("o.obj"), ColorSpace::Srgb))
}

const TRIANGLE: &str = "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\n";

#[test]
fn obj_indices_past_anything_are_refused() {
    let _serial = one_at_a_time();
    for face in [
        "f 1/99999999999999999 2/2 3/3",
        "f 1/1 2/2 3/-9223372036854775808",
        "f 1/-4 2/2 3/3",
        "f 1//-1 2/2 3/3",
    ] {
        let (result, peak, _) = load_obj(&format!("{TRIANGLE}{face}\n"), "");
        assert_mentions(&error(result), &["o.obj", "line 7", "out of range"]);
        assert!(peak < MIB, "{face}: peak {peak} bytes");
    }
    // Relative indices inside the range are fine.
    let (result, _, _) = load_obj(&format!("{TRIANGLE}f -3/-3 -2/-2 -1/-1\n"), "");
    assert!(result.is_ok(), "{}", error(result));
}

#[test]
fn an_mtl_colour_with_two_numbers_is_an_error() {
    let _serial = one_at_a_time();
    let (result, _, _) = load_obj(
        &format!("mtllib o.mtl\n{TRIANGLE}f 1/1 2/2 3/3\n"),
        "newmtl a\nKd 1 1\n",
    );
    assert_mentions(&error(result), &["o.mtl", "material library"]);
}

#[test]
fn a_material_library_named_many_times_is_parsed_once() {
    let _serial = one_at_a_time();
    // 10 000 `mtllib` lines (130 KB) naming one 130 KB library: parsed per line that
    // would be 1.3 GB of text.
    let mtl: String = (0..6000)
        .map(|i| format!("newmtl m{i}\nKd 1 1 1\n"))
        .collect();
    assert!(mtl.len() > 90_000);
    let obj = format!(
        "{}{TRIANGLE}usemtl m1\nf 1/1 2/2 3/3\n",
        "mtllib o.mtl\n".repeat(10_000)
    );
    let (result, peak, total) = load_obj(&obj, &mtl);
    assert!(result.is_ok(), "{}", error(result));
    assert!(total < 64 * MIB, "allocated {total} bytes in all");
    assert!(peak < 16 * MIB, "peak {peak} bytes");
}

// ---------------------------------------------------------------- shared data

/// A 2x2 PNG.
fn png_2x2() -> Vec<u8> {
    let img = image::RgbaImage::from_pixel(2, 2, image::Rgba([255, 0, 0, 255]));
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

const QUAD: &str = r#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
"nodes":[{"mesh":0}],"meshes":[{"primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1},
"indices":2,"material":0}]}],"materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}],
"textures":[{"source":0}],"images":[{"uri":"t.png"}],"buffers":[{"byteLength":96}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":32},
{"buffer":0,"byteOffset":80,"byteLength":12}],
"accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-1,-1,0],"max":[1,1,0]},
{"bufferView":1,"componentType":5126,"count":4,"type":"VEC2"},
{"bufferView":2,"componentType":5123,"count":6,"type":"SCALAR"}]}"#;

fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for i in 0..4 {
            out.push(if i <= c.len() {
                A[(n >> (18 - 6 * i) & 63) as usize] as char
            } else {
                '='
            });
        }
    }
    out
}
