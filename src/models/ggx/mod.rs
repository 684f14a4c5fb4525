//! GGX: Walter et al. 2007 with the GGX distribution, as BRDF Explorer's walter.brdf defines it:
//! f = kd/pi + ks D G F / (4 <N,L><N,V>), 0 where <N,L> < 0 or <N,V> < 0, with
//! D = alpha^2 / (pi (<N,H>^2 (alpha^2 - 1) + 1)^2), G = G1(<N,L>) G1(<N,V>),
//! G1(c) = 2 / (1 + sqrt(1 + alpha^2 (1 - c^2) / c^2)) and F the full dielectric Fresnel term
//! (1 when `fresnel` is off). Written in forms equal to the file's in exact arithmetic that stay
//! accurate and finite where the file's are not (see the comments).
use super::geometry::{Geometry, Half};
use super::registry::{Body, Builtin, Derive, Kind, MAX_COLOR, Model, Param, Reference, Role, Stress, cast};
use glam::DVec3;
use std::f64::consts::PI;

pub mod multiscatter;
mod reference;
pub mod sample;

const WEIGHT: &str = "radiance must stay finite in f32";

pub static MODEL: Model = Model {
    name: "ggx",
    id: "ggx",
    role: Role::Brdf,
    summary: "Walter et al. 2007 with GGX (BRDF Explorer's walter.brdf): kd/pi + ks D G F / (4 <N,L><N,V>)",
    params: &[
        Param::new("kd", Kind::Range, 0.0, MAX_COLOR, WEIGHT, "diffuse weight (the file's Kd)").or(&[0.0]),
        Param::new("ks", Kind::Range, 0.0, MAX_COLOR, WEIGHT, "specular weight (the file's Ks)").or(&[0.1]),
        Param::new("alpha", Kind::Range, 1e-4, 100.0, "alpha^2 / pi must stay finite in f32 and above its smallest normal", "GGX width (the file's alphaG)").or(&[0.1]),
        Param::new("ior", Kind::Shape, 1.001, 100.0, "the dielectric Fresnel term needs ior > 1", "index of refraction of the Fresnel term").or(&[2.0]),
        Param::flag("fresnel", "the full dielectric Fresnel term (the file's useFresnel); off: F = 1"),
        Param::flag("multiscatter", "Kulla-Conty 2017 multiple-scattering compensation of the specular lobe (docs/energy.md)"),
    ],
    body: Body::Builtin(Builtin {
        glsl: ("ggx.glsl", include_str!("ggx.glsl")),
        function: "ggx",
        twin: |v, _, g| get_radiance(cast(v), g),
        // kd/pi, ks, alpha^2, alpha^2/pi, ior^2 - 1, fresnel, multiscatter, its scale, the
        // table's row and weight at alpha: the parameter-only terms folded once.
        derive: Some(Derive {
            kinds: &[Kind::Range, Kind::Range, Kind::Range, Kind::Range, Kind::Shape, Kind::Bool, Kind::Bool, Kind::Range, Kind::Shape, Kind::Range],
            map: gpu_values,
        }),
        pixel: None,
        sampler: Some(sample::SAMPLER),
        region: Some(multiscatter::region),
        kinks: None,
    }),
    frame: false,
    guards: &[],
    stress: &[Stress {
        id: "ggx",
        base: &[("kd", &[0.3]), ("ks", &[0.5]), ("alpha", &[0.3]), ("ior", &[1.5]), ("fresnel", &[1.0])],
        cases: &[
            ("default", &[]),
            ("alpha=0.0001", &[("alpha", &[1e-4])]),
            ("alpha=0.01", &[("alpha", &[1e-2])]),
            ("alpha=1", &[("alpha", &[1.0])]),
            ("alpha=100", &[("alpha", &[100.0])]),
            ("fresnel=false", &[("fresnel", &[0.0])]),
            ("multiscatter", &[("multiscatter", &[1.0])]),
            ("multiscatter alpha=0.01", &[("multiscatter", &[1.0]), ("alpha", &[1e-2])]),
            ("multiscatter alpha=1", &[("multiscatter", &[1.0]), ("alpha", &[1.0])]),
            ("ior=1.001", &[("ior", &[1.001])]),
            ("ior=100", &[("ior", &[100.0])]),
            ("kd=ks=0", &[("kd", &[0.0]), ("ks", &[0.0])]),
            ("kd=ks=1e6", &[("kd", &[1e6]), ("ks", &[1e6])]),
        ],
        scale_keys: &["kd", "ks"],
        energy: &[
            &[("fresnel", &[0.0])],
            &[("kd", &[0.0]), ("ks", &[1.0]), ("alpha", &[0.1]), ("fresnel", &[0.0])],
            &[("kd", &[0.0]), ("ks", &[1.0]), ("alpha", &[0.5]), ("fresnel", &[0.0]), ("multiscatter", &[1.0])],
        ],
        bounds: (2e-6, 5e-2),
    }],
    reference: Some(Reference {
        file: "walter.brdf",
        names: &[("kd", "Kd"), ("ks", "Ks"), ("alpha", "alphaG"), ("ior", "ior"), ("fresnel", "useFresnel")],
        formula: |v, d| reference::walter(cast(v), d),
    }),
};

