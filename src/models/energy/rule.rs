//! Directional albedo tables: E(mu_o) = int f(L, V) <N,L> dw_L over the light hemisphere, by
//! product Gauss-Legendre in half-vector space (dw_L = 4 <V,H> dw_H), and the cosine-weighted
//! average E_avg = 2 int_0^1 E(mu) mu dmu by Gauss-Legendre in mu.
//!
//! Why this rule: a microfacet lobe is a function of theta_H alone at the scale of its width
//! (1e-4 rad for the narrowest accepted), wherever V is, so theta_H is cut into panels graded
//! geometrically toward the normal (each a quarter of the next): every lobe width from 1e-4 to
//! 1 rad meets panels of its own size without the rule knowing it. The horizon <N,L> = 0 is a
//! curve in H, theta_H = pi/4 + atan2(sin theta_V cos phi_H, <N,V>) / 2 (solved from
//! 2 <V,H><N,H> = <N,V>), so each phi_H integrates theta_H up to it: the integrand's kink at
//! the horizon sits on a panel end and the integrand inside is smooth. That limit turns
//! steeply near phi_H = pi/2 for grazing views (over a width of about <N,V>), so phi_H is
//! graded toward pi/2 (and 3 pi/2) too. Models that see only L, V and N are symmetric about
//! the plane of V and N and integrate phi_H over [0, pi] (twice).
use crate::models::geometry::tangent_frame;
use glam::DVec3;
use std::f64::consts::{FRAC_PI_2, FRAC_PI_4, PI};

/// The evaluation frame: N = +z with `tangent_frame`'s X and Y (eval::frame's).
fn frame() -> (DVec3, DVec3, DVec3) {
    let (x, y) = tangent_frame(DVec3::Z);
    (x, y, DVec3::Z)
}

/// Panel sizes shrink by this factor toward the normal (theta) and toward phi = pi/2.
const GRADING: f64 = 4.0;

/// A half-vector rule: Gauss-Legendre `order` nodes per panel, `theta_panels` graded panels
/// in theta_H, `phi_panels` graded panels per quarter turn of phi_H.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize)]
pub struct Rule {
    pub order: usize,
    pub theta_panels: usize,
    pub phi_panels: usize,
}

impl Rule {
    /// The rule `shadelab energy` uses (docs/energy.md: accuracy against time).
    pub const DEFAULT: Rule = Rule { order: 12, theta_panels: 5, phi_panels: 2 };

    /// Evaluations per view direction without kinks (each kink inside a panel adds `order`
    /// per phi_H node).
    pub fn nodes_per_view(&self, symmetric: bool) -> usize {
        let quarters = if symmetric { 2 } else { 4 };
        self.order * self.theta_panels * self.order * self.phi_panels * quarters
    }
}

/// Gauss-Legendre nodes and weights on [-1, 1] (Newton on the Legendre recurrence; exact to
/// rounding for the orders used here).
pub fn gauss_legendre(n: usize) -> Vec<(f64, f64)> {
    (0..n)
        .map(|i| {
            let mut x = (PI * (i as f64 + 0.75) / (n as f64 + 0.5)).cos();
            let mut dp = 1.0;
            for _ in 0..100 {
                let (mut p0, mut p1) = (1.0, x);
                for k in 2..=n {
                    let k = k as f64;
                    (p0, p1) = (p1, ((2.0 * k - 1.0) * x * p1 - (k - 1.0) * p0) / k);
                }
                let p = if n == 0 { 1.0 } else { p1 };
                let pm1 = if n == 1 { 1.0 } else { p0 };
                dp = n as f64 * (x * p - pm1) / (x * x - 1.0);
                let dx = p / dp;
                x -= dx;
                if dx.abs() < 1e-16 {
                    break;
                }
            }
            (x, 2.0 / ((1.0 - x * x) * dp * dp))
        })
        .collect()
}

/// The nodes of `gl` mapped to [a, b]: (x, weight).
fn panel(gl: &[(f64, f64)], a: f64, b: f64) -> impl Iterator<Item = (f64, f64)> + '_ {
    let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
    gl.iter().map(move |&(x, w)| (m + h * x, h * w))
}

/// [0, top] cut into `n` panels graded toward 0: [0, top g^-(n-1)], ..., [top / g, top].
fn graded(top: f64, n: usize) -> Vec<(f64, f64)> {
    let mut ends: Vec<f64> = (0..n).map(|k| top * GRADING.powi(-(k as i32))).collect();
    ends.push(0.0);
    ends.windows(2).map(|w| (w[1], w[0])).rev().collect()
}

