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
/// assert_eq!(lanes_in(0b1111_0100).collect::<Vec<_>>(), vec![2]); // bits past the quad
/// ```
#[inline(always)]
pub fn lanes_in(mask: u8) -> LanesIn {
    LanesIn(mask & ((1 << LANES) - 1))
}

/// [`lanes_in`]'s iterator: the lowest set bit, then the next.
///
/// (Its own type with an `#[inline(always)]` `next`, not `(0..4).filter(..)`: the
/// standard adaptors' `try_fold` was left out of line in the hot paths, and out of line it
/// is compiled without their x86-64-v3 features: see [`crate::cpu`].)
#[derive(Clone, Copy, Debug)]
pub struct LanesIn(u8);

impl Iterator for LanesIn {
    type Item = usize;

    #[inline(always)]
    fn next(&mut self) -> Option<usize> {
        if self.0 == 0 {
            return None;
        }
        let l = self.0.trailing_zeros() as usize;
        self.0 &= self.0 - 1;
        Some(l)
    }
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
