//! Directional albedo tables by the half-vector rule of `models::energy::rule` (see there why
//! that rule): E at view cosines through any batch evaluation, and E_avg.
pub use crate::models::energy::rule::*;
use crate::Result;
use glam::DVec3;

/// E at each of `mus`, per channel: one batch of `eval` over every node of every view.
pub fn albedo(eval: &super::PairEval, mus: &[f64], rule: &Rule, shape: &Shape) -> Result<Vec<DVec3>> {
    let mut pairs = Vec::with_capacity(rule.nodes_per_view(shape.symmetric) * mus.len());
    let mut weights = Vec::with_capacity(pairs.capacity());
    // Views differ in node count where a kink cuts a panel.
    let mut ends = Vec::with_capacity(mus.len());
    for &mu in mus {
        let v = view(mu);
        for (l, w) in nodes(mu, rule, shape) {
            pairs.push((v, l));
            weights.push(w);
        }
        ends.push(pairs.len());
    }
    let f = eval(&pairs)?;
    let mut start = 0;
    Ok(ends
        .iter()
        .map(|&end| {
            let e = f[start..end].iter().zip(&weights[start..end]).map(|(f, w)| *f * *w).sum();
            start = end;
            e
        })
        .collect())
}

/// E at the table's `mus` and E_avg (from `avg_order` Gauss-Legendre nodes per panel in mu),
/// in one batch.
pub fn albedo_and_average(
    eval: &super::PairEval,
    mus: &[f64],
    rule: &Rule,
    avg_order: usize,
    shape: &Shape,
) -> Result<(Vec<DVec3>, DVec3)> {
    let avg = average_nodes(avg_order);
    let all: Vec<f64> = mus.iter().copied().chain(avg.iter().map(|a| a.0)).collect();
    let e = albedo(eval, &all, rule, shape)?;
    let e_avg = e[mus.len()..].iter().zip(&avg).map(|(e, (_, w))| *e * *w).sum();
    Ok((e[..mus.len()].to_vec(), e_avg))
}
