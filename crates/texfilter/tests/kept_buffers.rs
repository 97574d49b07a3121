//! What a frame and each thread keep from one render to the next (the vertex outputs, the
//! set-up triangles and their varyings, the bins, the pass buffers): nothing left in them may
//! reach a later render, draw or tile. The rasterizer's own checks: `raster.rs`.

use glam::{Mat4, Vec2, Vec4};
use texfilter::pipeline::RenderSettings;

mod common;
use common::*;

/// The triangles of a grid of `nx` x `ny` cells over (nx + 1) x (ny + 1) vertices, row by
/// row, two a cell.
fn grid_triangles(nx: u32, ny: u32) -> Vec<[u32; 3]> {
    let v = move |a: u32, b: u32| b * (nx + 1) + a;
    (0..ny)
        .flat_map(|j| {
            (0..nx).flat_map(move |i| {
                [
                    [v(i, j), v(i + 1, j), v(i + 1, j + 1)],
                    [v(i, j), v(i + 1, j + 1), v(i, j + 1)],
                ]
            })
        })
        .collect()
}

#[test]
fn a_frame_rendered_again_or_after_more_draws_shades_each_pixel_once_a_render() {
    // A frame keeps its setup buffers (vertices, set-up triangles, bins) from one render to
    // the next: nothing left in them may be drawn again. Without depth testing a leftover
    // triangle would be shaded a second time, so the recorder counts every fragment: each
    // render of a 60 x 60 grid (7200 triangles, two chunks of setup) adds exactly one per
    // pixel inside it, also after a second draw is added.
    use std::sync::Arc;
    use texfilter::pipeline::{DrawState, Frame};
    let (w, h) = (90u32, 70u32);
    let n = 60u32;
    let pts: Vec<Vec2> = (0..=n)
        .flat_map(|j| (0..=n).map(move |i| Vec2::new(i as f32, j as f32) / n as f32 * 1.6 - 0.8))
        .collect();
    let tris = grid_triangles(n, n);
    let (grid, corner) = (Recorder::new(w, h), Recorder::new(w, h));
    let mut frame = Frame::new(RenderSettings::new(w, h)).unwrap();
    let state = DrawState::default();
    assert!(!state.depth_test);
    let program = recording_program(grid.clone(), Mat4::IDENTITY);
    frame
        .draw(Arc::new(mesh_2d(&pts, tris)), Arc::new(program), state)
        .unwrap();
    // Pixel centres well inside the grid's square, in window space.
    let inside = |x: u32, y: u32| {
        let (cx, cy) = (
            (x as f32 + 0.5) / w as f32 * 2.0 - 1.0,
            1.0 - (y as f32 + 0.5) / h as f32 * 2.0,
        );
        cx.abs() < 0.79 && cy.abs() < 0.79
    };
    let corner_pts = [
        Vec2::new(-1.0, -1.0),
        Vec2::new(-0.5, -1.0),
        Vec2::new(-1.0, -0.5),
    ];
    for render in 1..=3u32 {
        if render == 3 {
            let program = recording_program(corner.clone(), Mat4::IDENTITY);
            let mesh = mesh_2d(&corner_pts, vec![[0, 1, 2]]);
            frame
                .draw(Arc::new(mesh), Arc::new(program), state)
                .unwrap();
        }
        frame.render();
        for y in 0..h {
            for x in 0..w {
                if inside(x, y) {
                    assert_eq!(
                        grid.count(x, y),
                        render,
                        "pixel ({x}, {y}) after render {render}"
                    );
                }
            }
        }
    }
    // The second draw, added before the third render, was shaded once (its bottom-left
    // pixel).
    assert_eq!(corner.count(0, h - 1), 1);
}

