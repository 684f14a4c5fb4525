//! Bounds on the products of counts a user controls, checked before any work: each factor may
//! be within its own limit while their product asks for days of work or more memory than the
//! machine has (three `--set` ranges of 1,000 values are 10^9 renders). The limits are sized
//! for the reference machine (2 cores, 24 GB; lavapipe), where each takes under about an hour.
use crate::{Error, Result};

/// Images one `sweep` renders (the product of its `--set` counts): about 50-200 ms each at the
/// asset scenes' sizes; 1,000 thumbnails make a contact sheet of about 200 MB.
pub const MAX_SWEEP_STEPS: u64 = 1_000;
/// BRDFs one `explore` draws (files x BRDFs in each x the product of the `--set` counts):
/// about 1 s each; each keeps its lit sphere (2.4 MB) until the end.
pub const MAX_EXPLORE_SUBJECTS: u64 = 500;
/// Lobes one `explore` traces: subjects x `--angles`.
pub const MAX_EXPLORE_LOBES: u64 = 2_000;
/// Cells of one `bench` (scenes x sizes x precisions).
pub const MAX_BENCH_CELLS: u64 = 1_000;
/// Timed renders of one `bench`: cells x runs (the default is 8 x 3 x 3 x 7 = 504).
pub const MAX_BENCH_RENDERS: u64 = 10_000;
/// Evaluations of one `stress`: samples x cases x precisions (about 3 us each with the f64
/// reference: 10^9 is under an hour; the default, 10^6 samples over every model, is 1.7 x 10^8).
pub const MAX_STRESS_EVALUATIONS: u64 = 1_000_000_000;
/// Bins of one `sampling` test (cos theta x phi): each test holds two histograms of them and
/// integrates the pdf over every bin (Mitsuba's 101 x 202 is 20,402).
pub const MAX_SAMPLING_BINS: u64 = 1_000_000;
/// Draws of one `sampling`: subjects x `--wo` angles x `--samples` (about 10^7 a second on the
/// reference machine: 10^10 is under half an hour).
pub const MAX_SAMPLING_DRAWS: u64 = 10_000_000_000;

/// The product of `factors` ((name, count) pairs), refused past `limit` with every factor named:
/// "sweep: 1000000000 steps (1000 values of a x 1000 values of b x ...) is more than the 1000
/// allowed".
pub fn check(what: &str, unit: &str, factors: &[(String, usize)], limit: u64) -> Result<u64> {
    let count = factors.iter().fold(1u128, |p, (_, n)| p.saturating_mul(*n as u128));
    if count <= limit as u128 {
        return Ok(count as u64);
    }
    let how: Vec<String> = factors.iter().map(|(name, n)| format!("{n} {name}")).collect();
    Err(Error::TooMuchWork { what: what.to_string(), count, unit: unit.to_string(), how: how.join(" x "), limit })
}

/// The `--set` factors of a grid: "N values of KEY" each.
pub fn set_factors(sets: &[crate::scene::setting::Setting]) -> Vec<(String, usize)> {
    sets.iter().map(|s| (format!("values of {}", s.key), s.values.len())).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_product_past_its_limit_is_refused_with_every_factor_named() {
        let f = |v: &[usize]| v.iter().enumerate().map(|(i, &n)| (format!("f{i}"), n)).collect::<Vec<_>>();
        assert_eq!(check("sweep", "steps", &f(&[10, 100]), 1000).unwrap(), 1000);
        let e = check("sweep", "steps", &f(&[1000, 1000, 1000]), 1000).unwrap_err().to_string();
        assert_eq!(e, "sweep: 1000000000 steps (1000 f0 x 1000 f1 x 1000 f2) is more than the 1000 allowed");
        // No overflow however many factors.
        assert!(check("x", "y", &f(&[usize::MAX; 8]), u64::MAX).is_err());
        assert_eq!(check("x", "y", &[], 1).unwrap(), 1);
    }

    #[test]
    fn the_default_stress_suite_is_within_its_limit() {
        let cases: usize = crate::lab::stress::models().iter().map(|m| crate::lab::stress::cases(m).len()).sum();
        let evaluations = 1_000_000u64 * cases as u64 * 3;
        assert!(evaluations <= MAX_STRESS_EVALUATIONS, "{evaluations}");
    }
}
