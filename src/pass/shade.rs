//! The shading pass on the device: upload the covered pixels of a G-buffer, run the scene's
//! specialised compute shader, read the radiance back. Also the point evaluations of one BRDF.
use crate::base::alloc::PageVec;
use crate::imageio::radiance::{Quantize, Radiance};
use crate::pass::shadergen::{self, glsl_sources, EvalTarget, PassOptions, Precision, ShaderPlan};
use crate::scene::gbuffer::{GBuffer, Texel};
use crate::scene::{Brdf, Scene};
use crate::vk::pipeline::Specialization;
use crate::vk::{run, run_within, Buffer, BufferRange, ComputePipeline, ContextOptions, Dispatch, GpuContext, GpuError, ShaderCompiler};
use glam::DVec3;
use rayon::prelude::*;
use std::time::Instant;

/// Invocations per workgroup (specialisation constant 0).
pub const LOCAL_SIZE: u32 = 64;

/// Where the time of one GPU render went, in milliseconds.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct GpuTiming {
    /// The confinement checks of the `.brdf` files' code (compile and SPIR-V check; 0 without
    /// user code).
    pub confine_ms: f64,
    pub compile_ms: f64,
    pub spirv_from_cache: bool,
    /// Every pipeline is a shader object made from a driver binary an earlier process kept.
    pub binaries_from_cache: bool,
    pub pipeline_ms: f64,
    pub upload_ms: f64,
    /// The dispatches alone, from timestamp queries (None where the queue has none).
    pub gpu_ms: Option<f64>,
    /// Submit to fence signalled, seen from the host.
    pub dispatch_wall_ms: f64,
    pub readback_ms: f64,
    pub chunks: usize,
    /// The input buffer is the G-buffer's own memory (host-memory import), not a copy.
    pub input_in_place: bool,
    pub invocations: usize,
    /// Outputs that were NaN or Inf when read back (the numeric contract says none).
    pub nonfinite: usize,
    /// The model files the specialised shader compiled in.
    pub models: Vec<&'static str>,
}

/// Host memory a render's pass and readback will write, allocated and prefaulted on the
/// rasterizer's side while the device is still starting: fresh memory page-faults on first
/// touch, and those faults would otherwise fall inside the pass and the readback.
pub struct FrameScratch {
    /// For the radiance outputs (imported as the output buffer where the device can).
    pub output: Option<PageVec<u8>>,
    /// The zeroed 8-bit RGB image, 3 bytes per pixel.
    pub image: Option<Vec<u8>>,
}

impl FrameScratch {
    /// The output only where `scene` uses one material (the outputs of several are binned into
    /// buffers of their own, and this memory would go unused); `image`: the PNG is quantized
    /// from the outputs (not via an EXR's radiance).
    pub fn new(gb: &GBuffer, scene: &Scene, precision: Precision, image: bool) -> Result<FrameScratch, GpuError> {
        let output = shadergen::used_materials(scene).len() == 1;
        let n = gb.covered_count() * precision.output_bytes();
        let output = output
            .then(|| PageVec::try_prefaulted(n).ok_or_else(|| GpuError::OutOfHostMemory { what: "the radiance outputs".into(), bytes: n }))
            .transpose()?;
        let image = image
            .then(|| {
                let mut bytes = Self::image_bytes(gb)?;
                crate::base::alloc::prefault_zeroed(&mut bytes);
                Ok::<_, GpuError>(bytes)
            })
            .transpose()?;
        Ok(FrameScratch { output, image })
    }

    fn image_bytes(gb: &GBuffer) -> Result<Vec<u8>, GpuError> {
        let n = gb.pixel_count() * 3;
        crate::base::alloc::try_zeroed_vec(n)
            .ok_or_else(|| GpuError::OutOfHostMemory { what: format!("the {}x{} image", gb.width, gb.height), bytes: n })
    }
}

/// A Vulkan device with its shader compiler: create once, render many.
pub struct GpuShader {
    pub ctx: GpuContext,
    compiler: ShaderCompiler,
    /// Input and output buffers of finished passes, for the next pass of the same size (a
    /// sweep, the frames of a benchmark): fresh device memory is paid in page faults on
    /// lavapipe, about a third of an upload's time. Bounded by POOL_BYTES.
    pool: std::sync::Mutex<Vec<Buffer>>,
    /// Pipelines of recent point evaluations, by their plan (source, values, precision): the
    /// explorer's views evaluate one BRDF many times (every lobe, every albedo angle), and
    /// each would otherwise build the same pipeline again. At most EVAL_CACHE entries.
    eval_cache: std::sync::Mutex<Vec<(EvalKey, std::sync::Arc<ScenePipelines>)>>,
    /// The f32 functions BRDF Explorer files call in every pass and evaluation of this shader
    /// (`--f32-math`; `set_f32_math`): true for the driver's.
    f32_driver_math: std::sync::atomic::AtomicBool,
}

/// What makes two point-evaluation pipelines the same.
#[derive(PartialEq)]
struct EvalKey {
    source: String,
    params: Vec<u64>,
    spec_params: Vec<usize>,
    precision: Precision,
}

const EVAL_CACHE: usize = 16;

/// The most bytes the buffer pool keeps.
const POOL_BYTES: u64 = 1 << 30;

fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
}

/// A scene's compiled shader: its pipelines (one per material) and constants, everything a
/// pass needs before it sees a G-buffer. Made once, it shades any number of G-buffers of the
/// scene (other sizes, other frames) without compiling again.
pub struct ScenePipelines {
    plan: ShaderPlan,
    pipelines: Vec<ComputePipeline>,
    params: Buffer,
    precision: Precision,
    /// Compile and pipeline-creation times, the models compiled in.
    pub timing: GpuTiming,
}

impl ScenePipelines {
    /// A dispatch's bindings: input, params, output, and the params again as the uniform
    /// buffer where the shader reads its values there.
    fn bindings<'a>(&'a self, input: &'a Buffer, output: &'a Buffer) -> Vec<BufferRange<'a>> {
        let mut b = vec![BufferRange::whole(input).read_only(), BufferRange::whole(&self.params).read_only(), BufferRange::whole(output)];
        if self.plan.values_uniform {
            b.push(BufferRange::new(&self.params, 0, self.plan.uniform_bytes(self.precision)).uniform());
        }
        b
    }

    pub fn precision(&self) -> Precision {
        self.precision
    }

    /// "f16", "f32" or "f64".
    pub fn precision_name(&self) -> &'static str {
        self.precision.name()
    }

    /// The options the pipelines were generated with, as this device runs them.
    pub fn options(&self) -> &PassOptions {
        &self.plan.options
    }

    /// Where the `.brdf` files' code the pipelines carry comes from (`file:line`).
    pub fn user_code(&self) -> impl Iterator<Item = &str> {
        self.plan.user_code.iter().map(|u| u.origin.as_str())
    }
}

