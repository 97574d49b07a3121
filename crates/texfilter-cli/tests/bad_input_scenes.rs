//! Bad scene input through the command line: every case exits with code 2, prints one
//! line that names the offending file (or value), and writes no output file.

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// A fresh empty folder for one test.
fn temp_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "texfilter-cli-scenes-{}-{test}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

fn examples() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenes")
}

/// `texfilter render --size 32x32 ARGS -o OUT` (small, so the good cases are quick).
fn render(args: &[&str], out: &Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_texfilter"))
        .arg("render")
        .args(["--size", "32x32"])
        .args(args)
        .arg("-o")
        .arg(out)
        .output()
        .unwrap()
}

/// Runs `render` with `args`; asserts exit code 2, a one-line message naming `names`,
/// and no output file.
fn assert_rejected(dir: &Path, args: &[&str], names: &str) {
    let out = dir.join("out.png");
    let result = render(args, &out);
    let stderr = String::from_utf8_lossy(&result.stderr);
    assert_eq!(result.status.code(), Some(2), "{args:?}: {stderr}");
    assert!(
        stderr.contains(names),
        "{args:?}: '{stderr}' does not name {names}"
    );
    assert_eq!(
        stderr.trim_end().lines().count(),
        1,
        "{args:?}: one line: '{stderr}'"
    );
    assert!(!out.exists(), "{args:?} wrote {}", out.display());
    let leftovers: Vec<_> = std::fs::read_dir(dir)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with("out"))
        .collect();
    assert!(leftovers.is_empty(), "{args:?} left {leftovers:?}");
}

fn write(dir: &Path, name: &str, text: &str) -> String {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path.to_str().unwrap().to_string()
}

/// A textured OBJ triangle with its MTL and texture (copied from the shipped example).
fn write_obj(dir: &Path) -> String {
    std::fs::copy(examples().join("tiles.png"), dir.join("tiles.png")).unwrap();
    write(dir, "tri.mtl", "newmtl t\nmap_Kd tiles.png\n");
    write(
        dir,
        "tri.obj",
        "mtllib tri.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl t\nf 1/1 2/2 3/3\n",
    )
}

#[test]
fn the_shipped_example_renders() {
    let dir = temp_dir("example");
    let out = dir.join("floor.png");
    let toml = examples().join("quad.toml");
    let result = render(&["--scene", toml.to_str().unwrap()], &out);
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    let png = std::fs::read(&out).unwrap();
    assert_eq!(&png[1..4], b"PNG");
    // IHDR width and height: --size wins over the file's 320x240.
    assert_eq!(&png[16..24], &[0, 0, 0, 32, 0, 0, 0, 32]);
    let obj = write_obj(&dir);
    let result = render(&["--scene", &obj], &dir.join("tri.png"));
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
}

#[test]
fn bad_obj_input_exits_2() {
    let dir = temp_dir("obj");
    let missing = dir.join("missing.obj");
    assert_rejected(&dir, &["--scene", missing.to_str().unwrap()], "missing.obj");
    let malformed = write(&dir, "malformed.obj", "v 1 2 x\n");
    assert_rejected(
        &dir,
        &["--scene", &malformed],
        "malformed.obj: not a valid OBJ",
    );
    let no_uv = write(&dir, "no_uv.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n");
    assert_rejected(&dir, &["--scene", &no_uv], "no_uv.obj: object");
    let obj = write_obj(&dir);
    std::fs::write(dir.join("tiles.png"), "not an image").unwrap();
    assert_rejected(&dir, &["--scene", &obj], "tiles.png: not a readable image");
    std::fs::remove_file(dir.join("tiles.png")).unwrap();
    assert_rejected(&dir, &["--scene", &obj], "tiles.png: cannot open texture");
    let bad_texture = write(&dir, "bad.png", "not an image");
    assert_rejected(
        &dir,
        &["--scene", "grazing-plane", "--texture", &bad_texture],
        "bad.png: not a readable image",
    );
}

/// A glTF triangle (untextured.gltf + tri.bin) whose material has no base colour texture.
fn untextured_gltf(dir: &Path) -> String {
    // 3 positions (36 bytes) and 3 uvs (24 bytes), little-endian f32.
    let floats = [
        0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 1.0,
    ];
    let bytes: Vec<u8> = floats.iter().flat_map(|f| f.to_le_bytes()).collect();
    std::fs::write(dir.join("tri.bin"), &bytes).unwrap();
    let doc = serde_json::json!({
        "asset": {"version": "2.0"},
        "scenes": [{"nodes": [0]}],
        "nodes": [{"mesh": 0}],
        "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "TEXCOORD_0": 1}, "material": 0}]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorFactor": [1, 0, 0, 1]}}],
        "buffers": [{"uri": "tri.bin", "byteLength": 60}],
        "bufferViews": [
            {"buffer": 0, "byteOffset": 0, "byteLength": 36},
            {"buffer": 0, "byteOffset": 36, "byteLength": 24}
        ],
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3",
             "min": [0, 0, 0], "max": [1, 1, 0]},
            {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC2"}
        ]
    });
    write(dir, "untextured.gltf", &doc.to_string())
}

