//! The directional albedo by quadrature over the view hemisphere: a white furnace, above 1 the
//! BRDF reflects more than it receives.
use super::directions::{frame, hemisphere_direction, in_plane};
use crate::Result;
use glam::DVec3;

/// The views' albedo grid (theta x phi cells).
pub const ALBEDO_GRID: (usize, usize) = (90, 180);

/// A batch evaluation of one BRDF at (V, L) pairs in `frame()`.
pub type PairEval<'a> = dyn Fn(&[(DVec3, DVec3)]) -> Result<Vec<DVec3>> + 'a;

/// The integral of f cos(theta_v) over the view hemisphere (midpoint rule on a `grid` =
/// (theta, phi) grid; `ALBEDO_GRID` for the views), light at `theta_l_deg`, per channel. A
/// white furnace: above 1 the BRDF reflects more than it receives.
pub fn directional_albedo(eval: &PairEval, theta_l_deg: f64, (nt, np): (usize, usize)) -> Result<DVec3> {
    let l = in_plane(-theta_l_deg);
    let (dt, dp) = (std::f64::consts::FRAC_PI_2 / nt as f64, std::f64::consts::TAU / np as f64);
    let (x, y, n) = frame();
    let mut pairs = Vec::with_capacity(nt * np);
    let mut weights = Vec::with_capacity(nt * np);
    for i in 0..nt {
        let t = (i as f64 + 0.5) * dt;
        for j in 0..np {
            let p = (j as f64 + 0.5) * dp;
            pairs.push((hemisphere_direction((x, y, n), t, p), l));
            weights.push(t.cos() * t.sin() * dt * dp);
        }
    }
    let f = eval(&pairs)?;
    Ok(f.iter().zip(&weights).map(|(v, w)| *v * *w).sum())
}
