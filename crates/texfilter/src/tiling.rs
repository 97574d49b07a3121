//! Screen tiles and triangle binning: the unit of parallel work.
//!
//! The image is cut into tiles ([`TileGrid`]); every set-up triangle is listed in the bin
//! of each tile its bounding box (grown by the pixel filter's margin) touches and whose
//! region it can reach ([`bin_triangles`]). A tile is
//! then rendered by one task from its bin alone, so tiles never share pixels and the
//! result does not depend on which thread renders which tile.

use crate::raster::quads::PixelRect;
use crate::raster::SetupTriangle;

/// Screen tiles: width x height in pixels, and how many across and down.
///
/// The shape depends on the pixel filter's margin. With no margin (the box filter) tiles
/// are 64x16: the image is row-major, so a tile's rows are separate 4 KiB-apart runs of
/// the output, and each run costs cache-set and TLB pressure when it is first written;
/// wide short tiles write a quarter as many runs (measured: trilinear 1024x1024, one
/// thread, 47 -> 40 ms against 32x32). Wider filters render a margin around every tile,
/// which square tiles keep smallest: 32x32 (the 512-sample reference is 5-10 % slower at
/// 64x16).
#[derive(Clone, Copy, Debug)]
pub(crate) struct TileGrid {
    pub w: i32,
    pub h: i32,
    pub tiles_x: i32,
    pub tiles_y: i32,
    /// The framebuffer's size in pixels.
    pub width: i32,
    pub height: i32,
    /// The pixel filter's margin: each tile's region reaches this far past it.
    pub margin: i32,
}

impl TileGrid {
    pub fn new(width: i32, height: i32, margin: i32) -> Self {
        let (w, h) = if margin == 0 { (64, 16) } else { (32, 32) };
        TileGrid {
            w,
            h,
            tiles_x: (width + w - 1) / w,
            tiles_y: (height + h - 1) / h,
            width,
            height,
            margin,
        }
    }

    /// The columns `rx0..rx1` of the region rendered for the tiles of column `tx`
    /// ([`TileRect::region`]).
    fn region_cols(&self, tx: i32) -> (i32, i32) {
        region_span(self.width, self.w, tx, self.margin)
    }

    /// The rows `ry0..ry1` of the region rendered for the tiles of row `ty`.
    fn region_rows(&self, ty: i32) -> (i32, i32) {
        region_span(self.height, self.h, ty, self.margin)
    }

    pub fn count(&self) -> i32 {
        self.tiles_x * self.tiles_y
    }
}

/// Along one axis of `size` pixels cut into tiles of `tile`: tile `t`'s region, grown by
/// `margin` and clipped, from a quad boundary.
fn region_span(size: i32, tile: i32, t: i32, margin: i32) -> (i32, i32) {
    let start = t * tile;
    let end = (start + tile).min(size);
    (((start - margin).max(0)) & !1, (end + margin).min(size))
}

/// A tile and the region rendered for it (the tile plus the filter margin, aligned to
/// whole quads and clipped to the framebuffer).
pub(crate) struct TileRect {
    pub x0: i32,
    pub y0: i32,
    pub x1: i32,
    pub y1: i32,
    pub rx0: i32,
    pub ry0: i32,
    pub rx1: i32,
    pub ry1: i32,
}

impl TileRect {
    pub fn new(grid: &TileGrid, t: i32) -> Self {
        let (tx, ty) = (t % grid.tiles_x, t / grid.tiles_x);
        let (x0, y0) = (tx * grid.w, ty * grid.h);
        let (x1, y1) = (
            (x0 + grid.w).min(grid.width),
            (y0 + grid.h).min(grid.height),
        );
        let (rx0, rx1) = grid.region_cols(tx);
        let (ry0, ry1) = grid.region_rows(ty);
        TileRect {
            x0,
            y0,
            x1,
            y1,
            rx0,
            ry0,
            rx1,
            ry1,
        }
    }

    /// The region rendered for the tile: the tile plus the margin, from a quad boundary.
    pub fn region(&self) -> PixelRect {
        PixelRect {
            x0: self.rx0,
            y0: self.ry0,
            x1: self.rx1,
            y1: self.ry1,
        }
    }
}

