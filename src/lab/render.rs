//! `shadelab render`: scene files to PNG (and EXR) on the GPU path or the CPU path, one scene or
//! many in one process.
//!
//! The GPU path overlaps what does not depend on the G-buffer with what makes it: while the
//! meshes load and the rasterizer runs, the other side opens the device (first scene only),
//! compiles the scene's shader (or loads its SPIR-V), creates its pipelines and runs one empty
//! dispatch per pipeline, so that lavapipe's on-first-use compile is paid beside the rasterizer
//! too. Later scenes reuse the device, the compiler and the caches.
use crate::base::timing::ms;
use crate::error::Result;
use crate::imageio::radiance::{Quantize, Radiance};
use crate::pass::shadergen::{PassOptions, Precision};
use crate::pass::FrameScratch;
use crate::pass::{GpuShader, ScenePipelines};
use crate::scene::gbuffer::GBuffer;
use crate::scene::pipeline::{prepare_scene, Prepared};
use crate::scene::Scene;
use serde::Serialize;
use std::path::PathBuf;
use std::time::Instant;

/// One scene to render and where its images go.
#[derive(Clone, Debug)]
pub struct Job {
    pub scene: PathBuf,
    pub png: PathBuf,
    pub exr: Option<PathBuf>,
}

/// Where the time of one scene's render went, in ms (GPU stages absent on the CPU path).
#[derive(Clone, Debug, Default, Serialize)]
pub struct Stages {
    pub load_ms: f64,
    pub raster_ms: f64,
    /// Until both the G-buffer and the device side were ready (the two overlap).
    pub ready_ms: f64,
    /// Device start (the first GPU scene of a process only).
    pub device_ms: Option<f64>,
    /// The confinement checks of `.brdf` files' code (scenes with user code only).
    pub confine_ms: Option<f64>,
    pub compile_ms: Option<f64>,
    pub spirv_from_cache: bool,
    pub binaries_from_cache: bool,
    pub pipeline_ms: Option<f64>,
    pub warm_up_ms: Option<f64>,
    /// Allocating and prefaulting the pass's output and the 8-bit image (beside the device).
    pub prefault_ms: Option<f64>,
    pub upload_ms: Option<f64>,
    /// The dispatches, from timestamps.
    pub pass_ms: Option<f64>,
    pub readback_ms: Option<f64>,
    /// The f64 CPU shading (CPU path).
    pub cpu_shade_ms: Option<f64>,
    pub write_ms: f64,
    pub total_ms: f64,
    pub models: Vec<&'static str>,
}

impl Stages {
    /// One line for `--timings`.
    pub fn line(&self) -> String {
        let mut parts =
            vec![format!("load {:.1}", self.load_ms), format!("raster {:.1}", self.raster_ms), format!("ready {:.1}", self.ready_ms)];
        let mut opt = |name: &str, v: Option<f64>| {
            if let Some(v) = v {
                parts.push(format!("{name} {v:.1}"));
            }
        };
        opt("device", self.device_ms);
        opt("confine", self.confine_ms);
        opt("compile", self.compile_ms);
        opt("pipeline", self.pipeline_ms);
        opt("warm-up", self.warm_up_ms);
        opt("prefault", self.prefault_ms);
        opt("upload", self.upload_ms);
        opt("pass", self.pass_ms);
        opt("readback", self.readback_ms);
        opt("shade", self.cpu_shade_ms);
        parts.push(format!("write {:.1}", self.write_ms));
        parts.push(format!("total {:.1}", self.total_ms));
        let cached = match (self.spirv_from_cache, self.binaries_from_cache) {
            (_, true) => ", SPIR-V and shader binaries cached",
            (true, false) => ", SPIR-V cached",
            (false, false) => "",
        };
        let models = if self.models.is_empty() { String::new() } else { format!(" [{}{cached}]", self.models.join(" ")) };
        format!("{} ms{models}", parts.join(" ms, "))
    }
}

/// The inputs of a job: the scene file, its meshes and the `.brdf` files it names.
pub fn inputs(scene: &Scene) -> crate::base::fsutil::Inputs {
    crate::base::fsutil::Inputs::of_scenes("render", std::slice::from_ref(scene))
}

