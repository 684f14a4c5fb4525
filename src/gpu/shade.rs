//! The shading pass on the device: upload the covered pixels of a G-buffer, run the scene's
//! specialised compute shader, read the radiance back. Also the point evaluations of one BRDF.
use super::{run, Buffer, BufferRange, ComputePipeline, ContextOptions, Dispatch, GpuContext, GpuError, ShaderCompiler};
use crate::gbuffer::{GBuffer, Texel};
use crate::output::Radiance;
use crate::scene::{Brdf, Scene};
use crate::shadergen::{self, Precision, ShaderPlan, GLSL_SOURCES};
use glam::DVec3;
use std::time::Instant;

/// Invocations per workgroup (specialisation constant 0).
pub const LOCAL_SIZE: u32 = 64;

/// Where the time of one GPU render went, in milliseconds.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct GpuTiming {
    pub compile_ms: f64,
    pub spirv_from_cache: bool,
    pub pipeline_ms: f64,
    pub upload_ms: f64,
    /// The dispatches alone, from timestamp queries (None where the queue has none).
    pub gpu_ms: Option<f64>,
    /// Submit to fence signalled, seen from the host.
    pub dispatch_wall_ms: f64,
    pub readback_ms: f64,
    pub chunks: usize,
    pub invocations: usize,
}

/// A Vulkan device with its shader compiler: create once, render many.
pub struct GpuShader {
    pub ctx: GpuContext,
    compiler: ShaderCompiler,
}

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// A pass ready to dispatch: pipeline, uploaded inputs, output buffers.
pub struct PreparedPass<'s> {
    shader: &'s GpuShader,
    pipeline: ComputePipeline,
    params: Buffer,
    chunks: Vec<(Buffer, Buffer, u32)>,
    precision: Precision,
    pub timing: GpuTiming,
}

impl GpuShader {
    pub fn new(opts: &ContextOptions) -> Result<GpuShader, GpuError> {
        Self::with_cache(opts, ShaderCompiler::default_cache_dir())
    }

    pub fn with_cache(opts: &ContextOptions, cache: Option<std::path::PathBuf>) -> Result<GpuShader, GpuError> {
        let ctx = GpuContext::new(opts)?;
        let compiler = ShaderCompiler::new(GLSL_SOURCES, cache)?;
        Ok(GpuShader { ctx, compiler })
    }

    pub fn supports(&self, p: Precision) -> bool {
        let i = self.ctx.info();
        match p {
            Precision::F16 => i.supports_f16,
            Precision::F32 => true,
            Precision::F64 => i.supports_f64,
        }
    }

    fn require(&self, p: Precision) -> Result<(), GpuError> {
        if self.supports(p) {
            return Ok(());
        }
        let feature = match p {
            Precision::F16 => "shaderFloat16 (--precision f16)",
            _ => "shaderFloat64 (--precision f64)",
        };
        Err(GpuError::MissingFeature {
            feature: feature.into(),
            device: self.ctx.info().name.clone(),
        })
    }

    /// Fails on any message the validation layer collected (only when validation is on).
    pub fn check_validation(&self) -> Result<(), GpuError> {
        let messages = self.ctx.take_validation_messages();
        if messages.is_empty() {
            Ok(())
        } else {
            Err(GpuError::Validation { messages })
        }
    }

    fn pipeline(&self, name: &str, plan: &ShaderPlan, timing: &mut GpuTiming) -> Result<ComputePipeline, GpuError> {
        let compiled = self.compiler.compile_source(name, &plan.source, &[])?;
        timing.compile_ms = compiled.compile_ms;
        timing.spirv_from_cache = compiled.from_cache;
        let t = Instant::now();
        let pipeline = ComputePipeline::new(&self.ctx, &compiled.spirv, 3, 4, &[(0, LOCAL_SIZE)])?;
        timing.pipeline_ms = ms(t);
        Ok(pipeline)
    }

    fn params_buffer(&self, plan: &ShaderPlan, precision: Precision) -> Result<Buffer, GpuError> {
        let mut b = Buffer::new(&self.ctx, (plan.params.len().max(1) * precision.param_bytes()) as u64, "params")?;
        if precision == Precision::F64 {
            b.write(&plan.params)?;
        } else {
            b.write(&plan.params.iter().map(|&x| x as f32).collect::<Vec<f32>>())?;
        }
        Ok(b)
    }

    /// Largest item count per dispatch: every bound range within maxStorageBufferRange, the
    /// workgroup count within its limit, a whole number of workgroups.
    fn chunk_items(&self, in_bytes: usize, out_bytes: usize) -> usize {
        let i = self.ctx.info();
        let by_range = i.max_storage_buffer_range as usize / in_bytes.max(out_bytes);
        let by_groups = i.max_compute_workgroup_count[0] as usize * LOCAL_SIZE as usize;
        let n = by_range.min(by_groups);
        (n / LOCAL_SIZE as usize * LOCAL_SIZE as usize).max(LOCAL_SIZE as usize)
    }

