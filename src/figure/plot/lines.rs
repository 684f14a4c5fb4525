//! Line plots: several series on linear or log axes, a legend beside them, reference lines.
use super::legend::{self, Entry, Marker};
use super::{axes_chart, draw_err, font, render_png, rgb, Area, AxesStyle, Axis, Scale};
use crate::Result;
use plotters::prelude::*;
use std::path::Path;

/// A named, coloured polyline in data units. `marker` Circle also dots each point.
#[derive(Clone, Debug)]
pub struct Series {
    pub name: String,
    pub color: [u8; 3],
    pub points: Vec<(f64, f64)>,
    pub marker: Marker,
}

impl Series {
    pub fn new(name: impl Into<String>, color: [u8; 3], points: Vec<(f64, f64)>) -> Series {
        Series { name: name.into(), color, points, marker: Marker::Circle }
    }
    pub fn curve(name: impl Into<String>, color: [u8; 3], points: Vec<(f64, f64)>) -> Series {
        Series { marker: Marker::Line, ..Series::new(name, color, points) }
    }
}

/// A labelled reference at one value: a vertical line on a line plot (the mirror direction),
/// a direction on a polar one.
#[derive(Clone, Debug)]
pub struct Mark {
    pub at: f64,
    pub label: String,
    pub color: [u8; 3],
}

pub struct LinePlot<'a> {
    pub title: &'a str,
    pub x_label: &'a str,
    pub y_label: &'a str,
    pub x_scale: Scale,
    pub y_scale: Scale,
    pub series: &'a [Series],
    /// A horizontal line at a value with its label (albedo = 1).
    pub reference: Option<(f64, &'a str)>,
    pub marks: &'a [Mark],
    /// Fixed x range in data units (None: fitted to the data).
    pub x_range: Option<(f64, f64)>,
    /// A log y axis spans at most this many decades below its top (None: down to the smallest
    /// value); smaller values are drawn on its bottom edge, and a note says so.
    pub y_decades: Option<f64>,
}

/// The y axis of `p`: fitted to the values, cut to `y_decades` below its top on a log axis.
pub fn y_axis(p: &LinePlot) -> Axis {
    let ys = p.series.iter().flat_map(|s| s.points.iter().map(|q| q.1));
    // A reference line gets room above it on a linear axis, so that it is not the frame's edge.
    let headroom = p.reference.filter(|_| p.y_scale == Scale::Linear).map(|r| r.0 * 1.05);
    let mut y = Axis::fit(p.y_label, p.y_scale, ys.chain(p.reference.map(|r| r.0)).chain(headroom)).with_ticks(10);
    if let (Scale::Log, Some(d)) = (p.y_scale, p.y_decades) {
        y.lo = y.lo.max(y.hi - d.round().max(1.0));
    }
    y
}

const W: u32 = 1000;
const H: u32 = 620;

/// Writes the plot. Values of exactly 0 on a log y axis, which it cannot show, are rings on
/// the bottom axis (and a note says so); NaN and infinities are left out.
pub fn lines(path: &Path, p: &LinePlot) -> Result<()> {
    let pts = || p.series.iter().flat_map(|s| s.points.iter().copied());
    let x = match p.x_range {
        // A given range is labelled more finely (0..90 degrees in tens).
        Some((a, b)) => Axis::fixed(p.x_label, p.x_scale, a, b).with_ticks(10),
        None => Axis::fit(p.x_label, p.x_scale, pts().map(|q| q.0)),
    };
    let y = y_axis(p);
    let zeros = p.y_scale == Scale::Log && pts().any(|q| q.1 == 0.0);
    let clipped = pts().any(|q| y.to_plot(q.1).is_some_and(|v| v < y.lo));
    let mut entries: Vec<Entry> = p.series.iter().map(|s| Entry { name: s.name.clone(), color: s.color, marker: s.marker }).collect();
    // The reference line and the marks are named in the legend, not over the data or the frame.
    entries.extend(p.marks.iter().map(|m| Entry { name: m.label.clone(), color: m.color, marker: Marker::Dashed }));
    if let Some((_, label)) = p.reference {
        entries.push(Entry { name: label.to_string(), color: [110, 110, 110], marker: Marker::Dashed });
    }
    let mut notes: Vec<String> = if zeros { vec!["rings on the x axis:".into(), "exactly 0".into()] } else { vec![] };
    if clipped {
        notes.extend([format!("below {}:", y.label_of(y.lo)), "drawn on the bottom edge".into()]);
    }
    let lw = legend::width(&entries, &notes);
    render_png(path, (W + lw, H), |root| {
        let (chart_area, legend_area) = root.split_horizontally(W);
        draw_chart(&chart_area, p, &x, &y)?;
        legend::draw(&legend_area, 60, &entries, &notes).map(|_| ())
    })
}

fn draw_chart(area: &Area, p: &LinePlot, x: &Axis, y: &Axis) -> Result<()> {
    let style = AxesStyle { label_px: 15.0, desc_px: 17.0, grid: Some((RGBColor(215, 215, 215), RGBColor(240, 240, 240))) };
    let mut chart = axes_chart(
        ChartBuilder::on(area).caption(p.title, font(22.0)).margin(16).x_label_area_size(50).y_label_area_size(80),
        x,
        y,
        &style,
    )?;
    // Values below a cut log axis lie on its bottom edge.
    let map = |&(a, b): &(f64, f64)| Some((x.to_plot(a)?, y.to_plot(b)?.max(y.lo)));
    if let Some((v, _)) = p.reference {
        if let Some(ry) = y.to_plot(v) {
            let grey = RGBColor(110, 110, 110);
            chart.draw_series(DashedLineSeries::new([(x.lo, ry), (x.hi, ry)], 8, 6, grey.stroke_width(2))).map_err(draw_err)?;
        }
    }
    for m in p.marks {
        if let Some(mx) = x.to_plot(m.at) {
            let c = rgb(m.color);
            chart.draw_series(DashedLineSeries::new([(mx, y.lo), (mx, y.hi)], 6, 5, c.stroke_width(1))).map_err(draw_err)?;
        }
    }
    for s in p.series {
        let c = rgb(s.color);
        // Breaks where a point cannot be drawn, so that a gap is not bridged by a straight line.
        for run in s.points.split(|q| map(q).is_none()) {
            let run: Vec<(f64, f64)> = run.iter().filter_map(map).collect();
            match s.marker {
                Marker::Dashed => chart.draw_series(DashedLineSeries::new(run.clone(), 8, 5, c.stroke_width(2))),
                Marker::Dotted => chart.draw_series(DashedLineSeries::new(run.clone(), 2, 5, c.stroke_width(3))),
                _ => chart.draw_series(LineSeries::new(run.clone(), c.stroke_width(2))),
            }
            .map_err(draw_err)?;
            if s.marker == Marker::Circle {
                chart.draw_series(run.iter().map(|&q| Circle::new(q, 3, c.filled()))).map_err(draw_err)?;
            }
        }
        if y.scale == Scale::Log {
            let rings = s.points.iter().filter(|q| q.1 == 0.0).filter_map(|q| x.to_plot(q.0));
            chart.draw_series(rings.map(|px| Circle::new((px, y.lo), 5, c.stroke_width(2)))).map_err(draw_err)?;
        }
    }
    Ok(())
}
