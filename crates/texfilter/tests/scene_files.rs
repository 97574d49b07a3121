//! Scenes from files: OBJ (+MTL), glTF (.gltf + .bin, .glb) and TOML scene files.
//!
//! Why this file is long (~700 lines): the three formats share the fixtures (the 2x2
//! four-colour texture, the quad built directly with `Mesh`, the picture comparison);
//! the bounds on hostile input are tested apart, in `input_bounds.rs`.
//!
//! Every file here is written by the test itself. The mesh tests draw a textured quad
//! from a file and the same quad built directly with `Mesh`, and compare the pictures;
//! the texture is a 2x2 image of four colours so that a flipped or mirrored mapping
//! cannot pass.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use glam::{Vec3, Vec4};
use serde_json::json;
use texfilter::color::ColorSpace;
use texfilter::framebuffer::RenderedImage;
use texfilter::mesh::Mesh;
use texfilter::sampler::{AddressMode, Filter, FilterMode, MipmapFilter};
use texfilter::scene::{self, Camera, Projection, RenderOptions, Scene};
use texfilter::texture::Texture;

const RED: [u8; 4] = [255, 0, 0, 255];
const GREEN: [u8; 4] = [0, 255, 0, 255];
const BLUE: [u8; 4] = [0, 0, 255, 255];
const WHITE: [u8; 4] = [255, 255, 255, 255];
/// The sky that docs/design.md gives the built-in scenes and docs/scene-files.md mesh files.
const SKY: [u8; 4] = [64, 128, 192, 255];
const SIZE: u32 = 64;

/// A fresh empty folder for one test.
fn temp_dir(test: &str) -> PathBuf {
    let dir = std::env::temp_dir().join(format!(
        "texfilter-scene-files-{}-{test}",
        std::process::id()
    ));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    dir
}

/// The 2x2 texture: image row 0 (top) red, green; row 1 blue, white.
fn four_colours() -> image::RgbaImage {
    image::RgbaImage::from_fn(2, 2, |x, y| {
        image::Rgba([[RED, GREEN], [BLUE, WHITE]][y as usize][x as usize])
    })
}

fn png_bytes(img: &image::RgbaImage) -> Vec<u8> {
    let mut out = std::io::Cursor::new(Vec::new());
    img.write_to(&mut out, image::ImageFormat::Png).unwrap();
    out.into_inner()
}

/// Looks at the quad [-1,1]^2 (z = 0) from (0,0,2) with a 90 degree field of view: at
/// z = 0 the view spans [-2,2], so the quad covers pixels 16..48 of a 64x64 image.
fn front_camera() -> Camera {
    Camera {
        eye: Vec3::new(0.0, 0.0, 2.0),
        target: Vec3::ZERO,
        up: Vec3::Y,
        fov_y_degrees: 90.0,
        near: 0.1,
        far: 10.0,
    }
}

