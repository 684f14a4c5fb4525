//! Directions about N = +z: by polar cosine and azimuth, on the hemisphere of the evaluation
//! frame, and in its X-N plane (the plane of incidence).
use crate::models::geometry::tangent_frame;
use glam::DVec3;

/// The direction at polar-angle cosine `theta_cos` and azimuth `phi` (radians) about +z.
pub fn dir(theta_cos: f64, phi: f64) -> DVec3 {
    let s = (1.0 - theta_cos * theta_cos).max(0.0).sqrt();
    DVec3::new(s * phi.cos(), s * phi.sin(), theta_cos)
}

/// The frame every evaluation at (V, L) pairs is drawn in: N = +z with the tangent frame of
/// `models::geometry::tangent_frame`.
pub fn frame() -> (DVec3, DVec3, DVec3) {
    let (x, y) = tangent_frame(DVec3::Z);
    (x, y, DVec3::Z)
}

/// The direction at polar angle `t` and azimuth `p` (radians) in the frame (X, Y, N).
pub fn hemisphere_direction((x, y, n): (DVec3, DVec3, DVec3), t: f64, p: f64) -> DVec3 {
    x * (t.sin() * p.cos()) + y * (t.sin() * p.sin()) + n * t.cos()
}

/// A direction in the frame at polar angle `theta` (degrees, negative: toward -X) in the
/// X-N plane.
pub fn in_plane(theta_deg: f64) -> DVec3 {
    let (x, _, n) = frame();
    let t = theta_deg.to_radians();
    x * t.sin() + n * t.cos()
}
