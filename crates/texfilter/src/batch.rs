//! Many texture lookups in one call, on all cores: what a binding or an offline renderer
//! asks of a texture system (OpenImageIO's `TextureSystem::texture` over a batch).
//!
//! The results are exactly [`sampler::sample`] and [`sampler::sample_level`] point by
//! point, whatever the thread count: the batch is cut into fixed chunks, each chunk is
//! filtered four lookups at a time through [`sampler::sample_quad`] (which gives what
//! `sample` gives lane by lane) where that shares work, and every result lands at its own
//! index.

use glam::Vec2;
use rayon::prelude::*;

use crate::sampler::{self, FilterMode, Footprint, Method, Sample, SamplerDescriptor};
use crate::texture::Texture;
use crate::{Error, Result};

/// Lookups per parallel task: large enough that scheduling costs nothing next to the
/// filtering, small enough that a batch of a few thousand still spreads over the cores.
/// A batch of one chunk or less runs on the calling thread.
const CHUNK: usize = 1024;

/// Filters `texture` at every footprint (GLSL `textureGrad` per point) into `out`, which
/// must be as long as `footprints`. Runs on rayon's pool.
///
/// ```
/// use glam::Vec2;
/// use texfilter::batch::sample_footprints;
/// use texfilter::sampler::{sample, Filter, Footprint, Sample};
/// use texfilter::texture::Texture;
/// let tex = Texture::checker_default();
/// let sampler = Filter::Anisotropic(16).sampler();
/// let fps: Vec<Footprint> = (0..10)
///     .map(|i| Footprint {
///         uv: Vec2::new(i as f32 * 0.1, 0.3),
///         duv_dx: Vec2::new(0.01 * i as f32, 0.0),
///         duv_dy: Vec2::new(0.0, 0.001),
///     })
///     .collect();
/// let mut out = vec![Sample { color: glam::Vec4::ZERO, texels: 0, lod: 0.0 }; fps.len()];
/// sample_footprints(&tex, &sampler, &fps, &mut out)?;
/// assert_eq!(out[7], sample(&tex, &sampler, &fps[7]));
/// # Ok::<(), texfilter::Error>(())
/// ```
pub fn sample_footprints(
    texture: &Texture,
    sampler: &SamplerDescriptor,
    footprints: &[Footprint],
    out: &mut [Sample],
) -> Result<()> {
    check_length("results", footprints.len(), out.len())?;
    sampler.validate()?;
    let by_quads = by_quads(sampler);
    if footprints.len() <= CHUNK {
        // One chunk: on this thread (handing it to the pool costs more than small
        // batches take, a per-point loop from Python most of all).
        filter_chunk(texture, sampler, by_quads, footprints, out);
    } else {
        out.par_chunks_mut(CHUNK)
            .zip(footprints.par_chunks(CHUNK))
            .for_each(|(out, fps)| filter_chunk(texture, sampler, by_quads, fps, out));
    }
    Ok(())
}

/// Where [`sample_footprints_into`] writes: per lookup, four colour channels (linear RGBA,
/// lookup i at `colors[4 i..4 i + 4]`), and when given, the texels fetched and the level of
/// detail. A binding allocates these as its own arrays (numpy's), so the results land
/// where the caller reads them, written in parallel, with no list of [`Sample`]s between.
pub struct BatchOut<'a> {
    /// RGBA per lookup, 4 floats each.
    pub colors: &'a mut [f32],
    /// Texels fetched per lookup ([`Sample::texels`]).
    pub texels: Option<&'a mut [u32]>,
    /// Level of detail per lookup ([`Sample::lod`]).
    pub lod: Option<&'a mut [f32]>,
}

