//! The four lanes of a quad (a 2x2 block of pixels shaded together): the two helpers that
//! the per-quad paths use to visit and build them. A leaf module, re-exported as
//! `sampler::lanes` and `sampler::lanes_in` for the pipeline.

/// The lanes whose bit is set in `mask`, in order.
#[inline(always)]
pub(crate) fn lanes_in(mask: u8) -> impl Iterator<Item = usize> {
    (0..4).filter(move |l| mask & (1 << l) != 0)
}

/// `[f(0), f(1), f(2), f(3)]`, written out: `std::array::from_fn` in the per-quad paths
/// was left out of line (its closure call showed at 9 % of a trilinear frame).
#[inline(always)]
pub(crate) fn lanes<T>(mut f: impl FnMut(usize) -> T) -> [T; 4] {
    [f(0), f(1), f(2), f(3)]
}
