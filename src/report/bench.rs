//! The benchmark's report: report.md, switches.md and the run-time-against-error plot.
use crate::base::precision::Precision;
use crate::lab::bench::{Report, SwitchRow};
use crate::Result;

/// What the timing columns measure, under the tables.
const COLUMNS: &str = include_str!("templates/bench-columns.md");
/// How switches.md reads, above its table.
const SWITCHES: &str = include_str!("templates/bench-switches.md");

/// The report as markdown tables.
pub fn markdown(r: &Report) -> String {
    use std::fmt::Write;
    let mut s = String::new();
    let d = &r.device;
    let _ = writeln!(
        s,
        "Measured {} on {}; device {} ({}, driver {}), streaming copy {:.1} GB/s. Times are medians in ms.\n",
        r.date, r.machine, d.name, d.device_type, d.driver, r.stream_gbps
    );
    let _ = writeln!(s, "| scene | size | covered | raster | cpu f64 | precision | gpu pass | min..max | copy floor | pass/copy | memcpy | pass/memcpy | upload | readback | warm frame | end to end | cpu/gpu | max rel err | max abs err |");
    let _ = writeln!(s, "|---|---|---:|---:|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|");
    for c in &r.cells {
        // A scene of BRDF Explorer files has no CPU twin: its "cpu f64" is the device's f64.
        let scene = if c.reference == "gpu-f64" { format!("{} (reference: device f64)", c.scene) } else { c.scene.clone() };
        for g in &c.gpu {
            let _ = writeln!(
                s,
                "| {} | {}x{} | {} | {:.2} | {:.2} | {} | {:.2} | {:.2}..{:.2} | {:.2} | {:.1} | {:.2} | {:.1} | {:.2} | {:.2} | {:.1} | {:.1} | {:.1} | {:.2e} | {:.2e} |",
                scene, c.width, c.height, c.covered, c.raster_ms.median, c.cpu_f64_ms.median, g.precision,
                g.gpu_ms.median, g.gpu_ms.min, g.gpu_ms.max, g.copy_floor_ms.median, g.gpu_ms.median / g.copy_floor_ms.median,
                g.memcpy_ms.median, g.gpu_ms.median / g.memcpy_ms.median,
                g.upload_ms.median, g.readback_ms.median, g.frame_ms.median, g.end_to_end_ms.median, c.cpu_f64_ms.median / g.gpu_ms.median,
                g.metrics.overall.max_rel_significant, g.metrics.overall.max_abs
            );
        }
    }
    if !r.processes.is_empty() {
        let _ = writeln!(s, "\nFresh-process `shadelab render` at each scene's own size (whole-process wall time, warm SPIR-V and Mesa shader caches, medians of {} runs):\n", r.processes[0].gpu_ms.runs);
        let _ = writeln!(s, "| scene | gpu render | min..max | --device cpu | min..max | cpu/gpu |");
        let _ = writeln!(s, "|---|---:|---:|---:|---:|---:|");
        for p in &r.processes {
            let cpu = match &p.cpu_ms {
                Some(c) => format!("{:.1} | {:.1}..{:.1} | {:.2}", c.median, c.min, c.max, c.median / p.gpu_ms.median),
                None => "no CPU twin | - | -".to_string(),
            };
            let _ = writeln!(s, "| {} | {:.1} | {:.1}..{:.1} | {cpu} |", p.scene, p.gpu_ms.median, p.gpu_ms.min, p.gpu_ms.max);
        }
    }
    if let Some(b) = &r.batch {
        let _ = writeln!(s, "\n`shadelab render` of {} scenes at their own sizes, whole-process wall time, medians: one process {:.1} ms ({:.1} ms per scene), one process per scene {:.1} ms ({:.1} ms per scene, x{:.2}).", b.scenes.len(), b.one_process_ms.median, b.per_scene_ms(), b.separate_processes_ms.median, b.per_process_ms(), b.per_process_ms() / b.per_scene_ms());
    }
    let _ = write!(s, "\n{COLUMNS}");
    if !r.fits.is_empty() {
        s.push_str(&super::bench_fit::markdown(&r.fits));
    }
    if !r.energy.is_empty() {
        s.push_str(&super::bench_energy::markdown(&r.energy));
    }
    s
}

/// The files of a bench report directory (switches.md of an earlier --switches run is
/// replaced with the rest).
pub const REPORT_FILES: [&str; 7] =
    ["report.md", "report.json", "runtime-vs-error.png", "report.html", "switches.md", FIT_PLOT, super::bench_energy::ENERGY_PLOT];

/// The fit rows' run time against error (written where the report has fit rows).
pub const FIT_PLOT: &str = "fit-runtime-vs-error.png";