/// [`sample_footprints`] into separate arrays: the same numbers, bit for bit.
///
/// ```
/// use glam::Vec2;
/// use texfilter::batch::{sample_footprints_into, BatchOut};
/// use texfilter::sampler::{sample, Filter, Footprint};
/// use texfilter::texture::Texture;
/// let (tex, sampler) = (Texture::checker_default(), Filter::Trilinear.sampler());
/// let fps = [Footprint { uv: Vec2::new(0.3, 0.7), duv_dx: Vec2::new(0.02, 0.0), duv_dy: Vec2::new(0.0, 0.01) }];
/// let (mut colors, mut lod) = ([0.0f32; 4], [0.0f32; 1]);
/// sample_footprints_into(&tex, &sampler, &fps, BatchOut { colors: &mut colors, texels: None, lod: Some(&mut lod) })?;
/// let one = sample(&tex, &sampler, &fps[0]);
/// assert_eq!((colors, lod[0]), (one.color.to_array(), one.lod));
/// # Ok::<(), texfilter::Error>(())
/// ```
pub fn sample_footprints_into(
    texture: &Texture,
    sampler: &SamplerDescriptor,
    footprints: &[Footprint],
    out: BatchOut<'_>,
) -> Result<()> {
    let n = footprints.len();
    if out.colors.len() != 4 * n {
        return Err(Error::invalid(format!(
            "batch of {n} lookups but {} colour channels (4 a lookup)",
            out.colors.len()
        )));
    }
    if let Some(t) = &out.texels {
        check_length("texel counts", n, t.len())?;
    }
    if let Some(l) = &out.lod {
        check_length("levels of detail", n, l.len())?;
    }
    sampler.validate()?;
    let by_quads = by_quads(sampler);
    // Chunk i of every output, as one task's handles (an absent output: no handles).
    let chunks = n.div_ceil(CHUNK);
    let (texels, lod) = (
        chunk_handles(out.texels, chunks),
        chunk_handles(out.lod, chunks),
    );
    let task = |(((colors, fps), texels), lod): ChunkTask| {
        let mut samples = [NO_SAMPLE; CHUNK];
        let samples = &mut samples[..fps.len()];
        filter_chunk(texture, sampler, by_quads, fps, samples);
        for (c, s) in colors.chunks_exact_mut(4).zip(samples.iter()) {
            c.copy_from_slice(&s.color.to_array());
        }
        if let Some(t) = texels {
            for (t, s) in t.iter_mut().zip(samples.iter()) {
                *t = s.texels;
            }
        }
        if let Some(l) = lod {
            for (l, s) in l.iter_mut().zip(samples.iter()) {
                *l = s.lod;
            }
        }
    };
    if n <= CHUNK {
        // One chunk (or none), on this thread, as in `sample_footprints`.
        out.colors
            .chunks_mut(4 * CHUNK)
            .zip(footprints.chunks(CHUNK))
            .zip(texels)
            .zip(lod)
            .for_each(task);
    } else {
        out.colors
            .par_chunks_mut(4 * CHUNK)
            .zip(footprints.par_chunks(CHUNK))
            .zip(texels)
            .zip(lod)
            .for_each(task);
    }
    Ok(())
}

