//! The skip switches: each variant of the pass (one saving off, or one alternative on) and
//! each cache off, timed against the all-on baseline on the same scene in the same run.
use super::timing::Timing;
use crate::imageio::radiance::Quantize;
use crate::lab::compare::{compare, Metrics};
use crate::pass::shadergen::Precision;
use crate::pass::GpuShader;
use crate::scene::gbuffer::GBuffer;
use crate::scene::pipeline::load_meshes;
use crate::scene::raster::rasterize;
use crate::scene::Scene;
use crate::Result;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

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
