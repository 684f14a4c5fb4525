//! Run time against error: every (scene, resolution, precision) cell timed on the device (GPU
//! pass from timestamps, upload, readback, end to end) and on the CPU (raster, f64 reference),
//! with the `diff` metrics of the result and the bandwidth bound of the pass.
use crate::imageio::radiance::{Quantize, Radiance};
use crate::lab::compare::{compare, Metrics};
use crate::pass::shadergen::{PassOptions, Precision};
use crate::pass::GpuShader;
use crate::scene::gbuffer::GBuffer;
use crate::scene::mesh::Mesh;
use crate::scene::pipeline::load_meshes;
use crate::scene::raster::rasterize;
use crate::scene::Scene;
use crate::Result;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Median and spread of repeated timings, in ms.
#[derive(Clone, Debug, Default, Serialize, Deserialize)]
pub struct Timing {
    pub median: f64,
    pub min: f64,
    pub max: f64,
    pub runs: usize,
}

impl Timing {
    pub fn of(mut v: Vec<f64>) -> Timing {
        v.sort_by(f64::total_cmp);
        let n = v.len();
        if n == 0 {
            return Timing::default();
        }
        let median = if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) };
        Timing { median, min: v[0], max: v[n - 1], runs: n }
    }
}

/// Times `f` `runs` times (after one untimed warm-up when `warm`), in ms.
pub fn time<T>(runs: usize, warm: bool, mut f: impl FnMut() -> Result<T>) -> Result<(Timing, T)> {
    let mut last = if warm { Some(f()?) } else { None };
    let mut v = Vec::with_capacity(runs);
    for _ in 0..runs.max(1) {
        let t = Instant::now();
        last = Some(f()?);
        v.push(t.elapsed().as_secs_f64() * 1e3);
    }
    Ok((Timing::of(v), last.expect("at least one run")))
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct GpuCell {
    pub precision: String,
    /// Timestamps around the dispatches.
    pub gpu_ms: Timing,
    pub upload_ms: Timing,
    pub readback_ms: Timing,
    /// GpuShader::render: SPIR-V (cached) + pipeline + upload + dispatch + readback.
    pub end_to_end_ms: Timing,
    /// Covered pixels x bytes moved per pixel / measured streaming bandwidth.
    pub roofline_ms: f64,
    /// The copy-only shader over the same texels (same loads and stores, no shading).
    pub copy_floor_ms: Timing,
    /// A host memcpy of the same bytes (texels in + radiance out) on all cores.
    pub memcpy_ms: Timing,
    /// A warm frame with compiled pipelines: raster + upload + pass + readback.
    pub frame_ms: Timing,
    pub bytes_per_pixel: usize,
    pub metrics: Metrics,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct SceneCell {
    /// The scene file as given (the key: two scenes of the same name stay apart).
    pub path: String,
    /// What the errors are against: the CPU twins (cpu-f64) or, for BRDF Explorer files, the
    /// device's f64 (gpu-f64; cpu_f64_ms is then that render's time).
    pub reference: String,
    pub scene: String,
    pub models: Vec<String>,
    pub width: u32,
    pub height: u32,
    pub covered: usize,
    pub raster_ms: Timing,
    /// The parallel f64 CPU reference (all cores).
    pub cpu_f64_ms: Timing,
    pub gpu: Vec<GpuCell>,
}

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Report {
    pub date: String,
    pub machine: String,
    pub device: crate::vk::DeviceInfo,
    /// Streaming copy on the device, GB/s (read + write bytes over time).
    pub stream_gbps: f64,
    pub cells: Vec<SceneCell>,
    /// `render` of the scenes in one process against one process each (None: one scene).
    pub batch: Option<BatchCost>,
    /// Each scene's fresh-process `render`, GPU path against `--device cpu`.
    pub processes: Vec<ProcessCost>,
}

/// Whole-process wall times of one scene's `shadelab render` at its own size (warm SPIR-V
/// and Mesa shader caches), GPU path and `--device cpu`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ProcessCost {
    pub scene: String,
    pub gpu_ms: Timing,
    /// None where a model of the scene has no CPU twin (BRDF Explorer files).
    pub cpu_ms: Option<Timing>,
}

/// Whole-process wall times of `shadelab render` (device start, caches, load, raster, shading,
/// PNG): every scene in one process against one process per scene, at the scenes' own sizes.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BatchCost {
    pub scenes: Vec<String>,
    pub one_process_ms: Timing,
    pub separate_processes_ms: Timing,
}

