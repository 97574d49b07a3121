//! Per-level helpers: address modes, texel fetch, nearest and bilinear within one level
//! (the scalar path that `simd`'s four- and eight-lane bilinear lookups are tested against).

use glam::{Vec2, Vec4};

use super::descriptor::{AddressMode, FilterMode, SamplerDescriptor};
use super::format::{with_format, TexelRead};
use crate::texture::{Level, Texture};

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
        AddressMode::Repeat => Some(wrap(i, n)),
        AddressMode::MirrorRepeat => {
            // Period 2n: copies alternate forward and mirrored, so -1 reads 0 (Vulkan's
            // mirror(i) = i for i >= 0, -(1 + i) otherwise, applied per period).
            let t = if pow2 {
                i & (2 * n - 1)
            } else {
                wrap(i, 2 * n)
            };
            Some(if t >= n { 2 * n - 1 - t } else { t })
        }
        AddressMode::ClampToEdge => Some(i.clamp(0, n - 1)),
        AddressMode::ClampToBorder => (0..n).contains(&i).then_some(i),
    }
}

/// Texel coordinates `i` and `i + 1` wrapped by `mode` along a side of `n` texels, for
/// `i` within the clamped range (|i| <= 2^30, so `i + 1` does not overflow). Repeat finds
/// the second from the first (a remainder by a size that is not a power of two is a
/// division: two fewer a lookup made the real mesh's trilinear frame, on its 768-texel
/// wood, 10 % faster).
#[inline(always)]
fn wrap_pair(i: i32, n: i32, mode: AddressMode) -> [Option<i32>; 2] {
    if mode == AddressMode::Repeat && n & (n - 1) != 0 {
        let first = wrap(i, n);
        let second = if first + 1 == n { 0 } else { first + 1 };
        return [Some(first), Some(second)];
    }
    [
        wrap_coordinate(i, n, mode),
        wrap_coordinate(i.saturating_add(1), n, mode),
    ]
}

/// `i.rem_euclid(n)` for n > 0 (a level's side, or twice it), inline: the library's
/// `rem_euclid` was left out of line, compiled without the v3 features ([`crate::cpu`]),
/// 15 % of a frame of a 768-texel texture.
///
/// The `idiv` here was about 7 % of that frame (perf). A multiply by the f64 reciprocal with
/// one correction step is exact for every i32, but computed per call (`1.0 / n`, then two
/// conversions) it made the frame 7 % slower (8 interleaved pairs); for four lanes at once
/// it pays (`simd::rem4`, which the quad lookups use).
#[inline(always)]
pub(super) fn wrap(i: i32, n: i32) -> i32 {
    debug_assert!(n > 0);
    let r = i % n;
    if r < 0 {
        r + n
    } else {
        r
    }
}

/// The linear texel (ix, iy) of level `level`, with the sampler's address modes applied.
#[inline(always)]
pub fn fetch(
    texture: &Texture,
    level: usize,
    sampler: &SamplerDescriptor,
    ix: i32,
    iy: i32,
) -> Vec4 {
    with_format!(texture, f => f.finish(fetch_raw(texture.level(level), f, sampler, ix, iy)))
}

/// [`fetch`] in the format's raw units.
#[inline(always)]
pub(super) fn fetch_raw<F: TexelRead>(
    l: &Level,
    f: F,
    sampler: &SamplerDescriptor,
    ix: i32,
    iy: i32,
) -> Vec4 {
    let x = wrap_coordinate(ix, l.width() as i32, sampler.address_mode_u);
    let y = wrap_coordinate(iy, l.height() as i32, sampler.address_mode_v);
    match (x, y) {
        // SAFETY: wrapped coordinates lie in [0, width) x [0, height).
        (Some(x), Some(y)) => unsafe { f.load(l, y as usize * l.width() as usize + x as usize) },
        _ => f.raw(Vec4::from_array(sampler.border_color)),
    }
}

/// Float to integer texel coordinate for any address mode: floor(x), clamped to +-2^30
/// first so that huge coordinates keep their side (ClampToEdge at u = 1e10 reads the last
/// texel); NaN maps to i32::MIN.
#[inline(always)]
fn floor_i32(x: f32) -> i32 {
    to_i32(clamp_coordinate(x.floor()))
}

/// +-2^30: far beyond any texture (sides are at most 2^31 texels / 1) and inside i32 with
/// room for the +1 of a bilinear footprint. NaN stays NaN.
#[inline(always)]
pub(super) fn clamp_coordinate(x: f32) -> f32 {
    const LIMIT: f32 = (1u32 << 30) as f32;
    x.clamp(-LIMIT, LIMIT)
}

