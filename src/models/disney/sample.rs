//! Disney's sampler, a one-sample mixture of three lobes: the cosine lobe (diffuse,
//! subsurface, sheen), the anisotropic GTR2 visible normals (Heitz 2018) reflected, and GTR1's
//! normals (density D(h) <N,h>) reflected. The weights are the lobes' albedos at normal
//! incidence, roughly: diffuse pi lum(diffuse) + lum(sheen); specular the Schlick average
//! (20 lum(Cspec0) + 1) / 21 (never 0, so the lobe that Fresnel keeps at grazing is always
//! drawn); clearcoat 0.25 clearcoat (20 0.04 + 1) / 21. pdf is the mixture's; specular and
//! clearcoat samples below the horizon are lost.
use super::super::registry::{cast, Sampler, SamplerGlsl};
use super::super::sample::{choose, cosine_pdf, cosine_sample, ggx_vndf_pdf, ggx_vndf_sample, half, reflect};
use super::{derived, Derived};
use glam::DVec3;
use std::f64::consts::{PI, TAU};

pub const SAMPLER: Sampler = Sampler {
    sample,
    pdf,
    lobe: "mixture: cosine (diffuse), anisotropic GTR2 visible normals, GTR1 normals, weighted by the lobes' albedos; below-horizon samples lost",
    glsl: SamplerGlsl { glsl: ("disney_sample.glsl", include_str!("disney_sample.glsl")), function: "disney", values: gpu_values },
};

/// The GLSL sampler's values: the lobes' weights, ax, ay, GTR1's a^2 and normalisation.
fn gpu_values(v: &[f64]) -> Vec<f64> {
    let d = derived(cast(v));
    let [wd, ws, wc] = weights(&d);
    vec![wd, ws, wc, d.ax, d.ay, d.gtr1_a2, d.gtr1_norm]
}

fn lum(c: DVec3) -> f64 {
    0.3 * c.x + 0.6 * c.y + 0.1 * c.z
}

/// The lobes' weights (diffuse, specular, clearcoat), summing to 1.
pub fn weights(d: &Derived) -> [f64; 3] {
    let w = [
        (PI * lum(d.diffuse) + lum(d.sheen)).max(0.0),
        (20.0 * lum(d.spec0).max(0.0) + 1.0) / 21.0,
        (d.clearcoat * (20.0 * 0.04 + 1.0) / 21.0).max(0.0),
    ];
    let sum: f64 = w.iter().sum();
    w.map(|x| x / sum)
}

/// A GTR1 normal (Burley 2012, appendix B): cos^2 theta = (1 - a^2^(1 - u0)) / (1 - a^2).
pub fn gtr1_normal(a2: f64, u: [f64; 2]) -> DVec3 {
    let c2 = ((1.0 - a2.powf(1.0 - u[0])) / (1.0 - a2)).clamp(0.0, 1.0);
    let s = (1.0 - c2).sqrt();
    let (sp, cp) = (TAU * u[1]).sin_cos();
    DVec3::new(s * cp, s * sp, c2.sqrt())
}

/// GTR1's D(h) <N,h>, with 1 + (a^2 - 1) <N,h>^2 as |N x h|^2 + a^2 <N,h>^2 (the twin's form).
pub fn gtr1_pdf_h(h: DVec3, d: &Derived) -> f64 {
    let t = h.x * h.x + h.y * h.y + d.gtr1_a2 * h.z * h.z;
    if h.z > 0.0 && t > 0.0 {
        d.gtr1_norm / t * h.z
    } else {
        0.0
    }
}

fn sample(v: &[f64], wo: DVec3, u: [f64; 2]) -> Option<(DVec3, f64)> {
    let d = derived(cast(v));
    if wo.z <= 0.0 {
        return None;
    }
    let wi = match choose(&weights(&d), u) {
        (0, u) => cosine_sample(u)?.0,
        (1, u) => ggx_vndf_sample(wo, d.ax, d.ay, u)?,
        (_, u) => reflect(wo, gtr1_normal(d.gtr1_a2, u)),
    };
    let pdf = pdf(v, wo, wi);
    (wi.z > 0.0 && pdf > 0.0 && pdf.is_finite()).then_some((wi, pdf))
}

fn pdf(v: &[f64], wo: DVec3, wi: DVec3) -> f64 {
    let d = derived(cast(v));
    let Some((h, vh)) = half(wo, wi) else { return 0.0 };
    let [wd, ws, wc] = weights(&d);
    let coat = if wc > 0.0 { wc * gtr1_pdf_h(h, &d) / (4.0 * vh) } else { 0.0 };
    wd * cosine_pdf(wi) + ws * ggx_vndf_pdf(wo, wi, d.ax, d.ay) + coat
}