#[test]
fn every_draw_reads_its_own_vertex_outputs_and_unwritten_varyings_are_zero() {
    // The vertex stage's outputs are one buffer of 4 + n floats a vertex, reused draw after
    // draw and render after render. Each draw must read its own vertices at its own stride,
    // across the stage's chunks of 4096 vertices, and a program that writes only some of its
    // varyings must see zeros in the others (as in a fresh buffer), not what an earlier
    // draw wrote there. Draws: 3 varyings all written (junk for the next), 3 of which only
    // the first is written, a 5151-vertex grid whose 2 varyings are its positions, and 1
    // varying never written.
    use std::sync::Arc;
    use texfilter::pipeline::{DrawState, FnProgram, Frame};
    let (w, h) = (80u32, 60u32);
    let square = [
        Vec2::new(-1.0, -1.0),
        Vec2::new(1.0, -1.0),
        Vec2::new(1.0, 1.0),
        Vec2::new(-1.0, 1.0),
    ];
    let quad = || Arc::new(mesh_2d(&square, vec![[0, 1, 2], [0, 2, 3]]));
    let (nx, ny) = (100u32, 50u32);
    let pts: Vec<Vec2> = (0..=ny)
        .flat_map(|j| (0..=nx).map(move |i| Vec2::new(i as f32 / nx as f32, j as f32 / ny as f32)))
        .map(|p| p * 2.0 - 1.0)
        .collect();
    assert!(pts.len() > 4096, "more than one chunk of vertices");
    let cells = grid_triangles(nx, ny);
    let recorders = [0; 3].map(|_| Recorder::new(w, h));
    // A program with `n` varyings whose vertex stage is `vertex` and whose fragment stage
    // records its first three varyings (0 past n) in `rec`.
    fn recorded(
        n: usize,
        rec: &Arc<Recorder>,
        vertex: impl Fn(&texfilter::pipeline::VertexInput<'_>, &mut [f32]) -> Vec4
            + Send
            + Sync
            + 'static,
    ) -> Arc<dyn texfilter::pipeline::Program> {
        let r = rec.clone();
        Arc::new(FnProgram::new(n, vertex, move |f| {
            let v = |k: usize| if k < n { f.varying(k) } else { 0.0 };
            r.record(f, [v(0), v(1), v(2), 0.0, 0.0, 0.0]);
            Vec4::ONE
        }))
    }
    let everything = FnProgram::new(
        3,
        |v, out| {
            out.fill(5.0);
            v.attribute(0)
        },
        |_| Vec4::ONE,
    );
    let first_only = recorded(3, &recorders[0], |v, out| {
        out[0] = 1.0;
        v.attribute(0)
    });
    let positions = recorded(2, &recorders[1], |v, out| {
        let p = v.attribute(0);
        out.copy_from_slice(&[p.x, p.y]);
        p
    });
    let none = recorded(1, &recorders[2], |v, _| v.attribute(0));
    let mut frame = Frame::new(RenderSettings::new(w, h)).unwrap();
    let state = DrawState::default();
    frame.draw(quad(), Arc::new(everything), state).unwrap();
    frame.draw(quad(), first_only, state).unwrap();
    frame
        .draw(Arc::new(mesh_2d(&pts, cells)), positions, state)
        .unwrap();
    frame.draw(quad(), none, state).unwrap();
    for render in 1..=2 {
        frame.render();
        for (x, y) in (0..h).flat_map(|y| (0..w).map(move |x| (x, y))) {
            let ndc = Vec2::new(
                (x as f32 + 0.5) / w as f32 * 2.0 - 1.0,
                1.0 - (y as f32 + 0.5) / h as f32 * 2.0,
            );
            let want = [[1.0, 0.0, 0.0], [ndc.x, ndc.y, 0.0], [0.0; 3]];
            for (rec, want) in recorders.iter().zip(want) {
                assert_eq!(
                    rec.count(x, y),
                    render,
                    "pixel ({x}, {y}) shaded once a render"
                );
                let got = [0, 1, 2].map(|k| rec.value(x, y, k));
                let off = (0..3).map(|k| (got[k] - want[k]).abs()).fold(0.0, f32::max);
                assert!(
                    off < 1e-5,
                    "pixel ({x}, {y}), render {render}: {got:?}, want {want:?}"
                );
            }
        }
    }
}

#[test]
fn pixels_no_triangle_reaches_read_the_clear_colour_whatever_was_rendered_before() {
    // Tiles that no triangle reaches (nor the pixel filter's margin) are written without
    // a pass, from one row of this thread's pass buffer. Rendered after a frame that filled
    // those buffers with another colour and with texel counts, every pixel away from a
    // small corner triangle must read the clear colour, uncovered, with no texels, and the
    // triangle its own colour: at one sample with the box filter and at four with the
    // Gaussian, into the float image and into the RGBA8 target (the same bytes).
    use std::sync::Arc;
    use texfilter::color::ColorSpace;
    use texfilter::framebuffer::{PixelFilter, Rgba8Frame};
    use texfilter::pipeline::{DrawState, FnProgram, Frame};
    use texfilter::sampler::SamplerDescriptor;
    use texfilter::texture::Texture;
    let (w, h) = (200u32, 150u32);
    let (paint, clear) = (
        Vec4::new(0.3, 0.6, 0.9, 1.0),
        Vec4::new(0.25, 0.5, 0.75, 1.0),
    );
    let flat = |c: Vec4| Arc::new(FnProgram::new(0, |v, _| v.attribute(0), move |_| c));
    let texture = Texture::checker_default();
    let textured = Arc::new(FnProgram::new(
        2,
        |v, out| {
            let p = v.attribute(0);
            out.copy_from_slice(&[p.x, p.y]);
            p
        },
        move |f| {
            let uv = f.grad2(0);
            f.sample(&texture, &SamplerDescriptor::default(), uv).color
        },
    ));
    let everywhere = [
        Vec2::new(-1.0, -1.0),
        Vec2::new(1.0, -1.0),
        Vec2::new(1.0, 1.0),
        Vec2::new(-1.0, 1.0),
    ];
    // Window pixels x 150..200, y 0..30 (top right).
    let corner = [
        Vec2::new(0.5, 1.0),
        Vec2::new(1.0, 1.0),
        Vec2::new(1.0, 0.6),
    ];
    for (spp, filter) in [(1, PixelFilter::Box), (4, PixelFilter::Gaussian)] {
        let settings = RenderSettings {
            samples_per_pixel: spp,
            pixel_filter: filter,
            ..RenderSettings::new(w, h)
        };
        let mut full = Frame::new(settings).unwrap();
        let quad = mesh_2d(&everywhere, vec![[0, 1, 2], [0, 2, 3]]);
        full.draw(Arc::new(quad), textured.clone(), DrawState::default())
            .unwrap();
        assert!(
            full.render().texels.iter().all(|&t| t > 0),
            "the buffers hold texels"
        );
        let mut frame = Frame::new(settings).unwrap();
        frame.clear(clear);
        let tri = mesh_2d(&corner, vec![[0, 1, 2]]);
        frame
            .draw(Arc::new(tri), flat(paint), DrawState::default())
            .unwrap();
        full.render();
        let image = frame.render();
        for (x, y) in (0..h).flat_map(|y| (0..w).map(move |x| (x, y))) {
            let i = (y * w + x) as usize;
            if x < 140 || y > 40 {
                let p = image.pixel(x, y);
                assert!(
                    (p - clear).abs().max_element() < 1e-6,
                    "({x}, {y}) {filter:?}: {p}"
                );
                assert_eq!((image.coverage[i], image.texels[i]), (0, 0), "({x}, {y})");
            }
            if x > 190 && y < 5 {
                let p = image.pixel(x, y);
                assert!(
                    (p - paint).abs().max_element() < 1e-6,
                    "({x}, {y}) {filter:?}: {p}"
                );
            }
        }
        // The RGBA8 target, also rendered right after the textured frame.
        full.render();
        let mut bytes = Rgba8Frame::default();
        frame.render_rgba8_into(&mut bytes, ColorSpace::Srgb, &|_, _| {});
        assert_eq!(
            bytes.pixels,
            image
                .to_rgba8(ColorSpace::Srgb)
                .pixels()
                .map(|p| p.0)
                .collect::<Vec<_>>()
        );
        assert_eq!(bytes.texels, 0, "{filter:?}");
    }
}
