//! Screen tiles and triangle binning: the unit of parallel work.
//!
//! The image is cut into tiles ([`TileGrid`]); every set-up triangle is listed in the bin
//! of each tile its bounding box (grown by the pixel filter's margin) touches. A tile is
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
}

impl TileGrid {
    pub fn new(width: i32, height: i32, margin: i32) -> Self {
        let (w, h) = if margin == 0 { (64, 16) } else { (32, 32) };
        TileGrid {
            w,
            h,
            tiles_x: (width + w - 1) / w,
            tiles_y: (height + h - 1) / h,
        }
    }

    pub fn count(&self) -> i32 {
        self.tiles_x * self.tiles_y
    }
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
    pub fn new(grid: &TileGrid, t: i32, w: i32, h: i32, margin: i32) -> Self {
        let (tx, ty) = (t % grid.tiles_x, t / grid.tiles_x);
        let (x0, y0) = (tx * grid.w, ty * grid.h);
        let (x1, y1) = ((x0 + grid.w).min(w), (y0 + grid.h).min(h));
        TileRect {
            x0,
            y0,
            x1,
            y1,
            rx0: ((x0 - margin).max(0)) & !1,
            ry0: ((y0 - margin).max(0)) & !1,
            rx1: (x1 + margin).min(w),
            ry1: (y1 + margin).min(h),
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

/// For every tile of `grid`, the indices of the triangles whose bounding box, grown by
/// `margin` pixels, touches it (in triangle order, which is draw order).
pub(crate) fn bin_triangles(
    triangles: &[SetupTriangle],
    grid: &TileGrid,
    margin: i32,
) -> Vec<Vec<u32>> {
    let mut bins = vec![Vec::new(); grid.count() as usize];
    for (i, t) in triangles.iter().enumerate() {
        let [x0, y0, x1, y1] = t.bbox;
        let tx0 = ((x0 - margin).max(0) / grid.w).min(grid.tiles_x - 1);
        let ty0 = ((y0 - margin).max(0) / grid.h).min(grid.tiles_y - 1);
        let tx1 = ((x1 - 1 + margin) / grid.w).min(grid.tiles_x - 1);
        let ty1 = ((y1 - 1 + margin) / grid.h).min(grid.tiles_y - 1);
        for ty in ty0..=ty1 {
            for tx in tx0..=tx1 {
                bins[(ty * grid.tiles_x + tx) as usize].push(i as u32);
            }
        }
    }
    bins
}
