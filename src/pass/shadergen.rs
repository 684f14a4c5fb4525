//! Per-scene specialisation of the shading compute shader: only the models and BRDF terms the
//! scene uses are included, the light count is a compile-time constant, and each material's
//! parameters are read at offsets fixed in the generated code. Parameter *values* live in a
//! buffer, so editing a colour or roughness reuses the cached SPIR-V.
//!
//! Its parts: `options` (what a pass may do), `plan` (a generated shader and its layouts),
//! `codegen` (the specialised generator), `generic` (the interpreting shader), `eval_gen`
//! (point evaluations, the copy-only roof), `sample_gen` (samplers' point evaluations),
//! `histogram_gen` (samplers' draws histogrammed on the device).
mod codegen;
mod eval_gen;
mod generic;
mod histogram_gen;
mod options;
mod plan;
mod sample_gen;

pub use crate::base::precision::Precision;
pub use crate::models::brdf_file::f32_math::F32Math;
pub use codegen::{generate, generate_with, used_materials};
pub use eval_gen::{generate_copy, generate_eval, generate_eval_constants, generate_eval_with, EvalTarget};
pub use histogram_gen::{generate_histogram, HISTOGRAM_BINDINGS, HISTOGRAM_HINTS, HISTOGRAM_LOCAL, HISTOGRAM_PER, HISTOGRAM_TABLE_BINDING};
pub use options::{
    bounded_cost, Constants, MathVariant, PassOptions, DEFAULT_UNROLLED_LIGHTS, MAX_CONSTANT_LIGHTS, MAX_MATERIAL_PIPELINES,
    MAX_SPECIALISED_TERMS, PLAIN_COS_MIN,
};
pub use plan::{ShaderPlan, UserCode, LIGHT_STRIDE, SAMPLE_VECS, SPEC_PARAM_BASE};
pub use sample_gen::{generate_sample, generate_sample_with, SampleOp, SAMPLER_TABLE_BINDING};

use crate::models::{reflectance, MODELS};
use std::sync::OnceLock;

/// The shared GLSL files, embedded so that the binary needs no source tree at run time.
const COMMON_GLSL: &[(&str, &str)] = &[
    ("prelude.glsl", include_str!("../../glsl/prelude.glsl")),
    ("math.glsl", include_str!("../../glsl/math.glsl")),
    ("math_f64.glsl", include_str!("../../glsl/math_f64.glsl")),
    ("math_f32.glsl", include_str!("../../glsl/math_f32.glsl")),
    ("guards.glsl", include_str!("../../glsl/guards.glsl")),
    ("geometry.glsl", include_str!("../../glsl/geometry.glsl")),
    ("generic.glsl", include_str!("../../glsl/generic.glsl")),
    ("main.glsl", include_str!("../../glsl/main.glsl")),
    ("eval_main.glsl", include_str!("../../glsl/eval_main.glsl")),
    ("sample_main.glsl", include_str!("../../glsl/sample_main.glsl")),
    ("histogram_main.glsl", include_str!("../../glsl/histogram_main.glsl")),
    ("stream_copy.comp", include_str!("../../glsl/stream_copy.comp")),
];

/// Every GLSL file the shaders may include: the shared ones, the reflectance renderer and each
/// model's own (from its declaration).
pub fn glsl_sources() -> &'static [(&'static str, &'static str)] {
    static ALL: OnceLock<Vec<(&'static str, &'static str)>> = OnceLock::new();
    ALL.get_or_init(|| {
        let mut v = COMMON_GLSL.to_vec();
        v.push(reflectance::GLSL);
        v.push(crate::models::measured::model::GLSL);
        v.push(crate::models::energy::GLSL);
        v.extend(MODELS.iter().filter_map(|m| m.builtin()).map(|b| b.glsl));
        // The samplers' files (the shared lobes once).
        for s in MODELS.iter().filter_map(|m| m.builtin()?.sampler) {
            if !v.iter().any(|f| f.0 == s.glsl.glsl.0) {
                v.push(s.glsl.glsl);
            }
        }
        // The generic samplers' (of `.brdf` files; the cosine one is the shared lobes').
        v.push(crate::models::tabulated::GLSL);
        v
    })
}
