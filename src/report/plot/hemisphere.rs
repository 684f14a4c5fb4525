//! A radial function over the upper hemisphere in 3D (BRDF Explorer's 3D lobe): the surface
//! r(theta, phi) * direction drawn as a wireframe of theta rings and phi meridians, the
//! normal up, seen obliquely; directions (the light, the mirror) as lines from the origin.
use super::legend::{self, Entry, Marker};
use super::{draw_err, font, render_png, rgb, Mark};
use crate::Result;
use plotters::prelude::*;
use std::path::Path;

/// One surface: `r[i * phi.len() + j]` at (theta[i], phi[j]), degrees, in the frame (x, y, n).
pub struct Surface {
    pub name: String,
    pub color: [u8; 3],
    pub theta: Vec<f64>,
    pub phi: Vec<f64>,
    pub r: Vec<f64>,
}

/// Plot coordinates of a direction at (theta, phi) with length r: x right, the normal up, y
/// into the picture.
fn at(theta: f64, phi: f64, r: f64) -> (f64, f64, f64) {
    let (t, p) = (theta.to_radians(), phi.to_radians());
    (r * t.sin() * p.cos(), r * t.cos(), r * t.sin() * p.sin())
}

const W: u32 = 900;
const H: u32 = 720;

/// Writes the wireframes; radii that are not finite or negative break the lines there.
/// `marks` are directions in the plane phi = 0 (negative theta: phi = 180).
pub fn hemisphere(path: &Path, title: &str, surfaces: &[Surface], marks: &[Mark]) -> Result<()> {
    let rmax = surfaces.iter().flat_map(|s| s.r.iter().copied()).filter(|r| r.is_finite()).fold(0.0, f64::max);
    let r = if rmax > 0.0 { rmax * 1.05 } else { 1.0 };
    let entries: Vec<Entry> = surfaces.iter().map(|s| Entry { name: s.name.clone(), color: s.color, marker: Marker::Line }).collect();
    let lw = legend::width(&entries, &marks.iter().map(|m| m.label.clone()).collect::<Vec<_>>());
    render_png(path, (W + lw, H), |root| {
        let (area, legend_area) = root.split_horizontally(W);
        let mut chart =
            ChartBuilder::on(&area).caption(title, font(20.0)).margin(20).build_cartesian_3d(-r..r, 0.0..r, -r..r).map_err(draw_err)?;
        chart.with_projection(|mut p| {
            p.yaw = 0.6;
            p.pitch = 0.35;
            p.scale = 0.95;
            p.into_matrix()
        });
        let grid = RGBColor(205, 205, 205);
        // The base plane's outline and axes for scale.
        let rim = (0..=72).map(|k| at(90.0, k as f64 * 5.0, r));
        chart.draw_series(LineSeries::new(rim, grid.stroke_width(1))).map_err(draw_err)?;
        for (a, b) in [((-r, 0.0, 0.0), (r, 0.0, 0.0)), ((0.0, 0.0, -r), (0.0, 0.0, r)), ((0.0, 0.0, 0.0), (0.0, r, 0.0))] {
            chart.draw_series(LineSeries::new([a, b], grid.stroke_width(1))).map_err(draw_err)?;
        }
        chart.draw_series([Text::new("N".to_string(), (0.0, r, 0.0), font(15.0))]).map_err(draw_err)?;
        chart.draw_series([Text::new("X".to_string(), (r, 0.0, 0.0), font(15.0))]).map_err(draw_err)?;
        for m in marks {
            let (theta, phi) = if m.at < 0.0 { (-m.at, 180.0) } else { (m.at, 0.0) };
            let c = rgb(m.color);
            chart.draw_series(LineSeries::new([(0.0, 0.0, 0.0), at(theta, phi, r)], c.stroke_width(2))).map_err(draw_err)?;
        }
        for s in surfaces {
            let c = rgb(s.color).stroke_width(1);
            let np = s.phi.len();
            let ok = |v: f64| v.is_finite() && v >= 0.0;
            for (i, &t) in s.theta.iter().enumerate() {
                let ring: Vec<(f64, f64)> = s.phi.iter().enumerate().map(|(j, &p)| (p, s.r[i * np + j])).collect();
                for run in ring.split(|q| !ok(q.1)) {
                    chart.draw_series(LineSeries::new(run.iter().map(|&(p, v)| at(t, p, v)), c)).map_err(draw_err)?;
                }
            }
            for (j, &p) in s.phi.iter().enumerate() {
                let meridian: Vec<(f64, f64)> = s.theta.iter().enumerate().map(|(i, &t)| (t, s.r[i * np + j])).collect();
                for run in meridian.split(|q| !ok(q.1)) {
                    chart.draw_series(LineSeries::new(run.iter().map(|&(t, v)| at(t, p, v)), c)).map_err(draw_err)?;
                }
            }
        }
        let below = legend::draw(&legend_area, 60, &entries, &[])?;
        legend::draw_marks(&legend_area, below + 8, marks)
    })
}
