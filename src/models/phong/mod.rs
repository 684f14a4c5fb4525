//! Phong reflectance model (sheet task 2), per light:
//! I = rA*IA + rD*IC*max(0,<L,N>) + rS*IC*max(0,<R,V>)^m, R = 2<L,N>N - L,
//! the specular term only where <L,N> > 0, and x^0 = 1 (lavapipe's pow(0,0) is 0).
use super::geometry::{Geometry, Lit};
use super::registry::{Body, Builtin, Cases, Derive, Kind, Model, Param, Role, Stress, cast};
use glam::DVec3;

const SHININESS: Cases = &[
    ("default", &[]),
    ("shininess=0", &[("shininess", &[0.0])]),
    ("shininess=1", &[("shininess", &[1.0])]),
    ("shininess=100", &[("shininess", &[100.0])]),
    ("shininess=10000", &[("shininess", &[1e4])]),
    ("light=0", &[("light", &[0.0])]),
    ("light=1e6", &[("light", &[1e6])]),
];

pub static MODEL: Model = Model {
    name: "phong",
    id: "phong",
    role: Role::Shading,
    summary: "sheet task 2: ambient IA + diffuse IC <L,N> + specular IC max(0,<R,V>)^shininess",
    params: &[
        Param::color("ambient", "[r, g, b]"),
        Param::color("diffuse", "[r, g, b]"),
        Param::color("specular", "[r, g, b]"),
        Param::new("shininess", Kind::Shape, 1e-3, 1e4, "f16 overflows at 65504; smaller values round to 0 in f16 and f32 exponents", "a number >= 0").or_zero(),
    ],
    body: Body::Builtin(Builtin {
        glsl: ("phong.glsl", include_str!("phong.glsl")),
        function: "phong_radiance",
        twin: |v, lit, g| radiance(cast(v), lit, g),
        // The shininess as a small integer where it is one: the shader multiplies instead of pow.
        derive: Some(Derive { kinds: &[Kind::Color, Kind::Color, Kind::Color, Kind::Shape, Kind::Int], map: int_shininess }),
        pixel: None,
        sampler: None,
        region: None,
        kinks: None,
    }),
    frame: false,
    guards: &[],
    stress: &[Stress {
        id: "phong",
        base: &[("ambient", &[0.4; 3]), ("diffuse", &[0.6, 0.2, 0.2]), ("specular", &[0.7; 3]), ("shininess", &[2.0])],
        cases: SHININESS,
        scale_keys: &[],
        energy: &[],
        bounds: (1e-6, 5e-3),
    }],
    reference: None,
};

/// The packed values, typed (declaration order).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Phong {
    pub ambient: DVec3,
    pub diffuse: DVec3,
    pub specular: DVec3,
    pub shininess: f64,
}

impl Phong {
    pub fn instance(self) -> super::Instance {
        super::registry::typed(&MODEL, self)
    }
}

/// The declared values and the shininess as an integer up to 16 (-1 otherwise): the seed's
/// m = 2 becomes rv * rv.
fn int_shininess(v: &[f64]) -> Vec<f64> {
    let s = v[9];
    let int = if s.fract() == 0.0 && (0.0..=16.0).contains(&s) { s } else { -1.0 };
    let mut out = v.to_vec();
    out.push(int);
    out
}

pub fn radiance(m: &Phong, lit: &Lit, g: &Geometry) -> DVec3 {
    let ln = g.nl;
    let mut out = m.ambient * lit.ambient;
    if ln > 0.0 {
        let r = 2.0 * ln * g.n - g.l;
        let rv = r.dot(g.v).max(0.0);
        let spec = if m.shininess == 0.0 { 1.0 } else { rv.powf(m.shininess) };
        out += m.diffuse * lit.color * ln + m.specular * lit.color * spec;
    }
    out
}
