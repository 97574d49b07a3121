//! How the filters read stored texels: one [`TexelRead`] per [`TexelFormat`], chosen once
//! per lookup so the inner loops are compiled for each format without a branch per texel.
//!
//! Filters work in each format's *raw* units and convert to linear once per lookup with
//! [`TexelRead::finish`]: every filter is a weighted sum with weights summing to one, so
//! scaling the sum by 1/255 equals scaling each texel (up to rounding), and 8-bit lookups skip a division
//! per texel. Raw units: 8-bit channels as 0..255 floats, except sRGB colour channels,
//! which must be decoded to linear before they are averaged (the table gives 0..1).

use glam::Vec4;
use wide::{f32x8, i32x8};

use crate::lanes::per_lane;
use crate::texture::{Level, TexelFormat};

/// Reads texels of one format in raw units.
pub(super) trait TexelRead: Copy {
    /// Texel `i` (row-major) of `level`, raw.
    ///
    /// # Safety
    /// `i` must be below `level.width() * level.height()`, and `level` must be stored in
    /// this reader's format (`with_format!` picks the reader from `Texture::format`, and
    /// every level of a texture has the format of its level 0). The callers index with
    /// wrapped coordinates, in range by construction; skipping the bounds check is worth 2
    /// instructions of the ~25 a texel costs.
    unsafe fn load(&self, level: &Level, i: usize) -> Vec4;
    /// Four texels at once in SoA form (`[r, g, b, a]`, lane i from `idx[i]`), raw.
    ///
    /// # Safety
    /// As [`TexelRead::load`], for every index.
    #[inline(always)]
    unsafe fn load4(&self, level: &Level, idx: [u32; 4]) -> [Vec4; 4] {
        // SAFETY: the caller's contract. (Written out: `idx.map` stayed out of line.)
        let t = per_lane!(|k| unsafe { self.load(level, idx[k] as usize) });
        let m = glam::Mat4::from_cols(t[0], t[1], t[2], t[3]).transpose();
        [m.x_axis, m.y_axis, m.z_axis, m.w_axis]
    }
    /// Eight texels at once in SoA form (`[r, g, b, a]`, lane i from `idx[i]`), raw, for
    /// the lanes set in `inside` (all bits set); zero in the others: the EWA walk's lanes.
    ///
    /// # Safety
    /// As [`TexelRead::load`], for every index of a lane in `inside`.
    #[inline(always)]
    unsafe fn load8(&self, level: &Level, idx: [u32; 8], inside: f32x8) -> [f32x8; 4] {
        // SAFETY: the caller's contract.
        soa8(inside, |k| unsafe { self.load(level, idx[k] as usize) })
    }
    /// Raw units to linear (applied to a finished weighted sum).
    fn finish(&self, raw: Vec4) -> Vec4;
    /// Linear to raw units (the border colour enters the sums this way).
    fn raw(&self, linear: Vec4) -> Vec4;
    /// How an RGBA8 word becomes raw channels, for the kernels that read the words
    /// themselves (the AVX2 EWA walk); `None` for formats that are not 8-bit.
    ///
    /// A promise the unsafe kernels rely on: `Some` only from the readers of
    /// [`TexelFormat::Rgba8Unorm`] and [`TexelFormat::Rgba8UnormSrgb`], whose levels store
    /// one four-byte word per texel. (Read by the x86-64 walk only.)
    #[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
    #[inline(always)]
    fn rgba8_decode(&self) -> Option<Rgba8Decode> {
        None
    }
}