/// Refuses a job whose outputs would overwrite one of its inputs (`inputs`), by identity.
pub fn check_outputs(job: &Job, scene: &Scene) -> crate::error::Result<()> {
    let inputs = inputs(scene);
    std::iter::once(&job.png).chain(&job.exr).try_for_each(|out| inputs.check_file(out))
}

/// Several scenes: every output of every job against every input of every job (each job
/// checks its own again when it starts).
pub fn check_jobs(jobs: &[Job]) -> crate::error::Result<()> {
    let mut inputs = crate::base::fsutil::Inputs::new("render");
    for job in jobs {
        inputs.add_scene(&Scene::load(&job.scene)?);
    }
    jobs.iter().flat_map(|j| std::iter::once(&j.png).chain(&j.exr)).try_for_each(|out| inputs.check_file(out))
}

/// How images are written.
#[derive(Clone, Copy, Debug)]
pub struct Output {
    pub srgb: bool,
    pub linear: bool,
    /// 16-bit PNG samples (exact convention only).
    pub png16: bool,
}

impl Output {
    /// This output's PNG encoding for a scene of convention `c` (an error where a flag does
    /// not apply to it).
    pub fn png(&self, job: &Job, c: crate::scene::Convention) -> crate::error::Result<(Quantize, crate::imageio::png::PngTag)> {
        let refused = |m: String| crate::error::Error::io(&job.scene, std::io::Error::new(std::io::ErrorKind::InvalidInput, m));
        if self.png16 && c == crate::scene::Convention::Seed {
            return Err(refused(
                "--png16 applies to the exact convention; a seed-convention scene is written as the framework writes it (8-bit)".into(),
            ));
        }
        crate::imageio::radiance::png_encoding(c, self.srgb, self.linear)
            .map_err(|m| crate::error::Error::io(&job.scene, std::io::Error::new(std::io::ErrorKind::InvalidInput, m)))
    }
}

/// The job's PNG and EXR, renamed into place together (neither is replaced if either fails).
fn write(job: &Job, p: &Prepared, radiance: &Radiance, out: Output, facts: &crate::imageio::facts::Facts) -> Result<f64> {
    let t = Instant::now();
    let mut batch = crate::base::fsutil::Batch::new();
    let (q, tag) = out.png(job, p.scene.convention)?;
    let text = crate::imageio::facts::text(&p.scene, facts);
    if out.png16 {
        radiance.write_png16_in(&mut batch, &job.png, tag, &text)?;
    } else {
        radiance.write_png_in(&mut batch, &job.png, q, tag, &text)?;
    }
    if let Some(exr) = &job.exr {
        radiance.write_exr_in(
            &mut batch,
            exr,
            crate::imageio::facts::exr_attributes(&p.scene, p.gbuffer.width, p.gbuffer.height, facts),
        )?;
    }
    batch.commit().map_err(|e| crate::error::Error::io(&job.png, e))?;
    Ok(ms(t))
}

/// Bytes a GPU pass over `gb` takes beyond the G-buffer and `scratch`: the device's output
/// where the scratch holds none, and the inputs: index lists (4 bytes an item) where the
/// device reads the texels in place (host-memory import), else a copy of them.
fn pass_bytes(gpu: &GpuShader, gb: &GBuffer, precision: Precision, scratch: &FrameScratch) -> u64 {
    let input = if gpu.ctx.info().host_import_alignment > 0 { 4 } else { std::mem::size_of::<crate::scene::gbuffer::Texel>() as u64 };
    let output = if scratch.output.is_some() { 0 } else { precision.output_bytes() as u64 };
    gb.covered_count() as u64 * (input + output)
}

/// Bytes the images of `gb` take while they are made and written: the 8-bit frame and its
/// quantized values; with an EXR also the f64 radiance, its RGBA f32 frame and the planar copy.
fn image_bytes(gb: &GBuffer, exr: bool) -> u64 {
    let (covered, pixels) = (gb.covered_count() as u64, gb.pixel_count() as u64);
    let png = pixels * 3 + covered * 3;
    if exr {
        png + covered * 24 + pixels * 32
    } else {
        png
    }
}