/// A pass's pipelines: its own, or a scene's shared ones.
enum Pipelines<'s> {
    Owned(Box<ScenePipelines>),
    Borrowed(&'s ScenePipelines),
    /// From the point-evaluation cache (`GpuShader::eval_pipelines`).
    Shared(std::sync::Arc<ScenePipelines>),
}

impl std::ops::Deref for Pipelines<'_> {
    type Target = ScenePipelines;
    fn deref(&self) -> &ScenePipelines {
        match self {
            Pipelines::Owned(p) => p,
            Pipelines::Borrowed(p) => p,
            Pipelines::Shared(p) => p,
        }
    }
}

/// One pipeline (an index into the scene's) and the chunks of items it shades.
struct Group {
    pipeline: usize,
    /// (input, output, item count) per dispatch.
    chunks: Vec<(Buffer, Buffer, u32)>,
}

/// A pass ready to dispatch: pipelines, uploaded inputs, output buffers.
pub struct PreparedPass<'s> {
    shader: &'s GpuShader,
    sp: Pipelines<'s>,
    groups: Vec<Group>,
    /// The G-buffer's texels, read in place through their device address, where the chunks'
    /// inputs are index lists into them (per-material bins; `upload_pass`).
    texels: Option<Buffer>,
    /// Index into the G-buffer's covered texels of each output, in output order (groups, then
    /// chunks, concatenated); u32::MAX for background outputs (compaction off).
    order: Vec<u32>,
    /// Units of work per item (lights x terms), for the submissions' time limit.
    per_item: u64,
    pub timing: GpuTiming,
}

/// Lights x terms of the costliest used material of `scene`: a shaded pixel's units of work
/// (a user's term weighs `USER_TERM_UNITS`).
fn units_per_pixel(scene: &Scene) -> u64 {
    let terms = shadergen::used_materials(scene).iter().map(|&m| terms(&scene.materials[m].shading)).max().unwrap_or(1);
    scene.lights.len().max(1) as u64 * terms
}

fn terms(s: &crate::models::Shading) -> u64 {
    let w = |i: &crate::models::Instance| if i.model.snippet.is_some() { crate::vk::timeout::USER_TERM_UNITS } else { 1 };
    s.instances().iter().map(w).sum::<u64>().max(1)
}

impl GpuShader {
    pub fn new(opts: &ContextOptions) -> Result<GpuShader, GpuError> {
        Self::with_cache(opts, crate::base::cache::default_dir())
    }

    pub fn with_cache(opts: &ContextOptions, cache: Option<std::path::PathBuf>) -> Result<GpuShader, GpuError> {
        let ctx = GpuContext::new(opts)?;
        let compiler = ShaderCompiler::new(glsl_sources(), cache)?;
        Ok(GpuShader { ctx, compiler, pool: Default::default(), eval_cache: Default::default(), f32_driver_math: Default::default() })
    }

    pub fn supports(&self, p: Precision) -> bool {
        let i = self.ctx.info();
        match p {
            Precision::F16 => i.supports_f16,
            Precision::F32 => true,
            Precision::F64 => i.supports_f64,
        }
    }

    pub(crate) fn compiler(&self) -> &ShaderCompiler {
        &self.compiler
    }

