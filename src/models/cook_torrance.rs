//! Cook-Torrance (sheet task 4): getRadiance = albedo * F*D*G / (denominator * <V,N>) with
//! H = (L+V)/|L+V|, D = Beckmann, G = min(1, 2|NH||NV|/|VH|, 2|NH||NL|/|VH|),
//! F = r0 + (1-r0)(1-|<H,V>|)^5.
use super::guards::{fired, safe_normalize, CT_EXPONENT_MAX, CT_VN_MIN, FIRED_CT_EXPONENT, FIRED_CT_VN};
use super::Geometry;
use glam::DVec3;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CookTorrance {
    pub albedo: DVec3,
    pub m: f64,
    pub r0: f64,
    pub denominator: f64,
}

/// Beckmann distribution; 0 where its exponent passes CT_EXPONENT_MAX (also <N,H> = 0).
/// `s2` = 1 - <N,H>^2, passed as |N x H|^2, which stays accurate as <N,H> -> 1.
pub fn beckmann(nh: f64, s2: f64, m: f64) -> f64 {
    let c2 = nh * nh;
    let t = s2 / (c2 * m * m);
    // Also catches t = NaN, as the GLSL twin's `!(t <= max)` does.
    if t.is_nan() || t > CT_EXPONENT_MAX {
        fired(FIRED_CT_EXPONENT);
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

pub fn get_radiance(p: &CookTorrance, g: &Geometry) -> DVec3 {
    let h = safe_normalize(g.l + g.v);
    let (nh, nv, nl, vh) = (g.n.dot(h), g.nv, g.nl, g.v.dot(h));
    // The sign test (not copysign) treats -0 as positive, as the GLSL twin does.
    let vn = if nv.abs() >= CT_VN_MIN {
        nv
    } else {
        fired(FIRED_CT_VN);
        if nv < 0.0 {
            -CT_VN_MIN
        } else {
            CT_VN_MIN
        }
    };
    let s = fresnel(vh, p.r0) * beckmann(nh, g.n.cross(h).length_squared(), p.m) * geometry(nh, nv, nl, vh);
    p.albedo * (s / (p.denominator * vn))
}
