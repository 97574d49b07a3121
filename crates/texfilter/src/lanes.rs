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
    LanesIn { next: 0, mask }
}

/// [`lanes_in`]'s iterator: lanes 0 to 3 in turn, those with their bit set.
///
/// (Its own type with an `#[inline(always)]` `next`, not `(0..4).filter(..)`: the
/// standard adaptors' `try_fold` was left out of line in the hot paths, and out of line it
/// is compiled without their x86-64-v3 features: see [`crate::cpu`]. A fixed count of four
/// steps, not a walk over the set bits, so that loops over it unroll.)
#[derive(Clone, Copy, Debug)]
pub struct LanesIn {
    next: usize,
    mask: u8,
}

impl Iterator for LanesIn {
    type Item = usize;

    #[inline(always)]
    fn next(&mut self) -> Option<usize> {
        while self.next < LANES {
            let l = self.next;
            self.next += 1;
            if self.mask & (1 << l) != 0 {
                return Some(l);
            }
        }
        None
    }
}

/// `[f(0), f(1), f(2), f(3)]`, written out: `std::array::from_fn` in the per-quad paths
/// was left out of line (its closure call showed at 9 % of a trilinear frame). The hot
/// paths use `per_lane!` instead, which has no closure at all.
///
/// ```
/// use texfilter::lanes::lanes;
/// assert_eq!(lanes(|l| l * 10), [0, 10, 20, 30]);
/// ```
#[inline(always)]
pub fn lanes<T>(mut f: impl FnMut(usize) -> T) -> [T; LANES] {
    [f(0), f(1), f(2), f(3)]
}

/// `[e(0), e(1), e(2), e(3)]` for an expression `e` of the lane `l`, written out by the
/// macro: `per_lane!(|l| x[l] * 2.0)`. No closure (so no `return` in `e`).
///
/// Why: a closure is a function of its own, and one called four times (as [`lanes`] calls
/// it) may be left out of line; out of line it is compiled for the baseline only, without
/// the x86-64-v3 features of the code around it ([`crate::cpu`]).
macro_rules! per_lane {
    (|$l:ident| $e:expr) => {
        [
            {
                let $l: usize = 0;
                $e
            },
            {
                let $l: usize = 1;
                $e
            },
            {
                let $l: usize = 2;
                $e
            },
            {
                let $l: usize = 3;
                $e
            },
        ]
    };
}
pub(crate) use per_lane;
