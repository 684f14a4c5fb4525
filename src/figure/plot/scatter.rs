//! Scatter panels on log-log axes, one panel per subject (a scene), shared axes, and the Pareto
//! front of each group within a panel (a size): the points no other point of the same scene
//! and size beats in both run time and error.
use super::legend::{self, draw_marker, Entry, Marker};
use super::{axes_chart, draw_err, font, render_png, Area, AxesStyle, Axis, Scale};
use crate::Result;
use plotters::prelude::*;
use std::path::Path;

#[derive(Clone, Debug)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    pub color: [u8; 3],
    /// The group the point's Pareto front is taken in (drawn with this marker).
    pub group: usize,
}

pub struct Panel {
    pub title: String,
    pub points: Vec<Point>,
}

/// Indices of the points no other point beats in both x and y (smaller is better).
pub fn pareto_front(points: &[Point]) -> Vec<usize> {
    let mut idx: Vec<usize> = (0..points.len()).collect();
    idx.sort_by(|&a, &b| points[a].x.total_cmp(&points[b].x).then(points[a].y.total_cmp(&points[b].y)));
    let mut front = Vec::new();
    let mut best_y = f64::INFINITY;
    for i in idx {
        if points[i].y < best_y {
            best_y = points[i].y;
            front.push(i);
        }
    }
    front
}

const PW: u32 = 430;
const PH: u32 = 330;
const MARKERS: [Marker; 3] = [Marker::Circle, Marker::Triangle, Marker::Square];
/// Each group's Pareto line: a colour apart from the precisions' orange, blue and green, and
/// solid or dashed, so that the sizes' fronts are told apart.
const FRONTS: [([u8; 3], Marker); 3] = [([200, 30, 30], Marker::Line), ([60, 60, 60], Marker::Dashed), ([150, 50, 170], Marker::Line)];
const TITLE_PX: f64 = 22.0;

/// The picture's width: the panels and legend, or the title where that is wider.
pub fn picture_width(title: &str, panels_and_legend: u32) -> u32 {
    let f = font(TITLE_PX);
    let tw = f.font.box_size(title).map(|(w, _)| w).unwrap_or(12 * title.len() as u32);
    panels_and_legend.max(tw + 32)
}

/// Writes the panels in a grid of up to four columns. `groups` names each group (its marker
/// in the legend), `colors` the colours. An x of exactly 0 is drawn hollow on the left edge.
pub fn scatter_panels(
    path: &Path,
    title: &str,
    (x_label, y_label): (&str, &str),
    panels: &[Panel],
    groups: &[String],
    colors: &[(String, [u8; 3])],
) -> Result<()> {
    let all = || panels.iter().flat_map(|p| p.points.iter());
    let x = Axis::fit(x_label, Scale::Log, all().map(|p| p.x)).with_ticks(5);
    let y = Axis::fit(y_label, Scale::Log, all().map(|p| p.y)).with_ticks(6);
    let cols = panels.len().clamp(1, 4) as u32;
    let rows = (panels.len() as u32).div_ceil(cols).max(1);
    let mut entries: Vec<Entry> = colors.iter().map(|(n, c)| Entry { name: n.clone(), color: *c, marker: Marker::Circle }).collect();
    entries.extend(groups.iter().enumerate().map(|(i, g)| Entry { name: g.clone(), color: [60, 60, 60], marker: MARKERS[i % 3] }));
    // Only where the group's front is a line somewhere: a group of one point has none to draw.
    for (g, name) in groups.iter().enumerate() {
        if panels.iter().any(|p| group_members(p).get(g).is_some_and(|m| pareto_front(m).len() > 1)) {
            let (color, marker) = FRONTS[g % FRONTS.len()];
            entries.push(Entry { name: format!("pareto front, {name}"), color, marker });
        }
    }
    let mut notes = vec![];
    if all().any(|p| p.x == 0.0) {
        notes = vec!["hollow, on the left edge:".into(), "error exactly 0".into()];
    }
    let lw = legend::width(&entries, &notes);
    render_png(path, (picture_width(title, cols * PW + lw), rows * PH + 50), |root| {
        let (head, body) = root.split_vertically(50);
        head.draw(&Text::new(title.to_string(), (16, 14), font(TITLE_PX))).map_err(draw_err)?;
        let (grid, legend_area) = body.split_horizontally(cols * PW);
        let cells = grid.split_evenly((rows as usize, cols as usize));
        for (panel, cell) in panels.iter().zip(&cells) {
            draw_panel(cell, panel, &x, &y)?;
        }
        legend::draw(&legend_area, 20, &entries, &notes).map(|_| ())
    })
}

/// A panel's points by group (group 0 first).
fn group_members(panel: &Panel) -> Vec<Vec<Point>> {
    let groups = panel.points.iter().map(|p| p.group).max().map_or(0, |g| g + 1);
    (0..groups).map(|g| panel.points.iter().filter(|p| p.group == g).cloned().collect()).collect()
}

fn draw_panel(area: &Area, panel: &Panel, x: &Axis, y: &Axis) -> Result<()> {
    let style = AxesStyle { label_px: 13.0, desc_px: 13.0, grid: Some((RGBColor(220, 220, 220), RGBColor(243, 243, 243))) };
    let mut chart = axes_chart(
        ChartBuilder::on(area).caption(&panel.title, font(16.0)).margin(8).x_label_area_size(40).y_label_area_size(60),
        x,
        y,
        &style,
    )?;
    let at = |p: &Point| (x.to_plot(p.x).unwrap_or(x.lo), y.to_plot(p.y).unwrap_or(y.lo));
    for (g, members) in group_members(panel).iter().enumerate() {
        let front: Vec<(f64, f64)> = pareto_front(members).into_iter().map(|i| at(&members[i])).collect();
        let ([r, gr, b], marker) = FRONTS[g % FRONTS.len()];
        let style = RGBColor(r, gr, b).stroke_width(2);
        match marker {
            Marker::Dashed => chart.draw_series(DashedLineSeries::new(front, 7, 4, style)),
            _ => chart.draw_series(LineSeries::new(front, style)),
        }
        .map_err(draw_err)?;
    }
    for p in &panel.points {
        draw_marker(chart.plotting_area(), at(p), MARKERS[p.group % 3], p.color, p.x != 0.0, 5)?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pareto_front_keeps_only_undominated_points() {
        let p = |x, y| Point { x, y, color: [0; 3], group: 0 };
        let pts = [p(1.0, 5.0), p(2.0, 3.0), p(3.0, 4.0), p(0.5, 9.0), p(4.0, 1.0)];
        assert_eq!(pareto_front(&pts), vec![3, 0, 1, 4]);
    }

    #[test]
    fn a_long_title_widens_the_picture() {
        let long = "GPU pass time against max relative error: Mesa 25.2.3 (LLVM 19.1.7), 2 cores, 2026-12-20";
        let w = picture_width(long, 2 * PW + 150);
        assert!(w > 2 * PW + 150 && w < 1400, "{w}");
        assert_eq!(picture_width("short", 2 * PW + 150), 2 * PW + 150);
    }
}
