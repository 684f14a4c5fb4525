//! Lambert renderer (sheet task 1): I = I_light * <L,N> * albedo where <L,N> > 0.
use super::geometry::{Geometry, Lit};
use super::registry::{Body, Builtin, Kind, MAX_COLOR, Model, Param, Role, Stress};
use glam::DVec3;

pub static MODEL: Model = Model {
    name: "lambert",
    id: "lambert",
    role: Role::Shading,
    summary: "sheet task 1: light colour <L,N> albedo where <L,N> > 0 (the scalar MATERIAL_ALBEDO)",
    params: &[Param::new("albedo", Kind::Range, 0.0, MAX_COLOR, "radiance must stay finite in f32", "a number, the sheet's MATERIAL_ALBEDO")],
    body: Body::Builtin(Builtin {
        glsl: ("lambert.glsl", include_str!("lambert.glsl")),
        function: "lambert_radiance",
        twin: |v, lit, g| radiance(v[0], lit, g),
        derive: None,
        pixel: None,
        sampler: None,
        region: None,
        kinks: None,
    }),
    frame: false,
    guards: &[],
    stress: &[Stress {
        id: "lambert",
        base: &[("albedo", &[0.7])],
        // `light` sets the light's colour (stress cases of renderers only).
        cases: &[
            ("default", &[]),
            ("albedo=0", &[("albedo", &[0.0])]),
            ("albedo=1e6", &[("albedo", &[1e6])]),
            ("light=0", &[("light", &[0.0])]),
            ("light=1e6", &[("light", &[1e6])]),
        ],
        scale_keys: &["albedo"],
        energy: &[],
        bounds: (2e-7, 1e-3),
    }],
    reference: None,
};

/// The renderer with the sheet's scalar albedo.
pub fn instance(albedo: f64) -> super::Instance {
    super::Instance::new(&MODEL, vec![albedo])
}

/// `albedo` is the sheet's scalar MATERIAL_ALBEDO; `g.ln` uses the convention's weight normal.
pub fn radiance(albedo: f64, lit: &Lit, g: &Geometry) -> DVec3 {
    if g.ln > 0.0 {
        lit.color * g.ln * albedo
    } else {
        DVec3::ZERO
    }
}
