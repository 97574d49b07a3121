//! Texel storage: the formats, one level, and a texture with its whole pyramid.

use glam::Vec4;

use super::pyramid::{reduce_rows, sizes_below, DownsampleFilter};
use crate::color::{rgba8_to_linear, ColorSpace};
use crate::{Error, Result};

/// Largest texture side accepted by default (configurable through
/// [`TextureLimits`](super::TextureLimits)).
pub const DEFAULT_MAX_TEXTURE_SIDE: u32 = 16384;

/// How a level stores its texels (the names of wgpu's `TextureFormat`).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[cfg_attr(
    feature = "serde",
    derive(serde::Serialize, serde::Deserialize),
    serde(rename_all = "kebab-case")
)]
pub enum TexelFormat {
    /// 8 bits per channel holding linear values (GL_RGBA8).
    Rgba8Unorm,
    /// 8 bits per channel, colour sRGB-encoded, alpha linear (GL_SRGB8_ALPHA8).
    Rgba8UnormSrgb,
    /// A 32-bit float per channel, linear: exact, 16 bytes a texel.
    Rgba32Float,
}

impl TexelFormat {
    /// The 8-bit format that stores values of `space`.
    pub fn rgba8(space: ColorSpace) -> Self {
        match space {
            ColorSpace::Srgb => TexelFormat::Rgba8UnormSrgb,
            ColorSpace::Linear => TexelFormat::Rgba8Unorm,
        }
    }

    /// Bytes of one texel.
    pub fn bytes_per_texel(self) -> usize {
        match self {
            TexelFormat::Rgba8Unorm | TexelFormat::Rgba8UnormSrgb => 4,
            TexelFormat::Rgba32Float => 16,
        }
    }
}

/// One level of a mip pyramid: a `width` x `height` grid of texels, row 0 at the top of the
/// image (texture coordinate v = 0), stored in its [`TexelFormat`].
#[derive(Clone, Debug)]
pub struct Level {
    width: u32,
    height: u32,
    /// `1 / width` and `1 / height` in f64, for the samplers' remainder wraps of sides that
    /// are not powers of two (`sampler::simd::rem4`; dividing per lookup was 4 divisions
    /// a quad of a trilinear frame of the spider's 768x768 texture).
    inv_size: [f64; 2],
    format: TexelFormat,
    /// The texels of the 8-bit formats (empty otherwise).
    rgba8: Vec<[u8; 4]>,
    /// The texels of [`TexelFormat::Rgba32Float`] (empty otherwise).
    float: Vec<Vec4>,
}

impl Level {
    /// A float level from row-major linear texels. Errors if the sizes disagree or a side
    /// is zero.
    pub fn new(width: u32, height: u32, texels: Vec<Vec4>) -> Result<Self> {
        check_texel_count(width, height, texels.len())?;
        Ok(Level {
            width,
            height,
            inv_size: [1.0 / width as f64, 1.0 / height as f64],
            format: TexelFormat::Rgba32Float,
            rgba8: Vec::new(),
            float: texels,
        })
    }

    /// An 8-bit level from row-major RGBA8 values, read as `space` says (sRGB colour and
    /// linear alpha, or all linear).
    ///
    /// ```
    /// use texfilter::color::ColorSpace;
    /// use texfilter::texture::{Level, TexelFormat};
    /// let l = Level::from_rgba8(1, 1, vec![[188, 0, 255, 51]], ColorSpace::Srgb).unwrap();
    /// assert_eq!(l.format(), TexelFormat::Rgba8UnormSrgb);
    /// let t = l.texel(0, 0);
    /// assert!((t.x - 0.5).abs() < 0.005 && t.z == 1.0 && t.w == 0.2);
    /// ```
    pub fn from_rgba8(
        width: u32,
        height: u32,
        texels: Vec<[u8; 4]>,
        space: ColorSpace,
    ) -> Result<Self> {
        check_texel_count(width, height, texels.len())?;
        Ok(Level {
            width,
            height,
            inv_size: [1.0 / width as f64, 1.0 / height as f64],
            format: TexelFormat::rgba8(space),
            rgba8: texels,
            float: Vec::new(),
        })
    }

    /// Width in texels.
    #[inline(always)]
    pub fn width(&self) -> u32 {
        self.width
    }

    /// Height in texels.
    #[inline(always)]
    pub fn height(&self) -> u32 {
        self.height
    }

