//! Log-log scatter plots as PNG (run time against error), with the Pareto front marked.
use crate::gbuffer::save_as;
use crate::report::font::{draw_text, text_width};
use crate::Result;
use image::{Rgb, RgbImage};
use std::path::Path;

#[derive(Clone, Debug)]
pub struct Point {
    pub x: f64,
    pub y: f64,
    pub color: [u8; 3],
}

/// Colour per series name, stable across plots.
pub fn series_color(name: &str) -> [u8; 3] {
    match name {
        "f16" => [230, 120, 30],
        "f32" => [40, 110, 220],
        "f64" => [30, 160, 70],
        _ => [120, 120, 120],
    }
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

const W: u32 = 900;
const H: u32 = 600;
const L: u32 = 90;
const R: u32 = 30;
const T: u32 = 50;
const B: u32 = 70;

/// The plot area: data ranges (log10 units where logarithmic) and their pixel mapping. The
/// plot's right edge is W - R, or further left where a legend panel sits beside it (`right`).
struct Axes {
    x0: f64,
    x1: f64,
    y0: f64,
    y1: f64,
    log_x: bool,
    right: u32,
}

/// Tick positions at round values (1, 2 or 5 times a power of ten) covering [a, b], about `n`.
fn nice_ticks(a: f64, b: f64, n: usize) -> Vec<f64> {
    let raw = (b - a) / n.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * mag).find(|s| *s >= raw).unwrap_or(10.0 * mag);
    let mut t = (a / step).ceil() * step;
    let mut v = Vec::new();
    while t <= b + step * 1e-9 {
        v.push(if t.abs() < step * 1e-9 { 0.0 } else { t });
        t += step;
    }
    v
}

impl Axes {
    fn px(&self, x: f64) -> f64 {
        L as f64 + (x.clamp(self.x0, self.x1) - self.x0) / (self.x1 - self.x0) * (self.right - L) as f64
    }
    fn py(&self, y: f64) -> f64 {
        (H - B) as f64 - (y.clamp(self.y0, self.y1) - self.y0) / (self.y1 - self.y0) * (H - T - B) as f64
    }

    /// Grid, tick labels (decades on log axes, sixths on a linear x), axes, title, labels.
    fn draw(&self, img: &mut RgbImage, title: &str, x_label: &str, y_label: &str) {
        let (black, grid) = ([0, 0, 0], [225, 225, 225]);
        let xticks: Vec<f64> =
            if self.log_x { (self.x0 as i32..=self.x1 as i32).map(|d| d as f64).collect() } else { nice_ticks(self.x0, self.x1, 6) };
        for t in xticks {
            let x = self.px(t);
            line(img, (x, T as f64), (x, (H - B) as f64), grid);
            // (Rounded: 0.6000000000000001 is a tick of 0.6.)
            let s = if self.log_x { format!("1e{}", t as i32) } else { format!("{}", (t * 1e6).round() / 1e6) };
            draw_text(img, (x as u32).saturating_sub(text_width(&s, 2) / 2), H - B + 8, &s, 2, black);
        }
        // Decades; on a short log axis also 2 and 5 times each, so that it has labels enough.
        let short = self.y1 - self.y0 <= 2.0;
        for d in self.y0 as i32..=self.y1 as i32 {
            for (m, label) in [(1.0, true), (2.0, short), (5.0, short)] {
                let v = d as f64 + f64::log10(m);
                if v > self.y1 + 1e-9 {
                    continue;
                }
                let y = self.py(v);
                line(img, (L as f64, y), (self.right as f64, y), if m == 1.0 { grid } else { [240, 240, 240] });
                if label {
                    let s = if m == 1.0 { format!("1e{d}") } else { format!("{m}e{d}") };
                    draw_text(img, L.saturating_sub(text_width(&s, 2) + 8), (y as u32).saturating_sub(5), &s, 2, black);
                }
            }
        }
        line(img, (L as f64, (H - B) as f64), (self.right as f64, (H - B) as f64), black);
        line(img, (L as f64, T as f64), (L as f64, (H - B) as f64), black);
        draw_text(img, L, 15, title, 2, black);
        draw_text(img, (W - text_width(x_label, 2)) / 2, H - 30, x_label, 2, black);
        draw_text(img, 8, T - 18, y_label, 2, black);
    }
}

