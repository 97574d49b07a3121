//! The fuzz entry points: one function per cargo-fuzz target, each taking the raw input.
//!
//! They must never panic, hang or run out of memory, whatever the bytes; returning early
//! (the loaders' `Err`) is fine. This file is the fuzz crate's library and is also included
//! by `crates/texfilter/tests/fuzz_corpora.rs`, which replays the saved corpora and crash
//! inputs through the same functions on stable. So it uses only `texfilter` and `glam`.

use std::path::Path;
use std::sync::Arc;

use glam::Vec4;
use texfilter::color::ColorSpace;
use texfilter::framebuffer::PixelFilter;
use texfilter::mesh::Mesh;
use texfilter::pipeline::{
    DepthFunc, Derivatives, DrawState, Fragment, Frame, Program, QuadFragment, RenderSettings,
    VertexInput,
};
use texfilter::raster::CullMode;
use texfilter::sampler::{
    self, AddressMode, Filter, FilterMode, Footprint, LodFormula, MipmapFilter, SamplerDescriptor,
};
use texfilter::scene::{self, MemoryFiles, RenderOptions, Scene};
use texfilter::texture::{DownsampleFilter, Level, Texture, TextureLimits};

/// The side limit of the `texture_decode` target (the CLI's default is 16384; a small one
/// keeps each run fast and still exercises the check).
pub const FUZZ_MAX_TEXTURE_SIDE: u32 = 1024;

/// The byte that separates the files of one `obj_mtl` or `gltf` input.
pub const SEPARATOR: u8 = 0;

/// A 2x2 RGBA PNG (red, green / blue, white): the texture the fixed files name.
pub const TINY_PNG: [u8; 75] = [
    137, 80, 78, 71, 13, 10, 26, 10, 0, 0, 0, 13, 73, 72, 68, 82, 0, 0, 0, 2, 0, 0, 0, 2, 8, 6, 0,
    0, 0, 114, 182, 13, 36, 0, 0, 0, 18, 73, 68, 65, 84, 120, 218, 99, 248, 207, 192, 240, 31, 12,
    129, 52, 24, 0, 0, 73, 200, 9, 247, 3, 217, 100, 241, 0, 0, 0, 0, 73, 69, 78, 68, 174, 66, 96,
    130,
];

/// A textured quad as OBJ text (names `m.mtl`).
pub const QUAD_OBJ: &str = "mtllib m.mtl\nv -1 -1 0\nv 1 -1 0\nv 1 1 0\nv -1 1 0\n\
vt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\nusemtl a\nf 1/1 2/2 3/3 4/4\n";

/// The quad's material (names `t.png`).
pub const QUAD_MTL: &str = "newmtl a\nKd 1 1 1\nmap_Kd t.png\n";

/// The quad as a glTF buffer: 4 positions (vec3 f32), 4 uvs (vec2 f32), 6 u16 indices,
/// padding: 96 bytes, views at 0, 48 and 80.
pub fn quad_buffer() -> Vec<u8> {
    let positions = [
        [-1.0f32, -1.0, 0.0],
        [1.0, -1.0, 0.0],
        [1.0, 1.0, 0.0],
        [-1.0, 1.0, 0.0],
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
    bytes
}

/// The quad as a glTF document whose buffer is `b.bin` and image `t.png`.
pub const QUAD_GLTF: &str = r#"{"asset":{"version":"2.0"},"scene":0,"scenes":[{"nodes":[0]}],
"nodes":[{"mesh":0}],"meshes":[{"primitives":[{"attributes":{"POSITION":0,"TEXCOORD_0":1},
"indices":2,"material":0}]}],"materials":[{"pbrMetallicRoughness":{"baseColorTexture":{"index":0}}}],
"textures":[{"source":0,"sampler":0}],"samplers":[{"magFilter":9728,"minFilter":9986,"wrapS":33071,"wrapT":33648}],
"images":[{"uri":"t.png"}],"buffers":[{"uri":"b.bin","byteLength":96}],
"bufferViews":[{"buffer":0,"byteOffset":0,"byteLength":48},{"buffer":0,"byteOffset":48,"byteLength":32},
{"buffer":0,"byteOffset":80,"byteLength":12}],
"accessors":[{"bufferView":0,"componentType":5126,"count":4,"type":"VEC3","min":[-1,-1,0],"max":[1,1,0]},
{"bufferView":1,"componentType":5126,"count":4,"type":"VEC2"},
{"bufferView":2,"componentType":5123,"count":6,"type":"SCALAR"}]}"#;