    /// `1 / width` and `1 / height`, rounded to f64.
    #[inline(always)]
    pub(crate) fn inv_size(&self) -> [f64; 2] {
        self.inv_size
    }

    /// How the texels are stored.
    #[inline(always)]
    pub fn format(&self) -> TexelFormat {
        self.format
    }

    /// The linear texel at (x, y); both must be in range.
    #[inline(always)]
    pub fn texel(&self, x: u32, y: u32) -> Vec4 {
        debug_assert!(x < self.width && y < self.height);
        let i = y as usize * self.width as usize + x as usize;
        match self.format {
            TexelFormat::Rgba32Float => self.float[i],
            TexelFormat::Rgba8Unorm => rgba8_to_linear(self.rgba8[i], ColorSpace::Linear),
            TexelFormat::Rgba8UnormSrgb => rgba8_to_linear(self.rgba8[i], ColorSpace::Srgb),
        }
    }

    /// All texels as linear RGBA, row-major (a decoded copy for the 8-bit formats).
    pub fn texels(&self) -> Vec<Vec4> {
        match self.format {
            TexelFormat::Rgba32Float => self.float.clone(),
            _ => (0..self.height)
                .flat_map(|y| (0..self.width).map(move |x| (x, y)))
                .map(|(x, y)| self.texel(x, y))
                .collect(),
        }
    }

    /// The stored 8-bit texels, row-major (empty for float levels): the samplers' fast path.
    #[inline(always)]
    pub(crate) fn rgba8_texels(&self) -> &[[u8; 4]] {
        &self.rgba8
    }

    /// The stored float texels, row-major (empty for 8-bit levels).
    #[inline(always)]
    pub(crate) fn float_texels(&self) -> &[Vec4] {
        &self.float
    }

    /// Bytes the texels take.
    pub fn bytes(&self) -> usize {
        self.width as usize * self.height as usize * self.format.bytes_per_texel()
    }

    /// Mean of all texels (in f64 to keep the pyramid's mean checks meaningful).
    pub fn mean(&self) -> [f64; 4] {
        let mut s = [0.0f64; 4];
        for t in self.texels() {
            for (c, v) in s.iter_mut().zip(t.to_array()) {
                *c += v as f64;
            }
        }
        let n = (self.width as usize * self.height as usize) as f64;
        s.map(|c| c / n)
    }
}

fn check_texel_count(width: u32, height: u32, len: usize) -> Result<()> {
    if width == 0 || height == 0 {
        return Err(Error::invalid(format!(
            "texture size {width}x{height}: both sides must be at least 1"
        )));
    }
    if len != width as usize * height as usize {
        return Err(Error::invalid(format!(
            "texture of {width}x{height} needs {} texels, got {len}",
            width as usize * height as usize
        )));
    }
    // The samplers index a level with 32-bit arithmetic in places; 2^31 texels is 8 GiB of
    // RGBA8, far above the default 16384x16384 limit of files.
    if len > MAX_LEVEL_TEXELS {
        return Err(Error::invalid(format!(
            "texture of {width}x{height} has more than 2^31 texels"
        )));
    }
    Ok(())
}

/// Most texels one level may hold.
const MAX_LEVEL_TEXELS: usize = i32::MAX as usize;

/// A texture with its full mip pyramid, level 0 first, down to 1x1.
///
/// ```
/// use texfilter::texture::Texture;
/// let checker = Texture::checker_default();
/// assert_eq!((checker.width(), checker.height()), (512, 512));
/// assert_eq!(checker.level_count(), 10); // 512, 256, ..., 1
/// ```
#[derive(Clone, Debug)]
pub struct Texture {
    levels: Vec<Level>,
    color_space: ColorSpace,
}

impl Texture {
    /// Builds the pyramid of `base` with `filter`; every level is stored in `base`'s
    /// format. For an 8-bit `base` the colour space is the format's (`color_space` is then
    /// ignored); for a float `base` it is `color_space`. Each level is averaged from the exact f32 values of the one above, so
    /// 8-bit levels are rounded once, not once per level.
    pub fn from_level(base: Level, color_space: ColorSpace, filter: DownsampleFilter) -> Self {
        let format = base.format;
        // An 8-bit level's format says how its values decode; the colour space follows it
        // (for float levels, which hold linear values, it only names the output encoding).
        let color_space = match format {
            TexelFormat::Rgba8Unorm => ColorSpace::Linear,
            TexelFormat::Rgba8UnormSrgb => ColorSpace::Srgb,
            TexelFormat::Rgba32Float => color_space,
        };
        // The levels below, made row by row from level 0's exact values (pyramid.rs) and
        // each stored in level 0's format as its rows arrive.
        let mut below: Vec<LevelTexels> = sizes_below(base.width, base.height)
            .into_iter()
            .map(|(w, h)| LevelTexels::new(format, w, h))
            .collect();
        reduce_rows(
            base.width,
            base.height,
            filter,
            |y, row| row.extend((0..base.width).map(|x| base.texel(x, y))),
            |k, row| below[k - 1].extend(row),
        );
        let mut levels = vec![base];
        levels.extend(below.into_iter().map(LevelTexels::finish));
        Texture {
            levels,
            color_space,
        }
    }

