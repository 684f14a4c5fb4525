//! A scene's compiled shader, as the pass keeps it between G-buffers.
use super::shadergen::{PassOptions, Precision, ShaderPlan};
use super::timing::GpuTiming;
use crate::vk::{Buffer, BufferRange, ComputePipeline};

/// A scene's compiled shader: its pipelines (one per material) and constants, everything a
/// pass needs before it sees a G-buffer. Made once, it shades any number of G-buffers of the
/// scene (other sizes, other frames) without compiling again.
pub struct ScenePipelines {
    pub(super) plan: ShaderPlan,
    pub(super) pipelines: Vec<ComputePipeline>,
    pub(super) params: Buffer,
    pub(super) precision: Precision,
    /// Compile and pipeline-creation times, the models compiled in.
    pub timing: GpuTiming,
}

impl ScenePipelines {
    /// A dispatch's bindings: input, params, output, and the params again as the uniform
    /// buffer where the shader reads its values there.
    pub(super) fn bindings<'a>(&'a self, input: &'a Buffer, output: &'a Buffer) -> Vec<BufferRange<'a>> {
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
