//! The bench's rows of `shadelab energy` (computed by `lab::energy::bench`): the 32 x 32 GGX
//! table's run time on the device in f32 and with the f64 CPU twin, against its error, as the
//! half-vector rule's order changes.
use super::Timing;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct EnergyRow {
    /// The half-vector rule: Gauss-Legendre nodes per panel, theta panels, phi panels per
    /// quarter turn.
    pub order: usize,
    pub theta_panels: usize,
    pub phi_panels: usize,
    /// `shadelab energy`'s rule (the spot checks are run at it alone).
    pub default: bool,
    pub nodes_per_view: usize,
    /// BRDF evaluations of the whole table (E's views and E_avg's).
    pub evaluations: usize,
    /// Whole tables, ms: on the device in f32 (the table's pipelines, one per alpha, the
    /// evaluations and the sums on the host), and with the f64 CPU twin on the CPU's cores.
    pub device_ms: Timing,
    pub cpu_twin_ms: Timing,
    /// The largest |table / reference - 1| over E and E_avg, the reference the twin's table
    /// at a much finer rule (`lab::energy::bench::REFERENCE`).
    pub device_error: f64,
    pub cpu_twin_error: f64,
    /// The largest relative error of `shadelab energy`'s spot checks of the device table (the
    /// twin by adaptive quadrature, an independent algorithm), at the default rule only.
    pub spot_check_error: Option<f64>,
    /// The process's first device table, ms, untimed in `device_ms`, at the default rule
    /// only: where the driver's shader cache lacks the table's pipelines, their compile.
    #[serde(default)]
    pub first_table_ms: Option<f64>,
    /// The driver's shader cache was off (MESA_SHADER_CACHE_DISABLE set, as `make test` runs):
    /// every device table compiled its pipelines in the timed runs.
    #[serde(default)]
    pub driver_cache_off: bool,
}

/// Where a row ran, for `fastest_within`.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum EnergyOn {
    Device,
    CpuTwin,
}

impl EnergyRow {
    /// The median time (s) and the error of the row on `on`.
    pub fn seconds_and_error(&self, on: EnergyOn) -> (f64, f64) {
        match on {
            EnergyOn::Device => (self.device_ms.median * 1e-3, self.device_error),
            EnergyOn::CpuTwin => (self.cpu_twin_ms.median * 1e-3, self.cpu_twin_error),
        }
    }
}

/// The fastest row on `on` whose error is at most `error` (None: no row reaches it).
pub fn fastest_within(rows: &[EnergyRow], on: EnergyOn, error: f64) -> Option<&EnergyRow> {
    rows.iter()
        .filter(|r| r.seconds_and_error(on).1 <= error)
        .min_by(|a, b| a.seconds_and_error(on).0.total_cmp(&b.seconds_and_error(on).0))
}

/// The rows on `on` no other row beats in both time and error (smaller is better), by
/// increasing error.
pub fn pareto_rows(rows: &[EnergyRow], on: EnergyOn) -> Vec<&EnergyRow> {
    let mut v: Vec<&EnergyRow> = rows.iter().collect();
    v.sort_by(|a, b| {
        let (ta, ea) = a.seconds_and_error(on);
        let (tb, eb) = b.seconds_and_error(on);
        ea.total_cmp(&eb).then(ta.total_cmp(&tb))
    });
    let mut best = f64::INFINITY;
    v.retain(|r| {
        let t = r.seconds_and_error(on).0;
        let keep = t < best;
        best = best.min(t);
        keep
    });
    v
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(order: usize, device: (f64, f64), cpu: (f64, f64)) -> EnergyRow {
        let ms = |s: f64| Timing { median: s * 1e3, min: s * 1e3, max: s * 1e3, runs: 3 };
        EnergyRow {
            order,
            theta_panels: 5,
            phi_panels: 2,
            default: order == 12,
            nodes_per_view: 0,
            evaluations: 0,
            device_ms: ms(device.0),
            cpu_twin_ms: ms(cpu.0),
            device_error: device.1,
            cpu_twin_error: cpu.1,
            spot_check_error: None,
            first_table_ms: None,
            driver_cache_off: false,
        }
    }

    /// An earlier measurement (examples/energy_rules.rs, driver cache off): order 6 and 8 are slower on the device
    /// than order 12 and less accurate, so only 12 and 16 are on its front; on the CPU every
    /// order is.
    fn measured() -> Vec<EnergyRow> {
        vec![
            row(6, (5.04, 3.90e-4), (0.14, 3.91e-4)),
            row(8, (4.86, 1.17e-4), (0.30, 1.17e-4)),
            row(12, (3.90, 1.54e-5), (0.78, 1.92e-5)),
            row(16, (6.83, 1.43e-6), (1.14, 2.69e-6)),
        ]
    }

    #[test]
    fn the_pareto_rows_drop_a_row_beaten_in_both_time_and_error() {
        let rows = measured();
        let orders = |on| pareto_rows(&rows, on).iter().map(|r| r.order).collect::<Vec<_>>();
        assert_eq!(orders(EnergyOn::Device), vec![16, 12]);
        assert_eq!(orders(EnergyOn::CpuTwin), vec![16, 12, 8, 6]);
    }

    #[test]
    fn a_tie_in_error_keeps_the_faster_row_only() {
        let rows = vec![row(6, (2.0, 1e-4), (1.0, 1e-4)), row(8, (1.0, 1e-4), (1.0, 1e-4))];
        let front = pareto_rows(&rows, EnergyOn::Device);
        assert_eq!(front.iter().map(|r| r.order).collect::<Vec<_>>(), vec![8]);
        // Equal in both: one of them, not both.
        assert_eq!(pareto_rows(&rows, EnergyOn::CpuTwin).len(), 1);
    }

    #[test]
    fn the_goal_picks_the_fastest_row_within_the_error() {
        let rows = measured();
        assert_eq!(fastest_within(&rows, EnergyOn::Device, 1e-4).map(|r| r.order), Some(12));
        assert_eq!(fastest_within(&rows, EnergyOn::CpuTwin, 1e-4).map(|r| r.order), Some(12));
        assert_eq!(fastest_within(&rows, EnergyOn::CpuTwin, 2e-4).map(|r| r.order), Some(8));
        assert!(fastest_within(&rows, EnergyOn::Device, 1e-7).is_none());
    }
}