    /// A texture from 8-bit RGBA data, stored in the 8-bit format of `color_space`, box
    /// pyramid.
    pub fn from_rgba8(img: &image::RgbaImage, color_space: ColorSpace) -> Result<Self> {
        let texels = img.pixels().map(|p| p.0).collect();
        let base = Level::from_rgba8(img.width(), img.height(), texels, color_space)?;
        Ok(Texture::from_level(
            base,
            color_space,
            DownsampleFilter::Box,
        ))
    }

    /// A checkerboard: `size` x `size` texels, squares of `square` texels, texel (0,0) in
    /// `a`. Colours are 8-bit RGBA in `color_space`.
    pub fn checker(
        size: u32,
        square: u32,
        a: [u8; 4],
        b: [u8; 4],
        color_space: ColorSpace,
    ) -> Result<Self> {
        if size == 0 || square == 0 {
            return Err(Error::invalid(
                "checker size and square size must be at least 1",
            ));
        }
        let img = image::RgbaImage::from_fn(size, size, |x, y| {
            image::Rgba(if ((x / square) + (y / square)) % 2 == 0 {
                a
            } else {
                b
            })
        });
        Texture::from_rgba8(&img, color_space)
    }

    /// The `checker` texture of docs/design.md: 512x512, 8x8-texel black and white squares,
    /// texel (0,0) white, sRGB.
    pub fn checker_default() -> Self {
        Self::checker_default_in(ColorSpace::Srgb)
    }

    /// [`Texture::checker_default`] in the given colour space.
    pub fn checker_default_in(color_space: ColorSpace) -> Self {
        Texture::checker(512, 8, [255; 4], [0, 0, 0, 255], color_space)
            .expect("valid constant parameters")
    }

    /// Level `i` (0 is the full-resolution image).
    #[inline(always)]
    pub fn level(&self, i: usize) -> &Level {
        &self.levels[i]
    }

    /// Number of levels, down to 1x1.
    #[inline(always)]
    pub fn level_count(&self) -> usize {
        self.levels.len()
    }

    /// Width of level 0.
    #[inline(always)]
    pub fn width(&self) -> u32 {
        self.levels[0].width
    }

    /// Height of level 0.
    #[inline(always)]
    pub fn height(&self) -> u32 {
        self.levels[0].height
    }

    /// The colour space of the texture's values: for 8-bit formats how they decode (sRGB
    /// or linear, as the format says); for float textures the space their source was in.
    #[inline(always)]
    pub fn color_space(&self) -> ColorSpace {
        self.color_space
    }

    /// How the texels of every level are stored.
    #[inline(always)]
    pub fn format(&self) -> TexelFormat {
        self.levels[0].format
    }

    /// Bytes held by all levels' texels.
    pub fn bytes(&self) -> usize {
        self.levels.iter().map(Level::bytes).sum()
    }
}

/// A level's texels as the pyramid builder makes them, row by row, stored in the texture's
/// format (8-bit formats round each exact value to nearest, once).
enum LevelTexels {
    Rgba8(u32, u32, Vec<[u8; 4]>, ColorSpace),
    Float(u32, u32, Vec<Vec4>),
}

impl LevelTexels {
    fn new(format: TexelFormat, width: u32, height: u32) -> Self {
        let n = width as usize * height as usize;
        match format {
            TexelFormat::Rgba32Float => LevelTexels::Float(width, height, Vec::with_capacity(n)),
            TexelFormat::Rgba8Unorm => {
                LevelTexels::Rgba8(width, height, Vec::with_capacity(n), ColorSpace::Linear)
            }
            TexelFormat::Rgba8UnormSrgb => {
                LevelTexels::Rgba8(width, height, Vec::with_capacity(n), ColorSpace::Srgb)
            }
        }
    }

