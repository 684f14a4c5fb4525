//! `bench`: run time against error, the skip switches, and rebuilding a report.
use super::{bounded, note, parse_size, progress, write_atomic, GpuArgs};
use anyhow::{Context, Result};
use shadelab::base::fsutil::OutputSet;
use shadelab::pass::shadergen::Precision;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct BenchArgs {
    /// Scene files (default: the project's assets/scenes, built into the binary).
    scenes: Vec<PathBuf>,
    #[command(flatten)]
    gpu: GpuArgs,
    /// Resolutions as WxH, comma separated.
    #[arg(long, default_value = "500x480,1920x1080,3840x2160", value_delimiter = ',', value_parser = parse_size)]
    sizes: Vec<(u32, u32)>,
    /// Working precisions to measure, comma separated.
    #[arg(long, value_enum, default_value = "f16,f32,f64", value_delimiter = ',')]
    precision: Vec<Precision>,
    /// Timed runs per measurement (medians are reported), 1..=1000.
    #[arg(long, default_value_t = 7, value_parser = bounded::<1, 1000>)]
    runs: usize,
    /// Write the whole report as JSON here.
    #[arg(long)]
    json: Option<PathBuf>,
    /// Write report.md, report.json and runtime-vs-error.png into this directory.
    #[arg(long)]
    report: Option<PathBuf>,
    /// Measure each skip switch instead (first size, first precision): report.md gets
    /// switches.md beside it.
    #[arg(long)]
    switches: bool,
    /// Measure the importance samplers' draws per second instead: GGX on the device (f32,
    /// f64) with its histogram, and the f64 CPU twin, with each run's chi-square p; report.md
    /// gets sampling.md beside it.
    #[arg(long, conflicts_with = "switches")]
    sampling: bool,
    /// Draws per device run of --sampling (the CPU twin draws a tenth of them).
    #[arg(long, default_value = "1e8", value_parser = parse_draws, requires = "sampling")]
    draws: u64,
    /// Measure nothing: rebuild report.md, report.html and runtime-vs-error.png in DIR from
    /// its report.json (after an upgrade of shadelab's reports).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["scenes", "report", "json", "switches", "sampling"])]
    replot: Option<PathBuf>,
    /// Add the `fit` rows (fits of GGX to known targets, device against CPU twin, run time
    /// against error; about two minutes on lavapipe) and fit-runtime-vs-error.png.
    #[arg(long, conflicts_with_all = ["fit_only", "switches"])]
    fit: bool,
    /// Only the `fit` rows: printed, and with --report written there as fit.md and
    /// fit-runtime-vs-error.png (beside a full report's files).
    #[arg(long, conflicts_with_all = ["switches", "replot"])]
    fit_only: bool,
    /// Add the `energy` rows (the 32 x 32 GGX albedo table at four rule orders, device f32
    /// against the f64 CPU twin, run time against error; about 20 s on lavapipe at --runs 3,
    /// a minute with the driver's shader cache off) and energy-runtime-vs-error.png.
    #[arg(long, conflicts_with_all = ["energy_only", "fit_only", "switches", "sampling", "replot"])]
    energy: bool,
    /// Only the `energy` rows: printed, and with --report written there as energy.md and
    /// energy-runtime-vs-error.png (beside a full report's files).
    #[arg(long, conflicts_with_all = ["switches", "replot", "sampling", "fit_only"])]
    energy_only: bool,
}

