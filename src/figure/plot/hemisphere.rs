//! A radial function over the upper hemisphere in 3D (BRDF Explorer's 3D lobe): the surface
//! r(theta, phi) * direction drawn as a wireframe of theta rings and phi meridians, the
//! normal up, seen obliquely; directions (the light, the mirror) as lines from the origin.
use super::axis::linear_label;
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
    let r = rim_radius(rmax);
    let entries: Vec<Entry> = surfaces.iter().map(|s| Entry { name: s.name.clone(), color: s.color, marker: Marker::Line }).collect();
    // The scale: the base circle's radius in f.
    let notes = [format!("base circle: f = {}", linear_label(r))];
    let labels: Vec<String> = marks.iter().map(|m| m.label.clone()).chain(notes.iter().cloned()).collect();
    let lw = legend::width(&entries, &labels);
    render_png(path, (W + lw, H), |root| {
        let (area, legend_area) = root.split_horizontally(W);
        let mut chart =
            ChartBuilder::on(&area).caption(title, font(20.0)).margin(20).build_cartesian_3d(-r..r, 0.0..r, -r..r).map_err(draw_err)?;
        // plotters gives every axis the same pixel length by default; the normal's range is
        // half the base's (0..r against -r..r), so its edge is half as long: to scale, with no
        // empty upper half.
        let (w, h) = chart.plotting_area().dim_in_pixel();
        let edge = (w.min(h) as i32) * 4 / 5;
        chart.set_3d_pixel_range((edge, edge / 2, edge));
        chart.with_projection(|mut p| {
            p.yaw = 0.6;
            p.pitch = 0.35;
            p.scale = 1.2;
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
        // A surface that a later one covers exactly (a BRDF and its BRDF Explorer file) is
        // drawn wider, so that it still shows at the edges of the later one's lines.
        for (k, s) in surfaces.iter().enumerate() {
            let covered = surfaces[k + 1..].iter().any(|later| coincide(s, later, rmax));
            let c = rgb(s.color).stroke_width(if covered { 3 } else { 1 });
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
        let below = legend::draw(&legend_area, 60, &entries, &notes)?;
        legend::draw_marks(&legend_area, below + 8, marks)
    })
}

/// The same grid and radii within 1e-6 of the largest radius: one would hide the other.
fn coincide(a: &Surface, b: &Surface, rmax: f64) -> bool {
    let close = |x: f64, y: f64| (x - y).abs() <= 1e-6 * rmax || (x.is_nan() && y.is_nan());
    a.theta == b.theta && a.phi == b.phi && a.r.len() == b.r.len() && a.r.iter().zip(&b.r).all(|(&x, &y)| close(x, y))
}

/// The base circle's radius: the first of 1, 1.5, 2, 3, 4, 5, 6, 8 (times a power of ten) at
/// or above 1.05 times the largest radius, so that the scale reads as a round number.
fn rim_radius(rmax: f64) -> f64 {
    if !(rmax > 0.0 && rmax.is_finite()) {
        return 1.0;
    }
    let need = rmax * 1.05;
    let decade = 10f64.powf(need.log10().floor());
    [1.0, 1.5, 2.0, 3.0, 4.0, 5.0, 6.0, 8.0, 10.0].into_iter().map(|m| m * decade).find(|&v| v >= need).unwrap_or(10.0 * decade)
}

#[cfg(test)]
mod tests {
    use super::rim_radius;

    #[test]
    fn the_base_circle_is_a_round_number_above_the_lobe() {
        for (rmax, want) in [(1.0, 1.5), (0.9, 1.0), (3.2, 4.0), (0.0123, 0.015), (95.0, 100.0), (7.7, 10.0)] {
            let r = rim_radius(rmax);
            assert!((r - want).abs() < 1e-12 * want, "{rmax}: {r}");
            assert!(r >= 1.05 * rmax);
        }
        assert_eq!((rim_radius(0.0), rim_radius(f64::NAN)), (1.0, 1.0));
    }
}
