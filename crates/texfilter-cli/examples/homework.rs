//! The lecture's homework: "Modify the starter code to draw this" — four vertices, two
//! triangles, one constant colour, drawn through the starter-style API.
//!
//! `cargo run --release --example homework [-- WIDTHxHEIGHT [OUTPUT.png]]`
//! (default 640x480, `homework.png`).

use glam::Vec4;
use texfilter::api::{fs_constant, vs_identity, Rasterizer};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let (width, height) = match args.next() {
        Some(size) => {
            let (w, h) = size.split_once('x').ok_or("size must be WIDTHxHEIGHT")?;
            (w.parse()?, h.parse()?)
        }
        None => (640, 480),
    };
    let output = args.next().unwrap_or_else(|| "homework.png".into());

    let mut r = Rasterizer::new(width, height, 1)?;
    let program = r.create_shader_program(vs_identity(), fs_constant());
    let vertices = [
        Vec4::new(-0.8, 0.0, 0.0, 1.0),
        Vec4::new(-0.4, -0.8, 0.0, 1.0),
        Vec4::new(0.8, 0.8, 0.0, 1.0),
        Vec4::new(-0.4, -0.4, 0.0, 1.0),
    ];
    let indices = [[0, 1, 3], [1, 2, 3]];
    let shape = r.create_object();
    r.set_vertex_attribs(shape, 0, &vertices)?;
    r.set_triangle_indices(shape, &indices)?;

    r.clear(Vec4::ONE);
    r.use_shader_program(program)?;
    r.set_uniform(program, "color", Vec4::new(0.0, 0.6, 1.0, 1.0))?;
    r.draw_object(shape)?;
    r.save_png(&output)?;
    println!("wrote {output} ({width}x{height})");
    Ok(())
}