/// `x` (already integral) to i32, out of range and NaN to i32::MIN (one `cvttss2si`, the
/// instruction's own "integer indefinite"; Rust's saturating `as` costs a compare-and-select
/// sequence per conversion).
#[inline(always)]
fn to_i32(x: f32) -> i32 {
    #[cfg(target_arch = "x86_64")]
    {
        use std::arch::x86_64::{_mm_cvttss_si32, _mm_set_ss};
        // SAFETY: SSE is part of the x86_64 baseline.
        unsafe { _mm_cvttss_si32(_mm_set_ss(x)) }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        if x.is_nan() || !(-2147483648.0..2147483648.0).contains(&x) {
            i32::MIN
        } else {
            x as i32
        }
    }
}

/// Filters one level at uv with `mode`; returns the raw colour and the texels fetched.
#[inline(always)]
pub(super) fn filter<F: TexelRead>(
    l: &Level,
    f: F,
    sampler: &SamplerDescriptor,
    mode: FilterMode,
    uv: Vec2,
) -> (Vec4, u32) {
    let x = uv.x * l.width() as f32;
    let y = uv.y * l.height() as f32;
    match mode {
        FilterMode::Nearest => (fetch_raw(l, f, sampler, floor_i32(x), floor_i32(y)), 1),
        FilterMode::Linear => (bilinear(l, f, sampler, x - 0.5, y - 0.5), 4),
    }
}

/// Bilinear interpolation with texel centres at integer coordinates (x, y already shifted
/// by -1/2): the lecture's lerp(t, lerp(s, f00, f10), lerp(s, f01, f11)), raw units.
#[inline(always)]
pub(super) fn bilinear<F: TexelRead>(
    l: &Level,
    f: F,
    sampler: &SamplerDescriptor,
    x: f32,
    y: f32,
) -> Vec4 {
    let (x0, y0) = (x.floor(), y.floor());
    let (s, t) = (x - x0, y - y0);
    let (ix, iy) = (to_i32(x0), to_i32(y0));
    let (w, h) = (l.width() as i32, l.height() as i32);
    let (mu, mv) = (sampler.address_mode_u, sampler.address_mode_v);
    if mu == AddressMode::Repeat
        && mv == AddressMode::Repeat
        && w & (w - 1) == 0
        && h & (h - 1) == 0
    {
        // The common case, branch-free: power-of-two sides repeat with a mask.
        let (xa, xb) = (
            (ix & (w - 1)) as usize,
            (ix.wrapping_add(1) & (w - 1)) as usize,
        );
        let (ra, rb) = (
            (iy & (h - 1)) as usize * w as usize,
            (iy.wrapping_add(1) & (h - 1)) as usize * w as usize,
        );
        // SAFETY: masked coordinates lie in [0, w) x [0, h).
        let (f00, f10, f01, f11) = unsafe {
            (
                f.load(l, ra + xa),
                f.load(l, ra + xb),
                f.load(l, rb + xa),
                f.load(l, rb + xb),
            )
        };
        return f00.lerp(f10, s).lerp(f01.lerp(f11, s), t);
    }
    // Any other mode: huge coordinates keep their side (see `floor_i32`).
    let (ix, iy) = (to_i32(clamp_coordinate(x0)), to_i32(clamp_coordinate(y0)));
    // Wrap each coordinate once, not once per texel.
    let (xs, ys) = (wrap_pair(ix, w, mu), wrap_pair(iy, h, mv));
    let border = f.raw(Vec4::from_array(sampler.border_color));
    let texel = |x: Option<i32>, y: Option<i32>| match (x, y) {
        // SAFETY: wrapped coordinates lie in [0, w) x [0, h).
        (Some(x), Some(y)) => unsafe { f.load(l, y as usize * w as usize + x as usize) },
        _ => border,
    };
    let f00 = texel(xs[0], ys[0]);
    let f10 = texel(xs[1], ys[0]);
    let f01 = texel(xs[0], ys[1]);
    let f11 = texel(xs[1], ys[1]);
    f00.lerp(f10, s).lerp(f01.lerp(f11, s), t)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wrapped_pairs_are_two_wrapped_coordinates() {
        let modes = [
            AddressMode::Repeat,
            AddressMode::MirrorRepeat,
            AddressMode::ClampToEdge,
            AddressMode::ClampToBorder,
        ];
        for mode in modes {
            for n in [1, 2, 3, 5, 768, 1000, 1 << 14] {
                let ends = [-(1 << 30), -(1 << 30) + 1, (1 << 30) - 1, 1 << 30];
                for i in (-2500..2500).chain(ends) {
                    let expected = [wrap_coordinate(i, n, mode), wrap_coordinate(i + 1, n, mode)];
                    assert_eq!(wrap_pair(i, n, mode), expected, "{i} in {n}, {mode:?}");
                }
            }
        }
    }

    #[test]
    fn wrap_is_rem_euclid() {
        for n in [1, 2, 3, 5, 768, 1000, 1 << 14, 2 * 16384] {
            for i in (-3000..3000).chain([i32::MIN, i32::MIN + 1, i32::MAX, i32::MAX - 1]) {
                assert_eq!(super::wrap(i, n), i.rem_euclid(n), "{i} mod {n}");
            }
        }
    }
}
