//! The explore views as PNGs (polar and cartesian lobes, image slices, albedo) and the page
//! that shows them.
use super::views::mean;
use super::{slug, ExploreReport, Options};
use crate::figure::plot::{self, Axis, ColorBar, Grid, LinePlot, Mark, PolarPlot, Scale, Series, EXACT_ZERO, PALETTE};
use crate::Result;
use std::path::Path;

fn color(i: usize) -> [u8; 3] {
    // Tol's palette without its two palest entries, which vanish on white.
    const PICK: [usize; 10] = [10, 9, 3, 7, 0, 4, 8, 2, 6, 11];
    PALETTE[PICK[i % PICK.len()]]
}

/// The lobe series at incidence index `k`, one per subject.
fn lobe_series(r: &ExploreReport, k: usize) -> Vec<Series> {
    r.subjects
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let l = &s.lobes[k];
            Series::curve(
                s.name.clone(),
                color(i),
                l.theta_o.iter().zip(&l.f).map(|(&t, f)| (t, mean(glam::DVec3::from_array(*f)))).collect(),
            )
        })
        .collect()
}

/// The error series at incidence `a`: per subject, f32 as a line, f16 dashed, f32 with the other
/// f32 math (a BRDF Explorer file) dotted.
fn error_series(r: &ExploreReport, a: f64) -> Vec<Series> {
    let mut out = Vec::new();
    for (i, s) in r.subjects.iter().enumerate() {
        for e in s.lobe_errors.iter().filter(|e| e.theta_i == a) {
            let l = s.lobes.iter().find(|l| l.theta_i == a).expect("an error per lobe");
            // Below f64's resolution is as good as exact: drawn at 1e-17, so the axis shows
            // the errors that matter.
            let pts: Vec<(f64, f64)> = l.theta_o.iter().zip(&e.rel).map(|(&t, &v)| (t, if v > 0.0 { v.max(1e-17) } else { v })).collect();
            let mut series = Series::curve(format!("{} {}", s.name, e.precision), color(i), envelope(&pts, ENVELOPE_DEG));
            match e.precision {
                "f16" => series.marker = plot::Marker::Dashed,
                "f32-driver" | "f32-accurate" => series.marker = plot::Marker::Dotted,
                _ => {}
            }
            out.push(series);
        }
    }
    out
}

/// The half width of the error plot's running maximum, degrees.
const ENVELOPE_DEG: f64 = 2.0;

/// Decades of the log lobe plot below its top: a grazing lobe's 1e-18 would squeeze the rest.
pub const LOBE_LOG_DECADES: f64 = 6.0;
/// Decades of the error plot below its top: f16's 1e-3 and f32's 1e-7 with room, not f64's 1e-17.
pub const ERROR_LOG_DECADES: f64 = 8.0;

/// The largest value within `half` of each point's x (NaN points stay NaN): the error along a
/// lobe jumps from sample to sample, and a reader wants the level it reaches, not the noise.
pub fn envelope(pts: &[(f64, f64)], half: f64) -> Vec<(f64, f64)> {
    pts.iter()
        .map(|&(x, y)| {
            let m = pts.iter().filter(|q| (q.0 - x).abs() <= half + 1e-9 && !q.1.is_nan()).map(|q| q.1).fold(y, f64::max);
            (x, if y.is_nan() { y } else { m })
        })
        .collect()
}

/// A plot against the outgoing angle across the plane of incidence, the mirror direction marked.
fn against_theta_o<'a>(title: &'a str, y_label: &'a str, y_scale: Scale, series: &'a [Series], mirror: &'a [Mark]) -> LinePlot<'a> {
    LinePlot {
        title,
        x_label: "theta_o (degrees; negative: the light's side)",
        y_label,
        x_scale: Scale::Linear,
        y_scale,
        series,
        reference: None,
        marks: mirror,
        x_range: Some((-90.0, 90.0)),
        y_decades: None,
    }
}