    pub(crate) fn require(&self, p: Precision) -> Result<(), GpuError> {
        if self.supports(p) {
            return Ok(());
        }
        let feature = match p {
            Precision::F16 => "shaderFloat16 (--precision f16)",
            _ => "shaderFloat64 (--precision f64)",
        };
        Err(GpuError::MissingFeature { feature: feature.into(), device: self.ctx.info().name.clone() })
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

    /// One SPIR-V module, one pipeline per material (specialisation constant 1), the scene's
    /// constants as specialisation constants from SPEC_PARAM_BASE on.
    fn pipelines(
        &self,
        name: &str,
        plan: &ShaderPlan,
        precision: Precision,
        timing: &mut GpuTiming,
    ) -> Result<Vec<ComputePipeline>, GpuError> {
        let t = Instant::now();
        self.confine(plan)?;
        timing.confine_ms = ms(t);
        let compiled = self.compiler.compile_source(name, &plan.source, &[])?;
        timing.compile_ms = compiled.compile_ms;
        timing.spirv_from_cache = compiled.from_cache;
        let t = Instant::now();
        let constants = plan.spec_params.iter().fold(Specialization::new(), |s, &i| {
            let id = shadergen::SPEC_PARAM_BASE + i as u32;
            match precision {
                Precision::F64 => s.f64(id, plan.params[i]),
                _ => s.f32(id, plan.params[i] as f32),
            }
        });
        let build = |spirv: &[u32]| {
            plan.materials
                .iter()
                .map(|&m| {
                    let spec = Specialization::new().u32(0, LOCAL_SIZE).u32(1, m as u32).extend(&constants);
                    ComputePipeline::with_uniforms(&self.ctx, spirv, 3, plan.values_uniform as u32, plan.push_bytes(), spec)
                })
                .collect::<Result<Vec<_>, _>>()
        };
        let pipelines = match build(&compiled.spirv) {
            Ok(p) => p,
            // A cached module the driver refuses is discarded and compiled afresh; if the fresh
            // one fails too, the cache was not the cause and the error says which file it was.
            Err(e) if compiled.from_cache => {
                let file = self.compiler.evict(name, &plan.source, &[]);
                let fresh = self.compiler.compile_source(name, &plan.source, &[])?;
                timing.spirv_from_cache = false;
                build(&fresh.spirv).map_err(|again| match file {
                    Some(f) => GpuError::Usage {
                        detail: format!(
                            "{again} (the cached module {} was discarded and recompiled first; the first error was: {e})",
                            f.display()
                        ),
                    },
                    None => again,
                })?
            }
            Err(e) => return Err(e),
        };
        timing.pipeline_ms = ms(t);
        timing.binaries_from_cache = !pipelines.is_empty() && pipelines.iter().all(ComputePipeline::from_kept_binary);
        Ok(pipelines)
    }

    /// Compiles each `.brdf` file's confinement module (cached like any shader) and refuses the
    /// plan unless its SPIR-V only computes (explorer::confine).
    fn confine(&self, plan: &ShaderPlan) -> Result<(), GpuError> {
        for u in &plan.user_code {
            // glslang writes the entry's name into the `#line` it puts after an #include (the
            // f32 and f64 libraries): a quote or newline in a file name would break it.
            let origin: String = u.origin.chars().map(|c| if c.is_ascii_graphic() && c != '"' && c != '\\' { c } else { '_' }).collect();
            let entry = format!("{origin} (confinement check)");
            let compiled = self.compiler.compile_unoptimized(&entry, &u.check)?;
            crate::models::brdf_file::confine::check(&compiled.spirv, &u.params)
                .map_err(|message| GpuError::Confined { origin: u.origin.clone(), message })?;
        }
        Ok(())
    }

    /// The parameter values in the working precision, padded to the uniform binding's whole
    /// vec4s.
    fn params_buffer(&self, plan: &ShaderPlan, precision: Precision) -> Result<Buffer, GpuError> {
        let bytes = (plan.params.len().max(1) * precision.param_bytes()) as u64;
        let mut b = Buffer::new(&self.ctx, bytes.max(plan.uniform_bytes(precision)), "params")?;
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
    fn upload_items<T: bytemuck::Pod>(
        &self,
        items: &[T],
        per_item: usize,
        precision: Precision,
    ) -> Result<Vec<(Buffer, Buffer, u32)>, GpuError> {
        self.upload_with(items.len() / per_item, per_item, precision, |k, dst: &mut [T]| {
            dst.copy_from_slice(&items[k * per_item..k * per_item + dst.len()])
        })
    }

    /// Uploads `count` items of `per_item` records each, chunked; `fill(first, dst)` writes
    /// the records of items `first..` straight into a chunk's mapped memory.
    fn upload_with<T: bytemuck::Pod>(
        &self,
        count: usize,
        per_item: usize,
        precision: Precision,
        fill: impl Fn(usize, &mut [T]),
    ) -> Result<Vec<(Buffer, Buffer, u32)>, GpuError> {
        let in_bytes = std::mem::size_of::<T>() * per_item;
        let step = self.chunk_items(in_bytes, precision.output_bytes());
        let mut chunks = Vec::new();
        let mut first = 0;
        while first < count {
            let n = step.min(count - first);
            let mut input = self.buffer((n * in_bytes) as u64, "input")?;
            input.fill_with(|dst: &mut [T]| fill(first, dst))?;
            let output = self.buffer((n * precision.output_bytes()) as u64, "radiance")?;
            chunks.push((input, output, n as u32));
            first += n;
        }
        Ok(chunks)
    }

    /// The G-buffer's texels as the input buffer itself (host-memory import: no copy into fresh
    /// device memory, whose first touch page-faults every page), with its output buffer; None
    /// where the device cannot import them or they need more than one chunk.
    /// `scratch`: host memory for the output (prefaulted beside the device's start-up), used
    /// where it is large enough.
    fn import_texels(
        &self,
        gb: &GBuffer,
        precision: Precision,
        scratch: Option<PageVec<u8>>,
    ) -> Result<Option<(Buffer, Buffer, u32)>, GpuError> {
        let n = gb.texels.len();
        if n > self.chunk_items(std::mem::size_of::<Texel>(), precision.output_bytes()) {
            return Ok(None);
        }
        let Some(input) = self.texels_in_place(gb)? else { return Ok(None) };
        let out_bytes = (n * precision.output_bytes()) as u64;
        let output = match scratch.filter(|m| m.len() as u64 >= out_bytes) {
            Some(mem) => match Buffer::import_owned(&self.ctx, mem, out_bytes, "radiance")? {
                Ok(b) => b,
                Err(_) => self.buffer(out_bytes, "radiance")?,
            },
            None => self.buffer(out_bytes, "radiance")?,
        };
        Ok(Some((input, output, n as u32)))
    }

    /// The G-buffer's texels as a buffer of their own memory (host-memory import); None where
    /// the device cannot import them.
    fn texels_in_place(&self, gb: &GBuffer) -> Result<Option<Buffer>, GpuError> {
        if gb.texels.is_empty() {
            return Ok(None);
        }
        // SAFETY: the PreparedPass that holds the buffer borrows `gb` (upload's signature), so
        // the texels outlive it unchanged; the shader's Texels block is readonly.
        let used = std::mem::size_of_val(&gb.texels[..]) as u64;
        unsafe { Buffer::import_host(&self.ctx, gb.texels.page_bytes(), used, "input") }
    }

    /// A buffer of exactly `size` bytes: a pooled one where there is one, else a new one.
    fn buffer(&self, size: u64, label: &str) -> Result<Buffer, GpuError> {
        let mut pool = self.pool.lock().unwrap_or_else(|p| p.into_inner());
        match pool.iter().position(|b| b.size() == size && b.label() == label) {
            Some(i) => Ok(pool.swap_remove(i)),
            None => Buffer::new(&self.ctx, size, label),
        }
    }

    /// Keeps `buffers` for later passes, dropping the oldest beyond POOL_BYTES.
    fn recycle(&self, buffers: impl IntoIterator<Item = Buffer>) {
        let mut pool = self.pool.lock().unwrap_or_else(|p| p.into_inner());
        // Imported buffers are views of G-buffers that are gone after the pass.
        pool.extend(buffers.into_iter().filter(|b| !b.is_imported()));
        while pool.iter().map(Buffer::size).sum::<u64>() > POOL_BYTES {
            pool.remove(0);
        }
    }

    /// Compiles (or loads) the scene's shader and uploads the covered pixels of `gb`.
    pub fn prepare<'a>(&'a self, scene: &Scene, gb: &'a GBuffer, precision: Precision) -> Result<PreparedPass<'a>, GpuError> {
        self.prepare_with(scene, gb, precision, &PassOptions::default())
    }

    /// `prepare` with some of the savings switched off (benchmarks measure each).
    pub fn prepare_with<'a>(
        &'a self,
        scene: &Scene,
        gb: &'a GBuffer,
        precision: Precision,
        options: &PassOptions,
    ) -> Result<PreparedPass<'a>, GpuError> {
        let sp = self.compile_scene(scene, precision, options)?;
        self.upload_pass(Pipelines::Owned(Box::new(sp)), scene, gb, None)
    }

    /// The scene's shader (SPIR-V from the cache where it can) and its pipelines, for
    /// `upload`.
    pub fn compile_scene(&self, scene: &Scene, precision: Precision, options: &PassOptions) -> Result<ScenePipelines, GpuError> {
        self.compile_plan(shadergen::generate_with(scene, precision, &self.device_options(options)), precision)
    }