pub fn run(args: BenchArgs) -> Result<()> {
    if args.energy_only {
        return super::bench_energy::energy_rows_only(&args.gpu, args.runs, args.json.as_deref(), args.report.as_deref());
    }
    let BenchArgs { scenes, gpu, sizes, precision, runs, json, report, switches, sampling, draws, replot, fit, fit_only, energy, .. } =
        args;
    if let Some(dir) = replot {
        return rebuild(&dir);
    }
    if fit_only {
        return fit_rows_only(&gpu, runs, json.as_deref(), report.as_deref());
    }
    // Without scene arguments: the project's scenes, built into the binary.
    let builtin = if scenes.is_empty() { Some(shadelab::lab::bench::BuiltinScenes::write()?) } else { None };
    let mut inputs = shadelab::base::fsutil::Inputs::new("bench");
    if builtin.is_none() {
        for s in &scenes {
            inputs.add_scene(&shadelab::scene::Scene::load(s)?);
        }
    }
    let scenes = builtin.as_ref().map_or(scenes, |b| b.scenes.clone());
    bench_limits(&scenes, &sizes, &precision, runs, switches)?;
    json.iter().try_for_each(|j| inputs.check_file(j))?;
    if let Some(dir) = report.as_ref().filter(|_| switches) {
        inputs.check_file(&dir.join("switches.md"))?;
    }
    // --switches adds switches.md to a report directory; a full run replaces the set.
    let out = report
        .as_ref()
        .filter(|_| !switches)
        .map(|d| OutputSet::begin(d, &inputs, &shadelab::report::bench::REPORT_FILES.map(String::from)))
        .transpose()?;
    if sampling {
        return bench_sampling(&gpu, draws, runs, json.as_deref(), report.as_deref());
    }
    let shader = gpu.open()?;
    if switches {
        let (size, p) = (sizes[0], precision[0]);
        let n = scenes.len() * (shadelab::lab::bench::switch_variants().len() + shadelab::lab::bench::CACHE_VARIANTS);
        let bar = progress(n as u64);
        let rows = shadelab::lab::bench::switches(&shader, &scenes, size, p, runs, &bar)?;
        bar.finish_and_clear();
        let md = shadelab::report::bench::switches_markdown(&rows, size, p);
        println!("{md}");
        if let Some(j) = &json {
            write_atomic(j, serde_json::to_string_pretty(&rows)?.as_bytes())?;
        }
        if let Some(dir) = &report {
            std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
            write_atomic(&dir.join("switches.md"), md.as_bytes())?;
        }
        return Ok(());
    }
    let cfg = shadelab::lab::bench::BenchConfig { scenes, resolutions: sizes, precisions: precision, runs };
    let bar = progress((cfg.scenes.len() * cfg.resolutions.len() * cfg.precisions.len()) as u64);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} cells, {elapsed} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let mut r = shadelab::lab::bench::run(&shader, &cfg, &bar)?;
    bar.set_message("fresh-process renders, one process against one per scene");
    (r.processes, r.batch) = shadelab::lab::bench::process_costs(&cfg.scenes, runs.max(11), gpu.name.as_deref())?;
    bar.finish_and_clear();
    if fit {
        r.fits = shadelab::lab::fit::bench::rows(&shader, runs.min(FIT_RUNS), &progress(0))?;
    }
    r.energy = super::bench_energy::rows_if(energy, &shader, runs)?;
    let md = shadelab::report::bench::markdown(&r);
    println!("{md}");
    let text = serde_json::to_string_pretty(&r)?;
    if let Some(j) = &json {
        write_atomic(&json_path(j, out.as_ref()), text.as_bytes())?;
    }
    if let (Some(out), Some(dir)) = (out, &report) {
        write_bench_report(&r, out.dir(), &md, text.as_bytes())?;
        out.commit()?;
        note(format!("report in {} (report.md, report.html)", dir.display()));
    }
    Ok(())
}

/// A count of draws, written whole or as 1e8, within 10..=1e10.
fn parse_draws(s: &str) -> Result<u64, String> {
    let x: f64 = s.trim().parse().map_err(|_| format!("\"{s}\" is not a number"))?;
    if !(10.0..=1e10).contains(&x) || x.fract() != 0.0 {
        return Err(format!("{s}: expected a whole number of draws in 10..=1e10"));
    }
    Ok(x as u64)
}

/// `--sampling`: the samplers' rates, printed, and written as sampling.md (and JSON).
fn bench_sampling(gpu: &GpuArgs, draws: u64, runs: usize, json: Option<&std::path::Path>, report: Option<&std::path::Path>) -> Result<()> {
    let shader = gpu.open()?;
    let bar = progress(9);
    let rows = shadelab::lab::bench::sampling(&shader, draws, draws / 10, runs, &bar)?;
    let power = shadelab::lab::bench::power(&shader, draws, &bar)?;
    bar.finish_and_clear();
    let i = shader.ctx.info();
    let md = shadelab::report::bench_sampling::markdown(
        &rows,
        &power,
        &shadelab::lab::bench::machine_description(),
        &format!("{} ({})", i.name, i.driver),
    );
    println!("{md}");
    if let Some(j) = json {
        let both = serde_json::json!({ "rates": rows, "power": power });
        write_atomic(j, serde_json::to_string_pretty(&both)?.as_bytes())?;
    }
    if let Some(dir) = report {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        write_atomic(&dir.join("sampling.md"), md.as_bytes())?;
    }
    Ok(())
}

/// `--replot DIR`: report.md, report.html and the plot rebuilt from DIR's report.json.
fn rebuild(dir: &std::path::Path) -> Result<()> {
    let path = dir.join("report.json");
    let text = std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?;
    let r: shadelab::lab::bench::Report =
        serde_json::from_slice(&text).with_context(|| format!("{}: not a bench report", path.display()))?;
    // report.json stays as it is (its bytes, carried into the new set, as are the set's
    // other files): it is what the report is rebuilt from, so it is no input to guard the
    // directory against.
    let out =
        OutputSet::begin(dir, &shadelab::base::fsutil::Inputs::new("bench"), &shadelab::report::bench::REPORT_FILES.map(String::from))?;
    write_bench_report(&r, out.dir(), &shadelab::report::bench::markdown(&r), &text)?;
    out.keep_previous()?;
    out.commit()?;
    note(format!("rebuilt the report in {} from report.json", dir.display()));
    Ok(())
}

