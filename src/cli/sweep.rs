//! `sweep`: one scene for each value of --set, and a contact sheet.
use super::{note, progress, write_atomic, GpuArgs};
use anyhow::{Context, Result};
use shadelab::base::fsutil::OutputSet;
use shadelab::pass::shadergen::Precision;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct SweepArgs {
    /// The scene file (TOML).
    scene: PathBuf,
    /// KEY=A..B:N, KEY=a,b,c or KEY=x, KEY a dotted path into the scene file, array entries by
    /// index (materials.teapot.brdfs.1.roughness). Several --set: every combination.
    #[arg(long = "set", required = true, value_parser = shadelab::scene::setting::parse)]
    set: Vec<shadelab::scene::setting::Setting>,
    /// The output directory: NN.png per value, sheet.png, sweep.json.
    #[arg(short, long)]
    output: PathBuf,
    /// Working precision of the GPU shading.
    #[arg(long, value_enum, default_value = "f32")]
    precision: Precision,
    /// Also time the same renders as one `shadelab render` process each, for comparison.
    #[arg(long)]
    vs_processes: bool,
    #[command(flatten)]
    gpu: GpuArgs,
}

pub fn run(args: SweepArgs) -> Result<()> {
    let SweepArgs { scene, set, output, precision, vs_processes, gpu } = args;
    // Every value checked before the device starts.
    let plan = shadelab::lab::sweep::Plan::new(&scene, &set)?;
    let out = OutputSet::begin(
        &output,
        &shadelab::base::fsutil::Inputs::of_scenes("sweep", &plan.scenes),
        &shadelab::lab::sweep::file_names(plan.combos.len()),
    )?;
    let shader = gpu.open()?;
    let bar = progress(0);
    let mut r = shadelab::lab::sweep::run(&shader, &plan, precision, out.dir(), &bar)?;
    bar.finish_and_clear();
    if vs_processes {
        note("timing the same renders as separate processes ...");
        let exe = std::env::current_exe().context("finding this executable")?;
        let scratch = out.dir().join("processes");
        let (median, total) = shadelab::lab::sweep::separate_processes(&exe, &plan, precision, &scratch)?;
        std::fs::remove_dir_all(&scratch).with_context(|| format!("removing {}", scratch.display()))?;
        (r.process_median_ms, r.processes_total_ms) = (Some(median), Some(total));
    }
    write_atomic(&out.dir().join("sweep.json"), serde_json::to_string_pretty(&r)?.as_bytes())?;
    out.commit()?;
    for s in &r.steps {
        println!("{:<40} {:>8.1} ms{}", s.label, s.ms, if s.rasterized { "  (rasterized)" } else { "" });
    }
    println!(
        "{} steps in {:.0} ms: first {:.1} ms, then {:.1} ms per step (median)",
        r.steps.len(),
        r.total_ms,
        r.first_ms,
        r.step_median_ms
    );
    if let (Some(m), Some(t)) = (r.process_median_ms, r.processes_total_ms) {
        println!("separate `render` processes: {m:.1} ms each (median), {t:.0} ms in all: x{:.2} per step", m / r.step_median_ms);
    }
    note(format!("sheet in {}", output.join("sheet.png").display()));
    Ok(())
}
