//! Phong reflectance model (sheet task 2), per light:
//! I = rA*IA + rD*IC*max(0,<L,N>) + rS*IC*max(0,<R,V>)^m, R = 2<L,N>N - L,
//! the specular term only where <L,N> > 0, and x^0 = 1 (lavapipe's pow(0,0) is 0).
use super::Geometry;
use glam::DVec3;

#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Phong {
    pub ambient: DVec3,
    pub diffuse: DVec3,
    pub specular: DVec3,
    pub shininess: f64,
}

pub fn radiance(m: &Phong, light_color: DVec3, light_ambient: DVec3, g: &Geometry) -> DVec3 {
    let ln = g.nl;
    let mut out = m.ambient * light_ambient;
    if ln > 0.0 {
        let r = 2.0 * ln * g.n - g.l;
        let rv = r.dot(g.v).max(0.0);
        let spec = if m.shininess == 0.0 { 1.0 } else { rv.powf(m.shininess) };
        out += m.diffuse * light_color * ln + m.specular * light_color * spec;
    }
    out
}
