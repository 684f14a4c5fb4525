//! Samplers' point evaluations on the device: one BRDF's GLSL sampler drawn at given (wo, u),
//! and its density at given (wo, wi), in the local frame N = +z (the f64 samplers' frame).
use super::dispatch::{Group, Pipelines, PreparedPass};
use super::session::GpuShader;
use super::shadergen::{self, Precision, SampleOp};
use super::timing::GpuTiming;
use crate::models::Instance;
use crate::vk::GpuError;
use glam::DVec3;

impl GpuShader {
    /// `brdf`'s sampler at each (wo, u): Some((wi, pdf)), None for a lost draw. The inputs
    /// travel as f32 at f32 (a twin should draw from the f32-rounded values), as f64 at f64;
    /// f16 is refused.
    pub fn sample_brdf(
        &self,
        brdf: &Instance,
        wo_and_u: &[(DVec3, [f64; 2])],
        precision: Precision,
    ) -> Result<Vec<Option<(DVec3, f64)>>, GpuError> {
        let inputs: Vec<[DVec3; 2]> = wo_and_u.iter().map(|&(wo, u)| [wo, DVec3::new(u[0], u[1], 0.0)]).collect();
        let out = self.sampler_pass(brdf, SampleOp::Sample, &inputs, precision)?;
        Ok(out.into_iter().map(|v| (v[3] >= 0.0).then(|| (DVec3::new(v[0], v[1], v[2]), v[3]))).collect())
    }

    /// The density of `brdf`'s sampler at each (wo, wi).
    pub fn pdf_brdf(&self, brdf: &Instance, pairs: &[(DVec3, DVec3)], precision: Precision) -> Result<Vec<f64>, GpuError> {
        let inputs: Vec<[DVec3; 2]> = pairs.iter().map(|&(wo, wi)| [wo, wi]).collect();
        Ok(self.sampler_pass(brdf, SampleOp::Pdf, &inputs, precision)?.into_iter().map(|v| v[0]).collect())
    }

    /// One dispatch of `brdf`'s sampler shader over `inputs` (two directions each, packed in
    /// the point evaluations' SAMPLE_VECS layout), the raw outputs read back.
    fn sampler_pass(&self, brdf: &Instance, op: SampleOp, inputs: &[[DVec3; 2]], precision: Precision) -> Result<Vec<[f64; 4]>, GpuError> {
        if precision == Precision::F16 {
            return Err(crate::vk::error_usage("the samplers run at f32 and f64, not f16"));
        }
        self.require(precision)?;
        let Some(plan) = shadergen::generate_sample(brdf, op, precision) else {
            return Err(crate::vk::error_usage(format!("{} has no sampler", brdf.model.name)));
        };
        if inputs.is_empty() {
            return Ok(Vec::new());
        }
        let sp = self.eval_pipelines(plan, precision)?;
        let per = shadergen::SAMPLE_VECS;
        let pad = per - 2;
        let chunks = if precision == Precision::F64 {
            let packed: Vec<[f64; 4]> =
                inputs.iter().flat_map(|s| s.iter().map(|d| [d.x, d.y, d.z, 0.0]).chain(std::iter::repeat_n([0.0; 4], pad))).collect();
            self.upload_items(&packed, per, precision)?
        } else {
            let f = |d: &DVec3| [d.x as f32, d.y as f32, d.z as f32, 0.0];
            let packed: Vec<[f32; 4]> = inputs.iter().flat_map(|s| s.iter().map(f).chain(std::iter::repeat_n([0.0; 4], pad))).collect();
            self.upload_items(&packed, per, precision)?
        };
        let timing = GpuTiming { invocations: inputs.len(), ..sp.timing.clone() };
        let groups = vec![Group { pipeline: 0, chunks }];
        let mut pass =
            PreparedPass { shader: self, sp: Pipelines::Shared(sp), groups, texels: None, order: Vec::new(), per_item: 1, timing };
        pass.dispatch()?;
        pass.read_all4()
    }
}
