//! The report's Energy section: for a subject with a roughness-like parameter (the one
//! `energy::subject::find_param` finds) its directional albedo E(mu) at a few values of it and
//! E_avg against it, at the subject's other values as they are, from `energy::table` on the
//! device in f32 at a modest resolution; for a MERL table its one E(mu) row. Any other subject
//! gets one line saying why it has none.
use super::{slug, ExploreReport, SubjectViews};
use crate::base::precision::Precision;
use crate::figure::plot::{self, LinePlot, Mark, Series, PALETTE};
use crate::lab::energy::{self, e_lines, e_mu_plot, mean, Table};
use crate::models::energy::rule::Rule;
use crate::models::{Body, Brdf, Param};
use crate::pass::GpuShader;
use crate::Result;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// Cells per side of the table (mu and the parameter): enough for the curves' shapes.
pub const RES: usize = 16;
/// The parameter's range where its bounds allow: `shadelab energy`'s default.
const RANGE: (f64, f64) = (0.01, 1.0);
/// The half-vector rule at order 8 rather than `shadelab energy`'s 12: 44 % of the evaluations,
/// at a plot's accuracy (largest error 1.2e-4 over a 32 x 32 GGX table, docs/energy.md).
pub const RULE: Rule = Rule { order: 8, ..Rule::DEFAULT };
/// Curves of the table drawn in e_mu (every few rows), besides the subject's own.
const CURVES: usize = 6;
/// The subject's own curve and mark.
const OWN: [u8; 3] = [0, 0, 0];

#[derive(Clone, Debug, Serialize)]
pub struct EnergyView {
    /// Why the subject has no table (None: it has one).
    pub skipped: Option<String>,
    /// The parameter the rows run over, its range, and the subject's own value (None for a
    /// MERL table, whose table is its one row, `own`).
    pub param: Option<String>,
    pub range: Option<[f64; 2]>,
    pub value: Option<f64>,
    pub table: Option<Table>,
    /// E(mu) and E_avg at the subject's own values, one row on the table's mu.
    pub own: Option<Table>,
    pub max: f64,
    /// The parameter's value at the largest E (None without a parameter).
    pub max_at: Option<f64>,
    pub gains_energy: bool,
    pub precision: &'static str,
    pub seconds: f64,
}

/// Whether `b` has a table: Ok(Some) its roughness-like parameter (offset, key), Ok(None) a
/// MERL table (one row), Err why not.
pub fn subject_param(b: &Brdf) -> std::result::Result<Option<(usize, Param)>, String> {
    if matches!(b.model.body, Body::Measured(_)) {
        return Ok(None);
    }
    let named = |p: &Param| energy::subject::ROUGH_NAMES.iter().any(|n| p.key.eq_ignore_ascii_case(n));
    match energy::subject::find_param(b.model, None) {
        Ok((offset, p)) => Ok(Some((offset, *p))),
        Err(m) if b.model.params.iter().any(named) => Err(m),
        Err(_) => Err(format!(
            "{} has no roughness-like parameter (none of {}) and is not a measured table",
            b.model.id,
            energy::subject::ROUGH_NAMES.join(", ")
        )),
    }
}

/// The range of the rows: RANGE within the parameter's bounds (its bounds where they miss it).
fn range(p: &Param) -> (f64, f64) {
    let (lo, hi) = (RANGE.0.max(p.min), RANGE.1.min(p.max));
    if lo < hi {
        (lo, hi)
    } else {
        (p.min, p.max)
    }
}

/// The table's options over `range`: RES cells per side, RULE.
pub fn options(range: (f64, f64)) -> energy::Options {
    energy::Options { range, res: RES, rule: RULE, ..Default::default() }
}

/// The subject's energy view (the device in f32, f64 where f32 is missing).
pub fn view(gpu: &GpuShader, name: &str, b: &Brdf) -> Result<EnergyView> {
    let precision = if gpu.supports(Precision::F32) { Precision::F32 } else { Precision::F64 };
    let mut v = EnergyView {
        skipped: None,
        param: None,
        range: None,
        value: None,
        table: None,
        own: None,
        max: f64::NAN,
        max_at: None,
        gains_energy: false,
        precision: precision.name(),
        seconds: 0.0,
    };
    let found = match subject_param(b) {
        Ok(f) => f,
        Err(why) => return Ok(EnergyView { skipped: Some(why), ..v }),
    };
    let t0 = std::time::Instant::now();
    let hidden = indicatif::ProgressBar::hidden();
    let mut s = energy::Subject { name: name.to_string(), brdf: b.clone(), param: None, offset: 0 };
    let mut o = options(RANGE);
    // The subject as it is: one row (a MERL table's whole table).
    let own = energy::table(Some(gpu), &s, &o, precision, &hidden)?;
    if let Some((offset, p)) = found {
        o.range = range(&p);
        (s.param, s.offset) = (Some(p), offset);
        let t = energy::table(Some(gpu), &s, &o, precision, &hidden)?;
        (v.param, v.range, v.value) = (Some(p.key.to_string()), Some([o.range.0, o.range.1]), Some(b.values[offset]));
        v.max_at = Some(b.values[offset]);
        let row_max = |k: usize| t.e[k].iter().chain([&t.e_avg[k]]).flat_map(|c| c.iter().copied()).fold(f64::NEG_INFINITY, f64::max);
        if let Some(k) = (0..t.r.len()).filter(|&k| row_max(k) > own.max()).max_by(|&a, &b| row_max(a).total_cmp(&row_max(b))) {
            v.max_at = Some(t.r[k]);
        }
        v.table = Some(t);
    }
    v.max = v.table.iter().chain([&own]).map(Table::max).fold(f64::NEG_INFINITY, f64::max);
    v.gains_energy = v.table.iter().chain([&own]).any(Table::gains_energy);
    v.own = Some(own);
    v.seconds = t0.elapsed().as_secs_f64();
    Ok(v)
}

