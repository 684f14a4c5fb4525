//! Repeated timings and their median and spread.
use crate::Result;
use serde::{Deserialize, Serialize};
use std::time::Instant;

/// Median and spread of repeated timings, in ms.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Timing {
    pub median: f64,
    pub min: f64,
    pub max: f64,
    pub runs: usize,
}

impl Timing {
    pub fn of(mut v: Vec<f64>) -> Timing {
        v.sort_by(f64::total_cmp);
        let n = v.len();
        if n == 0 {
            return Timing::default();
        }
        let median = if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) };
        Timing { median, min: v[0], max: v[n - 1], runs: n }
    }
}

/// Times `f` `runs` times (after one untimed warm-up when `warm`), in ms.
pub fn time<T>(runs: usize, warm: bool, mut f: impl FnMut() -> Result<T>) -> Result<(Timing, T)> {
    let mut last = if warm { Some(f()?) } else { None };
    let mut v = Vec::with_capacity(runs);
    for _ in 0..runs.max(1) {
        let t = Instant::now();
        last = Some(f()?);
        v.push(t.elapsed().as_secs_f64() * 1e3);
    }
    Ok((Timing::of(v), last.expect("at least one run")))
}
