//! Lambert renderer (sheet task 1): I = I_light * <L,N> * albedo where <L,N> > 0.
use super::Geometry;
use glam::DVec3;

/// `albedo` is the sheet's scalar MATERIAL_ALBEDO; `g.ln` uses the convention's weight normal.
pub fn radiance(albedo: f64, light_color: DVec3, g: &Geometry) -> DVec3 {
    if g.ln > 0.0 {
        light_color * g.ln * albedo
    } else {
        DVec3::ZERO
    }
}
