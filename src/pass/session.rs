//! The device session of the shading pass: a Vulkan device with its shader compiler, the
//! precisions it runs, its validation messages, and the f32 math its passes use. The other
//! concerns of `GpuShader` are in `compile`, `upload`, `dispatch`, `readback` and `eval`.
use super::compile::ScenePipelines;
use super::eval::EvalKey;
use super::shadergen::{self, glsl_sources, Precision};
use crate::vk::{Buffer, ContextOptions, GpuContext, GpuError, ShaderCompiler};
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

/// A Vulkan device with its shader compiler: create once, render many.
pub struct GpuShader {
    pub ctx: GpuContext,
    pub(super) compiler: ShaderCompiler,
    /// Input and output buffers of finished passes, for the next pass of the same size (a
    /// sweep, the frames of a benchmark): fresh device memory is paid in page faults on
    /// lavapipe. Bounded by upload::POOL_BYTES.
    pub(super) pool: std::sync::Mutex<Vec<Buffer>>,
    /// Pipelines of recent point evaluations, by their plan (source, values, precision): the
    /// explorer's views evaluate one BRDF many times (every lobe, every albedo angle), and
    /// each would otherwise build the same pipeline again. At most eval::EVAL_CACHE entries.
    pub(super) eval_cache: std::sync::Mutex<Vec<(EvalKey, std::sync::Arc<ScenePipelines>)>>,
    /// The f32 functions BRDF Explorer files call in every pass and evaluation of this shader
    /// (`--f32-math`; `set_f32_math`): true for the driver's.
    f32_driver_math: std::sync::atomic::AtomicBool,
}

pub(super) fn ms(t: Instant) -> f64 {
    t.elapsed().as_secs_f64() * 1e3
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
}
