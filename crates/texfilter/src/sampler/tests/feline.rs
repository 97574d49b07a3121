//! The filters that model the pixel: the footprint ellipse from the Jacobian against an
//! independent SVD, the Gaussian EWA kernel and Feline (normalized weights, their effective
//! standard deviation against the reference's pixel filter, the level EWA's Gaussian
//! chooses), and Feline's probes against their formulas and its eight-at-a-time lookups
//! against the probe-by-probe loop. The Gaussian kernel's walk and the filters' defaults:
//! `ewa.rs`.

use glam::{Vec2, Vec4};

use super::{
    footprints, hashed_pixels, isotropic_footprint, random_footprint, rgba8_texture, sample_bits,
    ADDRESS_MODES,
};
use crate::color::ColorSpace;
use crate::pixel_filter::PixelFilter;
use crate::sampler::{
    feline_probes, footprint_ellipse, log2, sample, sample_level, Filter, Footprint,
    SamplerDescriptor,
};
use crate::texture::{DownsampleFilter, Level, Texture};

/// A pseudo-random number in [0, 1) from `i` and `k`.
fn hash(i: u32, k: u32) -> f32 {
    let v = i
        .wrapping_mul(2654435761)
        .wrapping_add(k.wrapping_mul(40503))
        .wrapping_mul(2246822519);
    (v >> 8) as f32 / (1u32 << 24) as f32
}

/// The largest and smallest |J v| over `n` unit vectors v of a half turn, J = [dx dy] (in
/// f64), and the direction of the largest J v: the brute-force SVD.
fn brute_force_svd(dx: Vec2, dy: Vec2, n: u32) -> (f64, f64, [f64; 2]) {
    let (mut big, mut small, mut dir) = (0.0f64, f64::INFINITY, [1.0, 0.0]);
    for k in 0..n {
        let a = std::f64::consts::PI * k as f64 / n as f64;
        let (s, c) = a.sin_cos();
        let x = dx.x as f64 * c + dy.x as f64 * s;
        let y = dx.y as f64 * c + dy.y as f64 * s;
        let len = x.hypot(y);
        if len > big {
            big = len;
            dir = [x / len, y / len];
        }
        small = small.min(len);
    }
    (big, small, dir)
}

#[test]
fn ellipse_axes_match_a_brute_force_svd() {
    // Random Jacobians at every angle, scale (1e-20 to 1e20 texels) and ratio, some nearly
    // isotropic and some nearly degenerate: the singular values within 1e-4 of the largest
    // (the brute force's grid of 2^16 directions is good to about 1e-9 of it), the major
    // direction parallel to the brute force's where the axes differ by 1 % or more, and
    // the directions an orthonormal pair of eigenvectors of J J^T.
    for i in 0..2000u32 {
        let scale = 10f32.powf(hash(i, 1) * 40.0 - 20.0);
        let angle = |k| hash(i, k) * std::f32::consts::TAU;
        let (a0, a1) = (angle(2), angle(3));
        let mut dx = Vec2::new(a0.cos(), a0.sin()) * scale * (0.1 + hash(i, 4));
        let mut dy = Vec2::new(a1.cos(), a1.sin()) * scale * (0.1 + hash(i, 5));
        match i % 5 {
            // Nearly isotropic: perpendicular, nearly equal lengths.
            0 => dy = dx.perp() * (1.0 + 1e-4 * hash(i, 6)),
            // Nearly degenerate: nearly parallel.
            1 => dy = dx * 3.0 + dx.perp() * 1e-5,
            _ => {}
        }
        if i % 97 == 0 {
            dx = Vec2::ZERO;
        }
        let e = footprint_ellipse(dx, dy);
        let (big, small, dir) = brute_force_svd(dx, dy, 1 << 16);
        let tol = 1e-4 * big + 1e-37;
        assert!(
            (e.sigma_major as f64 - big).abs() <= tol
                && (e.sigma_minor as f64 - small).abs() <= tol,
            "case {i} J = [{dx} {dy}]: {e:?}, brute force {big} {small}"
        );
        assert!(e.sigma_minor <= e.sigma_major, "case {i}: {e:?}");
        assert!(
            (e.major.length() - 1.0).abs() < 1e-6 && e.major.dot(e.minor).abs() < 1e-6,
            "case {i}: {e:?}"
        );
        if big - small > 1e-2 * big {
            let cos = e.major.x as f64 * dir[0] + e.major.y as f64 * dir[1];
            assert!(
                cos.abs() > 1.0 - 1e-6,
                "case {i} J = [{dx} {dy}]: {e:?}, {dir:?}"
            );
        }
        // J J^T u = sigma^2 u for both axes (relative to sigma_major^2).
        let jjt = |u: Vec2| {
            let (x, y) = (dx / scale, dy / scale);
            x * x.dot(u) + y * y.dot(u)
        };
        for (u, sv) in [(e.major, e.sigma_major), (e.minor, e.sigma_minor)] {
            let residual = jjt(u) - u * (sv / scale) * (sv / scale);
            assert!(
                residual.length() <= 1e-5 * (e.sigma_major / scale).powi(2) + 1e-30,
                "case {i} J = [{dx} {dy}]: {e:?}"
            );
        }
    }
}

