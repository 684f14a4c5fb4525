//! One axis of a plot: its scale, its range in plot units and its ticks at round values.
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;
use std::ops::Range;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Scale {
    Linear,
    /// log10: values <= 0 have no place on it (a plot shows exact zeros apart).
    Log,
}

/// An axis in plot units: the value itself (linear) or its log10 (log).
#[derive(Clone, Debug)]
pub struct Axis {
    pub label: String,
    pub scale: Scale,
    pub lo: f64,
    pub hi: f64,
    /// About how many labelled ticks fit along it (a long log axis labels every k-th decade).
    pub ticks: usize,
}

impl Axis {
    /// The axis that holds `values` (data units; those a log axis cannot show are left out):
    /// whole decades on a log axis, round ends on a linear one.
    pub fn fit(label: &str, scale: Scale, values: impl IntoIterator<Item = f64>) -> Axis {
        let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
        for v in values.into_iter().filter_map(|v| Self::map(scale, v)) {
            lo = lo.min(v);
            hi = hi.max(v);
        }
        if !lo.is_finite() {
            (lo, hi) = (0.0, 1.0);
        }
        let (lo, hi) = match scale {
            Scale::Log => (lo.floor(), hi.ceil().max(lo.floor() + 1.0)),
            Scale::Linear if hi - lo < 1e-12 => (lo - 0.5, hi + 0.5),
            Scale::Linear => {
                let step = nice_step(hi - lo, 6);
                ((lo / step).floor() * step, (hi / step).ceil() * step)
            }
        };
        Axis { label: label.to_string(), scale, lo, hi, ticks: 7 }
    }

    /// An axis over a fixed range (data units).
    pub fn fixed(label: &str, scale: Scale, lo: f64, hi: f64) -> Axis {
        let m = |v| Self::map(scale, v).unwrap_or(-17.0);
        Axis { label: label.to_string(), scale, lo: m(lo), hi: m(hi), ticks: 7 }
    }

    /// A value in plot units; None where the scale has no place for it (<= 0 on log, NaN).
    pub fn map(scale: Scale, v: f64) -> Option<f64> {
        match scale {
            Scale::Linear if v.is_finite() => Some(v),
            Scale::Log if v > 0.0 && v.is_finite() => Some(v.log10()),
            _ => None,
        }
    }

    /// The same axis with about `n` labelled ticks.
    pub fn with_ticks(self, n: usize) -> Axis {
        Axis { ticks: n.max(2), ..self }
    }

    pub fn to_plot(&self, v: f64) -> Option<f64> {
        Self::map(self.scale, v)
    }

    /// Labelled tick positions (plot units).
    pub fn ticks(&self) -> Vec<f64> {
        match self.scale {
            Scale::Linear => nice_ticks(self.lo, self.hi, self.ticks - 1),
            Scale::Log => {
                let short = self.hi - self.lo <= 2.0;
                // Every k-th decade, at multiples of k, so that the labels fit.
                let k = ((self.hi - self.lo) / self.ticks as f64).ceil().max(1.0) as i32;
                let mut t = Vec::new();
                for d in (self.lo.ceil() as i32..=self.hi.floor() as i32).filter(|d| d.rem_euclid(k) == 0) {
                    t.push(d as f64);
                    if short {
                        t.extend([2f64, 5.0].map(|m| d as f64 + m.log10()).into_iter().filter(|v| *v <= self.hi + 1e-9));
                    }
                }
                // One decade labels too few: label 2 and 5 below the first decade as well.
                if short && self.lo.fract() != 0.0 {
                    let d = self.lo.floor();
                    t.extend([2f64, 5.0].map(|m| d + m.log10()).into_iter().filter(|v| *v >= self.lo));
                }
                t.sort_by(f64::total_cmp);
                t
            }
        }
    }

    /// Faint grid lines between the ticks: 2..9 times each decade on a log axis.
    fn light(&self) -> Vec<f64> {
        match self.scale {
            Scale::Linear => Vec::new(),
            // Long axes: a faint line at each decade, labelled or not.
            Scale::Log if self.hi - self.lo > 8.0 => (self.lo.ceil() as i32..=self.hi as i32).map(f64::from).collect(),
            Scale::Log => (self.lo.floor() as i32..=self.hi as i32)
                .flat_map(|d| (2..10).map(move |m| d as f64 + (m as f64).log10()))
                .filter(|v| *v > self.lo && *v < self.hi)
                .collect(),
        }
    }

