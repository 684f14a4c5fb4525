//! Colour-mapped images: a grid of colours (a per-pixel error map, or a function of two
//! angles on axes), and beneath it the colour bar with its ticks labelled.
use super::{axes_chart, draw_err, font, render_png, rgb, Area, AxesStyle, Axis};
use crate::Result;
use plotters::prelude::*;
use std::path::Path;

/// Colours in rows from the top.
pub struct Grid {
    pub width: u32,
    pub height: u32,
    pub colors: Vec<[u8; 3]>,
}

/// The bar: its axis (plot units, as `Axis`), and how a value there maps to a colour is `ramp`
/// of its position from `lo` to `hi`.
pub struct ColorBar {
    pub axis: Axis,
    pub notes: Vec<String>,
}

/// The colour of an exact zero: apart from the ramp.
pub const EXACT_ZERO: [u8; 3] = [90, 90, 90];

/// A perceptually ordered colour ramp (viridis, sampled at 5 stops), t in [0, 1].
pub fn ramp(t: f64) -> [u8; 3] {
    const STOPS: [[f64; 3]; 5] = [[68.0, 1.0, 84.0], [59.0, 82.0, 139.0], [33.0, 145.0, 140.0], [94.0, 201.0, 98.0], [253.0, 231.0, 37.0]];
    let t = t.clamp(0.0, 1.0) * 4.0;
    let i = (t.floor() as usize).min(3);
    let f = t - i as f64;
    let mut c = [0u8; 3];
    for k in 0..3 {
        c[k] = (STOPS[i][k] + (STOPS[i + 1][k] - STOPS[i][k]) * f).round() as u8;
    }
    c
}

impl ColorBar {
    /// The colour of a value in plot units.
    pub fn color(&self, v: f64) -> [u8; 3] {
        ramp((v - self.axis.lo) / (self.axis.hi - self.axis.lo))
    }
}

const BAR_H: u32 = 96;

/// Writes the image with its colour bar. Without `axes` the grid is drawn pixel for pixel (an
/// error map of a render); with them it is scaled into a square chart with labelled axes.
pub fn heat_image(path: &Path, title: Option<&str>, grid: &Grid, axes: Option<(&Axis, &Axis)>, bar: &ColorBar) -> Result<()> {
    let head = if title.is_some() { 40 } else { 0 };
    let (w, body_h) = match axes {
        None => (grid.width.max(520), grid.height),
        Some(_) => (640, 600),
    };
    let notes_h = 20 * bar.notes.len() as u32;
    render_png(path, (w, head + body_h + BAR_H + notes_h), |root| {
        let (top, rest) = root.split_vertically(head);
        if let Some(t) = title {
            top.draw(&Text::new(t.to_string(), (14, 10), font(20.0))).map_err(draw_err)?;
        }
        let (body, below) = rest.split_vertically(body_h);
        match axes {
            None => draw_pixels(&body, grid)?,
            Some((x, y)) => draw_cells(&body, grid, x, y)?,
        }
        let (bar_area, notes_area) = below.split_vertically(BAR_H);
        draw_bar(&bar_area, bar)?;
        for (k, n) in bar.notes.iter().enumerate() {
            let grey = RGBColor(70, 70, 70);
            notes_area.draw(&Text::new(n.clone(), (14, 20 * k as i32), font(15.0).color(&grey))).map_err(draw_err)?;
        }
        Ok(())
    })
}

fn draw_pixels(area: &Area, grid: &Grid) -> Result<()> {
    area.fill(&BLACK).map_err(draw_err)?;
    for (i, c) in grid.colors.iter().enumerate() {
        let (x, y) = ((i as u32 % grid.width) as i32, (i as u32 / grid.width) as i32);
        area.draw_pixel((x, y), &rgb(*c)).map_err(draw_err)?;
    }
    Ok(())
}

pub(super) fn draw_cells(area: &Area, grid: &Grid, x: &Axis, y: &Axis) -> Result<()> {
    let style = AxesStyle { label_px: 15.0, desc_px: 17.0, grid: None };
    let mut chart =
        axes_chart(ChartBuilder::on(area).margin(16).margin_right(40).x_label_area_size(50).y_label_area_size(60), x, y, &style)?;
    let (dx, dy) = ((x.hi - x.lo) / grid.width as f64, (y.hi - y.lo) / grid.height as f64);
    let cells = grid.colors.iter().enumerate().map(|(i, c)| {
        let (cx, cy) = ((i as u32 % grid.width) as f64, (i as u32 / grid.width) as f64);
        // Row 0 is the top: the largest y.
        let (x0, y1) = (x.lo + cx * dx, y.hi - cy * dy);
        Rectangle::new([(x0, y1), (x0 + dx, y1 - dy)], rgb(*c).filled())
    });
    chart.draw_series(cells).map_err(draw_err)?;
    Ok(())
}

pub(super) fn draw_bar(area: &Area, bar: &ColorBar) -> Result<()> {
    let a = &bar.axis;
    let mut chart = ChartBuilder::on(area)
        .margin(10)
        .margin_left(30)
        .margin_right(30)
        .x_label_area_size(50)
        .build_cartesian_2d(a.coord(), 0.0..1.0)
        .map_err(draw_err)?;
    let f = |v: &f64| a.label_of(*v);
    chart
        .configure_mesh()
        .disable_mesh()
        .disable_y_axis()
        .x_desc(&a.label)
        .x_label_formatter(&f)
        .label_style(font(15.0))
        .axis_desc_style(font(16.0))
        .draw()
        .map_err(draw_err)?;
    let n = 256;
    let step = (a.hi - a.lo) / n as f64;
    let strips = (0..n).map(|k| {
        let v = a.lo + k as f64 * step;
        Rectangle::new([(v, 0.0), (v + step, 1.0)], rgb(ramp((k as f64 + 0.5) / n as f64)).filled())
    });
    chart.draw_series(strips).map_err(draw_err)?;
    Ok(())
}