/// The packed values, typed (declaration order); `fresnel` and `multiscatter` are 0 or 1.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Ggx {
    pub kd: f64,
    pub ks: f64,
    pub alpha: f64,
    pub ior: f64,
    pub fresnel: f64,
    pub multiscatter: f64,
}

impl Ggx {
    pub fn instance(self) -> super::Instance {
        super::registry::typed(&MODEL, self)
    }
}

fn gpu_values(v: &[f64]) -> Vec<f64> {
    let p: &Ggx = cast(v);
    let a2 = p.alpha * p.alpha;
    let (scale, row, fy) = multiscatter::folded(p);
    vec![p.kd / PI, p.ks, a2, a2 / PI, ior2m1(p.ior), p.fresnel, p.multiscatter, scale, row, fy]
}

/// ior^2 - 1 without the rounding of ior^2 (ior - 1 is exact near 1).
fn ior2m1(ior: f64) -> f64 {
    (ior - 1.0) * (ior + 1.0)
}

/// The dielectric Fresnel term of the file, c = <V,H> >= 0 (g > c since ior > 1), with the
/// file's g - c written as (ior^2 - 1) / (g + c) (g^2 - c^2 = ior^2 - 1): the subtraction
/// cancels as ior -> 1 (in f32 1.2e-4 of F at ior 1.001, the lowest accepted).
pub fn fresnel(c: f64, ior: f64) -> f64 {
    let e = ior2m1(ior);
    let g = (e + c * c).sqrt();
    let gmc = e / (g + c);
    let (a, b) = (gmc / (g + c), (c * (g + c) - 1.0) / (c * gmc + 1.0));
    0.5 * a * a * (1.0 + b * b)
}

/// G1(c) / (2c) = 1 / (c + sqrt(c^2 + alpha^2 (1 - c^2))): the file's smithG_GGX(c) / c
/// multiplied out, finite at c = 0 (where the file's G / (4 <N,L><N,V>) is 0/0).
pub fn smith_over_cos(c: f64, a2: f64) -> f64 {
    1.0 / (c + (c * c + a2 * (1.0 - c * c)).sqrt())
}

pub fn get_radiance(p: &Ggx, g: &Geometry) -> DVec3 {
    let (nl, nv) = (g.nl, g.nv);
    let Some(Half { nh, s2, vh, .. }) = g.upper_half() else { return DVec3::ZERO };
    let a2 = p.alpha * p.alpha;
    // <N,H>^2 (a2 - 1) + 1 = |N x H|^2 + <N,H>^2 a2: no cancellation as <N,H> -> 1. It is 0
    // only where H is (L = -V on the horizon: NORMALIZE_MIN_LEN fired), and D is 0 there.
    let t = s2 + nh * nh * a2;
    let d = if t > 0.0 { a2 / (PI * t * t) } else { 0.0 };
    let f = if p.fresnel != 0.0 { fresnel(vh, p.ior) } else { 1.0 };
    let mut spec = p.ks * d * f * smith_over_cos(nl, a2) * smith_over_cos(nv, a2);
    if p.multiscatter != 0.0 {
        spec += multiscatter::lobe(p, nl, nv);
    }
    DVec3::splat(p.kd / PI + spec)
}
