//! The bench's energy rows: the 32 x 32 GGX table of `shadelab energy` (alpha 0.01..1, the
//! white-furnace setting) at several half-vector rules, whole tables timed on the device in
//! f32 and with the f64 CPU twin, each held to the twin's table at a much finer rule; the
//! default rule's device table also spot-checked as `shadelab energy` does (adaptive
//! quadrature, another algorithm).
use super::{load, shape, spot_check, table, Options, Table};
use crate::base::precision::Precision;
use crate::eval::energy::Rule;
use crate::lab::bench::{time, EnergyRow};
use crate::pass::GpuShader;
use crate::Result;

/// The model tabulated (in `lab::energy`'s white-furnace setting, over its default range and
/// resolution).
pub const SUBJECT: &str = "ggx";

/// The rules measured: the orders 6, 8, 12 (the default) and 16, at 5 theta panels and 2 phi
/// panels per quarter turn.
pub const RULES: [Rule; 4] = [
    Rule { order: 6, theta_panels: 5, phi_panels: 2 },
    Rule { order: 8, theta_panels: 5, phi_panels: 2 },
    Rule::DEFAULT,
    Rule { order: 16, theta_panels: 5, phi_panels: 2 },
];

/// The reference: the twin's table at order 24 (E_avg at 16 nodes per panel).
pub const REFERENCE: Rule = Rule { order: 24, theta_panels: 5, phi_panels: 2 };
pub const REFERENCE_AVG_ORDER: usize = 16;

/// What the issue asks of the table: this error in at most this many seconds.
pub const GOAL_ERROR: f64 = 1e-4;
pub const GOAL_SECONDS: f64 = 5.0;

/// The largest |a / b - 1| over E and E_avg (the first channel: the furnace tables are grey).
pub fn worst_relative(a: &Table, b: &Table) -> f64 {
    let cells = a.e.iter().flatten().zip(b.e.iter().flatten()).chain(a.e_avg.iter().zip(&b.e_avg));
    cells.map(|(x, y)| (x[0] / y[0] - 1.0).abs()).fold(0.0, f64::max)
}

/// Every row, each table timed `runs` times on the device and with the CPU twin, after one
/// device table at the default rule timed apart: the first in the process, which compiles the
/// table's pipelines (one per alpha, the same at every rule) where the driver's shader cache
/// lacks them.
pub fn rows(gpu: &GpuShader, runs: usize, bar: &indicatif::ProgressBar) -> Result<Vec<EnergyRow>> {
    let s = load(SUBJECT, &[], None)?;
    let hidden = indicatif::ProgressBar::hidden();
    bar.set_length(RULES.len() as u64 + 2);
    bar.set_message(format!("energy: the reference table (order {}, f64 twin)", REFERENCE.order));
    let fine = Options { rule: REFERENCE, avg_order: REFERENCE_AVG_ORDER, ..Default::default() };
    let reference = table(None, &s, &fine, Precision::F64, &hidden)?;
    bar.set_message(format!("energy: {SUBJECT} 32 x 32, the first device table (its pipelines built)"));
    let t0 = std::time::Instant::now();
    table(Some(gpu), &s, &Options::default(), Precision::F32, &hidden)?;
    let first_table_ms = t0.elapsed().as_secs_f64() * 1e3;
    bar.inc(1);
    let mut out = Vec::new();
    for rule in RULES {
        bar.set_message(format!("energy: {SUBJECT} 32 x 32 at order {}", rule.order));
        let o = Options { rule, ..Default::default() };
        let (device_ms, device) = time(runs, false, || table(Some(gpu), &s, &o, Precision::F32, &hidden))?;
        let (cpu_twin_ms, cpu) = time(runs, false, || table(None, &s, &o, Precision::F64, &hidden))?;
        let default = rule == Rule::DEFAULT;
        let spot_check_error = if default {
            let (checks, _) = spot_check(Some(gpu), &s, &o, &device)?;
            Some(checks.iter().map(|c| c.relative).fold(0.0, f64::max))
        } else {
            None
        };
        let nodes_per_view = rule.nodes_per_view(shape(&s.brdf).symmetric);
        out.push(EnergyRow {
            order: rule.order,
            theta_panels: rule.theta_panels,
            phi_panels: rule.phi_panels,
            default,
            nodes_per_view,
            evaluations: nodes_per_view * device.e.len() * (o.res + 3 * o.avg_order),
            device_ms,
            cpu_twin_ms,
            device_error: worst_relative(&device, &reference),
            cpu_twin_error: worst_relative(&cpu, &reference),
            spot_check_error,
            first_table_ms: default.then_some(first_table_ms),
            driver_cache_off: std::env::var_os("MESA_SHADER_CACHE_DISABLE").is_some_and(|v| v != "false" && v != "0"),
        });
        bar.inc(1);
    }
    Ok(out)
}