impl BatchCost {
    pub fn per_scene_ms(&self) -> f64 {
        self.one_process_ms.median / self.scenes.len().max(1) as f64
    }
    pub fn per_process_ms(&self) -> f64 {
        self.separate_processes_ms.median / self.scenes.len().max(1) as f64
    }
}

pub struct BenchConfig {
    pub scenes: Vec<PathBuf>,
    pub resolutions: Vec<(u32, u32)>,
    pub precisions: Vec<Precision>,
    pub runs: usize,
}

/// Bytes the shading pass moves per covered pixel: the texel in, the radiance out.
pub fn bytes_per_pixel(p: Precision) -> usize {
    std::mem::size_of::<crate::scene::gbuffer::Texel>() + p.output_bytes()
}

pub fn machine_description() -> String {
    let cpu = std::fs::read_to_string("/proc/cpuinfo")
        .ok()
        .and_then(|s| s.lines().find(|l| l.starts_with("model name")).map(|l| l.split(':').nth(1).unwrap_or("").trim().to_string()))
        .unwrap_or_else(|| "unknown CPU".into());
    format!("{cpu}, {} threads", std::thread::available_parallelism().map_or(0, |n| n.get()))
}

/// The project's scenes and meshes, built into the binary: `bench` without scene arguments
/// measures these wherever it runs.
const BUILTIN: &[(&str, &str)] = &[
    ("scenes/cook-torrance.toml", include_str!("../../assets/scenes/cook-torrance.toml")),
    ("scenes/demo.toml", include_str!("../../assets/scenes/demo.toml")),
    ("scenes/heavy.toml", include_str!("../../assets/scenes/heavy.toml")),
    ("scenes/lambert.toml", include_str!("../../assets/scenes/lambert.toml")),
    ("scenes/oren-nayar.toml", include_str!("../../assets/scenes/oren-nayar.toml")),
    ("scenes/phong.toml", include_str!("../../assets/scenes/phong.toml")),
    ("scenes/principled.toml", include_str!("../../assets/scenes/principled.toml")),
    ("scenes/two-lights.toml", include_str!("../../assets/scenes/two-lights.toml")),
    ("teapot.obj", include_str!("../../assets/teapot.obj")),
    ("plane.obj", include_str!("../../assets/plane.obj")),
];

/// The built-in scenes written into a fresh directory (removed when the guard drops), and
/// their paths.
pub struct BuiltinScenes {
    pub dir: PathBuf,
    pub scenes: Vec<PathBuf>,
}

impl BuiltinScenes {
    pub fn write() -> Result<BuiltinScenes> {
        let dir = std::env::temp_dir().join(format!("shadelab-scenes-{}", std::process::id()));
        std::fs::create_dir_all(dir.join("scenes")).map_err(|e| crate::Error::io(&dir, e))?;
        let mut scenes = Vec::new();
        for (name, text) in BUILTIN {
            let p = dir.join(name);
            std::fs::write(&p, text).map_err(|e| crate::Error::io(&p, e))?;
            if name.ends_with(".toml") {
                scenes.push(p);
            }
        }
        Ok(BuiltinScenes { dir, scenes })
    }
}

impl Drop for BuiltinScenes {
    fn drop(&mut self) {
        let _ = std::fs::remove_dir_all(&self.dir);
    }
}

pub fn today() -> String {
    let days = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs() / 86_400) as i64;
    let (y, m, d) = civil_from_days(days);
    format!("{y:04}-{m:02}-{d:02}")
}

