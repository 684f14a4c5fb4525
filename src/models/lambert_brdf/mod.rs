//! Lambert BRDF (sheet task 3a): getRadiance = albedo.
use super::registry::{Body, Builtin, Model, Param, Role, Stress, cast};
use glam::DVec3;

pub static MODEL: Model = Model {
    name: "lambert",
    id: "lambert-brdf",
    role: Role::Brdf,
    summary: "sheet task 3a: albedo (not divided by pi: the sheet's convention)",
    params: &[Param::color("albedo", "[r, g, b]")],
    body: Body::Builtin(Builtin {
        glsl: ("lambert_brdf.glsl", include_str!("lambert_brdf.glsl")),
        function: "lambert_brdf",
        twin: |v, _, _| *cast::<DVec3>(v),
        derive: None,
        pixel: None,
        // The cosine lobe: the BRDF is constant, so the weight f cos / pdf is too.
        sampler: Some(super::sample::COSINE),
        region: None,
        kinks: None,
    }),
    frame: false,
    guards: &[],
    stress: &[Stress {
        id: "lambert-brdf",
        base: &[("albedo", &[0.7; 3])],
        cases: &[("default", &[]), ("albedo=0", &[("albedo", &[0.0; 3])]), ("albedo=1e6", &[("albedo", &[1e6; 3])])],
        scale_keys: &["albedo"],
        energy: &[],
        // The albedo is a colour: f32 in f16 mode too (see glsl/prelude.glsl).
        bounds: (1e-7, 1e-7),
    }],
    reference: None,
};

/// The BRDF with this albedo.
pub fn instance(albedo: DVec3) -> super::Instance {
    super::Instance::new(&MODEL, albedo.to_array().to_vec())
}
