//! A labelled contact sheet: images in rows and columns, each column's label above it and each
//! row's to its left, a title above all (a two-axis sweep: one axis across, the other down).
use super::{draw_err, font, render_png_on, thumbnail};
use crate::Result;
use image::{imageops, Rgb, RgbImage};
use plotters::prelude::*;
use std::path::Path;

const HEAD: u32 = 44;
const COL_H: u32 = 28;
const GAP: u32 = 8;
const LABEL_PX: f64 = 16.0;

/// A generous width for `text` at LABEL_PX (DejaVu Sans averages about 0.55 em per character).
fn text_w(text: &str) -> u32 {
    (text.chars().count() as f64 * LABEL_PX * 0.62).ceil() as u32
}

/// Writes the sheet: `cells` are ((row, column), image), each scaled to at most `tile_w`
/// pixels wide (aspect kept, the first image's shape for all); a cell left out stays white.
pub fn grid_sheet(
    path: &Path,
    title: &str,
    cols: &[String],
    rows: &[String],
    cells: &[((usize, usize), RgbImage)],
    tile_w: u32,
) -> Result<()> {
    let (tw, th) = cells.first().map_or((1, 1), |c| thumbnail(&c.1, tile_w).dimensions());
    let left = rows.iter().map(|r| text_w(r)).max().unwrap_or(0) + 2 * GAP;
    let (cw, ch) = (tw + GAP, th + GAP);
    let (n_cols, n_rows) = (cols.len().max(1) as u32, rows.len().max(1) as u32);
    let width = (left + n_cols * cw + GAP).max(text_w(title) * 5 / 4 + 2 * GAP);
    let mut base = RgbImage::from_pixel(width, HEAD + COL_H + n_rows * ch, Rgb([255, 255, 255]));
    let at = |r: usize, c: usize| (left + c as u32 * cw, HEAD + COL_H + r as u32 * ch);
    for ((r, c), img) in cells {
        let small = if img.dimensions() == (tw, th) { img.clone() } else { imageops::resize(img, tw, th, imageops::FilterType::Triangle) };
        let (x, y) = at(*r, *c);
        imageops::replace(&mut base, &small, x as i64, y as i64);
    }
    render_png_on(path, base, |area| {
        area.draw(&Text::new(title.to_string(), (GAP as i32, 12), font(20.0))).map_err(draw_err)?;
        for (c, label) in cols.iter().enumerate() {
            let (x, y) = at(0, c);
            // Centred over its column where it fits, else from the column's left edge.
            let dx = tw.saturating_sub(text_w(label)) / 2;
            area.draw(&Text::new(label.clone(), ((x + dx) as i32, (y - COL_H + 4) as i32), font(LABEL_PX))).map_err(draw_err)?;
        }
        for (r, label) in rows.iter().enumerate() {
            let (_, y) = at(r, 0);
            area.draw(&Text::new(label.clone(), (GAP as i32, (y + th / 2 - 8) as i32), font(LABEL_PX))).map_err(draw_err)?;
        }
        Ok(())
    })
}