/// The proleptic Gregorian date of a day count since 1970-01-01 (Howard Hinnant's algorithm),
/// so that reports need no `date` subprocess.
pub fn civil_from_days(z: i64) -> (i64, u32, u32) {
    let z = z + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z.rem_euclid(146_097);
    let yoe = (doe - doe / 1460 + doe / 36_524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = (doy - (153 * mp + 2) / 5 + 1) as u32;
    let m = if mp < 10 { mp + 3 } else { mp - 9 } as u32;
    (yoe + era * 400 + (m <= 2) as i64, m, d)
}

#[cfg(test)]
mod date_tests {
    /// The built-in scenes load with their meshes wherever the binary runs.
    #[test]
    fn builtin_scenes_load_with_their_meshes() {
        let b = super::BuiltinScenes::write().unwrap();
        assert_eq!(b.scenes.len(), 8);
        for p in &b.scenes {
            let s = crate::scene::Scene::load(p).unwrap();
            assert!(s.objects.iter().all(|o| o.mesh.is_file()), "{}", p.display());
        }
        let dir = b.dir.clone();
        drop(b);
        assert!(!dir.exists(), "removed with the guard");
    }

    #[test]
    fn days_are_dates() {
        assert_eq!(super::civil_from_days(0), (1970, 1, 1));
        assert_eq!(super::civil_from_days(11_016), (2000, 2, 29));
        assert_eq!(super::civil_from_days(20_435), (2025, 12, 13));
        assert_eq!(super::civil_from_days(-1), (1969, 12, 31));
    }
}

pub fn run(gpu: &GpuShader, cfg: &BenchConfig, progress: &indicatif::ProgressBar) -> Result<Report> {
    let stream_gbps = crate::lab::bench_probe::stream_bandwidth_gbps(gpu, cfg.runs)?;
    let mut cells = Vec::new();
    for (k, path) in cfg.scenes.iter().enumerate() {
        let base = Scene::load(path)?;
        let meshes = load_meshes(&base)?;
        for &(w, h) in &cfg.resolutions {
            let scene = base.resized(w, h);
            progress.set_message(format!("{} {w}x{h}", path.file_name().unwrap_or_default().to_string_lossy()));
            // One untimed rasterization first in the first scene, so that its runs do not
            // carry the process's own first page faults (glibc's heap growing to hold a
            // frame): those belong to the fresh-process table.
            if k == 0 {
                std::hint::black_box(rasterize(&scene, &meshes));
            }
            cells.push(scene_cell(gpu, cfg, path, &scene, &meshes, stream_gbps, progress)?);
        }
    }
    Ok(Report {
        date: today(),
        machine: machine_description(),
        device: gpu.ctx.info().clone(),
        stream_gbps,
        cells,
        batch: None,
        processes: Vec::new(),
    })
}

/// One scene at one size: its raster, its f64 reference and a GPU cell per precision the
/// device has.
fn scene_cell(
    gpu: &GpuShader,
    cfg: &BenchConfig,
    path: &Path,
    scene: &Scene,
    meshes: &[Mesh],
    stream_gbps: f64,
    progress: &indicatif::ProgressBar,
) -> Result<SceneCell> {
    let (raster_ms, gb) = time(cfg.runs, false, || Ok(rasterize(scene, meshes)))?;
    // The f64 reference: the CPU twins, or the device's f64 where a model has none.
    let twin = crate::cpu::missing_twin(scene).is_none();
    let (cpu_f64_ms, reference) = if twin {
        time(cfg.runs, false, || Ok(crate::cpu::render(scene, &gb)))?
    } else {
        time(cfg.runs, false, || Ok(gpu.render(scene, &gb, Precision::F64)?.0))?
    };
    let covered = gb.covered_count();
    let frame = Frame { scene, meshes, gb: &gb, reference: &reference, covered, stream_gbps, runs: cfg.runs };
    let mut gcells = Vec::new();
    for &p in &cfg.precisions {
        if !gpu.supports(p) {
            progress.inc(1);
            continue;
        }
        gcells.push(gpu_cell(gpu, &frame, p)?);
        progress.inc(1);
    }
    Ok(SceneCell {
        scene: path.file_name().unwrap_or_default().to_string_lossy().into_owned(),
        path: path.display().to_string(),
        models: scene.model_names(),
        reference: if twin { "cpu-f64" } else { "gpu-f64" }.to_string(),
        width: scene.width,
        height: scene.height,
        covered,
        raster_ms,
        cpu_f64_ms,
        gpu: gcells,
    })
}

/// What every precision's cell of one scene at one size shares.
struct Frame<'a> {
    scene: &'a Scene,
    meshes: &'a [Mesh],
    gb: &'a GBuffer,
    reference: &'a Radiance,
    covered: usize,
    stream_gbps: f64,
    runs: usize,
}