/// The plots of incidence angle `a` (the `k`-th): polar, linear, log, 3D and error.
fn write_angle(r: &ExploreReport, k: usize, a: f64, dir: &Path, files: &mut Vec<(String, String)>) -> Result<()> {
    let series = lobe_series(r, k);
    // At normal incidence the light and the mirror direction are one line: one mark, named so.
    let marks = if a == 0.0 {
        vec![Mark { at: 0.0, label: "light and mirror direction (0°)".into(), color: [200, 30, 30] }]
    } else {
        vec![
            Mark { at: -a, label: format!("to the light ({a}°)"), color: [200, 120, 0] },
            Mark { at: a, label: format!("mirror direction ({a}°)"), color: [200, 30, 30] },
        ]
    };
    let mirror = &marks[marks.len() - 1..];
    let name = format!("lobe-{a}-polar.png");
    let title = format!("BRDF in the plane of incidence, light at {a}°");
    plot::polar(&dir.join(&name), &PolarPlot { title: &title, r_label: "f (mean of r, g, b)", series: &series, marks: &marks })?;
    files.push((title, name));
    for (scale, suffix) in [(Scale::Linear, ""), (Scale::Log, "-log")] {
        let name = format!("lobe-{a}{suffix}.png");
        let title = format!("BRDF against outgoing angle, light at {a}°{}", if suffix.is_empty() { "" } else { " (log)" });
        let p = LinePlot { y_decades: Some(LOBE_LOG_DECADES), ..against_theta_o(&title, "f (mean of r, g, b)", scale, &series, mirror) };
        plot::lines(&dir.join(&name), &p)?;
        files.push((title, name));
    }
    let name = format!("lobe-{a}-3d.png");
    let title = format!("BRDF over the view hemisphere, light at {a}° (radius: f)");
    let surfaces: Vec<plot::Surface> = r
        .subjects
        .iter()
        .enumerate()
        .map(|(i, s)| {
            let l = &s.lobes_3d[k];
            let r = l.f.iter().map(|f| mean(glam::DVec3::from_array(*f))).collect();
            plot::Surface { name: s.name.clone(), color: color(i), theta: l.theta.clone(), phi: l.phi.clone(), r }
        })
        .collect();
    plot::hemisphere(&dir.join(&name), &title, &surfaces, &marks)?;
    files.push((title, name));
    let name = format!("lobe-{a}-error.png");
    let title = format!("f32 and f16 on the device against f64 along the lobe, light at {a}°");
    let series = error_series(r, a);
    let y_label = "relative error, largest within ±2° (floor 1e-3 of the peak)";
    let p = LinePlot { y_decades: Some(ERROR_LOG_DECADES), ..against_theta_o(&title, y_label, Scale::Log, &series, mirror) };
    plot::lines(&dir.join(&name), &p)?;
    files.push((title, name));
    Ok(())
}

/// Writes every plot; returns (caption, file) in page order.
pub fn write(r: &ExploreReport, o: &Options, dir: &Path) -> Result<Vec<(String, String)>> {
    let mut files = Vec::new();
    for (k, &a) in o.angles.iter().enumerate() {
        write_angle(r, k, a, dir, &mut files)?;
    }
    for s in &r.subjects {
        let name = format!("slice-{}.png", slug(&s.name));
        let title = format!("{}: image slice, phi_d = {}°", s.name, s.slice.phi_d);
        write_slice(&dir.join(&name), &title, s)?;
        files.push((title, name));
    }
    let series: Vec<Series> = r
        .subjects
        .iter()
        .enumerate()
        .map(|(i, s)| {
            Series::new(s.name.clone(), color(i), s.albedo.iter().map(|(a, v)| (*a, mean(glam::DVec3::from_array(*v)))).collect())
        })
        .collect();
    let p = LinePlot {
        title: "directional albedo against incidence (above the line: more out than in)",
        x_label: "theta_l (degrees)",
        y_label: "albedo (mean of r, g, b)",
        x_scale: Scale::Linear,
        y_scale: Scale::Linear,
        series: &series,
        reference: Some((1.0, "albedo = 1")),
        marks: &[],
        x_range: Some((0.0, 90.0)),
        y_decades: None,
    };
    plot::lines(&dir.join("albedo.png"), &p)?;
    files.push(("directional albedo".into(), "albedo.png".into()));
    Ok(files)
}

/// The slice as log10 f over (theta_h, theta_d), theta_d up; below the horizon black, exact
/// zeros grey, NaN or Inf red.
fn write_slice(path: &Path, title: &str, s: &super::SubjectViews) -> Result<()> {
    let n = s.slice.cells;
    let vals: Vec<Option<f64>> = s.slice.f.iter().map(|c| c.map(|c| mean(glam::DVec3::from_array(c)))).collect();
    let positive: Vec<f64> = vals.iter().flatten().copied().filter(|v| v.is_finite() && *v > 0.0).collect();
    let hi = positive.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let lo = positive.iter().copied().fold(f64::INFINITY, f64::min);
    let (lo, hi) = if hi.is_finite() { (lo.log10().floor().max(hi.log10().ceil() - 8.0), hi.log10().ceil()) } else { (-1.0, 0.0) };
    let hi = hi.max(lo + 1.0);
    let bar = ColorBar {
        axis: Axis { label: "f (mean of r, g, b), log".into(), scale: Scale::Log, lo, hi, ticks: 8 },
        notes: vec![
            "black: L or V below the horizon; grey: exactly 0; red: NaN or infinite;".into(),
            "values below the bar's range take its darkest colour".into(),
        ],
    };
    let mut grid = Grid { width: n as u32, height: n as u32, colors: vec![[0, 0, 0]; n * n] };
    for (i, v) in vals.iter().enumerate() {
        let (row, col) = (i / n, i % n);
        // Row 0 of the picture is the top: the largest theta_d.
        let at = (n - 1 - row) * n + col;
        grid.colors[at] = match v {
            None => [0, 0, 0],
            Some(v) if !v.is_finite() => [255, 0, 0],
            Some(v) if *v <= 0.0 => EXACT_ZERO,
            Some(v) => bar.color(v.log10()),
        };
    }
    let x = Axis::fixed("theta_h (degrees)", Scale::Linear, 0.0, 90.0).with_ticks(10);
    let y = Axis::fixed("theta_d (degrees)", Scale::Linear, 0.0, 90.0).with_ticks(10);
    plot::heat_image(path, Some(title), &grid, Some((&x, &y)), &bar)
}