/// The quad built directly, uv in glTF convention: image top-left at the quad's
/// top-left corner (-1, 1).
fn reference_scene(address_modes: (AddressMode, AddressMode)) -> Scene {
    let mut mesh = Mesh::new();
    let positions = [
        [-1.0, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
    ];
    let uvs = [[0.0, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
    mesh.set_attribute(0, 3, positions.iter().flatten().copied().collect())
        .unwrap();
    mesh.set_attribute(1, 2, uvs.iter().flatten().copied().collect())
        .unwrap();
    mesh.set_indices(vec![[0, 1, 2], [0, 2, 3]]);
    Scene {
        name: "reference".into(),
        mesh: Arc::new(mesh),
        projection: Projection::Camera(front_camera()),
        clear_color: SKY,
        texture: Arc::new(Texture::from_rgba8(&four_colours(), ColorSpace::Linear).unwrap()),
        address_modes,
        default_size: (SIZE, SIZE),
    }
}

fn render(scene: &Scene, filter: Filter) -> RenderedImage {
    let scene = scene.clone().with_camera(front_camera());
    scene
        .render(&RenderOptions::new(SIZE, SIZE, filter.sampler()))
        .unwrap()
}

/// Largest per-channel difference between two renders.
fn max_difference(a: &RenderedImage, b: &RenderedImage) -> f32 {
    assert_eq!((a.width, a.height), (b.width, b.height));
    a.pixels
        .iter()
        .zip(&b.pixels)
        .map(|(p, q)| (*p - *q).abs().max_element())
        .fold(0.0, f32::max)
}

fn pixel(img: &RenderedImage, x: u32, y: u32) -> Vec4 {
    img.pixels[(y * img.width + x) as usize]
}

fn linear(c: [u8; 4]) -> Vec4 {
    Vec4::from_array(c.map(|v| v as f32 / 255.0))
}

/// Renders `scene` and the direct quad with trilinear and nearest filtering: the pictures
/// must agree (to float rounding of a different vertex order), and with nearest filtering
/// each quarter of the quad shows its texel (quarter centres at pixels 24 and 40).
fn assert_renders_like_reference(scene: &Scene, address_modes: (AddressMode, AddressMode)) {
    let reference = reference_scene(address_modes);
    for filter in [Filter::Trilinear, Filter::Nearest, Filter::Ewa(16)] {
        let diff = max_difference(&render(scene, filter), &render(&reference, filter));
        assert!(diff <= 1e-5, "{filter}: renders differ by {diff}");
    }
    let img = render(scene, Filter::Nearest);
    for (x, y, colour) in [
        (24, 24, RED),
        (40, 24, GREEN),
        (24, 40, BLUE),
        (40, 40, WHITE),
        (4, 4, SKY),
    ] {
        assert_eq!(pixel(&img, x, y), linear(colour), "pixel ({x}, {y})");
    }
}

// ---------------------------------------------------------------- OBJ

/// A quad in OBJ convention (vt (0,0) is the image's bottom-left), one 4-sided face, its
/// MTL in a subfolder and the texture in a folder below that (map_Kd is relative to the
/// MTL).
fn write_obj_quad(dir: &Path) -> PathBuf {
    std::fs::create_dir_all(dir.join("materials/tex")).unwrap();
    four_colours()
        .save(dir.join("materials/tex/four.png"))
        .unwrap();
    std::fs::write(
        dir.join("materials/quad.mtl"),
        "newmtl four\nKd 1 1 1\nmap_Kd tex/four.png\n",
    )
    .unwrap();
    let obj = dir.join("quad.obj");
    std::fs::write(
        &obj,
        "mtllib materials/quad.mtl\n\
         v -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n\
         vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\n\
         usemtl four\nf 1/1 2/2 3/3 4/4\n",
    )
    .unwrap();
    obj
}

#[test]
fn obj_quad_renders_like_the_same_quad_built_directly() {
    let dir = temp_dir("obj-quad");
    let scene = scene::open(write_obj_quad(&dir).to_str().unwrap(), ColorSpace::Linear).unwrap();
    assert_eq!(scene.name, "quad");
    assert_eq!(
        scene.address_modes,
        (AddressMode::Repeat, AddressMode::Repeat)
    );
    assert_eq!((scene.texture.width(), scene.texture.height()), (2, 2));
    assert_eq!(scene.clear_color, SKY);
    assert_renders_like_reference(&scene, (AddressMode::Repeat, AddressMode::Repeat));
}

#[test]
fn obj_v_flip_puts_the_top_left_texel_at_the_top_left() {
    let dir = temp_dir("obj-flip");
    let scene = scene::load_obj(&write_obj_quad(&dir), ColorSpace::Linear).unwrap();
    // Vertex (-1, 1) has vt (0, 1): the top of the image in OBJ's convention, so v = 0 in
    // ours; the mesh keeps that vertex's uv as (0, 0).
    let mesh = &scene.mesh;
    let (pos, uv) = (mesh.attribute(0).unwrap(), mesh.attribute(1).unwrap());
    let top_left = (0..pos.len())
        .find(|&i| pos.get(i).truncate() == Vec3::new(-1.0, 1.0, 0.0))
        .unwrap();
    assert_eq!(uv.get(top_left).truncate().truncate(), glam::Vec2::ZERO);
    let img = render(&scene, Filter::Nearest);
    assert_eq!(pixel(&img, 17, 17), linear(RED)); // just inside the quad's top-left corner
    assert_eq!(pixel(&img, 46, 46), linear(WHITE));
}

#[test]
fn mesh_files_get_a_camera_that_frames_them() {
    let dir = temp_dir("framing");
    let scene = scene::load_obj(&write_obj_quad(&dir), ColorSpace::Linear).unwrap();
    let cam = scene.camera().unwrap();
    assert_eq!(cam.target, Vec3::ZERO, "looks at the centre of the bounds");
    assert!(
        cam.eye.z > 0.0 && cam.eye.y > 0.0,
        "from +z, above: {}",
        cam.eye
    );
    assert_eq!(cam.fov_y_degrees, 60.0);
    cam.validate().unwrap();
    let dir_view = (cam.target - cam.eye).normalize();
    for corner in [[-1.0, -1.0], [1.0, -1.0], [1.0, 1.0], [-1.0, 1.0]] {
        let p = Vec3::new(corner[0], corner[1], 0.0);
        let to = p - cam.eye;
        let angle = to.normalize().dot(dir_view).acos().to_degrees();
        assert!(angle < 30.0, "corner {p} is {angle} degrees off axis");
        let depth = to.dot(dir_view);
        assert!(
            cam.near < depth && depth < cam.far,
            "corner {p} at depth {depth}"
        );
    }
    // The whole quad is in the picture: no pixel of its border rows is clipped away.
    let img = scene
        .render(&RenderOptions::new(SIZE, SIZE, Filter::Nearest.sampler()))
        .unwrap();
    let edge_sky = (0..SIZE)
        .flat_map(|i| [(i, 0), (i, SIZE - 1), (0, i), (SIZE - 1, i)])
        .all(|(x, y)| pixel(&img, x, y) == linear(SKY));
    assert!(edge_sky, "the image border shows sky all round");
}

#[test]
fn obj_without_map_kd_gets_the_checker() {
    let dir = temp_dir("obj-plain");
    let obj = dir.join("plain.obj");
    std::fs::write(
        &obj,
        "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n",
    )
    .unwrap();
    let scene = scene::load_obj(&obj, ColorSpace::Srgb).unwrap();
    assert_eq!((scene.texture.width(), scene.texture.height()), (512, 512));
    assert_eq!(scene.texture.level(0).texel(0, 0), Vec4::ONE);
    assert_eq!(
        scene.texture.level(0).texel(8, 0),
        Vec4::new(0.0, 0.0, 0.0, 1.0)
    );
}

/// The error of opening `path`, which must name `names`.
fn open_error(path: &Path) -> String {
    match scene::open(path.to_str().unwrap(), ColorSpace::Srgb) {
        Ok(_) => panic!("{} opened but should not", path.display()),
        Err(e) => e.to_string(),
    }
}

fn assert_error(path: &Path, names: &Path, mentions: &str) {
    let message = open_error(path);
    assert!(
        message.contains(&names.display().to_string()),
        "'{message}' does not name {}",
        names.display()
    );
    assert!(
        message.contains(mentions),
        "'{message}' does not say '{mentions}'"
    );
    assert!(!message.contains('\n'), "one line: '{message}'");
}

#[test]
fn bad_obj_files_are_errors_naming_the_file() {
    let dir = temp_dir("obj-bad");
    let missing = dir.join("missing.obj");
    assert_error(&missing, &missing, "cannot open");

    let malformed = dir.join("malformed.obj");
    std::fs::write(&malformed, "v 1 2 x\nf 1 2 3\n").unwrap();
    assert_error(&malformed, &malformed, "not a valid OBJ");

    let no_uv = dir.join("no_uv.obj");
    std::fs::write(&no_uv, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    assert_error(&no_uv, &no_uv, "no texture coordinates");

    let no_faces = dir.join("no_faces.obj");
    std::fs::write(&no_faces, "v 0 0 0\nv 1 0 0\nvt 0 0\n").unwrap();
    assert_error(&no_faces, &no_faces, "no triangles");

    let quad = write_obj_quad(&dir);
    std::fs::remove_file(dir.join("materials/tex/four.png")).unwrap();
    assert_error(&quad, &dir.join("materials/tex/four.png"), "texture");

    std::fs::write(dir.join("materials/tex/four.png"), "not a png").unwrap();
    assert_error(
        &quad,
        &dir.join("materials/tex/four.png"),
        "not a readable image",
    );

    std::fs::remove_file(dir.join("materials/quad.mtl")).unwrap();
    assert_error(&quad, &dir.join("materials/quad.mtl"), "material library");
}

// ---------------------------------------------------------------- glTF

/// The quad's geometry as the glTF binary buffer: 4 positions (vec3 f32) in
/// [-0.5, 0.5]^2 at z = -0.5 (the nodes move them onto the reference quad), 4 uvs (vec2
/// f32), 6 u16 indices (+4 bytes padding). Offsets 0, 48, 80; 96 bytes.
fn quad_buffer() -> Vec<u8> {
    let positions = [
        [-0.5f32, -0.5, -0.5],
        [0.5, -0.5, -0.5],
        [0.5, 0.5, -0.5],
        [-0.5, 0.5, -0.5],
    ];
    let uvs = [[0.0f32, 1.0], [1.0, 1.0], [1.0, 0.0], [0.0, 0.0]];
    let mut bytes: Vec<u8> = positions
        .iter()
        .flatten()
        .flat_map(|v| v.to_le_bytes())
        .collect();
    bytes.extend(uvs.iter().flatten().flat_map(|v| v.to_le_bytes()));
    bytes.extend([0u16, 1, 2, 0, 2, 3].iter().flat_map(|v| v.to_le_bytes()));
    bytes.extend([0; 4]);
    assert_eq!(bytes.len(), 96);
    bytes
}

/// The glTF document of the quad. `image` is the images[0] entry; `buffer` the buffers[0]
/// entry; `extra_views` appended buffer views (for an image in the GLB). A parent node
/// translates by z = +0.5, its child scales x and y by 2: the world positions are the
/// reference quad's. The sampler: nearest magnification, NEAREST_MIPMAP_LINEAR
/// minification, wrapS clamp-to-edge, wrapT mirrored repeat.
fn quad_document(
    buffer: serde_json::Value,
    image: serde_json::Value,
    extra_views: &[serde_json::Value],
) -> serde_json::Value {
    let mut views = vec![
        json!({"buffer": 0, "byteOffset": 0, "byteLength": 48}),
        json!({"buffer": 0, "byteOffset": 48, "byteLength": 32}),
        json!({"buffer": 0, "byteOffset": 80, "byteLength": 12}),
    ];
    views.extend_from_slice(extra_views);
    json!({
        "asset": {"version": "2.0"},
        "scene": 0,
        "scenes": [{"nodes": [0]}],
        "nodes": [
            {"translation": [0.0, 0.0, 0.5], "children": [1]},
            {"scale": [2.0, 2.0, 1.0], "mesh": 0}
        ],
        "meshes": [{"primitives": [{
            "attributes": {"POSITION": 0, "TEXCOORD_0": 1},
            "indices": 2,
            "material": 0
        }]}],
        "materials": [{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}],
        "textures": [{"source": 0, "sampler": 0}],
        "samplers": [{"magFilter": 9728, "minFilter": 9986, "wrapS": 33071, "wrapT": 33648}],
        "images": [image],
        "buffers": [buffer],
        "bufferViews": views,
        "accessors": [
            {"bufferView": 0, "componentType": 5126, "count": 4, "type": "VEC3",
             "min": [-0.5, -0.5, -0.5], "max": [0.5, 0.5, -0.5]},
            {"bufferView": 1, "componentType": 5126, "count": 4, "type": "VEC2"},
            {"bufferView": 2, "componentType": 5123, "count": 6, "type": "SCALAR"}
        ]
    })
}

/// quad.gltf + quad.bin + four.png.
fn write_gltf_quad(dir: &Path) -> PathBuf {
    std::fs::write(dir.join("quad.bin"), quad_buffer()).unwrap();
    four_colours().save(dir.join("four.png")).unwrap();
    let doc = quad_document(
        json!({"uri": "quad.bin", "byteLength": 96}),
        json!({"uri": "four.png"}),
        &[],
    );
    let path = dir.join("quad.gltf");
    std::fs::write(&path, serde_json::to_string_pretty(&doc).unwrap()).unwrap();
    path
}

/// quad.glb: the document, the buffer and the PNG (in buffer view 3) in one file.
fn write_glb_quad(dir: &Path) -> PathBuf {
    let mut bin = quad_buffer();
    let png = png_bytes(&four_colours());
    bin.extend(&png);
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let doc = quad_document(
        json!({"byteLength": bin.len()}),
        json!({"bufferView": 3, "mimeType": "image/png"}),
        &[json!({"buffer": 0, "byteOffset": 96, "byteLength": png.len()})],
    );
    let mut json_chunk = serde_json::to_vec(&doc).unwrap();
    while json_chunk.len() % 4 != 0 {
        json_chunk.push(b' ');
    }
    let total = 12 + 8 + json_chunk.len() + 8 + bin.len();
    let mut glb = Vec::new();
    glb.extend(b"glTF");
    glb.extend(2u32.to_le_bytes());
    glb.extend((total as u32).to_le_bytes());
    glb.extend((json_chunk.len() as u32).to_le_bytes());
    glb.extend(b"JSON");
    glb.extend(json_chunk);
    glb.extend((bin.len() as u32).to_le_bytes());
    glb.extend(b"BIN\0");
    glb.extend(bin);
    let path = dir.join("quad.glb");
    std::fs::write(&path, glb).unwrap();
    path
}

const GLTF_WRAP: (AddressMode, AddressMode) = (AddressMode::ClampToEdge, AddressMode::MirrorRepeat);

#[test]
fn gltf_quad_renders_like_the_same_quad_built_directly() {
    let dir = temp_dir("gltf-quad");
    let path = write_gltf_quad(&dir);
    let loaded = scene::load_gltf(&path, ColorSpace::Linear).unwrap();
    assert_eq!(loaded.scene.address_modes, GLTF_WRAP);
    let s = loaded.sampler;
    assert_eq!((s.address_mode_u, s.address_mode_v), GLTF_WRAP);
    assert_eq!(s.mag_filter, FilterMode::Nearest);
    assert_eq!(
        (s.min_filter, s.mipmap_filter),
        (FilterMode::Nearest, MipmapFilter::Linear)
    );
    assert_renders_like_reference(&loaded.scene, GLTF_WRAP);
    let via_open = scene::open(path.to_str().unwrap(), ColorSpace::Linear).unwrap();
    assert_eq!(via_open.address_modes, GLTF_WRAP);
}

#[test]
fn glb_quad_renders_like_the_same_quad_built_directly() {
    let dir = temp_dir("glb-quad");
    let scene = scene::open(write_glb_quad(&dir).to_str().unwrap(), ColorSpace::Linear).unwrap();
    assert_eq!(scene.name, "quad");
    assert_eq!(scene.address_modes, GLTF_WRAP);
    assert_renders_like_reference(&scene, GLTF_WRAP);
}

#[test]
fn bad_gltf_files_are_errors_naming_the_file() {
    let dir = temp_dir("gltf-bad");
    let missing = dir.join("missing.gltf");
    assert_error(&missing, &missing, "cannot open");

    let malformed = dir.join("malformed.gltf");
    std::fs::write(&malformed, "{ \"asset\": ").unwrap();
    assert_error(&malformed, &malformed, "not a valid glTF");

    let garbage = dir.join("garbage.glb");
    std::fs::write(&garbage, b"glTF\x02\0\0\0junk").unwrap();
    assert_error(&garbage, &garbage, "not a valid glTF");

    let quad = write_gltf_quad(&dir);
    std::fs::remove_file(dir.join("four.png")).unwrap();
    assert_error(&quad, &dir.join("four.png"), "cannot open texture");
    std::fs::remove_file(dir.join("quad.bin")).unwrap();
    assert_error(&quad, &dir.join("quad.bin"), "cannot read buffer 0");

    write_gltf_quad(&dir);
    let mut doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&quad).unwrap()).unwrap();
    doc["materials"] = json!([{"pbrMetallicRoughness": {"baseColorFactor": [1, 0, 0, 1]}}]);
    let untextured = dir.join("untextured.gltf");
    std::fs::write(&untextured, doc.to_string()).unwrap();
    assert_error(
        &untextured,
        &untextured,
        "no material has a base colour texture",
    );

    let attributes = &mut doc["meshes"][0]["primitives"][0]["attributes"];
    attributes.as_object_mut().unwrap().remove("TEXCOORD_0");
    doc["materials"] = json!([{"pbrMetallicRoughness": {"baseColorTexture": {"index": 0}}}]);
    let no_uv = dir.join("no_uv.gltf");
    std::fs::write(&no_uv, doc.to_string()).unwrap();
    assert_error(&no_uv, &no_uv, "no texture coordinates (TEXCOORD_0)");

    doc["accessors"][0]["type"] = json!("VEC2");
    let vec2 = dir.join("vec2_positions.gltf");
    std::fs::write(&vec2, doc.to_string()).unwrap();
    assert_error(
        &vec2,
        &vec2,
        "POSITION accessor 0: Vec2 of F32, expected Vec3",
    );
    doc["accessors"][0]["type"] = json!("VEC3");
    doc["accessors"][2]["count"] = json!(0);
    let empty = dir.join("empty_indices.gltf");
    std::fs::write(&empty, doc.to_string()).unwrap();
    assert_error(&empty, &empty, "indices accessor 2: no elements");
    doc["accessors"][2]["count"] = json!(6);
    doc["bufferViews"][0]["byteStride"] = json!(4);
    let stride = dir.join("short_stride.gltf");
    std::fs::write(&stride, doc.to_string()).unwrap();
    assert_error(
        &stride,
        &stride,
        "POSITION accessor 0: byte stride 4 smaller than its 12-byte elements",
    );
}

// ---------------------------------------------------------------- TOML

/// Writes `name` in `dir` with `text`.
fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn scene_file_sets_every_field() {
    let dir = temp_dir("toml-full");
    write_obj_quad(&dir.join("meshes"));
    let path = write(
        &dir,
        "full.toml",
        r#"
name = "my quad"
mesh = "meshes/quad.obj"
color_space = "linear"
size = [96, 48]
clear_color = [10, 20, 30]

[texture.checker]
size = 16
square = 4
colors = [[255, 0, 0], [0, 0, 255, 128]]

[camera]
eye = [0, 0, 5]
target = [0, 0, 0]
up = [0, 1, 0]
fov = 45
near = 0.5
far = 50

[sampler]
address_mode_u = "clamp-to-edge"
address_mode_v = "mirror-repeat"
"#,
    );
    let scene = scene::open(path.to_str().unwrap(), ColorSpace::Srgb).unwrap();
    assert_eq!(scene.name, "my quad");
    assert_eq!(scene.default_size, (96, 48));
    assert_eq!(scene.clear_color, [10, 20, 30, 255]);
    assert_eq!(scene.color_space(), ColorSpace::Linear);
    assert_eq!((scene.texture.width(), scene.texture.height()), (16, 16));
    let level = scene.texture.level(0);
    assert_eq!(level.texel(0, 0), Vec4::new(1.0, 0.0, 0.0, 1.0));
    assert_eq!(level.texel(4, 0), Vec4::new(0.0, 0.0, 1.0, 128.0 / 255.0));
    assert_eq!(
        scene.camera().unwrap(),
        Camera {
            eye: Vec3::new(0.0, 0.0, 5.0),
            target: Vec3::ZERO,
            up: Vec3::Y,
            fov_y_degrees: 45.0,
            near: 0.5,
            far: 50.0
        }
    );
    assert_eq!(
        scene.address_modes,
        (AddressMode::ClampToEdge, AddressMode::MirrorRepeat)
    );
    assert_eq!(scene.mesh.indices().len(), 2);
}

#[test]
fn scene_file_over_a_builtin_keeps_what_it_does_not_set() {
    let dir = temp_dir("toml-builtin");
    four_colours().save(dir.join("four.png")).unwrap();
    let path = write(
        &dir,
        "tunnel.toml",
        "mesh = \"tunnel\"\ntexture = \"four.png\"\n[camera]\nfov = 75\n[sampler]\naddress_mode = \"clamp-to-border\"\n",
    );
    let scene = scene::open(path.to_str().unwrap(), ColorSpace::Srgb).unwrap();
    let builtin = scene::builtin("tunnel", ColorSpace::Srgb).unwrap();
    assert_eq!(scene.name, "tunnel");
    assert_eq!(scene.mesh.indices(), builtin.mesh.indices());
    let cam = scene.camera().unwrap();
    assert_eq!(cam.fov_y_degrees, 75.0);
    assert_eq!(cam.eye, builtin.camera().unwrap().eye);
    assert_eq!((scene.texture.width(), scene.texture.height()), (2, 2));
    assert_eq!(
        scene.address_modes,
        (AddressMode::ClampToBorder, AddressMode::ClampToBorder)
    );
    assert_eq!(scene.default_size, builtin.default_size);
    assert_eq!(scene.clear_color, builtin.clear_color);
}

#[test]
fn scene_file_texture_rescues_a_gltf_without_one() {
    let dir = temp_dir("toml-rescue");
    let quad = write_gltf_quad(&dir);
    let mut doc: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(&quad).unwrap()).unwrap();
    doc["materials"] = json!([{}]);
    write(&dir, "untextured.gltf", &doc.to_string());
    let path = write(
        &dir,
        "s.toml",
        "mesh = \"untextured.gltf\"\ntexture = \"checker\"\n",
    );
    let scene = scene::open(path.to_str().unwrap(), ColorSpace::Srgb).unwrap();
    assert_eq!(scene.texture.width(), 512);
}

#[test]
fn the_shipped_example_scene_loads_and_renders() {
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/scenes/quad.toml");
    let scene = scene::open(path.to_str().unwrap(), ColorSpace::Srgb).unwrap();
    let (w, h) = scene.default_size;
    let img = scene
        .render(&RenderOptions::new(
            w / 4,
            h / 4,
            Filter::Trilinear.sampler(),
        ))
        .unwrap();
    let covered = img.fully_covered().iter().filter(|&&c| c).count();
    assert!(
        covered > img.pixels.len() / 4,
        "the floor fills the view: {covered} pixels"
    );
}

#[test]
fn bad_scene_files_are_errors_naming_the_file_and_field() {
    let dir = temp_dir("toml-bad");
    write_obj_quad(&dir);
    let missing = dir.join("missing.toml");
    assert_error(&missing, &missing, "cannot read scene file");

    let cases = [
        ("syntax.toml", "mesh = \"quad.obj\nsize = [1, 2]\n", "line 1"),
        ("array.toml", "mesh = [\n", "line 2: invalid array; expected `]`"),
        ("unknown.toml", "mesh = \"quad.obj\"\ncolour = [1, 2, 3]\n", "unknown field `colour`"),
        ("unknown_cam.toml", "mesh = \"quad.obj\"\n[camera]\nposition = [1, 2, 3]\n", "unknown field `position`"),
        ("no_mesh.toml", "size = [8, 8]\n", "missing field `mesh`"),
        ("bad_scene.toml", "mesh = \"no-such-scene\"\n", "mesh 'no-such-scene'"),
        ("recursive.toml", "mesh = \"other.toml\"\n", "neither a built-in scene"),
        ("eye.toml", "mesh = \"quad.obj\"\n[camera]\neye = [1, 2, 3]\ntarget = [1, 2, 3]\n", "[camera]: camera eye"),
        ("zero.toml", "mesh = \"quad.obj\"\nsize = [0, 64]\n", "size: framebuffer size 0x64"),
        ("huge.toml", "mesh = \"quad.obj\"\nsize = [64, 100000]\n", "out of range"),
        ("negative.toml", "mesh = \"quad.obj\"\nsize = [-1, 64]\n", "line 2"),
        ("clear.toml", "mesh = \"quad.obj\"\nclear_color = [1, 2]\n", "clear_color: a colour has 3 or 4"),
        ("clip.toml", "mesh = \"homework\"\n[camera]\nfov = 30\n", "[camera]: mesh 'homework' is drawn in clip coordinates"),
        ("checker.toml", "mesh = \"quad.obj\"\ntexture = { checker = { sise = 4 } }\n", "texture: unknown field `sise`"),
        ("texnum.toml", "mesh = \"quad.obj\"\ntexture = 5\n", "texture: expected \"checker\", an image path or { checker = { size, square, colors } }, got integer"),
        ("square.toml", "mesh = \"quad.obj\"\ntexture = { checker = { square = 0 } }\n", "at least 1"),
        ("space.toml", "mesh = \"quad.obj\"\ncolor_space = \"cmyk\"\n", "unknown variant `cmyk`"),
        ("wrap.toml", "mesh = \"quad.obj\"\n[sampler]\naddress_mode_u = \"wrap\"\n", "unknown variant `wrap`"),
        ("lodbias.toml", "mesh = \"quad.obj\"\n[sampler]\nlod_bias = 1.0\n", "unknown field `lod_bias`"),
    ];
    for (name, text, mentions) in cases {
        let path = write(&dir, name, text);
        assert_error(&path, &path, mentions);
    }
    let no_texture = write(
        &dir,
        "notex.toml",
        "mesh = \"quad.obj\"\ntexture = \"gone.png\"\n",
    );
    assert_error(&no_texture, &dir.join("gone.png"), "cannot open texture");
    let no_mesh_file = write(&dir, "nomesh.toml", "mesh = \"gone.obj\"\n");
    assert_error(&no_mesh_file, &dir.join("gone.obj"), "cannot open OBJ");
}

#[test]
fn unknown_scene_names_are_errors() {
    let message = scene::open("no-such-scene", ColorSpace::Srgb)
        .err()
        .unwrap()
        .to_string();
    assert!(
        message.contains("unknown scene 'no-such-scene'"),
        "{message}"
    );
}
