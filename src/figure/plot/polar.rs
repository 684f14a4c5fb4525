//! Polar plots of a lobe in the plane of incidence: the upper half plane, the normal straight
//! up, an outgoing angle theta (degrees, negative on the light's side) at radius f(theta).
use super::axis::{linear_label, nice_ticks};
use super::legend::{self, Entry};
use super::{draw_err, font, render_png, rgb, Area, Mark, Series};
use crate::Result;
use plotters::prelude::*;
use plotters::style::text_anchor::{HPos, Pos, VPos};
use std::path::Path;

pub struct PolarPlot<'a> {
    pub title: &'a str,
    /// What the radius is ("BRDF x cos", say): the label of the radial ticks.
    pub r_label: &'a str,
    /// Points as (theta in degrees, radius >= 0).
    pub series: &'a [Series],
    /// Directions drawn from the origin to the rim (the light, the mirror direction).
    pub marks: &'a [Mark],
}

const W: u32 = 1000;
const HEAD: u32 = 50;
const MARGIN: u32 = 40;
// The chart spans [-R, R] x [-0.1 R, 1.1 R]: equal scales need height = 0.6 width.
const H: u32 = HEAD + 2 * MARGIN + (W - 2 * MARGIN) * 6 / 10;

fn xy(theta_deg: f64, r: f64) -> (f64, f64) {
    let t = theta_deg.to_radians();
    (r * t.sin(), r * t.cos())
}

/// Writes the polar plot; radii that are not finite or negative are left out.
pub fn polar(path: &Path, p: &PolarPlot) -> Result<()> {
    let rmax = p.series.iter().flat_map(|s| s.points.iter().map(|q| q.1)).filter(|r| r.is_finite()).fold(0.0, f64::max);
    let rings = nice_ticks(0.0, if rmax > 0.0 { rmax } else { 1.0 }, 4);
    let step = rings.get(1).copied().unwrap_or(1.0);
    let r = (rmax / step).ceil().max(1.0) * step;
    let entries: Vec<Entry> = p.series.iter().map(|s| Entry { name: s.name.clone(), color: s.color, marker: s.marker }).collect();
    let notes: Vec<String> = p.marks.iter().map(|m| m.label.clone()).collect();
    let lw = legend::width(&entries, &notes);
    render_png(path, (W + lw, H), |root| {
        let (head, body) = root.split_vertically(HEAD);
        head.draw(&Text::new(p.title.to_string(), (16, 14), font(22.0))).map_err(draw_err)?;
        let (chart_area, legend_area) = body.split_horizontally(W);
        draw_chart(&chart_area, p, r, step)?;
        let below = legend::draw(&legend_area, 10, &entries, &[])?;
        legend::draw_marks(&legend_area, below + 12, p.marks)
    })
}

fn draw_chart(area: &Area, p: &PolarPlot, r: f64, step: f64) -> Result<()> {
    let mut chart = ChartBuilder::on(area).margin(MARGIN).build_cartesian_2d(-r..r, -0.1 * r..1.1 * r).map_err(draw_err)?;
    let grid = RGBColor(215, 215, 215);
    let label = RGBColor(90, 90, 90);
    // Rings at round radii, labelled on the right half of the horizon.
    let mut k = 1.0;
    while k * step <= r * (1.0 + 1e-9) {
        let ring = (0..=180).map(|d| xy(d as f64 - 90.0, k * step));
        chart.draw_series(LineSeries::new(ring, grid.stroke_width(1))).map_err(draw_err)?;
        let text = linear_label(k * step);
        chart.draw_series([Text::new(text, (k * step, -0.02 * r), font(14.0).color(&label))]).map_err(draw_err)?;
        k += 1.0;
    }
    chart.draw_series([Text::new(p.r_label.to_string(), (0.02 * r, -0.07 * r), font(15.0).color(&label))]).map_err(draw_err)?;
    // Spokes every 30 degrees, labelled beyond the rim.
    for d in (-90..=90).step_by(30) {
        let (ex, ey) = xy(d as f64, r);
        chart.draw_series(LineSeries::new([(0.0, 0.0), (ex, ey)], grid.stroke_width(1))).map_err(draw_err)?;
        let (lx, ly) = xy(d as f64, r * 1.04);
        let style = font(15.0).color(&label).pos(Pos::new(HPos::Center, VPos::Bottom));
        chart.draw_series([Text::new(format!("{d}°"), (lx, ly), style)]).map_err(draw_err)?;
    }
    for m in p.marks {
        let (ex, ey) = xy(m.at, r);
        chart.draw_series(DashedLineSeries::new([(0.0, 0.0), (ex, ey)], 8, 6, rgb(m.color).stroke_width(2))).map_err(draw_err)?;
    }
    for s in p.series {
        let c = rgb(s.color);
        for run in s.points.split(|q| !(q.1.is_finite() && q.1 >= 0.0)) {
            chart.draw_series(LineSeries::new(run.iter().map(|q| xy(q.0, q.1)), c.stroke_width(2))).map_err(draw_err)?;
        }
    }
    Ok(())
}