/// Refuses the rest of `job` where `need` bytes cannot be had: before the shading, with
/// nothing written.
fn fits(job: &Job, gb: &GBuffer, need: u64) -> Result<()> {
    crate::base::alloc::fits(need, || {
        format!("shading and writing {} ({}x{}, {} covered pixels)", job.scene.display(), gb.width, gb.height, gb.covered_count())
    })
}

/// The CPU path: rasterize, shade in f64, write.
pub fn cpu(job: &Job, out: Output) -> Result<Stages> {
    let t0 = Instant::now();
    let scene = Scene::load(&job.scene)?;
    check_outputs(job, &scene)?;
    if let Some(m) = crate::cpu::missing_twin(&scene) {
        return Err(crate::error::Error::NoCpuTwin { scene: job.scene.clone(), model: m.summary.to_string() });
    }
    let p = prepare_scene(scene)?;
    fits(job, &p.gbuffer, p.gbuffer.covered_count() as u64 * 24 + image_bytes(&p.gbuffer, job.exr.is_some()))?;
    let mut s = Stages { load_ms: p.load_ms, raster_ms: p.raster_ms, ready_ms: ms(t0), ..Stages::default() };
    let t = Instant::now();
    let radiance = crate::cpu::render(&p.scene, &p.gbuffer);
    s.cpu_shade_ms = Some(ms(t));
    let bad = radiance.values.iter().filter(|v| !v.is_finite()).count();
    if bad > 0 {
        return Err(crate::error::Error::io(
            &job.png,
            std::io::Error::other(format!(
                "not written: {bad} pixels of the f64 reference came out NaN or Inf (a bug: please report {})",
                job.scene.display()
            )),
        ));
    }
    let facts = crate::imageio::facts::Facts {
        precision: "f64 (CPU reference)".into(),
        device: "shadelab CPU reference".into(),
        driver: "none".into(),
        models: p.scene.materials.iter().map(|m| m.name.clone()).collect(),
        render_ms: ms(t0),
    };
    s.write_ms = write(job, &p, &radiance, out, &facts)?;
    s.total_ms = ms(t0);
    Ok(s)
}

/// The GPU path for a list of scenes on one device; `open` starts the device, on the first
/// scene, beside its rasterizer. `done` hears about each finished scene.
pub fn gpu(
    jobs: &[Job],
    open: impl FnOnce() -> Result<GpuShader> + Send,
    precision: Precision,
    out: Output,
    mut done: impl FnMut(&Job, &GpuShader, &Stages),
) -> Result<GpuShader> {
    let mut open = Some(open);
    let mut shader: Option<GpuShader> = None;
    for job in jobs {
        let t0 = Instant::now();
        let scene = Scene::load(&job.scene)?;
        check_outputs(job, &scene)?;
        let mut s = Stages::default();
        let opened = shader.take();
        // Device side (open on the first scene, compile, warm up) beside loading + raster.
        let (device, prepared) = rayon::join(
            || -> Result<(GpuShader, Option<f64>, ScenePipelines, f64)> {
                let (gpu, device_ms) = match opened {
                    Some(g) => (g, None),
                    None => {
                        let t = Instant::now();
                        let g = (open.take().expect("the device is opened once"))()?;
                        (g, Some(ms(t)))
                    }
                };
                let sp = gpu.compile_scene(&scene, precision, &PassOptions::default())?;
                let t = Instant::now();
                gpu.warm_up(&sp)?;
                let warm = ms(t);
                Ok((gpu, device_ms, sp, warm))
            },
            // Then the memory the pass and the readback will write, prefaulted while the
            // device side is still busy.
            || -> Result<(Prepared, FrameScratch, f64)> {
                let p = prepare_scene(scene.clone())?;
                let t = Instant::now();
                // (A 16-bit PNG is encoded from the radiance, as an EXR is.)
                let scratch = FrameScratch::new(&p.gbuffer, &p.scene, precision, job.exr.is_none() && !out.png16)?;
                Ok((p, scratch, ms(t)))
            },
        );
        let (gpu, device_ms, sp, warm) = device?;
        let (p, scratch, prefault_ms) = prepared?;
        s.prefault_ms = Some(prefault_ms);
        s.load_ms = p.load_ms;
        s.raster_ms = p.raster_ms;
        s.ready_ms = ms(t0);
        s.device_ms = device_ms;
        s.warm_up_ms = Some(warm);
        shade_and_write(&gpu, &sp, job, &p, scratch, out, &mut s)?;
        let _ = gpu.ctx.save_pipeline_cache();
        s.total_ms = ms(t0);
        done(job, &gpu, &s);
        shader = Some(gpu);
    }
    shader.ok_or(crate::error::Error::NoScene)
}