/// One precision of a scene cell: the pass, its copy floor, upload, readback, warm frame, end
/// to end, and the error against the reference.
fn gpu_cell(gpu: &GpuShader, f: &Frame, p: Precision) -> Result<GpuCell> {
    let (scene, gb, runs) = (f.scene, f.gb, f.runs);
    let mut uploads = Vec::new();
    let mut readbacks = Vec::new();
    let (end_to_end_ms, got) = time(runs, true, || {
        let (img, t) = gpu.render(scene, gb, p)?;
        uploads.push(t.upload_ms);
        readbacks.push(t.readback_ms);
        Ok(img)
    })?;
    let sp = gpu.compile_scene(scene, p, &PassOptions::default())?;
    let passes = pass_times(gpu, &sp, scene, gb, runs)?;
    // The roof reads and writes the way the scene's own pass does.
    let copy = gpu.compile_plan(crate::pass::shadergen::generate_copy(p, sp.options().device_addresses), p)?;
    let copy_floor_ms = Timing::of(pass_times(gpu, &copy, scene, gb, runs)?);
    let bpp = bytes_per_pixel(p);
    let memcpy_ms = host_memcpy(f.covered * bpp, runs);
    let (frame_ms, _) = time(runs, true, || {
        let gb = rasterize(scene, f.meshes);
        let mut pass = gpu.upload(&sp, scene, &gb)?;
        pass.dispatch()?;
        Ok(pass.readback(&gb)?)
    })?;
    Ok(GpuCell {
        precision: p.name().to_string(),
        gpu_ms: Timing::of(passes),
        upload_ms: Timing::of(uploads),
        readback_ms: Timing::of(readbacks),
        end_to_end_ms,
        roofline_ms: f.covered as f64 * bpp as f64 / (f.stream_gbps * 1e9) * 1e3,
        copy_floor_ms,
        memcpy_ms,
        frame_ms,
        bytes_per_pixel: bpp,
        metrics: compare(&got, f.reference, gb, Quantize::for_convention(scene.convention, false)),
    })
}

/// Runs this executable's `render` with `args`; returns the wall time.
fn render_process(exe: &Path, args: &[std::ffi::OsString]) -> Result<f64> {
    let t = Instant::now();
    let out = std::process::Command::new(exe).arg("render").args(args).output().map_err(|e| crate::Error::io(exe, e))?;
    if !out.status.success() {
        return Err(crate::Error::Image {
            path: exe.to_path_buf(),
            message: format!("render failed: {}", String::from_utf8_lossy(&out.stderr).trim()),
        });
    }
    Ok(t.elapsed().as_secs_f64() * 1e3)
}

