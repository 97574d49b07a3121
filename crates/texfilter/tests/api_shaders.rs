//! The starter API's built-in shaders, each drawn through `api::Rasterizer` and checked
//! against values worked out here from the geometry (barycentrics, texel indices, levels
//! of detail); the quad form of every built-in fragment shader against its per-fragment
//! form; and the textured scenes drawn through the API against the scene path.

use texfilter::prelude::*;
use texfilter::viz;

const CLEAR: Vec4 = Vec4::new(0.25, 0.5, 0.75, 1.0);

/// A rasterizer `w` x `h` with one object (positions, optional second attribute,
/// triangles) and `program` in use, cleared to [`CLEAR`].
fn setup(
    w: u32,
    h: u32,
    vs: VertexShader,
    fs: FragmentShader,
    positions: &[Vec4],
    attribute1: Option<&[Vec4]>,
    triangles: &[[u32; 3]],
) -> (Rasterizer, ProgramId, Object) {
    let mut r = Rasterizer::new(w, h, 1).unwrap();
    let p = r.create_shader_program(vs, fs);
    let obj = r.create_object();
    r.set_vertex_attribs(obj, 0, positions).unwrap();
    if let Some(a) = attribute1 {
        r.set_vertex_attribs(obj, 1, a).unwrap();
    }
    r.set_triangle_indices(obj, triangles).unwrap();
    r.clear(CLEAR);
    r.use_shader_program(p).unwrap();
    (r, p, obj)
}

/// Draws the object of [`setup`] (with the uniforms set since) and renders.
fn draw((mut r, _, obj): (Rasterizer, ProgramId, Object)) -> RenderedImage {
    r.draw_object(obj).unwrap();
    r.render()
}

/// Window position of pixel centre (x, y) in NDC, for a `w` x `h` image.
fn ndc(x: u32, y: u32, w: u32, h: u32) -> (f64, f64) {
    (
        (x as f64 + 0.5) / w as f64 * 2.0 - 1.0,
        1.0 - (y as f64 + 0.5) / h as f64 * 2.0,
    )
}

/// Barycentrics of point p in the 2D triangle abc (f64).
fn barycentric(p: (f64, f64), a: (f64, f64), b: (f64, f64), c: (f64, f64)) -> [f64; 3] {
    let area = (b.0 - a.0) * (c.1 - a.1) - (b.1 - a.1) * (c.0 - a.0);
    let wa = ((b.0 - p.0) * (c.1 - p.1) - (b.1 - p.1) * (c.0 - p.0)) / area;
    let wb = ((c.0 - p.0) * (a.1 - p.1) - (c.1 - p.1) * (a.0 - p.0)) / area;
    [wa, wb, 1.0 - wa - wb]
}

const TRIANGLE: [Vec4; 3] = [
    Vec4::new(-0.9, -0.8, 0.0, 1.0),
    Vec4::new(0.7, -0.6, 0.0, 1.0),
    Vec4::new(-0.2, 0.85, 0.0, 1.0),
];

fn xy(v: Vec4) -> (f64, f64) {
    (v.x as f64, v.y as f64)
}

#[test]
fn vs_identity_and_fs_constant_fill_exactly_the_triangle() {
    let (w, h) = (48, 40);
    let color = Vec4::new(0.1, 0.9, 0.3, 1.0);
    let mut d = setup(
        w,
        h,
        vs_identity(),
        fs_constant(),
        &TRIANGLE,
        None,
        &[[0, 1, 2]],
    );
    d.0.set_uniform(d.1, "color", color).unwrap();
    let img = draw(d);
    let mut inside = 0;
    for y in 0..h {
        for x in 0..w {
            let b = barycentric(
                ndc(x, y, w, h),
                xy(TRIANGLE[0]),
                xy(TRIANGLE[1]),
                xy(TRIANGLE[2]),
            );
            let expected = if b.iter().all(|&v| v > 0.0) {
                color
            } else {
                CLEAR
            };
            // Samples within rounding of an edge may go either way.
            if b.iter().all(|v| v.abs() > 1e-3) {
                assert_eq!(
                    img.pixel(x, y),
                    expected,
                    "pixel ({x}, {y}), barycentrics {b:?}"
                );
                inside += (expected == color) as u32;
            }
        }
    }
    assert!(inside > 300, "{inside} pixels inside");
}

