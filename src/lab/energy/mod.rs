//! `shadelab energy`: a BRDF's directional albedo E(mu_o, r) over a grid of view cosines and
//! one parameter r (roughness), and its cosine-weighted average E_avg(r), the BRDF evaluated on
//! the device in f32 at the nodes of `eval::energy`'s half-vector rule; cells spot-checked
//! against the f64 CPU twin integrated independently (`quadrature::integrate`, adaptive in
//! (cos theta_L, phi_L)); the table in the forms engines load (`write`). A subject without a
//! parameter (a MERL table) has one row, E(mu) and its E_avg, and no r.
pub mod bench;
mod check;
pub mod subject;
mod write;
mod write_row;

pub use check::{independent_albedo as check_albedo, spot_check, SpotCheck};
pub use subject::{load, Subject};
pub(crate) use write::{e_lines, e_mu_plot, mean};
pub use write::{file_names, write};

use crate::base::precision::Precision;
use crate::eval::energy::{albedo_and_average, table_mu, Rule, Shape};
use crate::models::{Brdf, Geometry, Lit};
use crate::pass::GpuShader;
use crate::Result;
use glam::DVec3;
use serde::Serialize;

/// The largest `--res`.
pub const MAX_RES: usize = 1024;
/// Values above 1 by more than this are energy gained, not rounding or quadrature error.
pub const GAIN_TOLERANCE: f64 = 1e-4;

/// What `energy` tabulates and how finely.
#[derive(Clone, Debug)]
pub struct Options {
    pub range: (f64, f64),
    pub res: usize,
    pub rule: Rule,
    /// Gauss-Legendre nodes per panel in mu for E_avg.
    pub avg_order: usize,
}

impl Default for Options {
    fn default() -> Self {
        Options { range: (0.01, 1.0), res: 32, rule: Rule::DEFAULT, avg_order: 8 }
    }
}

/// The table: `e[k][i]` is E at r[k], mu[i], per channel; without a parameter `r` is empty
/// and `e` and `e_avg` have one row.
#[derive(Clone, Debug, Serialize)]
pub struct Table {
    pub mu: Vec<f64>,
    pub r: Vec<f64>,
    pub e: Vec<Vec<[f64; 3]>>,
    pub e_avg: Vec<[f64; 3]>,
}

impl Table {
    /// The largest value of E and E_avg over the table.
    pub fn max(&self) -> f64 {
        self.e.iter().flatten().chain(&self.e_avg).flat_map(|c| c.iter().copied()).fold(f64::NEG_INFINITY, f64::max)
    }
    /// The BRDF reflects more than it receives somewhere (above 1 by more than GAIN_TOLERANCE).
    pub fn gains_energy(&self) -> bool {
        self.max() > 1.0 + GAIN_TOLERANCE
    }
    /// Refuses a table that gains energy as the base of a multiple-scattering compensation:
    /// (1 - E) < 0 would subtract light where the lobe should add it.
    pub fn for_compensation(&self, subject: &str) -> Result<()> {
        if self.gains_energy() {
            let message = format!(
                "gains energy: its directional albedo reaches {:.6}, above 1 by more than {GAIN_TOLERANCE:e}; a multiple-scattering compensation adds (1 - E) and is refused for it (fix the BRDF's normalisation first)",
                self.max()
            );
            return Err(crate::Error::Setting { file: subject.into(), message });
        }
        Ok(())
    }
    /// One number per cell where the three channels agree (a white table), else three.
    pub fn channels(&self) -> usize {
        let grey = self.e.iter().flatten().chain(&self.e_avg).all(|c| c[0] == c[1] && c[1] == c[2]);
        if grey {
            1
        } else {
            3
        }
    }
}

/// The parameter's values: texel centres of `res` cells over the range.
pub fn table_r(range: (f64, f64), res: usize) -> Vec<f64> {
    table_mu(res).iter().map(|t| range.0 + t * (range.1 - range.0)).collect()
}

/// The subject with its parameter at `r` (without a parameter: the subject as it is).
pub fn at(s: &Subject, r: f64) -> Brdf {
    let mut b = s.brdf.clone();
    if s.param.is_some() {
        b.values[s.offset] = r;
    }
    b
}

/// The rows of the table: the parameter's values, or one row (None) without a parameter.
pub fn rows(s: &Subject, o: &Options) -> Vec<Option<f64>> {
    match s.param {
        Some(_) => table_r(o.range, o.res).into_iter().map(Some).collect(),
        None => vec![None],
    }
}

/// What the rule needs of `b`: models that see only L, V and N are symmetric about the plane
/// of V and N; a built-in may declare where its value kinks.
pub fn shape(b: &Brdf) -> Shape {
    Shape { symmetric: !b.model.frame, kinks: b.model.builtin().and_then(|u| u.kinks) }
}

