//! Unit tests of the filters against values worked out by hand, properties that every
//! filter must have, and the bit-for-bit comparisons of each vectorized path with its
//! scalar reference. One file per family (`tests/isotropic.rs`, `tests/anisotropic.rs`,
//! `tests/ewa.rs`), the properties of every filter (`tests/properties.rs`) and the quad and
//! SIMD paths against the single lookups (`tests/quad.rs`); this file holds the textures
//! and footprints they share.

use glam::{Vec2, Vec4};

use crate::color::ColorSpace;
use crate::sampler::{sample, AddressMode, FilterMode, Footprint, MipmapFilter, SamplerDescriptor};
use crate::texture::{DownsampleFilter, Level, Texture};

mod anisotropic;
mod ewa;
mod feline;
mod isotropic;
mod mip_level;
mod properties;
mod quad;

/// Every address mode, for tests that run each.
pub(super) const ADDRESS_MODES: [AddressMode; 4] = [
    AddressMode::Repeat,
    AddressMode::MirrorRepeat,
    AddressMode::ClampToEdge,
    AddressMode::ClampToBorder,
];

/// A lookup's colour, texel count and lod as bits, for comparing two paths bit for bit.
pub(super) fn sample_bits(s: crate::sampler::Sample) -> ([u32; 4], u32, u32) {
    (
        s.color.to_array().map(f32::to_bits),
        s.texels,
        s.lod.to_bits(),
    )
}

/// A linear texture from a function of the texel coordinates.
pub(super) fn texture_from_fn(w: u32, h: u32, f: impl Fn(u32, u32) -> f32) -> Texture {
    let texels = (0..h)
        .flat_map(|y| (0..w).map(move |x| (x, y)))
        .map(|(x, y)| Vec4::new(f(x, y), 0.0, 0.0, 1.0))
        .collect();
    Texture::from_level(
        Level::new(w, h, texels).unwrap(),
        ColorSpace::Linear,
        DownsampleFilter::Box,
    )
}

/// An 8-bit texture in `space` from RGBA8 pixels, box pyramid.
pub(super) fn rgba8_texture(w: u32, h: u32, pixels: Vec<[u8; 4]>, space: ColorSpace) -> Texture {
    Texture::from_level(
        Level::from_rgba8(w, h, pixels, space).unwrap(),
        space,
        DownsampleFilter::Box,
    )
}

/// `n` pseudo-random RGBA8 pixels: pixel i holds the bytes of i * `multiplier`.
pub(super) fn hashed_pixels(n: u32, multiplier: u32) -> Vec<[u8; 4]> {
    (0..n)
        .map(|i| i.wrapping_mul(multiplier).to_le_bytes())
        .collect()
}

/// Texels 0, 1, 2, 3 along one row: values are the texel index.
pub(super) fn ramp4() -> Texture {
    texture_from_fn(4, 1, |x, _| x as f32)
}

pub(super) fn sampler_with(mode: AddressMode, filter: FilterMode) -> SamplerDescriptor {
    SamplerDescriptor {
        address_mode_u: mode,
        address_mode_v: mode,
        mag_filter: filter,
        min_filter: filter,
        mipmap_filter: MipmapFilter::None,
        border_color: [9.0, 9.0, 9.0, 9.0],
        ..SamplerDescriptor::default()
    }
}

/// A footprint at `uv` that magnifies (no derivatives).
pub(super) fn at(u: f32) -> Footprint {
    Footprint {
        uv: Vec2::new(u, 0.5),
        ..Footprint::default()
    }
}

pub(super) fn red(tex: &Texture, s: &SamplerDescriptor, u: f32) -> f32 {
    sample(tex, s, &at(u)).color.x
}

pub(super) fn isotropic_footprint(uv: Vec2, texels: f32, size: f32) -> Footprint {
    Footprint {
        uv,
        duv_dx: Vec2::new(texels / size, 0.0),
        duv_dy: Vec2::new(0.0, texels / size),
    }
}

/// Footprints of every kind: magnified, isotropic, anisotropic at many angles and ratios.
pub(super) fn footprints() -> Vec<Footprint> {
    let mut out = Vec::new();
    for (i, angle) in (0..12).map(|i| i as f32 * 0.37).enumerate() {
        for ratio in [1.0f32, 1.7, 4.0, 9.0, 30.0] {
            for minor in [0.3f32, 1.0, 3.0, 12.0] {
                let (s, c) = angle.sin_cos();
                let dx = Vec2::new(c, s) * minor * ratio / 512.0;
                let dy = Vec2::new(-s, c) * minor / 512.0;
                // Offsets keep the points off texel boundaries, where uv + integer rounds differently.
                let uv = Vec2::new(0.1123 + 0.07 * i as f32, 0.8929 - 0.05 * i as f32);
                out.push(Footprint {
                    uv,
                    duv_dx: dx,
                    duv_dy: dy,
                });
                out.push(Footprint {
                    uv,
                    duv_dx: dy,
                    duv_dy: dx,
                });
            }
        }
    }
    out
}

/// A pseudo-random footprint: uv anywhere (also outside [0, 1]), derivatives from 1/64 to
/// 64 texels of a 64-texel texture in any direction, sometimes degenerate.
pub(super) fn random_footprint(i: u32) -> Footprint {
    let h = |k: u32| {
        let v = i
            .wrapping_mul(2654435761)
            .wrapping_add(k.wrapping_mul(40503))
            .wrapping_mul(2246822519);
        (v >> 8) as f32 / (1u32 << 24) as f32
    };
    let scale = |k: u32| 2f32.powf(h(k) * 12.0 - 6.0) / 64.0;
    let dir = |k: u32| {
        let a = h(k) * std::f32::consts::TAU;
        Vec2::new(a.cos(), a.sin())
    };
    let mut fp = Footprint {
        uv: Vec2::new(h(1) * 3.0 - 1.0, h(2) * 3.0 - 1.0),
        duv_dx: dir(3) * scale(4),
        duv_dy: dir(5) * scale(6),
    };
    match i % 17 {
        0 => fp.duv_dx = Vec2::ZERO,
        1 => fp.duv_dy = Vec2::ZERO,
        2 => fp.duv_dx = Vec2::new(f32::NAN, 0.0),
        _ => {}
    }
    fp
}

/// The footprints of a real 2x2 quad: lane l at uv + dx * (l & 1) + dy * (l >> 1), all four
/// sharing the derivatives, so their levels of detail are close and often share a level.
pub(super) fn quad_footprints(i: u32) -> [Footprint; 4] {
    let base = random_footprint(i);
    std::array::from_fn(|l| Footprint {
        uv: base.uv + base.duv_dx * (l & 1) as f32 + base.duv_dy * (l >> 1) as f32,
        ..base
    })
}