#[test]
fn ellipse_of_degenerate_and_non_finite_jacobians_is_defined() {
    let zero = footprint_ellipse(Vec2::ZERO, Vec2::ZERO);
    assert_eq!((zero.sigma_major, zero.sigma_minor), (0.0, 0.0));
    assert_eq!((zero.major, zero.minor), (Vec2::X, Vec2::Y));
    // Rank one: the minor axis is exactly zero, the major along the common direction.
    let rank1 = footprint_ellipse(Vec2::new(3.0, 4.0), Vec2::new(-6.0, -8.0));
    assert!(
        (rank1.sigma_major - 125f32.sqrt()).abs() < 1e-5,
        "{rank1:?}"
    );
    assert_eq!(rank1.sigma_minor, 0.0);
    assert!((rank1.major.abs() - Vec2::new(0.6, 0.8)).length() < 1e-6);
    // Isotropic: equal values, the coordinate axes.
    let iso = footprint_ellipse(Vec2::new(0.0, 2.0), Vec2::new(-2.0, 0.0));
    assert_eq!((iso.sigma_major, iso.sigma_minor), (2.0, 2.0));
    // Huge and tiny finite Jacobians: no overflow or underflow.
    for s in [f32::MAX / 4.0, 1e30, 1e-30, 4.0 * f32::MIN_POSITIVE] {
        let e = footprint_ellipse(Vec2::new(s, 0.0), Vec2::new(0.0, s * 0.5));
        assert!(
            (e.sigma_major / s - 1.0).abs() < 1e-3 && (e.sigma_minor / s - 0.5).abs() < 1e-3,
            "{s:e}: {e:?}"
        );
    }
    // NaN or infinite entries: the documented fallback.
    for bad in [f32::NAN, f32::INFINITY, f32::NEG_INFINITY] {
        for (dx, dy) in [
            (Vec2::new(bad, 1.0), Vec2::ONE),
            (Vec2::ONE, Vec2::new(0.0, bad)),
        ] {
            let e = footprint_ellipse(dx, dy);
            assert!(e.sigma_major.is_nan() && e.sigma_minor.is_nan(), "{e:?}");
            assert_eq!((e.major, e.minor), (Vec2::X, Vec2::Y));
        }
    }
}

/// The filters of this file.
fn new_filters() -> [Filter; 6] {
    [
        Filter::Ewa(16),
        Filter::Ewa(4),
        Filter::Feline(2),
        Filter::Feline(4),
        Filter::Feline(8),
        Filter::Feline(16),
    ]
}

#[test]
fn new_kernels_keep_a_constant_texture_constant_in_every_address_mode() {
    // Normalized weights: a constant texture (border colour the same constant) returns the
    // constant within 1e-6, for footprints of every kind and random ones.
    let c = Vec4::new(0.25, 0.5, 0.75, 1.0);
    let tex = Texture::from_level(
        Level::new(37, 20, vec![c; 37 * 20]).unwrap(),
        ColorSpace::Linear,
        DownsampleFilter::Box,
    );
    let pot = Texture::from_level(
        Level::new(64, 32, vec![c; 64 * 32]).unwrap(),
        ColorSpace::Linear,
        DownsampleFilter::Box,
    );
    let mut fps = footprints();
    fps.extend(
        (0..300)
            .map(random_footprint)
            .filter(|fp| fp.duv_dx.is_finite()),
    );
    for f in new_filters() {
        for mode in ADDRESS_MODES {
            let s = SamplerDescriptor {
                address_mode_u: mode,
                address_mode_v: mode,
                border_color: c.to_array(),
                ..f.sampler()
            };
            for t in [&tex, &pot] {
                for fp in &fps {
                    let got = sample(t, &s, fp).color;
                    assert!(
                        (got - c).abs().max_element() <= 1e-6,
                        "{f} {mode:?} {fp:?}: {got}"
                    );
                }
            }
        }
    }
}

