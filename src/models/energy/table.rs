//! A multiple-scattering compensation's table: E(mu, r) of a lobe with its Fresnel term 1 and
//! E_avg(r), on nodes uniform in ln mu over [MIN, 1] and in ln r over [MIN, 1], both ends
//! included, read bilinearly in (ln mu, ln r) and clamped. Log-log because at grazing views a
//! narrow lobe's loss is a function of about r / mu (r tan theta_V): a sigmoid along the
//! diagonals of that plane, as smooth at mu = 0.05, r = 0.01 as at 1, 1 (a bilinear reading in
//! sqrt mu and sqrt r, tried first, missed the furnace bound there at 64 x 64). The values are
//! held as f32 (what a shader would read); E_avg is the average of the
//! interpolant itself (2 int E~(mu) mu dmu, exact for the piecewise-linear E~), so that the
//! compensated furnace is 1 + (E - E~)(mu_o): its error is the interpolation's alone.
use super::rule::{albedo_of, gauss_legendre, Lobe, Rule, Shape};
use glam::DVec3;

/// The table's nodes per axis.
pub const RES_MU: usize = 128;
pub const RES_R: usize = 128;
/// The smallest node of either axis, 2^-10 (a literal every precision holds exactly); below it
/// (and above 1) the reading clamps.
pub const MIN: f64 = 1.0 / 1024.0;

#[derive(Clone, Debug, PartialEq)]
pub struct Table {
    /// E at (mu_i, r_k): `e[k * RES_MU + i]`, mu_i = node(i, RES_MU), r_k = node(k, RES_R).
    pub e: Vec<f32>,
    pub e_avg: Vec<f32>,
}

/// The i-th of `res` nodes: MIN^(1 - i / (res - 1)).
pub fn node(i: usize, res: usize) -> f64 {
    MIN.powf(1.0 - i as f64 / (res - 1) as f64)
}

/// A node index and the weight of the next along an axis of `res` nodes: (i, t - t_i in
/// units of the spacing), clamped.
pub fn coord(t: f64, res: usize) -> (usize, f64) {
    let u = (t.max(MIN).ln() - MIN.ln()) / -MIN.ln();
    let x = (u * (res - 1) as f64).clamp(0.0, (res - 1) as f64);
    let i = (x as usize).min(res - 2);
    (i, x - i as f64)
}

impl Table {
    /// Builds it from `lobe(r)`, the F = 1 lobe's f64 evaluation at (V, L) pairs.
    pub fn build(lobe: &Lobe<'_>, rule: &Rule, shape: &Shape) -> Table {
        let mus: Vec<f64> = (0..RES_MU).map(|i| node(i, RES_MU)).collect();
        let mut e = Vec::with_capacity(RES_MU * RES_R);
        for k in 0..RES_R {
            let r = node(k, RES_R);
            e.extend(albedo_of(&|p: &[(DVec3, DVec3)]| lobe(r, p), &mus, rule, shape).iter().map(|v| v.x as f32));
        }
        let e_avg = (0..RES_R).map(|k| average(&e[k * RES_MU..(k + 1) * RES_MU]) as f32).collect();
        Table { e, e_avg }
    }

    /// E~ at (mu, r), bilinear in (ln mu, ln r).
    pub fn e(&self, mu: f64, r: f64) -> f64 {
        self.e_at(mu, coord(r, RES_R))
    }

    /// E~ at mu and the r coordinate (k, fy) of `coord(r, RES_R)` (what a unit folds on the
    /// host: its roughness is a parameter).
    pub fn e_at(&self, mu: f64, (k, fy): (usize, f64)) -> f64 {
        let (i, fx) = coord(mu, RES_MU);
        let at = |k: usize, i: usize| self.e[k * RES_MU + i] as f64;
        let lo = at(k, i) + (at(k, i + 1) - at(k, i)) * fx;
        let hi = at(k + 1, i) + (at(k + 1, i + 1) - at(k + 1, i)) * fx;
        lo + (hi - lo) * fy
    }

    /// (1 - E~(nl))(1 - E~(nv)) at the r coordinate `r`: the product first, symmetric in
    /// (nl, nv) to the last bit (as the GLSL's energy_table_loss).
    pub fn loss(&self, nl: f64, nv: f64, r: (usize, f64)) -> f64 {
        (1.0 - self.e_at(nl, r)) * (1.0 - self.e_at(nv, r))
    }

    /// E_avg~ at r, linear in ln r.
    pub fn e_avg(&self, r: f64) -> f64 {
        let (k, fy) = coord(r, RES_R);
        let (a, b) = (self.e_avg[k] as f64, self.e_avg[k + 1] as f64);
        a + (b - a) * fy
    }

    /// The compensation lobe's value without its tint: (1 - E~(mu_i))(1 - E~(mu_o)) / (pi (1 -
    /// E_avg~)), 0 where E_avg~ is 1 (the mirror's limit, where 1 - E~ is 0 too).
    pub fn lobe(&self, nl: f64, nv: f64, r: f64) -> f64 {
        super::Fold::at(self, r).lobe(self, nl, nv)
    }

    /// Its payload in the cache: f32 little-endian, E then E_avg.
    pub fn to_bytes(&self) -> Vec<u8> {
        self.e.iter().chain(&self.e_avg).flat_map(|v| v.to_le_bytes()).collect()
    }
    pub fn from_bytes(b: &[u8]) -> Option<Table> {
        if b.len() != 4 * (RES_MU * RES_R + RES_R) {
            return None;
        }
        let v: Vec<f32> = b.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
        let e = v[..RES_MU * RES_R].to_vec();
        (v.iter().all(|x| x.is_finite())).then(|| Table { e_avg: v[RES_MU * RES_R..].to_vec(), e })
    }
}

/// 2 int_0^1 E~(mu) mu dmu for E~ constant below MIN and linear in t = ln mu between the
/// nodes: E_0 MIN^2 + 2 int E~(t) e^(2t) dt, 6 Gauss-Legendre nodes per segment (e^(2t) over a
/// segment of 0.11 is a polynomial to rounding at that order).
fn average(row: &[f32]) -> f64 {
    let gl = gauss_legendre(6);
    let n = row.len();
    let mut sum = row[0] as f64 * MIN * MIN;
    let t = |i: usize| node(i, n).ln();
    for i in 0..n - 1 {
        let (a, b) = (t(i), t(i + 1));
        let (m, h) = (0.5 * (a + b), 0.5 * (b - a));
        for &(x, w) in &gl {
            let u = m + h * x;
            let e = row[i] as f64 + (row[i + 1] as f64 - row[i] as f64) * (u - a) / (b - a);
            sum += h * w * 2.0 * e * (2.0 * u).exp();
        }
    }
    sum
}