/// One parallel task's set-up triangles, all of one draw, and their varyings.
#[derive(Default)]
pub(crate) struct SetupChunk {
    pub triangles: Vec<SetupTriangle>,
    /// `varying_count` entries per triangle, in the triangles' order: what
    /// [`SetupTriangle::new`] appends.
    pub varyings: Vec<[f32; 3]>,
    /// The draw's varying count.
    pub varying_count: usize,
}

impl SetupChunk {
    /// Empties the chunk for a draw with `varying_count` varyings, keeping its buffers.
    pub fn clear(&mut self, varying_count: usize) {
        self.triangles.clear();
        self.varyings.clear();
        self.varying_count = varying_count;
    }

    /// Triangle `i` and its varyings.
    #[inline(always)]
    pub fn get(&self, i: usize) -> (&SetupTriangle, &[[f32; 3]]) {
        let n = self.varying_count;
        (&self.triangles[i], &self.varyings[i * n..(i + 1) * n])
    }

    fn is_empty(&self) -> bool {
        self.triangles.is_empty()
    }
}

/// The set-up triangles of a frame, in draw order, kept in the chunks the parallel setup
/// produced them in: concatenating them copied every triangle once more and faulted in a
/// second list as large, 15 % and 9 % of the 2-million-triangle frame. A triangle's id,
/// what the bins hold, is its place in draw order; a bin's ids ascend, so
/// [`TriangleList::in_bin`] finds each one's chunk by stepping forward.
#[derive(Default)]
pub(crate) struct TriangleList {
    chunks: Vec<SetupChunk>,
    /// The id of each chunk's first triangle.
    starts: Vec<u32>,
    len: u32,
    /// Empty chunks pushed, kept for their buffers ([`TriangleList::take_buffers`]).
    spare: Vec<SetupChunk>,
}

impl TriangleList {
    /// Appends a chunk.
    pub fn push_chunk(&mut self, chunk: SetupChunk) {
        if chunk.is_empty() {
            self.spare.push(chunk);
            return;
        }
        debug_assert_eq!(
            chunk.varyings.len(),
            chunk.triangles.len() * chunk.varying_count
        );
        let n = u32::try_from(chunk.triangles.len()).ok();
        // (Over 2^32 triangles is over 700 GB of set-up triangles.)
        let len = n.and_then(|n| self.len.checked_add(n));
        self.starts.push(self.len);
        self.len = len.expect("fewer than 2^32 set-up triangles");
        self.chunks.push(chunk);
    }

    /// Empties the list and hands back every chunk's buffers, emptied with their capacity
    /// kept, for the next frame's setup to fill: a 2-million-triangle frame set up into
    /// fresh buffers faulted in about 100 MB, a quarter of its time in the kernel.
    pub fn take_buffers(&mut self) -> Vec<SetupChunk> {
        self.starts.clear();
        self.len = 0;
        let mut buffers = std::mem::take(&mut self.chunks);
        buffers.append(&mut self.spare);
        for b in &mut buffers {
            b.clear(0);
        }
        buffers
    }

    /// Every triangle with its id, in draw order.
    pub fn iter(&self) -> impl Iterator<Item = (u32, &SetupTriangle)> {
        self.chunks
            .iter()
            .zip(&self.starts)
            .flat_map(|(chunk, &start)| {
                chunk
                    .triangles
                    .iter()
                    .enumerate()
                    .map(move |(i, t)| (start + i as u32, t))
            })
    }

    /// The triangles of a bin (ids in ascending order, as [`bin_triangles`] lists them),
    /// each with its varyings.
    #[inline(always)]
    pub fn in_bin<'a>(&'a self, bin: &'a [u32]) -> BinTriangles<'a> {
        BinTriangles {
            list: self,
            ids: bin,
            next: 0,
            chunk: 0,
        }
    }
}

/// [`TriangleList::in_bin`]'s iterator: the chunk of the last id found is where the search
/// for the next one starts.
pub(crate) struct BinTriangles<'a> {
    list: &'a TriangleList,
    ids: &'a [u32],
    next: usize,
    chunk: usize,
}

