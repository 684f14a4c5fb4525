//! `bench --energy` and `--energy-only`: the energy rows' plot and the rows alone.
use super::{progress, write_atomic, GpuArgs};
use anyhow::{Context, Result};
use std::path::Path;

/// Timed runs of each table at most (a device table takes seconds).
pub const ENERGY_RUNS: usize = 5;

fn title(date: &str, machine: &str, driver: &str) -> String {
    format!("{driver}, {machine}, {date}")
}

/// energy-runtime-vs-error.png of a report's energy rows into `dir`.
pub fn plot(r: &shadelab::lab::bench::Report, dir: &Path) -> Result<()> {
    let t = title(&r.date, &r.machine, &r.device.driver);
    shadelab::report::bench_energy::plot(&r.energy, &t, &dir.join(shadelab::report::bench_energy::ENERGY_PLOT))?;
    Ok(())
}

/// `--energy`'s rows (none without it).
pub fn rows_if(energy: bool, shader: &shadelab::pass::GpuShader, runs: usize) -> Result<Vec<shadelab::lab::bench::EnergyRow>> {
    if !energy {
        return Ok(Vec::new());
    }
    Ok(shadelab::lab::energy::bench::rows(shader, runs.min(ENERGY_RUNS), &progress(0))?)
}

/// `--energy-only`: the energy rows alone, printed, and with --report written there as
/// energy.md and its plot.
pub fn energy_rows_only(gpu: &GpuArgs, runs: usize, json: Option<&Path>, report: Option<&Path>) -> Result<()> {
    let shader = gpu.open()?;
    let bar = progress(0);
    let rows = shadelab::lab::energy::bench::rows(&shader, runs.min(ENERGY_RUNS), &bar)?;
    bar.finish_and_clear();
    let (date, machine) = (shadelab::lab::bench::today(), shadelab::lab::bench::machine_description());
    let info = shader.ctx.info();
    let md = format!(
        "Measured {date} on {machine}; device {} (driver {}).\n{}",
        info.name,
        info.driver,
        shadelab::report::bench_energy::markdown(&rows)
    );
    println!("{md}");
    if let Some(j) = json {
        write_atomic(j, serde_json::to_string_pretty(&rows)?.as_bytes())?;
    }
    if let Some(dir) = report {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        write_atomic(&dir.join("energy.md"), md.as_bytes())?;
        let path = dir.join(shadelab::report::bench_energy::ENERGY_PLOT);
        shadelab::report::bench_energy::plot(&rows, &title(&date, &machine, &info.driver), &path)?;
    }
    Ok(())
}
