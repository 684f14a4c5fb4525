//! A contact sheet: images in a grid, each with its label beneath, a title above.
use super::{draw_err, font, render_png_on};
use crate::Result;
use image::{imageops, Rgb, RgbImage};
use plotters::prelude::*;
use std::path::Path;

const LABEL_H: u32 = 30;
const HEAD: u32 = 44;
const GAP: u32 = 8;

/// `img` as a tile `tile_w` wide (at most its own width), as `contact_sheet` scales it: a
/// caller that keeps many tiles keeps these instead of whole frames.
pub fn thumbnail(img: &RgbImage, tile_w: u32) -> RgbImage {
    let (w0, h0) = img.dimensions();
    let tw = tile_w.min(w0).max(1);
    let th = ((h0 as u64 * tw as u64) / w0.max(1) as u64).max(1) as u32;
    if (w0, h0) == (tw, th) {
        img.clone()
    } else {
        imageops::resize(img, tw, th, imageops::FilterType::Triangle)
    }
}

/// Writes the sheet: tiles scaled to at most `tile_w` pixels wide (aspect kept), `cols` per row.
pub fn contact_sheet(path: &Path, title: &str, tiles: &[(String, RgbImage)], cols: usize, tile_w: u32) -> Result<()> {
    let cols = cols.clamp(1, tiles.len().max(1)) as u32;
    let rows = (tiles.len() as u32).div_ceil(cols).max(1);
    let (w0, h0) = tiles.first().map_or((1, 1), |t| t.1.dimensions());
    let tw = tile_w.min(w0).max(1);
    let th = ((h0 as u64 * tw as u64) / w0.max(1) as u64).max(1) as u32;
    let (cw, ch) = (tw + GAP, th + LABEL_H + GAP);
    let mut base = RgbImage::from_pixel(cols * cw + GAP, HEAD + rows * ch, Rgb([255, 255, 255]));
    for (k, (_, img)) in tiles.iter().enumerate() {
        let small = if img.dimensions() == (tw, th) { img.clone() } else { imageops::resize(img, tw, th, imageops::FilterType::Triangle) };
        let (c, r) = (k as u32 % cols, k as u32 / cols);
        imageops::replace(&mut base, &small, (GAP + c * cw) as i64, (HEAD + r * ch) as i64);
    }
    render_png_on(path, base, |area| {
        area.draw(&Text::new(title.to_string(), (GAP as i32, 12), font(20.0))).map_err(draw_err)?;
        for (k, (label, _)) in tiles.iter().enumerate() {
            let (c, r) = (k as u32 % cols, k as u32 / cols);
            let at = ((GAP + c * cw) as i32, (HEAD + r * ch + th + 6) as i32);
            area.draw(&Text::new(label.clone(), at, font(16.0))).map_err(draw_err)?;
        }
        Ok(())
    })
}
