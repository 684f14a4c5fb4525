//! GGX's sampler, a one-sample mixture: with weight w = ks / (ks + kd) the GGX visible normals
//! (Heitz 2018) reflected, else the cosine lobe of kd/pi (both 0: the cosine lobe). pdf =
//! w D_v(h) / (4 <V,h>) + (1 - w) <N,L>/pi with D_v(h) = G1(V) <V,h> D(h) / <N,V>. A specular
//! wi below the horizon is lost.
use super::super::registry::{cast, Sampler, SamplerGlsl};
use super::super::sample::{choose, cosine_pdf, cosine_sample, ggx_vndf_pdf, ggx_vndf_sample};
use super::Ggx;
use glam::DVec3;

pub const SAMPLER: Sampler = Sampler {
    sample,
    pdf,
    lobe: "ks/(ks+kd) GGX visible normals (Heitz 2018) reflected, else cosine: pdf the mixture's; below-horizon samples lost",
    glsl: SamplerGlsl {
        glsl: ("ggx_sample.glsl", include_str!("ggx_sample.glsl")),
        function: "ggx",
        // The specular weight and alpha (the BRDF's GPU values fold alpha into alpha^2).
        values: |v| {
            let p: &Ggx = cast(v);
            vec![spec_weight(p), p.alpha]
        },
    },
};

/// The specular lobe's weight.
pub fn spec_weight(p: &Ggx) -> f64 {
    if p.ks + p.kd > 0.0 {
        p.ks / (p.ks + p.kd)
    } else {
        0.0
    }
}

fn sample(v: &[f64], wo: DVec3, u: [f64; 2]) -> Option<(DVec3, f64)> {
    let p: &Ggx = cast(v);
    if wo.z <= 0.0 {
        return None;
    }
    let w = spec_weight(p);
    let wi = match choose(&[w, 1.0 - w], u) {
        (0, u) => ggx_vndf_sample(wo, p.alpha, p.alpha, u)?,
        (_, u) => cosine_sample(u)?.0,
    };
    let pdf = pdf(v, wo, wi);
    (pdf > 0.0 && pdf.is_finite()).then_some((wi, pdf))
}

fn pdf(v: &[f64], wo: DVec3, wi: DVec3) -> f64 {
    let p: &Ggx = cast(v);
    if wo.z <= 0.0 {
        return 0.0;
    }
    let w = spec_weight(p);
    let spec = if w > 0.0 { w * ggx_vndf_pdf(wo, wi, p.alpha, p.alpha) } else { 0.0 };
    spec + (1.0 - w) * cosine_pdf(wi)
}