/// The fixed files every scene input can name besides its own: `m.obj` + `m.mtl`,
/// `q.gltf` + `b.bin`, and `t.png`.
fn fixed_files() -> MemoryFiles {
    let mut files = MemoryFiles::new();
    files.insert("m.obj", QUAD_OBJ);
    files.insert("m.mtl", QUAD_MTL);
    files.insert("q.gltf", QUAD_GLTF);
    files.insert("b.bin", quad_buffer());
    files.insert("t.png", TINY_PNG);
    files
}

/// Up to `n` parts of `data` split at [`SEPARATOR`] (the last part keeps the rest).
fn split(data: &[u8], n: usize) -> Vec<&[u8]> {
    data.splitn(n, |&b| b == SEPARATOR).collect()
}

/// Renders a loaded scene small (every loader's output goes through the pipeline too).
fn render_small(scene: &Scene) {
    let opts = RenderOptions::new(8, 8, Filter::Trilinear.sampler());
    let _ = scene.render(&opts);
}

/// `obj_mtl`: OBJ text, [`SEPARATOR`], MTL text, [`SEPARATOR`], texture bytes. The OBJ is
/// `o.obj`, the MTL `o.mtl` and the texture `o.png` (also the fixed files of
/// [`scene_toml`]).
pub fn obj_mtl(data: &[u8]) {
    let parts = split(data, 3);
    let mut files = fixed_files();
    files.insert("o.obj", parts[0]);
    if let Some(mtl) = parts.get(1) {
        files.insert("o.mtl", *mtl);
    }
    if let Some(png) = parts.get(2) {
        files.insert("o.png", *png);
    }
    if let Ok(scene) = scene::load_obj_in(&files, Path::new("o.obj"), ColorSpace::Srgb) {
        render_small(&scene);
    }
}

/// `gltf`: a .glb file (it starts with `glTF`), or a .gltf JSON document, [`SEPARATOR`] and
/// the bytes of its buffer `o.bin`. The fixed files of [`scene_toml`] are there too.
pub fn gltf(data: &[u8]) {
    let mut files = fixed_files();
    let path = if data.starts_with(b"glTF") {
        files.insert("o.glb", data);
        "o.glb"
    } else {
        let parts = split(data, 2);
        files.insert("o.gltf", parts[0]);
        if let Some(bin) = parts.get(1) {
            files.insert("o.bin", *bin);
        }
        "o.gltf"
    };
    if let Ok(g) = scene::load_gltf_in(&files, Path::new(path), ColorSpace::Srgb) {
        render_small(&g.scene);
    }
}

/// `scene_toml`: a scene file `s.toml`, which can name the fixed files (`m.obj`, `q.gltf`,
/// `t.png`, ...) or built-in scenes.
pub fn scene_toml(data: &[u8]) {
    let mut files = fixed_files();
    files.insert("s.toml", data);
    if let Ok(scene) = scene::load_scene_file_in(&files, Path::new("s.toml"), ColorSpace::Srgb) {
        render_small(&scene);
    }
}

/// `texture_decode`: image bytes through [`Texture::decode`] with a side limit of
/// [`FUZZ_MAX_TEXTURE_SIDE`] (and the texel budget of the file's size).
pub fn texture_decode(data: &[u8]) {
    let limits = TextureLimits {
        max_side: FUZZ_MAX_TEXTURE_SIDE,
    };
    let _ = Texture::decode(
        data,
        Path::new("t"),
        ColorSpace::Srgb,
        DownsampleFilter::Box,
        limits,
    );
}

/// Reads the pipeline target's choices from the input; past the end every read is 0.
struct Bytes<'a> {
    data: &'a [u8],
}

