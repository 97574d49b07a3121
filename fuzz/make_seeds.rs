//! Writes the seed corpora: small valid inputs of every target (run from `fuzz/`:
//! `cargo +nightly run --release --bin make_seeds`). The fuzzer grows them from there.

use std::io::Cursor;
use std::path::Path;

use texfilter_fuzz::{quad_buffer, QUAD_GLTF, QUAD_MTL, QUAD_OBJ, SEPARATOR, TINY_PNG};

fn write(target: &str, name: &str, bytes: &[u8]) {
    let dir = Path::new("corpus").join(target);
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(dir.join(name), bytes).unwrap();
}

fn join(parts: &[&[u8]]) -> Vec<u8> {
    parts.join(&SEPARATOR)
}

fn encoded(img: &image::DynamicImage, format: image::ImageFormat) -> Vec<u8> {
    let mut out = Cursor::new(Vec::new());
    img.write_to(&mut out, format).unwrap();
    out.into_inner()
}

fn main() {
    // Images: a 5x3 gradient in every format texfilter decodes.
    let rgba = image::RgbaImage::from_fn(5, 3, |x, y| {
        image::Rgba([x as u8 * 50, y as u8 * 80, 128, 255 - x as u8 * 10])
    });
    let img = image::DynamicImage::ImageRgba8(rgba);
    let rgb = image::DynamicImage::ImageRgb8(img.to_rgb8());
    use image::ImageFormat as F;
    let images = [
        ("png", encoded(&img, F::Png)),
        ("jpg", encoded(&rgb, F::Jpeg)),
        ("bmp", encoded(&img, F::Bmp)),
        ("gif", encoded(&img, F::Gif)),
        ("tga", encoded(&img, F::Tga)),
        ("tif", encoded(&img, F::Tiff)),
        ("webp", encoded(&img, F::WebP)),
        (
            "hdr",
            encoded(&image::DynamicImage::ImageRgb32F(img.to_rgb32f()), F::Hdr),
        ),
        ("qoi", encoded(&img, F::Qoi)),
        (
            "gray.png",
            encoded(&image::DynamicImage::ImageLuma8(img.to_luma8()), F::Png),
        ),
    ];
    for (ext, bytes) in &images {
        write("texture_decode", &format!("seed.{ext}"), bytes);
    }
    write("texture_decode", "tiny.png", &TINY_PNG);

    // OBJ + MTL + texture.
    let obj = QUAD_OBJ.replace("m.mtl", "o.mtl");
    let mtl = QUAD_MTL.replace("t.png", "o.png");
    write(
        "obj_mtl",
        "quad",
        &join(&[obj.as_bytes(), mtl.as_bytes(), &TINY_PNG]),
    );
    write(
        "obj_mtl",
        "quad_fixed_texture",
        &join(&[obj.as_bytes(), QUAD_MTL.as_bytes()]),
    );
    write(
        "obj_mtl",
        "two_objects_relative",
        b"o a\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nvn 0 0 1\nf -3/-3/-1 -2/-2/-1 -1/-1/-1\n\
o b\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\nvt 0 0\nf 4/4 5/4 6/4 7/4\nl 1 2\n",
    );
    write(
        "obj_mtl",
        "no_materials",
        QUAD_OBJ.replace("mtllib m.mtl\n", "").as_bytes(),
    );

    // glTF: external buffer, the fixed buffer, data URIs, GLB.
    let gltf_own = QUAD_GLTF.replace("b.bin", "o.bin");
    write(
        "gltf",
        "quad_bin",
        &join(&[gltf_own.as_bytes(), &quad_buffer()]),
    );
    write("gltf", "quad_fixed", QUAD_GLTF.as_bytes());
    let data_uri = |bytes: &[u8]| format!("data:application/octet-stream;base64,{}", base64(bytes));
    let embedded = QUAD_GLTF
        .replace("b.bin", &data_uri(&quad_buffer()))
        .replace(
            "\"uri\":\"t.png\"",
            &format!("\"uri\":\"{}\"", data_uri(&TINY_PNG)),
        );
    write("gltf", "quad_data_uris", embedded.as_bytes());
    let strip = QUAD_GLTF.replace("\"material\":0}", "\"material\":0,\"mode\":5}");
    write("gltf", "quad_strip", strip.as_bytes());
    write("gltf", "quad.glb", &glb());

    // Scene files.
    let scenes: [(&str, &str); 6] = [
        ("obj", "mesh = \"m.obj\"\n"),
        ("gltf", "mesh = \"q.gltf\"\ntexture = \"t.png\"\ncolor_space = \"linear\"\n"),
        ("builtin", "name = \"b\"\nmesh = \"quad\"\nsize = [32, 16]\nclear_color = [1, 2, 3]\n[sampler]\naddress_mode = \"clamp-to-edge\"\n"),
        ("checker", "mesh = \"m.obj\"\ntexture = { checker = { size = 16, square = 2, colors = [[200, 40, 40], [90, 90, 90, 128]] } }\n"),
        ("camera", "mesh = \"m.obj\"\n[camera]\neye = [0, 0, 3]\ntarget = [0, 0, 0]\nup = [0, 1, 0]\nfov = 60\nnear = 0.1\nfar = 10\n[sampler]\naddress_mode_u = \"mirror-repeat\"\naddress_mode_v = \"clamp-to-border\"\n"),
        ("plain_checker", "mesh = \"q.gltf\"\ntexture = \"checker\"\n"),
    ];
    for (name, text) in scenes {
        write("scene_toml", name, text.as_bytes());
    }

    // Pipeline: a few byte strings (any bytes are an input).
    write("pipeline", "zeros", &[0; 64]);
    write("pipeline", "counting", &(0..=255u8).collect::<Vec<_>>());
    let mut quad = vec![31, 31, 1, 0, 0, 0, 0, 0, 2, 2, 2, 2, 0];
    quad.extend([5, 0, 0xff, 0x03, 0, 0, 0, 0, 0, 7, 7, 1, 0, 0, 0, 0, 1, 1]);
    write("pipeline", "aniso", &quad);
}