fn line(img: &mut RgbImage, (x0, y0): (f64, f64), (x1, y1): (f64, f64), c: [u8; 3]) {
    let n = ((x1 - x0).abs().max((y1 - y0).abs()) as usize).max(1);
    for k in 0..=n {
        let t = k as f64 / n as f64;
        let (x, y) = (x0 + (x1 - x0) * t, y0 + (y1 - y0) * t);
        if x >= 0.0 && y >= 0.0 && (x as u32) < img.width() && (y as u32) < img.height() {
            img.put_pixel(x as u32, y as u32, Rgb(c));
        }
    }
}

fn disc(img: &mut RgbImage, cx: f64, cy: f64, r: f64, c: [u8; 3]) {
    for dy in -(r as i64)..=(r as i64) {
        for dx in -(r as i64)..=(r as i64) {
            if (dx * dx + dy * dy) as f64 <= r * r {
                let (x, y) = (cx as i64 + dx, cy as i64 + dy);
                if x >= 0 && y >= 0 && (x as u32) < img.width() && (y as u32) < img.height() {
                    img.put_pixel(x as u32, y as u32, Rgb(c));
                }
            }
        }
    }
}

/// Writes a log-log scatter plot; values <= 0 are drawn at the axis minimum. `legend` pairs
/// a colour with its name.
pub fn scatter(path: &Path, title: &str, x_label: &str, y_label: &str, points: &[Point], legend: &[(&str, [u8; 3])]) -> Result<()> {
    let mut img = RgbImage::from_pixel(W, H, Rgb([255, 255, 255]));
    let lg = |v: f64| if v > 0.0 { v.log10() } else { f64::NAN };
    let xs: Vec<f64> = points.iter().map(|p| lg(p.x)).filter(|v| v.is_finite()).collect();
    let ys: Vec<f64> = points.iter().map(|p| lg(p.y)).filter(|v| v.is_finite()).collect();
    let range = |v: &[f64]| {
        let lo = v.iter().copied().fold(f64::INFINITY, f64::min);
        let hi = v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        if lo.is_finite() {
            (lo.floor(), hi.ceil().max(lo.floor() + 1.0))
        } else {
            (0.0, 1.0)
        }
    };
    let ((x0, x1), (y0, y1)) = (range(&xs), range(&ys));
    let ax = Axes { x0, x1, y0, y1, log_x: true, right: W - R };
    ax.draw(&mut img, title, x_label, y_label);
    let (px, py) = (|x: f64| ax.px(x), |y: f64| ax.py(y));
    let at = |p: &Point| (px(if p.x > 0.0 { p.x.log10() } else { x0 }), py(if p.y > 0.0 { p.y.log10() } else { y0 }));
    let front = pareto_front(points);
    for w in front.windows(2) {
        line(&mut img, at(&points[w[0]]), at(&points[w[1]]), [200, 30, 30]);
    }
    for p in points {
        let (x, y) = at(p);
        disc(&mut img, x, y, 4.0, p.color);
    }
    for &i in &front {
        let (x, y) = at(&points[i]);
        for r in [7.0f64, 7.5] {
            for k in 0..64 {
                let a = k as f64 / 64.0 * std::f64::consts::TAU;
                let (qx, qy) = (x + r * a.cos(), y + r * a.sin());
                if qx >= 0.0 && qy >= 0.0 && (qx as u32) < W && (qy as u32) < H {
                    img.put_pixel(qx as u32, qy as u32, Rgb([200, 30, 30]));
                }
            }
        }
    }
    let mut ly = T + 10;
    for (name, c) in legend.iter().chain(std::iter::once(&("pareto front", [200u8, 30, 30]))) {
        disc(&mut img, (W - R - 150) as f64, ly as f64 + 4.0, 4.0, *c);
        draw_text(&mut img, W - R - 140, ly, name, 2, [0, 0, 0]);
        ly += 18;
    }
    save_as(path, &img)
}

/// A named, coloured polyline.
pub type Series = (String, [u8; 3], Vec<(f64, f64)>);

