//! The lighting models of the exercise, one file each, evaluated in f64: the trusted reference.
//! Every file has a GLSL twin of the same name in `glsl/`.
pub mod cook_torrance;
pub mod guards;
pub mod lambert;
pub mod lambert_brdf;
pub mod oren_nayar;
pub mod phong;
pub mod reflectance;

use crate::scene::{Brdf, Convention, Light, Shading};
use glam::DVec3;
use guards::safe_normalize;

/// The directions one light sees at one surface point.
#[derive(Clone, Copy, Debug)]
pub struct Geometry {
    /// Normalized normal (zero where the interpolated normal has no length).
    pub n: DVec3,
    /// Direction to the light, normalized (zero for a light at the point).
    pub l: DVec3,
    /// Direction to the eye, normalized.
    pub v: DVec3,
    /// The <L,N> weight: with the raw interpolated normal in the seed convention, with the
    /// normalized one in the exact convention.
    pub ln: f64,
}

/// A surface point as the G-buffer holds it.
#[derive(Clone, Copy, Debug)]
pub struct Surface {
    pub position: DVec3,
    pub raw_normal: DVec3,
}

impl Surface {
    pub fn geometry(&self, convention: Convention, eye: DVec3, light: DVec3) -> Geometry {
        let n = safe_normalize(self.raw_normal);
        let l = safe_normalize(light - self.position);
        let v = safe_normalize(eye - self.position);
        let weight_normal = match convention {
            Convention::Seed => self.raw_normal,
            Convention::Exact => n,
        };
        // A normal too short to normalize lights nothing, whatever the convention.
        let ln = if n == DVec3::ZERO { 0.0 } else { l.dot(weight_normal) };
        Geometry { n, l, v, ln }
    }
}

/// getRadiance(V, L, N) of one BRDF: no cosine, no light colour.
pub fn brdf_radiance(b: &Brdf, v: DVec3, l: DVec3, n: DVec3) -> DVec3 {
    match *b {
        Brdf::Lambert { albedo } => lambert_brdf::get_radiance(albedo),
        Brdf::CookTorrance(ref p) => cook_torrance::get_radiance(p, v, l, n),
        Brdf::OrenNayar(ref p) => oren_nayar::get_radiance(p, v, l, n),
    }
}

/// Outgoing radiance of one surface point, summed over all lights.
pub fn shade(shading: &Shading, lights: &[Light], convention: Convention, eye: DVec3, s: &Surface) -> DVec3 {
    lights
        .iter()
        .map(|light| {
            let g = s.geometry(convention, eye, light.position);
            match shading {
                Shading::Lambert { albedo } => lambert::radiance(*albedo, light.color, &g),
                Shading::Phong(m) => phong::radiance(m, light.color, light.ambient, &g),
                Shading::Brdf { brdfs } => reflectance::radiance(brdfs, light.color, &g),
            }
        })
        .sum()
}
