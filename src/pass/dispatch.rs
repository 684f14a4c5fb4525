//! A pass ready to run, and its dispatch: one submission per material pipeline, one dispatch
//! per chunk, each submission within the time its units of work allow.
use super::pipelines::ScenePipelines;
use super::session::{GpuShader, LOCAL_SIZE};
use super::shadergen::{PassOptions, Precision};
use super::timing::GpuTiming;
use crate::imageio::radiance::Radiance;
use crate::scene::gbuffer::GBuffer;
use crate::scene::Scene;
use crate::vk::{run_within, Buffer, Dispatch, GpuError};

/// A pass's pipelines: its own, or a scene's shared ones.
pub(super) enum Pipelines<'s> {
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
pub(super) struct Group {
    pub(super) pipeline: usize,
    /// (input, output, item count) per dispatch.
    pub(super) chunks: Vec<(Buffer, Buffer, u32)>,
}

/// A pass ready to dispatch: pipelines, uploaded inputs, output buffers.
pub struct PreparedPass<'s> {
    pub(super) shader: &'s GpuShader,
    pub(super) sp: Pipelines<'s>,
    pub(super) groups: Vec<Group>,
    /// The G-buffer's texels, read in place through their device address, where the chunks'
    /// inputs are index lists into them (per-material bins; `upload_pass`).
    pub(super) texels: Option<Buffer>,
    /// Index into the G-buffer's covered texels of each output, in output order (groups, then
    /// chunks, concatenated); u32::MAX for background outputs (compaction off).
    pub(super) order: Vec<u32>,
    /// Units of work per item (lights x terms), for the submissions' time limit.
    pub(super) per_item: u64,
    pub timing: GpuTiming,
}

impl GpuShader {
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
}

#[cfg(test)]
mod unit {
    use super::*;
    use crate::vk::{ContextOptions, Validation};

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
}
