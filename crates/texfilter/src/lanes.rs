//! The small vocabulary that the raster side and the sampler side share: how many varyings
//! a vertex can pass on, and the four lanes of a 2x2 quad.
//!
//! It sits below both so neither imports the other: the rasterizer builds quads of
//! [`LANES`] fragments, the sampler filters them side by side.
//!
//! Lane `l` of a quad is pixel `(l & 1, l >> 1)`: lanes 0 and 1 are the top row, 2 and 3
//! the bottom row, so `d/dx` pairs lanes (0, 1) and (2, 3), `d/dy` pairs (0, 2) and (1, 3).

/// Most varyings (floats) a vertex stage may pass to the fragment stage.
pub const MAX_VARYINGS: usize = 16;

/// Lanes of a 2x2 quad.
pub const LANES: usize = 4;

/// The lanes whose bit is set in `mask`, in order.
///
/// ```
/// use texfilter::lanes::lanes_in;
/// assert_eq!(lanes_in(0b1010).collect::<Vec<_>>(), vec![1, 3]);
/// ```
#[inline(always)]
pub fn lanes_in(mask: u8) -> impl Iterator<Item = usize> {
    (0..LANES).filter(move |l| mask & (1 << l) != 0)
}

/// `[f(0), f(1), f(2), f(3)]`, written out: `std::array::from_fn` in the per-quad paths
/// was left out of line (its closure call showed at 9 % of a trilinear frame).
///
/// ```
/// use texfilter::lanes::lanes;
/// assert_eq!(lanes(|l| l * 10), [0, 10, 20, 30]);
/// ```
#[inline(always)]
pub fn lanes<T>(mut f: impl FnMut(usize) -> T) -> [T; LANES] {
    [f(0), f(1), f(2), f(3)]
}
