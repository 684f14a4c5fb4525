//! Cook-Torrance (sheet task 4): getRadiance = albedo * F*D*G / (denominator * <V,N>) with
//! H = (L+V)/|L+V|, D = Beckmann, G = min(1, 2|NH||NV|/|VH|, 2|NH||NL|/|VH|),
//! F = r0 + (1-r0)(1-|<H,V>|)^5. The sheet's D, exp(-tan^2/m^2) / (4 m^2 cos^4), is pi/4 of
//! the normalised Beckmann, and its 1/<V,N> has no 1/<N,L>: the sheet's lobe is the textbook
//! one (`normalized`: albedo F D G / (4 <N,L><N,V>), normalised D) times pi <N,L> / denominator.
use super::geometry::{Geometry, Half};
use super::guards::{fired, safe_normalize};
use super::registry::{Body, Builtin, Derive, Guard, Kind, Model, Param, Pixel, Role, Stress, cast};
use glam::DVec3;
use std::f64::consts::PI;

pub mod multiscatter;
pub mod sample;

pub static CT_VN_MIN: Guard = Guard {
    name: "CT_VN_MIN",
    value: 1.0 / (1u64 << 20) as f64, // 9.54e-7
    why: "Cook-Torrance divides by <V,N>; where |<V,N>| is below this it divides by +-2^-20 (silhouettes, where interpolated normals turn away from the eye; about 120 pixels of the seed scene have <V,N> < 0 and keep the framework's sign).",
    fires: true,
};

pub static CT_EXPONENT_MAX: Guard = Guard {
    name: "CT_EXPONENT_MAX",
    value: 100.0,
    why: "Beckmann D = 0 where its exponent (1-NH^2)/(NH^2 m^2) exceeds 100: there exp underflows while 1/NH^4 overflows (0 * inf); the dropped D is below e^-100 (1 + 100 m^2)^2/(4 m^2), under 1e-35 for m <= 100. Also catches NH = 0 and NaN.",
    fires: true,
};

pub static MODEL: Model = Model {
    name: "cook-torrance",
    id: "cook-torrance",
    role: Role::Brdf,
    summary: "sheet task 4: albedo F D G / (denominator <V,N>), Beckmann D, Schlick F, the sheet's G; `normalized`: the textbook albedo F D G / (4 <N,L><N,V>)",
    params: &[
        Param::color("albedo", "[r, g, b]"),
        Param::new("roughness", Kind::Range, 1e-4, 100.0, "the Beckmann m; 1/(4 m^2) must stay finite in f32", "the Beckmann m, a number > 0"),
        Param::new("r0", Kind::Shape, 0.0, 1.0, "", "Fresnel reflectance at normal incidence, 0..1"),
        Param::new("denominator", Kind::Range, 1e-3, 1e3, "the sheet's 4, the framework's 1", "the sheet's 4, the framework's 1").or(&[4.0]),
        Param::flag("normalized", "the textbook form albedo F D G / (4 <N,L><N,V>), Beckmann D normalised; denominator unused"),
        Param::flag("multiscatter", "Kulla-Conty 2017 multiple-scattering compensation of the textbook lobe, rescaled as the form is (docs/energy.md)"),
    ],
    body: Body::Builtin(Builtin {
        glsl: ("cook_torrance.glsl", include_str!("cook_torrance.glsl")),
        function: "cook_torrance",
        twin: |v, _, g| get_radiance(cast(v), g),
        // albedo, 1/m^2, r0, 1/(4 m^2 denominator) (1/(4 pi m^2) normalised), normalized,
        // multiscatter, its scale, the table's row and weight at m: the parameter-only terms
        // folded once.
        derive: Some(Derive {
            kinds: &[Kind::Color, Kind::Range, Kind::Shape, Kind::Range, Kind::Bool, Kind::Bool, Kind::Color, Kind::Shape, Kind::Range],
            map: gpu_values,
        }),
        // 1/<V,N>: once per pixel, not once per light.
        pixel: Some(Pixel { ty: "CookTorrancePixel", function: "cook_torrance_pixel" }),
        sampler: Some(sample::SAMPLER),
        region: Some(multiscatter::region),
        kinks: Some(kinks),
    }),
    frame: false,
    guards: &[&CT_VN_MIN, &CT_EXPONENT_MAX],
    stress: &[Stress {
        id: "cook-torrance",
        base: &[("albedo", &[0.7; 3]), ("roughness", &[0.4]), ("r0", &[0.2]), ("denominator", &[1.0])],
        cases: &[
            ("default", &[]),
            ("m=0.0001", &[("roughness", &[1e-4])]),
            ("m=0.01", &[("roughness", &[1e-2])]),
            ("m=1", &[("roughness", &[1.0])]),
            ("m=10", &[("roughness", &[10.0])]),
            ("r0=0", &[("r0", &[0.0])]),
            ("r0=1", &[("r0", &[1.0])]),
            ("denominator=4", &[("denominator", &[4.0])]),
            ("albedo=0", &[("albedo", &[0.0; 3])]),
            ("albedo=1e6", &[("albedo", &[1e6; 3])]),
            ("normalized", &[("normalized", &[1.0])]),
            ("normalized m=0.01", &[("normalized", &[1.0]), ("roughness", &[1e-2])]),
            ("normalized m=10", &[("normalized", &[1.0]), ("roughness", &[10.0])]),
            ("multiscatter", &[("normalized", &[1.0]), ("multiscatter", &[1.0])]),
            ("multiscatter m=0.01", &[("normalized", &[1.0]), ("multiscatter", &[1.0]), ("roughness", &[1e-2])]),
            ("multiscatter sheet", &[("multiscatter", &[1.0])]),
        ],
        scale_keys: &["albedo"],
        energy: &[
            &[("denominator", &[4.0])],
            &[("albedo", &[1.0; 3]), ("r0", &[1.0]), ("normalized", &[1.0])],
            &[("albedo", &[1.0; 3]), ("r0", &[1.0]), ("normalized", &[1.0]), ("multiscatter", &[1.0])],
        ],
        bounds: (1e-5, 0.15),
    }],
    reference: None,
};

