//! Reusable Vulkan compute infrastructure: context (instance/device), host-visible buffers,
//! GLSL compilation with a SPIR-V disk cache, compute pipelines with specialization, and
//! timed dispatch. Nothing here knows about shading models; the shading pass builds on it.
//!
//! Typical use:
//! ```ignore
//! let ctx = GpuContext::new(&ContextOptions::default())?;
//! let sc = ShaderCompiler::new(SOURCES, shadelab::base::cache::default_dir())?;
//! let spv = sc.compile("shade.comp", &[("PRECISION".into(), "1".into())])?;
//! let pipe = ComputePipeline::new(&ctx, &spv.spirv, 2, 16, &[(0, 64)])?;
//! let timing = run(&ctx, &pipe, &[Dispatch { bindings, push, groups: [n / 64, 1, 1] }])?;
//! ```

pub mod compile;
pub mod context;
pub mod device;
pub mod dispatch;
pub mod error;
pub mod instance;
pub mod memory;
pub mod pipeline;
mod pipeline_cache;
mod shader_object;
pub mod specialization;
pub mod timeout;

pub use compile::{Compiled, ShaderCompiler, SourceTable};
pub use context::{ContextOptions, GpuContext, Validation};
pub use device::DeviceInfo;
pub use dispatch::{run, run_within, BufferRange, Dispatch, DispatchTiming};
pub(crate) use error::usage as error_usage;
pub use error::GpuError;
pub use instance::{lavapipe_icd, vulkan_env_lock, SYSTEM_LAVAPIPE_ICDS};
pub use memory::Buffer;
pub use pipeline::ComputePipeline;
pub use timeout::{abandoned, WaitLimit};

#[cfg(test)]
pub(crate) mod tests;