#[test]
fn vs_color_and_fs_identity_interpolate_vertex_colours() {
    let (w, h) = (40, 40);
    let colors = [
        Vec4::new(1.0, 0.0, 0.0, 1.0),
        Vec4::new(0.0, 1.0, 0.0, 0.5),
        Vec4::new(0.0, 0.0, 1.0, 0.0),
    ];
    let img = draw(setup(
        w,
        h,
        vs_color(),
        fs_identity(),
        &TRIANGLE,
        Some(&colors),
        &[[0, 1, 2]],
    ));
    let mut checked = 0;
    for y in 0..h {
        for x in 0..w {
            let b = barycentric(
                ndc(x, y, w, h),
                xy(TRIANGLE[0]),
                xy(TRIANGLE[1]),
                xy(TRIANGLE[2]),
            );
            if b.iter().any(|&v| v < 1e-3) {
                continue;
            }
            let expected =
                colors[0] * b[0] as f32 + colors[1] * b[1] as f32 + colors[2] * b[2] as f32;
            let got = img.pixel(x, y);
            assert!(
                (got - expected).abs().max_element() < 1e-4,
                "({x}, {y}): {got} vs {expected}"
            );
            checked += 1;
        }
    }
    assert!(checked > 300);
}

#[test]
fn transform_shaders_equal_their_plain_twins_on_transformed_vertices() {
    let (w, h) = (32, 32);
    // Exact in f32: a translation by powers of two and a scale by 1/2.
    let m = Mat4::from_translation(Vec3::new(0.25, -0.125, 0.0))
        * Mat4::from_scale(Vec3::new(0.5, 0.5, 1.0));
    let moved: Vec<Vec4> = TRIANGLE.iter().map(|&v| m * v).collect();
    let colors = [
        Vec4::X.with_w(1.0),
        Vec4::Y.with_w(1.0),
        Vec4::Z.with_w(1.0),
    ];
    let uvs = [
        Vec4::new(0.0, 0.0, 0.0, 0.0),
        Vec4::new(1.0, 0.0, 0.0, 0.0),
        Vec4::new(0.5, 1.0, 0.0, 0.0),
    ];
    let tex = Texture::checker_default();
    let cases: [(VertexShader, VertexShader, FragmentShader, &[Vec4]); 3] = [
        (vs_transform(), vs_identity(), fs_constant(), &colors),
        (vs_color_transform(), vs_color(), fs_identity(), &colors),
        (vs_texture_transform(), vs_texture(), fs_texture(), &uvs),
    ];
    for (with, plain, fs, attr) in cases {
        let mut a = setup(w, h, with, fs.clone(), &TRIANGLE, Some(attr), &[[0, 1, 2]]);
        a.0.set_uniform(a.1, "transform", m).unwrap();
        let mut b = setup(w, h, plain, fs, &moved, Some(attr), &[[0, 1, 2]]);
        for d in [&mut a, &mut b] {
            d.0.set_uniform(d.1, "color", Vec4::new(0.5, 0.5, 0.0, 1.0))
                .unwrap();
            d.0.set_uniform(d.1, "tex", (tex.clone(), Filter::Bilinear.sampler()))
                .unwrap();
        }
        let (ia, ib) = (draw(a), draw(b));
        assert_eq!(ia, ib);
        assert!(ia.coverage.iter().filter(|&&c| c > 0).count() > 50);
    }
}