/// A 512 x 512 texture whose channels are the texel centre's x - 256, (x - 256)^2, y - 256
/// and (y - 256)^2: any filter's result at the centre is its kernel's first and second
/// moments in level-0 texels (the box pyramid averages them, so the prefilter is in).
fn moment_texture() -> Texture {
    let n = 512u32;
    let texels = (0..n)
        .flat_map(|y| (0..n).map(move |x| (x as f32 - 256.0, y as f32 - 256.0)))
        .map(|(x, y)| Vec4::new(x, x * x, y, y * y))
        .collect();
    Texture::from_level(
        Level::new(n, n, texels).unwrap(),
        ColorSpace::Linear,
        DownsampleFilter::Box,
    )
}

/// The kernel's standard deviations along x and y in pixels, for a footprint of `major`
/// texels per pixel along x and `minor` along y (the axes swapped if `swap`) at `offset`
/// texels from the texture's centre.
fn kernel_std(tex: &Texture, f: Filter, major: f32, minor: f32, swap: bool, offset: Vec2) -> Vec2 {
    let n = tex.width() as f32;
    let (mut dx, mut dy) = (Vec2::new(major / n, 0.0), Vec2::new(0.0, minor / n));
    if swap {
        (dx, dy) = (Vec2::new(0.0, major / n), Vec2::new(minor / n, 0.0));
    }
    let fp = Footprint {
        uv: (Vec2::splat(256.5) + offset) / n,
        duv_dx: dx,
        duv_dy: dy,
    };
    let c = sample(tex, &f.sampler(), &fp).color;
    let var = |mean: f32, square: f32| (square - mean * mean).max(0.0).sqrt();
    let (sx, sy) = (var(c.x, c.y), var(c.z, c.w));
    // Texels per pixel along each texture axis.
    let (px, py) = if swap { (minor, major) } else { (major, minor) };
    Vec2::new(sx / px, sy / py)
}

#[test]
fn new_kernels_have_the_pixel_filters_standard_deviation() {
    // The pixel filter's per-axis standard deviation (the truncated, shifted, separable
    // Gaussian: 0.479 pixel, integrated by `PixelFilter::std_1d`), against each kernel's,
    // measured from a texture of moments in pixels along each axis of axis-aligned
    // footprints 3 to 64 texels per pixel, ratios 1 to 16 (to 8 for Feline, whose clamp is
    // 8.5), at three sub-texel positions.
    //
    // Along the major axis, within 15 % (measured: ewa-gaussian 0.98 to 1.10 of the pixel's,
    // feline16 0.90 to 0.98; pbrt's `ewa` 0.77 to 0.90). Across the minor axis (and both
    // axes of isotropic footprints) the level chosen from the minor axis adds its own box
    // prefilter and reconstruction, so every mipmapped kernel is wider there: between 1.0
    // and 1.5 times the pixel's (measured: ewa-gaussian 1.30 to 1.48, feline16 1.05 to
    // 1.35, `ewa` 1.17 to 1.41); a negative lod bias trades that blur for aliasing.
    let target = PixelFilter::Gaussian.std_1d();
    assert!((target - 0.479).abs() < 1e-3, "{target}");
    let tex = moment_texture();
    for f in [Filter::Ewa(16), Filter::Feline(16)] {
        for (major, minor) in [
            (4.0f32, 4.0f32),
            (8.0, 8.0),
            (11.0, 11.0),
            (16.0, 4.0),
            (24.0, 6.0),
            (32.0, 4.0),
            (48.0, 3.0),
            (64.0, 4.0),
            (20.0, 10.0),
            (13.0, 5.0),
        ] {
            if f == Filter::Feline(16) && major / minor > 8.5 {
                // Beyond Feline's eccentricity clamp (N + 1) / 2: blurred across on purpose.
                continue;
            }
            for swap in [false, true] {
                for offset in [Vec2::ZERO, Vec2::new(0.3, 0.6), Vec2::new(-0.45, 0.2)] {
                    let std = kernel_std(&tex, f, major, minor, swap, offset);
                    // Along the texture's axes: x is the major axis unless swapped.
                    let (along, across) = if swap { (std.y, std.x) } else { (std.x, std.y) };
                    let case = format!("{f} {major}x{minor} swap {swap} at {offset}");
                    if major > minor {
                        assert!(
                            (along / target - 1.0).abs() <= 0.15,
                            "{case}: std along the major axis {along} px, the pixel's {target}"
                        );
                    } else {
                        assert!((1.0..=1.5).contains(&(along / target)), "{case}: {along}");
                    }
                    assert!(
                        (1.0..=1.5).contains(&(across / target)),
                        "{case}: std across {across} px, the pixel's {target}"
                    );
                }
            }
        }
    }
}

