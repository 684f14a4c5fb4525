//! Burley's principled BRDF ("Disney"), as BRDF Explorer's disney.brdf defines it: a diffuse
//! lobe with retro-reflection (Fd), mixed with a Hanrahan-Krueger-like subsurface term (ss);
//! sheen; an anisotropic GTR2 specular lobe with Smith-GGX shadowing and Schlick Fresnel; a
//! GTR1 clearcoat lobe. 0 where <N,L> < 0 or <N,V> < 0. The terms that depend on the
//! parameters only (the linear colour, tint, F0, alphas, the lobes' normalisations) are folded
//! on the host in f64 (`derived`); the GPU receives them as constants.
use super::geometry::{Geometry, Half};
use super::guards::fired;
use super::registry::{Body, Builtin, Derive, Guard, Kind, MAX_COLOR, Model, Param, Reference, Role, Stress, cast};
use glam::DVec3;
use std::f64::consts::PI;

pub mod multiscatter;
mod reference;
pub mod sample;

pub static DISNEY_NLV_MIN: Guard = Guard {
    name: "DISNEY_NLV_MIN",
    value: 1.0 / (1u64 << 20) as f64, // 9.54e-7
    why: "Disney's subsurface term 1.25 (Fss (1/(<N,L> + <N,V>) - 0.5) + 0.5) has no limit as L and V both reach the horizon (the file gives Inf, and NaN through its mix at subsurface = 0): the sum is held at 2^-20.",
    fires: true,
};

const MIX: &str = "a mix weight: outside 0..1 the mix extrapolates";
const WEIGHT: &str = "radiance must stay finite in f32";

pub static MODEL: Model = Model {
    name: "disney",
    id: "disney",
    role: Role::Brdf,
    summary: "Burley 2012, the principled BRDF (BRDF Explorer's disney.brdf): diffuse + subsurface + sheen, anisotropic GTR2 specular, GTR1 clearcoat",
    params: &[
        Param::color("base_color", "[r, g, b] (the file's baseColor, gamma 2.2)").or(&[0.82, 0.67, 0.16]),
        Param::new("metallic", Kind::Shape, 0.0, 1.0, MIX, "metallic").or(&[0.0]),
        Param::new("subsurface", Kind::Shape, 0.0, 1.0, MIX, "subsurface").or(&[0.0]),
        Param::new("specular", Kind::Range, 0.0, MAX_COLOR, WEIGHT, "specular (F0 = 0.08 specular)").or(&[0.5]),
        Param::new("roughness", Kind::Shape, 0.0, 1.0, "BRDF Explorer's range; the alphas are max(0.001, roughness^2 ...)", "roughness").or(&[0.5]),
        Param::new("specular_tint", Kind::Shape, 0.0, 1.0, MIX, "specularTint").or(&[0.0]),
        Param::new("anisotropic", Kind::Shape, 0.0, 1.0, "aspect = sqrt(1 - 0.9 anisotropic) must stay real", "anisotropic (along the tangent X)").or(&[0.0]),
        Param::new("sheen", Kind::Range, 0.0, MAX_COLOR, WEIGHT, "sheen").or(&[0.0]),
        Param::new("sheen_tint", Kind::Shape, 0.0, 1.0, MIX, "sheenTint").or(&[0.5]),
        Param::new("clearcoat", Kind::Range, 0.0, MAX_COLOR, WEIGHT, "clearcoat").or(&[0.0]),
        Param::new("clearcoat_gloss", Kind::Shape, 0.0, 1.0, MIX, "clearcoatGloss").or(&[1.0]),
        Param::flag("multiscatter", "Kulla-Conty 2017 multiple-scattering compensation of the specular lobe (docs/energy.md)"),
    ],
    body: Body::Builtin(Builtin {
        glsl: ("disney.glsl", include_str!("disney.glsl")),
        function: "disney",
        twin: |v, _, g| get_radiance(&derived(cast(v)), g),
        derive: Some(Derive {
            kinds: &[
                Kind::Color,
                Kind::Color,
                Kind::Color,
                Kind::Shape,
                Kind::Shape,
                Kind::Range,
                Kind::Range,
                Kind::Range,
                Kind::Range,
                Kind::Range,
                Kind::Range,
                Kind::Color,
                Kind::Shape,
                Kind::Range,
            ],
            map: |v| derived(cast(v)).pack(),
        }),
        pixel: None,
        sampler: Some(sample::SAMPLER),
        region: Some(multiscatter::region),
        kinks: None,
    }),
    frame: true,
    guards: &[&DISNEY_NLV_MIN],
    stress: &[Stress {
        id: "disney",
        base: &[
            ("base_color", &[0.5, 0.3, 0.8]),
            ("metallic", &[0.3]),
            ("subsurface", &[0.4]),
            ("specular", &[0.6]),
            ("roughness", &[0.4]),
            ("specular_tint", &[0.3]),
            ("anisotropic", &[0.5]),
            ("sheen", &[0.5]),
            ("clearcoat", &[0.5]),
            ("clearcoat_gloss", &[0.7]),
        ],
        cases: &[
            ("default", &[]),
            ("roughness=0", &[("roughness", &[0.0])]),
            ("roughness=1", &[("roughness", &[1.0])]),
            ("anisotropic=0", &[("anisotropic", &[0.0])]),
            ("anisotropic=1", &[("anisotropic", &[1.0])]),
            ("metallic=1", &[("metallic", &[1.0])]),
            ("subsurface=0", &[("subsurface", &[0.0])]),
            ("subsurface=1", &[("subsurface", &[1.0])]),
            ("clearcoat_gloss=0", &[("clearcoat_gloss", &[0.0])]),
            ("base_color=0", &[("base_color", &[0.0; 3])]),
            ("weights=1e6", &[("base_color", &[1e6; 3]), ("specular", &[1e6]), ("sheen", &[1e6]), ("clearcoat", &[1e6])]),
            ("multiscatter", &[("multiscatter", &[1.0])]),
            ("multiscatter roughness=1", &[("multiscatter", &[1.0]), ("roughness", &[1.0])]),
            ("multiscatter anisotropic=0", &[("multiscatter", &[1.0]), ("anisotropic", &[0.0])]),
        ],
        scale_keys: &["base_color", "specular", "sheen", "clearcoat"],
        energy: &[
            &[("metallic", &[0.0]), ("clearcoat", &[0.0]), ("sheen", &[0.0])],
            &[("base_color", &[1.0; 3]), ("metallic", &[1.0]), ("clearcoat", &[0.0]), ("anisotropic", &[0.0]), ("multiscatter", &[1.0])],
        ],
        bounds: (2e-6, 0.1),
    }],
    reference: Some(Reference {
        file: "disney.brdf",
        names: &[
            ("base_color", "baseColor"),
            ("metallic", "metallic"),
            ("subsurface", "subsurface"),
            ("specular", "specular"),
            ("roughness", "roughness"),
            ("specular_tint", "specularTint"),
            ("anisotropic", "anisotropic"),
            ("sheen", "sheen"),
            ("sheen_tint", "sheenTint"),
            ("clearcoat", "clearcoat"),
            ("clearcoat_gloss", "clearcoatGloss"),
        ],
        formula: |v, d| reference::disney(cast(v), d),
    }),
};