/// The packed values, typed (declaration order).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct CookTorrance {
    pub albedo: DVec3,
    pub m: f64,
    pub r0: f64,
    pub denominator: f64,
    pub normalized: f64,
    pub multiscatter: f64,
}

impl CookTorrance {
    pub fn instance(self) -> super::Instance {
        super::registry::typed(&MODEL, self)
    }
}

fn gpu_values(v: &[f64]) -> Vec<f64> {
    let p: &CookTorrance = cast(v);
    let m2 = p.m * p.m;
    let k = if p.normalized != 0.0 { 1.0 / (4.0 * PI * m2) } else { 1.0 / (4.0 * m2 * p.denominator) };
    let (scale, row, fy) = multiscatter::folded(p);
    let mut out = vec![p.albedo.x, p.albedo.y, p.albedo.z, 1.0 / m2, p.r0, k, p.normalized, p.multiscatter];
    out.extend(scale.to_array());
    out.extend([row, fy]);
    out
}

/// Where G = min(1, a, b) switches branch (a = 2 <N,H><N,V>/<V,H> = 1, b = 1, a = b): the
/// energy rule's panel ends.
fn kinks(nh: f64, nv: f64, nl: f64, vh: f64) -> [f64; 3] {
    [2.0 * nh * nv - vh, 2.0 * nh * nl - vh, nl - nv]
}

/// Beckmann distribution; 0 where its exponent passes CT_EXPONENT_MAX (also <N,H> = 0).
/// `s2` = 1 - <N,H>^2, passed as |N x H|^2, which stays accurate as <N,H> -> 1.
pub fn beckmann(nh: f64, s2: f64, m: f64) -> f64 {
    let c2 = nh * nh;
    let t = s2 / (c2 * m * m);
    // Also catches t = NaN, as the GLSL twin's `!(t <= max)` does.
    if t.is_nan() || t > CT_EXPONENT_MAX.value {
        fired(&CT_EXPONENT_MAX);
        return 0.0;
    }
    (-t).exp() / (4.0 * m * m * c2 * c2)
}

/// Geometric attenuation, written as a comparison so that |VH| = 0 gives 1 instead of 0/0.
pub fn geometry(nh: f64, nv: f64, nl: f64, vh: f64) -> f64 {
    let g = 2.0 * nh.abs() * nv.abs().min(nl.abs());
    if g >= vh.abs() {
        1.0
    } else {
        g / vh.abs()
    }
}

/// Schlick's Fresnel; the base is kept >= 0 because 1 - |VH| can round below 0.
pub fn fresnel(vh: f64, r0: f64) -> f64 {
    let b = (1.0 - vh.abs()).max(0.0);
    r0 + (1.0 - r0) * (b * b * b * b * b)
}

/// G / (<N,L><N,V>) for <N,L>, <N,V> > 0 without 0/0: 1/(<N,L><N,V>) where G = 1, else
/// 2 <N,H> / (<V,H> max(<N,L>, <N,V>)) (G's other branches divided out).
pub fn geometry_over_cosines(nh: f64, nv: f64, nl: f64, vh: f64) -> f64 {
    if 2.0 * nh * nv.min(nl) >= vh {
        1.0 / (nl * nv)
    } else {
        2.0 * nh / (vh * nv.max(nl))
    }
}

pub fn get_radiance(p: &CookTorrance, g: &Geometry) -> DVec3 {
    if p.normalized != 0.0 {
        return textbook(p, g);
    }
    let h = safe_normalize(g.l + g.v);
    let (nh, nv, nl, vh) = (g.n.dot(h), g.nv, g.nl, g.v.dot(h));
    // The sign test (not copysign) treats -0 as positive, as the GLSL twin does.
    let min = CT_VN_MIN.value;
    let vn = if nv.abs() >= min {
        nv
    } else {
        fired(&CT_VN_MIN);
        if nv < 0.0 {
            -min
        } else {
            min
        }
    };
    let s = fresnel(vh, p.r0) * beckmann(nh, g.n.cross(h).length_squared(), p.m) * geometry(nh, nv, nl, vh);
    p.albedo * (s / (p.denominator * vn)) + multiscatter::lobe(p, nl, nv)
}

/// `normalized`: albedo F D G / (4 <N,L><N,V>) with D = the sheet's times 4/pi, 0 where
/// <N,L> or <N,V> is not above the horizon.
fn textbook(p: &CookTorrance, g: &Geometry) -> DVec3 {
    let (nv, nl) = (g.nv, g.nl);
    if !(nl > 0.0 && nv > 0.0) {
        return DVec3::ZERO;
    }
    // The half vector of `upper_half`: its <V,H> = |L + V| / 2 = <L,H> keeps the lobe
    // reciprocal to rounding for directions not quite unit (v.h and l.h differ there).
    let Some(Half { nh, s2, vh, .. }) = g.upper_half() else { return DVec3::ZERO };
    let s = fresnel(vh, p.r0) * beckmann(nh, s2, p.m) / PI * geometry_over_cosines(nh, nv, nl, vh);
    p.albedo * s + multiscatter::lobe(p, nl, nv)
}