/// Standard base64 with padding.
fn base64(bytes: &[u8]) -> String {
    const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
    let mut out = String::new();
    for c in bytes.chunks(3) {
        let n = (c[0] as u32) << 16
            | (*c.get(1).unwrap_or(&0) as u32) << 8
            | *c.get(2).unwrap_or(&0) as u32;
        for i in 0..4 {
            if i <= c.len() {
                out.push(A[(n >> (18 - 6 * i) & 63) as usize] as char);
            } else {
                out.push('=');
            }
        }
    }
    out
}

/// The quad as one GLB: the buffer and the PNG (buffer view 3) in its binary chunk.
fn glb() -> Vec<u8> {
    let mut bin = quad_buffer();
    bin.extend(TINY_PNG);
    while bin.len() % 4 != 0 {
        bin.push(0);
    }
    let json = QUAD_GLTF
        .replace("{\"uri\":\"b.bin\",", "{")
        .replace("\"byteLength\":96}]", &format!("\"byteLength\":{}}}]", bin.len()))
        .replace("{\"uri\":\"t.png\"}", "{\"bufferView\":3,\"mimeType\":\"image/png\"}")
        .replace(
            "{\"buffer\":0,\"byteOffset\":80,\"byteLength\":12}",
            &format!(
                "{{\"buffer\":0,\"byteOffset\":80,\"byteLength\":12}},{{\"buffer\":0,\"byteOffset\":96,\"byteLength\":{}}}",
                TINY_PNG.len()
            ),
        );
    let mut json = json.into_bytes();
    while json.len() % 4 != 0 {
        json.push(b' ');
    }
    let total = 12 + 8 + json.len() + 8 + bin.len();
    let mut out = Vec::new();
    out.extend(b"glTF");
    out.extend(2u32.to_le_bytes());
    out.extend((total as u32).to_le_bytes());
    out.extend((json.len() as u32).to_le_bytes());
    out.extend(b"JSON");
    out.extend(json);
    out.extend((bin.len() as u32).to_le_bytes());
    out.extend(b"BIN\0");
    out.extend(bin);
    out
}
