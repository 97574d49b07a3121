//! `render -o *.exr`: the float image as rendered, in OpenEXR (32-bit float RGBA).
//!
//! The bytes are a function of the floats alone: run-length compression (lossless) of scan
//! lines written in increasing order by one thread (the `exr` crate without its `rayon`
//! feature: in parallel, or with an unspecified line order, it writes blocks in the order
//! they finish). So two renders' files are the same bytes exactly when their float images
//! are the same bits, for the same `exr` version: what bench/bitcheck.py compares between
//! builds, which an 8-bit PNG (256 values a channel) cannot show.

use std::path::Path;

use exr::prelude::{
    Blocks, Compression, Encoding, Image, LineOrder, SpecificChannels, Vec2, WritableImage,
};
use glam::Vec4;

/// How every file is encoded (see the module's doc).
const ENCODING: Encoding = Encoding {
    compression: Compression::RLE,
    blocks: Blocks::ScanLines,
    line_order: LineOrder::Increasing,
};

/// Whether `path` names an OpenEXR file: its name ends in `.exr`, any case (`.exr` alone
/// too, which `Path::extension` does not see).
pub fn is_exr(path: &Path) -> bool {
    // By bytes: a name's last four bytes need not end a character ("€€"), and need not be
    // UTF-8 at all.
    path.file_name()
        .map(|n| n.as_encoded_bytes())
        .is_some_and(|n| n.len() >= 4 && n[n.len() - 4..].eq_ignore_ascii_case(b".exr"))
}

/// Writes `width * height` linear RGBA pixels (row-major, row 0 at the top) to `path`,
/// atomically (a temporary file renamed when complete: no half-written file on failure).
pub fn save_exr(width: u32, height: u32, pixels: &[Vec4], path: &Path) -> anyhow::Result<()> {
    let (w, h) = (width as usize, height as usize);
    anyhow::ensure!(pixels.len() == w * h, "{} pixels for {w}x{h}", pixels.len());
    let channels = SpecificChannels::rgba(|Vec2(x, y): Vec2<usize>| {
        let p = pixels[y * w + x];
        (p.x, p.y, p.z, p.w)
    });
    let mut bytes = std::io::Cursor::new(Vec::new());
    Image::from_encoded_channels((w, h), ENCODING, channels)
        .write()
        .non_parallel()
        .to_buffered(&mut bytes)
        .map_err(|e| texfilter::Error::file(path, format!("cannot encode OpenEXR: {e}")))?;
    texfilter::framebuffer::write_atomic(path, bytes.get_ref())?;
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exr_names_are_found_by_their_end() {
        for (name, exr) in [
            ("a.exr", true),
            ("dir/b.EXR", true),
            (".exr", true),
            ("c.exr.png", false),
            ("exr", false),
            ("d.png", false),
            ("\u{20ac}\u{20ac}", false),
            ("\u{20ac}.exr", true),
        ] {
            assert_eq!(is_exr(Path::new(name)), exr, "{name}");
        }
    }

    /// The same floats give the same bytes, over many blocks of scan lines (the tests of
    /// `render -o *.exr` are single-block sizes), and the file reads back bit for bit.
    #[test]
    fn same_floats_same_bytes_and_read_back_exactly() {
        let (w, h) = (300u32, 257u32);
        let pixels: Vec<Vec4> = (0..w * h)
            .map(|i| {
                let f = (i as f32 * 0.618_034).fract();
                Vec4::new(f, 1.0 / (i as f32 + 1.0), (i % 7) as f32, 1.0)
            })
            .collect();
        let dir = std::env::temp_dir();
        let paths =
            ["a", "b"].map(|k| dir.join(format!("texfilter-exr-{}-{k}.exr", std::process::id())));
        for p in &paths {
            save_exr(w, h, &pixels, p).unwrap();
        }
        let bytes = paths.each_ref().map(|p| std::fs::read(p).unwrap());
        assert!(
            bytes[0] == bytes[1],
            "two encodings of the same floats differ"
        );
        let image = exr::prelude::read_first_rgba_layer_from_file(
            &paths[0],
            |size, _| {
                (
                    size.width(),
                    vec![[0.0f32; 4]; size.width() * size.height()],
                )
            },
            |(width, out): &mut (usize, Vec<[f32; 4]>), pos, (r, g, b, a): (f32, f32, f32, f32)| {
                out[pos.y() * *width + pos.x()] = [r, g, b, a];
            },
        )
        .unwrap();
        let (_, read) = &image.layer_data.channel_data.pixels;
        assert_eq!(read.len(), pixels.len());
        for (got, want) in read.iter().zip(&pixels) {
            assert_eq!(got.map(f32::to_bits), want.to_array().map(f32::to_bits));
        }
        // A different last bit anywhere is a different file.
        let mut changed = pixels.clone();
        changed[w as usize * 200 + 17].x =
            f32::from_bits(changed[w as usize * 200 + 17].x.to_bits() ^ 1);
        save_exr(w, h, &changed, &paths[1]).unwrap();
        assert!(std::fs::read(&paths[1]).unwrap() != bytes[0]);
        for p in &paths {
            std::fs::remove_file(p).unwrap();
        }
    }
}
