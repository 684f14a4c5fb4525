//! Oren-Nayar (sheet task 5): A = 1 - 0.5 s2/(s2+0.33), B = 0.45 s2/(s2+0.09),
//! getRadiance = albedo * (A + B * max(0, cos(phi_i - phi_o)) * sin(alpha) * tan(beta)),
//! alpha = max(theta_i, theta_o), beta = min(...). No angle is computed: sines from cosines,
//! the cosine of a difference from the product formula.
use super::guards::{ON_PROJ_MIN, ON_TAN_EPS};
use crate::scene::Phi;
use glam::DVec3;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OrenNayar {
    pub albedo: DVec3,
    pub sigma2: f64,
    pub phi: Phi,
}

fn sin_from_cos(c: f64) -> f64 {
    (1.0 - c * c).max(0.0).sqrt()
}

pub fn get_radiance(p: &OrenNayar, v: DVec3, l: DVec3, n: DVec3) -> DVec3 {
    let s2 = p.sigma2;
    let a = 1.0 - 0.5 * s2 / (s2 + 0.33);
    let b = 0.45 * s2 / (s2 + 0.09);
    let ci = l.dot(n);
    let co = v.dot(n).max(0.0);
    let (si, so) = (sin_from_cos(ci), sin_from_cos(co));
    // The larger angle has the smaller cosine.
    let (cos_alpha, cos_beta) = (ci.min(co), ci.max(co));
    let sin_alpha = sin_from_cos(cos_alpha);
    let tan_beta = sin_from_cos(cos_beta) / (cos_beta + ON_TAN_EPS);
    let cos_phi = match p.phi {
        Phi::Polar => ci * co + si * so,
        Phi::Azimuth => {
            let lp = l - l.dot(n) * n;
            let vp = v - v.dot(n) * n;
            let (ll, lv) = (lp.length(), vp.length());
            if ll < ON_PROJ_MIN || lv < ON_PROJ_MIN {
                0.0
            } else {
                lp.dot(vp) / (ll * lv)
            }
        }
    };
    p.albedo * (a + b * cos_phi.max(0.0) * sin_alpha * tan_beta)
}