/// A full-screen quad with uv from (0, 0) at the top-left to (`s`, `s`) at the
/// bottom-right (glTF convention: v down).
fn screen_quad(s: f32) -> ([Vec4; 4], [Vec4; 4]) {
    let pos = [
        Vec4::new(-1.0, 1.0, 0.0, 1.0),
        Vec4::new(1.0, 1.0, 0.0, 1.0),
        Vec4::new(1.0, -1.0, 0.0, 1.0),
        Vec4::new(-1.0, -1.0, 0.0, 1.0),
    ];
    let uv = [
        Vec4::new(0.0, 0.0, 0.0, 0.0),
        Vec4::new(s, 0.0, 0.0, 0.0),
        Vec4::new(s, s, 0.0, 0.0),
        Vec4::new(0.0, s, 0.0, 0.0),
    ];
    (pos, uv)
}

const QUAD: [[u32; 3]; 2] = [[0, 1, 2], [0, 2, 3]];

/// A 4x4 float texture whose texel (i, j) is (i/4, j/4, (i + 4j)/16, 1).
fn numbered_texture() -> Texture {
    let texels = (0..16)
        .map(|k| {
            let (i, j) = (k % 4, k / 4);
            Vec4::new(i as f32 / 4.0, j as f32 / 4.0, k as f32 / 16.0, 1.0)
        })
        .collect();
    let level = texfilter::texture::Level::new(4, 4, texels).unwrap();
    Texture::from_level(
        level,
        ColorSpace::Linear,
        texfilter::texture::DownsampleFilter::Box,
    )
}

#[test]
fn fs_texture_reads_the_texel_under_each_pixel() {
    // 64x64 pixels over 4x4 texels: each texel covers a 16x16 block of pixels.
    let (w, h) = (64, 64);
    let (pos, uv) = screen_quad(1.0);
    let mut d = setup(w, h, vs_texture(), fs_texture(), &pos, Some(&uv), &QUAD);
    let tex = numbered_texture();
    d.0.set_uniform(d.1, "tex", (tex.clone(), Filter::Nearest.sampler()))
        .unwrap();
    let img = draw(d);
    for y in 0..h {
        for x in 0..w {
            let expected = tex.level(0).texel(x / 16, y / 16);
            assert_eq!(img.pixel(x, y), expected, "pixel ({x}, {y})");
        }
    }
    assert!(
        img.texels.iter().all(|&t| t == 1),
        "nearest reads one texel"
    );
}

#[test]
fn fs_texture_mip_level_shows_the_level_of_the_footprint() {
    // 256 texels over 64 pixels: 4 texels per pixel in both directions, lambda = 2.
    let (w, h) = (64, 64);
    let (pos, uv) = screen_quad(1.0);
    for continuous in [false, true] {
        let mut d = setup(
            w,
            h,
            vs_texture(),
            fs_texture_mip_level(continuous),
            &pos,
            Some(&uv),
            &QUAD,
        );
        let tex = Texture::checker(256, 8, [255; 4], [0, 0, 0, 255], ColorSpace::Srgb).unwrap();
        d.0.set_uniform(d.1, "tex", (tex, Filter::Trilinear.sampler()))
            .unwrap();
        let img = draw(d);
        let expected = if continuous {
            viz::level_color_continuous(2.0)
        } else {
            viz::level_color(2)
        };
        for (i, &px) in img.pixels.iter().enumerate() {
            assert!(
                (px - expected).abs().max_element() < 1e-5,
                "pixel {i}: {px} vs {expected}"
            );
        }
        assert_ne!(viz::level_color(2), viz::level_color(1));
    }
}

#[test]
fn texture_shaders_without_a_texture_show_magenta() {
    let (pos, uv) = screen_quad(1.0);
    for fs in [
        fs_texture(),
        fs_texture_mip_level(false),
        fs_texture().per_fragment(),
    ] {
        let img = draw(setup(8, 8, vs_texture(), fs, &pos, Some(&uv), &QUAD));
        assert!(img
            .pixels
            .iter()
            .all(|&p| p == Vec4::new(1.0, 0.0, 1.0, 1.0)));
    }
}