#[test]
fn bad_gltf_input_exits_2() {
    let dir = temp_dir("gltf");
    let missing = dir.join("missing.glb");
    assert_rejected(&dir, &["--scene", missing.to_str().unwrap()], "missing.glb");
    let malformed = write(&dir, "malformed.gltf", "{\"asset\": [");
    assert_rejected(
        &dir,
        &["--scene", &malformed],
        "malformed.gltf: not a valid glTF",
    );
    let untextured = untextured_gltf(&dir);
    assert_rejected(
        &dir,
        &["--scene", &untextured],
        "untextured.gltf: no material has a base colour texture",
    );
    // --texture does not rescue it (documented); a scene file's texture does.
    let tiles = examples().join("tiles.png");
    assert_rejected(
        &dir,
        &["--scene", &untextured, "--texture", tiles.to_str().unwrap()],
        "untextured.gltf",
    );
    let toml = write(
        &dir,
        "rescue.toml",
        "mesh = \"untextured.gltf\"\ntexture = \"checker\"\n",
    );
    let result = render(&["--scene", &toml], &dir.join("rescued.png"));
    assert!(
        result.status.success(),
        "{}",
        String::from_utf8_lossy(&result.stderr)
    );
    std::fs::remove_file(dir.join("tri.bin")).unwrap();
    assert_rejected(
        &dir,
        &["--scene", &untextured],
        "tri.bin: cannot read buffer 0",
    );
}

#[test]
fn bad_scene_files_exit_2() {
    let dir = temp_dir("toml");
    write_obj(&dir);
    let missing = dir.join("missing.toml");
    assert_rejected(
        &dir,
        &["--scene", missing.to_str().unwrap()],
        "missing.toml: cannot read",
    );
    let cases = [
        ("syntax.toml", "mesh = [\n", "syntax.toml: line"),
        (
            "field.toml",
            "mesh = \"tri.obj\"\nfov = 30\n",
            "field.toml: line 2: unknown field `fov`",
        ),
        ("scene.toml", "mesh = \"moon\"\n", "scene.toml: mesh 'moon'"),
        (
            "eye.toml",
            "mesh = \"tri.obj\"\n[camera]\neye = [0, 0, 1]\ntarget = [0, 0, 1]\n",
            "eye.toml: [camera]: camera eye",
        ),
        (
            "zero.toml",
            "mesh = \"tri.obj\"\nsize = [0, 32]\n",
            "zero.toml: size: framebuffer size 0x32",
        ),
        (
            "huge.toml",
            "mesh = \"tri.obj\"\nsize = [32, 16385]\n",
            "huge.toml: size: framebuffer size 32x16385",
        ),
        (
            "texture.toml",
            "mesh = \"tri.obj\"\ntexture = \"nope.png\"\n",
            "nope.png: cannot open texture",
        ),
        (
            "mesh.toml",
            "mesh = \"nope.obj\"\n",
            "nope.obj: cannot open OBJ",
        ),
    ];
    for (name, text, names) in cases {
        let path = write(&dir, name, text);
        assert_rejected(&dir, &["--scene", &path], names);
    }
}

#[test]
fn bad_scene_names_cameras_and_sizes_on_the_command_line_exit_2() {
    let dir = temp_dir("flags");
    assert_rejected(&dir, &["--scene", "moon"], "unknown scene 'moon'");
    assert_rejected(
        &dir,
        &[
            "--scene",
            "grazing-plane",
            "--eye",
            "0,1,0",
            "--target",
            "0,1,0",
        ],
        "camera eye [0, 1, 0] equals target",
    );
    // These replace the framing camera of a mesh file too.
    let obj = write_obj(&dir);
    assert_rejected(
        &dir,
        &["--scene", &obj, "--eye", "0,0,0", "--target", "0,0,0"],
        "equals target",
    );
    for size in ["0x32", "32x0", "16385x32"] {
        let out = dir.join("out.png");
        let result = Command::new(env!("CARGO_BIN_EXE_texfilter"))
            .args(["render", "--scene", &obj, "--size", size, "-o"])
            .arg(&out)
            .output()
            .unwrap();
        let stderr = String::from_utf8_lossy(&result.stderr);
        assert_eq!(result.status.code(), Some(2), "--size {size}: {stderr}");
        assert!(stderr.contains("size"), "--size {size}: {stderr}");
        assert!(!out.exists());
    }
}
