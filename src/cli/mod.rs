//! The command line: its clap structs, the device options every GPU command shares, the
//! parsers of argument values, status lines, and how a command ended. One module per command
//! holds its arguments and its handler.
pub mod bench;
mod bench_energy;
pub mod compare;
pub mod completions;
pub mod diff;
pub mod energy;
pub mod eval;
pub mod explore;
pub mod fit;
pub mod gbuffer;
pub mod man;
pub mod models;
pub mod render;
pub mod sampling;
pub mod stress;
pub mod sweep;
pub mod tabulate;

use anyhow::{bail, Result};
use clap::{Parser, Subcommand, ValueEnum};
use glam::DVec3;
use shadelab::pass::GpuShader;
use shadelab::vk::ContextOptions;

#[derive(Parser)]
#[command(name = "shadelab", version, about = "Headless Vulkan compute shading lab with an f64 CPU reference")]
pub struct Cli {
    #[command(subcommand)]
    pub command: Command,
    /// No progress bars and no status lines on stderr (results, warnings and errors stay).
    #[arg(short, long, global = true)]
    pub quiet: bool,
}

static QUIET: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// A human status line, on stderr unless --quiet.
pub fn note(line: impl std::fmt::Display) {
    if !QUIET.load(std::sync::atomic::Ordering::Relaxed) {
        eprintln!("{line}");
    }
}

/// A progress bar of `n` steps, hidden under --quiet.
pub fn progress(n: u64) -> indicatif::ProgressBar {
    if QUIET.load(std::sync::atomic::Ordering::Relaxed) {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(n)
    }
}

#[derive(Subcommand)]
pub enum Command {
    /// Render scenes to PNG (8-bit) and optionally EXR (f32 linear radiance, A = coverage).
    /// Several scenes render in one process on one device (start-up and caches paid once):
    /// then -o and --exr name directories, each scene writes <stem>.png / <stem>.exr there.
    Render(render::RenderArgs),
    /// Rasterize a scene and dump its G-buffer: position.exr, normal.exr, depth.exr, previews.
    Gbuffer(gbuffer::GbufferArgs),
    /// Render on the GPU and on the CPU (f64) and print how far apart they are.
    Diff(diff::DiffArgs),
    /// Evaluate one BRDF ([brdf] table) at one direction triple: getRadiance, no cosine.
    Eval(eval::EvalArgs),
    /// Run time against error: scenes x resolutions x precisions, GPU and CPU.
    Bench(bench::BenchArgs),
    /// Stress every model at every precision: sweeps, singular inputs, extremes, random.
    Stress(stress::StressArgs),
    /// Compare any two images (PNG or EXR): the metrics of diff plus MSE, relMSE, PSNR and
    /// FLIP; idiff's thresholds and exit codes (0 pass, 1 warn, 2 fail, 3 size mismatch, 4
    /// unreadable).
    Compare(compare::CompareArgs),
    /// BRDF Explorer's views as files: lobes in the plane of incidence (polar, cartesian,
    /// log), what f32 and f16 cost along them, the theta_h/theta_d image slice, a lit sphere
    /// through the shading pass, the directional albedo; explore.json, index.md and a
    /// self-contained report.html.
    Explore(explore::ExploreArgs),
    /// Fit a model's parameters to a target BRDF on the device: Nelder-Mead (argmin) on the
    /// cosine-weighted log(1 + f) difference over a fixed set of direction pairs; the fitted
    /// [brdf], the residual, fit.json, an error map per (theta_h, theta_d) and the explore
    /// report of the target and the fit.
    Fit(fit::FitArgs),
    /// Render one scene for each value of --set (a grid for several) in one process on one
    /// device: one PNG per value and a labelled contact sheet.
    Sweep(sweep::SweepArgs),
    /// A BRDF's directional albedo E(mu, r) over a grid of view cosines and one parameter
    /// (roughness), and E_avg(r): on the device in f32, spot-checked against the f64 twin;
    /// EXR, raw .bin + JSON, GLSL header, plots, index.md.
    Energy(energy::EnergyArgs),
    /// Check BRDFs' importance samplers against their densities: chi-square over (cos theta,
    /// phi) bins, pdf mass, sample/pdf consistency, white furnace against quadrature; drawn on
    /// the CPU (f64 twin samplers). sampling.json, index.md and a histogram PNG per test.
    Sampling(sampling::SamplingArgs),
    /// Write any BRDF as a MERL table (.binary: 90 x 90 x 180 RGB cells over theta_half,
    /// theta_diff, phi_diff), each cell evaluated on the device at its centre.
    Tabulate(tabulate::TabulateArgs),
    /// List the lighting models, their keys and the guards (from the model registry).
    Models(models::ModelsArgs),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell) to stdout.
    Completions(completions::CompletionsArgs),
    /// Print a man page (roff) to stdout: shadelab(1), or shadelab-COMMAND(1) for `man
    /// COMMAND`; with --dir, write every page into a directory.
    Man(man::ManArgs),
}

#[derive(clap::Args, Clone, Debug)]
pub struct GpuArgs {
    /// Vulkan device by index or name substring (default: lavapipe, pinned).
    #[arg(long = "gpu", value_name = "NAME")]
    pub name: Option<String>,
    /// Enable the Khronos validation layer (also SHADELAB_VALIDATION=1).
    #[arg(long)]
    validate: bool,
    /// The longest one device submission may take, in seconds (default: 60 s + 1 us per
    /// pixel x light x term). Past it: "the shader did not finish", exit status 124.
    #[arg(long, value_name = "SECONDS", value_parser = parse_seconds)]
    timeout: Option<std::time::Duration>,
    /// The f32 elementary functions (exp, log, pow, trigonometry, hyperbolic) that BRDF
    /// Explorer files call at f32: accurate (within 1 ulp, glsl/math_f32.glsl) or the driver's
    /// built-ins.
    #[arg(long = "f32-math", value_enum, default_value = "accurate")]
    f32_math: F32MathArg,
}

