//! Images computed in parallel by tiles or rows, each seeding its own random numbers so that
//! the image does not depend on the thread count.

use glam::Vec3;
use lucent_formats::image::HdrImage;
use rayon::prelude::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// An image of `size` (width, height) whose pixel (x, y) (top-left origin) is `pixel(x, y)`,
/// computed in parallel by rows; `progress(done, total)` is called with pixel counts as rows
/// finish. Each pixel must seed its own random numbers, so that the image does not depend on the
/// thread count.
pub fn parallel_image(
    size: (u32, u32),
    progress: &(dyn Fn(u64, u64) + Sync),
    pixel: &(dyn Fn(u32, u32) -> Vec3 + Sync),
) -> HdrImage {
    parallel_tiles(size, (size.0, 1), progress, &|x0, y, (w, _)| {
        (x0..x0 + w).map(|x| pixel(x, y)).collect()
    })
}

/// An image of `size` (width, height) computed in parallel by tiles of `tile` pixels (smaller at
/// the right and bottom edges): `tile_pixels(x, y, (w, h))` returns the `w x h` pixels, row by
/// row, of the tile whose top-left pixel is (x, y). `progress(done, total)` is called with pixel
/// counts as tiles finish. Each tile must seed its own random numbers, so that the image does
/// not depend on the thread count.
pub(super) fn parallel_tiles(
    size: (u32, u32),
    tile: (u32, u32),
    progress: &(dyn Fn(u64, u64) + Sync),
    tile_pixels: &(dyn Fn(u32, u32, (u32, u32)) -> Vec<Vec3> + Sync),
) -> HdrImage {
    let (w, h) = size;
    let (tw, th) = (tile.0.max(1), tile.1.max(1));
    let columns = w.div_ceil(tw);
    let total = u64::from(w) * u64::from(h);
    let done = AtomicU64::new(0);
    // (top-left pixel, extent, pixels) of each tile.
    type Tile = ((u32, u32), (u32, u32), Vec<Vec3>);
    let tiles: Vec<Tile> = (0..columns * h.div_ceil(th))
        .into_par_iter()
        .map(|t| {
            let (x, y) = (t % columns * tw, t / columns * th);
            let extent = (tw.min(w - x), th.min(h - y));
            let pixels = tile_pixels(x, y, extent);
            let n = u64::from(extent.0) * u64::from(extent.1);
            progress(done.fetch_add(n, Ordering::Relaxed) + n, total);
            ((x, y), extent, pixels)
        })
        .collect();
    let mut image = HdrImage::new(w as usize, h as usize);
    for ((x, y), (tw, _), pixels) in tiles {
        for (k, p) in pixels.into_iter().enumerate() {
            let (px, py) = (x + k as u32 % tw, y + k as u32 / tw);
            image.pixels[py as usize * w as usize + px as usize] = p.into();
        }
    }
    image
}
