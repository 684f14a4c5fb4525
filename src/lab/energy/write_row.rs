//! The outputs of a table without a parameter (a MERL table): E(mu) alone, one row, and its
//! E_avg, one number per channel; the same files as `write` less e_avg.png, each saying that
//! the row stands for no parameter value rather than one.
use super::write::{e_mu_plot, flat, floats, fmt_s, mean, put_tables, sidecar_with, suffixes};
use super::EnergyReport;
use crate::figure::plot::{Series, PALETTE};
use crate::imageio::exr::{Attributes, Chan};
use crate::Result;
use std::fmt::Write as _;
use std::path::Path;

/// What every file says in place of the parameter's axis.
const NO_PARAM: &str = "no parameter (a measured table): one row, E(mu) alone";

/// Writes `file_names(false)` into `dir`.
pub fn write(r: &EnergyReport, dir: &Path) -> Result<()> {
    let t = &r.table;
    let n = t.channels();
    let (e, a) = flat(t, n);
    let res = r.res;
    let mut chans = Vec::new();
    for (c, s) in suffixes(n).iter().enumerate() {
        let row: Vec<f32> = (0..res).map(|i| e[i * n + c]).collect();
        chans.push(Chan { name: format!("E.{s}"), samples: exr::prelude::FlatSamples::F32(row) });
        chans.push(Chan { name: format!("E_avg.{s}"), samples: exr::prelude::FlatSamples::F32(vec![a[c]; res]) });
    }
    let text = vec![("shadelabEnergy", format!("x: mu = (i + 0.5) / {res}; y: {NO_PARAM}"))];
    crate::imageio::exr::write(&dir.join("energy.exr"), res as u32, 1, chans, Attributes { text, ..Default::default() })?;
    plot_e_mu(r, dir)?;
    put_tables(r, dir, (&e, &a), &sidecar(r, n), &glsl(r, &e, &a, n), &index_md(r))
}

fn sidecar(r: &EnergyReport, n: usize) -> String {
    let res = r.res;
    sidecar_with(
        r,
        n,
        serde_json::json!({
            "rows": 1,
            "param": null,
            "param_values": NO_PARAM,
            "E": { "offset_bytes": 0, "shape": [res, n], "index": "i * channels + c" },
            "E_avg": { "offset_bytes": 4 * res * n, "shape": [n], "index": "c" },
        }),
    )
}

fn glsl(r: &EnergyReport, e: &[f32], a: &[f32], n: usize) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "// shadelab energy: directional albedo of {} over mu; {NO_PARAM}.", r.subject);
    let _ = writeln!(s, "// ENERGY_E[i * ENERGY_CHANNELS + c] is E at mu = (i + 0.5) / ENERGY_RES; ENERGY_E_AVG[c].");
    let _ = writeln!(s, "const int ENERGY_RES = {};\nconst int ENERGY_CHANNELS = {n};", r.res);
    let _ = writeln!(s, "const float ENERGY_E[{}] = float[](\n{}\n);", e.len(), floats(e));
    let _ = writeln!(s, "const float ENERGY_E_AVG[{}] = float[](\n{}\n);", a.len(), floats(a));
    s.push_str(LOOKUP);
    s
}

/// Linear interpolation between texel centres, clamped at the ends.
const LOOKUP: &str = "
// Linear between texel centres, clamped at the ends, channel c.
float energy_e(float mu, int c) {
    float x = clamp(mu * float(ENERGY_RES) - 0.5, 0.0, float(ENERGY_RES - 1));
    int i = max(min(int(x), ENERGY_RES - 2), 0);
    int j = min(i + 1, ENERGY_RES - 1);
    return mix(ENERGY_E[i * ENERGY_CHANNELS + c], ENERGY_E[j * ENERGY_CHANNELS + c], x - float(i));
}

float energy_e_avg(int c) {
    return ENERGY_E_AVG[c];
}
";

fn plot_e_mu(r: &EnergyReport, dir: &Path) -> Result<()> {
    let t = &r.table;
    let pts = t.mu.iter().zip(&t.e[0]).map(|(&m, c)| (m, mean(c))).collect();
    let series = vec![Series::new(format!("E(mu), E_avg = {:.4}", mean(&t.e_avg[0])), PALETTE[0], pts)];
    e_mu_plot(&format!("{}: directional albedo E(mu) (no parameter)", r.subject), &series, &dir.join("e_mu.png"))
}

fn index_md(r: &EnergyReport) -> String {
    let t = &r.table;
    let mut s = format!("# Energy: {}\n\n", r.subject);
    let _ = writeln!(
        s,
        "Directional albedo E(mu) of `{m}` at {n} view cosines (mu = (i + 0.5)/{n}) and E_avg = 2 int E mu dmu; {NO_PARAM} (the table's axis of a parameter is absent, not a value of one); {ev}, {d} ({dt}), {date}, {mach}.\n",
        m = r.model, n = r.res, ev = r.evaluated, d = r.device, dt = fmt_s(r.seconds), date = r.date, mach = r.machine
    );
    let _ = writeln!(s, "Rule: half-vector Gauss-Legendre, order {}, {} theta panels, {} phi panels per quarter; E_avg from {} nodes per mu panel ({} BRDF evaluations). Each cell holds {}.\n", r.rule.order, r.rule.theta_panels, r.rule.phi_panels, r.avg_order, r.evaluations, r.colour);
    let avg: Vec<String> = t.e_avg[0][..t.channels()].iter().map(|x| format!("{x:.6}")).collect();
    let _ =
        writeln!(s, "E_avg: {}. Largest value: {:.6}{}.\n", avg.join(", "), r.max, if r.gains_energy { " (**gains energy**)" } else { "" });
    let _ = writeln!(s, "Spot checks against {}:\n\n| mu | table | reference | relative error |\n|---|---|---|---|", r.reference);
    for c in &r.spot_checks {
        let _ = writeln!(s, "| {:.4} | {:.8} | {:.8} | {:.2e} |", c.mu, mean(&c.table), mean(&c.reference), c.relative);
    }
    s.push_str("\n![E(mu)](e_mu.png)\n\n");
    s.push_str("Files: `energy.exr` (layers E and E_avg, x = mu, one row; E_avg repeated along x), `energy.bin` with its layout in `energy.bin.json` (`param`: null, `rows`: 1), `energy.glsl` (the table as const arrays and a linear lookup in mu), `energy.json` (every number; `param`, `range` and each spot check's `r` null).\n");
    s
}
