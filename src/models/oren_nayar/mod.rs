//! Oren-Nayar (sheet task 5): A = 1 - 0.5 s2/(s2+0.33), B = 0.45 s2/(s2+0.09),
//! getRadiance = albedo * (A + B * max(0, cos(phi_i - phi_o)) * sin(alpha) * tan(beta)),
//! alpha = max(theta_i, theta_o), beta = min(...). No angle is computed: sines are cross-product
//! lengths, the cosine of a difference comes from the product formula.
use super::geometry::Geometry;
use super::guards::fired;
use super::registry::{Body, Builtin, Cases, Derive, Guard, Kind, Model, Param, Pixel, Role, Stress, cast};
use glam::DVec3;

pub static ON_TAN_EPS: Guard = Guard {
    name: "ON_TAN_EPS",
    value: 1e-4,
    why: "the sheet's own tan(beta) = sin(beta)/(cos(beta) + 1e-4) (a constant of the formula, not a cut).",
    fires: false,
};

pub static ON_PROJ_MIN: Guard = Guard {
    name: "ON_PROJ_MIN",
    value: 1.0 / (1u64 << 13) as f64, // 1.22e-4
    why: "Oren-Nayar azimuth: a tangent-plane projection of L or V shorter than this has no azimuth; the cosine term is 0.",
    fires: true,
};

const CASES: Cases = &[
    ("default", &[]),
    ("sigma2=0", &[("sigma2", &[0.0])]),
    ("sigma2=1", &[("sigma2", &[1.0])]),
    ("sigma2=100", &[("sigma2", &[100.0])]),
    ("albedo=0", &[("albedo", &[0.0; 3])]),
    ("albedo=1e6", &[("albedo", &[1e6; 3])]),
];

pub static MODEL: Model = Model {
    name: "oren-nayar",
    id: "oren-nayar",
    role: Role::Brdf,
    summary: "sheet task 5: albedo (A + B max(0, cos phi) sin alpha tan beta); phi read as the sheet writes it (polar) or as Oren and Nayar mean it (azimuth)",
    params: &[
        Param::color("albedo", "[r, g, b]"),
        Param::new("sigma2", Kind::Shape, 0.0, 1e4, "f16 carries it: its range ends at 65504", "the sheet's sigma^2, a number >= 0"),
        Param::choice("phi", PHI, "the sheet's cos(theta_i - theta_o), or the azimuth difference"),
    ],
    body: Body::Builtin(Builtin {
        glsl: ("oren_nayar.glsl", include_str!("oren_nayar.glsl")),
        function: "oren_nayar",
        twin: |v, _, g| get_radiance(cast(v), g),
        // albedo, A, B, phi: the parameter-only terms folded once.
        derive: Some(Derive { kinds: &[Kind::Color, Kind::Shape, Kind::Shape, Kind::Enum(PHI)], map: gpu_values }),
        // V's tangent-plane projection and sine: once per pixel, not once per light.
        pixel: Some(Pixel { ty: "OrenNayarPixel", function: "oren_nayar_pixel" }),
        // The cosine lobe, for both phi readings (the diffuse shape; phi does not move it).
        sampler: Some(super::sample::COSINE),
        region: None,
        kinks: None,
    }),
    frame: false,
    guards: &[&ON_TAN_EPS, &ON_PROJ_MIN],
    stress: &[
        Stress { id: "oren-nayar", base: &[("albedo", &[0.7; 3]), ("sigma2", &[0.1]), ("phi", &[0.0])], cases: CASES, scale_keys: &["albedo"], energy: &[], bounds: (1e-6, 6e-3) },
        Stress { id: "oren-nayar-azimuth", base: &[("albedo", &[0.7; 3]), ("sigma2", &[0.1]), ("phi", &[1.0])], cases: CASES, scale_keys: &["albedo"], energy: &[&[("sigma2", &[1.0])]], bounds: (1e-6, 4e-3) },
    ],
    reference: None,
};

const PHI: &[&str] = &["polar", "azimuth"];

/// A = 1 - 0.5 s2/(s2+0.33) and B = 0.45 s2/(s2+0.09).
fn ab(s2: f64) -> (f64, f64) {
    (1.0 - 0.5 * s2 / (s2 + 0.33), 0.45 * s2 / (s2 + 0.09))
}

fn gpu_values(v: &[f64]) -> Vec<f64> {
    let p: &OrenNayar = cast(v);
    let (a, b) = ab(p.sigma2);
    vec![p.albedo.x, p.albedo.y, p.albedo.z, a, b, p.phi]
}

/// The values of `phi`.
pub const POLAR: f64 = 0.0;
pub const AZIMUTH: f64 = 1.0;

/// The packed values, typed (declaration order); `phi` is POLAR or AZIMUTH.
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct OrenNayar {
    pub albedo: DVec3,
    pub sigma2: f64,
    pub phi: f64,
}

impl OrenNayar {
    pub fn instance(self) -> super::Instance {
        super::registry::typed(&MODEL, self)
    }
}

pub fn get_radiance(p: &OrenNayar, g: &Geometry) -> DVec3 {
    let (v, l, n) = (g.v, g.l, g.n);
    let (a, b) = ab(p.sigma2);
    let ci = g.nl;
    let co = g.nv.max(0.0);
    // Sines as |a x n|: sqrt(1 - c^2) loses all accuracy as c -> 1 (V near N). A view
    // below the horizon counts as grazing (co = 0, so = 1).
    let si = l.cross(n).length();
    let so = if g.nv > 0.0 { v.cross(n).length() } else { 1.0 };
    // The larger angle has the smaller cosine.
    let (sin_alpha, cos_beta, sin_beta) = if ci <= co { (si, co, so) } else { (so, ci, si) };
    let tan_beta = sin_beta / (cos_beta + ON_TAN_EPS.value);
    let cos_phi = if p.phi == POLAR {
        ci * co + si * so
    } else {
        let lp = l - ci * n;
        let vp = v - g.nv * n;
        let (ll, lv) = (lp.length(), vp.length());
        if ll < ON_PROJ_MIN.value || lv < ON_PROJ_MIN.value {
            fired(&ON_PROJ_MIN);
            0.0
        } else {
            lp.dot(vp) / (ll * lv)
        }
    };
    p.albedo * (a + b * cos_phi.max(0.0) * sin_alpha * tan_beta)
}