    /// A tick's label: "1e-7", "2e-7" on a log axis (plain numbers from 0.01 to 1000), the
    /// rounded value on a linear one (0.6000000000000001 is a tick of 0.6).
    pub fn label_of(&self, t: f64) -> String {
        match self.scale {
            Scale::Linear => linear_label(t),
            Scale::Log => {
                let d = t.floor();
                let m = 10f64.powf(t - d).round();
                let (m, d) = if m >= 10.0 { (1.0, d + 1.0) } else { (m, d) };
                match d as i32 {
                    -2..=3 => format!("{}", m * 10f64.powi(d as i32)).trim_end_matches(".0").to_string(),
                    e if m == 1.0 => format!("1e{e}"),
                    e => format!("{m}e{e}"),
                }
            }
        }
    }

    /// The plotters coordinate with these ticks.
    pub(crate) fn coord(&self) -> Ticked {
        Ticked { inner: (self.lo..self.hi).into(), bold: self.ticks(), light: self.light() }
    }
}

/// A linear tick's value as a label, rounded to 1e-6 (0.6000000000000001 is 0.6).
pub(crate) fn linear_label(v: f64) -> String {
    format!("{}", (v * 1e6).round() / 1e6)
}

/// A linear plotters coordinate with the ticks given. (plotters' own WithKeyPoints loses the
/// value formatter of the f64 coordinate it wraps; every label here comes from `label_of`.)
pub(crate) struct Ticked {
    inner: RangedCoordf64,
    bold: Vec<f64>,
    light: Vec<f64>,
}

impl Ranged for Ticked {
    type ValueType = f64;
    type FormatOption = DefaultFormatting;
    fn range(&self) -> Range<f64> {
        self.inner.range()
    }
    fn map(&self, v: &f64, limit: (i32, i32)) -> i32 {
        self.inner.map(v, limit)
    }
    fn key_points<H: KeyPointHint>(&self, hint: H) -> Vec<f64> {
        if hint.weight().allow_light_points() {
            self.light.clone()
        } else {
            self.bold.clone()
        }
    }
}

fn nice_step(span: f64, n: usize) -> f64 {
    let raw = span / n.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    [1.0, 2.0, 5.0, 10.0].iter().map(|m| m * mag).find(|s| *s >= raw * (1.0 - 1e-9)).unwrap_or(10.0 * mag)
}

/// Tick positions at round values (1, 2 or 5 times a power of ten) covering [a, b], about `n`.
pub(crate) fn nice_ticks(a: f64, b: f64, n: usize) -> Vec<f64> {
    let step = nice_step(b - a, n);
    let mut t = (a / step - 1e-9).ceil() * step;
    let mut v = Vec::new();
    while t <= b + step * 1e-9 {
        v.push(if t.abs() < step * 1e-9 { 0.0 } else { t });
        t += step;
    }
    v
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
    fn a_fitted_linear_axis_ends_on_ticks() {
        let a = Axis::fit("x", Scale::Linear, [0.0, 89.0]);
        assert_eq!((a.lo, a.hi), (0.0, 100.0));
        assert_eq!(a.label_of(a.ticks()[1]), "20");
    }

    #[test]
    fn log_axes_label_their_decades() {
        let a = Axis::fit("e", Scale::Log, [3e-8, 0.0, 2e-3, f64::NAN]);
        assert_eq!((a.lo, a.hi), (-8.0, -2.0));
        let labels: Vec<String> = a.ticks().iter().map(|&t| a.label_of(t)).collect();
        assert_eq!(labels, ["1e-8", "1e-7", "1e-6", "1e-5", "1e-4", "1e-3", "0.01"]);
        // One decade: 2 and 5 labelled too.
        let b = Axis::fit("e", Scale::Log, [1.2e-7, 8e-7]);
        let labels: Vec<String> = b.ticks().iter().map(|&t| b.label_of(t)).collect();
        assert_eq!(labels, ["1e-7", "2e-7", "5e-7", "1e-6"]);
        // Sixteen decades in room for five labels: every fourth, at multiples of four.
        let c = Axis::fit("e", Scale::Log, [1e-16, 1.0]).with_ticks(5);
        let labels: Vec<String> = c.ticks().iter().map(|&t| c.label_of(t)).collect();
        assert_eq!(labels, ["1e-16", "1e-12", "1e-8", "1e-4", "1"]);
    }
}
