//! Per-level helpers: address modes, texel fetch, nearest and bilinear within one level.

use glam::{Vec2, Vec4};

use super::{AddressMode, FilterMode, SamplerDescriptor};
use crate::texture::Texture;

/// Maps an integer texel coordinate onto [0, n) per `mode`; `None` means "outside: read
/// the border colour" (only [`AddressMode::ClampToBorder`]).
///
/// ```
/// use texfilter::sampler::{wrap_coordinate, AddressMode};
/// assert_eq!(wrap_coordinate(-1, 4, AddressMode::Repeat), Some(3));
/// assert_eq!(wrap_coordinate(-1, 4, AddressMode::MirrorRepeat), Some(0));
/// assert_eq!(wrap_coordinate(5, 4, AddressMode::MirrorRepeat), Some(2));
/// assert_eq!(wrap_coordinate(9, 4, AddressMode::ClampToEdge), Some(3));
/// assert_eq!(wrap_coordinate(4, 4, AddressMode::ClampToBorder), None);
/// ```
#[inline(always)]
pub fn wrap_coordinate(i: i32, n: i32, mode: AddressMode) -> Option<i32> {
    // Power-of-two sizes (the common case) wrap with a mask instead of a division.
    let pow2 = n & (n - 1) == 0;
    match mode {
        AddressMode::Repeat if pow2 => Some(i & (n - 1)),
        AddressMode::Repeat => Some(i.rem_euclid(n)),
        AddressMode::MirrorRepeat => {
            // Period 2n: copies alternate forward and mirrored, so -1 reads 0 (Vulkan's
            // mirror(i) = i for i >= 0, -(1 + i) otherwise, applied per period).
            let t = if pow2 {
                i & (2 * n - 1)
            } else {
                i.rem_euclid(2 * n)
            };
            Some(if t >= n { 2 * n - 1 - t } else { t })
        }
        AddressMode::ClampToEdge => Some(i.clamp(0, n - 1)),
        AddressMode::ClampToBorder => (0..n).contains(&i).then_some(i),
    }
}

/// The texel (ix, iy) of level `level`, with the sampler's address modes applied.
#[inline(always)]
pub fn fetch(
    texture: &Texture,
    level: usize,
    sampler: &SamplerDescriptor,
    ix: i32,
    iy: i32,
) -> Vec4 {
    let l = texture.level(level);
    let x = wrap_coordinate(ix, l.width() as i32, sampler.address_mode_u);
    let y = wrap_coordinate(iy, l.height() as i32, sampler.address_mode_v);
    match (x, y) {
        (Some(x), Some(y)) => l.texel(x as u32, y as u32),
        _ => Vec4::from_array(sampler.border_color),
    }
}

/// Float to integer texel coordinate; NaN and huge values saturate instead of panicking.
#[inline(always)]
fn floor_i32(x: f32) -> i32 {
    x.floor() as i32
}

/// Filters one level at uv with `mode`; returns the colour and the texels fetched.
#[inline]
pub fn filter(
    texture: &Texture,
    level: usize,
    sampler: &SamplerDescriptor,
    mode: FilterMode,
    uv: Vec2,
) -> (Vec4, u32) {
    let l = texture.level(level);
    let x = uv.x * l.width() as f32;
    let y = uv.y * l.height() as f32;
    match mode {
        FilterMode::Nearest => (
            fetch(texture, level, sampler, floor_i32(x), floor_i32(y)),
            1,
        ),
        FilterMode::Linear => (bilinear(texture, level, sampler, x - 0.5, y - 0.5), 4),
    }
}

/// Bilinear interpolation with texel centres at integer coordinates (x, y already shifted
/// by -1/2): the lecture's lerp(t, lerp(s, f00, f10), lerp(s, f01, f11)).
#[inline(always)]
pub fn bilinear(
    texture: &Texture,
    level: usize,
    sampler: &SamplerDescriptor,
    x: f32,
    y: f32,
) -> Vec4 {
    let (x0, y0) = (x.floor(), y.floor());
    let (s, t) = (x - x0, y - y0);
    let (ix, iy) = (x0 as i32, y0 as i32);
    let l = texture.level(level);
    let (w, h) = (l.width() as i32, l.height() as i32);
    // Wrap each coordinate once, not once per texel. (Written out: `[_; 2].map` with a
    // closure was not inlined and showed as a call per lookup in the profile.)
    let (mu, mv) = (sampler.address_mode_u, sampler.address_mode_v);
    let xs = [
        wrap_coordinate(ix, w, mu),
        wrap_coordinate(ix.saturating_add(1), w, mu),
    ];
    let ys = [
        wrap_coordinate(iy, h, mv),
        wrap_coordinate(iy.saturating_add(1), h, mv),
    ];
    let border = Vec4::from_array(sampler.border_color);
    let texel = |x: Option<i32>, y: Option<i32>| match (x, y) {
        (Some(x), Some(y)) => l.texel(x as u32, y as u32),
        _ => border,
    };
    let f00 = texel(xs[0], ys[0]);
    let f10 = texel(xs[1], ys[0]);
    let f01 = texel(xs[0], ys[1]);
    let f11 = texel(xs[1], ys[1]);
    f00.lerp(f10, s).lerp(f01.lerp(f11, s), t)
}
