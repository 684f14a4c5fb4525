//! A BRDF evaluated at (V, L) pairs in the frame at N = +z, wherever its reference values come
//! from: the f64 CPU twin, else the device.
use super::directions::frame;
use crate::base::precision::Precision;
use crate::cpu::Reference;
use crate::models::{Brdf, Geometry, Lit};
use crate::pass::GpuShader;
use crate::Result;
use glam::DVec3;
use rayon::prelude::*;

/// Evaluates a BRDF at (V, L) pairs with N = +z: the f64 CPU twin where the model has one,
/// else the device at f64 (f32 where the device has no f64).
pub struct Evaluator<'a> {
    pub gpu: Option<&'a GpuShader>,
}

impl Evaluator<'_> {
    pub fn eval(&self, b: &Brdf, pairs: &[(DVec3, DVec3)]) -> Result<Vec<DVec3>> {
        let (x, y, n) = frame();
        let Reference::Device(p) = self.reference(b) else {
            return Ok(pairs.par_iter().map(|&(v, l)| b.eval(&Lit::NONE, &Geometry::with_frame(v, l, n, x, y))).collect());
        };
        let gpu = self.gpu.ok_or_else(|| crate::Error::NoCpuTwin { scene: "explore".into(), model: b.model.summary.to_string() })?;
        let framed: Vec<[DVec3; 5]> = pairs.iter().map(|&(v, l)| [v, l, n, x, y]).collect();
        Ok(gpu.eval_brdf(b, &framed, p)?)
    }

    /// Where the reference values come from (`cpu::reference_for`): f64 where the device has
    /// it, else f32.
    fn reference(&self, b: &Brdf) -> Reference {
        crate::cpu::reference_for([b.model], self.gpu.is_some_and(|g| g.supports(Precision::F64)))
    }

    /// Where the reference values come from, for reports.
    pub fn source(&self, b: &Brdf) -> &'static str {
        self.reference(b).name()
    }
}
