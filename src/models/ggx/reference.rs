//! walter.brdf's BRDF(), transcribed line by line (f64): the independent check of the twin.
use super::Ggx;
use glam::DVec3;
use std::f64::consts::PI;

fn sqr(x: f64) -> f64 {
    x * x
}

/// d = [L, V, N, X, Y].
pub fn walter(p: &Ggx, d: &[DVec3; 5]) -> DVec3 {
    let (l, v, n) = (d[0], d[1], d[2]);
    let (kd, ks, alpha_g, ior, use_fresnel) = (p.kd, p.ks, p.alpha, p.ior, p.fresnel != 0.0);
    let ggx = |ndoth: f64| alpha_g * alpha_g / (PI * sqr(ndoth * ndoth * (alpha_g * alpha_g - 1.0) + 1.0));
    let smith_g_ggx = |ndotv: f64| 2.0 / (1.0 + (1.0 + alpha_g * alpha_g * (1.0 - ndotv * ndotv) / (ndotv * ndotv)).sqrt());
    let ndotl = n.dot(l);
    let ndotv = n.dot(v);
    if ndotl < 0.0 || ndotv < 0.0 {
        return DVec3::ZERO;
    }
    let h = (l + v).normalize();
    let ndoth = n.dot(h);
    let vdoth = v.dot(h);
    let dd = ggx(ndoth);
    let g = smith_g_ggx(ndotl) * smith_g_ggx(ndotv);
    // fresnel
    let c = vdoth;
    let gg = (ior * ior + c * c - 1.0).sqrt();
    let f = if use_fresnel { 0.5 * (gg - c).powi(2) / (gg + c).powi(2) * (1.0 + (c * (gg + c) - 1.0).powi(2) / (c * (gg - c) + 1.0).powi(2)) } else { 1.0 };
    let val = kd / PI + ks * dd * g * f / (4.0 * ndotl * ndotv);
    DVec3::splat(val)
}