/// The run-time-against-error plot: one panel per scene, one point per GPU cell (pass time
/// per covered pixel, so that sizes compare; max relative error), coloured by precision, its
/// marker the size, and the Pareto front of each size.
pub fn plot(r: &Report, path: &std::path::Path) -> Result<()> {
    use crate::figure::plot::{scatter_panels, series_color, Panel, Point};
    let mut sizes: Vec<(u32, u32)> = r.cells.iter().map(|c| (c.width, c.height)).collect();
    sizes.sort_by_key(|&(w, h)| w as u64 * h as u64);
    sizes.dedup();
    let mut panels: Vec<(&str, Panel)> = Vec::new();
    for c in &r.cells {
        let group = sizes.iter().position(|&s| s == (c.width, c.height)).unwrap_or(0);
        let points = c.gpu.iter().map(|g| Point {
            x: g.metrics.overall.max_rel_significant,
            y: g.gpu_ms.median * 1e6 / c.covered.max(1) as f64,
            color: series_color(&g.precision),
            group,
        });
        match panels.iter_mut().find(|(p, _)| *p == c.path) {
            Some((_, panel)) => panel.points.extend(points),
            None => {
                // Scenes of the same file name in two folders: the panel says which.
                let twin = r.cells.iter().any(|o| o.scene == c.scene && o.path != c.path);
                let title = if twin { short_path(&c.path, 40) } else { c.scene.clone() };
                panels.push((&c.path, Panel { title, points: points.collect() }));
            }
        }
    }
    let panels: Vec<Panel> = panels.into_iter().map(|(_, p)| p).collect();
    // The driver, not just the device name: lavapipe's name is the same on every Mesa.
    let title = format!("GPU pass time against max relative error: {}, {}, {}", r.device.driver, r.machine, r.date);
    let measured = |p: &str| r.cells.iter().any(|c| c.gpu.iter().any(|g| g.precision == p));
    let colors: Vec<(String, [u8; 3])> =
        ["f16", "f32", "f64"].into_iter().filter(|&p| measured(p)).map(|p| (p.to_string(), series_color(p))).collect();
    let groups: Vec<String> = sizes.iter().map(|(w, h)| format!("{w}x{h}")).collect();
    scatter_panels(path, &title, ("max rel error (ref >= 1e-3)", "ns per covered pixel"), &panels, &groups, &colors)
}

/// A path in at most about `n` characters for a panel title: leading `..` dropped, then the
/// last components that fit, after ".../".
fn short_path(path: &str, n: usize) -> String {
    let parts: Vec<&str> = path.split('/').filter(|c| *c != ".." && *c != "." && !c.is_empty()).collect();
    let mut out = String::new();
    for c in parts.iter().rev() {
        let next = if out.is_empty() { c.to_string() } else { format!("{c}/{out}") };
        if next.len() > n && !out.is_empty() {
            return format!(".../{out}");
        }
        out = next;
    }
    out
}

pub fn switches_markdown(rows: &[SwitchRow], size: (u32, u32), p: Precision) -> String {
    use std::fmt::Write;
    let intro = [("width", size.0.to_string()), ("height", size.1.to_string()), ("precision", p.name().to_string())];
    let mut s = super::fill(SWITCHES, &intro) + "\n";
    s.push_str("| scene | variant | gpu pass | x baseline | end to end | x baseline | max rel err | max abs err |\n|---|---|---:|---:|---:|---:|---:|---:|\n");
    for r in rows {
        let g = if r.gpu_ms.runs > 0 { format!("{:.2}", r.gpu_ms.median) } else { "-".into() };
        let gr = if r.gpu_ratio.is_finite() { format!("{:.2}", r.gpu_ratio) } else { "-".into() };
        let err = |x: f64| if x.is_finite() { format!("{x:.2e}") } else { "-".into() };
        let _ = writeln!(
            s,
            "| {} | {} | {g} | {gr} | {:.2} | {:.2} | {} | {} |",
            r.scene,
            r.variant,
            r.end_to_end_ms.median,
            r.end_to_end_ratio,
            err(r.max_rel),
            err(r.max_abs)
        );
    }
    s
}

#[cfg(test)]
mod tests {
    #[test]
    fn panel_titles_keep_the_end_of_a_path() {
        assert_eq!(super::short_path("../shared/seed-framework/scenes/oren-nayar.toml", 40), ".../seed-framework/scenes/oren-nayar.toml");
        assert_eq!(super::short_path("assets/scenes/oren-nayar.toml", 40), "assets/scenes/oren-nayar.toml");
    }
}