impl Bytes<'_> {
    fn u8(&mut self) -> u8 {
        match self.data.split_first() {
            Some((&b, rest)) => {
                self.data = rest;
                b
            }
            None => 0,
        }
    }

    fn u16(&mut self) -> u16 {
        u16::from_le_bytes([self.u8(), self.u8()])
    }

    fn u32(&mut self) -> u32 {
        u32::from_le_bytes([self.u8(), self.u8(), self.u8(), self.u8()])
    }

    fn bool(&mut self) -> bool {
        self.u8() & 1 == 1
    }

    /// One of `items`.
    fn pick<T: Copy>(&mut self, items: &[T]) -> T {
        items[self.u8() as usize % items.len()]
    }

    /// A float: mostly the interesting ones (0, +-1, halves, huge, tiny, inf, NaN), else
    /// any bit pattern.
    fn f32(&mut self) -> f32 {
        const SPECIAL: [f32; 24] = [
            0.0,
            -0.0,
            1.0,
            -1.0,
            0.5,
            -0.5,
            2.0,
            0.25,
            0.75,
            1.5,
            -2.0,
            16.0,
            1e-7,
            1e-30,
            1e10,
            -1e10,
            1e30,
            f32::MAX,
            f32::MIN,
            f32::MIN_POSITIVE,
            f32::EPSILON,
            f32::INFINITY,
            f32::NEG_INFINITY,
            f32::NAN,
        ];
        let b = self.u8();
        match b {
            0..=191 => SPECIAL[b as usize % SPECIAL.len()],
            192..=223 => (self.u8() as i8) as f32 / 8.0,
            _ => f32::from_bits(self.u32()),
        }
    }
}

/// A random sampler: a [`Filter`] preset with any field overridden.
fn sampler_of(b: &mut Bytes) -> SamplerDescriptor {
    let mut s = b.pick(&Filter::ALL).sampler();
    let modes = [
        AddressMode::Repeat,
        AddressMode::MirrorRepeat,
        AddressMode::ClampToEdge,
        AddressMode::ClampToBorder,
    ];
    s.address_mode_u = b.pick(&modes);
    s.address_mode_v = b.pick(&modes);
    let overrides = b.u16();
    let bit = |i: u32| overrides & (1 << i) != 0;
    let filters = [FilterMode::Nearest, FilterMode::Linear];
    if bit(0) {
        s.mag_filter = b.pick(&filters);
    }
    if bit(1) {
        s.min_filter = b.pick(&filters);
    }
    if bit(2) {
        s.mipmap_filter = b.pick(&[
            MipmapFilter::None,
            MipmapFilter::Nearest,
            MipmapFilter::Linear,
        ]);
    }
    if bit(3) {
        s.lod_min_clamp = b.f32();
    }
    if bit(4) {
        s.lod_max_clamp = b.f32();
    }
    if bit(5) {
        s.lod_bias = b.f32();
    }
    if bit(6) {
        s.anisotropy_clamp = b.u16();
    }
    if bit(7) {
        s.border_color = [b.f32(), b.f32(), b.f32(), b.f32()];
    }
    if bit(8) {
        s.lod_formula = b.pick(&[LodFormula::Length, LodFormula::MaxAbs]);
    }
    if bit(9) {
        s.ewa = b.bool();
    }
    s
}

/// A random texture of at most 16x16 texels: 8-bit sRGB or linear, or float texels of
/// any value (NaN and infinities included); box or Lanczos pyramid.
fn texture_of(b: &mut Bytes) -> Option<Texture> {
    let (w, h) = (b.u8() as u32 % 16 + 1, b.u8() as u32 % 16 + 1);
    let n = (w * h) as usize;
    let filter = b.pick(&[DownsampleFilter::Box, DownsampleFilter::Lanczos3]);
    let level = match b.u8() % 3 {
        0 => Level::new(
            w,
            h,
            (0..n)
                .map(|_| Vec4::new(b.f32(), b.f32(), b.f32(), b.f32()))
                .collect(),
        ),
        k => {
            let space = if k == 1 {
                ColorSpace::Srgb
            } else {
                ColorSpace::Linear
            };
            let seed = b.u32();
            let texels = (0..n as u32)
                .map(|i| (i ^ seed).wrapping_mul(2654435761).to_le_bytes())
                .collect();
            Level::from_rgba8(w, h, texels, space)
        }
    }
    .ok()?;
    Some(Texture::from_level(level, ColorSpace::Srgb, filter))
}

/// How the pipeline target's program looks textures up.
#[derive(Clone, Copy, PartialEq)]
enum Lookup {
    /// `texture()` with the varyings' derivatives, lane by lane.
    Sample,
    /// `texture()` for the quad's four lanes at once (`sampler::sample_quad`).
    Quad,
    /// `textureGrad()` with scaled derivatives.
    Grad(f32),
    /// `textureLod()` at a fixed level.
    Level(f32),
}

/// The pipeline target's program: attribute 0 is the clip-space position, attribute 1
/// the uv, looked up as `lookup` says.
struct Textured {
    texture: Texture,
    sampler: SamplerDescriptor,
    lookup: Lookup,
}

impl Program for Textured {
    fn varying_count(&self) -> usize {
        2
    }

