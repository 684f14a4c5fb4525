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
    /// <L,N> and <V,N> with the normalized normal, each evaluated from the unnormalized
    /// vectors (the GPU's f32 twin keeps them accurate near 0, where the models are
    /// ill-conditioned).
    pub nl: f64,
    pub nv: f64,
}

impl Geometry {
    /// The geometry of a direction triple (point evaluations): cosines from the vectors.
    pub fn from_directions(v: DVec3, l: DVec3, n: DVec3) -> Geometry {
        let nl = l.dot(n);
        Geometry { n, l, v, ln: nl, nl, nv: v.dot(n) }
    }
}

/// A surface point as the G-buffer holds it.
#[derive(Clone, Copy, Debug)]
pub struct Surface {
    pub position: DVec3,
    pub raw_normal: DVec3,
}

/// What a surface point sees independently of the lights, computed once per pixel (twin of
/// `View` in glsl/geometry.glsl).
#[derive(Clone, Copy, Debug)]
pub struct View {
    s: Surface,
    convention: Convention,
    n: DVec3,
    v: DVec3,
    nlen: f64,
    nv: f64,
}

impl Surface {
    pub fn view(&self, convention: Convention, eye: DVec3) -> View {
        let n = safe_normalize(self.raw_normal);
        let e = eye - self.position;
        let v = safe_normalize(e);
        let nlen = self.raw_normal.length();
        // Cosines are written from the unnormalized vectors, <eye - p, raw_n> / (|eye - p|
        // |raw_n|), because the f32 GPU twin evaluates that dot product in double-f32
        // (accuracy near 0); in f64 it is simply the same value.
        let nv = if n != DVec3::ZERO && v != DVec3::ZERO { e.dot(self.raw_normal) / (e.length() * nlen) } else { 0.0 };
        View { s: *self, convention, n, v, nlen, nv }
    }
}

impl View {
    /// The geometry of one light. <L, N_w> = <light - p, raw_n> / (|light - p| |raw_n|),
    /// without |raw_n| in the seed convention (its weight normal is the raw one). A normal
    /// too short to normalize or a light at the point lights nothing.
    pub fn light(&self, light: DVec3) -> Geometry {
        let d = light - self.s.position;
        let l = safe_normalize(d);
        let lit = self.n != DVec3::ZERO && l != DVec3::ZERO;
        let nl = if lit { d.dot(self.s.raw_normal) / (d.length() * self.nlen) } else { 0.0 };
        let ln = match self.convention {
            Convention::Seed if lit => d.dot(self.s.raw_normal) / d.length(),
            Convention::Seed => 0.0,
            Convention::Exact => nl,
        };
        Geometry { n: self.n, l, v: self.v, ln, nl, nv: self.nv }
    }
}

/// getRadiance(V, L, N) of one BRDF: no cosine, no light colour.
pub fn brdf_radiance(b: &Brdf, v: DVec3, l: DVec3, n: DVec3) -> DVec3 {
    brdf_radiance_at(b, &Geometry::from_directions(v, l, n))
}

/// getRadiance of one BRDF for a prepared geometry.
pub fn brdf_radiance_at(b: &Brdf, g: &Geometry) -> DVec3 {
    match *b {
        Brdf::Lambert { albedo } => lambert_brdf::get_radiance(albedo),
        Brdf::CookTorrance(ref p) => cook_torrance::get_radiance(p, g),
        Brdf::OrenNayar(ref p) => oren_nayar::get_radiance(p, g),
    }
}

/// One light's contribution through one material, for a prepared geometry.
pub fn shade_light(shading: &Shading, color: DVec3, ambient: DVec3, g: &Geometry) -> DVec3 {
    match shading {
        Shading::Lambert { albedo } => lambert::radiance(*albedo, color, g),
        Shading::Phong(m) => phong::radiance(m, color, ambient, g),
        Shading::Brdf { brdfs } => reflectance::radiance(brdfs, color, g),
    }
}

/// Outgoing radiance of one surface point, summed over all lights.
pub fn shade(shading: &Shading, lights: &[Light], convention: Convention, eye: DVec3, s: &Surface) -> DVec3 {
    let view = s.view(convention, eye);
    lights
        .iter()
        .map(|light| shade_light(shading, light.color, light.ambient, &view.light(light.position)))
        .sum()
}
