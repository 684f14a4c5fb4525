//! Colour-mapped images side by side on the same axes, each with its title above and its own
//! colour bar below (a histogram, its expectation and their difference).
use super::colorbar::{draw_bar, draw_cells};
use super::{draw_err, font, render_png, Axis, ColorBar, Grid};
use crate::Result;
use plotters::prelude::*;
use std::path::Path;

/// One panel: its title, its colours and its bar.
pub struct HeatPanel<'a> {
    pub title: String,
    pub grid: &'a Grid,
    pub bar: ColorBar,
}

const PANEL_W: u32 = 560;
const TITLE_H: u32 = 34;
const BODY_H: u32 = 440;
const BAR_H: u32 = 96;

/// Writes the panels in a row under `title`, with `notes` (grey lines) at the bottom.
pub fn heat_panels(path: &Path, title: &str, panels: &[HeatPanel], x: &Axis, y: &Axis, notes: &[String]) -> Result<()> {
    let head = 40;
    let notes_h = 20 * notes.len() as u32 + 8;
    let w = PANEL_W * panels.len().max(1) as u32;
    render_png(path, (w, head + TITLE_H + BODY_H + BAR_H + notes_h), |root| {
        let (top, rest) = root.split_vertically(head);
        top.draw(&Text::new(title.to_string(), (14, 10), font(20.0))).map_err(draw_err)?;
        let (row, notes_area) = rest.split_vertically(TITLE_H + BODY_H + BAR_H);
        let columns = row.split_evenly((1, panels.len().max(1)));
        for (p, area) in panels.iter().zip(&columns) {
            let (t, body) = area.split_vertically(TITLE_H);
            t.draw(&Text::new(p.title.clone(), (70, 8), font(17.0))).map_err(draw_err)?;
            let (cells, bar) = body.split_vertically(BODY_H);
            draw_cells(&cells, p.grid, x, y)?;
            draw_bar(&bar, &p.bar)?;
        }
        for (k, n) in notes.iter().enumerate() {
            let grey = RGBColor(70, 70, 70);
            notes_area.draw(&Text::new(n.clone(), (14, 4 + 20 * k as i32), font(15.0).color(&grey))).map_err(draw_err)?;
        }
        Ok(())
    })
}
