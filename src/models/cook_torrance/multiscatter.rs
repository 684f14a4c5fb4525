//! `multiscatter = true`: Kulla and Conty's 2017 compensation, f_ms = albedo F_ms (1 -
//! E(<N,L>))(1 - E(<N,V>)) / (pi (1 - E_avg)), of the textbook lobe (`normalized`: normalised
//! Beckmann, the sheet's G, 4 <N,L><N,V>), whose E is the loss between microfacets alone (E -> 1
//! as m -> 0). The sheet's form is that lobe times pi <N,L> / denominator, so its compensation
//! is f_ms times the same: the lobe it rescales, compensated, rescaled. E is the table of
//! `models::energy` for the textbook F = 1 lobe over m (built once per process from the twin,
//! its G's kinks panel ends of the rule, cached beside the compiled shaders); F_ms = F_avg^2
//! E_avg / (1 - F_avg (1 - E_avg)) with Schlick's F_avg = r0 + (1 - r0)/21.
use super::{get_radiance, CookTorrance};
use crate::models::energy::{self, rule, schlick_average, tint, Fold, Table};
use crate::models::Geometry;
use glam::DVec3;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// The textbook F = 1 lobe (albedo 1, r0 1, uncompensated) at m.
fn white(m: f64) -> CookTorrance {
    CookTorrance { albedo: DVec3::ONE, m, r0: 1.0, denominator: 4.0, normalized: 1.0, multiscatter: 0.0 }
}

/// The table of the textbook F = 1 lobe over m, once per process.
pub fn table() -> &'static Table {
    static T: OnceLock<Table> = OnceLock::new();
    T.get_or_init(|| {
        let (x, y) = crate::models::tangent_frame(DVec3::Z);
        let shape = rule::Shape { symmetric: true, kinks: Some(super::kinks) };
        energy::cached(
            "cook-torrance normalized F=1",
            &|m, pairs| {
                let p = white(m);
                pairs.iter().map(|&(v, l)| get_radiance(&p, &Geometry::with_frame(v, l, DVec3::Z, x, y)).x).map(DVec3::splat).collect()
            },
            &shape,
        )
    })
}

/// The region the GLSL reads: E of the table, `e[k * RES_MU + i]`.
pub fn region(v: &[f64]) -> Option<&'static [f32]> {
    (crate::models::registry::cast::<CookTorrance>(v).multiscatter != 0.0).then(|| &table().e[..])
}

/// What the GLSL receives: (scale, row, fy), scale = albedo F_ms / (pi (1 - E_avg~)) for the
/// textbook form, times pi / denominator for the sheet's (whose <N,L> the shader multiplies
/// in); zero where the key is off.
pub fn folded(p: &CookTorrance) -> (DVec3, f64, f64) {
    if p.multiscatter == 0.0 {
        return (DVec3::ZERO, 0.0, 0.0);
    }
    let fold = Fold::at(table(), p.m);
    let form = if p.normalized != 0.0 { 1.0 } else { PI / p.denominator };
    (p.albedo * (tint(schlick_average(p.r0), fold.e_avg) * fold.norm * form), fold.row as f64, fold.fy)
}

/// The compensation lobe of the twin at <N,L>, <N,V> (0 unless both are above the horizon).
pub fn lobe(p: &CookTorrance, nl: f64, nv: f64) -> DVec3 {
    if p.multiscatter == 0.0 || !(nl > 0.0 && nv > 0.0) {
        return DVec3::ZERO;
    }
    let (scale, k, fy) = folded(p);
    let form = if p.normalized != 0.0 { 1.0 } else { nl };
    scale * (table().loss(nl, nv, (k as usize, fy)) * form)
}
