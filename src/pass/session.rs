//! The device session of the shading pass: a Vulkan device with its shader compiler, the
//! precisions it runs, its validation messages, and the f32 math its passes use. The other
//! concerns of `GpuShader` are in `compile`, `upload`, `dispatch`, `readback` and `eval`.
use super::pipelines::ScenePipelines;
use super::shadergen::{self, glsl_sources, Precision};
use crate::vk::{Buffer, ContextOptions, GpuContext, GpuError, ShaderCompiler};

/// Invocations per workgroup (specialisation constant 0).
pub const LOCAL_SIZE: u32 = 64;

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

/// What makes two point-evaluation pipelines the same.
#[derive(PartialEq)]
pub(super) struct EvalKey {
    pub(super) source: String,
    pub(super) params: Vec<u64>,
    pub(super) spec_params: Vec<usize>,
    pub(super) precision: Precision,
}

pub(super) const EVAL_CACHE: usize = 16;