    fn extend(&mut self, texels: &[Vec4]) {
        match self {
            LevelTexels::Float(_, _, v) => v.extend_from_slice(texels),
            LevelTexels::Rgba8(_, _, v, space) => v.extend(
                texels
                    .iter()
                    .map(|&t| crate::color::linear_to_rgba8(t, *space)),
            ),
        }
    }

    fn finish(self) -> Level {
        match self {
            LevelTexels::Float(w, h, v) => Level::new(w, h, v),
            LevelTexels::Rgba8(w, h, v, space) => Level::from_rgba8(w, h, v, space),
        }
        .expect("width x height texels by construction")
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::color::linear_to_rgba8;

    fn level_from_fn(w: u32, h: u32, f: impl Fn(u32, u32) -> Vec4) -> Level {
        let texels = (0..h)
            .flat_map(|y| (0..w).map(move |x| (x, y)))
            .map(|(x, y)| f(x, y))
            .collect();
        Level::new(w, h, texels).unwrap()
    }

    fn pseudo_random(x: u32, y: u32) -> Vec4 {
        let h = |k: u32| {
            let v = x
                .wrapping_mul(73856093)
                .wrapping_add(y.wrapping_mul(19349663))
                .wrapping_add(k.wrapping_mul(83492791));
            (v.wrapping_mul(2654435761) >> 8) as f32 / (1u32 << 24) as f32
        };
        Vec4::new(h(1), h(2), h(3), h(4))
    }

    #[test]
    fn mean_is_preserved_on_every_level() {
        for (w, h) in [(8, 8), (5, 3), (1, 7), (640, 480), (7, 1), (33, 17)] {
            let tex = Texture::from_level(
                level_from_fn(w, h, pseudo_random),
                ColorSpace::Linear,
                DownsampleFilter::Box,
            );
            let base = tex.level(0).mean();
            let last = tex.level(tex.level_count() - 1);
            assert_eq!((last.width(), last.height()), (1, 1), "{w}x{h} ends at 1x1");
            for i in 1..tex.level_count() {
                let m = tex.level(i).mean();
                for c in 0..4 {
                    assert!(
                        (m[c] - base[c]).abs() < 1e-5,
                        "{w}x{h} level {i} channel {c}: mean {} vs {}",
                        m[c],
                        base[c]
                    );
                }
            }
        }
    }

    #[test]
    fn eight_bit_levels_keep_the_mean_to_their_rounding() {
        // Levels are averaged from the exact level above and rounded once: each level's
        // mean stays within half an 8-bit step of level 0's (times sRGB's steepest slope,
        // 2.4 linear per encoded unit near white, for sRGB).
        for (space, slope) in [(ColorSpace::Linear, 1.0), (ColorSpace::Srgb, 2.4)] {
            for (w, h) in [(64, 64), (33, 17), (640, 480)] {
                let pixels = (0..w * h)
                    .map(|i: u32| i.wrapping_mul(2654435761).to_le_bytes())
                    .collect();
                let tex = Texture::from_level(
                    Level::from_rgba8(w, h, pixels, space).unwrap(),
                    space,
                    DownsampleFilter::Box,
                );
                let base = tex.level(0).mean();
                for i in 1..tex.level_count() {
                    assert_eq!(tex.level(i).format(), TexelFormat::rgba8(space));
                    let m = tex.level(i).mean();
                    for c in 0..4 {
                        let bound = if c == 3 { 0.5 } else { 0.5 * slope } / 255.0 + 1e-6;
                        assert!(
                            (m[c] - base[c]).abs() <= bound,
                            "{space:?} {w}x{h} level {i} channel {c}: {} vs {}",
                            m[c],
                            base[c]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn eight_bit_levels_are_the_exact_pyramid_rounded_once() {
        // Each 8-bit level is the float pyramid of the decoded level 0, encoded once: not
        // a pyramid of rounded levels (whose errors would compound level after level).
        for space in [ColorSpace::Srgb, ColorSpace::Linear] {
            let pixels = (0..37 * 21u32)
                .map(|i: u32| i.wrapping_mul(2246822519).to_le_bytes())
                .collect();
            let eight = Texture::from_level(
                Level::from_rgba8(37, 21, pixels, space).unwrap(),
                space,
                DownsampleFilter::Box,
            );
            let exact = Texture::from_level(
                Level::new(37, 21, eight.level(0).texels()).unwrap(),
                space,
                DownsampleFilter::Box,
            );
            assert_eq!(eight.level_count(), exact.level_count());
            for i in 1..eight.level_count() {
                let (a, b) = (eight.level(i), exact.level(i));
                for y in 0..a.height() {
                    for x in 0..a.width() {
                        let want = linear_to_rgba8(b.texel(x, y), space);
                        assert_eq!(a.rgba8_texels()[(y * a.width() + x) as usize], want);
                    }
                }
            }
        }
    }

    #[test]
    fn an_rgba8_pyramid_takes_four_thirds_of_level_0() {
        // Issue 5's memory target (<= 1.4x the RGBA8 level 0), on a 2048x2048 checker; the
        // byte count is the sum of the level areas times 4, computed here independently.
        let tex = Texture::checker(2048, 8, [255; 4], [0, 0, 0, 255], ColorSpace::Srgb).unwrap();
        let expected: usize = (0..12).map(|i| (2048usize >> i).pow(2) * 4).sum();
        assert_eq!(tex.level_count(), 12);
        assert_eq!(tex.bytes(), expected);
        let ratio = tex.bytes() as f64 / (2048.0 * 2048.0 * 4.0);
        assert!(ratio <= 1.4 && ratio > 1.33, "{ratio}");
        // Float sources keep 16 bytes a texel.
        let float = Texture::from_level(
            Level::new(4, 4, vec![Vec4::ONE; 16]).unwrap(),
            ColorSpace::Linear,
            DownsampleFilter::Box,
        );
        assert_eq!(float.bytes(), (16 + 4 + 1) * 16);
    }

    #[test]
    fn level_sizes_halve_rounding_down() {
        let tex = Texture::from_level(
            level_from_fn(5, 3, pseudo_random),
            ColorSpace::Linear,
            DownsampleFilter::Box,
        );
        let sizes: Vec<_> = (0..tex.level_count())
            .map(|i| (tex.level(i).width(), tex.level(i).height()))
            .collect();
        assert_eq!(sizes, vec![(5, 3), (2, 1), (1, 1)]);
    }

    #[test]
    fn power_of_two_level_is_plain_2x2_average() {
        let l = level_from_fn(2, 2, |x, y| Vec4::splat((x + 2 * y) as f32));
        let tex = Texture::from_level(l, ColorSpace::Linear, DownsampleFilter::Box);
        assert_eq!(tex.level(1).texel(0, 0), Vec4::splat(1.5));
    }

    #[test]
    fn srgb_checker_averages_to_188_not_128() {
        // A 1-texel black/white checker: level 1 is the linear mean 0.5, which is sRGB 188.
        let tex = Texture::checker(4, 1, [255; 4], [0, 0, 0, 255], ColorSpace::Srgb).unwrap();
        let v = tex.level(1).texel(0, 0);
        assert_eq!(crate::color::encode_u8(v.x, ColorSpace::Srgb), 188);
        let lin = Texture::checker(4, 1, [255; 4], [0, 0, 0, 255], ColorSpace::Linear).unwrap();
        let v = lin.level(1).texel(0, 0);
        assert_eq!(crate::color::encode_u8(v.x, ColorSpace::Linear), 128);
    }

    #[test]
    fn lanczos_keeps_constant_and_stays_close_to_mean() {
        let l = level_from_fn(37, 20, |_, _| Vec4::splat(0.25));
        let tex = Texture::from_level(l, ColorSpace::Linear, DownsampleFilter::Lanczos3);
        for i in 0..tex.level_count() {
            for t in tex.level(i).texels() {
                assert!((t.x - 0.25).abs() < 1e-5);
            }
        }
    }

    #[test]
    fn the_design_checker_is_exact() {
        let tex = Texture::checker_default_in(ColorSpace::Linear);
        let l = tex.level(0);
        assert_eq!(l.texel(0, 0), Vec4::ONE);
        assert_eq!(l.texel(7, 7), Vec4::ONE);
        assert_eq!(l.texel(8, 0), Vec4::new(0.0, 0.0, 0.0, 1.0));
        assert_eq!(l.texel(8, 8), Vec4::ONE);
        assert_eq!(l.texel(511, 0), Vec4::new(0.0, 0.0, 0.0, 1.0));
    }

    #[test]
    fn zero_sized_levels_are_rejected() {
        assert!(Level::new(0, 4, vec![]).is_err());
        assert!(Level::new(2, 2, vec![Vec4::ZERO; 3]).is_err());
    }
}