/// The page: what was drawn, the spheres, then every plot.
pub fn markdown(r: &ExploreReport, files: &[(String, String)]) -> String {
    use std::fmt::Write;
    let mut s = String::from("# shadelab explore\n\n");
    let _ = writeln!(s, "Measured {} on {}; device {} (driver {}).\n", r.date, r.machine, r.device.name, r.device.driver);
    let _ = writeln!(
        s,
        "| subject | model | numbers from | lobe peak (theta_o at each incidence) | max albedo | f32 max rel err | f32, other f32 math | f16 max rel err |\n|---|---|---|---|---:|---:|---:|---:|"
    );
    for v in &r.subjects {
        let peaks: Vec<String> = v.lobes.iter().map(|l| format!("{}°: {}°", l.theta_i, l.peak_theta_o)).collect();
        let max = v.albedo.iter().map(|(_, a)| mean(glam::DVec3::from_array(*a))).fold(f64::NEG_INFINITY, f64::max);
        let err = |p: &str| {
            let e = v
                .lobe_errors
                .iter()
                .filter(|e| e.precision == p)
                .flat_map(|e| e.rel.iter().copied())
                .filter(|x| !x.is_nan())
                .fold(f64::NAN, f64::max);
            if e.is_nan() {
                "-".to_string()
            } else {
                format!("{e:.1e}")
            }
        };
        // A BRDF Explorer file's f32 with the f32 math not chosen (`--f32-math`), else "-".
        let other = if v.lobe_errors.iter().any(|e| e.precision == "f32-driver") { err("f32-driver") } else { err("f32-accurate") };
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {max:.3} | {} | {other} | {} |",
            v.name,
            v.model,
            v.source,
            peaks.join(", "),
            err("f32"),
            err("f16")
        );
    }
    let l = r.light;
    let _ = writeln!(
        s,
        "\n## Lit spheres\n\nOne white light from ({:.3}, {:.3}, {:.3}), shaded by the shading pass on the device.\n",
        l[0], l[1], l[2]
    );
    for v in &r.subjects {
        let _ = writeln!(s, "![{} ({})]({})\n\n*{}, shaded at {}*\n", v.name, v.sphere_precision, v.sphere, v.name, v.sphere_precision);
    }
    let _ = writeln!(s, "## Views\n");
    for (caption, file) in files {
        let _ = writeln!(s, "![{caption}]({file})\n");
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_envelope_is_the_running_maximum() {
        let pts: Vec<(f64, f64)> = (0..9).map(|k| (k as f64 * 0.5, if k == 4 { 1e-3 } else { 1e-7 })).collect();
        let e = envelope(&pts, 1.0);
        // The spike at x = 2 covers 1..=3 and no more; NaN stays NaN.
        let got: Vec<f64> = e.iter().map(|q| q.1).collect();
        assert_eq!(got, [1e-7, 1e-7, 1e-3, 1e-3, 1e-3, 1e-3, 1e-3, 1e-7, 1e-7]);
        assert!(envelope(&[(0.0, f64::NAN), (0.5, 1.0)], 1.0)[0].1.is_nan());
    }

    #[test]
    fn the_log_lobe_axis_spans_six_decades_below_the_peak() {
        let s = [Series::curve("grazing", [0, 0, 0], vec![(0.0, 30.0), (89.5, 1e-18)]), Series::curve("flat", [0, 0, 0], vec![(0.0, 0.3)])];
        let p = LinePlot { y_decades: Some(LOBE_LOG_DECADES), ..against_theta_o("t", "f", Scale::Log, &s, &[]) };
        let y = plot::y_axis(&p);
        assert_eq!((y.lo, y.hi), (-4.0, 2.0), "1e-4 to 100, not 1e-18");
        // Uncut, the same data reach 1e-18.
        assert_eq!(plot::y_axis(&against_theta_o("t", "f", Scale::Log, &s, &[])).lo, -18.0);
    }
}
