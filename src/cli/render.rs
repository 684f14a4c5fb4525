//! `render`: scenes to PNG and EXR on the device or with the f64 CPU reference.
use super::{note, progress, refuse_terminal, GpuArgs};
use anyhow::{bail, Context, Result};
use clap::ValueEnum;
use shadelab::pass::shadergen::Precision;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Clone, Copy, ValueEnum, PartialEq, Eq, Debug)]
pub enum Device {
    Gpu,
    Cpu,
}

#[derive(clap::Args)]
pub struct RenderArgs {
    /// Scene files (TOML).
    #[arg(required = true, num_args = 1..)]
    scenes: Vec<PathBuf>,
    /// Shade on the Vulkan device (gpu) or with the f64 reference (cpu).
    #[arg(long, value_enum, default_value = "gpu")]
    device: Device,
    #[command(flatten)]
    gpu: GpuArgs,
    /// Working precision of the GPU shading (the CPU path is always f64).
    #[arg(long, value_enum, default_value = "f32")]
    precision: Precision,
    /// The PNG (one scene; default: <scene stem>.png in the working directory, replaced if
    /// there, the name said on stderr) or the directory (several scenes). `-` is stdout,
    /// refused where that is a terminal.
    #[arg(short, long)]
    output: Option<PathBuf>,
    /// The EXR (one scene) or the directory for them (several scenes).
    #[arg(long)]
    exr: Option<PathBuf>,
    /// Exact convention only: the PNG sRGB-encoded with an sRGB chunk (the default there).
    #[arg(long, conflicts_with = "linear")]
    srgb: bool,
    /// Exact convention only: the PNG's values linear, tagged gAMA 1.0.
    #[arg(long)]
    linear: bool,
    /// Exact convention only: 16-bit PNG samples (sRGB-encoded, or linear with --linear).
    #[arg(long)]
    png16: bool,
    /// Print timings of each stage to stderr.
    #[arg(long)]
    timings: bool,
}

pub fn run(args: RenderArgs) -> Result<()> {
    let RenderArgs { scenes, device, gpu, precision, output, exr, srgb, linear, png16, timings } = args;
    let defaulted = output.is_none();
    let jobs = render_jobs(&scenes, output, exr)?;
    if jobs.len() > 1 {
        shadelab::lab::render::check_jobs(&jobs)?;
    }
    // The default name is said, and so is the earlier render it replaces (a re-render in an
    // edit loop is what replacing is for; -o names any other file).
    let replaced = defaulted && jobs[0].png.exists();
    let out = shadelab::lab::render::Output { srgb, linear, png16 };
    let t0 = Instant::now();
    // Several scenes: a progress bar (on a terminal only; hidden otherwise).
    let bar = if jobs.len() > 1 { progress(jobs.len() as u64) } else { indicatif::ProgressBar::hidden() };
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} scenes, {elapsed} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let report = |line: String| if bar.is_hidden() { eprintln!("{line}") } else { bar.println(line) };
    match device {
        Device::Cpu => {
            for job in &jobs {
                bar.set_message(job.scene.display().to_string());
                let s = shadelab::lab::render::cpu(job, out)?;
                if timings {
                    report(format!("{}: cpu-f64: {}", job.scene.display(), s.line()));
                }
                bar.inc(1);
            }
        }
        Device::Gpu => {
            let shader = shadelab::lab::render::gpu(
                &jobs,
                || gpu.open(),
                precision,
                out,
                |job, g, s| {
                    if timings {
                        let i = g.ctx.info();
                        report(format!("{}: {} ({}), {}: {}", job.scene.display(), i.name, i.driver, precision.name(), s.line()));
                    }
                    bar.inc(1);
                },
            )?;
            // Everything is written: the process is about to end and the OS reclaims the
            // device's memory and threads at once; an orderly Vulkan teardown (lavapipe
            // joins its threads, frees its JIT code) would add ~10 ms to every render.
            // With validation on, tear down so that the layer checks the destruction.
            if shader.ctx.validation_enabled() {
                drop(shader);
            } else {
                std::mem::forget(shader);
            }
        }
    }
    bar.finish_and_clear();
    if defaulted {
        note(format!("wrote {}{}", jobs[0].png.display(), if replaced { " (replacing the one there)" } else { "" }));
    }
    if timings && jobs.len() > 1 {
        let total = t0.elapsed().as_secs_f64() * 1e3;
        note(format!("{} scenes in {total:.1} ms ({:.1} ms per scene)", jobs.len(), total / jobs.len() as f64));
    }
    Ok(())
}

/// Output paths of `render`: one scene writes the named files, several scenes write
/// <stem>.png (and <stem>.exr) into the named directories. Refuses unwritable formats and
/// clashing names before any work is done.
fn render_jobs(scenes: &[PathBuf], output: Option<PathBuf>, exr: Option<PathBuf>) -> Result<Vec<shadelab::lab::render::Job>> {
    use image::ImageFormat::{OpenExr, Png};
    use shadelab::imageio::format::{image_format, output_format};
    for p in output.iter().chain(&exr) {
        refuse_terminal(p)?;
    }
    if let [scene] = scenes {
        // No -o: <stem>.png in the working directory, as several scenes write <stem>.png into
        // DIR (not beside the scene, whose directory may be shared or read-only).
        let png = output.unwrap_or_else(|| PathBuf::from(scene.file_stem().unwrap_or("scene".as_ref())).with_extension("png"));
        if !matches!(output_format(&png, Png), Ok(Png)) {
            bail!("{}: the 8-bit output is written as PNG; name it *.png (or - for stdout)", png.display());
        }
        if let Some(e) = &exr {
            if !matches!(output_format(e, OpenExr), Ok(OpenExr)) {
                bail!("{}: --exr needs a *.exr file name (or - for stdout)", e.display());
            }
            if shadelab::base::fsutil::destination(e).ok() == shadelab::base::fsutil::destination(&png).ok() {
                bail!("-o and --exr name the same destination {}", e.display());
            }
        }
        return Ok(vec![shadelab::lab::render::Job { scene: scene.clone(), png, exr }]);
    }
    let Some(dir) = output else { bail!("{} scenes: name an output directory with -o DIR", scenes.len()) };
    for d in std::iter::once(&dir).chain(&exr) {
        if image_format(d).is_ok() {
            bail!("{}: with several scenes -o and --exr name directories, not image files", d.display());
        }
        std::fs::create_dir_all(d).with_context(|| format!("creating {}", d.display()))?;
    }
    let mut jobs: Vec<shadelab::lab::render::Job> = Vec::new();
    for scene in scenes {
        let stem = scene.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scene".into());
        let png = dir.join(format!("{stem}.png"));
        if let Some(other) = jobs.iter().find(|j| j.png == png) {
            bail!("{} and {} would both write {}: render them separately", other.scene.display(), scene.display(), png.display());
        }
        let exr = exr.as_ref().map(|d| d.join(format!("{stem}.exr")));
        jobs.push(shadelab::lab::render::Job { scene: scene.clone(), png, exr });
    }
    Ok(jobs)
}
