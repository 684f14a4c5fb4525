//! `multiscatter = true`: Kulla and Conty's 2017 compensation of the specular lobe,
//! F_ms (1 - E(<N,L>))(1 - E(<N,V>)) / (pi (1 - E_avg)). Its white lobe (Cspec0 = 1: GTR2 with
//! Smith-GGX shadowing, F = 1) is GGX's F = 1 lobe at alpha = ax = ay (GTR2 at gamma 2 is GGX,
//! and smithG_GGX_aniso at ax = ay is ggx's G1 / 2c), so it reads GGX's table
//! (`ggx::multiscatter::table`): one table, one build per process. Anisotropic lobes read it
//! at alpha = sqrt(ax ay) (an approximation: the furnace bound of docs/energy.md is for the
//! isotropic lobe; the anisotropic error is measured there). F_ms = F_avg^2 E_avg / (1 - F_avg
//! (1 - E_avg)) per channel, Schlick's F_avg = Cspec0 + (1 - Cspec0)/21.
use super::{Derived, Disney};
use crate::models::energy::{schlick_average, tint, Fold, Table};
use glam::DVec3;

fn table() -> &'static Table {
    crate::models::ggx::multiscatter::table()
}

/// The region the GLSL reads: GGX's table.
pub fn region(v: &[f64]) -> Option<&'static [f32]> {
    (crate::models::registry::cast::<Disney>(v).multiscatter != 0.0).then(|| &table().e[..])
}

/// (scale per channel, row, fy) of the compensation at the derived terms; zero when off.
pub fn folded(multiscatter: bool, spec0: DVec3, ax: f64, ay: f64) -> (DVec3, f64, f64) {
    if !multiscatter {
        return (DVec3::ZERO, 0.0, 0.0);
    }
    let fold = Fold::at(table(), (ax * ay).sqrt());
    let f = DVec3::from_array(spec0.to_array().map(|c| tint(schlick_average(c), fold.e_avg)));
    (f * fold.norm, fold.row as f64, fold.fy)
}

/// The compensation lobe of the twin at <N,L>, <N,V> (both > 0 where called).
pub fn lobe(d: &Derived, nl: f64, nv: f64) -> DVec3 {
    if d.ms_scale == DVec3::ZERO {
        return DVec3::ZERO;
    }
    d.ms_scale * table().loss(nl, nv, (d.ms_row as usize, d.ms_fy))
}
