//! Error metrics of a result against the f64 reference, and the per-pixel heatmap.
use crate::imageio::radiance::{Quantize, Radiance};
use crate::scene::gbuffer::GBuffer;
use crate::Result;
use glam::DVec3;
use serde::Serialize;
use std::path::Path;

/// References smaller than this count as this large in relative errors.
pub const REL_FLOOR: f64 = 1e-3;

/// Metrics of one channel (or of all channels together).
#[derive(Clone, Debug, Default, Serialize, serde::Deserialize)]
pub struct ChannelStats {
    pub max_abs: f64,
    /// max |err| / max(|ref|, REL_FLOOR).
    pub max_rel: f64,
    /// max |err| / |ref| over values with |ref| >= REL_FLOOR only.
    pub max_rel_significant: f64,
    pub rmse: f64,
    /// 99.9th percentile of |err|.
    pub p999_abs: f64,
    /// Largest distance in f32 units in the last place between the f32-rounded values.
    pub max_ulp_f32: u64,
    /// Pairs with a NaN (Inf) on either side, GPU or reference; left out of the other figures.
    pub nan: usize,
    pub inf: usize,
}

#[derive(Clone, Debug, Default, Serialize, serde::Deserialize)]
pub struct Metrics {
    pub pixels: usize,
    pub r: ChannelStats,
    pub g: ChannelStats,
    pub b: ChannelStats,
    pub overall: ChannelStats,
    /// Pixels whose 8-bit encoding differs, and the largest level difference.
    pub mismatches_8bit: usize,
    pub max_diff_8bit: u8,
}

/// Distance between two f32 values in representable steps (0 for equal, incl. +0/-0).
pub fn ulp_distance(a: f32, b: f32) -> u64 {
    if a.is_nan() || b.is_nan() {
        return u64::MAX;
    }
    let key = |x: f32| {
        let i = x.to_bits() as i32;
        if i < 0 {
            i64::from(i32::MIN) - i64::from(i)
        } else {
            i64::from(i)
        }
    };
    key(a).abs_diff(key(b))
}

/// The statistics of (got, want) pairs of one channel.
pub fn channel_stats(pairs: &mut [(f64, f64)]) -> ChannelStats {
    stats(pairs)
}

fn stats(pairs: &mut [(f64, f64)]) -> ChannelStats {
    let mut s = ChannelStats::default();
    let mut sq = 0.0;
    let mut errs = Vec::with_capacity(pairs.len());
    for &(got, want) in pairs.iter() {
        // A non-finite value on either side is counted and kept out of the error statistics
        // (where f64::max would silently drop a NaN).
        if got.is_nan() || want.is_nan() {
            s.nan += 1;
            continue;
        }
        if got.is_infinite() || want.is_infinite() {
            s.inf += 1;
            continue;
        }
        let e = (got - want).abs();
        errs.push(e);
        sq += e * e;
        s.max_abs = s.max_abs.max(e);
        s.max_rel = s.max_rel.max(e / want.abs().max(REL_FLOOR));
        if want.abs() >= REL_FLOOR {
            s.max_rel_significant = s.max_rel_significant.max(e / want.abs());
        }
        s.max_ulp_f32 = s.max_ulp_f32.max(ulp_distance(got as f32, want as f32));
    }
    if !errs.is_empty() {
        s.rmse = (sq / errs.len() as f64).sqrt();
        let k = ((errs.len() as f64 * 0.999).ceil() as usize).clamp(1, errs.len()) - 1;
        errs.select_nth_unstable_by(k, f64::total_cmp);
        s.p999_abs = errs[k];
    }
    s
}

/// Compares `got` with `reference` over the covered pixels of `gb`.
pub fn compare(got: &Radiance, reference: &Radiance, gb: &GBuffer, q: Quantize) -> Metrics {
    assert!(got.values.len() == gb.covered_count() && reference.values.len() == gb.covered_count(), "radiance of another G-buffer");
    compare_values(&got.values, &reference.values, q)
}

/// The metrics of two equally long lists of pixels.
pub fn compare_values(got: &[DVec3], reference: &[DVec3], q: Quantize) -> Metrics {
    let covered = 0..got.len().min(reference.len());
    let channel = |c: usize| -> Vec<(f64, f64)> { covered.clone().map(|i| (got[i][c], reference[i][c])).collect() };
    let (mut r, mut g, mut b) = (channel(0), channel(1), channel(2));
    let mut all: Vec<(f64, f64)> = r.iter().chain(&g).chain(&b).copied().collect();
    let mut m = Metrics {
        pixels: covered.len(),
        r: stats(&mut r),
        g: stats(&mut g),
        b: stats(&mut b),
        overall: stats(&mut all),
        ..Metrics::default()
    };
    for i in covered {
        let d = (0..3).map(|c| q.apply(got[i][c]).abs_diff(q.apply(reference[i][c]))).max().unwrap_or(0);
        m.mismatches_8bit += (d > 0) as usize;
        m.max_diff_8bit = m.max_diff_8bit.max(d);
    }
    m
}

