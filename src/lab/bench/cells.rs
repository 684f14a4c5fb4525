//! The cells of the table: one scene at one size, raster and f64 reference on the CPU, and per
//! precision the pass on the device with its copy floor, upload, readback, warm frame, end to
//! end and its error.
use super::timing::{time, Timing};
use crate::imageio::radiance::{Quantize, Radiance};
use crate::lab::compare::{compare, Metrics};
use crate::pass::shadergen::{PassOptions, Precision};
use crate::pass::GpuShader;
use crate::scene::gbuffer::GBuffer;
use crate::scene::mesh::Mesh;
use crate::scene::raster::rasterize;
use crate::scene::Scene;
use crate::Result;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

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

/// One scene at one size: its raster, its f64 reference and a GPU cell per precision the
/// device has.
pub(super) fn scene_cell(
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
    let held_to = crate::cpu::scene_reference(scene, true);
    let (cpu_f64_ms, reference) = match held_to {
        crate::cpu::Reference::Cpu => time(cfg.runs, false, || Ok(crate::cpu::render(scene, &gb)))?,
        crate::cpu::Reference::Device(p) => time(cfg.runs, false, || Ok(gpu.render(scene, &gb, p)?.0))?,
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
        reference: held_to.name().to_string(),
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