    /// The f32 functions BRDF Explorer files call from now on in this shader's passes and
    /// evaluations (compiled plans keep theirs).
    pub fn set_f32_math(&self, math: shadergen::F32Math) {
        self.f32_driver_math.store(math == shadergen::F32Math::Driver, std::sync::atomic::Ordering::Relaxed);
    }

    /// The driver's functions where the device has no shaderFloat64: the accurate library
    /// computes in double.
    pub fn f32_math(&self) -> shadergen::F32Math {
        if self.f32_driver_math.load(std::sync::atomic::Ordering::Relaxed) || !self.supports(Precision::F64) {
            shadergen::F32Math::Driver
        } else {
            shadergen::F32Math::Accurate
        }
    }

    /// `o` as this device runs it: values in a uniform buffer only where the driver can hand
    /// its binaries back (shader objects offered). There an edited value reuses the kept
    /// binary; elsewhere (lavapipe 22) every process compiles anyway, and specialization
    /// constants shade faster (lavapipe 22 read the uniform buffer ~40 % slower here). Texels
    /// and radiance through device addresses where they are fast (`fast_device_addresses`).
    fn device_options(&self, o: &PassOptions) -> PassOptions {
        let info = self.ctx.info();
        PassOptions {
            uniform_values: o.uniform_values && info.shader_objects_offered,
            device_addresses: o.device_addresses && info.fast_device_addresses(),
            f32_math: self.f32_math(),
            ..*o
        }
    }

    /// Options under which `scene`'s compiled code does not depend on its values (sweeps): the
    /// default pass where it reads every value from the uniform buffer on this device, else
    /// every value from the params storage buffer (Constants::Buffer, slower per pass).
    pub fn value_free_options(&self, scene: &Scene, precision: Precision) -> PassOptions {
        let o = self.device_options(&PassOptions::default());
        let plan = shadergen::generate_with(scene, precision, &o);
        if plan.values_uniform {
            o
        } else {
            PassOptions { constants: shadergen::Constants::Buffer, ..o }
        }
    }

    /// The pipelines of a generated plan (a scene's, or the copy-only roof of `bench`).
    pub fn compile_plan(&self, plan: ShaderPlan, precision: Precision) -> Result<ScenePipelines, GpuError> {
        self.require(precision)?;
        // Its buffers would have no addresses: the shader would read through a null pointer.
        if plan.options.device_addresses && !self.ctx.info().buffer_device_address {
            return Err(GpuError::MissingFeature {
                feature: "bufferDeviceAddress (a plan that reads its texels through device addresses; see GpuShader::device_options)"
                    .into(),
                device: self.ctx.info().name.clone(),
            });
        }
        let mut timing = GpuTiming { models: plan.models.clone(), ..GpuTiming::default() };
        let pipelines = self.pipelines("shade.comp", &plan, precision, &mut timing)?;
        let params = self.params_buffer(&plan, precision)?;
        Ok(ScenePipelines { plan, pipelines, params, precision, timing })
    }

    /// `sp` for `scene`, a scene of the same structure with other values: where the
    /// generated code and its specialization constants are unchanged (Constants::Buffer keeps
    /// every value out of the code), only the params buffer is rewritten; else recompiled.
    /// Returns whether the pipelines were kept.
    pub fn retarget(&self, sp: ScenePipelines, scene: &Scene) -> Result<(ScenePipelines, bool), GpuError> {
        let plan = shadergen::generate_with(scene, sp.precision, &sp.plan.options);
        let same = plan.source == sp.plan.source && plan.spec_params.iter().all(|&i| plan.params[i] == sp.plan.params[i]);
        if !same {
            let precision = sp.precision;
            return Ok((self.compile_plan(plan, precision)?, false));
        }
        let params = self.params_buffer(&plan, sp.precision)?;
        Ok((ScenePipelines { plan, params, ..sp }, true))
    }

    /// One empty dispatch per pipeline: lavapipe finishes compiling a pipeline (or loads it
    /// from Mesa's shader cache) on first use, so a caller can pay that beside other work
    /// (`render` does it while the rasterizer runs).
    pub fn warm_up(&self, sp: &ScenePipelines) -> Result<(), GpuError> {
        let input = Buffer::new(&self.ctx, 64, "warm-up input")?;
        let output = Buffer::new(&self.ctx, 64, "warm-up output")?;
        for pipeline in &sp.pipelines {
            let push = sp.plan.push(0, input.device_address(), output.device_address(), None);
            let d = [Dispatch { bindings: sp.bindings(&input, &output), push, groups: [1, 1, 1] }];
            run(&self.ctx, pipeline, &d)?;
        }
        self.check_validation()
    }