/// The packed values, typed (declaration order).
#[repr(C)]
#[derive(Clone, Copy, Debug, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct Disney {
    pub base_color: DVec3,
    pub metallic: f64,
    pub subsurface: f64,
    pub specular: f64,
    pub roughness: f64,
    pub specular_tint: f64,
    pub anisotropic: f64,
    pub sheen: f64,
    pub sheen_tint: f64,
    pub clearcoat: f64,
    pub clearcoat_gloss: f64,
    pub multiscatter: f64,
}

impl Disney {
    pub fn instance(self) -> super::Instance {
        super::registry::typed(&MODEL, self)
    }
}

/// The parameter-only terms, as the GPU receives them.
#[derive(Clone, Copy, Debug)]
pub struct Derived {
    /// Cdlin (1 - metallic) / pi: the diffuse colour.
    pub diffuse: DVec3,
    /// Csheen sheen (1 - metallic).
    pub sheen: DVec3,
    /// Cspec0: the specular colour at normal incidence.
    pub spec0: DVec3,
    pub subsurface: f64,
    pub roughness: f64,
    pub ax: f64,
    pub ay: f64,
    /// 0.25 clearcoat.
    pub clearcoat: f64,
    /// GTR1's a^2 and its normalisation (a^2 - 1) / (pi ln a^2).
    pub gtr1_a2: f64,
    pub gtr1_norm: f64,
    /// GTR2's normalisation 1 / (pi ax ay).
    pub gtr2_norm: f64,
    /// The specular lobe's compensation (`multiscatter`): its scale per channel (zero when
    /// off) and the table's row and weight at alpha.
    pub ms_scale: DVec3,
    pub ms_row: f64,
    pub ms_fy: f64,
}

fn mix(a: f64, b: f64, t: f64) -> f64 {
    a * (1.0 - t) + b * t
}
fn mix3(a: DVec3, b: DVec3, t: f64) -> DVec3 {
    a * (1.0 - t) + b * t
}