#[test]
fn ewa_gaussian_chooses_its_level_from_the_true_minor_axis() {
    // A sheared footprint (camera rolled): derivatives 8 and 8 sqrt 2 texels long, true
    // minor axis 8 / phi = 4.94 texels. pbrt's kernel takes the shorter derivative (lambda
    // 3), the Gaussian one the singular value (lambda log2 4.94 = 2.30, then its half-level
    // offset), as does Feline (no offset).
    let tex = Texture::checker_default_in(ColorSpace::Linear);
    let n = 512.0;
    let fp = Footprint {
        uv: Vec2::splat(0.3),
        duv_dx: Vec2::new(8.0, 0.0) / n,
        duv_dy: Vec2::new(8.0, 8.0) / n,
    };
    let expect = (8.0f32 / 1.618_034).log2();
    let lod = |f: Filter| sample(&tex, &f.sampler(), &fp).lod;
    assert!((lod(Filter::EwaPbrt(16)) - 3.0).abs() < 1e-5);
    let offset = crate::sampler::ewa::PIXEL_GAUSSIAN_LEVEL_OFFSET;
    assert!((lod(Filter::Ewa(16)) - (expect + offset)).abs() < 1e-4);
    assert!((lod(Filter::Feline(16)) - expect).abs() < 1e-4);
    // The eccentricity clamp enlarges the minor axis first: 64 x 1 texels at clamp 4 (for
    // Feline 2 M / (N + 1) = 25.6 texels, so that 4 probes cover the line).
    let thin = Footprint {
        uv: Vec2::splat(0.3),
        duv_dx: Vec2::new(64.0, 0.0) / n,
        duv_dy: Vec2::new(0.0, 1.0) / n,
    };
    let ewa = sample(&tex, &Filter::Ewa(4).sampler(), &thin).lod;
    assert!((ewa - (4.0 + offset)).abs() < 1e-5, "{ewa}");
    let feline = sample(&tex, &Filter::Feline(4).sampler(), &thin).lod;
    assert!((feline - 25.6f32.log2()).abs() < 1e-5, "{feline}");
}

#[test]
fn feline_probes_lie_inside_the_scaled_ellipse() {
    // Every probe lies on the true major axis within the ellipse scaled to the pixel
    // filter's radius (in fact within M - m of the centre); the weights are positive,
    // normalized, symmetric and largest at the centre; at most `anisotropy_clamp` probes,
    // ceil(2 M / m - 1) of them spaced by at most the minor axis (the clamp allows them).
    let tex = Texture::checker_default_in(ColorSpace::Linear);
    let size = Vec2::splat(512.0);
    let radius = PixelFilter::GAUSSIAN_RADIUS;
    let mut fps = footprints();
    fps.extend((0..500).map(random_footprint));
    let mut counts = [0u32; 17];
    for max in [1u16, 2, 4, 8, 16] {
        let s = Filter::Feline(max).sampler();
        for fp in &fps {
            let p = feline_probes(&tex, &s, fp);
            let e = footprint_ellipse(fp.duv_dx * size, fp.duv_dy * size);
            let n = p.count();
            assert!((1..=max as usize).contains(&n), "{fp:?}: {n} probes");
            counts[n] += 1;
            let total: f32 = (0..n).map(|i| p.weight(i)).sum();
            assert!((total - 1.0).abs() < 1e-6, "{fp:?}: weights sum to {total}");
            if !e.sigma_major.is_finite() {
                assert_eq!(n, 1);
                continue;
            }
            let (big, small) = (p.sigma_major, p.sigma_minor);
            assert!(
                small * (max as f32 + 1.0) >= 2.0 * big * (1.0 - 1e-6),
                "{fp:?}: clamp"
            );
            for i in 0..n {
                let d = (p.position(i) - fp.uv) * size;
                let (a, b) = (d.dot(e.major), d.dot(e.minor));
                let r2 = (a / (radius * big)).powi(2) + (b / (radius * small)).powi(2);
                assert!(n == 1 || r2 <= 1.0, "{fp:?}: probe {i} at r^2 {r2}");
                assert!(p.offset(i).abs() <= (big - small) * (1.0 + 1e-5) + 1e-6);
                assert!(
                    p.weight(i) > 0.0
                        && (p.weight(i) - p.weight(n - 1 - i)).abs() <= 1e-6
                        && p.weight(i) <= p.weight(n / 2) + 1e-7,
                    "{fp:?}: weights"
                );
            }
            if n > 1 {
                let spacing = p.offset(1) - p.offset(0);
                let fewest = (n - 2) as f32 / (n - 1) as f32;
                assert!(
                    spacing <= small * (1.0 + 1e-4) && spacing >= small * fewest * (1.0 - 1e-4),
                    "{fp:?}: spacing {spacing}, minor axis {small}"
                );
            }
        }
    }
    assert!(
        counts[1] > 0 && counts[2] > 0 && counts[16] > 0,
        "{counts:?}"
    );
}

