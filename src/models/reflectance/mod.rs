//! BRDF framework and reflectance renderer (sheet task 3): per light where <L,N> > 0, the sum of
//! the material's getRadiance(V, L, N), weighted by <L,N> and multiplied by the light colour.
//! Not a model of its own: it combines any of the registry's BRDFs (`shading = "brdf"`).
use super::geometry::{Geometry, Lit};
use super::registry::Instance;
use glam::DVec3;

pub const GLSL: (&str, &str) = ("reflectance.glsl", include_str!("reflectance.glsl"));

pub fn radiance(brdfs: &[Instance], light_color: DVec3, g: &Geometry) -> DVec3 {
    if g.ln <= 0.0 {
        return DVec3::ZERO;
    }
    let sum: DVec3 = brdfs.iter().map(|b| b.eval(&Lit::NONE, g)).sum();
    sum * g.ln * light_color
}