    /// Uploads the covered pixels of `gb` for the scene's compiled pipelines.
    /// The pass borrows `gb`: its input buffer may be the texels themselves.
    pub fn upload<'a>(&'a self, sp: &'a ScenePipelines, scene: &Scene, gb: &'a GBuffer) -> Result<PreparedPass<'a>, GpuError> {
        self.upload_pass(Pipelines::Borrowed(sp), scene, gb, None)
    }

    /// `upload`, the output written into `scratch` where it fits (`FrameScratch::output`).
    pub fn upload_into<'a>(
        &'a self,
        sp: &'a ScenePipelines,
        scene: &Scene,
        gb: &'a GBuffer,
        scratch: Option<PageVec<u8>>,
    ) -> Result<PreparedPass<'a>, GpuError> {
        self.upload_pass(Pipelines::Borrowed(sp), scene, gb, scratch)
    }

    fn upload_pass<'a>(
        &'a self,
        sp: Pipelines<'a>,
        scene: &Scene,
        gb: &'a GBuffer,
        mut scratch: Option<PageVec<u8>>,
    ) -> Result<PreparedPass<'a>, GpuError> {
        let (o, plan, precision) = (sp.plan.options, &sp.plan, sp.precision);
        let mut timing = sp.timing.clone();
        let t = Instant::now();
        // Compaction: only covered pixels travel and get an invocation, binned by material
        // when each material has its pipeline. Bins hold indices into `source`.
        let dense;
        let (source, bins): (&[Texel], Vec<Vec<u32>>) = if !o.compact {
            dense = gb.dense();
            (&dense, vec![(0..dense.len() as u32).collect()])
        } else if !o.material_pipelines || plan.materials.len() == 1 {
            (&gb.texels, vec![(0..gb.covered_count() as u32).collect()])
        } else {
            let mut bins = vec![Vec::new(); scene.materials.len()];
            for (k, t) in gb.texels.iter().enumerate() {
                bins[t.material as usize].push(k as u32);
            }
            (&gb.texels, plan.materials.iter().map(|&m| std::mem::take(&mut bins[m])).collect())
        };
        let mut groups = Vec::new();
        let mut order = Vec::new();
        // Several non-empty bins of one G-buffer, read through device addresses: the texels
        // stay where they are and each bin uploads its indices (4 bytes an item instead of a
        // 32-byte copy). A lone bin is the whole G-buffer in order and is imported below.
        let shared = o.device_addresses && bins.iter().filter(|b| !b.is_empty()).count() > 1;
        let texels = if shared { self.texels_in_place(gb)? } else { None };
        for (pipeline, bin) in bins.into_iter().enumerate() {
            if bin.is_empty() {
                continue;
            }
            // Gathered straight into the mapped input buffers, in parallel; a bin that is the
            // whole source in order is a plain copy.
            let identity = bin.len() == source.len();
            // The whole G-buffer in order: the texels themselves, where the device imports them.
            let imported = if identity && o.compact && !o.packed { self.import_texels(gb, precision, scratch.take())? } else { None };
            let chunks = if texels.is_some() {
                self.upload_with(bin.len(), 1, precision, |first, dst: &mut [u32]| dst.copy_from_slice(&bin[first..first + dst.len()]))?
            } else if o.packed {
                self.upload_with(bin.len(), 1, precision, |first, dst: &mut [[u32; 4]]| {
                    dst.par_iter_mut().zip(&bin[first..]).for_each(|(d, &i)| *d = pack_texel(&source[i as usize]));
                })?
            } else if let Some(chunk) = imported {
                timing.input_in_place = true;
                vec![chunk]
            } else if identity {
                self.upload_with(bin.len(), 1, precision, |first, dst: &mut [Texel]| {
                    let src = &source[first..first + dst.len()];
                    dst.par_chunks_mut(1 << 15).zip(src.par_chunks(1 << 15)).for_each(|(d, s)| d.copy_from_slice(s));
                })?
            } else {
                self.upload_with(bin.len(), 1, precision, |first, dst: &mut [Texel]| {
                    dst.par_iter_mut().zip(&bin[first..]).for_each(|(d, &i)| *d = source[i as usize]);
                })?
            };
            timing.chunks += chunks.len();
            order.extend_from_slice(&bin);
            groups.push(Group { pipeline, chunks });
        }
        if !o.compact {
            // Outputs of the whole frame: map pixel indices to covered texels (MAX: background).
            let mut k_of = vec![u32::MAX; gb.pixel_count()];
            gb.index.iter().enumerate().for_each(|(k, &i)| k_of[i as usize] = k as u32);
            order = k_of;
        }
        timing.upload_ms = ms(t);
        timing.invocations = order.len();
        timing.input_in_place |= texels.is_some();
        Ok(PreparedPass { shader: self, sp, groups, texels, order, per_item: units_per_pixel(scene), timing })
    }

    /// Shades `gb` on the device: prepare, one dispatch, read back.
    pub fn render(&self, scene: &Scene, gb: &GBuffer, precision: Precision) -> Result<(Radiance, GpuTiming), GpuError> {
        self.render_with(scene, gb, precision, &PassOptions::default())
    }

    pub fn render_with(
        &self,
        scene: &Scene,
        gb: &GBuffer,
        precision: Precision,
        options: &PassOptions,
    ) -> Result<(Radiance, GpuTiming), GpuError> {
        let mut pass = self.prepare_with(scene, gb, precision, options)?;
        pass.dispatch()?;
        let radiance = pass.readback(gb)?;
        Ok((radiance, std::mem::take(&mut pass.timing)))
    }

    /// Device bandwidth of a streaming copy (bytes read + written per second, in GB/s):
    /// 48 MiB in, 48 MiB out (within one storage range and one dispatch's workgroup count),
    /// median of `runs` timed dispatches after a warm-up.
    pub fn stream_bandwidth_gbps(&self, runs: usize) -> Result<f64, GpuError> {
        let compiled = self.compiler.compile("stream_copy.comp", &[])?;
        let pipeline = ComputePipeline::new(&self.ctx, &compiled.spirv, 2, 4, &[(0, LOCAL_SIZE)])?;
        let i = self.ctx.info();
        let max_groups = i.max_compute_workgroup_count[0] as u64 * LOCAL_SIZE as u64 * 16;
        let bytes = (48u64 << 20).min(i.max_storage_buffer_range).min(max_groups);
        let count = (bytes / 16) as u32;
        let mut src = Buffer::new(&self.ctx, bytes, "stream-src")?;
        src.write(&vec![1.0f32; (bytes / 4) as usize])?;
        let dst = Buffer::new(&self.ctx, bytes, "stream-dst")?;
        let d = [Dispatch {
            bindings: vec![BufferRange::whole(&src).read_only(), BufferRange::whole(&dst)],
            push: count.to_le_bytes().to_vec(),
            groups: [count.div_ceil(LOCAL_SIZE), 1, 1],
        }];
        run(&self.ctx, &pipeline, &d)?;
        let mut ns = Vec::new();
        for _ in 0..runs.max(1) {
            let t = run(&self.ctx, &pipeline, &d)?;
            ns.push(t.gpu_ns.unwrap_or(t.submit_wait_ns));
        }
        self.check_validation()?;
        ns.sort_by(f64::total_cmp);
        Ok(2.0 * bytes as f64 / ns[ns.len() / 2])
    }

    /// getRadiance of `brdf` at each (V, L, N, X, Y), on the device. The directions travel as
    /// f32 at f16 and f32 (a reference should be computed from the f32-rounded values), as f64
    /// at f64.
    pub fn eval_brdf(&self, brdf: &Brdf, samples: &[[DVec3; 5]], precision: Precision) -> Result<Vec<DVec3>, GpuError> {
        let r = self.eval_framed(&EvalTarget::Brdf(brdf.clone()), samples, precision)?;
        Ok(r.into_iter().map(|(v, _)| v).collect())
    }

    /// `target` at each (V, L, N) sample (the tangent frame from N), with the FIRED_* bits of
    /// the guards that fired.
    pub fn eval_points(&self, target: &EvalTarget, samples: &[[DVec3; 3]], precision: Precision) -> Result<Vec<(DVec3, u32)>, GpuError> {
        let framed: Vec<[DVec3; 5]> = samples
            .iter()
            .map(|&[v, l, n]| {
                let (x, y) = crate::models::geometry::tangent_frame(n);
                [v, l, n, x, y]
            })
            .collect();
        self.eval_framed(target, &framed, precision)
    }

    /// `target` at each (V, L, N, X, Y) sample, with the FIRED_* bits of the guards that fired.
    pub fn eval_framed(&self, target: &EvalTarget, samples: &[[DVec3; 5]], precision: Precision) -> Result<Vec<(DVec3, u32)>, GpuError> {
        self.require(precision)?;
        if samples.is_empty() {
            return Ok(Vec::new());
        }
        let sp = self.eval_pipelines(shadergen::generate_eval_with(target, precision, self.f32_math()), precision)?;
        let per = shadergen::SAMPLE_VECS;
        let chunks = if precision == Precision::F64 {
            let packed: Vec<[f64; 4]> = samples.iter().flat_map(|s| s.map(|d| [d.x, d.y, d.z, 0.0])).collect();
            self.upload_items(&packed, per, precision)?
        } else {
            let packed: Vec<[f32; 4]> = samples.iter().flat_map(|s| s.map(|d| [d.x as f32, d.y as f32, d.z as f32, 0.0])).collect();
            self.upload_items(&packed, per, precision)?
        };
        let timing = GpuTiming { invocations: samples.len(), ..sp.timing.clone() };
        let groups = vec![Group { pipeline: 0, chunks }];
        let per_item = match target {
            EvalTarget::Brdf(b) => terms(&crate::models::Shading::Brdf { brdfs: vec![b.clone()] }),
            EvalTarget::Material { shading, .. } => terms(shading),
        };
        let mut pass = PreparedPass { shader: self, sp: Pipelines::Shared(sp), groups, texels: None, order: Vec::new(), per_item, timing };
        pass.dispatch()?;
        pass.read_all()
    }

    /// `plan`'s pipelines from the point-evaluation cache, built and kept there when absent.
    fn eval_pipelines(&self, plan: ShaderPlan, precision: Precision) -> Result<std::sync::Arc<ScenePipelines>, GpuError> {
        let key = EvalKey {
            source: plan.source.clone(),
            params: plan.params.iter().map(|v| v.to_bits()).collect(),
            spec_params: plan.spec_params.clone(),
            precision,
        };
        let cache = || self.eval_cache.lock().unwrap_or_else(|p| p.into_inner());
        if let Some((_, sp)) = cache().iter().find(|(k, _)| *k == key) {
            return Ok(sp.clone());
        }
        let sp = std::sync::Arc::new(self.compile_plan(plan, precision)?);
        let mut c = cache();
        if c.len() >= EVAL_CACHE {
            c.remove(0);
        }
        c.push((key, sp.clone()));
        Ok(sp)
    }
}