/// Raw channels of an RGBA8 word ([`TexelRead::rgba8_decode`]): the bytes as 0..255
/// floats, or the colour bytes through an sRGB decode table (alpha as 0..255).
#[derive(Clone, Copy)]
#[cfg_attr(not(target_arch = "x86_64"), allow(dead_code))]
pub(super) enum Rgba8Decode {
    Unorm,
    Srgb(&'static [f32; 256]),
}

/// Eight texels in SoA form (`[r, g, b, a]`): lane k is `texel(k)` for the lanes set in
/// `inside` (all bits set), zero in the others (whose `texel` is not called).
#[inline(always)]
pub(super) fn soa8(inside: f32x8, mut texel: impl FnMut(usize) -> Vec4) -> [f32x8; 4] {
    let bits = inside.move_mask();
    let mut soa = [[0.0f32; 8]; 4];
    for k in (0..8).filter(|k| bits & (1 << k) != 0) {
        let t = texel(k);
        for (c, channel) in soa.iter_mut().enumerate() {
            channel[k] = t[c];
        }
    }
    soa.map(f32x8::from)
}

/// [`TexelFormat::Rgba8Unorm`].
#[derive(Clone, Copy)]
pub(super) struct Unorm8;

/// [`TexelFormat::Rgba8UnormSrgb`], with the decode table at hand.
#[derive(Clone, Copy)]
pub(super) struct Srgb8(&'static [f32; 256]);

/// [`TexelFormat::Rgba32Float`]: raw is linear.
#[derive(Clone, Copy)]
pub(super) struct Float32;

/// Four bytes to four floats 0..255 (in the v3 code the compiler makes it one vpmovzxbd
/// and one vcvtdq2ps).
#[inline(always)]
fn bytes_to_vec4(p: [u8; 4]) -> Vec4 {
    Vec4::new(p[0] as f32, p[1] as f32, p[2] as f32, p[3] as f32)
}

/// Eight RGBA8 words (`r` in the low byte) to four channels of 0..255 floats.
#[inline(always)]
fn words_to_soa(words: [u32; 8]) -> [f32x8; 4] {
    let w = i32x8::from(words.map(|p| p as i32));
    let byte = i32x8::splat(255);
    [
        f32x8::from_i32x8(w & byte),
        f32x8::from_i32x8((w >> 8) & byte),
        f32x8::from_i32x8((w >> 16) & byte),
        f32x8::from_i32x8((w >> 24) & byte),
    ]
}

/// The RGBA8 words at `idx` of an 8-bit level, for the lanes set in `inside`; zero in
/// the others.
///
/// # Safety
/// Every index of a lane in `inside` below the level's texel count.
#[inline(always)]
unsafe fn load_words8(level: &Level, idx: [u32; 8], inside: f32x8) -> [u32; 8] {
    let texels = level.rgba8_texels();
    // (Scalar loads: where the CPU has AVX2 the EWA walk over 8-bit levels is
    // `ewa/walk_avx2.rs`, which reads its own words.)
    let bits = inside.move_mask();
    std::array::from_fn(|k| {
        if bits & (1 << k) == 0 {
            return 0;
        }
        debug_assert!((idx[k] as usize) < texels.len());
        // SAFETY: in range (the caller's contract).
        u32::from_le_bytes(unsafe { *texels.get_unchecked(idx[k] as usize) })
    })
}

impl TexelRead for Unorm8 {
    #[inline(always)]
    unsafe fn load8(&self, level: &Level, idx: [u32; 8], inside: f32x8) -> [f32x8; 4] {
        debug_assert_eq!(level.format(), TexelFormat::Rgba8Unorm);
        // SAFETY: the caller's contract.
        words_to_soa(unsafe { load_words8(level, idx, inside) })
    }
    #[inline(always)]
    unsafe fn load4(&self, level: &Level, idx: [u32; 4]) -> [Vec4; 4] {
        debug_assert_eq!(level.format(), TexelFormat::Rgba8Unorm);
        let texels = level.rgba8_texels();
        debug_assert!(idx.iter().all(|&i| (i as usize) < texels.len()));
        // SAFETY: in range (the caller's contract).
        let p = idx.map(|i| u32::from_le_bytes(unsafe { *texels.get_unchecked(i as usize) }));
        // Channel c of the four texels: byte c of each word.
        per_lane!(|c| {
            let shift = 8 * c as u32;
            Vec4::new(
                ((p[0] >> shift) & 255) as f32,
                ((p[1] >> shift) & 255) as f32,
                ((p[2] >> shift) & 255) as f32,
                ((p[3] >> shift) & 255) as f32,
            )
        })
    }
    #[inline(always)]
    unsafe fn load(&self, level: &Level, i: usize) -> Vec4 {
        debug_assert_eq!(level.format(), TexelFormat::Rgba8Unorm);
        debug_assert!(i < level.rgba8_texels().len());
        // SAFETY: in range (the caller's contract).
        bytes_to_vec4(unsafe { *level.rgba8_texels().get_unchecked(i) })
    }
    #[inline(always)]
    fn finish(&self, raw: Vec4) -> Vec4 {
        raw / 255.0
    }
    #[inline(always)]
    fn raw(&self, linear: Vec4) -> Vec4 {
        linear * 255.0
    }
    #[inline(always)]
    fn rgba8_decode(&self) -> Option<Rgba8Decode> {
        Some(Rgba8Decode::Unorm)
    }
}

impl TexelRead for Srgb8 {
    #[inline(always)]
    unsafe fn load8(&self, level: &Level, idx: [u32; 8], inside: f32x8) -> [f32x8; 4] {
        debug_assert_eq!(level.format(), TexelFormat::Rgba8UnormSrgb);
        // SAFETY: the caller's contract.
        let words = i32x8::from(unsafe { load_words8(level, idx, inside) }.map(|p| p as i32));
        let byte = i32x8::splat(255);
        // The colour channels through the decode table (byte values index it: in range);
        // zero words (the lanes outside) decode to 0.
        // Eight scalar loads, not AVX2's gather: the table is 1 KiB, always in L1, and on
        // the Zen cores measured the gather cost more than the loads (512x512 sRGB `ewa`
        // frame: 145 ms with three gathers per eight texels, 125 ms with loads). (The AVX2
        // EWA walk, `ewa/walk_avx2.rs`, reads the words with loads as well.)
        let decode = |c: i32x8| -> f32x8 {
            let c = c.to_array();
            // SAFETY: every lane is a byte, below the table's 256 entries.
            f32x8::from(std::array::from_fn::<f32, 8, _>(|k| unsafe {
                *self.0.get_unchecked(c[k] as usize)
            }))
        };
        [
            decode(words & byte),
            decode((words >> 8) & byte),
            decode((words >> 16) & byte),
            f32x8::from_i32x8((words >> 24) & byte),
        ]
    }
    #[inline(always)]
    unsafe fn load4(&self, level: &Level, idx: [u32; 4]) -> [Vec4; 4] {
        debug_assert_eq!(level.format(), TexelFormat::Rgba8UnormSrgb);
        let texels = level.rgba8_texels();
        debug_assert!(idx.iter().all(|&i| (i as usize) < texels.len()));
        // SAFETY: in range (the caller's contract).
        let p = idx.map(|i| unsafe { *texels.get_unchecked(i as usize) });
        // Channel c of the four texels: the colour channels decoded, alpha as is.
        let t = self.0;
        let decoded = |c: usize| {
            Vec4::new(
                t[p[0][c] as usize],
                t[p[1][c] as usize],
                t[p[2][c] as usize],
                t[p[3][c] as usize],
            )
        };
        [
            decoded(0),
            decoded(1),
            decoded(2),
            Vec4::new(
                p[0][3] as f32,
                p[1][3] as f32,
                p[2][3] as f32,
                p[3][3] as f32,
            ),
        ]
    }
    #[inline(always)]
    unsafe fn load(&self, level: &Level, i: usize) -> Vec4 {
        debug_assert_eq!(level.format(), TexelFormat::Rgba8UnormSrgb);
        debug_assert!(i < level.rgba8_texels().len());
        // SAFETY: in range (the caller's contract).
        let p = unsafe { *level.rgba8_texels().get_unchecked(i) };
        let t = self.0;
        Vec4::new(
            t[p[0] as usize],
            t[p[1] as usize],
            t[p[2] as usize],
            p[3] as f32,
        )
    }
    #[inline(always)]
    fn finish(&self, raw: Vec4) -> Vec4 {
        raw / Vec4::new(1.0, 1.0, 1.0, 255.0)
    }
    #[inline(always)]
    fn raw(&self, linear: Vec4) -> Vec4 {
        linear * Vec4::new(1.0, 1.0, 1.0, 255.0)
    }
    #[inline(always)]
    fn rgba8_decode(&self) -> Option<Rgba8Decode> {
        Some(Rgba8Decode::Srgb(self.0))
    }
}

impl TexelRead for Float32 {
    #[inline(always)]
    unsafe fn load(&self, level: &Level, i: usize) -> Vec4 {
        debug_assert_eq!(level.format(), TexelFormat::Rgba32Float);
        debug_assert!(i < level.float_texels().len());
        // SAFETY: in range (the caller's contract).
        unsafe { *level.float_texels().get_unchecked(i) }
    }
    #[inline(always)]
    fn finish(&self, raw: Vec4) -> Vec4 {
        raw
    }
    #[inline(always)]
    fn raw(&self, linear: Vec4) -> Vec4 {
        linear
    }
}

/// Calls `$body` with `$f` bound to the texture's [`TexelRead`] (a generic function per
/// format, one match per lookup).
macro_rules! with_format {
    ($texture:expr, $f:ident => $body:expr) => {
        match $texture.format() {
            $crate::texture::TexelFormat::Rgba8Unorm => {
                let $f = $crate::sampler::format::Unorm8;
                $body
            }
            $crate::texture::TexelFormat::Rgba8UnormSrgb => {
                let $f = $crate::sampler::format::Srgb8::new();
                $body
            }
            $crate::texture::TexelFormat::Rgba32Float => {
                let $f = $crate::sampler::format::Float32;
                $body
            }
        }
    };
}
pub(super) use with_format;

impl Srgb8 {
    pub(super) fn new() -> Self {
        Srgb8(crate::color::srgb_decode_table())
    }
}