/// An evaluation of one BRDF at (V, L) pairs: on the device at `precision`, else (None) the
/// f64 CPU twin.
pub fn pair_eval<'a>(
    gpu: Option<&'a GpuShader>,
    b: &'a Brdf,
    precision: Precision,
) -> impl Fn(&[(DVec3, DVec3)]) -> Result<Vec<DVec3>> + 'a {
    let (x, y, n) = crate::eval::frame();
    move |pairs: &[(DVec3, DVec3)]| match gpu {
        Some(g) => {
            let framed: Vec<[DVec3; 5]> = pairs.iter().map(|&(v, l)| [v, l, n, x, y]).collect();
            Ok(g.eval_brdf(b, &framed, precision)?)
        }
        None => {
            use rayon::prelude::*;
            Ok(pairs.par_iter().map(|&(v, l)| b.eval(&Lit::NONE, &Geometry::with_frame(v, l, n, x, y))).collect())
        }
    }
}

/// The table of `s` over `o`: each r one batch on the device at `precision` (None: the f64
/// CPU twin); `bar` counts the r values.
pub fn table(gpu: Option<&GpuShader>, s: &Subject, o: &Options, precision: Precision, bar: &indicatif::ProgressBar) -> Result<Table> {
    counted_table(gpu, s, o, precision, bar).map(|(t, _)| t)
}

/// `table` and the evaluations it took (counted as they are made: a kinked lobe's node count
/// varies by view).
fn counted_table(
    gpu: Option<&GpuShader>,
    s: &Subject,
    o: &Options,
    precision: Precision,
    bar: &indicatif::ProgressBar,
) -> Result<(Table, usize)> {
    let mu = table_mu(o.res);
    let mut evaluations = 0;
    let ks = rows(s, o);
    bar.set_length(ks.len() as u64);
    let mut e = Vec::with_capacity(ks.len());
    let mut e_avg = Vec::with_capacity(ks.len());
    for rk in &ks {
        let b = rk.map_or_else(|| s.brdf.clone(), |r| at(s, r));
        let eval = pair_eval(gpu, &b, precision);
        let count = std::sync::atomic::AtomicUsize::new(0);
        let counted = |p: &[(DVec3, DVec3)]| {
            count.fetch_add(p.len(), std::sync::atomic::Ordering::Relaxed);
            eval(p)
        };
        let (ek, ak) = albedo_and_average(&counted, &mu, &o.rule, o.avg_order, &shape(&b))?;
        evaluations += count.into_inner();
        e.push(ek.iter().map(|v| v.to_array()).collect());
        e_avg.push(ak.to_array());
        bar.inc(1);
    }
    Ok((Table { mu, r: ks.into_iter().flatten().collect(), e, e_avg }, evaluations))
}

/// Everything one run found, as energy.json holds it.
#[derive(Clone, Debug, Serialize)]
pub struct EnergyReport {
    pub date: String,
    pub machine: String,
    pub device: String,
    pub subject: String,
    pub model: String,
    /// The parameter the rows run over and its range; None for a subject without one (a MERL
    /// table: one row, E(mu) alone).
    pub param: Option<String>,
    pub range: Option<[f64; 2]>,
    pub res: usize,
    pub rule: Rule,
    pub avg_order: usize,
    /// What a cell's number is per: "one value (the channels agree)" or "r, g, b".
    pub colour: String,
    pub evaluated: &'static str,
    pub seconds: f64,
    pub evaluations: usize,
    pub max: f64,
    pub gains_energy: bool,
    pub spot_checks: Vec<SpotCheck>,
    /// What the spot checks were held against.
    pub reference: String,
    pub table: Table,
}

/// The table on the device in f32 with its spot checks and timing.
pub fn run(gpu: &GpuShader, s: &Subject, o: &Options, bar: &indicatif::ProgressBar) -> Result<EnergyReport> {
    let t0 = std::time::Instant::now();
    let (table, evaluations) = counted_table(Some(gpu), s, o, Precision::F32, bar)?;
    let seconds = t0.elapsed().as_secs_f64();
    let (spot_checks, reference) = spot_check(Some(gpu), s, o, &table)?;
    Ok(EnergyReport {
        date: crate::lab::bench::today(),
        machine: crate::lab::bench::machine_description(),
        device: gpu.ctx.info().name.clone(),
        subject: s.name.clone(),
        model: s.brdf.label(),
        param: s.param.map(|p| p.key.to_string()),
        range: s.param.map(|_| [o.range.0, o.range.1]),
        res: o.res,
        rule: o.rule,
        avg_order: o.avg_order,
        colour: if table.channels() == 1 { "one value (the three channels agree)".into() } else { "r, g, b".into() },
        evaluated: "the BRDF on the device in f32, summed on the host in f64",
        seconds,
        evaluations,
        max: table.max(),
        gains_energy: table.gains_energy(),
        spot_checks,
        reference,
        table,
    })
}