/// The view direction at <N,V> = mu in the evaluation frame, in its X-N plane.
pub fn view(mu: f64) -> DVec3 {
    let (x, _, n) = frame();
    x * (1.0 - mu * mu).max(0.0).sqrt() + n * mu
}

/// Where a lobe's value kinks inside the hemisphere: functions of (<N,H>, <N,V>, <N,L>, <V,H>)
/// whose sign changes there (Cook-Torrance's G = min(1, a, b) switches branch where a = 1,
/// b = 1 or a = b). Gauss-Legendre converges only algebraically across a kink (2.2e-3 for
/// Cook-Torrance at order 12); with a panel end on it, as fast as inside a smooth lobe.
pub type KinkFn = fn(f64, f64, f64, f64) -> [f64; 3];

/// What the rule needs of the integrand besides its values.
#[derive(Clone, Copy, Debug, Default)]
pub struct Shape {
    /// It sees only L, V and N: symmetric about the plane of V and N (phi_H over [0, pi], twice).
    pub symmetric: bool,
    pub kinks: Option<KinkFn>,
}

impl Shape {
    pub const SYMMETRIC: Shape = Shape { symmetric: true, kinks: None };
}

/// Scan points per phi_H line when looking for kinks (then bisection to rounding).
const KINK_SCAN: usize = 256;

/// The theta_H in (0, top) where one of `kinks` changes sign along the line phi_H = phi, V at
/// <N,V> = mu in the X-N plane: a scan, then bisection.
fn kinks_on(kinks: KinkFn, mu: f64, sin_v: f64, phi: f64, top: f64) -> Vec<f64> {
    let s = sin_v * phi.cos();
    let at = |(st, ct): (f64, f64)| {
        let vh = s * st + mu * ct;
        kinks(ct, mu, 2.0 * vh * ct - mu, vh)
    };
    // The scan's sines and cosines by rotation (one sin_cos per line, not one per point: this
    // scan was most of a Cook-Torrance table's build); the bisection evaluates exactly.
    let step = top / KINK_SCAN as f64;
    let (sd, cd) = step.sin_cos();
    let mut sc = (0.0, 1.0);
    let mut vals = Vec::with_capacity(KINK_SCAN + 1);
    for _ in 0..=KINK_SCAN {
        vals.push(at(sc));
        sc = (sc.0 * cd + sc.1 * sd, sc.1 * cd - sc.0 * sd);
    }
    let mut out = Vec::new();
    for j in 0..3 {
        for (k, w) in vals.windows(2).enumerate() {
            let (fa, fb) = (w[0][j], w[1][j]);
            let p = fa * fb;
            if p.is_nan() || p >= 0.0 {
                continue;
            }
            let (mut a, mut b) = (step * k as f64, step * (k + 1) as f64);
            while b - a > 1e-13 * top {
                let m = 0.5 * (a + b);
                if m <= a || m >= b {
                    break;
                }
                if (at(m.sin_cos())[j] < 0.0) == (fa < 0.0) {
                    a = m;
                } else {
                    b = m;
                }
            }
            out.push(0.5 * (a + b));
        }
    }
    out
}

/// `panels` with each one cut at the points of `at` inside it.
fn cut(panels: Vec<(f64, f64)>, at: &[f64]) -> Vec<(f64, f64)> {
    let mut out = Vec::with_capacity(panels.len() + at.len());
    for (a, b) in panels {
        let mut ends: Vec<f64> = at.iter().copied().filter(|&t| t > a && t < b).collect();
        ends.sort_by(f64::total_cmp);
        let mut lo = a;
        for t in ends.into_iter().chain(std::iter::once(b)) {
            out.push((lo, t));
            lo = t;
        }
    }
    out
}

