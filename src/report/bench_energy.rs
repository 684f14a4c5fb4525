//! The bench report's energy section: the rows of `lab::energy::bench` as a table with the
//! issue's goal line, and their run time against error (energy-runtime-vs-error.png).
use crate::lab::bench::{fastest_within, pareto_rows, EnergyOn, EnergyRow};
use crate::lab::energy::bench::{GOAL_ERROR, GOAL_SECONDS, REFERENCE, REFERENCE_AVG_ORDER, SUBJECT};
use crate::Result;

const INTRO: &str = include_str!("templates/bench-energy.md");

/// The energy rows' run time against error (written where the report has energy rows).
pub const ENERGY_PLOT: &str = "energy-runtime-vs-error.png";

/// The section, after the bench's tables.
pub fn markdown(rows: &[EnergyRow]) -> String {
    use std::fmt::Write;
    let o = crate::lab::energy::Options::default();
    let reference = format!(
        "order {} x {} x {} (E_avg at {} nodes per panel)",
        REFERENCE.order, REFERENCE.theta_panels, REFERENCE.phi_panels, REFERENCE_AVG_ORDER
    );
    let runs = rows.first().map_or(0, |r| r.device_ms.runs);
    let values = [
        ("subject", SUBJECT.to_string()),
        ("res", o.res.to_string()),
        ("range", format!("{}..{}", o.range.0, o.range.1)),
        ("runs", runs.to_string()),
        ("reference", reference),
    ];
    let mut s = String::from("\n## Energy tables\n\n");
    s.push_str(&super::fill(INTRO, &values));
    s.push_str("\n| rule (order x theta x phi) | nodes per view | evaluations | device f32 s | min..max | device error | CPU f64 twin s | min..max | CPU twin error | device/cpu | spot check |\n");
    s.push_str("|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n");
    for r in rows {
        let (d, c) = (&r.device_ms, &r.cpu_twin_ms);
        let name = format!("{} x {} x {}{}", r.order, r.theta_panels, r.phi_panels, if r.default { " (default)" } else { "" });
        let spot = r.spot_check_error.map_or_else(|| "-".to_string(), |e| format!("{e:.2e}"));
        let _ = writeln!(
            s,
            "| {name} | {} | {} | {:.2} | {:.2}..{:.2} | {:.2e} | {:.2} | {:.2}..{:.2} | {:.2e} | {:.1} | {spot} |",
            r.nodes_per_view,
            r.evaluations,
            d.median * 1e-3,
            d.min * 1e-3,
            d.max * 1e-3,
            r.device_error,
            c.median * 1e-3,
            c.min * 1e-3,
            c.max * 1e-3,
            r.cpu_twin_error,
            d.median / c.median
        );
    }
    let front = |on| pareto_rows(rows, on).iter().map(|r| r.order.to_string()).collect::<Vec<_>>().join(", ");
    let _ = writeln!(
        s,
        "\nPareto front (the rules no other rule beats in both time and error), by order: device f32 {}; CPU f64 twin {}.",
        front(EnergyOn::Device),
        front(EnergyOn::CpuTwin)
    );
    let _ = writeln!(s, "\n{}\n\n{}", pipelines_line(rows), goal_line(rows));
    let _ = writeln!(s, "\n![energy tables: run time against error]({})", ENERGY_PLOT);
    s
}

/// What the device times hold of the pipelines' compile, and the process's first table.
fn pipelines_line(rows: &[EnergyRow]) -> String {
    let first = rows.iter().find_map(|r| r.first_table_ms).map_or_else(String::new, |ms| {
        format!(" The process's first device table (default rule, before the timed runs): {:.2} s.", ms * 1e-3)
    });
    let cache = if rows.iter().any(|r| r.driver_cache_off) {
        "Measured with the driver's shader cache off (MESA_SHADER_CACHE_DISABLE): every device table above compiles its pipelines (one per alpha, 32), most of its time."
    } else {
        "Measured with the driver's shader cache on: the device tables above read their pipelines (one per alpha, 32) from it, compiled by the first table where the cache lacked them."
    };
    format!("{cache}{first}")
}

/// The goal and whether the device met it, with the CPU twin's best beside it.
fn goal_line(rows: &[EnergyRow]) -> String {
    let best = |on| match fastest_within(rows, on, GOAL_ERROR) {
        Some(r) => {
            let (t, e) = r.seconds_and_error(on);
            format!("order {} ({t:.2} s, error {e:.2e})", r.order)
        }
        None => format!("no rule within {GOAL_ERROR:e}"),
    };
    let met = fastest_within(rows, EnergyOn::Device, GOAL_ERROR).is_some_and(|r| r.seconds_and_error(EnergyOn::Device).0 <= GOAL_SECONDS);
    format!(
        "Goal (issue 27): the 32 x 32 table at error <= {GOAL_ERROR:e} in <= {GOAL_SECONDS} s on the device: **{}**. Fastest within {GOAL_ERROR:e}: on the device {}; with the CPU twin {}.",
        if met { "met" } else { "not met" },
        best(EnergyOn::Device),
        best(EnergyOn::CpuTwin)
    )
}

/// Run time against error, log-log: the device f32 and the CPU f64 twin as two series, each
/// point labelled with its order, each series' Pareto front, the goal's two bounds; `subtitle`
/// names the machine.
pub fn plot(rows: &[EnergyRow], subtitle: &str, path: &std::path::Path) -> Result<()> {
    use crate::figure::plot::{labelled_points, series_color, LabelledPlot, LabelledSeries, Marker};
    let series = |name: &str, on, color, marker| LabelledSeries {
        name: name.to_string(),
        color,
        marker,
        labels_below: on == EnergyOn::CpuTwin,
        points: rows
            .iter()
            .map(|r| {
                let (t, e) = r.seconds_and_error(on);
                (e, t, r.order.to_string())
            })
            .collect(),
    };
    let both = [
        series("device f32", EnergyOn::Device, series_color("f32"), Marker::Circle),
        series("CPU f64 twin", EnergyOn::CpuTwin, series_color("f64"), Marker::Square),
    ];
    let (xg, yg) = (format!("goal: error <= {GOAL_ERROR:e} (vertical)"), format!("goal: <= {GOAL_SECONDS} s (horizontal)"));
    let notes = [
        "numbers: Gauss-Legendre nodes".to_string(),
        "per panel (the rule's order)".to_string(),
        format!("reference: twin at order {}", REFERENCE.order),
        format!("driver shader cache {}", if rows.iter().any(|r| r.driver_cache_off) { "off" } else { "on" }),
    ];
    let p = LabelledPlot {
        title: "shadelab energy, the 32 x 32 GGX table: run time against error",
        subtitle,
        x_label: "largest relative error of E and E_avg",
        y_label: "seconds per 32 x 32 table",
        series: &both,
        x_goal: Some((GOAL_ERROR, &xg)),
        y_goal: Some((GOAL_SECONDS, &yg)),
        notes: &notes,
    };
    labelled_points(path, &p)
}