impl Drop for PreparedPass<'_> {
    fn drop(&mut self) {
        // Every dispatch waited for its fence: the GPU is done with these buffers.
        let buffers = std::mem::take(&mut self.groups).into_iter().flat_map(|g| g.chunks).flat_map(|(i, o, _)| [i, o]);
        self.shader.recycle(buffers);
    }
}

impl PreparedPass<'_> {
    /// One submission per pipeline (material), one dispatch per chunk; returns the summed
    /// timestamp time in ms.
    pub fn dispatch(&mut self) -> Result<Option<f64>, GpuError> {
        let mut gpu_ms = Some(0.0);
        let mut wall_ms = 0.0;
        for g in &self.groups {
            let dispatches: Vec<Dispatch> = g
                .chunks
                .iter()
                .map(|(input, output, count)| {
                    // A chunk's input is its texels, or its indices into the shared ones.
                    let (texels, index) = match &self.texels {
                        Some(t) => (t.device_address(), input.device_address()),
                        None => (input.device_address(), None),
                    };
                    Dispatch {
                        bindings: self.sp.bindings(input, output),
                        push: self.sp.plan.push(*count, texels, output.device_address(), index),
                        groups: [count.div_ceil(LOCAL_SIZE), 1, 1],
                    }
                })
                .collect();
            let units = g.chunks.iter().map(|c| c.2 as u64).sum::<u64>().saturating_mul(self.per_item);
            let limit = self.shader.ctx.wait_limit(units, &self.sp.user_code().map(String::from).collect::<Vec<_>>());
            let t = run_within(&self.shader.ctx, &self.sp.pipelines[g.pipeline], &dispatches, &limit)?;
            gpu_ms = gpu_ms.zip(t.gpu_ns).map(|(a, ns)| a + ns * 1e-6);
            wall_ms += t.submit_wait_ns * 1e-6;
        }
        self.timing.gpu_ms = gpu_ms;
        self.timing.dispatch_wall_ms = wall_ms;
        self.shader.check_validation()?;
        Ok(gpu_ms)
    }

    /// Every output in item order, read in place from the mapped buffers, as f64 with the w
    /// component (guard bits of point evaluations, 0 in the shading pass).
    fn for_each_output(&self, mut f: impl FnMut(DVec3, u32)) -> Result<(), GpuError> {
        for (_, output, _) in self.groups.iter().flat_map(|g| &g.chunks) {
            if self.sp.precision == Precision::F64 {
                output.with_contents(|src: &[[f64; 4]]| src.iter().for_each(|v| f(DVec3::new(v[0], v[1], v[2]), v[3] as u32)))?;
            } else {
                output.with_contents(|src: &[[f32; 4]]| {
                    src.iter().for_each(|v| f(DVec3::new(v[0] as f64, v[1] as f64, v[2] as f64), v[3] as u32))
                })?;
            }
        }
        Ok(())
    }

    /// The 8-bit image straight from the mapped outputs, background black, without an f64
    /// radiance frame in between (what `render` writes when no EXR is asked for; the same
    /// bytes as `readback` + `Radiance::to_rgb8`).
    pub fn readback_rgb8(&mut self, gb: &GBuffer, q: Quantize) -> Result<image::RgbImage, GpuError> {
        let bytes = FrameScratch::image_bytes(gb)?;
        self.readback_rgb8_into(gb, q, bytes)
    }

    /// `readback_rgb8` into `bytes`: zeroed, 3 per pixel of the frame (FrameScratch::image).
    pub fn readback_rgb8_into(&mut self, gb: &GBuffer, q: Quantize, mut bytes: Vec<u8>) -> Result<image::RgbImage, GpuError> {
        let t = Instant::now();
        if bytes.len() != gb.pixel_count() * 3 {
            return Err(crate::vk::error_usage(format!("an 8-bit image of {} bytes for a {}x{} frame", bytes.len(), gb.width, gb.height)));
        }
        let mut at = 0;
        for (_, output, count) in self.groups.iter().flat_map(|g| &g.chunks) {
            let order = &self.order[at..at + *count as usize];
            at += *count as usize;
            self.timing.nonfinite += if self.sp.precision == Precision::F64 {
                output.with_contents(|src: &[[f64; 4]]| {
                    quantize_chunk(&mut bytes, gb, order, src, |v| (q.apply3(v[0], v[1], v[2]), v[..3].iter().all(|c| c.is_finite())))
                })?
            } else {
                output.with_contents(|src: &[[f32; 4]]| {
                    quantize_chunk(&mut bytes, gb, order, src, |v| (q.apply3_f32([v[0], v[1], v[2]]), v[..3].iter().all(|c| c.is_finite())))
                })?
            };
        }
        self.timing.readback_ms = ms(t);
        Ok(image::RgbImage::from_raw(gb.width, gb.height, bytes).expect("3 bytes per pixel"))
    }

    /// Fills every output buffer with NaN before a dispatch, so that a test can tell from the
    /// outputs alone which ones the shader wrote (one invocation per output).
    pub fn poison_outputs(&mut self) -> Result<(), GpuError> {
        for g in &mut self.groups {
            for (_, output, _) in &mut g.chunks {
                output.fill_with(|w: &mut [u32]| w.fill(0x7fc0_0000))?;
            }
        }
        Ok(())
    }

    /// Every output as the device wrote it, in output order (with compaction off, one per
    /// pixel of the frame, background included), for tests that look past the readback.
    pub fn raw_outputs(&mut self) -> Result<Vec<DVec3>, GpuError> {
        Ok(self.read_all()?.into_iter().map(|(v, _)| v).collect())
    }

    fn read_all(&mut self) -> Result<Vec<(DVec3, u32)>, GpuError> {
        let t = Instant::now();
        let mut out = Vec::with_capacity(self.timing.invocations);
        self.for_each_output(|v, bits| out.push((v, bits)))?;
        self.timing.readback_ms = ms(t);
        Ok(out)
    }

    /// The radiance of the covered pixels: outputs scattered from the mapped buffers straight
    /// to their texels' places.
    pub fn readback(&mut self, gb: &GBuffer) -> Result<Radiance, GpuError> {
        let t = Instant::now();
        let mut img = Radiance::zeros_like(gb);
        let mut order = self.order.iter();
        let mut bad = 0;
        self.for_each_output(|v, _| {
            if let Some(&k) = order.next().filter(|&&k| k != u32::MAX) {
                bad += !v.is_finite() as usize;
                img.values[k as usize] = v;
            }
        })?;
        self.timing.nonfinite = bad;
        self.timing.readback_ms = ms(t);
        Ok(img)
    }
}