/// One chunk of [`sample_footprints_into`]: its colours and footprints, and its pieces of
/// the optional outputs.
type ChunkTask<'a, 'b> = (
    ((&'a mut [f32], &'b [Footprint]), Option<&'a mut [u32]>),
    Option<&'a mut [f32]>,
);

/// `chunks` handles on consecutive CHUNK-long pieces of `o`, or `chunks` Nones.
fn chunk_handles<T>(o: Option<&mut [T]>, chunks: usize) -> Vec<Option<&mut [T]>> {
    match o {
        Some(o) => o.chunks_mut(CHUNK).map(Some).collect(),
        None => (0..chunks).map(|_| None).collect(),
    }
}

/// What no lookup returns (the outputs' initial value).
const NO_SAMPLE: Sample = Sample {
    color: glam::Vec4::ZERO,
    texels: 0,
    lod: 0.0,
};

/// Whether the method's quad path shares work between lanes: four lookups at a time there,
/// one at a time elsewhere (the quad path of these runs lane by lane or, for EWA on
/// incoherent footprints, measured slower than four single lookups).
fn by_quads(sampler: &SamplerDescriptor) -> bool {
    !matches!(
        sampler.method(),
        Method::Level0 {
            filter: FilterMode::Nearest
        } | Method::Ewa { .. }
            | Method::Feline { .. }
    )
}

/// One chunk's lookups into `out` (as long as `fps`).
fn filter_chunk(
    texture: &Texture,
    sampler: &SamplerDescriptor,
    by_quads: bool,
    fps: &[Footprint],
    out: &mut [Sample],
) {
    if !by_quads {
        for (o, f) in out.iter_mut().zip(fps) {
            *o = sampler::sample(texture, sampler, f);
        }
        return;
    }
    let mut quads_out = out.chunks_exact_mut(4);
    let mut quads_in = fps.chunks_exact(4);
    for (o, f) in (&mut quads_out).zip(&mut quads_in) {
        let f: &[Footprint; 4] = f.try_into().expect("chunks of four");
        o.copy_from_slice(&sampler::sample_quad(texture, sampler, f, 0b1111));
    }
    for (o, f) in quads_out
        .into_remainder()
        .iter_mut()
        .zip(quads_in.remainder())
    {
        *o = sampler::sample(texture, sampler, f);
    }
}

/// Filters `texture` at every `uv[i]` at the explicit level of detail `lod[i]` (GLSL
/// `textureLod` per point, [`sampler::sample_level`]) into `out`; the three slices must be
/// equally long. Runs on rayon's pool.
pub fn sample_levels(
    texture: &Texture,
    sampler: &SamplerDescriptor,
    uv: &[Vec2],
    lod: &[f32],
    out: &mut [Sample],
) -> Result<()> {
    check_length("levels of detail", uv.len(), lod.len())?;
    check_length("results", uv.len(), out.len())?;
    sampler.validate()?;
    let chunk = |(out, (uv, lod)): (&mut [Sample], (&[Vec2], &[f32]))| {
        for ((o, &p), &l) in out.iter_mut().zip(uv).zip(lod) {
            *o = sampler::sample_level(texture, sampler, p, l);
        }
    };
    if uv.len() <= CHUNK {
        chunk((out, (uv, lod)));
    } else {
        out.par_chunks_mut(CHUNK)
            .zip(uv.par_chunks(CHUNK).zip(lod.par_chunks(CHUNK)))
            .for_each(chunk);
    }
    Ok(())
}

/// The batch's inputs and output must line up one to one: `other` (named `what`) as long
/// as the `lookups`.
fn check_length(what: &str, lookups: usize, other: usize) -> Result<()> {
    if lookups != other {
        return Err(Error::invalid(format!(
            "batch of {lookups} lookups but {other} {what}"
        )));
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sampler::{AddressMode, Filter};
    use glam::Vec4;

    /// A deterministic mix of footprints: magnified, isotropic, anisotropic at all angles,
    /// uv over several repeats, degenerate (zero) derivatives.
    fn footprints(n: usize) -> Vec<Footprint> {
        let mut state = 0x2545_f491_u64;
        let mut next = move || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            (state >> 40) as f32 / (1u64 << 24) as f32
        };
        (0..n)
            .map(|i| {
                let uv = Vec2::new(next() * 4.0 - 2.0, next() * 4.0 - 2.0);
                let dir = Vec2::from_angle(next() * std::f32::consts::TAU);
                let minor = 2f32.powf(next() * 8.0 - 3.0) / 512.0;
                let ratio = [1.0, 2.0, 7.0, 30.0][i % 4];
                let zero = i % 17 == 0;
                Footprint {
                    uv,
                    duv_dx: if zero {
                        Vec2::ZERO
                    } else {
                        dir * minor * ratio
                    },
                    duv_dy: if zero { Vec2::ZERO } else { dir.perp() * minor },
                }
            })
            .collect()
    }

    const ZERO: Sample = Sample {
        color: Vec4::ZERO,
        texels: 0,
        lod: 0.0,
    };

    /// Bitwise equality (a NaN-safe, -0-safe comparison of the colours).
    fn same(a: &Sample, b: &Sample) -> bool {
        a.color.to_array().map(f32::to_bits) == b.color.to_array().map(f32::to_bits)
            && a.texels == b.texels
            && a.lod.to_bits() == b.lod.to_bits()
    }

    #[test]
    fn batch_equals_point_by_point_for_every_filter() {
        // 2051 lookups: two full chunks on the pool and a remainder that is not a multiple
        // of four; 1023: one chunk, on this thread.
        for n in [2051, 1023] {
            check_every_filter(&footprints(n));
        }
    }

    #[test]
    fn batch_into_arrays_equals_point_by_point() {
        // As above: chunks on the pool with a ragged end, and one chunk on this thread.
        let texture = Texture::checker_default();
        for n in [2051, 1023, 0] {
            let fps = footprints(n);
            for filter in Filter::ALL {
                let sampler = filter.sampler();
                let (mut colors, mut texels, mut lod) =
                    (vec![-1.0; 4 * n], vec![7; n], vec![-1.0; n]);
                let out = BatchOut {
                    colors: &mut colors,
                    texels: Some(&mut texels),
                    lod: Some(&mut lod),
                };
                sample_footprints_into(&texture, &sampler, &fps, out).unwrap();
                // Colours alone: the same colours.
                let mut alone = vec![-1.0; 4 * n];
                let out = BatchOut {
                    colors: &mut alone,
                    texels: None,
                    lod: None,
                };
                sample_footprints_into(&texture, &sampler, &fps, out).unwrap();
                assert_eq!(
                    alone.iter().map(|c| c.to_bits()).collect::<Vec<_>>(),
                    colors.iter().map(|c| c.to_bits()).collect::<Vec<_>>()
                );
                for (i, fp) in fps.iter().enumerate() {
                    let one = sampler::sample(&texture, &sampler, fp);
                    let got = Sample {
                        color: Vec4::from_slice(&colors[4 * i..4 * i + 4]),
                        texels: texels[i],
                        lod: lod[i],
                    };
                    assert!(same(&got, &one), "{filter} lookup {i}: {got:?} {one:?}");
                }
            }
        }
    }

    #[test]
    fn batch_into_arrays_checks_every_length() {
        let (texture, sampler, fps) = (
            Texture::checker_default(),
            Filter::Trilinear.sampler(),
            footprints(5),
        );
        let (mut c5, mut c4, mut t4, mut l4) =
            (vec![0.0; 20], vec![0.0; 16], vec![0; 4], vec![0.0; 4]);
        let cases: [(BatchOut, &str); 3] = [
            (
                BatchOut {
                    colors: &mut c4,
                    texels: None,
                    lod: None,
                },
                "16 colour channels",
            ),
            (
                BatchOut {
                    colors: &mut c5,
                    texels: Some(&mut t4),
                    lod: None,
                },
                "4 texel counts",
            ),
            (
                BatchOut {
                    colors: &mut [0.0; 20],
                    texels: None,
                    lod: Some(&mut l4),
                },
                "4 levels of detail",
            ),
        ];
        for (out, message) in cases {
            let e = sample_footprints_into(&texture, &sampler, &fps, out).unwrap_err();
            assert!(e.to_string().contains(message), "{e}");
        }
    }

    fn check_every_filter(fps: &[Footprint]) {
        let textures = [
            Texture::checker_default(),
            Texture::checker_default_in(crate::color::ColorSpace::Linear),
        ];
        for texture in &textures {
            for filter in Filter::ALL {
                for mode in [AddressMode::Repeat, AddressMode::ClampToBorder] {
                    let sampler = SamplerDescriptor {
                        address_mode_u: mode,
                        address_mode_v: mode,
                        border_color: [0.2, 0.4, 0.6, 1.0],
                        ..filter.sampler()
                    };
                    let mut out = vec![ZERO; fps.len()];
                    sample_footprints(texture, &sampler, fps, &mut out).unwrap();
                    for (i, fp) in fps.iter().enumerate() {
                        let one = sampler::sample(texture, &sampler, fp);
                        assert!(same(&out[i], &one), "{filter} {mode:?} lookup {i}");
                    }
                }
            }
        }
    }

    #[test]
    fn levels_equal_point_by_point() {
        for n in [1500, 700] {
            check_levels(&footprints(n));
        }
    }

    fn check_levels(fps: &[Footprint]) {
        let uv: Vec<Vec2> = fps.iter().map(|f| f.uv).collect();
        let lod: Vec<f32> = (0..uv.len()).map(|i| (i % 23) as f32 * 0.4 - 1.0).collect();
        let texture = Texture::checker_default();
        for filter in [
            Filter::Nearest,
            Filter::Trilinear,
            Filter::NearestMipNearest,
        ] {
            let sampler = filter.sampler();
            let mut out = vec![ZERO; uv.len()];
            sample_levels(&texture, &sampler, &uv, &lod, &mut out).unwrap();
            for i in 0..uv.len() {
                let one = sampler::sample_level(&texture, &sampler, uv[i], lod[i]);
                assert!(same(&out[i], &one), "{filter} lookup {i}");
            }
        }
    }

    #[test]
    fn mismatched_lengths_and_bad_samplers_are_errors() {
        let texture = Texture::checker_default();
        let fps = footprints(5);
        let mut short = vec![ZERO; 4];
        let err = sample_footprints(&texture, &Filter::Trilinear.sampler(), &fps, &mut short)
            .unwrap_err()
            .to_string();
        assert_eq!(err, "batch of 5 lookups but 4 results");
        let bad = SamplerDescriptor {
            anisotropy_clamp: 0,
            ..Filter::Trilinear.sampler()
        };
        let mut out = vec![ZERO; 5];
        assert!(sample_footprints(&texture, &bad, &fps, &mut out).is_err());
        let uv = vec![Vec2::ZERO; 5];
        let err = sample_levels(&texture, &bad, &uv, &[0.0; 4], &mut out).unwrap_err();
        assert_eq!(err.to_string(), "batch of 5 lookups but 4 levels of detail");
    }

    #[test]
    fn empty_batches_are_fine() {
        let texture = Texture::checker_default();
        sample_footprints(&texture, &Filter::Ewa(16).sampler(), &[], &mut []).unwrap();
        sample_levels(&texture, &Filter::Ewa(16).sampler(), &[], &[], &mut []).unwrap();
    }
}
