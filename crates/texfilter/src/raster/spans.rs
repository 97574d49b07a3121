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
    let mut range = (0, quads);
    for i in 0..3 {
        // The largest lane value at quad k is top + k * step[i].
        let top = row_w[i] + jitter_max[i] + highest[i];
        range = not_negative_within(range, top, step[i]);
    }
    (range.0, range.1.max(range.0))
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
    let mut range = bounds;
    for i in 0..3 {
        // The smallest lane value at quad k is low + k * step[i].
        let low = row_w[i] + lowest[i];
        range = not_negative_within(range, low, step[i]);
    }
    (range.0, range.1.max(range.0))
}

/// `first..end` narrowed to the k where `value + k * step >= 0` (a rising value from the
/// first such k, a falling one up to the last; the end may fall below the start, which the
/// callers clamp).
#[inline(always)]
fn not_negative_within((first, end): (i64, i64), value: i64, step: i64) -> (i64, i64) {
    match step.signum() {
        1 if value < 0 => (first.max((-value + step - 1) / step), end),
        1 => (first, end),
        -1 if value < 0 => (first, 0),
        -1 => (first, end.min(value / -step + 1)),
        // Constant along the row.
        _ if value < 0 => (first, 0),
        _ => (first, end),
    }
}
