//! The legend: a panel beside the data (never over it), one row per entry, notes below.
use super::{draw_err, font, rgb, Area};
use crate::Result;
use plotters::prelude::*;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Marker {
    Circle,
    Triangle,
    Square,
    /// A line without a marker (a series drawn as a curve).
    Line,
    Dashed,
    /// A dotted curve: a third series that may lie on a solid one (f32 with the driver's math).
    Dotted,
}

#[derive(Clone, Debug)]
pub struct Entry {
    pub name: String,
    pub color: [u8; 3],
    pub marker: Marker,
}

/// The width a legend with these entries and notes needs, in pixels (text measured in the font).
pub(crate) fn width(entries: &[Entry], notes: &[String]) -> u32 {
    let f = font(LEGEND_PX);
    let w = |s: &str| f.font.box_size(s).map(|(w, _)| w).unwrap_or(8 * s.len() as u32);
    let e = entries.iter().map(|e| w(&e.name) + 40).max().unwrap_or(0);
    let n = notes.iter().map(|n| w(n) + 16).max().unwrap_or(0);
    e.max(n).max(120) + 20
}

const LEGEND_PX: f64 = 17.0;

/// Draws a marker of `m` at `at` (in the area's coordinates), `r` pixels across.
pub(crate) fn draw_marker<CT>(
    area: &DrawingArea<BitMapBackend, CT>,
    at: CT::From,
    m: Marker,
    c: [u8; 3],
    filled: bool,
    r: i32,
) -> Result<()>
where
    CT: plotters::coord::CoordTranslate,
    CT::From: Clone,
{
    let style = if filled { rgb(c).filled() } else { rgb(c).stroke_width(2) };
    let origin = || EmptyElement::at(at.clone());
    match m {
        Marker::Circle => area.draw(&(origin() + Circle::new((0, 0), r, style))),
        Marker::Square => area.draw(&(origin() + Rectangle::new([(-r, -r), (r, r)], style))),
        Marker::Triangle => area.draw(&(origin() + Polygon::new(vec![(0, -r - 1), (-r - 1, r), (r + 1, r)], style))),
        Marker::Line => area.draw(&(origin() + PathElement::new(vec![(-12, 0), (12, 0)], rgb(c).stroke_width(3)))),
        Marker::Dashed => {
            for k in [-12, -2, 8] {
                area.draw(&(origin() + PathElement::new(vec![(k, 0), (k + 5, 0)], rgb(c).stroke_width(3)))).map_err(draw_err)?;
            }
            Ok(())
        }
        Marker::Dotted => {
            for k in [-12, -6, 0, 6, 12] {
                area.draw(&(origin() + Circle::new((k, 0), 2, rgb(c).filled()))).map_err(draw_err)?;
            }
            Ok(())
        }
    }
    .map_err(draw_err)
}

/// The legend into `area` (a panel to the right of the chart), rows from `top`; returns the
/// height below its last row (where `draw_marks` may go on).
pub(crate) fn draw(area: &Area, top: i32, entries: &[Entry], notes: &[String]) -> Result<i32> {
    let mut y = top;
    for e in entries {
        draw_marker(area, (18, y + 9), e.marker, e.color, true, 5)?;
        area.draw(&Text::new(e.name.clone(), (38, y), font(LEGEND_PX))).map_err(draw_err)?;
        y += 24;
    }
    y += 8;
    for n in notes {
        area.draw(&Text::new(n.clone(), (8, y), font(LEGEND_PX - 2.0).color(&RGBColor(80, 80, 80)))).map_err(draw_err)?;
        y += 20;
    }
    Ok(y)
}

/// Directions named beside the legend (a polar or 3D plot's light and mirror), as lines of
/// their colour, from `top`.
pub(crate) fn draw_marks(area: &Area, top: i32, marks: &[super::Mark]) -> Result<()> {
    let mut y = top;
    for m in marks {
        let c = rgb(m.color);
        area.draw(&PathElement::new(vec![(6, y + 9), (30, y + 9)], c.stroke_width(2))).map_err(draw_err)?;
        area.draw(&Text::new(m.label.clone(), (38, y), font(16.0).color(&c))).map_err(draw_err)?;
        y += 22;
    }
    Ok(())
}