    /// Uploads items (one `in_bytes` record each) in chunks, with an output buffer per chunk.
    fn upload<T: bytemuck::Pod>(&self, items: &[T], per_item: usize, precision: Precision) -> Result<Vec<(Buffer, Buffer, u32)>, GpuError> {
        let in_bytes = std::mem::size_of::<T>() * per_item;
        let step = self.chunk_items(in_bytes, precision.output_bytes());
        let mut chunks = Vec::new();
        for part in items.chunks(step * per_item) {
            let count = part.len() / per_item;
            let mut input = Buffer::new(&self.ctx, (part.len() * std::mem::size_of::<T>()) as u64, "input")?;
            input.write(part)?;
            let output = Buffer::new(&self.ctx, (count * precision.output_bytes()) as u64, "radiance")?;
            chunks.push((input, output, count as u32));
        }
        Ok(chunks)
    }

    /// Compiles (or loads) the scene's shader and uploads the covered pixels of `gb`.
    pub fn prepare(&self, scene: &Scene, gb: &GBuffer, precision: Precision) -> Result<PreparedPass<'_>, GpuError> {
        self.require(precision)?;
        let mut timing = GpuTiming::default();
        let plan = shadergen::generate(scene, precision);
        let pipeline = self.pipeline("shade.comp", &plan, &mut timing)?;
        let t = Instant::now();
        let params = self.params_buffer(&plan, precision)?;
        // Compaction: only covered pixels travel and get an invocation.
        let covered: Vec<Texel> = gb.texels.iter().filter(|t| t.covered()).copied().collect();
        let chunks = self.upload(&covered, 1, precision)?;
        timing.upload_ms = ms(t);
        timing.chunks = chunks.len();
        timing.invocations = covered.len();
        Ok(PreparedPass { shader: self, pipeline, params, chunks, precision, timing })
    }

    /// Shades `gb` on the device: prepare, one dispatch, read back.
    pub fn render(&self, scene: &Scene, gb: &GBuffer, precision: Precision) -> Result<(Radiance, GpuTiming), GpuError> {
        let mut pass = self.prepare(scene, gb, precision)?;
        pass.dispatch()?;
        let radiance = pass.readback(gb)?;
        Ok((radiance, pass.timing))
    }

    /// getRadiance of `brdf` at each (V, L, N), on the device. The directions are rounded to
    /// f32 on the way; the values actually used are returned beside the results so that a
    /// reference can be computed from exactly the same inputs.
    pub fn eval_brdf(&self, brdf: &Brdf, samples: &[[DVec3; 3]], precision: Precision) -> Result<Vec<DVec3>, GpuError> {
        self.require(precision)?;
        if samples.is_empty() {
            return Ok(Vec::new());
        }
        let mut timing = GpuTiming::default();
        let plan = shadergen::generate_brdf_eval(brdf, precision);
        let pipeline = self.pipeline("eval.comp", &plan, &mut timing)?;
        let params = self.params_buffer(&plan, precision)?;
        let packed: Vec<[f32; 4]> = samples
            .iter()
            .flat_map(|s| s.map(|d| [d.x as f32, d.y as f32, d.z as f32, 0.0]))
            .collect();
        let chunks = self.upload(&packed, 3, precision)?;
        let mut pass = PreparedPass { shader: self, pipeline, params, chunks, precision, timing };
        pass.dispatch()?;
        pass.read_all()
    }
}

impl PreparedPass<'_> {
    /// One dispatch per chunk in one submission; returns the timestamp time in ms.
    pub fn dispatch(&mut self) -> Result<Option<f64>, GpuError> {
        let dispatches: Vec<Dispatch> = self
            .chunks
            .iter()
            .map(|(input, output, count)| Dispatch {
                bindings: vec![
                    BufferRange::whole(input).read_only(),
                    BufferRange::whole(&self.params).read_only(),
                    BufferRange::whole(output),
                ],
                push: count.to_le_bytes().to_vec(),
                groups: [count.div_ceil(LOCAL_SIZE), 1, 1],
            })
            .collect();
        if dispatches.is_empty() {
            self.timing.gpu_ms = Some(0.0);
            return Ok(Some(0.0));
        }
        let t = run(&self.shader.ctx, &self.pipeline, &dispatches)?;
        self.timing.gpu_ms = t.gpu_ns.map(|ns| ns * 1e-6);
        self.timing.dispatch_wall_ms = t.submit_wait_ns * 1e-6;
        self.shader.check_validation()?;
        Ok(self.timing.gpu_ms)
    }

    /// All outputs in item order, as f64.
    fn read_all(&mut self) -> Result<Vec<DVec3>, GpuError> {
        let t = Instant::now();
        let mut out = Vec::with_capacity(self.timing.invocations);
        for (_, output, count) in &self.chunks {
            let n = *count as usize;
            if self.precision == Precision::F64 {
                out.extend(output.read::<[f64; 4]>(n)?.into_iter().map(|v| DVec3::new(v[0], v[1], v[2])));
            } else {
                out.extend(output.read::<[f32; 4]>(n)?.into_iter().map(|v| DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64)));
            }
        }
        self.timing.readback_ms = ms(t);
        Ok(out)
    }

    /// The radiance image: outputs scattered back to their pixels, background zero.
    pub fn readback(&mut self, gb: &GBuffer) -> Result<Radiance, GpuError> {
        let values = self.read_all()?;
        let t = Instant::now();
        let mut img = Radiance::zero(gb.width, gb.height);
        let covered = gb.texels.iter().enumerate().filter(|(_, t)| t.covered()).map(|(i, _)| i);
        for (i, v) in covered.zip(values) {
            img.pixels[i] = v;
        }
        self.timing.readback_ms += ms(t);
        Ok(img)
    }
}