/// One chunk's outputs (`order`: the texel of each) into the 8-bit `frame`; `quantize` gives
/// an output's bytes and whether it was finite. Returns how many were NaN or Inf. Outputs in
/// texel order (one material, or one pipeline) are quantized straight into the frame in
/// parallel over bands of rows; others are quantized, then placed.
fn quantize_chunk<V: Sync>(
    frame: &mut [u8],
    gb: &GBuffer,
    order: &[u32],
    src: &[V],
    quantize: impl Fn(&V) -> ([u8; 3], bool) + Sync,
) -> usize {
    if let Some(first) = contiguous(order) {
        return quantize_into_frame(frame, gb.width as usize, &gb.index[first..first + order.len()], src, quantize);
    }
    let (quantized, bad) = quantize_outputs(src, quantize);
    let covered = order.iter().zip(&quantized).filter(|(&k, _)| k != u32::MAX);
    crate::imageio::radiance::place_rgb8(frame, covered.map(|(&k, c)| (gb.index[k as usize], c)));
    bad
}

/// The first texel of `order` where it is a run of consecutive texels (first, first + 1, ...).
fn contiguous(order: &[u32]) -> Option<usize> {
    let first = *order.first()?;
    (first != u32::MAX && order.iter().zip(first..).all(|(&o, k)| o == k)).then_some(first as usize)
}

/// Quantizes `src[k]` into pixel `pix[k]` of the 8-bit RGB `frame` (`pix` ascending, one per
/// output), in parallel over bands of rows; returns how many outputs were NaN or Inf.
fn quantize_into_frame<V: Sync>(
    frame: &mut [u8],
    w: usize,
    pix: &[u32],
    src: &[V],
    quantize: impl Fn(&V) -> ([u8; 3], bool) + Sync,
) -> usize {
    const ROWS: usize = 16;
    frame
        .par_chunks_mut(3 * w * ROWS)
        .enumerate()
        .map(|(c, band)| {
            let lo = c * w * ROWS;
            let hi = lo + band.len() / 3;
            let (a, b) = (pix.partition_point(|&i| (i as usize) < lo), pix.partition_point(|&i| (i as usize) < hi));
            let mut bad = 0;
            for (&i, v) in pix[a..b].iter().zip(&src[a..b]) {
                let (bytes, ok) = quantize(v);
                bad += !ok as usize;
                let o = 3 * (i as usize - lo);
                band[o..o + 3].copy_from_slice(&bytes);
            }
            bad
        })
        .sum()
}

/// Quantized RGB triples of device outputs, in parallel, and how many were not finite.
fn quantize_outputs<V: Sync>(src: &[V], quantize: impl Fn(&V) -> ([u8; 3], bool) + Sync) -> (Vec<[u8; 3]>, usize) {
    let out: Vec<([u8; 3], bool)> = src.par_iter().with_min_len(4096).map(&quantize).collect();
    let bad = out.iter().filter(|(_, ok)| !*ok).count();
    (out.into_iter().map(|(c, _)| c).collect(), bad)
}

/// Octahedral encoding of a direction in 2 x 16-bit unorm (Cigolle et al. 2014), with the
/// position as three f32: a 16-byte texel. A zero normal has no direction: it becomes +z.
/// Returned as bits: the normal word must not pass through an f32 value (NaN patterns).
pub fn pack_texel(t: &Texel) -> [u32; 4] {
    let n = glam::Vec3::from(t.normal);
    let l1 = n.x.abs() + n.y.abs() + n.z.abs();
    let n = if l1 > 0.0 { n / l1 } else { glam::Vec3::Z };
    let sign = |v: f32| if v >= 0.0 { 1.0 } else { -1.0 };
    let (x, y) = if n.z < 0.0 { ((1.0 - n.y.abs()) * sign(n.x), (1.0 - n.x.abs()) * sign(n.y)) } else { (n.x, n.y) };
    let q = |v: f32| ((v * 0.5 + 0.5).clamp(0.0, 1.0) * 65535.0).round() as u32;
    [t.position[0].to_bits(), t.position[1].to_bits(), t.position[2].to_bits(), q(x) | (q(y) << 16)]
}