/// Per-pixel relative error (largest channel), the quantity the heatmap shows.
pub fn pixel_error(got: DVec3, want: DVec3) -> f64 {
    (0..3)
        .map(|c| {
            let e = (got[c] - want[c]).abs();
            if e.is_nan() {
                f64::INFINITY
            } else {
                e / want[c].abs().max(REL_FLOOR)
            }
        })
        .fold(0.0, f64::max)
}

/// The heatmap's range in log10 of the relative error: from the decade of the smallest
/// non-zero error (no lower than -17, below f64's resolution) to that of the largest (at
/// least one decade), so that f64's 1e-16 and f32's 1e-7 are both told apart from exact zero.
fn log_range(errors: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for e in errors.filter(|e| e.is_finite() && *e > 0.0) {
        lo = lo.min(e);
        hi = hi.max(e);
    }
    if !lo.is_finite() {
        return (-9.0, 0.0);
    }
    let lo = lo.log10().floor().max(-17.0);
    (lo, hi.log10().ceil().max(lo + 1.0))
}

/// Writes the heatmap: log10 relative error per covered pixel (exact zero grey, background
/// black, NaN/Inf red), the colour bar with its decades below.
pub fn write_heatmap(path: &Path, got: &Radiance, reference: &Radiance, gb: &GBuffer) -> Result<()> {
    use crate::figure::plot::{heat_image, Axis, ColorBar, Grid, Scale, EXACT_ZERO};
    let (w, h) = (gb.width, gb.height);
    let errors: Vec<f64> = (0..gb.index.len()).map(|k| pixel_error(got.values[k], reference.values[k])).collect();
    let (lo, hi) = log_range(errors.iter().copied());
    let bar = ColorBar {
        axis: Axis {
            label: "relative error against f64 (largest channel)".into(),
            scale: Scale::Log,
            lo,
            hi,
            ticks: (w as usize / 110).clamp(4, 12),
        },
        notes: vec!["grey: exactly 0; red: NaN or infinite; black: background".into()],
    };
    let mut grid = Grid { width: w, height: h, colors: vec![[0, 0, 0]; (w * h) as usize] };
    for (&i, (&e, g)) in gb.index.iter().zip(errors.iter().zip(&got.values)) {
        grid.colors[i as usize] = if !e.is_finite() || !g.is_finite() {
            [255, 0, 0]
        } else if e == 0.0 {
            EXACT_ZERO
        } else {
            bar.color(e.log10())
        };
    }
    heat_image(path, None, &grid, None, &bar)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_heatmap_range_follows_the_errors() {
        assert_eq!(log_range([0.0, 4e-16, 3e-7].into_iter()), (-16.0, -6.0));
        assert_eq!(log_range([0.0, 1e-30].into_iter()), (-17.0, -16.0));
        assert_eq!(log_range([0.0, f64::NAN].into_iter()), (-9.0, 0.0));
        assert_eq!(log_range([2e-3].into_iter()), (-3.0, -2.0));
    }

    #[test]
    fn ulp_distance_counts_representable_steps() {
        assert_eq!(ulp_distance(1.0, 1.0), 0);
        assert_eq!(ulp_distance(0.0, -0.0), 0);
        assert_eq!(ulp_distance(1.0, f32::from_bits(1.0f32.to_bits() + 3)), 3);
        assert_eq!(ulp_distance(-f32::MIN_POSITIVE, f32::MIN_POSITIVE), 2 * f32::MIN_POSITIVE.to_bits() as u64);
    }

    #[test]
    fn stats_of_known_errors() {
        let mut v = vec![(1.0 + 1e-6, 1.0), (2e-4, 1e-4), (f64::NAN, 0.0)];
        let s = stats(&mut v);
        assert_eq!(s.nan, 1);
        assert!((s.max_abs - 1e-4).abs() < 1e-12);
        // 1e-4 / max(1e-4, 1e-3) = 0.1
        assert!((s.max_rel - 0.1).abs() < 1e-9);
        assert!((s.max_rel_significant - 1e-6).abs() < 1e-9);
    }

    #[test]
    fn non_finite_values_on_either_side_are_counted() {
        let mut v = vec![(1.0, f64::NAN), (f64::INFINITY, 1.0), (1.0, f64::NEG_INFINITY), (0.5, 0.5)];
        let s = stats(&mut v);
        assert_eq!((s.nan, s.inf), (1, 2));
        assert_eq!(s.max_abs, 0.0, "the finite pair is exact");
    }
}