/// Fresh-process renders of each scene (GPU and CPU path, `runs` times each, interleaved)
/// and of all scenes in one process against one process each (distinct file stems; later
/// duplicates left out), into a temporary directory that is removed after. `gpu` is passed
/// on as `--gpu` (the device the rest of the benchmark ran on).
pub fn process_costs(scenes: &[PathBuf], runs: usize, gpu: Option<&str>) -> Result<(Vec<ProcessCost>, Option<BatchCost>)> {
    let exe = std::env::current_exe().map_err(|e| crate::Error::io(Path::new("current executable"), e))?;
    let dir = std::env::temp_dir().join(format!("shadelab-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| crate::Error::io(&dir, e))?;
    let png = dir.join("one.png").into_os_string();
    let gpu_arg: Vec<std::ffi::OsString> = gpu.map(|g| vec!["--gpu".into(), g.into()]).unwrap_or_default();
    let render = |args: &[std::ffi::OsString]| render_process(&exe, &[args, &gpu_arg[..]].concat());
    let result = (|| {
        let mut costs = Vec::new();
        for p in scenes {
            let args =
                |device: &str| -> Vec<std::ffi::OsString> { vec![p.into(), "-o".into(), png.clone(), "--device".into(), device.into()] };
            let (on_gpu, on_cpu) = (args("gpu"), args("cpu"));
            let twin = crate::cpu::missing_twin(&Scene::load(p)?).is_none();
            render(&on_gpu)?; // warm: SPIR-V and Mesa shader caches
            let (mut g, mut c) = (Vec::new(), Vec::new());
            for _ in 0..runs.max(1) {
                g.push(render(&on_gpu)?);
                if twin {
                    c.push(render(&on_cpu)?);
                }
            }
            costs.push(ProcessCost { scene: p.display().to_string(), gpu_ms: Timing::of(g), cpu_ms: twin.then(|| Timing::of(c)) });
        }
        let mut stems = std::collections::BTreeSet::new();
        let distinct: Vec<&PathBuf> = scenes.iter().filter(|p| stems.insert(p.file_stem().map(|s| s.to_os_string()))).collect();
        if distinct.len() < 2 {
            return Ok((costs, None));
        }
        let all: Vec<std::ffi::OsString> =
            distinct.iter().map(|p| p.as_os_str().to_owned()).chain(["-o".into(), dir.as_os_str().to_owned()]).collect();
        let (one_process_ms, _) = time(runs, true, || render(&all))?;
        let (separate_processes_ms, _) =
            time(runs, true, || distinct.iter().map(|p| render(&[p.into(), "-o".into(), png.clone()])).sum::<Result<f64>>())?;
        let batch = BatchCost { scenes: distinct.iter().map(|p| p.display().to_string()).collect(), one_process_ms, separate_processes_ms };
        Ok((costs, Some(batch)))
    })();
    let _ = std::fs::remove_dir_all(&dir);
    result
}

/// Timestamp times of `runs` dispatches of a pass after one warm-up (lavapipe finishes
/// compiling on first use).
fn pass_times(
    gpu: &GpuShader,
    sp: &crate::pass::ScenePipelines,
    scene: &Scene,
    gb: &crate::scene::gbuffer::GBuffer,
    runs: usize,
) -> Result<Vec<f64>> {
    let mut pass = gpu.upload(sp, scene, gb)?;
    pass.dispatch()?;
    let mut v = Vec::new();
    for _ in 0..runs.max(1) {
        v.push(pass.dispatch()?.unwrap_or(f64::NAN));
    }
    Ok(v)
}

/// A memcpy of `bytes` between two touched buffers, split over all cores, `runs` times.
fn host_memcpy(bytes: usize, runs: usize) -> Timing {
    use rayon::prelude::*;
    let src = vec![1u8; bytes.max(1)];
    let mut dst = vec![0u8; bytes.max(1)];
    let chunk = bytes.div_ceil(rayon::current_num_threads()).max(4096);
    let mut copy = || dst.par_chunks_mut(chunk).zip(src.par_chunks(chunk)).for_each(|(d, s)| d.copy_from_slice(s));
    copy();
    let v = (0..runs.max(1))
        .map(|_| {
            let t = Instant::now();
            copy();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    Timing::of(v)
}

/// One skip switch (or variant) on one scene: what the pass costs and what it computes.
#[derive(Clone, Debug, Serialize)]
pub struct SwitchRow {
    pub scene: String,
    pub variant: String,
    pub gpu_ms: Timing,
    pub end_to_end_ms: Timing,
    /// Relative to the all-on baseline of the same scene, same run.
    pub gpu_ratio: f64,
    pub end_to_end_ratio: f64,
    pub max_rel: f64,
    pub max_abs: f64,
}

/// The cache rows `switches` measures per scene after the pass variants.
pub const CACHE_VARIANTS: usize = 5;

/// The variants of the pass, each with one saving off (or, for `packed` and the math
/// variants, one alternative on), at `size` and `precision`.
pub fn switch_variants() -> Vec<(&'static str, crate::pass::shadergen::PassOptions)> {
    use crate::pass::shadergen::{Constants, MathVariant, PassOptions};
    let base = PassOptions::default();
    vec![
        ("baseline (all savings on)", base),
        ("constants as GLSL literals (recompile per value)", PassOptions { constants: Constants::Literal, ..base }),
        ("constants read from the params buffer", PassOptions { constants: Constants::Buffer, ..base }),
        ("lights all unrolled (up to 32)", PassOptions { max_unrolled_lights: crate::pass::shadergen::MAX_CONSTANT_LIGHTS, ..base }),
        ("lights as a loop over constant arrays", PassOptions { max_unrolled_lights: 0, ..base }),
        ("values as specialization constants (recompile per edit)", PassOptions { uniform_values: false, ..base }),
        ("texels and radiance through storage bindings, not device addresses", PassOptions { device_addresses: false, ..base }),
        ("compaction off (background invocations)", PassOptions { compact: false, ..base }),
        ("per-material pipelines off (dynamic switch)", PassOptions { material_pipelines: false, ..base }),
        ("specialisation off (generic shader, all models)", PassOptions { specialize: false, ..base }),
        ("early exit off (lights behind evaluated)", PassOptions { early_exit: false, ..base }),
        ("packed G-buffer on (16 B texels, octahedral normals)", PassOptions { packed: true, ..base }),
        ("math: error-free cosines everywhere (no plain f32 first)", PassOptions { math: MathVariant::ErrorFree, ..base }),
        ("math: fast (plain f32 cosines)", PassOptions { math: MathVariant::Fast, ..base }),
        ("math: cosine numerators from f64 products", PassOptions { math: MathVariant::F64Products, ..base }),
        ("math: library pow(x, 5)", PassOptions { math: MathVariant::Library, ..base }),
    ]
}

pub fn switches(
    gpu: &GpuShader,
    scenes: &[PathBuf],
    size: (u32, u32),
    p: Precision,
    runs: usize,
    progress: &indicatif::ProgressBar,
) -> Result<Vec<SwitchRow>> {
    let mut rows = Vec::new();
    for path in scenes {
        let base = Scene::load(path)?;
        let scene = base.resized(size.0, size.1);
        let name = path.file_name().unwrap_or_default().to_string_lossy().into_owned();
        let gb = rasterize(&scene, &load_meshes(&scene)?);
        let s = SwitchScene { name: &name, scene: &scene, gb: &gb, p, runs, progress };
        let measured = pass_variants(gpu, &s)?;
        let cache_rows = cache_variants(&s)?;
        let (b_gpu, b_e2e) = (measured[0].1.median, measured[0].2.median);
        for (label, g, e, m) in measured {
            rows.push(SwitchRow {
                scene: name.clone(),
                variant: label,
                gpu_ratio: g.median / b_gpu,
                end_to_end_ratio: e.median / b_e2e,
                gpu_ms: g,
                end_to_end_ms: e,
                max_rel: m.overall.max_rel_significant,
                max_abs: m.overall.max_abs,
            });
        }
        let c0 = cache_rows[0].1.median;
        for (label, t) in cache_rows {
            rows.push(SwitchRow {
                scene: name.clone(),
                variant: label.to_string(),
                gpu_ms: Timing::default(),
                end_to_end_ratio: t.median / c0,
                end_to_end_ms: t,
                gpu_ratio: f64::NAN,
                max_rel: f64::NAN,
                max_abs: f64::NAN,
            });
        }
    }
    Ok(rows)
}

/// One scene of `switches`, at its size and precision.
struct SwitchScene<'a> {
    name: &'a str,
    scene: &'a Scene,
    gb: &'a GBuffer,
    p: Precision,
    runs: usize,
    progress: &'a indicatif::ProgressBar,
}

/// Every `switch_variants` pass: its label, pass and end-to-end timings, and its error
/// against the CPU reference.
fn pass_variants(gpu: &GpuShader, s: &SwitchScene) -> Result<Vec<(String, Timing, Timing, Metrics)>> {
    let (scene, gb, p) = (s.scene, s.gb, s.p);
    let reference = crate::cpu::render(scene, gb);
    let q = Quantize::for_convention(scene.convention, false);
    // Variants are measured interleaved, one run of each in turn: whatever drifts on a
    // shared machine (another tenant, worker threads waking) then hits all of them alike.
    let variants = switch_variants();
    let mut passes = Vec::new();
    let mut metrics = Vec::new();
    for (label, o) in &variants {
        s.progress.set_message(format!("{}: {label}", s.name));
        let (img, _) = gpu.render_with(scene, gb, p, o)?;
        metrics.push(compare(&img, &reference, gb, q));
        let mut pass = gpu.prepare_with(scene, gb, p, o)?;
        pass.dispatch()?;
        passes.push(pass);
        s.progress.inc(1);
    }
    let (mut gpu_runs, mut e2e_runs) = (vec![Vec::new(); variants.len()], vec![Vec::new(); variants.len()]);
    for _ in 0..s.runs.max(1) {
        for (k, (_, o)) in variants.iter().enumerate() {
            gpu_runs[k].push(passes[k].dispatch()?.unwrap_or(f64::NAN));
            let t = Instant::now();
            gpu.render_with(scene, gb, p, o)?;
            e2e_runs[k].push(t.elapsed().as_secs_f64() * 1e3);
        }
    }
    drop(passes);
    Ok(variants
        .iter()
        .zip(gpu_runs.into_iter().zip(e2e_runs).zip(metrics))
        .map(|((label, _), ((g, e), m))| (label.to_string(), Timing::of(g), Timing::of(e), m))
        .collect())
}

/// The caches: end to end from a fresh context, with and without each cache.
fn cache_variants(s: &SwitchScene) -> Result<Vec<(&'static str, Timing)>> {
    let (scene, gb, p) = (s.scene, s.gb, s.p);
    let dir = std::env::temp_dir().join(format!("shadelab-bench-cache-{}", std::process::id()));
    let spirv_dir = dir.join("spirv");
    let pcache = dir.join("pipeline-cache.bin");
    let fresh = |spirv: Option<PathBuf>, pipeline: Option<PathBuf>, binaries: bool, compute_pipelines: bool| -> Result<f64> {
        let shader_binaries = if binaries { spirv.clone() } else { None };
        let opts = crate::vk::ContextOptions { pipeline_cache: pipeline, shader_binaries, compute_pipelines, ..Default::default() };
        let shader = GpuShader::with_cache(&opts, spirv)?;
        let t = Instant::now();
        shader.render(scene, gb, p)?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        shader.ctx.save_pipeline_cache()?;
        Ok(ms)
    };
    fresh(Some(spirv_dir.clone()), Some(pcache.clone()), true, false)?; // fill the caches
    fresh(Some(spirv_dir.clone()), Some(pcache.clone()), false, true)?;
    let mut cache_rows = Vec::new();
    let (spirv, pipeline) = (Some(spirv_dir.clone()), Some(pcache.clone()));
    let cache_variants: [_; CACHE_VARIANTS] = [
        ("caches: all on (fresh process)", spirv.clone(), pipeline.clone(), true, false),
        ("caches: SPIR-V disk cache off", None, pipeline.clone(), true, false),
        ("caches: shader-object binaries off", spirv.clone(), pipeline.clone(), false, false),
        ("caches: compute pipelines, not shader objects", spirv.clone(), pipeline.clone(), false, true),
        ("caches: compute pipelines, VkPipelineCache off", spirv.clone(), None, false, true),
    ];
    for (label, spirv, pipeline, binaries, compute_pipelines) in cache_variants {
        s.progress.set_message(format!("{}: {label}", s.name));
        let mut v = Vec::new();
        for _ in 0..s.runs.max(1) {
            v.push(fresh(spirv.clone(), pipeline.clone(), binaries, compute_pipelines)?);
        }
        cache_rows.push((label, Timing::of(v)));
        s.progress.inc(1);
    }
    let _ = std::fs::remove_dir_all(&dir);
    Ok(cache_rows)
}