pub fn derived(p: &Disney) -> Derived {
    let cdlin = p.base_color.powf(2.2);
    let lum = 0.3 * cdlin.x + 0.6 * cdlin.y + 0.1 * cdlin.z;
    let tint = if lum > 0.0 { cdlin / lum } else { DVec3::ONE };
    let spec0 = mix3(p.specular * 0.08 * mix3(DVec3::ONE, tint, p.specular_tint), cdlin, p.metallic);
    let sheen = mix3(DVec3::ONE, tint, p.sheen_tint) * p.sheen * (1.0 - p.metallic);
    let aspect = (1.0 - p.anisotropic * 0.9).sqrt();
    let r2 = p.roughness * p.roughness;
    let (ax, ay) = ((r2 / aspect).max(0.001), (r2 * aspect).max(0.001));
    // GTR1 with a = mix(0.1, 0.001, gloss) < 1: the file's `a >= 1` branch is never taken.
    let a = mix(0.1, 0.001, p.clearcoat_gloss);
    let a2 = a * a;
    let (ms_scale, ms_row, ms_fy) = multiscatter::folded(p.multiscatter != 0.0, spec0, ax, ay);
    Derived {
        diffuse: cdlin * (1.0 - p.metallic) / PI,
        sheen,
        spec0,
        subsurface: p.subsurface,
        roughness: p.roughness,
        ax,
        ay,
        clearcoat: 0.25 * p.clearcoat,
        gtr1_a2: a2,
        gtr1_norm: (a2 - 1.0) / (PI * a2.ln()),
        gtr2_norm: 1.0 / (PI * ax * ay),
        ms_scale,
        ms_row,
        ms_fy,
    }
}

impl Derived {
    fn pack(&self) -> Vec<f64> {
        let mut v = Vec::with_capacity(17);
        for c in [self.diffuse, self.sheen, self.spec0] {
            v.extend(c.to_array());
        }
        v.extend([self.subsurface, self.roughness, self.ax, self.ay, self.clearcoat, self.gtr1_a2, self.gtr1_norm, self.gtr2_norm]);
        v.extend(self.ms_scale.to_array());
        v.extend([self.ms_row, self.ms_fy]);
        v
    }
}

/// Schlick's weight (1 - u)^5, u clamped to 0..1.
pub fn schlick(u: f64) -> f64 {
    let m = (1.0 - u).clamp(0.0, 1.0);
    let m2 = m * m;
    m2 * m2 * m
}

/// The file's smithG_GGX_aniso: 1 / (c + sqrt((w.x ax)^2 + (w.y ay)^2 + c^2)).
pub fn smith_aniso(c: f64, wx: f64, wy: f64, ax: f64, ay: f64) -> f64 {
    1.0 / (c + ((wx * ax).powi(2) + (wy * ay).powi(2) + c * c).sqrt())
}

/// The file's smithG_GGX: 1 / (c + sqrt(a + c^2 - a c^2)), a = alpha^2.
pub fn smith(c: f64, a: f64) -> f64 {
    let b = c * c;
    1.0 / (c + (a + b - a * b).sqrt())
}

pub fn get_radiance(d: &Derived, g: &Geometry) -> DVec3 {
    let (nl, nv) = (g.nl, g.nv);
    // (A zero L or V lights nothing: the file assumes unit vectors and divides by 0 in the
    // shadowing terms there.)
    let Some(Half { h, nh, s2, vh: lh }) = g.upper_half() else { return DVec3::ZERO };
    let (fl, fv) = (schlick(nl), schlick(nv));
    let fd90 = 0.5 + 2.0 * lh * lh * d.roughness;
    let fd = mix(1.0, fd90, fl) * mix(1.0, fd90, fv);
    let fss90 = lh * lh * d.roughness;
    let fss = mix(1.0, fss90, fl) * mix(1.0, fss90, fv);
    let min = DISNEY_NLV_MIN.value;
    let s = if nl + nv >= min {
        nl + nv
    } else {
        fired(&DISNEY_NLV_MIN);
        min
    };
    let ss = 1.25 * (fss * (1.0 / s - 0.5) + 0.5);
    let diffuse = mix(fd, ss, d.subsurface);
    // GTR2 (anisotropic): 1 / (pi ax ay q^2); q > 0 but where H is zero (L = -V on the horizon).
    let (hx, hy) = (h.dot(g.x) / d.ax, h.dot(g.y) / d.ay);
    let q = hx * hx + hy * hy + nh * nh;
    let ds = if q > 0.0 { d.gtr2_norm / (q * q) } else { 0.0 };
    let fh = schlick(lh);
    let fs = mix3(d.spec0, DVec3::ONE, fh);
    let gs = smith_aniso(nl, g.l.dot(g.x), g.l.dot(g.y), d.ax, d.ay) * smith_aniso(nv, g.v.dot(g.x), g.v.dot(g.y), d.ax, d.ay);
    // GTR1: (a^2 - 1) / (pi ln a^2 t), t = 1 + (a^2 - 1) <N,H>^2 = |N x H|^2 + a^2 <N,H>^2.
    let t = s2 + d.gtr1_a2 * nh * nh;
    let dr = if t > 0.0 { d.gtr1_norm / t } else { 0.0 };
    let fr = mix(0.04, 1.0, fh);
    let gr = smith(nl, 0.0625) * smith(nv, 0.0625);
    let ms = multiscatter::lobe(d, nl, nv);
    diffuse * d.diffuse + fh * d.sheen + gs * ds * fs + ms + DVec3::splat(d.clearcoat * gr * fr * dr)
}