/// Upload, dispatch, read back with compiled pipelines, write; records the stages. Without an
/// EXR the PNG is quantized straight from the device's output buffers.
fn shade_and_write(
    gpu: &GpuShader,
    sp: &ScenePipelines,
    job: &Job,
    p: &Prepared,
    scratch: FrameScratch,
    out: Output,
    s: &mut Stages,
) -> Result<()> {
    // The 8-bit frame is in the scratch already where there is no EXR.
    let frame = if scratch.image.is_some() { p.gbuffer.pixel_count() as u64 * 3 } else { 0 };
    let images = image_bytes(&p.gbuffer, job.exr.is_some()).saturating_sub(frame);
    fits(job, &p.gbuffer, pass_bytes(gpu, &p.gbuffer, sp.precision(), &scratch) + images)?;
    let shading = Instant::now();
    let mut pass = gpu.upload_into(sp, &p.scene, &p.gbuffer, scratch.output)?;
    pass.dispatch()?;
    let (q, tag) = out.png(job, p.scene.convention)?;
    enum Read {
        Png(image::RgbImage),
        Radiance(Radiance),
    }
    let read = match (&job.exr, out.png16) {
        (None, false) => Read::Png(match scratch.image {
            Some(bytes) => pass.readback_rgb8_into(&p.gbuffer, q, bytes)?,
            None => pass.readback_rgb8(&p.gbuffer, q)?,
        }),
        _ => Read::Radiance(pass.readback(&p.gbuffer)?),
    };
    let t = &pass.timing;
    if t.nonfinite > 0 {
        return Err(crate::error::Error::NonFinitePixels {
            scene: job.scene.clone(),
            nonfinite: t.nonfinite,
            covered: p.gbuffer.covered_count(),
            precision: sp.precision_name(),
        });
    }
    s.confine_ms = sp.user_code().next().map(|_| t.confine_ms);
    s.compile_ms = Some(t.compile_ms);
    s.spirv_from_cache = t.spirv_from_cache;
    s.binaries_from_cache = t.binaries_from_cache;
    s.pipeline_ms = Some(t.pipeline_ms);
    s.upload_ms = Some(t.upload_ms);
    s.pass_ms = t.gpu_ms;
    s.readback_ms = Some(t.readback_ms);
    s.models = t.models.clone();
    let info = gpu.ctx.info();
    let facts = crate::imageio::facts::Facts {
        precision: sp.precision_name().to_string(),
        device: format!("{} ({})", info.name, info.device_type),
        driver: info.driver.clone(),
        models: t.models.iter().map(|m| m.to_string()).collect(),
        // (ready_ms is the time from the scene's load until shading began.)
        render_ms: s.ready_ms + ms(shading),
    };
    s.write_ms = match read {
        Read::Png(img) => {
            let t = Instant::now();
            let mut batch = crate::base::fsutil::Batch::new();
            crate::imageio::png::save_png_text_in(&mut batch, &job.png, &img, tag, &crate::imageio::facts::text(&p.scene, &facts))?;
            batch.commit().map_err(|e| crate::error::Error::io(&job.png, e))?;
            ms(t)
        }
        Read::Radiance(r) => write(job, p, &r, out, &facts)?,
    };
    Ok(())
}