/// The grazing camera's projection * view for a `w` x `h` image (glam's gluLookAt and
/// gluPerspective).
fn grazing_transform(w: u32, h: u32) -> Mat4 {
    // gluLookAt(eye (0,1,0), target (0,0.5,-10), up y) and gluPerspective(60 deg).
    let (eye, target) = (Vec3::new(0.0, 1.0, 0.0), Vec3::new(0.0, 0.5, -10.0));
    let f = (target - eye).normalize();
    let s = f.cross(Vec3::Y).normalize();
    let u = s.cross(f);
    let view = Mat4::from_cols(
        Vec4::new(s.x, u.x, -f.x, 0.0),
        Vec4::new(s.y, u.y, -f.y, 0.0),
        Vec4::new(s.z, u.z, -f.z, 0.0),
        Vec4::new(-s.dot(eye), -u.dot(eye), f.dot(eye), 1.0),
    );
    let (near, far) = (0.1f32, 1000.0f32);
    let t = 1.0 / 30f32.to_radians().tan();
    let proj = Mat4::from_cols(
        Vec4::new(t * h as f32 / w as f32, 0.0, 0.0, 0.0),
        Vec4::new(0.0, t, 0.0, 0.0),
        Vec4::new(0.0, 0.0, (far + near) / (near - far), -1.0),
        Vec4::new(0.0, 0.0, 2.0 * far * near / (near - far), 0.0),
    );
    proj * view
}

/// The grazing plane through the API: the scene's mesh and texture, seen through
/// `transform`.
fn grazing_plane_through_api(
    w: u32,
    h: u32,
    fs: FragmentShader,
    sampler: SamplerDescriptor,
    transform: Mat4,
) -> RenderedImage {
    let corners = [
        (-50.0f32, -50.0f32),
        (50.0, -50.0),
        (50.0, 50.0),
        (-50.0, 50.0),
    ];
    let pos: Vec<Vec3> = corners.iter().map(|&(x, z)| Vec3::new(x, 0.0, z)).collect();
    let uv: Vec<Vec2> = corners
        .iter()
        .map(|&(x, z)| Vec2::new(x / 2.0, z / 2.0))
        .collect();
    let mut r = Rasterizer::new(w, h, 1).unwrap();
    let p = r.create_shader_program(vs_texture_transform(), fs);
    let obj = r.create_object();
    r.set_vertex_attribs(obj, 0, &pos).unwrap();
    r.set_vertex_attribs(obj, 1, &uv).unwrap();
    r.set_triangle_indices(obj, &QUAD).unwrap();
    r.clear(CLEAR);
    r.enable_depth_test();
    r.use_shader_program(p).unwrap();
    r.set_uniform(p, "transform", transform).unwrap();
    r.set_uniform(p, "tex", (Texture::checker_default(), sampler))
        .unwrap();
    r.draw_object(obj).unwrap();
    r.render()
}

#[test]
fn quad_forms_equal_per_fragment_forms_bit_for_bit() {
    let shaders: [(&str, FragmentShader); 3] = [
        ("fs_texture", fs_texture()),
        ("fs_texture_mip_level", fs_texture_mip_level(false)),
        (
            "fs_texture_mip_level continuous",
            fs_texture_mip_level(true),
        ),
    ];
    for (name, fs) in shaders {
        assert!(fs.has_quad_form(), "{name}");
        for filter in [
            Filter::Nearest,
            Filter::Bilinear,
            Filter::Trilinear,
            Filter::Anisotropic(16),
            Filter::Ewa(16),
        ] {
            let m = grazing_transform(96, 64);
            let fast = grazing_plane_through_api(96, 64, fs.clone(), filter.sampler(), m);
            let slow =
                grazing_plane_through_api(96, 64, fs.clone().per_fragment(), filter.sampler(), m);
            assert_eq!(fast, slow, "{name} with {filter}");
            assert!(
                fast.texels.iter().any(|&t| t > 0),
                "{name} with {filter}: no lookups"
            );
        }
    }
    // The untextured shaders too.
    let colors = [
        Vec4::X.with_w(1.0),
        Vec4::Y.with_w(1.0),
        Vec4::Z.with_w(1.0),
    ];
    for fs in [fs_constant(), fs_identity()] {
        assert!(fs.has_quad_form());
        let render = |fs: FragmentShader| {
            let mut d = setup(
                40,
                30,
                vs_color(),
                fs,
                &TRIANGLE,
                Some(&colors),
                &[[0, 1, 2]],
            );
            d.0.set_uniform(d.1, "color", Vec4::new(0.2, 0.4, 0.6, 1.0))
                .unwrap();
            draw(d)
        };
        assert_eq!(render(fs.clone()), render(fs.per_fragment()));
    }
}

