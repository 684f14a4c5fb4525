//! Cook-Torrance's sampler: half vectors from the Beckmann distribution of normals (density
//! D(h) <N,h>, D normalised: exp(-tan^2 / m^2) / (pi m^2 cos^4), the sheet's D times 4/pi),
//! wo reflected about h; pdf(wi) = D(h) <N,h> / (4 <wo,h>). A wi below the horizon is lost,
//! so the pdf's mass is below 1 (more so for rough m and grazing wo).
use super::super::registry::{cast, Sampler, SamplerGlsl};
use super::super::sample::{half, reflected};
use super::CookTorrance;
use glam::DVec3;
use std::f64::consts::{PI, TAU};

pub const SAMPLER: Sampler = Sampler {
    sample,
    pdf,
    lobe: "Beckmann normals (D(h) <N,h>, m = roughness) reflected: pdf D <N,h> / (4 <V,h>); below-horizon samples lost",
    glsl: SamplerGlsl {
        glsl: ("cook_torrance_sample.glsl", include_str!("cook_torrance_sample.glsl")),
        function: "cook_torrance",
        values: |v| vec![cast::<CookTorrance>(v).m],
    },
};

/// A Beckmann normal of width m: tan^2(theta) = -m^2 ln(1 - u0), phi = 2 pi u1.
pub fn beckmann_normal(m: f64, u: [f64; 2]) -> Option<DVec3> {
    let t2 = -m * m * (-u[0]).ln_1p();
    if !t2.is_finite() {
        return None;
    }
    let c = 1.0 / (1.0 + t2).sqrt();
    let s = (t2 / (1.0 + t2)).sqrt();
    let (sp, cp) = (TAU * u[1]).sin_cos();
    Some(DVec3::new(s * cp, s * sp, c))
}

/// The density of h: D(h) <N,h>, with tan^2 = |N x h|^2 / <N,h>^2 (accurate as h -> N).
pub fn beckmann_pdf_h(h: DVec3, m: f64) -> f64 {
    let c = h.z;
    if c <= 0.0 {
        return 0.0;
    }
    let t = (h.x * h.x + h.y * h.y) / (c * c * m * m);
    (-t).exp() / (PI * m * m * c * c * c)
}

fn sample(v: &[f64], wo: DVec3, u: [f64; 2]) -> Option<(DVec3, f64)> {
    let p: &CookTorrance = cast(v);
    if wo.z <= 0.0 {
        return None;
    }
    reflected(wo, beckmann_normal(p.m, u)?, |wi| pdf(v, wo, wi))
}

fn pdf(v: &[f64], wo: DVec3, wi: DVec3) -> f64 {
    let p: &CookTorrance = cast(v);
    let Some((h, vh)) = half(wo, wi) else { return 0.0 };
    beckmann_pdf_h(h, p.m) / (4.0 * vh)
}
