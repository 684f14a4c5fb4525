//! The shadelab command line: parse arguments, call the library, print.
use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use glam::DVec3;
use shadelab::base::fsutil::OutputSet;
use shadelab::imageio::radiance::Quantize;
use shadelab::pass::shadergen::Precision;
use shadelab::pass::GpuShader;
use shadelab::vk::ContextOptions;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Parser)]
#[command(name = "shadelab", version, about = "Headless Vulkan compute shading lab with an f64 CPU reference")]
struct Cli {
    #[command(subcommand)]
    command: Command,
    /// No progress bars and no status lines on stderr (results, warnings and errors stay).
    #[arg(short, long, global = true)]
    quiet: bool,
}

static QUIET: std::sync::atomic::AtomicBool = std::sync::atomic::AtomicBool::new(false);

/// A human status line, on stderr unless --quiet.
fn note(line: impl std::fmt::Display) {
    if !QUIET.load(std::sync::atomic::Ordering::Relaxed) {
        eprintln!("{line}");
    }
}

/// A progress bar of `n` steps, hidden under --quiet.
fn progress(n: u64) -> indicatif::ProgressBar {
    if QUIET.load(std::sync::atomic::Ordering::Relaxed) {
        indicatif::ProgressBar::hidden()
    } else {
        indicatif::ProgressBar::new(n)
    }
}

#[derive(Clone, Copy, ValueEnum, PartialEq, Eq, Debug)]
enum Device {
    Gpu,
    Cpu,
}

#[derive(Subcommand)]
enum Command {
    /// Render scenes to PNG (8-bit) and optionally EXR (f32 linear radiance, A = coverage).
    /// Several scenes render in one process on one device (start-up and caches paid once):
    /// then -o and --exr name directories, each scene writes <stem>.png / <stem>.exr there.
    Render(RenderArgs),
    /// Rasterize a scene and dump its G-buffer: position.exr, normal.exr, depth.exr, previews.
    Gbuffer(GbufferArgs),
    /// Render on the GPU and on the CPU (f64) and print how far apart they are.
    Diff(DiffArgs),
    /// Evaluate one BRDF ([brdf] table) at one direction triple: getRadiance, no cosine.
    Eval(EvalArgs),
    /// Run time against error: scenes x resolutions x precisions, GPU and CPU.
    Bench(BenchArgs),
    /// Stress every model at every precision: sweeps, singular inputs, extremes, random.
    Stress(StressArgs),
    /// Compare any two images (PNG or EXR): the metrics of diff plus MSE, relMSE, PSNR and
    /// FLIP; idiff's thresholds and exit codes (0 pass, 1 warn, 2 fail, 3 size mismatch, 4
    /// unreadable).
    Compare(CompareArgs),
    /// BRDF Explorer's views as files: lobes in the plane of incidence (polar, cartesian,
    /// log), what f32 and f16 cost along them, the theta_h/theta_d image slice, a lit sphere
    /// through the shading pass, the directional albedo; explore.json, index.md and a
    /// self-contained report.html.
    Explore(ExploreArgs),
    /// Render one scene for each value of --set (a grid for several) in one process on one
    /// device: one PNG per value and a labelled contact sheet.
    Sweep(SweepArgs),
    /// List the lighting models, their keys and the guards (from the model registry).
    Models(ModelsArgs),
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell) to stdout.
    Completions(CompletionsArgs),
    /// Print a man page (roff) to stdout: shadelab(1), or shadelab-COMMAND(1) for `man
    /// COMMAND`; with --dir, write every page into a directory.
    Man(ManArgs),
}