impl<'a> Iterator for BinTriangles<'a> {
    type Item = (&'a SetupTriangle, &'a [[f32; 3]]);

    #[inline(always)]
    fn next(&mut self) -> Option<Self::Item> {
        let id = *self.ids.get(self.next)?;
        self.next += 1;
        let starts = &self.list.starts;
        if id < starts[self.chunk] {
            self.chunk = 0; // not ascending (bins always are): search from the start
        }
        while self.chunk + 1 < starts.len() && id >= starts[self.chunk + 1] {
            self.chunk += 1;
        }
        Some(self.list.chunks[self.chunk].get((id - starts[self.chunk]) as usize))
    }
}

/// The triangles of each tile ([`bin_triangles`]), and which tiles some triangle's bounds
/// reach.
#[derive(Default)]
pub(crate) struct Bins {
    lists: Vec<Vec<u32>>,
    reached: Vec<bool>,
}

impl Bins {
    /// Tile `t`'s triangle ids, `None` where no triangle's margin-widened bounding box
    /// touches it: only such a tile is written as the clear colour without a pass. A tile
    /// that some bounds reach but whose triangles were all left out runs its passes, with
    /// none: their resolve gives the clear colour within a few ulps, not exactly, and
    /// writing it exactly would change those bits.
    pub fn get(&self, t: i32) -> Option<&[u32]> {
        let t = t as usize;
        self.reached[t].then_some(&self.lists[t][..])
    }
}