    fn vertex(&self, input: &VertexInput<'_>, varyings: &mut [f32]) -> Vec4 {
        let uv = input.attribute(1);
        varyings[0] = uv.x;
        varyings[1] = uv.y;
        input.attribute(0)
    }

    fn fragment(&self, fragment: &mut Fragment<'_>) -> Vec4 {
        let uv = fragment.grad2(0);
        let (t, s) = (&self.texture, &self.sampler);
        match self.lookup {
            Lookup::Sample | Lookup::Quad => fragment.sample(t, s, uv).color,
            Lookup::Grad(k) => {
                fragment
                    .sample_grad(t, s, uv.value, uv.ddx * k, uv.ddy * k)
                    .color
            }
            Lookup::Level(lod) => fragment.sample_level(t, s, uv.value, lod).color,
        }
    }

    fn fragment_quad(&self, quad: &mut QuadFragment<'_>) -> [Vec4; 4] {
        let mut out = [Vec4::ZERO; 4];
        if self.lookup != Lookup::Quad {
            for l in quad.lanes() {
                let mut frag = quad.fragment(l);
                out[l] = self.fragment(&mut frag);
                let texels = frag.texels();
                quad.add_texels(l, texels);
            }
            return out;
        }
        let footprints = [0, 1, 2, 3].map(|l| {
            let uv = quad.grad2(l, 0);
            Footprint {
                uv: uv.value,
                duv_dx: uv.ddx,
                duv_dy: uv.ddy,
            }
        });
        let samples = sampler::sample_quad(&self.texture, &self.sampler, &footprints, quad.mask);
        for l in quad.lanes() {
            quad.add_texels(l, samples[l].texels);
            out[l] = samples[l].color;
        }
        out
    }
}

/// `pipeline`: random geometry (clip-space positions and uvs of any value: NaN, infinities,
/// huge), a random texture and sampler (every [`Filter`] preset, LOD bias and clamps,
/// anisotropy, address modes, LOD formula; samplers that fail
/// [`SamplerDescriptor::validate`] stop there, as `Scene::frame` does), quad or analytic
/// derivatives, drawn into at most 64x64 pixels with at most 4 samples each.
pub fn pipeline(data: &[u8]) {
    let mut b = Bytes { data };
    let settings = RenderSettings {
        width: b.u8() as u32 % 64 + 1,
        height: b.u8() as u32 % 64 + 1,
        samples_per_pixel: b.u8() as u32 % 4 + 1,
        pixel_filter: b.pick(&[PixelFilter::Box, PixelFilter::Tent, PixelFilter::Gaussian]),
        derivatives: b.pick(&[Derivatives::Quad, Derivatives::Analytic]),
        seed: b.u32() as u64,
    };
    let Ok(mut frame) = Frame::new(settings) else {
        return;
    };
    frame.clear(Vec4::new(b.f32(), b.f32(), b.f32(), b.f32()));
    for _ in 0..b.u8() % 2 + 1 {
        let sampler = sampler_of(&mut b);
        if sampler.validate().is_err() {
            return;
        }
        let Some(texture) = texture_of(&mut b) else {
            return;
        };
        let lookup = match b.u8() % 4 {
            0 => Lookup::Sample,
            1 => Lookup::Quad,
            2 => Lookup::Grad(b.f32()),
            _ => Lookup::Level(b.f32()),
        };
        let vertices = b.u8() as usize % 12 + 3;
        let positions: Vec<f32> = (0..vertices * 4).map(|_| b.f32()).collect();
        let uvs: Vec<f32> = (0..vertices * 2).map(|_| b.f32()).collect();
        let triangles = (0..b.u8() % 8 + 1)
            .map(|_| [0; 3].map(|_| b.u8() as u32 % vertices as u32))
            .collect();
        let mut mesh = Mesh::new();
        if mesh.set_attribute(0, 4, positions).is_err() || mesh.set_attribute(1, 2, uvs).is_err() {
            return;
        }
        mesh.set_indices(triangles);
        let state = DrawState {
            depth_test: b.bool(),
            depth_func: b.pick(&[DepthFunc::Less, DepthFunc::LessEqual, DepthFunc::Always]),
            cull: b.pick(&[CullMode::None, CullMode::Back, CullMode::Front]),
        };
        let program = Textured {
            texture,
            sampler,
            lookup,
        };
        if frame
            .draw(Arc::new(mesh), Arc::new(program), state)
            .is_err()
        {
            return;
        }
    }
    let _ = frame.render();
}