#[cfg(test)]
mod unit {
    use super::*;
    use crate::vk::{ContextOptions, Validation};

    #[test]
    fn quantized_outputs_count_what_is_not_finite() {
        let src = [[0.5f32, 0.25, 1.0, 0.0], [f32::NAN, 0.0, 0.0, 0.0], [0.0, f32::INFINITY, 0.0, 0.0], [2.0, -1.0, 0.0, 0.0]];
        let (q, bad) = quantize_outputs(&src, |v| (Quantize::Round.apply3_f32([v[0], v[1], v[2]]), v[..3].iter().all(|c| c.is_finite())));
        assert_eq!(bad, 2);
        assert_eq!(q[0], [128, 64, 255]);
        assert_eq!(q[3], [255, 0, 0]);
    }

    #[test]
    fn shader_objects_shade_exactly_what_compute_pipelines_shade() {
        let open = |compute_pipelines| {
            let opts = ContextOptions { validation: Validation::Never, compute_pipelines, ..Default::default() };
            GpuShader::with_cache(&opts, None).unwrap()
        };
        let (objects, pipelines) = (open(false), open(true));
        if !objects.ctx.info().shader_objects {
            eprintln!("skipping: {} offers no VK_EXT_shader_object", objects.ctx.info().name);
            return;
        }
        for scene in ["cook-torrance", "oren-nayar", "principled", "two-lights"] {
            let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("assets/scenes/{scene}.toml"));
            let p = crate::scene::pipeline::prepare(&path).unwrap();
            for precision in Precision::ALL.into_iter().filter(|&pr| objects.supports(pr)) {
                let (a, _) = objects.render(&p.scene, &p.gbuffer, precision).unwrap();
                let (b, _) = pipelines.render(&p.scene, &p.gbuffer, precision).unwrap();
                assert!(a.values == b.values, "{scene} at {}: shader objects and pipelines differ", precision.name());
            }
        }
    }

    #[test]
    fn edited_values_keep_the_compiled_shader_where_values_are_uniform() {
        let shader = GpuShader::with_cache(&ContextOptions::default(), None).unwrap();
        let uniform = shader.ctx.info().shader_objects_offered;
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/two-lights.toml");
        let p = crate::scene::pipeline::prepare(&path).unwrap();
        let sp = shader.compile_scene(&p.scene, Precision::F32, &PassOptions::default()).unwrap();
        assert_eq!(sp.plan.values_uniform, uniform, "values in the uniform buffer exactly where binaries are kept");
        let mut moved = p.scene.clone();
        moved.lights[0].position += glam::DVec3::new(0.7, -0.3, 0.4);
        moved.lights[1].color *= 0.5;
        let (sp, kept) = shader.retarget(sp, &moved).unwrap();
        assert_eq!(kept, uniform, "a light edit recompiles only where values are constants");
        let mut pass = shader.upload(&sp, &moved, &p.gbuffer).unwrap();
        pass.dispatch().unwrap();
        let got = pass.readback(&p.gbuffer).unwrap();
        let m = crate::lab::compare::compare(
            &got,
            &crate::cpu::render(&moved, &p.gbuffer),
            &p.gbuffer,
            crate::imageio::radiance::Quantize::Round,
        );
        assert!(m.overall.max_rel_significant <= Precision::F32.pixel_bound(), "{:.3e}", m.overall.max_rel_significant);
        drop(pass);
        // A material value likewise; a structural change (another model) always recompiles.
        let text = std::fs::read_to_string(&path).unwrap();
        assert!(text.contains("roughness = 0.3\n"));
        let edited = crate::scene::Scene::parse(&text.replace("roughness = 0.3\n", "roughness = 0.35\n"), &path).unwrap();
        let (sp, kept) = shader.retarget(sp, &edited).unwrap();
        assert_eq!(kept, uniform, "a changed roughness");
        let mut other = edited.clone();
        other.materials[0].shading = moved.materials[0].shading.clone();
        if let crate::models::Shading::Brdf { brdfs } = &mut other.materials[0].shading {
            brdfs.pop();
        }
        let (_, kept) = shader.retarget(sp, &other).unwrap();
        assert!(!kept, "a BRDF fewer recompiles");
        shader.check_validation().unwrap();
    }

    #[test]
    fn a_cached_module_the_driver_refuses_is_discarded_and_recompiled() {
        let dir = crate::vk::tests::TempDir::new("evict");
        // The validation layer crashes on the header-only module below: keep it out.
        let opts = ContextOptions { validation: Validation::Never, ..Default::default() };
        let shader = GpuShader::with_cache(&opts, Some(dir.0.clone())).unwrap();
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/lambert.toml");
        let p = crate::scene::pipeline::prepare(&path).unwrap();
        let (first, t) = shader.render(&p.scene, &p.gbuffer, Precision::F32).unwrap();
        assert!(!t.spirv_from_cache);
        // Every entry replaced by a well-formed one (right key, right checksum) holding a module
        // the driver cannot use: a SPIR-V header and nothing else.
        let header: Vec<u8> = [crate::vk::compile::SPIRV_MAGIC, 0x0001_0300, 0, 1, 0].iter().flat_map(|w| w.to_le_bytes()).collect();
        let mut replaced = 0;
        for e in std::fs::read_dir(&dir.0).unwrap().flatten() {
            let name = e.file_name().to_string_lossy().into_owned();
            if let Some(key) = name.strip_suffix(".spv") {
                std::fs::write(e.path(), crate::vk::compile::encode_entry(key, &header)).unwrap();
                replaced += 1;
            }
        }
        assert!(replaced > 0);
        let (again, t) = shader.render(&p.scene, &p.gbuffer, Precision::F32).unwrap();
        assert!(!t.spirv_from_cache, "the refused module was recompiled");
        assert_eq!(again.values, first.values);
        let (_, t) = shader.render(&p.scene, &p.gbuffer, Precision::F32).unwrap();
        assert!(t.spirv_from_cache, "and the rewritten entry serves the next render");
    }
}