/// Where --json goes: into the report's set where it names a file of the report directory (the
/// set then owns it, and the next run may replace it), else where it names.
fn json_path(json: &std::path::Path, set: Option<&OutputSet>) -> PathBuf {
    let (Some(set), Some(name), Some(parent)) = (set, json.file_name(), json.parent()) else { return json.to_path_buf() };
    let parent = if parent.as_os_str().is_empty() { std::path::Path::new(".") } else { parent };
    let resolved = std::fs::canonicalize(parent).or_else(|_| std::path::absolute(parent));
    if resolved.is_ok_and(|p| p == set.target()) {
        set.dir().join(name)
    } else {
        json.to_path_buf()
    }
}

/// The bench's cells and timed renders against their limits, before any work.
fn bench_limits(scenes: &[PathBuf], sizes: &[(u32, u32)], precision: &[Precision], runs: usize, switches: bool) -> Result<()> {
    use shadelab::lab::limits::{check, MAX_BENCH_CELLS, MAX_BENCH_RENDERS};
    let mut f = vec![("scenes".to_string(), scenes.len())];
    if switches {
        f.push(("variants".into(), shadelab::lab::bench::switch_variants().len() + shadelab::lab::bench::CACHE_VARIANTS));
    } else {
        f.extend([("sizes".into(), sizes.len()), ("precisions".into(), precision.len())]);
    }
    check("bench", "cells", &f, MAX_BENCH_CELLS)?;
    f.push(("runs".into(), runs));
    check("bench", "timed renders", &f, MAX_BENCH_RENDERS)?;
    Ok(())
}

/// report.md (`md`, the report's markdown), report.json (`json`), runtime-vs-error.png and
/// report.html of a bench run into `dir`.
fn write_bench_report(r: &shadelab::lab::bench::Report, dir: &std::path::Path, md: &str, json: &[u8]) -> Result<()> {
    write_atomic(&dir.join("report.md"), md.as_bytes())?;
    write_atomic(&dir.join("report.json"), json)?;
    shadelab::report::bench::plot(r, &dir.join("runtime-vs-error.png"))?;
    if !r.fits.is_empty() {
        shadelab::report::bench_fit::plot(&r.fits, &fit_title(r), &dir.join(shadelab::report::bench::FIT_PLOT))?;
    }
    if !r.energy.is_empty() {
        super::bench_energy::plot(r, dir)?;
    }
    let page = format!("# shadelab bench\n\n{md}\n![run time against error](runtime-vs-error.png)\n");
    shadelab::figure::html::write(&dir.join("report.html"), "shadelab bench", &page, dir)?;
    Ok(())
}

/// Timed runs of each fit at most (a fit takes seconds, not milliseconds).
const FIT_RUNS: usize = 3;

fn fit_title(r: &shadelab::lab::bench::Report) -> String {
    format!("shadelab fit: run time against error, {}, {}, {}", r.device.driver, r.machine, r.date)
}

/// `--fit-only`: the fit rows alone.
fn fit_rows_only(gpu: &GpuArgs, runs: usize, json: Option<&std::path::Path>, report: Option<&std::path::Path>) -> Result<()> {
    let shader = gpu.open()?;
    let bar = progress(0);
    let rows = shadelab::lab::fit::bench::rows(&shader, runs.min(FIT_RUNS), &bar)?;
    bar.finish_and_clear();
    let r = shadelab::lab::bench::Report {
        date: shadelab::lab::bench::today(),
        machine: shadelab::lab::bench::machine_description(),
        device: shader.ctx.info().clone(),
        stream_gbps: 0.0,
        cells: Vec::new(),
        batch: None,
        processes: Vec::new(),
        fits: rows,
        energy: Vec::new(),
    };
    let md = format!(
        "Measured {} on {}; device {} (driver {}).\n{}",
        r.date,
        r.machine,
        r.device.name,
        r.device.driver,
        shadelab::report::bench_fit::markdown(&r.fits)
    );
    println!("{md}");
    if let Some(j) = json {
        write_atomic(j, serde_json::to_string_pretty(&r.fits)?.as_bytes())?;
    }
    if let Some(dir) = report {
        std::fs::create_dir_all(dir).with_context(|| format!("creating {}", dir.display()))?;
        write_atomic(&dir.join("fit.md"), md.as_bytes())?;
        shadelab::report::bench_fit::plot(&r.fits, &fit_title(&r), &dir.join(shadelab::report::bench::FIT_PLOT))?;
    }
    Ok(())
}
