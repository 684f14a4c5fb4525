//! BRDF framework and reflectance renderer (sheet task 3): per light where <L,N> > 0, the sum of
//! the material's getRadiance(V, L, N), weighted by <L,N> and multiplied by the light colour.
use super::{brdf_radiance_at, Geometry};
use crate::scene::Brdf;
use glam::DVec3;

pub fn radiance(brdfs: &[Brdf], light_color: DVec3, g: &Geometry) -> DVec3 {
    if g.ln <= 0.0 {
        return DVec3::ZERO;
    }
    let sum: DVec3 = brdfs.iter().map(|b| brdf_radiance_at(b, g)).sum();
    sum * g.ln * light_color
}
