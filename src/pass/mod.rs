//! The shading pass: the per-scene compute shader generated from the models (`shadergen`) and
//! its execution on a Vulkan device (`shade`: compile, pipelines, upload, dispatch, readback),
//! built on the generic compute infrastructure in `vk`.
pub mod math_check;
pub mod math_check_f32;
pub mod shade;
pub mod shadergen;

pub use shade::{GpuShader, GpuTiming, PreparedPass, ScenePipelines};
