//! Oren-Nayar (sheet task 5): A = 1 - 0.5 s2/(s2+0.33), B = 0.45 s2/(s2+0.09),
//! getRadiance = albedo * (A + B * max(0, cos(phi_i - phi_o)) * sin(alpha) * tan(beta)),
//! alpha = max(theta_i, theta_o), beta = min(...). No angle is computed: sines are cross-product
//! lengths, the cosine of a difference comes from the product formula.
use super::guards::{fired, FIRED_ON_PROJ, ON_PROJ_MIN, ON_TAN_EPS};
use super::Geometry;
use crate::scene::Phi;
use glam::DVec3;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrenNayar {
    pub albedo: DVec3,
    pub sigma2: f64,
    pub phi: Phi,
}

pub fn get_radiance(p: &OrenNayar, g: &Geometry) -> DVec3 {
    let (v, l, n) = (g.v, g.l, g.n);
    let s2 = p.sigma2;
    let a = 1.0 - 0.5 * s2 / (s2 + 0.33);
    let b = 0.45 * s2 / (s2 + 0.09);
    let ci = g.nl;
    let co = g.nv.max(0.0);
    // Sines as |a x n|: sqrt(1 - c^2) loses all accuracy as c -> 1 (V near N). A view
    // below the horizon counts as grazing (co = 0, so = 1).
    let si = l.cross(n).length();
    let so = if g.nv > 0.0 { v.cross(n).length() } else { 1.0 };
    // The larger angle has the smaller cosine.
    let (sin_alpha, cos_beta, sin_beta) = if ci <= co { (si, co, so) } else { (so, ci, si) };
    let tan_beta = sin_beta / (cos_beta + ON_TAN_EPS);
    let cos_phi = match p.phi {
        Phi::Polar => ci * co + si * so,
        Phi::Azimuth => {
            let lp = l - ci * n;
            let vp = v - g.nv * n;
            let (ll, lv) = (lp.length(), vp.length());
            if ll < ON_PROJ_MIN || lv < ON_PROJ_MIN {
                fired(FIRED_ON_PROJ);
                0.0
            } else {
                lp.dot(vp) / (ll * lv)
            }
        }
    };
    p.albedo * (a + b * cos_phi.max(0.0) * sin_alpha * tan_beta)
}