/// A line plot of several series, log y, linear or log x, with the legend in a panel beside
/// the data. `reference` draws a horizontal line at a value with its label (albedo = 1);
/// values of exactly 0, which a log axis cannot show, are rings on the bottom axis.
pub fn lines(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    log_x: bool,
    reference: Option<(f64, &str)>,
) -> Result<()> {
    // The legend panel: as wide as the longest name.
    let legend_w = series.iter().map(|s| text_width(&s.0, 2)).max().unwrap_or(0) + 40;
    let width = W + legend_w;
    let mut img = RgbImage::from_pixel(width, H, Rgb([255, 255, 255]));
    let fx = |v: f64| {
        if log_x {
            if v > 0.0 {
                v.log10()
            } else {
                f64::NAN
            }
        } else {
            v
        }
    };
    let fy = |v: f64| if v > 0.0 { v.log10() } else { f64::NAN };
    let all: Vec<(f64, f64)> =
        series.iter().flat_map(|s| s.2.iter().map(|&(x, y)| (fx(x), fy(y)))).chain(reference.map(|r| (f64::NAN, fy(r.0)))).collect();
    let fin = |v: f64| v.is_finite();
    let xs: Vec<f64> = all.iter().map(|p| p.0).filter(|v| fin(*v)).collect();
    let ys: Vec<f64> = all.iter().map(|p| p.1).filter(|v| fin(*v)).collect();
    let lo = |v: &[f64]| v.iter().copied().fold(f64::INFINITY, f64::min);
    let hi = |v: &[f64]| v.iter().copied().fold(f64::NEG_INFINITY, f64::max);
    let (mut x0, mut x1) = (lo(&xs), hi(&xs));
    if !x0.is_finite() {
        (x0, x1) = (0.0, 1.0);
    }
    if log_x {
        (x0, x1) = (x0.floor(), x1.ceil().max(x0.floor() + 1.0));
    } else if x1 <= x0 {
        x1 = x0 + 1.0;
    }
    let (y0, y1) = if ys.is_empty() { (-1.0, 0.0) } else { (lo(&ys).floor(), hi(&ys).ceil().max(lo(&ys).floor() + 1.0)) };
    let ax = Axes { x0, x1, y0, y1, log_x, right: W - R };
    ax.draw(&mut img, title, x_label, y_label);
    let (px, py) = (|x: f64| ax.px(x), |y: f64| ax.py(y));
    let black = [0, 0, 0];
    if let Some((v, label)) = reference {
        let y = py(v.log10());
        let mut x = L as f64;
        while x < ax.right as f64 {
            line(&mut img, (x, y), ((x + 8.0).min(ax.right as f64), y), [120, 120, 120]);
            x += 14.0;
        }
        draw_text(&mut img, L + 6, (y as u32).saturating_sub(16), label, 2, [90, 90, 90]);
    }
    let mut zeros = false;
    let mut ly = T + 10;
    for (name, c, pts) in series {
        let mapped: Vec<(f64, f64)> = pts.iter().map(|&(x, y)| (fx(x), fy(y))).filter(|p| fin(p.0) && fin(p.1)).collect();
        for w in mapped.windows(2) {
            line(&mut img, (px(w[0].0), py(w[0].1)), (px(w[1].0), py(w[1].1)), *c);
        }
        for &(x, y) in &mapped {
            disc(&mut img, px(x), py(y), 3.0, *c);
        }
        for &(x, _) in pts.iter().filter(|p| p.1 == 0.0 && fin(fx(p.0))) {
            let (cx, cy) = (px(fx(x)), (H - B) as f64);
            disc(&mut img, cx, cy, 4.0, *c);
            disc(&mut img, cx, cy, 2.0, [255, 255, 255]);
            zeros = true;
        }
        let lx = W - R + 20;
        disc(&mut img, lx as f64, ly as f64 + 4.0, 4.0, *c);
        draw_text(&mut img, lx + 10, ly, name, 2, black);
        ly += 18;
    }
    if zeros {
        draw_text(&mut img, W - R + 10, ly + 10, "rings on the x axis:", 2, [90, 90, 90]);
        draw_text(&mut img, W - R + 10, ly + 28, "exactly 0", 2, [90, 90, 90]);
    }
    let _ = width;
    save_as(path, &img)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ticks_fall_on_round_values() {
        assert_eq!(nice_ticks(0.0, 89.0, 6), [0.0, 20.0, 40.0, 60.0, 80.0]);
        let t = nice_ticks(0.0, 1.0, 5);
        assert_eq!(t.len(), 6);
        assert!(t.iter().zip([0.0, 0.2, 0.4, 0.6, 0.8, 1.0]).all(|(a, b)| (a - b).abs() < 1e-12), "{t:?}");
        assert_eq!(nice_ticks(-3.0, 3.0, 6), [-3.0, -2.0, -1.0, 0.0, 1.0, 2.0, 3.0]);
    }

    #[test]
    fn pareto_front_keeps_only_undominated_points() {
        let p = |x, y| Point { x, y, color: [0; 3] };
        let pts = [p(1.0, 5.0), p(2.0, 3.0), p(3.0, 4.0), p(0.5, 9.0), p(4.0, 1.0)];
        assert_eq!(pareto_front(&pts), vec![3, 0, 1, 4]);
    }
}