/// For every tile of `grid`, the ids of the triangles whose bounding box, grown by
/// the grid's margin, touches it and that can cover a sample of the tile's region (in
/// triangle order, which is draw order), into `bins` (resized to the tile count; each bin's
/// buffer reused), and per tile whether any triangle's grown bounding box touches it,
/// binned there or not ([`Bins::get`]).
///
/// A triangle whose bounds reach over several tiles is tested against each tile's region
/// ([`SetupTriangle::may_cover`]) and left out of the bins of those it cannot reach: a
/// third of the spider mesh's (triangle, tile) pairs at 1024x1024, the thin legs'
/// bounding boxes over tiles beside them, covered no quad, and their calls walked a third
/// of the raster loop's rows. Leaving one out changes no pixel: it has no sample there.
pub(crate) fn bin_triangles(triangles: &TriangleList, grid: &TileGrid, bins: &mut Bins) {
    let margin = grid.margin;
    let Bins {
        lists: bins,
        reached,
    } = bins;
    bins.resize_with(grid.count() as usize, Vec::new);
    for bin in bins.iter_mut() {
        bin.clear();
    }
    reached.clear();
    reached.resize(grid.count() as usize, false);
    for (id, t) in triangles.iter() {
        let [x0, y0, x1, y1] = t.bbox;
        let tx0 = ((x0 - margin).max(0) / grid.w).min(grid.tiles_x - 1);
        let ty0 = ((y0 - margin).max(0) / grid.h).min(grid.tiles_y - 1);
        let tx1 = ((x1 - 1 + margin) / grid.w).min(grid.tiles_x - 1);
        let ty1 = ((y1 - 1 + margin) / grid.h).min(grid.tiles_y - 1);
        if tx0 == tx1 && ty0 == ty1 {
            // One tile: its bounds hold a sample of the region (setup keeps no others).
            let t = (ty0 * grid.tiles_x + tx0) as usize;
            bins[t].push(id);
            reached[t] = true;
            continue;
        }
        for ty in ty0..=ty1 {
            let (ry0, ry1) = grid.region_rows(ty);
            for tx in tx0..=tx1 {
                let (rx0, rx1) = grid.region_cols(tx);
                let tile = (ty * grid.tiles_x + tx) as usize;
                reached[tile] = true;
                if t.may_cover(rx0, ry0, rx1, ry1) {
                    bins[tile].push(id);
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::raster::{CullMode, SampleSpread, Viewport, WindowVertex};

    /// The varyings of the triangle tagged `tag`, when its chunk has `n`: distinct values.
    fn tag_varyings(tag: u32, n: usize) -> Vec<[f32; 3]> {
        let t = tag as f32;
        [t, -t, t + 0.5][..n].iter().map(|&f| [f; 3]).collect()
    }

    /// Appends a small triangle tagged with `tag` in its draw field, with the chunk's count
    /// of varyings ([`tag_varyings`]).
    fn push_triangle(chunk: &mut SetupChunk, tag: u32) {
        let v = |x: f32, y: f32| WindowVertex {
            x,
            y,
            z: 0.5,
            q: 1.0,
        };
        let values: Vec<f32> = tag_varyings(tag, chunk.varying_count)
            .iter()
            .map(|f| f[0])
            .collect();
        let corners = [v(1.0, 1.0), v(9.0, 1.0), v(1.0, 9.0)];
        let t = SetupTriangle::new(
            corners,
            [&values[..]; 3],
            CullMode::None,
            Viewport {
                width: 16,
                height: 16,
                samples: SampleSpread::ANYWHERE,
            },
            tag,
            &mut chunk.varyings,
        );
        chunk.triangles.push(t.unwrap());
    }

    /// A chunk of the triangles tagged `tags`, with 3 varyings.
    fn chunk(tags: impl IntoIterator<Item = u32>) -> SetupChunk {
        let mut c = SetupChunk::default();
        c.clear(3);
        for tag in tags {
            push_triangle(&mut c, tag);
        }
        c
    }

    #[test]
    fn triangle_ids_find_every_triangle_and_its_varyings_in_draw_order() {
        // Chunks of many sizes, empty ones among them.
        let sizes = [3u32, 0, 40_000, 1, 0, 7, 4096];
        let mut list = TriangleList::default();
        let mut tag = 0;
        for n in sizes {
            list.push_chunk(chunk(tag..tag + n));
            tag += n;
        }
        let all: Vec<(u32, &SetupTriangle)> = list.iter().collect();
        assert_eq!(all.len() as u32, tag);
        for (k, (id, t)) in all.iter().enumerate() {
            assert_eq!((*id, t.draw), (k as u32, k as u32), "ids and draw order");
        }
        // A bin of ascending ids across chunk boundaries, one of every id, and one out of
        // order (which bins never are, but which must still find its triangles).
        let bins: [Vec<u32>; 3] = [
            vec![0, 2, 3, 40_002, 40_003, 40_004, 40_011, tag - 1],
            (0..tag).collect(),
            vec![40_011, 1, tag - 1, 0],
        ];
        for bin in bins {
            let found: Vec<(u32, Vec<[f32; 3]>)> = list
                .in_bin(&bin)
                .map(|(t, qf)| (t.draw, qf.to_vec()))
                .collect();
            let want: Vec<(u32, Vec<[f32; 3]>)> =
                bin.iter().map(|&id| (id, tag_varyings(id, 3))).collect();
            assert_eq!(found, want);
        }
    }

    #[test]
    fn a_list_hands_back_every_buffer_and_refills_like_a_new_one() {
        let mut list = TriangleList::default();
        list.push_chunk(chunk(0..5));
        let mut empty = SetupChunk::default();
        empty.triangles.reserve(9);
        list.push_chunk(empty); // empty: kept for its buffer
        list.push_chunk(chunk(5..7));
        let buffers = list.take_buffers();
        assert_eq!(buffers.len(), 3);
        assert!(buffers
            .iter()
            .all(|b| b.triangles.is_empty() && b.varyings.is_empty()));
        let mut capacities: Vec<usize> = buffers.iter().map(|b| b.triangles.capacity()).collect();
        capacities.sort_unstable();
        assert!(capacities[0] >= 2 && capacities[1] >= 5 && capacities[2] >= 9);
        assert_eq!(list.iter().count(), 0, "the list is empty after");
        // Refilled from those buffers for draws of 1, 0 and 2 varyings, it lists ids from 0
        // again, each with its new draw's varyings.
        let counts = [1, 0, 2];
        for (k, mut b) in buffers.into_iter().enumerate() {
            b.clear(counts[k]);
            for i in 0..2 {
                push_triangle(&mut b, 10 * k as u32 + i);
            }
            list.push_chunk(b);
        }
        let ids: Vec<(u32, u32)> = list.iter().map(|(id, t)| (id, t.draw)).collect();
        assert_eq!(ids, [(0, 0), (1, 1), (2, 10), (3, 11), (4, 20), (5, 21)]);
        let found: Vec<Vec<[f32; 3]>> = list
            .in_bin(&[0, 1, 2, 3, 4, 5])
            .map(|(_, qf)| qf.to_vec())
            .collect();
        let want: Vec<Vec<[f32; 3]>> = [(0, 1), (1, 1), (10, 0), (11, 0), (20, 2), (21, 2)]
            .map(|(tag, n)| tag_varyings(tag, n))
            .into();
        assert_eq!(found, want);
    }

    #[test]
    fn bins_reused_for_another_grid_hold_only_the_new_frame() {
        let mut list = TriangleList::default();
        list.push_chunk(chunk([0])); // pixels 1..9 square
        let mut bins = Bins {
            lists: vec![vec![7, 8, 9]; 40],
            reached: vec![false; 3],
        };
        bin_triangles(&list, &TileGrid::new(16, 16, 0), &mut bins);
        // One column of 64x16 tiles: the triangle in tile 0 alone.
        assert_eq!((bins.lists, bins.reached), (vec![vec![0u32]], vec![true]));
    }

    #[test]
    fn reached_tiles_are_those_a_grown_bounding_box_touches() {
        // Thin triangles over a 200x100 frame (the legs of a mesh), with and without a
        // filter margin: `reached` must be exactly the tiles a triangle's grown bounds
        // touch (the tiles that may not be written as the clear colour without a pass),
        // each bin a subset of them, and some of those tiles' bins left empty.
        let (w, h) = (200, 100);
        let v = |x: f32, y: f32| WindowVertex {
            x,
            y,
            z: 0.5,
            q: 1.0,
        };
        let viewport = Viewport {
            width: w as u32,
            height: h as u32,
            samples: SampleSpread::ANYWHERE,
        };
        let mut chunk = SetupChunk::default();
        chunk.clear(0);
        for k in 0..12 {
            let (x, y) = (5.0 + 15.0 * k as f32, 3.0 + 7.0 * k as f32);
            let corners = [v(x, y), v(x + 190.0 - 14.0 * k as f32, 95.0), v(x + 2.0, y)];
            let t = SetupTriangle::new(
                corners,
                [&[]; 3],
                CullMode::None,
                viewport,
                0,
                &mut chunk.varyings,
            );
            chunk.triangles.extend(t);
        }
        let mut list = TriangleList::default();
        list.push_chunk(chunk);
        let mut emptied = 0;
        for margin in [0, 2] {
            let grid = TileGrid::new(w, h, margin);
            let mut binned = Bins::default();
            bin_triangles(&list, &grid, &mut binned);
            let Bins {
                lists: bins,
                reached,
            } = binned;
            for t in 0..grid.count() {
                let (tx, ty) = (t % grid.tiles_x, t / grid.tiles_x);
                let (x0, y0) = (tx * grid.w, ty * grid.h);
                let (x1, y1) = ((x0 + grid.w).min(w), (y0 + grid.h).min(h));
                let touching: Vec<u32> = list
                    .iter()
                    .filter(|(_, tri)| {
                        let [bx0, by0, bx1, by1] = tri.bbox;
                        bx0 - margin < x1
                            && x0 < bx1 + margin
                            && by0 - margin < y1
                            && y0 < by1 + margin
                    })
                    .map(|(id, _)| id)
                    .collect();
                let t = t as usize;
                assert_eq!(
                    reached[t],
                    !touching.is_empty(),
                    "margin {margin}, tile {t}"
                );
                assert!(bins[t].iter().all(|id| touching.contains(id)), "tile {t}");
                if reached[t] && bins[t].is_empty() {
                    emptied += 1;
                }
            }
        }
        assert!(emptied > 0, "no tile had all its triangles left out");
    }
}