/// The probes' offsets and weights, computed eight at a time (`feline_probes`), are the
/// module's formulas evaluated one probe at a time, bit for bit: t_i = (2i - (n - 1)) /
/// (n - 1) * (1 - m / M) / sigma, offset t_i * sigma M, weight exp(-t_i^2 / 2) over the
/// weights' sum in probe order.
#[test]
fn feline_probes_are_the_formulas_one_probe_at_a_time_bit_for_bit() {
    let tex = Texture::checker_default_in(ColorSpace::Linear);
    let mut fps = footprints();
    fps.extend((0..500).map(random_footprint));
    let mut seen = [false; 17];
    for max in [2u16, 4, 9, 16] {
        let s = Filter::Feline(max).sampler();
        for fp in &fps {
            let p = feline_probes(&tex, &s, fp);
            let n = p.count();
            seen[n] = true;
            if n == 1 {
                assert_eq!((p.offset(0), p.weight(0)), (0.0, 1.0));
                continue;
            }
            let sigma = PixelFilter::GAUSSIAN_SIGMA;
            let (big, small) = (p.sigma_major, p.sigma_minor);
            let h_over_s = (1.0 - small / big) / sigma;
            let t: Vec<f32> = (0..n)
                .map(|i| (2.0 * i as f32 - (n - 1) as f32) / (n - 1) as f32 * h_over_s)
                .collect();
            let w: Vec<f32> = t.iter().map(|t| (-0.5 * t * t).exp()).collect();
            let sum = w.iter().fold(0.0f32, |sum, &w| sum + w);
            for i in 0..n {
                let offset = t[i] * (sigma * big);
                assert_eq!(
                    p.offset(i).to_bits(),
                    offset.to_bits(),
                    "{fp:?}: offset {i} of {n}"
                );
                assert_eq!(
                    p.weight(i).to_bits(),
                    (w[i] / sum).to_bits(),
                    "{fp:?}: weight {i}"
                );
            }
        }
    }
    // Counts on both sides of eight, and sixteen, are covered.
    assert!(seen[3] && seen[8] && seen[9] && seen[16], "{seen:?}");
}

#[test]
fn feline_with_one_probe_equals_its_isotropic_lookup_bit_for_bit() {
    // With one probe (anisotropy_clamp 1, or an isotropic footprint) Feline is the
    // trilinear lookup at lambda = log2 of the (clamped) minor axis, bit for bit.
    let pixels = hashed_pixels(64 * 64, 2_654_435_761);
    let tex = rgba8_texture(64, 64, pixels, ColorSpace::Srgb);
    let size = Vec2::splat(64.0);
    for bias in [0.0f32, -0.5, 0.75] {
        let tri = SamplerDescriptor {
            lod_bias: bias,
            ..Filter::Trilinear.sampler()
        };
        let one = SamplerDescriptor {
            lod_bias: bias,
            ..Filter::Feline(1).sampler()
        };
        let sixteen = SamplerDescriptor {
            lod_bias: bias,
            ..Filter::Feline(16).sampler()
        };
        let mut fps = footprints();
        fps.extend((0..300).map(random_footprint));
        for fp in &fps {
            let e = footprint_ellipse(fp.duv_dx * size, fp.duv_dy * size);
            // Clamp 1: the minor axis becomes the major.
            let expect = sample_level(&tex, &tri, fp.uv, log2(e.sigma_major));
            assert_eq!(
                sample_bits(sample(&tex, &one, fp)),
                sample_bits(expect),
                "{fp:?}"
            );
        }
        for k in [0.3f32, 1.0, 2.5, 7.0, 40.0] {
            let fp = isotropic_footprint(Vec2::new(0.37, 0.61), k, 64.0);
            let e = footprint_ellipse(fp.duv_dx * size, fp.duv_dy * size);
            assert_eq!(e.sigma_major, e.sigma_minor);
            let expect = sample_level(&tex, &tri, fp.uv, log2(e.sigma_minor));
            assert_eq!(
                sample_bits(sample(&tex, &sixteen, &fp)),
                sample_bits(expect),
                "{k}"
            );
        }
    }
}