#[derive(clap::Args)]
struct RenderArgs {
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

#[derive(clap::Args)]
struct GbufferArgs {
    /// The scene file (TOML).
    scene: PathBuf,
    /// FILE.exr: one multi-channel EXR (P, N, Z, materialId, A and the camera); a directory:
    /// position.exr, normal.exr, depth.exr and PNG previews.
    #[arg(short, long)]
    output: PathBuf,
}

#[derive(clap::Args)]
struct DiffArgs {
    /// The scene file (TOML).
    scene: PathBuf,
    #[command(flatten)]
    gpu: GpuArgs,
    /// The device's working precision, compared against the f64 reference.
    #[arg(long, value_enum, default_value = "f32")]
    precision: Precision,
    /// Per-pixel relative error map (log scale, with a colour bar).
    #[arg(long)]
    heatmap: Option<PathBuf>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
    /// Exit with status 2 (idiff's "fail") when the largest relative error exceeds this (a
    /// finite number > 0). NaN or Inf in either result always fails.
    #[arg(long, value_parser = parse_tolerance)]
    tolerance: Option<f64>,
}

#[derive(clap::Args)]
struct EvalArgs {
    /// The TOML file with the [brdf] table.
    brdf: PathBuf,
    /// Direction to the light, x,y,z (normalized here).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    l: DVec3,
    /// Direction to the eye, x,y,z (normalized here).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    v: DVec3,
    /// The normal, x,y,z (normalized here).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    n: DVec3,
    /// The tangent X of the frame anisotropic models read (with --y; default: the frame
    /// derived from N, models::geometry::tangent_frame).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, requires = "y")]
    x: Option<DVec3>,
    /// The bitangent Y (with --x).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, requires = "x")]
    y: Option<DVec3>,
    #[arg(long)]
    json: bool,
    /// Only the CPU f64 column (no Vulkan device needed).
    #[arg(long)]
    cpu_only: bool,
    #[command(flatten)]
    gpu: GpuArgs,
}

#[derive(clap::Args)]
struct BenchArgs {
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
    /// Measure nothing: rebuild report.md, report.html and runtime-vs-error.png in DIR from
    /// its report.json (after an upgrade of shadelab's reports).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["scenes", "report", "json", "switches"])]
    replot: Option<PathBuf>,
}

#[derive(clap::Args)]
struct StressArgs {
    /// BRDF Explorer files (.brdf) to report on instead of the built-in models: compiles or
    /// not, NaN/Inf, f32/f16 error against the device's f64, reciprocity, albedo.
    files: Vec<PathBuf>,
    /// One model (default: all), by its stress id: lambert, phong, lambert-brdf,
    /// cook-torrance, oren-nayar, oren-nayar-azimuth, ... (`shadelab models` lists them).
    #[arg(long)]
    model: Option<String>,
    /// Working precisions to check against f64, comma separated.
    #[arg(long, value_enum, default_value = "f16,f32,f64", value_delimiter = ',')]
    precision: Vec<Precision>,
    /// Seeded random direction pairs per case, 1..=10000000 (about 150 bytes each).
    #[arg(long, default_value_t = 1_000_000, value_parser = bounded::<1, 10_000_000>)]
    samples: usize,
    /// Seed of the random direction pairs (the report names it; the same seed, the same inputs).
    #[arg(long, default_value_t = 1)]
    seed: u64,
    #[command(flatten)]
    gpu: GpuArgs,
    /// Print the report as one JSON object.
    #[arg(long)]
    json: bool,
    /// Write accuracy.md and its plots into this directory.
    #[arg(long)]
    report: Option<PathBuf>,
}

#[derive(clap::Args)]
struct ExploreArgs {
    /// BRDFs: [brdf] files as `eval` takes, scenes (each BRDF of their materials), or BRDF
    /// Explorer .brdf files. Several overlay in one plot each.
    #[arg(required = true, num_args = 1..)]
    files: Vec<PathBuf>,
    /// The output directory.
    #[arg(short, long)]
    output: PathBuf,
    /// KEY=A..B:N, KEY=a,b,c or KEY=x: each value becomes a further subject, overlaid (KEY as
    /// in the [brdf] table: `roughness`; a scene's full path: materials.NAME.brdfs.1.roughness).
    #[arg(long = "set", value_parser = shadelab::scene::setting::parse)]
    set: Vec<shadelab::scene::setting::Setting>,
    /// Incidence angles of the lobe plots, degrees, comma separated.
    #[arg(long, value_delimiter = ',', default_values_t = shadelab::lab::explore::Options::default().angles)]
    angles: Vec<f64>,
    // The default is explore::Options's; tests::explore_defaults_are_the_librarys holds them equal.
    /// Direction to the light of the lit sphere, x,y,z (camera on +z, y up).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, default_value = "-1,1,1")]
    light: DVec3,
    #[command(flatten)]
    gpu: GpuArgs,
}

#[derive(clap::Args)]
struct SweepArgs {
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

#[derive(clap::Args)]
struct CompareArgs {
    /// The reference image (PNG or EXR).
    reference: PathBuf,
    /// The image under test (PNG or EXR), the same size.
    test: PathBuf,
    /// A pixel fails where its largest channel error exceeds this (idiff's -fail).
    #[arg(long, default_value_t = 1e-6, value_parser = parse_threshold)]
    fail: f64,
    /// A pixel warns where its largest channel error exceeds this (idiff's -warn).
    #[arg(long, default_value_t = f64::INFINITY, value_parser = parse_threshold)]
    warn: f64,
    /// The comparison fails where more than this percentage of pixels fail (idiff's -failpercent).
    #[arg(long, default_value_t = 0.0, value_parser = parse_threshold)]
    fail_percent: f64,
    /// The comparison warns where more than this percentage of pixels warn.
    #[arg(long, default_value_t = 0.0, value_parser = parse_threshold)]
    warn_percent: f64,
    /// Write the per-pixel absolute error as an EXR.
    #[arg(long)]
    error_map: Option<PathBuf>,
    /// Write the FLIP error map (magma) as a PNG.
    #[arg(long)]
    flip: Option<PathBuf>,
    /// Print the result as one JSON object.
    #[arg(long)]
    json: bool,
    /// The layer to compare: RGBA (R G B A, or Y), a channel prefix (P for P.X P.Y P.Z, N),
    /// a plain channel (Z, materialId), or all. Default: RGBA where both files have it, else all.
    #[arg(long)]
    layer: Option<String>,
    /// PSNR's convention: peak1 (colour channels, peak 1) or idiff (every channel, peak = the
    /// images' largest value).
    #[arg(long, value_enum, default_value_t = shadelab::lab::images::PsnrConvention::Peak1)]
    psnr: shadelab::lab::images::PsnrConvention,
    /// Which FLIP: auto (HDR-FLIP for two EXRs, else LDR-FLIP), ldr or hdr.
    #[arg(long, value_enum, default_value_t = shadelab::lab::images::flip::FlipKind::Auto)]
    flip_kind: shadelab::lab::images::flip::FlipKind,
    /// How a PNG without sRGB or gAMA chunk is decoded: srgb or linear (seed-convention renders).
    #[arg(long, value_enum, default_value_t = shadelab::imageio::decode::Untagged::Srgb)]
    untagged_png: shadelab::imageio::decode::Untagged,
}

#[derive(clap::Args)]
struct CompletionsArgs {
    /// The shell to complete for.
    shell: clap_complete::Shell,
}

#[derive(clap::Args)]
struct ModelsArgs {
    /// The tables of docs/models.md as markdown instead.
    #[arg(long, conflicts_with = "json")]
    markdown: bool,
    /// One JSON array instead: each model's role, name, id, summary, stress ids, keys and guards.
    #[arg(long)]
    json: bool,
}

#[derive(clap::Args)]
struct ManArgs {
    /// The page of this subcommand (`render`: shadelab-render(1)); default shadelab(1).
    command: Option<String>,
    /// Write every page into DIR instead: shadelab.1 and shadelab-COMMAND.1 for each subcommand.
    #[arg(long, value_name = "DIR", conflicts_with = "command")]
    dir: Option<PathBuf>,
}

#[derive(clap::Args, Clone, Debug)]
struct GpuArgs {
    /// Vulkan device by index or name substring (default: lavapipe, pinned).
    #[arg(long = "gpu", value_name = "NAME")]
    name: Option<String>,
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
    fn open(&self) -> Result<GpuShader> {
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
fn bounded<const LO: usize, const HI: usize>(s: &str) -> Result<usize, String> {
    let n: usize = s.trim().parse().map_err(|_| format!("\"{s}\" is not a whole number"))?;
    if !(LO..=HI).contains(&n) {
        return Err(format!("{n} is outside {LO}..={HI}"));
    }
    Ok(n)
}

fn parse_seconds(s: &str) -> Result<std::time::Duration, String> {
    match s.trim().parse::<f64>() {
        Ok(t) if t > 0.0 && t <= 1e6 => Ok(std::time::Duration::from_secs_f64(t)),
        _ => Err(format!("\"{s}\": expected a number of seconds in (0, 1000000]")),
    }
}

fn parse_tolerance(s: &str) -> Result<f64, String> {
    let t: f64 = s.trim().parse().map_err(|_| format!("\"{s}\" is not a number"))?;
    if !(t.is_finite() && t > 0.0) {
        return Err(format!("{s}: the tolerance must be a finite number > 0"));
    }
    Ok(t)
}

fn parse_threshold(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(x) if x >= 0.0 && !x.is_nan() => Ok(x),
        _ => Err(format!("expected a number >= 0, got {s}")),
    }
}

fn parse_size(s: &str) -> Result<(u32, u32), String> {
    let (w, h) = s.trim().split_once('x').ok_or_else(|| format!("expected WxH, got \"{s}\""))?;
    let w: u32 = w.parse().map_err(|_| format!("bad width in \"{s}\""))?;
    let h: u32 = h.parse().map_err(|_| format!("bad height in \"{s}\""))?;
    if w == 0 || h == 0 || w > shadelab::scene::MAX_IMAGE_SIDE || h > shadelab::scene::MAX_IMAGE_SIDE {
        return Err(format!("{s}: sides must be 1..={}", shadelab::scene::MAX_IMAGE_SIDE));
    }
    Ok((w, h))
}

fn parse_vec3(s: &str) -> Result<DVec3, String> {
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

fn print_metrics(title: &str, m: &shadelab::lab::compare::Metrics) {
    println!("{title}: {} covered pixels", m.pixels);
    println!(
        "{:<8} {:>11} {:>11} {:>11} {:>11} {:>11} {:>9} {:>5} {:>5}",
        "channel", "max abs", "max rel", "rel>=1e-3", "rmse", "p99.9 abs", "max ulp", "nan", "inf"
    );
    for (name, c) in [("r", &m.r), ("g", &m.g), ("b", &m.b), ("all", &m.overall)] {
        println!(
            "{name:<8} {:>11.3e} {:>11.3e} {:>11.3e} {:>11.3e} {:>11.3e} {:>9} {:>5} {:>5}",
            c.max_abs, c.max_rel, c.max_rel_significant, c.rmse, c.p999_abs, c.max_ulp_f32, c.nan, c.inf
        );
    }
    println!("8-bit: {} pixels differ, largest difference {} levels", m.mismatches_8bit, m.max_diff_8bit);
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

/// `-` (stdout) refused where stdout is a terminal, as gzip refuses: image bytes there are
/// unreadable and can leave the terminal in a bad state.
fn refuse_terminal(path: &std::path::Path) -> Result<()> {
    use std::io::IsTerminal;
    if path.as_os_str() == "-" && std::io::stdout().is_terminal() {
        bail!("refusing to write image data to a terminal (-o -): redirect stdout (`> out.png`, `| display`) or name a file");
    }
    Ok(())
}

/// `man`: one page on stdout, or every page into --dir.
fn man(args: ManArgs) -> Result<()> {
    let pages = shadelab::lab::manpage::pages(<Cli as clap::CommandFactory>::command())?;
    if let Some(dir) = args.dir {
        std::fs::create_dir_all(&dir).with_context(|| format!("creating {}", dir.display()))?;
        for (name, page) in &pages {
            write_atomic(&dir.join(name), page)?;
        }
        note(format!("{} man pages in {}", pages.len(), dir.display()));
        return Ok(());
    }
    let want = args.command.as_ref().map_or("shadelab.1".to_string(), |c| format!("shadelab-{c}.1"));
    let Some((_, page)) = pages.iter().find(|(name, _)| *name == want) else {
        let names: Vec<&str> = pages.iter().skip(1).map(|(n, _)| &n["shadelab-".len()..n.len() - 2]).collect();
        bail!("no man page for \"{}\" (commands: {})", args.command.unwrap_or_default(), names.join(", "));
    };
    std::io::Write::write_all(&mut std::io::stdout(), page)?;
    Ok(())
}

/// Writes a whole file or nothing (`fsutil::write_atomic`).
fn write_atomic(path: &std::path::Path, bytes: &[u8]) -> Result<()> {
    shadelab::base::fsutil::write_atomic(path, bytes).map_err(|e| shadelab::Error::io(path, e).into())
}

fn main() {
    // A closed pipe (`shadelab models | head`) ends the process quietly, as it does other
    // command-line tools, instead of a panic in println!.
    // SAFETY: restoring a signal's default disposition before any thread exists.
    unsafe {
        libc::signal(libc::SIGPIPE, libc::SIG_DFL);
    }
    let cli = Cli::parse();
    // SIGINT, SIGTERM, SIGHUP: remove this run's temporaries (the previous outputs stay as
    // they were) and exit as interrupted.
    let _ = ctrlc::set_handler(|| {
        shadelab::base::fsutil::remove_pending();
        eprintln!("interrupted: the files being written were not replaced");
        // _exit, not exit: the C library's exit handlers (the Vulkan driver's among them)
        // would run while the main thread still uses the device, and crash it.
        // SAFETY: ends the process; nothing runs after.
        unsafe { libc::_exit(130) }
    });
    let result = run(cli);
    // A device wait ran out: the driver's threads may still run the shader, so nothing is torn
    // down (exit handlers and destructors could wait for them): temporaries go, then _exit.
    if let Some(timeout) = shadelab::vk::abandoned() {
        shadelab::base::fsutil::remove_pending();
        eprintln!("error: {}", result.err().map_or_else(|| timeout.to_string(), |e| format!("{e:#}")));
        use std::io::Write;
        let _ = std::io::stdout().flush();
        // SAFETY: ends the process without running exit handlers; nothing is left to flush.
        unsafe { libc::_exit(shadelab::vk::timeout::TIMEOUT_EXIT) };
    }
    if let Err(e) = result {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn run(cli: Cli) -> Result<()> {
    QUIET.store(cli.quiet, std::sync::atomic::Ordering::Relaxed);
    match cli.command {
        Command::Render(a) => render(a),
        Command::Gbuffer(a) => gbuffer(a),
        Command::Diff(a) => diff(a),
        Command::Models(a) => models(a),
        Command::Compare(a) => compare(a),
        Command::Completions(a) => {
            clap_complete::generate(a.shell, &mut <Cli as clap::CommandFactory>::command(), "shadelab", &mut std::io::stdout());
            Ok(())
        }
        Command::Man(a) => man(a),
        Command::Eval(a) => eval(a),
        Command::Explore(a) => explore(a),
        Command::Sweep(a) => sweep(a),
        Command::Bench(a) => bench(a),
        Command::Stress(a) => stress(a),
    }
}

fn render(args: RenderArgs) -> Result<()> {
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

fn gbuffer(args: GbufferArgs) -> Result<()> {
    let GbufferArgs { scene, output } = args;
    refuse_terminal(&output)?;
    let scene = shadelab::scene::Scene::load(&scene)?;
    let inputs = shadelab::base::fsutil::Inputs::of_scenes("gbuffer", std::slice::from_ref(&scene));
    let one_file = shadelab::imageio::format::image_format(&output).ok() == Some(image::ImageFormat::OpenExr) || output.as_os_str() == "-";
    if one_file {
        inputs.check_file(&output)?;
    } else {
        inputs.check_names(&output, &shadelab::imageio::gbuffer_files::DIR_FILES)?;
    }
    let prepared = shadelab::scene::pipeline::prepare_scene(scene)?;
    if one_file {
        prepared.gbuffer.write_exr(&output, &prepared.scene)?;
    } else {
        prepared.gbuffer.write_dir(&output)?;
    }
    note(format!("{}: {} of {} pixels covered", output.display(), prepared.gbuffer.covered_count(), prepared.gbuffer.pixel_count()));
    Ok(())
}

fn diff(args: DiffArgs) -> Result<()> {
    let DiffArgs { scene, gpu, precision, heatmap, json, tolerance } = args;
    if let Some(h) = &heatmap {
        if !matches!(shadelab::imageio::format::image_format(h), Ok(image::ImageFormat::Png)) {
            bail!("{}: the heatmap is an 8-bit colour image; name it *.png", h.display());
        }
    }
    let loaded = shadelab::scene::Scene::load(&scene)?;
    if let Some(h) = &heatmap {
        shadelab::base::fsutil::Inputs::of_scenes("diff", std::slice::from_ref(&loaded)).check_file(h)?;
    }
    let (shader, prepared) = rayon::join(|| gpu.open(), || shadelab::scene::pipeline::prepare_scene(loaded));
    let (shader, p) = (shader?, prepared?);
    let (got, _) = shader.render(&p.scene, &p.gbuffer, precision)?;
    // Models without a CPU twin (BRDF Explorer files) are held to the device's f64 result.
    let (reference, reference_name) = match shadelab::cpu::missing_twin(&p.scene) {
        None => (shadelab::cpu::render(&p.scene, &p.gbuffer), "cpu-f64"),
        Some(_) => (shader.render(&p.scene, &p.gbuffer, Precision::F64)?.0, "gpu-f64"),
    };
    let q = Quantize::for_convention(p.scene.convention, false);
    let m = shadelab::lab::compare::compare(&got, &reference, &p.gbuffer, q);
    if let Some(h) = &heatmap {
        shadelab::lab::compare::write_heatmap(h, &got, &reference, &p.gbuffer)?;
    }
    if json {
        let out = serde_json::json!({
            "scene": scene, "device": shader.ctx.info().name, "precision": precision.name(), "reference": reference_name,
            "metrics": m,
        });
        println!("{out}");
    } else {
        print_metrics(&format!("{} ({}) vs {reference_name}", precision.name(), shader.ctx.info().name), &m);
    }
    let (nan, inf) = (m.overall.nan, m.overall.inf);
    if nan + inf > 0 {
        bail!("{nan} NaN and {inf} Inf values in the {} result or the f64 reference", precision.name());
    }
    if let Some(tol) = tolerance {
        if m.overall.max_rel > tol {
            // A threshold exceeded is a result, not an error: idiff's exit status 2 ("fail"),
            // as `compare` has it; errors exit 1.
            eprintln!("fail: largest relative error {:.3e} exceeds the tolerance {tol:e}", m.overall.max_rel);
            std::process::exit(2);
        }
    }
    Ok(())
}

fn compare(args: CompareArgs) -> Result<()> {
    let CompareArgs {
        reference,
        test,
        fail,
        warn,
        fail_percent,
        warn_percent,
        error_map,
        flip,
        json,
        layer,
        psnr,
        flip_kind,
        untagged_png,
    } = args;
    let thresholds = shadelab::lab::images::Thresholds { fail, warn, fail_percent, warn_percent };
    let o = shadelab::lab::images::Options { thresholds, layer, psnr, flip: flip_kind, untagged_png, keep_error: error_map.is_some() };
    let mut inputs = shadelab::base::fsutil::Inputs::new("compare");
    inputs.add(&reference);
    inputs.add(&test);
    if let Err(e) = error_map.iter().chain(&flip).try_for_each(|out| inputs.check_file(out)) {
        // Exit 4, as for an unreadable image: no comparison was made.
        eprintln!("error: {e}");
        std::process::exit(4);
    }
    let (c, maps) = match shadelab::lab::images::compare_files(&reference, &test, &o) {
        Ok(r) => r,
        Err(e) => {
            eprintln!("error: {e}");
            std::process::exit(e.exit_code());
        }
    };
    if let (Some(p), Some((names, e))) = (&error_map, &maps.abs_error) {
        shadelab::lab::images::write_error_map(p, c.width, c.height, names, e)?;
    }
    if let (Some(p), Some(map)) = (&flip, &maps.flip) {
        shadelab::imageio::png::save_as(p, map)?;
    }
    if json {
        println!("{}", c.to_json());
    } else {
        print_comparison(&c);
    }
    std::process::exit(c.verdict.exit_code());
}

fn print_comparison(c: &shadelab::lab::images::Comparison) {
    println!("{} against {} ({}x{}), both decoded to linear values:", c.test.display(), c.reference.display(), c.width, c.height);
    println!("  reference: {}\n  test: {}", c.decoding.reference, c.decoding.test);
    for l in &c.layers {
        let skipped = if l.not_compared.is_empty() { String::new() } else { format!(" (in one file only: {})", l.not_compared.join(" ")) };
        println!("layer {}: channels {}{skipped}", l.layer, l.channels.join(" "));
        if let Some(m) = &l.metrics {
            print_metrics("  diff's metrics (8-bit: the sRGB encoding)", m);
        } else {
            for s in &l.channel_stats {
                println!(
                    "  {:<10} max abs {:.3e}  rmse {:.3e}  nan {}  inf {}",
                    s.channel, s.stats.max_abs, s.stats.rmse, s.stats.nan, s.stats.inf
                );
            }
        }
        println!("MSE {:.3e}  relMSE {:.3e}  PSNR {:.2} dB [{}]", l.mse, l.rel_mse, l.psnr_db, l.psnr_definition);
        if let (Some(f), Some(d)) = (l.flip_mean, &l.flip_definition) {
            println!("FLIP {f:.3e} [{d}]");
        }
        let t = c.thresholds;
        println!("{} pixels over --fail {:e}, {} over --warn {:e}: {:?}", l.failing_pixels, t.fail, l.warning_pixels, t.warn, l.verdict);
    }
}

fn models(args: ModelsArgs) -> Result<()> {
    let ModelsArgs { markdown, json } = args;
    if json {
        println!("{}", serde_json::to_string_pretty(&shadelab::models::table::json())?);
    } else if markdown {
        print!("{}", shadelab::models::table::markdown());
    } else {
        for m in shadelab::models::MODELS {
            let how = if m.role == shadelab::models::Role::Brdf { "model" } else { "shading" };
            println!(
                "{how} = \"{}\"  ({}; stress: {})\n    {}",
                m.name,
                m.id,
                m.stress.iter().map(|s| s.id).collect::<Vec<_>>().join(", "),
                m.summary
            );
            for k in shadelab::models::params::describe(m) {
                println!("    {k}");
            }
        }
    }
    Ok(())
}

fn eval(args: EvalArgs) -> Result<()> {
    let EvalArgs { brdf, l, v, n, x, y, json, cpu_only, gpu } = args;
    let b = shadelab::scene::load_brdf(&brdf)?;
    // Scaled before normalising: a component near f64's range would overflow the length
    // and normalise to 0.
    let unit = |d: DVec3| (d / d.abs().max_element()).normalize();
    let (l, v, n) = (unit(l), unit(v), unit(n));
    let (x, y) = match (x, y) {
        (Some(x), Some(y)) => {
            let (x, y) = (unit(x), unit(y));
            if x.dot(n).abs() > 1e-6 || y.dot(n).abs() > 1e-6 || x.dot(y).abs() > 1e-6 {
                bail!("--x and --y must be orthogonal to --n and to each other (a tangent frame), got <X,N> = {:.3e}, <Y,N> = {:.3e}, <X,Y> = {:.3e}", x.dot(n), y.dot(n), x.dot(y));
            }
            (x, y)
        }
        _ => shadelab::models::geometry::tangent_frame(n),
    };
    let g = shadelab::models::Geometry::with_frame(v, l, n, x, y);
    let twin = b.model.has_cpu_twin();
    if !twin && cpu_only {
        bail!("{} (model = \"explorer\") has no CPU twin: its reference is the device's f64 evaluation (drop --cpu-only)", b.model.summary);
    }
    let mut rows = Vec::new();
    if twin {
        rows.push(("cpu-f64".to_string(), b.eval(&shadelab::models::Lit::NONE, &g)));
    }
    if !cpu_only {
        let shader = gpu.open()?;
        for p in Precision::ALL {
            if shader.supports(p) {
                let r = shader.eval_brdf(&b, &[[v, l, n, x, y]], p)?;
                rows.push((format!("gpu-{}", p.name()), r[0]));
            }
        }
    }
    if json {
        let reference = if twin { "cpu-f64" } else { "gpu-f64" };
        let mut out = serde_json::json!({ "l": l.to_array(), "v": v.to_array(), "n": n.to_array(), "x": x.to_array(), "y": y.to_array(), "reference": reference });
        for (k, r) in &rows {
            out[k] = serde_json::json!(r.to_array());
        }
        println!("{out}");
    } else {
        let show = |d: DVec3| format!("[{}, {}, {}]", d.x, d.y, d.z);
        println!("L = {}\nV = {}\nN = {}\nX = {}\nY = {}", show(l), show(v), show(n), show(x), show(y));
        if !twin {
            println!("reference: gpu-f64 ({} has no CPU twin; f16 and f32 compare against the device's f64)", b.model.summary);
        }
        println!("{:<8} {:>24} {:>24} {:>24}", "path", "r", "g", "b");
        for (k, r) in &rows {
            println!("{k:<8} {:>24.17e} {:>24.17e} {:>24.17e}", r.x, r.y, r.z);
        }
    }
    Ok(())
}

fn bench(args: BenchArgs) -> Result<()> {
    let BenchArgs { scenes, gpu, sizes, precision, runs, json, report, switches, replot } = args;
    if let Some(dir) = replot {
        let path = dir.join("report.json");
        let text = std::fs::read(&path).with_context(|| format!("reading {}", path.display()))?;
        let r: shadelab::lab::bench::Report =
            serde_json::from_slice(&text).with_context(|| format!("{}: not a bench report", path.display()))?;
        // report.json stays as it is (its bytes, carried into the new set, as are the set's
        // other files): it is what the report is rebuilt from, so it is no input to guard the
        // directory against.
        let out = OutputSet::begin(
            &dir,
            &shadelab::base::fsutil::Inputs::new("bench"),
            &shadelab::report::bench::REPORT_FILES.map(String::from),
        )?;
        write_bench_report(&r, out.dir(), &shadelab::report::bench::markdown(&r), &text)?;
        out.keep_previous()?;
        out.commit()?;
        note(format!("rebuilt the report in {} from report.json", dir.display()));
        return Ok(());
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
    let page = format!("# shadelab bench\n\n{md}\n![run time against error](runtime-vs-error.png)\n");
    shadelab::figure::html::write(&dir.join("report.html"), "shadelab bench", &page, dir)?;
    Ok(())
}

fn explore(args: ExploreArgs) -> Result<()> {
    let ExploreArgs { files, output, set, angles, light, gpu } = args;
    if light.length() == 0.0 || !light.is_finite() {
        bail!("--light must be a non-zero direction, got {light}");
    }
    if let Some(a) = angles.iter().find(|a| !(0.0..90.0).contains(*a)) {
        bail!("--angles: {a} is not an incidence angle in [0, 90) degrees");
    }
    let subjects = shadelab::lab::explore::load_all(&files, &set)?;
    let mut inputs = shadelab::base::fsutil::Inputs::new("explore");
    files.iter().for_each(|f| inputs.add(f));
    subjects.iter().for_each(|s| inputs.add_brdfs(std::slice::from_ref(&s.brdf)));
    let opts = shadelab::lab::explore::Options { angles, light, ..Default::default() };
    let out = OutputSet::begin(&output, &inputs, &shadelab::lab::explore::file_names(&subjects, &opts))?;
    let shader = gpu.open()?;
    let bar = progress(0);
    let r = shadelab::lab::explore::run(&shader, &subjects, &opts, out.dir(), &bar)?;
    out.commit()?;
    bar.finish_and_clear();
    for s in &r.subjects {
        let peaks: Vec<String> = s.lobes.iter().map(|l| format!("{}:{}", l.theta_i, l.peak_theta_o)).collect();
        println!("{:<40} {:<8} peak theta_o {}", s.name, s.source, peaks.join(" "));
    }
    note(format!("views in {} (index.md, report.html, explore.json)", output.display()));
    Ok(())
}

fn sweep(args: SweepArgs) -> Result<()> {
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

/// `stress FILE.brdf ...`: the BRDF Explorer folder report.
fn stress_files(files: &[PathBuf], samples: usize, seed: u64, gpu: &GpuArgs, json: bool, report: Option<&std::path::Path>) -> Result<()> {
    let mut inputs = shadelab::base::fsutil::Inputs::new("stress");
    files.iter().for_each(|f| inputs.add(f));
    let names = ["report.md", "report.json"].map(String::from);
    let out = report.map(|dir| OutputSet::begin(dir, &inputs, &names)).transpose()?;
    let shader = gpu.open()?;
    let bar = progress(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} {elapsed} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let r = shadelab::lab::folder::run(&shader, files, samples, seed, &bar)?;
    bar.finish_and_clear();
    let md = shadelab::report::explorer::markdown(&r, &shadelab::report::command_line(&std::env::args().collect::<Vec<_>>()));
    if json {
        println!("{}", serde_json::to_string(&r)?);
    } else {
        println!("{md}");
    }
    if let (Some(out), Some(dir)) = (out, report) {
        write_atomic(&out.dir().join("report.md"), md.as_bytes())?;
        write_atomic(&out.dir().join("report.json"), serde_json::to_string_pretty(&r)?.as_bytes())?;
        out.commit()?;
        note(format!("report in {}", dir.join("report.md").display()));
    }
    Ok(())
}

fn stress(args: StressArgs) -> Result<()> {
    let StressArgs { files, model, precision, samples, seed, gpu, json, report } = args;
    let cases = match &model {
        _ if !files.is_empty() => ("BRDF Explorer files".to_string(), files.len()),
        Some(m) => (format!("cases of {m}"), shadelab::lab::stress::cases(m).len()),
        None => ("cases".to_string(), shadelab::lab::stress::models().iter().map(|m| shadelab::lab::stress::cases(m).len()).sum()),
    };
    // A file is evaluated at all three precisions, whatever --precision says.
    let precisions = if files.is_empty() { precision.len() } else { 3 };
    let factors = [("samples".to_string(), samples), cases, ("precisions".to_string(), precisions)];
    shadelab::lab::limits::check("stress", "evaluations", &factors, shadelab::lab::limits::MAX_STRESS_EVALUATIONS)?;
    if !files.is_empty() {
        return stress_files(&files, samples, seed, &gpu, json, report.as_deref());
    }
    let models: Vec<&str> = match &model {
        Some(m) if shadelab::lab::stress::models().contains(&m.as_str()) => vec![m.as_str()],
        Some(m) => bail!(
            "unknown model \"{m}\" (expected one of {}; a BRDF Explorer file is given as a file: `shadelab stress FILE.brdf`)",
            shadelab::lab::stress::models().join(", ")
        ),
        None => shadelab::lab::stress::models(),
    };
    let names = shadelab::report::stress::REPORT_FILES.map(String::from);
    let out = report.as_ref().map(|d| OutputSet::begin(d, &shadelab::base::fsutil::Inputs::new("stress"), &names)).transpose()?;
    let shader = gpu.open()?;
    let bar = progress(0);
    bar.set_style(
        indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} {elapsed} {msg}")
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
    );
    let r = shadelab::lab::stress::run_suite(&shader, &models, &precision, samples, seed, &bar)?;
    bar.finish_and_clear();
    if json {
        println!("{}", serde_json::to_string(&r)?);
    }
    if let (Some(out), Some(dir)) = (out, &report) {
        let plots = shadelab::report::stress::write_plots(&r, out.dir())?;
        let command = shadelab::report::command_line(&std::env::args().collect::<Vec<_>>());
        let md = shadelab::report::stress::markdown(&r, &plots, &command);
        write_atomic(&out.dir().join("accuracy.md"), md.as_bytes())?;
        shadelab::figure::html::write(&out.dir().join("accuracy.html"), "shadelab stress", &md, out.dir())?;
        out.commit()?;
        note(format!("report in {}", dir.join("accuracy.md").display()));
    }
    if !json {
        println!(
            "{:<20} {:<16} {:<5} {:>9} {:>5} {:>5} {:>11} {:>11} {:>9}",
            "model", "params", "prec", "samples", "nan", "inf", "max rel", "wc max rel", "guard mm"
        );
        for row in &r.rows {
            println!(
                "{:<20} {:<16} {:<5} {:>9} {:>5} {:>5} {:>11.3e} {:>11.3e} {:>9}",
                row.model, row.params, row.precision, row.samples, row.nan, row.inf, row.max_rel, row.wc_max_rel, row.guard_mismatches
            );
        }
        for h in &r.hazards {
            println!(
                "hazard {:<34} {:<5} {:<4} nan {} inf {} max rel {:.3e}",
                h.hazard, h.convention, h.precision, h.nan, h.inf, h.max_rel
            );
        }
    }
    let bad: usize = r.rows.iter().map(|x| x.nan + x.inf).sum::<usize>() + r.hazards.iter().map(|h| h.nan + h.inf).sum::<usize>();
    if bad > 0 {
        bail!("{bad} outputs were NaN or Inf");
    }
    // A documented bound exceeded is a result, not an error: exit 2, as compare's "fail".
    let over: Vec<String> = r
        .rows
        .iter()
        .filter_map(|row| {
            let p = Precision::from_name(row.precision)?;
            let b = shadelab::lab::stress::bound(row.model, p);
            (row.params == "default" && row.wc_max_rel > b)
                .then(|| format!("{} {}: {:.3e} > {b:e}", row.model, row.precision, row.wc_max_rel))
        })
        .collect();
    if !over.is_empty() {
        eprintln!("fail: error bounds exceeded (well-conditioned region, default parameters):\n  {}", over.join("\n  "));
        std::process::exit(2);
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn explore_defaults_are_the_librarys() {
        let cli = Cli::try_parse_from(["shadelab", "explore", "a.brdf", "-o", "out"]).unwrap();
        let Command::Explore(a) = cli.command else { panic!("parsed as another command") };
        let d = shadelab::lab::explore::Options::default();
        assert_eq!(a.angles, d.angles);
        assert_eq!(a.light, d.light);
    }
}
