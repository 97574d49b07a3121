//! Which quads of a row the raster loop visits, and which of them it need not test: the
//! row's span of quads that can reach inside every edge ([`quad_span`]) and, within it, the
//! run of quads wholly inside ([`interior_run`]). Both come from the edge functions' values
//! at the row's first quad and their step per quad, exact integers, by one division per
//! edge.

/// Rows with more quads than this have their span computed ([`quad_span`]); shorter rows
/// are walked whole (three divisions cost more than testing a few quads).
const SPAN_MIN_QUADS: i64 = 4;

/// Rows with more quads than this have their interior run computed ([`interior_run`]);
/// the quads of shorter rows are all tested. Higher than [`SPAN_MIN_QUADS`]: a short row
/// has few interior quads to save the test on (the spider mesh's 1024x1024 trilinear frame
/// took 0.7 % more instructions with runs from 5 quads than from 17).
pub(super) const INTERIOR_MIN_QUADS: i64 = 16;

/// The quads `first..end` of a row of `quads` that can have a lane inside every edge: quad
/// k is wholly outside edge i when even its largest lane value,
/// `row_w[i] + k * step[i] + jitter_max[i] + highest[i]`, is negative. The bound is
/// conservative (each quad in the span is still tested exactly), so skipping the rest
/// changes no pixel; it saves walking the empty part of the bounding box, most of it for
/// long thin triangles.
#[inline(always)]
pub(super) fn quad_span(
    row_w: &[i64; 3],
    step: &[i64; 3],
    jitter_max: &[i64; 3],
    highest: &[i64; 3],
    quads: i64,
) -> (i64, i64) {
    if quads <= SPAN_MIN_QUADS {
        return (0, quads);
    }
    let (mut first, mut end) = (0, quads);
    for i in 0..3 {
        // The largest lane value at quad k is top + k * step[i].
        let top = row_w[i] + jitter_max[i] + highest[i];
        match step[i].signum() {
            // Rising to the right: inside from the first k with top + k * step >= 0.
            1 if top < 0 => first = first.max((-top + step[i] - 1) / step[i]),
            1 => {}
            // Falling: inside up to the last k with top + k * step >= 0.
            -1 if top < 0 => end = 0,
            -1 => end = end.min(top / -step[i] + 1),
            // Constant along the row.
            _ if top < 0 => end = 0,
            _ => {}
        }
    }
    (first, end.max(first))
}

/// The quads `first..end` of a row, within `bounds` (the quads whose two columns lie in
/// the bounding box and the region), whose every lane is inside every edge: quad k is in
/// the run when even its smallest lane value, `row_w[i] + k * step[i] + lowest[i]`, is not
/// negative, for each edge i (`row_w` with the sample offset's part, one for every quad).
/// Exact: these are the quads whose lane-by-lane test gives all four lanes, so the raster
/// loop skips the test for them (the test and the bounds' masks were a tenth of a nearest
/// quad's instructions).
#[inline(always)]
pub(super) fn interior_run(
    row_w: &[i64; 3],
    step: &[i64; 3],
    lowest: &[i64; 3],
    bounds: (i64, i64),
) -> (i64, i64) {
    let (mut first, mut end) = bounds;
    for i in 0..3 {
        // The smallest lane value at quad k is low + k * step[i].
        let low = row_w[i] + lowest[i];
        match step[i].signum() {
            // Rising: inside from the first k with low + k * step >= 0.
            1 if low < 0 => first = first.max((-low + step[i] - 1) / step[i]),
            1 => {}
            // Falling: inside up to the last k with low + k * step >= 0.
            -1 if low < 0 => end = 0,
            -1 => end = end.min(low / -step[i] + 1),
            // Constant along the row.
            _ if low < 0 => end = 0,
            _ => {}
        }
    }
    (first, end.max(first))
}
