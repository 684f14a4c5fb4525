//! Spot checks of a table's cells: the f64 CPU twin integrated by another algorithm (adaptive
//! Gauss-Legendre over (cos theta_L, phi_L) cells, `eval::quadrature`, the half-vector nodes
//! with the largest values as its hints), or for a model without a twin the device at f64
//! with a finer half-vector rule.
use super::{at, shape, Options, Subject, Table};
use crate::base::precision::Precision;
use crate::eval::energy::{albedo, nodes, view, Rule};
use crate::eval::quadrature::{integrate, Cell, Hint};
use crate::models::{Brdf, Geometry, Lit};
use crate::pass::GpuShader;
use crate::Result;
use glam::DVec3;
use rayon::prelude::*;
use serde::Serialize;
use std::f64::consts::TAU;

/// One cell of the table against its reference.
#[derive(Clone, Debug, Serialize)]
pub struct SpotCheck {
    pub mu: f64,
    /// None: a subject without a parameter.
    pub r: Option<f64>,
    pub table: [f64; 3],
    pub reference: [f64; 3],
    /// The largest |table / reference - 1| over the channels.
    pub relative: f64,
}

/// The cells checked: the four corners, the centre and two between (`rows` of them in r).
fn cells(res: usize, rows: usize) -> Vec<(usize, usize)> {
    let (a, m, b) = (0, res / 2, res - 1);
    let mut v = vec![(a, a), (a, b), (b, a), (b, b), (m, m), (res / 4, res / 4), (3 * res / 4, res / 4)];
    v.iter_mut().for_each(|c| c.0 = c.0.min(rows - 1));
    v.sort_unstable();
    v.dedup();
    v
}

/// E of `b` at `mu` by the adaptive quadrature over the f64 twin, hinted by the largest of the
/// half-vector rule's node values.
pub fn independent_albedo(b: &Brdf, mu: f64) -> DVec3 {
    let (x, y, n) = crate::eval::frame();
    let v = view(mu);
    let f = |l: DVec3| b.eval(&Lit::NONE, &Geometry::with_frame(v, l, n, x, y));
    let mut near: Vec<(DVec3, f64)> =
        nodes(mu, &Rule::DEFAULT, &shape(b)).into_iter().map(|(l, _)| (l, f(l).max_element() * l.z.max(0.0))).collect();
    near.sort_by(|a, b| b.1.total_cmp(&a.1));
    near.truncate(64);
    let (nu, np) = (4, 8);
    let grid: Vec<Cell> = (0..nu * np)
        .map(|k| {
            let (i, j) = (k / np, k % np);
            Cell {
                u: (i as f64 / nu as f64, (i + 1) as f64 / nu as f64),
                phi: (j as f64 * TAU / np as f64, (j + 1) as f64 * TAU / np as f64),
            }
        })
        .collect();
    let channel = |c: usize| {
        let g = |l: DVec3| if l.z > 0.0 { f(l)[c] * l.z } else { 0.0 };
        grid.par_iter()
            .map(|cell| {
                let hints: Vec<Hint> = near
                    .iter()
                    .map(|&(l, _)| Hint::new(l, g(l)))
                    .filter(|h| (cell.u.0..=cell.u.1).contains(&h.u) && (cell.phi.0..=cell.phi.1).contains(&h.phi))
                    .collect();
                integrate(&g, *cell, &hints, 1e-12)
            })
            .sum::<f64>()
    };
    DVec3::new(channel(0), channel(1), channel(2))
}

/// The spot checks of `t` and what they were held to.
pub fn spot_check(gpu: Option<&GpuShader>, s: &Subject, o: &Options, t: &Table) -> Result<(Vec<SpotCheck>, String)> {
    let twin = s.brdf.model.has_cpu_twin();
    let finer = Rule { order: o.rule.order + 4, theta_panels: o.rule.theta_panels + 2, phi_panels: o.rule.phi_panels + 1 };
    let mut out = Vec::new();
    for (k, i) in cells(o.res, t.e.len()) {
        let r = t.r.get(k).copied();
        let b = r.map_or_else(|| s.brdf.clone(), |r| at(s, r));
        let reference = match (twin, gpu) {
            (true, _) | (false, None) => independent_albedo(&b, t.mu[i]),
            (false, Some(g)) => {
                let p = if g.supports(Precision::F64) { Precision::F64 } else { Precision::F32 };
                albedo(&super::pair_eval(Some(g), &b, p), &[t.mu[i]], &finer, &shape(&b))?[0]
            }
        };
        let table = DVec3::from_array(t.e[k][i]);
        let relative = ((table - reference).abs() / reference.abs().max(DVec3::splat(1e-300))).max_element();
        out.push(SpotCheck { mu: t.mu[i], r, table: table.to_array(), reference: reference.to_array(), relative });
    }
    let what = if twin {
        "the f64 CPU twin, adaptive Gauss-Legendre over (cos theta_L, phi_L) (eval::quadrature, tolerance 1e-12 per cell)".to_string()
    } else {
        format!(
            "no f64 twin: the device at f64 with a finer half-vector rule ({} x {} x {})",
            finer.order, finer.theta_panels, finer.phi_panels
        )
    };
    Ok((out, what))
}
