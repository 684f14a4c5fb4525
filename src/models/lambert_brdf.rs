//! Lambert BRDF (sheet task 3a): getRadiance = albedo.
use glam::DVec3;

pub fn get_radiance(albedo: DVec3) -> DVec3 {
    albedo
}
