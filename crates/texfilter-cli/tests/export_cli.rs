//! `texfilter export` through the binary: triangles.bin parsed here and checked against
//! the library's mesh and camera (and against the OBJ text itself), texture.png against
//! the texture's stored texels, draw.json's fields; bad input exits 2 and writes nothing.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

use glam::{Mat4, Vec3};
use texfilter::color::ColorSpace;
use texfilter::scene::{look_at, perspective};

fn temp_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "texfilter-cli-export-{}-{test}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn texfilter(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_texfilter"))
        .args(args)
        .output()
        .expect("the texfilter binary runs")
}

fn export_ok(args: &[&str], out: &Path) {
    let mut all = vec!["export"];
    all.extend_from_slice(args);
    all.extend(["--out", out.to_str().unwrap()]);
    let r = texfilter(&all);
    assert!(
        r.status.success(),
        "{args:?}: {}",
        String::from_utf8_lossy(&r.stderr)
    );
    let mut names: Vec<String> = std::fs::read_dir(out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    names.sort();
    assert_eq!(
        names,
        ["draw.json", "texture.png", "triangles.bin"],
        "no temporary files left"
    );
}

/// triangles.bin, parsed by the documented layout.
struct Triangles {
    matrix: Mat4,
    /// x y z u v per vertex, three vertices per triangle.
    vertices: Vec<[f32; 5]>,
}

fn read_triangles(path: &Path) -> Triangles {
    let b = std::fs::read(path).unwrap();
    let u32_at = |o: usize| u32::from_le_bytes(b[o..o + 4].try_into().unwrap());
    let f32_at = |o: usize| f32::from_le_bytes(b[o..o + 4].try_into().unwrap());
    assert_eq!(&b[..8], b"TEXFTRI\0", "magic");
    assert_eq!(u32_at(8), 1, "version");
    assert_eq!(u32_at(12), 5, "floats per vertex");
    let m: Vec<f32> = (0..16).map(|i| f32_at(16 + 4 * i)).collect();
    let count = u32_at(80) as usize;
    assert_eq!(
        b.len(),
        84 + count * 3 * 5 * 4,
        "file size for {count} triangles"
    );
    let vertices = (0..count * 3)
        .map(|v| std::array::from_fn(|k| f32_at(84 + 20 * v + 4 * k)))
        .collect();
    Triangles {
        matrix: Mat4::from_cols_slice(&m),
        vertices,
    }
}

fn read_json(path: &Path) -> serde_json::Value {
    serde_json::from_slice(&std::fs::read(path).unwrap()).unwrap()
}

/// Every exported vertex, bit for bit, the library's mesh expanded in index order.
fn assert_vertices_are_the_mesh(t: &Triangles, spec: &str, color: ColorSpace) {
    let scene = texfilter::scene::open(spec, color).unwrap();
    let mesh = &scene.mesh;
    assert_eq!(t.vertices.len(), mesh.indices().len() * 3, "{spec}");
    let (pos, uv) = (mesh.attribute(0).unwrap(), mesh.attribute(1).unwrap());
    for (got, &i) in t.vertices.iter().zip(mesh.indices().iter().flatten()) {
        let (p, q) = (pos.get(i as usize), uv.get(i as usize));
        let want = [p.x, p.y, p.z, q.x, q.y];
        assert_eq!(
            got.map(f32::to_bits),
            want.map(f32::to_bits),
            "{spec} vertex {i}"
        );
    }
}

fn assert_matrix_bits(got: Mat4, want: Mat4, what: &str) {
    assert_eq!(
        got.to_cols_array().map(f32::to_bits),
        want.to_cols_array().map(f32::to_bits),
        "{what}: {got} != {want}"
    );
}

#[test]
fn builtin_scene_exports_its_mesh_camera_and_checker() {
    let dir = temp_dir("builtin");
    let out = dir.join("tunnel");
    export_ok(
        &["--scene", "tunnel", "--size", "64x48", "--color", "linear"],
        &out,
    );
    let t = read_triangles(&out.join("triangles.bin"));
    // The tunnel of docs/design.md: 64 facets of two triangles.
    assert_eq!(t.vertices.len(), 64 * 2 * 3);
    assert_vertices_are_the_mesh(&t, "tunnel", ColorSpace::Linear);
    let scene = texfilter::scene::open("tunnel", ColorSpace::Linear).unwrap();
    let camera = scene.camera().unwrap();
    assert_matrix_bits(t.matrix, camera.view_projection(64.0 / 48.0), "tunnel");
    // The aspect is the size's: a square export's matrix differs.
    assert_ne!(t.matrix, camera.view_projection(1.0));

    // The checker of docs/design.md, written as it is stored.
    let tex = image::open(out.join("texture.png")).unwrap().to_rgba8();
    assert_eq!(tex.dimensions(), (512, 512));
    for (x, y, p) in tex.enumerate_pixels() {
        let c = if ((x >> 3) + (y >> 3)) % 2 == 0 {
            255
        } else {
            0
        };
        assert_eq!(p.0, [c, c, c, 255], "texel ({x}, {y})");
    }

    let j = read_json(&out.join("draw.json"));
    assert_eq!(j["format"], "texfilter-draw");
    assert_eq!(j["scene"], "tunnel");
    assert_eq!(
        (j["width"].as_u64(), j["height"].as_u64()),
        (Some(64), Some(48))
    );
    assert_eq!(j["triangles"], 128);
    assert_eq!(j["color_space"], "linear");
    assert_eq!(j["texture_format"], "rgba8-unorm");
    assert_eq!(j["address_mode_u"], "repeat");
    assert_eq!(j["clear_color"], serde_json::json!([64, 128, 192, 255]));
    assert_eq!(j["projection"], "camera");
    assert_eq!(j["camera"]["fov_y_degrees"], 60.0);

    // A clip-space scene: the identity, positions as they are.
    let hw = dir.join("homework");
    export_ok(&["--scene", "homework"], &hw);
    let t = read_triangles(&hw.join("triangles.bin"));
    assert_matrix_bits(t.matrix, Mat4::IDENTITY, "homework");
    assert_vertices_are_the_mesh(&t, "homework", ColorSpace::Srgb);
    assert_eq!(read_json(&hw.join("draw.json"))["projection"], "clip");
}

/// A pentagon (a fan of three triangles) and a triangle, with a 5x3 texture of uneven
/// values, and a scene file over it with its own camera and address modes.
fn write_mesh(dir: &Path) -> (PathBuf, image::RgbaImage) {
    let obj = "mtllib m.mtl\no shape\n\
        v 0 0 0\nv 2 0 0\nv 3 1.5 -1\nv 1 3 -2\nv -1 1.5 0.5\nv 4 4 4\n\
        vt 0 0\nvt 1 0\nvt 1.5 0.5\nvt 0.5 1.25\nvt -0.5 0.5\nvt 0.25 0.75\n\
        usemtl m\nf 1/1 2/2 3/3 4/4 5/5\nf 2/2 6/6 3/3\n";
    std::fs::write(dir.join("shape.obj"), obj).unwrap();
    std::fs::write(dir.join("m.mtl"), "newmtl m\nmap_Kd tex.png\n").unwrap();
    let tex = image::RgbaImage::from_fn(5, 3, |x, y| {
        let (x, y) = (x as u8, y as u8);
        image::Rgba([
            x.wrapping_mul(61).wrapping_add(y * 7),
            200 - x * 13 * y,
            1 + x + y,
            255 - 40 * y,
        ])
    });
    tex.save(dir.join("tex.png")).unwrap();
    (dir.join("shape.obj"), tex)
}

#[test]
fn mesh_file_exports_its_triangles_framing_camera_and_texture() {
    let dir = temp_dir("mesh");
    let (obj, tex) = write_mesh(&dir);
    let spec = obj.to_str().unwrap();
    let out = dir.join("out");
    export_ok(&["--scene", spec, "--size", "40x30"], &out);
    let t = read_triangles(&out.join("triangles.bin"));
    // Four triangles, from the OBJ's own faces.
    assert_eq!(t.vertices.len(), 4 * 3);
    assert_vertices_are_the_mesh(&t, spec, ColorSpace::Srgb);
    // Independently of the loader: every vertex is one of the file's (v, vt) pairs with v
    // flipped (docs/scene-files.md), and the four triangles use each pair.
    let file_vertices = [
        [0.0, 0.0, 0.0, 0.0, 1.0],
        [2.0, 0.0, 0.0, 1.0, 1.0],
        [3.0, 1.5, -1.0, 1.5, 0.5],
        [1.0, 3.0, -2.0, 0.5, -0.25],
        [-1.0, 1.5, 0.5, -0.5, 0.5],
        [4.0, 4.0, 4.0, 0.25, 0.25],
    ];
    for v in &t.vertices {
        assert!(
            file_vertices.contains(v),
            "{v:?} is not a vertex of the file"
        );
    }
    for f in &file_vertices {
        assert!(t.vertices.contains(f), "{f:?} not exported");
    }
    let scene = texfilter::scene::open(spec, ColorSpace::Srgb).unwrap();
    let camera = scene.camera().unwrap();
    assert_matrix_bits(
        t.matrix,
        camera.view_projection(40.0 / 30.0),
        "framing camera",
    );

    // The stored values of the file's texture, though it is sRGB and decoded for filtering.
    let got = image::open(out.join("texture.png")).unwrap().to_rgba8();
    assert!(got == tex, "texture.png differs from tex.png");
    assert_eq!(read_json(&out.join("draw.json"))["color_space"], "srgb");

    // A scene file's camera and address modes; the matrix built here from its numbers.
    let toml = "mesh = \"shape.obj\"\nsize = [30, 20]\nclear_color = [1, 2, 3]\n\
        [camera]\neye = [5, 6, 7]\ntarget = [1, 1, -1]\nup = [0, 1, 0]\nfov = 40\nnear = 0.5\nfar = 50\n\
        [sampler]\naddress_mode_u = \"clamp-to-edge\"\naddress_mode_v = \"mirror-repeat\"\n";
    std::fs::write(dir.join("shape.toml"), toml).unwrap();
    let toml_out = dir.join("toml");
    export_ok(
        &["--scene", dir.join("shape.toml").to_str().unwrap()],
        &toml_out,
    );
    let t = read_triangles(&toml_out.join("triangles.bin"));
    let want = perspective(40.0, 1.5, 0.5, 50.0)
        * look_at(Vec3::new(5.0, 6.0, 7.0), Vec3::new(1.0, 1.0, -1.0), Vec3::Y);
    assert_matrix_bits(t.matrix, want, "scene file camera");
    let j = read_json(&toml_out.join("draw.json"));
    assert_eq!(
        (j["width"].as_u64(), j["height"].as_u64()),
        (Some(30), Some(20))
    );
    assert_eq!(j["address_mode_u"], "clamp-to-edge");
    assert_eq!(j["address_mode_v"], "mirror-repeat");
    assert_eq!(j["clear_color"], serde_json::json!([1, 2, 3, 255]));
    assert_eq!(j["scene"], "shape");
}

/// Runs `export ARGS --out OUT`; expects exit code 2 and one line naming `names`.
fn assert_rejected(args: &[&str], out: &Path, names: &str) {
    let mut all = vec!["export"];
    all.extend_from_slice(args);
    all.extend(["--out", out.to_str().unwrap()]);
    let r = texfilter(&all);
    let stderr = String::from_utf8_lossy(&r.stderr);
    assert_eq!(r.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(
        stderr.contains(names),
        "{args:?}: '{stderr}' does not name {names}"
    );
    assert_eq!(stderr.trim_end().lines().count(), 1, "{args:?}: '{stderr}'");
}

#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let dir = temp_dir("bad");
    // A scene that does not load: no output directory made.
    let out = dir.join("out");
    let missing = dir.join("missing.obj");
    assert_rejected(&["--scene", missing.to_str().unwrap()], &out, "missing.obj");
    assert_rejected(&["--scene", "no-such-scene"], &out, "no-such-scene");
    assert_rejected(&["--size", "0x16"], &out, "0x16");
    assert!(!out.exists(), "a failed export created {}", out.display());

    // --out a file, or below a file: the file stays as it was.
    let file = dir.join("file");
    std::fs::write(&file, "keep").unwrap();
    assert_rejected(&[], &file, "file");
    assert_rejected(&[], &file.join("sub"), "file/sub");
    assert_eq!(std::fs::read(&file).unwrap(), b"keep");

    // One of the three names taken by a directory: none of the files is written, and no
    // temporary file is left.
    let blocked = dir.join("blocked");
    std::fs::create_dir_all(blocked.join("texture.png")).unwrap();
    assert_rejected(&[], &blocked, "texture.png");
    let left: Vec<_> = std::fs::read_dir(&blocked)
        .unwrap()
        .map(|e| e.unwrap().file_name())
        .collect();
    assert_eq!(left, ["texture.png"], "only the blocking directory");

    let names: Vec<_> = std::fs::read_dir(&dir)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .collect();
    assert!(
        names.iter().all(|n| n == "file" || n == "blocked"),
        "{names:?}"
    );
}
