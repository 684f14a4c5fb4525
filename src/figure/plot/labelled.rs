//! Labelled points on log-log axes: a few series of measurements, each point named beside it
//! (a rule's order), each series' Pareto front drawn through its points in its colour, and
//! goal lines (a bound on each axis), the legend beside the chart.
use super::legend::{self, draw_marker, Entry, Marker};
use super::scatter::{pareto_front, Point};
use super::{axes_chart, draw_err, font, render_png, rgb, Area, AxesStyle, Axis, Scale};
use crate::Result;
use plotters::prelude::*;
use std::path::Path;

/// One series: its name, colour and marker, and (x, y, label) per point, in data units.
#[derive(Clone, Debug)]
pub struct LabelledSeries {
    pub name: String,
    pub color: [u8; 3],
    pub marker: Marker,
    pub points: Vec<(f64, f64, String)>,
    /// Labels below their points instead of above (a series that runs under another).
    pub labels_below: bool,
}

pub struct LabelledPlot<'a> {
    pub title: &'a str,
    /// A second line under the title (the machine and the date), left aligned with it.
    pub subtitle: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub series: &'a [LabelledSeries],
    /// A vertical and a horizontal goal line (value, legend text).
    pub x_goal: Option<(f64, &'a str)>,
    pub y_goal: Option<(f64, &'a str)>,
    /// Lines under the legend (what the labels are).
    pub notes: &'a [String],
}

const W: u32 = 900;
const H: u32 = 600;
const HEAD: u32 = 70;
const GOAL: [u8; 3] = [110, 110, 110];

/// Writes the plot (both axes log10; values <= 0 are left out).
pub fn labelled_points(path: &Path, p: &LabelledPlot) -> Result<()> {
    let pts = || p.series.iter().flat_map(|s| s.points.iter());
    let x = Axis::fit(p.x_label, Scale::Log, pts().map(|q| q.0).chain(p.x_goal.map(|g| g.0))).with_ticks(6);
    let y = Axis::fit(p.y_label, Scale::Log, pts().map(|q| q.1).chain(p.y_goal.map(|g| g.0))).with_ticks(6);
    let mut entries: Vec<Entry> = p.series.iter().map(|s| Entry { name: s.name.clone(), color: s.color, marker: s.marker }).collect();
    for (_, label) in [p.x_goal, p.y_goal].into_iter().flatten() {
        entries.push(Entry { name: label.to_string(), color: GOAL, marker: Marker::Dashed });
    }
    let mut notes = vec!["lines: the Pareto front".to_string(), "of each series".to_string()];
    notes.extend(p.notes.iter().cloned());
    let lw = legend::width(&entries, &notes);
    let width = super::scatter::picture_width(p.title, W + lw).max(super::scatter::picture_width(p.subtitle, W + lw));
    render_png(path, (width, H + HEAD), |root| {
        let (head, body) = root.split_vertically(HEAD);
        head.draw(&Text::new(p.title.to_string(), (16, 12), font(22.0))).map_err(draw_err)?;
        head.draw(&Text::new(p.subtitle.to_string(), (16, 42), font(16.0).color(&RGBColor(80, 80, 80)))).map_err(draw_err)?;
        let (chart_area, legend_area) = body.split_horizontally(W);
        draw_chart(&chart_area, &x, &y, p)?;
        legend::draw(&legend_area, 20, &entries, &notes).map(|_| ())
    })
}

fn draw_chart(area: &Area, x: &Axis, y: &Axis, p: &LabelledPlot) -> Result<()> {
    let style = AxesStyle { label_px: 15.0, desc_px: 17.0, grid: Some((RGBColor(215, 215, 215), RGBColor(240, 240, 240))) };
    let mut chart = axes_chart(ChartBuilder::on(area).margin(16).x_label_area_size(50).y_label_area_size(80), x, y, &style)?;
    let dashed = |from: (f64, f64), to: (f64, f64)| DashedLineSeries::new([from, to], 8, 6, rgb(GOAL).stroke_width(2));
    if let Some(gx) = p.x_goal.and_then(|g| x.to_plot(g.0)) {
        chart.draw_series(dashed((gx, y.lo), (gx, y.hi))).map_err(draw_err)?;
    }
    if let Some(gy) = p.y_goal.and_then(|g| y.to_plot(g.0)) {
        chart.draw_series(dashed((x.lo, gy), (x.hi, gy))).map_err(draw_err)?;
    }
    for s in p.series {
        let color = rgb(s.color);
        let at: Vec<(f64, f64)> = s.points.iter().filter_map(|q| Some((x.to_plot(q.0)?, y.to_plot(q.1)?))).collect();
        let as_points: Vec<Point> = at.iter().map(|&(a, b)| Point { x: a, y: b, color: s.color, group: 0 }).collect();
        let front: Vec<(f64, f64)> = pareto_front(&as_points).into_iter().map(|i| at[i]).collect();
        chart.draw_series(LineSeries::new(front, color.stroke_width(2))).map_err(draw_err)?;
        for (q, &c) in s.points.iter().filter(|q| x.to_plot(q.0).is_some() && y.to_plot(q.1).is_some()).zip(&at) {
            draw_marker(chart.plotting_area(), c, s.marker, s.color, true, 6)?;
            let text = EmptyElement::at(c) + Text::new(q.2.clone(), (9, if s.labels_below { 6 } else { -22 }), font(15.0).color(&color));
            chart.plotting_area().draw(&text).map_err(draw_err)?;
        }
    }
    Ok(())
}