fn e_mu_file(name: &str) -> String {
    format!("energy-{}-e_mu.png", slug(name))
}

fn e_avg_file(name: &str) -> String {
    format!("energy-{}-e_avg.png", slug(name))
}

/// The files the section writes for a subject named `name` with BRDF `b`.
pub fn file_names(name: &str, b: &Brdf) -> Vec<String> {
    match subject_param(b) {
        Ok(Some(_)) => vec![e_mu_file(name), e_avg_file(name)],
        Ok(None) => vec![e_mu_file(name)],
        Err(_) => vec![],
    }
}

/// The points of one row of a table: (mu, E), the channels' mean.
fn row(t: &Table, k: usize) -> Vec<(f64, f64)> {
    t.mu.iter().zip(&t.e[k]).map(|(&m, c)| (m, mean(c))).collect()
}

/// Writes each subject's plots into `dir`.
pub fn write(r: &ExploreReport, dir: &Path) -> Result<()> {
    for v in &r.subjects {
        let (e, Some(own)) = (&v.energy, &v.energy.own) else { continue };
        let own_avg = mean(&own.e_avg[0]);
        let (Some(t), Some(param), Some(value)) = (&e.table, &e.param, e.value) else {
            let series = vec![Series::curve(format!("E(mu), E_avg = {own_avg:.4}"), OWN, row(own, 0))];
            e_mu_plot(&format!("{}: directional albedo E(mu)", v.name), &series, &dir.join(e_mu_file(&v.name)))?;
            continue;
        };
        let step = t.r.len().div_ceil(CURVES).max(1);
        let mut series: Vec<Series> = (0..t.r.len())
            .step_by(step)
            .enumerate()
            .map(|(j, k)| Series::new(format!("{param} = {:.3}", t.r[k]), PALETTE[j % PALETTE.len()], row(t, k)))
            .collect();
        let mine = format!("{param} = {value:.3} (this subject)");
        series.push(Series::curve(mine.clone(), OWN, row(own, 0)));
        e_mu_plot(&format!("{}: directional albedo E(mu) per {param}", v.name), &series, &dir.join(e_mu_file(&v.name)))?;
        let avg = vec![
            Series::new("E_avg", PALETTE[0], t.r.iter().zip(&t.e_avg).map(|(&x, c)| (x, mean(c))).collect()),
            Series::new(format!("this subject: {own_avg:.4}"), OWN, vec![(value, own_avg)]),
        ];
        let marks = [Mark { at: value, label: mine, color: OWN }];
        let title = format!("{}: E_avg = 2 int E(mu) mu dmu against {param}", v.name);
        let p = LinePlot { x_label: param, y_label: "E_avg (mean of r, g, b)", x_range: None, marks: &marks, ..e_lines(&title, &avg) };
        plot::lines(&dir.join(e_avg_file(&v.name)), &p)?;
    }
    Ok(())
}

/// The section of index.md.
pub fn markdown(r: &ExploreReport) -> String {
    let mut s = String::from("## Energy\n\n");
    let _ = writeln!(
        s,
        "Directional albedo E(mu) = int f <N,L> dw_L (the white furnace of one view) and E_avg = 2 int E mu dmu, of each subject at its own values, over its roughness-like parameter on a {RES} x {RES} grid of texel centres (mu, and the parameter over {}..{} within its bounds), the BRDF on the device, the half-vector rule of `shadelab energy` (docs/energy.md).\n",
        RANGE.0, RANGE.1
    );
    for v in &r.subjects {
        section(&mut s, v);
    }
    s
}

fn section(s: &mut String, v: &SubjectViews) {
    let e = &v.energy;
    if let Some(why) = &e.skipped {
        let _ = writeln!(s, "- `{}`: no energy table: {why}.\n", v.name);
        return;
    }
    let own = e.own.as_ref().map_or(f64::NAN, |t| mean(&t.e_avg[0]));
    let _ = write!(s, "### {}\n\n", v.name);
    match (&e.param, e.range, e.value) {
        (Some(p), Some([lo, hi]), Some(x)) => {
            let _ = writeln!(
                s,
                "Over `{p}` in {lo}..{hi}; this subject's {p} = {x}: E_avg = {own:.4} ({}, {:.2} s).\n",
                e.precision, e.seconds
            );
        }
        _ => {
            let _ = writeln!(s, "No parameter (a measured table): E(mu) alone, E_avg = {own:.4} ({}, {:.2} s).\n", e.precision, e.seconds);
        }
    }
    let at = match (&e.param, e.max_at) {
        (Some(p), Some(x)) => format!(" at {p} = {x:.3}"),
        _ => String::new(),
    };
    if e.gains_energy {
        let _ = writeln!(
            s,
            "**This BRDF gains energy**: E reaches {:.6}{at} (its largest channel, > 1 + {:e}; the plots draw the mean of r, g, b); a multiple-scattering compensation of it is refused.\n",
            e.max,
            energy::GAIN_TOLERANCE
        );
    } else {
        let _ = writeln!(s, "Largest E: {:.6}{at} (no energy gained).\n", e.max);
    }
    let _ = writeln!(s, "![{} E(mu)]({})\n", v.name, e_mu_file(&v.name));
    if e.table.is_some() {
        let _ = writeln!(s, "![{} E_avg]({})\n", v.name, e_avg_file(&v.name));
    }
}