#[derive(Clone, Copy, ValueEnum, PartialEq, Eq, Debug)]
enum F32MathArg {
    Accurate,
    Driver,
}

impl GpuArgs {
    pub fn open(&self) -> shadelab::Result<GpuShader> {
        let cache = shadelab::base::cache::default_dir();
        let opts = ContextOptions {
            gpu: self.name.clone(),
            validation: if self.validate { shadelab::vk::Validation::Required } else { shadelab::vk::Validation::Off },
            pipeline_cache: cache.as_ref().map(|d| d.join("pipeline-cache.bin")),
            shader_binaries: cache.clone(),
            compute_pipelines: false,
            timeout: self.timeout,
        };
        let gpu = GpuShader::with_cache(&opts, cache)?;
        gpu.set_f32_math(match self.f32_math {
            F32MathArg::Accurate => shadelab::pass::shadergen::F32Math::Accurate,
            F32MathArg::Driver => shadelab::pass::shadergen::F32Math::Driver,
        });
        Ok(gpu)
    }
}

/// A count within LO..=HI.
pub fn bounded<const LO: usize, const HI: usize>(s: &str) -> Result<usize, String> {
    let n: usize = s.trim().parse().map_err(|_| format!("\"{s}\" is not a whole number"))?;
    if !(LO..=HI).contains(&n) {
        return Err(format!("{n} is outside {LO}..={HI}"));
    }
    Ok(n)
}

pub fn parse_seconds(s: &str) -> Result<std::time::Duration, String> {
    match s.trim().parse::<f64>() {
        Ok(t) if t > 0.0 && t <= 1e6 => Ok(std::time::Duration::from_secs_f64(t)),
        _ => Err(format!("\"{s}\": expected a number of seconds in (0, 1000000]")),
    }
}

pub fn parse_tolerance(s: &str) -> Result<f64, String> {
    let t: f64 = s.trim().parse().map_err(|_| format!("\"{s}\" is not a number"))?;
    if !(t.is_finite() && t > 0.0) {
        return Err(format!("{s}: the tolerance must be a finite number > 0"));
    }
    Ok(t)
}

pub fn parse_threshold(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x >= 0.0 && !x.is_nan() => Ok(x),
        _ => Err(format!("expected a number >= 0, got {s}")),
    }
}

pub fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s.trim().split_once('x').ok_or_else(|| format!("expected WxH, got \"{s}\""))?;
    let w: u32 = w.parse().map_err(|_| format!("bad width in \"{s}\""))?;
    let h: u32 = h.parse().map_err(|_| format!("bad height in \"{s}\""))?;
    if w == 0 || h == 0 || w > shadelab::scene::MAX_IMAGE_SIDE || h > shadelab::scene::MAX_IMAGE_SIDE {
        return Err(format!("{s}: sides must be 1..={}", shadelab::scene::MAX_IMAGE_SIDE));
    }
    Ok((w, h))
}

pub fn parse_vec3(s: &str) -> Result<DVec3, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("expected X,Y,Z (three numbers separated by commas), got \"{s}\""));
    }
    let mut v = [0.0; 3];
    for (i, p) in parts.iter().enumerate() {
        v[i] = p.parse::<f64>().map_err(|_| format!("\"{p}\" is not a number"))?;
        if !v[i].is_finite() {
            return Err(format!("\"{p}\" is not finite"));
        }
    }
    let d = DVec3::from(v);
    if d.length() == 0.0 {
        return Err("a direction must not be the zero vector".into());
    }
    Ok(d)
}

/// `-` (stdout) refused where stdout is a terminal, as gzip refuses: image bytes there are
/// unreadable and can leave the terminal in a bad state.
pub fn refuse_terminal(path: &std::path::Path) -> Result<()> {
    refuse_terminal_for("-o", path)
}

/// `refuse_terminal` for the option `option` (in the message).
pub fn refuse_terminal_for(option: &str, path: &std::path::Path) -> Result<()> {
    use std::io::IsTerminal;
    if path.as_os_str() == "-" && std::io::stdout().is_terminal() {
        bail!("refusing to write image data to a terminal ({option} -): redirect stdout (`> out.png`, `| display`) or name a file");
    }
    Ok(())
}

/// Writes a whole file or nothing (`fsutil::write_atomic`).
pub fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    shadelab::base::fsutil::write_atomic(path, bytes).map_err(|e| shadelab::Error::io(path, e).into())
}

/// How a command ended; main turns it into the exit status.
pub enum Outcome {
    /// Done, or passed: 0.
    Done,
    /// A result past its threshold, not an error (idiff's "fail", as `compare` has it): 2, with
    /// this line on stderr.
    Failed(String),
    /// `compare`'s verdict as idiff's exit status: 0 pass, 1 warn, 2 fail.
    Verdict(i32),
    /// An error with a status of its own (`compare`'s 3 and 4: no comparison was made), said
    /// as `error: MESSAGE`.
    Refused { message: String, code: i32 },
}

impl Outcome {
    /// Says what is left to say on stderr; returns the exit status.
    pub fn finish(self) -> i32 {
        match self {
            Outcome::Done => 0,
            Outcome::Failed(line) => {
                eprintln!("{line}");
                2
            }
            Outcome::Verdict(code) => code,
            Outcome::Refused { message, code } => {
                eprintln!("error: {message}");
                code
            }
        }
    }
}

/// Sets --quiet for `note` and `progress`.
pub fn set_quiet(quiet: bool) {
    QUIET.store(quiet, std::sync::atomic::Ordering::Relaxed);
}
