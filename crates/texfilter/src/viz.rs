//! The lecture's visualizations: colours for mip levels (discrete and continuous) and heat
//! maps (texels fetched per pixel, error against the reference).

use glam::Vec4;

use crate::color::srgb_to_linear;

/// One distinct colour per level, as on the lecture's slides (level 0 first); the palette
/// repeats after its last entry. Returned in linear light.
const LEVEL_PALETTE: [[u8; 3]; 12] = [
    [230, 25, 75],   // 0 red
    [245, 130, 48],  // 1 orange
    [255, 225, 25],  // 2 yellow
    [60, 180, 75],   // 3 green
    [70, 240, 240],  // 4 cyan
    [0, 130, 200],   // 5 blue
    [145, 30, 180],  // 6 purple
    [240, 50, 230],  // 7 magenta
    [128, 128, 128], // 8 grey
    [255, 255, 255], // 9 white
    [170, 110, 40],  // 10 brown
    [0, 0, 0],       // 11 black
];

/// The colour of mip level `level` (linear RGBA).
#[inline(always)]
pub fn level_color(level: usize) -> Vec4 {
    let c = LEVEL_PALETTE[level % LEVEL_PALETTE.len()];
    Vec4::new(
        srgb_to_linear(c[0] as f32 / 255.0),
        srgb_to_linear(c[1] as f32 / 255.0),
        srgb_to_linear(c[2] as f32 / 255.0),
        1.0,
    )
}

/// The continuous level `lod` as a blend of the colours of floor(lod) and floor(lod)+1.
#[inline(always)]
pub fn level_color_continuous(lod: f32) -> Vec4 {
    let lod = lod.max(0.0);
    let lo = lod.floor();
    level_color(lo as usize).lerp(level_color(lo as usize + 1), lod - lo)
}

/// A perceptually ordered heat-map colour (dark blue to yellow, "viridis"-like) for
/// `t` in [0, 1], as 8-bit sRGB.
pub fn heat_color(t: f32) -> [u8; 3] {
    const STOPS: [[f32; 3]; 6] = [
        [68.0, 1.0, 84.0],
        [65.0, 68.0, 135.0],
        [42.0, 120.0, 142.0],
        [34.0, 168.0, 132.0],
        [122.0, 209.0, 81.0],
        [253.0, 231.0, 37.0],
    ];
    let t = if t.is_nan() { 0.0 } else { t.clamp(0.0, 1.0) };
    let x = t * (STOPS.len() - 1) as f32;
    let i = (x.floor() as usize).min(STOPS.len() - 2);
    let f = x - i as f32;
    std::array::from_fn(|c| (STOPS[i][c] + (STOPS[i + 1][c] - STOPS[i][c]) * f).round() as u8)
}

/// A heat map of `values` (row-major, `width` x `height`) scaled so `max` is the top colour.
pub fn heat_map(values: &[f32], width: u32, height: u32, max: f32) -> image::RgbaImage {
    let scale = if max > 0.0 { 1.0 / max } else { 0.0 };
    image::RgbaImage::from_fn(width, height, |x, y| {
        let v = values[(y * width + x) as usize];
        let [r, g, b] = heat_color(v * scale);
        image::Rgba([r, g, b, 255])
    })
}

/// The texture's mip pyramid as one picture, the lecture's way: level 0 at the left, each
/// next level half the size to its right, bottoms aligned, on white; encoded in `space`.
/// The picture is as high as level 0 and as wide as all levels side by side (about twice
/// level 0).
///
/// ```
/// use texfilter::texture::Texture;
/// let tex = Texture::checker_default(); // 512 x 512, 10 levels
/// let img = texfilter::viz::pyramid_image(&tex, texfilter::color::ColorSpace::Srgb);
/// assert_eq!(img.dimensions(), (512 + 256 + 128 + 64 + 32 + 16 + 8 + 4 + 2 + 1, 512));
/// ```
pub fn pyramid_image(
    texture: &crate::texture::Texture,
    space: crate::color::ColorSpace,
) -> image::RgbaImage {
    let levels: Vec<_> = (0..texture.level_count())
        .map(|i| texture.level(i))
        .collect();
    let width = levels.iter().map(|l| l.width()).sum();
    let height = levels[0].height();
    let mut img = image::RgbaImage::from_pixel(width, height, image::Rgba([255; 4]));
    let mut x0 = 0;
    for l in levels {
        let top = height - l.height();
        for y in 0..l.height() {
            for x in 0..l.width() {
                let c = l.texel(x, y);
                let px = [c.x, c.y, c.z].map(|v| crate::color::encode_u8(v, space));
                let a = crate::color::encode_u8(c.w, crate::color::ColorSpace::Linear);
                img.put_pixel(x0 + x, top + y, image::Rgba([px[0], px[1], px[2], a]));
            }
        }
        x0 += l.width();
    }
    img
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn level_colours_are_distinct() {
        for a in 0..LEVEL_PALETTE.len() {
            for b in 0..a {
                assert_ne!(level_color(a), level_color(b));
            }
        }
    }

    #[test]
    fn continuous_levels_blend_neighbours() {
        assert_eq!(level_color_continuous(2.0), level_color(2));
        let mid = level_color_continuous(2.5);
        let expect = (level_color(2) + level_color(3)) * 0.5;
        assert!((mid - expect).abs().max_element() < 1e-6);
    }

    #[test]
    fn heat_map_ends() {
        assert_eq!(heat_color(0.0), [68, 1, 84]);
        assert_eq!(heat_color(1.0), [253, 231, 37]);
    }
}

#[cfg(test)]
mod pyramid_tests {
    use super::*;
    use crate::color::ColorSpace;
    use crate::texture::{DownsampleFilter, Level, Texture};

    #[test]
    fn the_pyramid_picture_holds_every_level_bottom_aligned() {
        // A 4x2 float texture: levels 4x2, 2x1, 1x1 side by side, 7 wide, 2 high.
        let texels = (0..8)
            .map(|i| Vec4::new(i as f32 / 8.0, 0.5, 1.0, 1.0))
            .collect();
        let t = Texture::from_level(
            Level::new(4, 2, texels).unwrap(),
            ColorSpace::Linear,
            DownsampleFilter::Box,
        );
        let img = pyramid_image(&t, ColorSpace::Linear);
        assert_eq!(img.dimensions(), (7, 2));
        let byte = |v: f32| crate::color::encode_u8(v, ColorSpace::Linear);
        for k in 0..3 {
            let l = t.level(k);
            let x0: u32 = (0..k).map(|j| t.level(j).width()).sum();
            for y in 0..l.height() {
                for x in 0..l.width() {
                    let c = l.texel(x, y);
                    let p = img.get_pixel(x0 + x, 2 - l.height() + y).0;
                    assert_eq!(p, [byte(c.x), byte(c.y), byte(c.z), 255], "level {k}");
                }
            }
        }
        // Above the smaller levels: white.
        assert_eq!(img.get_pixel(4, 0).0, [255; 4]);
    }
}