/// The (L, weight) pairs whose sum of f(L, V) weight is E at <N,V> = mu (`view(mu)`); weight
/// holds <N,L>, the Jacobian 4 <V,H> and the area element sin theta_H.
pub fn nodes(mu: f64, rule: &Rule, shape: &Shape) -> Vec<(DVec3, f64)> {
    let symmetric = shape.symmetric;
    let (x, y, n) = frame();
    let v = view(mu);
    let sin_v = (1.0 - mu * mu).max(0.0).sqrt();
    let gl = gauss_legendre(rule.order);
    // phi_H over [0, pi/2] graded toward pi/2, mirrored onto [pi/2, pi], then [pi, 2 pi].
    // A kinked lobe gets one more phi_H panel per quarter: its kink curves' roots enter and
    // leave the theta_H range along phi_H, which the inner integral feels as kinks in phi_H
    // (Cook-Torrance's textbook form at mu = 1/64: 1.8e-4 with 2 panels, 2.5e-6 with 3).
    let phi_panels = rule.phi_panels + usize::from(shape.kinks.is_some());
    let quarter: Vec<(f64, f64)> =
        graded(FRAC_PI_2, phi_panels).into_iter().flat_map(|(a, b)| panel(&gl, a, b).collect::<Vec<_>>()).collect();
    let mut phis: Vec<(f64, f64)> = quarter.iter().map(|&(p, w)| (FRAC_PI_2 - p, w)).collect();
    phis.extend(quarter.iter().map(|&(p, w)| (FRAC_PI_2 + p, w)));
    if symmetric {
        phis.iter_mut().for_each(|q| q.1 *= 2.0);
    } else {
        let half = phis.clone();
        phis.extend(half.iter().map(|&(p, w)| (p + PI, w)));
    }
    let mut out = Vec::with_capacity(rule.nodes_per_view(symmetric));
    for &(phi, wp) in &phis {
        let top = FRAC_PI_4 + 0.5 * (sin_v * phi.cos()).atan2(mu);
        let mut panels = graded(top, rule.theta_panels);
        if let Some(k) = shape.kinks {
            panels = cut(panels, &kinks_on(k, mu, sin_v, phi, top));
        }
        for (a, b) in panels {
            for (t, wt) in panel(&gl, a, b) {
                let (st, ct) = t.sin_cos();
                let h = x * (st * phi.cos()) + y * (st * phi.sin()) + n * ct;
                let vh = v.dot(h);
                let l = h * (2.0 * vh) - v;
                let nl = l.dot(n).max(0.0);
                out.push((l, wt * wp * st * 4.0 * vh * nl));
            }
        }
    }
    out
}

/// Gauss-Legendre nodes in mu for E_avg: (mu, weight) with the weight holding 2 mu, on three
/// panels graded toward grazing (where E turns fastest).
pub fn average_nodes(order: usize) -> Vec<(f64, f64)> {
    let gl = gauss_legendre(order);
    [(0.0, 0.125), (0.125, 0.5), (0.5, 1.0)]
        .iter()
        .flat_map(|&(a, b)| panel(&gl, a, b).map(|(m, w)| (m, 2.0 * m * w)).collect::<Vec<_>>())
        .collect()
}

/// An f64 evaluation of one lobe at (V, L) pairs in the evaluation frame.
pub type Pairs<'a> = dyn Fn(&[(DVec3, DVec3)]) -> Vec<DVec3> + Sync + 'a;
/// The same at a roughness r: (r, pairs).
pub type Lobe<'a> = dyn Fn(f64, &[(DVec3, DVec3)]) -> Vec<DVec3> + Sync + 'a;

/// E at each of `mus` from an f64 evaluation at (V, L) pairs, the views in parallel.
pub fn albedo_of(eval: &Pairs<'_>, mus: &[f64], rule: &Rule, shape: &Shape) -> Vec<DVec3> {
    use rayon::prelude::*;
    mus.par_iter()
        .map(|&mu| {
            let v = view(mu);
            let (pairs, weights): (Vec<(DVec3, DVec3)>, Vec<f64>) = nodes(mu, rule, shape).into_iter().map(|(l, w)| ((v, l), w)).unzip();
            eval(&pairs).iter().zip(&weights).map(|(f, w)| *f * *w).sum()
        })
        .collect()
}

/// The table's view cosines: texel centres (i + 0.5) / res, as a linearly filtered texture
/// reads them.
pub fn table_mu(res: usize) -> Vec<f64> {
    (0..res).map(|i| (i as f64 + 0.5) / res as f64).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gauss_legendre_integrates_polynomials_exactly() {
        for n in [1, 2, 5, 8, 12] {
            let gl = gauss_legendre(n);
            for k in 0..2 * n {
                let got: f64 = gl.iter().map(|(x, w)| w * x.powi(k as i32)).sum();
                let want = if k % 2 == 1 { 0.0 } else { 2.0 / (k as f64 + 1.0) };
                assert!((got - want).abs() < 1e-14, "n {n} k {k}: {got} against {want}");
            }
        }
    }

    #[test]
    fn a_constant_brdf_reflects_pi_times_itself() {
        // int <N,L> dw = pi over the hemisphere, at every view (the horizon limit in H is exact).
        for mu in [0.02, 0.3, 0.7, 1.0] {
            for symmetric in [false, true] {
                let e: f64 = nodes(mu, &Rule::DEFAULT, &Shape { symmetric, kinks: None }).iter().map(|n| n.1).sum();
                assert!((e / PI - 1.0).abs() < 1e-10, "mu {mu}: {e}");
            }
        }
        let avg: f64 = average_nodes(8).iter().map(|a| a.1).sum();
        assert!((avg - 1.0).abs() < 1e-14);
    }
}