#[test]
fn feline_eight_probes_at_a_time_equal_the_probe_by_probe_loop_bit_for_bit() {
    // Where the eight-probe path applies (power-of-two texture, Repeat, bilinear levels)
    // `sample` takes it; the loop is `sample_feline_scalar`, one isotropic lookup a probe.
    use crate::sampler::feline::sample_feline_scalar;
    use crate::sampler::format::{with_format, TexelRead};
    use crate::sampler::isotropic::LevelChoice;
    let pixels = hashed_pixels(64 * 32, 2_246_822_519);
    let textures = [
        rgba8_texture(64, 32, pixels.clone(), ColorSpace::Srgb),
        rgba8_texture(64, 32, pixels, ColorSpace::Linear),
        super::texture_from_fn(32, 64, |x, y| ((x * 7 + y * 3) % 13) as f32 / 13.0),
    ];
    let mut many_probes = 0;
    for tex in &textures {
        for f in [Filter::Feline(16), Filter::Feline(8), Filter::Feline(2)] {
            for bias in [0.0, 0.7, -0.6] {
                let s = SamplerDescriptor {
                    lod_bias: bias,
                    ..f.sampler()
                };
                for i in 0..300 {
                    let fp = random_footprint(i);
                    let probes = feline_probes(tex, &s, &fp);
                    if probes.count() == 1 {
                        continue; // the isotropic lookup, tested above
                    }
                    many_probes += (probes.count() > 8) as u32;
                    let levels = LevelChoice::new(tex, &s, probes.lambda);
                    // The loop's raw sum, finished as the dispatcher finishes a lookup.
                    let expect = with_format!(tex, t => {
                        let mut raw = sample_feline_scalar(tex, t, &s, &levels, &probes);
                        raw.color = t.finish(raw.color);
                        raw
                    });
                    assert_eq!(
                        sample_bits(sample(tex, &s, &fp)),
                        sample_bits(expect),
                        "{f} bias {bias} {fp:?}"
                    );
                }
            }
        }
    }
    assert!(
        many_probes > 50,
        "two chunks of eight probes were reached {many_probes} times"
    );
}

#[test]
fn feline_weights_are_the_gaussian_at_each_probe_bit_for_bit() {
    // The weights, worked out naively (one exponential per probe, summed in order), equal
    // the sampler's, which reuses each weight for the mirrored probe.
    let texture = Texture::checker_default();
    for n in [2u16, 3, 4, 7, 8, 16] {
        let sampler = Filter::Feline(n).sampler();
        for i in 0..2000 {
            let p = feline_probes(&texture, &sampler, &random_footprint(i));
            if p.count() == 1 {
                continue;
            }
            let (count, (big, small)) = (p.count(), (p.sigma_major, p.sigma_minor));
            let h_over_s = (1.0 - small / big) / PixelFilter::GAUSSIAN_SIGMA;
            let raw: Vec<f32> = (0..count)
                .map(|i| {
                    let t = (2.0 * i as f32 - (count - 1) as f32) / (count - 1) as f32 * h_over_s;
                    (-0.5 * t * t).exp()
                })
                .collect();
            let sum = raw.iter().fold(0.0f32, |a, &w| a + w);
            let got: Vec<u32> = (0..count).map(|k| p.weight(k).to_bits()).collect();
            let want: Vec<u32> = raw.iter().map(|w| (w / sum).to_bits()).collect();
            assert_eq!(got, want, "feline{n} footprint {i}");
        }
    }
}
