//! `multiscatter = true`: Kulla and Conty's 2017 compensation of the energy that single
//! scattering drops, f_ms = F_ms (1 - E(<N,L>))(1 - E(<N,V>)) / (pi (1 - E_avg)), added to the
//! specular lobe (times ks). E is the table of `models::energy` for GGX's F = 1 lobe (built
//! once per process from the twin, cached beside the compiled shaders); the GLSL reads the
//! same f32 values from its region of the params buffer (`Builtin::region`). F_ms =
//! F_avg^2 E_avg / (1 - F_avg (1 - E_avg)) is Kulla and Conty's tint, with F_avg = 2 int F mu
//! dmu of this model's own dielectric Fresnel term (1 with Fresnel off, where F_ms = 1).
use super::{fresnel, get_radiance, Ggx};
use crate::models::energy::{self, rule, Table};
use crate::models::Geometry;
use glam::DVec3;
use std::sync::OnceLock;

/// GGX's F = 1 lobe (ks = 1, kd = 0, fresnel off, uncompensated) at alpha.
pub fn white(alpha: f64) -> Ggx {
    Ggx { kd: 0.0, ks: 1.0, alpha, ior: 2.0, fresnel: 0.0, multiscatter: 0.0 }
}

/// The table of GGX's F = 1 lobe over alpha, once per process.
pub fn table() -> &'static Table {
    static T: OnceLock<Table> = OnceLock::new();
    T.get_or_init(|| {
        let (x, y) = crate::models::tangent_frame(DVec3::Z);
        energy::cached("ggx F=1", &|alpha, pairs| {
            let p = white(alpha);
            pairs.iter().map(|&(v, l)| get_radiance(&p, &Geometry::with_frame(v, l, DVec3::Z, x, y))).collect()
        }, &rule::Shape::SYMMETRIC)
    })
}

/// The region the GLSL reads: E of the table, `e[k * RES_MU + i]`.
pub fn region(v: &[f64]) -> Option<&'static [f32]> {
    (crate::models::registry::cast::<Ggx>(v).multiscatter != 0.0).then(|| &table().e[..])
}

/// 2 int_0^1 F(mu) mu dmu of the dielectric Fresnel term (Gauss-Legendre, 3 x 16 nodes: F is
/// smooth in mu on [0, 1]). The twin folds it on every evaluation (it receives the declared
/// values), so the nodes are built once and the last ior's average is kept per thread: a
/// render or a table evaluates one parameter set many times.
pub fn f_avg(ior: f64) -> f64 {
    static NODES: OnceLock<Vec<(f64, f64)>> = OnceLock::new();
    thread_local!(static LAST: std::cell::Cell<Option<(u64, f64)>> = const { std::cell::Cell::new(None) });
    LAST.with(|last| match last.get() {
        Some((bits, v)) if bits == ior.to_bits() => v,
        _ => {
            let v = NODES.get_or_init(|| rule::average_nodes(16)).iter().map(|&(mu, w)| w * fresnel(mu, ior)).sum();
            last.set(Some((ior.to_bits(), v)));
            v
        }
    })
}

pub use crate::models::energy::tint;

/// What the GLSL receives: (scale, row, fy), scale = ks F_ms / (pi (1 - E_avg~)) (0 where
/// E_avg~ is 1, the mirror's limit, or the key is off) and the table's r coordinate at alpha.
pub fn folded(p: &Ggx) -> (f64, f64, f64) {
    if p.multiscatter == 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let fold = energy::Fold::at(table(), p.alpha);
    let f = if p.fresnel != 0.0 { tint(f_avg(p.ior), fold.e_avg) } else { 1.0 };
    (p.ks * f * fold.norm, fold.row as f64, fold.fy)
}

/// The compensation lobe of the twin at <N,L>, <N,V> (both >= 0).
pub fn lobe(p: &Ggx, nl: f64, nv: f64) -> f64 {
    let (scale, k, fy) = folded(p);
    if scale == 0.0 {
        return 0.0;
    }
    scale * table().loss(nl, nv, (k as usize, fy))
}