#[test]
fn a_closure_shader_has_no_quad_form_and_still_draws() {
    let fs = FragmentShader::new(|_, f| Vec4::new(f.position.x / 16.0, 0.0, 0.0, 1.0));
    assert!(!fs.has_quad_form());
    let (pos, uv) = screen_quad(1.0);
    let img = draw(setup(16, 4, vs_texture(), fs, &pos, Some(&uv), &QUAD));
    for x in 0..16 {
        assert_eq!(img.pixel(x, 2).x, (x as f32 + 0.5) / 16.0);
    }
}

#[cfg(feature = "scene")]
mod against_the_scene_path {
    use super::*;
    use texfilter::scene::{self, RenderOptions};

    #[test]
    fn the_grazing_plane_through_the_api_equals_the_scene_render() {
        let scene = scene::builtin("grazing-plane", ColorSpace::Srgb).unwrap();
        for filter in [Filter::Trilinear, Filter::Anisotropic(16), Filter::Ewa(16)] {
            let opts = RenderOptions::new(128, 96, filter.sampler());
            let mut expected = scene.render(&opts).unwrap();
            let camera = scene::builtin("grazing-plane", ColorSpace::Srgb)
                .unwrap()
                .camera()
                .unwrap();
            let m = camera.view_projection(128.0 / 96.0);
            let got = grazing_plane_through_api(128, 96, fs_texture(), filter.sampler(), m);
            // The scene clears to its sky; the API test to CLEAR: compare the plane.
            let sky = scene.clear_color_linear();
            for (e, c) in expected.pixels.iter_mut().zip(&expected.coverage) {
                if *c == 0 {
                    assert_eq!(*e, sky);
                    *e = CLEAR;
                }
            }
            assert_eq!(got, expected, "{filter}");
        }
    }

    #[test]
    fn the_textured_homework_through_the_api_equals_the_scene_render() {
        let scene = scene::builtin("homework", ColorSpace::Srgb).unwrap();
        let opts = RenderOptions::new(640, 480, Filter::Trilinear.sampler());
        let expected = scene.render(&opts).unwrap();
        let v = [
            Vec4::new(-0.8, 0.0, 0.0, 1.0),
            Vec4::new(-0.4, -0.8, 0.0, 1.0),
            Vec4::new(0.8, 0.8, 0.0, 1.0),
            Vec4::new(-0.4, -0.4, 0.0, 1.0),
        ];
        // The scene's texture coordinates: (x, y) mapped to [0, 1], v down.
        let uv: Vec<Vec2> = v
            .iter()
            .map(|p| Vec2::new((p.x + 1.0) / 2.0, (1.0 - p.y) / 2.0))
            .collect();
        let mut r = Rasterizer::new(640, 480, 1).unwrap();
        let p = r.create_shader_program(vs_texture(), fs_texture());
        let obj = r.create_object();
        r.set_vertex_attribs(obj, 0, &v).unwrap();
        r.set_vertex_attribs(obj, 1, &uv).unwrap();
        r.set_triangle_indices(obj, &[[0, 1, 3], [1, 2, 3]])
            .unwrap();
        r.clear(Vec4::ONE);
        r.enable_depth_test();
        r.use_shader_program(p).unwrap();
        r.set_uniform(
            p,
            "tex",
            (
                std::sync::Arc::new(Texture::checker_default()),
                Filter::Trilinear.sampler(),
            ),
        )
        .unwrap();
        r.draw_object(obj).unwrap();
        let got = r.render();
        assert_eq!(got, expected);
        assert!(got.coverage.iter().filter(|&&c| c > 0).count() > 10_000);
    }
}
