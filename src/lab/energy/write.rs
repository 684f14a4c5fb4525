//! The table in the forms engines load: a 32-bit float EXR (an E layer and an E_avg layer), a
//! little-endian raw f32 file with a JSON sidecar giving its layout, a GLSL header with the
//! table as constant arrays and a bilinear lookup; the plots of E(mu) per r and of E_avg(r);
//! energy.json and index.md.
use super::{EnergyReport, Table};
use crate::figure::plot::{self, LinePlot, Scale, Series, PALETTE};
use crate::imageio::exr::{Attributes, Chan};
use crate::{Error, Result};
use std::fmt::Write as _;
use std::path::Path;

/// Every file `write` puts in the directory (without a parameter, `with_param` false: no
/// e_avg.png, E_avg being one number).
pub fn file_names(with_param: bool) -> Vec<String> {
    ["energy.exr", "energy.bin", "energy.bin.json", "energy.glsl", "e_mu.png", "e_avg.png", "energy.json", "index.md"]
        .into_iter()
        .filter(|n| with_param || *n != "e_avg.png")
        .map(String::from)
        .collect()
}

/// The channel suffixes of a table with `n` numbers per cell.
pub(super) fn suffixes(n: usize) -> &'static [&'static str] {
    if n == 1 {
        &["Y"]
    } else {
        &["R", "G", "B"]
    }
}

/// E as rows of r (k) and columns of mu (i), then E_avg per r: `n` channels each, f32.
pub(super) fn flat(t: &Table, n: usize) -> (Vec<f32>, Vec<f32>) {
    let e = t.e.iter().flatten().flat_map(|c| c[..n].iter().map(|&v| v as f32)).collect();
    let a = t.e_avg.iter().flat_map(|c| c[..n].iter().map(|&v| v as f32)).collect();
    (e, a)
}

pub(super) fn put(dir: &Path, name: &str, bytes: &[u8]) -> Result<()> {
    crate::base::fsutil::write_atomic(&dir.join(name), bytes).map_err(|e| Error::io(dir.join(name), e))
}

/// Writes every file of `file_names` into `dir`.
pub fn write(r: &EnergyReport, dir: &Path) -> Result<()> {
    let (Some(param), Some(range)) = (&r.param, r.range) else { return super::write_row::write(r, dir) };
    let t = &r.table;
    let n = t.channels();
    let (e, a) = flat(t, n);
    let res = t.mu.len();
    // The EXR: x = mu, y = r; E_avg repeated along each row so both layers share the window.
    let mut chans = Vec::new();
    for (c, s) in suffixes(n).iter().enumerate() {
        let plane: Vec<f32> = (0..res * res).map(|p| e[p * n + c]).collect();
        chans.push(Chan { name: format!("E.{s}"), samples: exr::prelude::FlatSamples::F32(plane) });
        let avg: Vec<f32> = (0..res * res).map(|p| a[(p / res) * n + c]).collect();
        chans.push(Chan { name: format!("E_avg.{s}"), samples: exr::prelude::FlatSamples::F32(avg) });
    }
    let text = vec![(
        "shadelabEnergy",
        format!("x: mu = (i + 0.5) / {res}; y: {param} = {} + (k + 0.5) / {res} * ({} - {})", range[0], range[1], range[0]),
    )];
    crate::imageio::exr::write(&dir.join("energy.exr"), res as u32, res as u32, chans, Attributes { text, ..Default::default() })?;
    plots(r, dir)?;
    put_tables(r, dir, (&e, &a), &sidecar(r, n), &glsl(r, &e, &a, n), &index_md(r))
}

/// The files both layouts write beside their EXR and plots: the raw table (E, then E_avg), its
/// sidecar, the GLSL header, energy.json and index.md.
pub(super) fn put_tables(r: &EnergyReport, dir: &Path, (e, a): (&[f32], &[f32]), sidecar: &str, glsl: &str, index: &str) -> Result<()> {
    let mut bin: Vec<u8> = Vec::with_capacity(4 * (e.len() + a.len()));
    e.iter().chain(a).for_each(|v| bin.extend_from_slice(&v.to_le_bytes()));
    put(dir, "energy.bin", &bin)?;
    put(dir, "energy.bin.json", sidecar.as_bytes())?;
    put(dir, "energy.glsl", glsl.as_bytes())?;
    let json = serde_json::to_string_pretty(r).map_err(|e| Error::io(dir.join("energy.json"), std::io::Error::other(e)))?;
    put(dir, "energy.json", json.as_bytes())?;
    put(dir, "index.md", index.as_bytes())
}

fn sidecar(r: &EnergyReport, n: usize) -> String {
    let res = r.res;
    let range = r.range.unwrap_or_default();
    sidecar_with(
        r,
        n,
        serde_json::json!({
            "res_param": res,
            "param": r.param,
            "range": range,
            "param_values": format!("{} + (k + 0.5) / {res} * ({} - {}), k = 0..{res}", range[0], range[1], range[0]),
            "E": { "offset_bytes": 0, "shape": [res, res, n], "index": "(k * res_mu + i) * channels + c" },
            "E_avg": { "offset_bytes": 4 * res * res * n, "shape": [res, n], "index": "k * channels + c" },
        }),
    )
}

/// The sidecar of either layout: the fields they share, and `layout`'s (an object).
pub(super) fn sidecar_with(r: &EnergyReport, n: usize, layout: serde_json::Value) -> String {
    let res = r.res;
    let mut v = serde_json::json!({
        "subject": r.subject,
        "format": "little-endian IEEE 754 binary32, no header",
        "channels": n,
        "channel_names": suffixes(n),
        "res_mu": res,
        "mu": format!("(i + 0.5) / {res}, i = 0..{res}"),
        "E_avg_definition": "2 * integral over mu in [0, 1] of E(mu) mu",
    });
    if let (Some(m), serde_json::Value::Object(l)) = (v.as_object_mut(), layout) {
        m.extend(l);
    }
    serde_json::to_string_pretty(&v).expect("the sidecar serializes")
}

pub(super) fn floats(v: &[f32]) -> String {
    let items: Vec<String> = v.iter().map(|x| format!("{x:.9e}")).collect();
    items.chunks(6).map(|c| format!("    {}", c.join(", "))).collect::<Vec<_>>().join(",\n")
}

fn glsl(r: &EnergyReport, e: &[f32], a: &[f32], n: usize) -> String {
    let res = r.res;
    let (param, range) = (r.param.as_deref().unwrap_or_default(), r.range.unwrap_or_default());
    let mut s = String::new();
    let _ = writeln!(s, "// shadelab energy: directional albedo of {} over mu and {param}.", r.subject);
    let _ = writeln!(s, "// ENERGY_E[(k * ENERGY_RES + i) * ENERGY_CHANNELS + c] is E at mu = (i + 0.5) / ENERGY_RES and");
    let _ =
        writeln!(s, "// {param} = ENERGY_LO + (k + 0.5) / ENERGY_RES * (ENERGY_HI - ENERGY_LO); ENERGY_E_AVG[k * ENERGY_CHANNELS + c].",);
    let _ = writeln!(s, "const int ENERGY_RES = {res};\nconst int ENERGY_CHANNELS = {n};");
    let _ = writeln!(s, "const float ENERGY_LO = {:.9e};\nconst float ENERGY_HI = {:.9e};", range[0], range[1]);
    let _ = writeln!(s, "const float ENERGY_E[{}] = float[](\n{}\n);", e.len(), floats(e));
    let _ = writeln!(s, "const float ENERGY_E_AVG[{}] = float[](\n{}\n);", a.len(), floats(a));
    s.push_str(LOOKUP);
    s
}

/// Linear interpolation between texel centres, clamped at the edges (a texture's filtering).
const LOOKUP: &str = "
// Bilinear between texel centres, clamped at the edges, channel c.
float energy_e(float mu, float r, int c) {
    float x = clamp(mu * float(ENERGY_RES) - 0.5, 0.0, float(ENERGY_RES - 1));
    float y = clamp((r - ENERGY_LO) / (ENERGY_HI - ENERGY_LO) * float(ENERGY_RES) - 0.5, 0.0, float(ENERGY_RES - 1));
    int i = min(int(x), ENERGY_RES - 2), k = min(int(y), ENERGY_RES - 2);
    i = max(i, 0); k = max(k, 0);
    float fx = x - float(i), fy = y - float(k);
    int s = ENERGY_CHANNELS;
    float e00 = ENERGY_E[(k * ENERGY_RES + i) * s + c], e01 = ENERGY_E[(k * ENERGY_RES + i + 1) * s + c];
    float e10 = ENERGY_E[((k + 1) * ENERGY_RES + i) * s + c], e11 = ENERGY_E[((k + 1) * ENERGY_RES + i + 1) * s + c];
    return mix(mix(e00, e01, fx), mix(e10, e11, fx), fy);
}

float energy_e_avg(float r, int c) {
    float y = clamp((r - ENERGY_LO) / (ENERGY_HI - ENERGY_LO) * float(ENERGY_RES) - 0.5, 0.0, float(ENERGY_RES - 1));
    int k = max(min(int(y), ENERGY_RES - 2), 0);
    return mix(ENERGY_E_AVG[k * ENERGY_CHANNELS + c], ENERGY_E_AVG[(k + 1) * ENERGY_CHANNELS + c], y - float(k));
}
";

pub(crate) fn mean(c: &[f64; 3]) -> f64 {
    (c[0] + c[1] + c[2]) / 3.0
}

fn plots(r: &EnergyReport, dir: &Path) -> Result<()> {
    let t = &r.table;
    let param = r.param.as_deref().unwrap_or_default();
    // At most 8 curves: every step-th r.
    let step = t.r.len().div_ceil(8).max(1);
    let series: Vec<Series> = (0..t.r.len())
        .step_by(step)
        .enumerate()
        .map(|(j, k)| {
            let pts = t.mu.iter().zip(&t.e[k]).map(|(&m, c)| (m, mean(c))).collect();
            Series::new(format!("{param} = {:.3}", t.r[k]), PALETTE[j % PALETTE.len()], pts)
        })
        .collect();
    e_mu_plot(&format!("{}: directional albedo E(mu) per {param}", r.subject), &series, &dir.join("e_mu.png"))?;
    let avg = vec![Series::new("E_avg", PALETTE[0], t.r.iter().zip(&t.e_avg).map(|(&x, c)| (x, mean(c))).collect())];
    let title = format!("{}: E_avg = 2 int E(mu) mu dmu against {param}", r.subject);
    let x_label = param.to_string();
    let p = LinePlot { x_label: &x_label, x_range: None, ..e_lines(&title, &avg) };
    plot::lines(&dir.join("e_avg.png"), &p)
}

fn index_md(r: &EnergyReport) -> String {
    let (param, range) = (r.param.as_deref().unwrap_or_default(), r.range.unwrap_or_default());
    let mut s = format!("# Energy: {}\n\n", r.subject);
    let _ = writeln!(
        s,
        "Directional albedo E(mu, {p}) of `{m}` on a {n} x {n} grid (mu = (i + 0.5)/{n}, {p} over {lo}..{hi} at texel centres) and E_avg({p}) = 2 int E mu dmu; {ev}, {d} ({dt}), {date}, {mach}.\n",
        p = param, m = r.model, n = r.res, lo = range[0], hi = range[1], ev = r.evaluated, d = r.device, dt = fmt_s(r.seconds), date = r.date, mach = r.machine
    );
    let _ = writeln!(s, "Rule: half-vector Gauss-Legendre, order {}, {} theta panels, {} phi panels per quarter; E_avg from {} nodes per mu panel ({} BRDF evaluations). Each cell holds {}.\n", r.rule.order, r.rule.theta_panels, r.rule.phi_panels, r.avg_order, r.evaluations, r.colour);
    if r.gains_energy {
        let _ = writeln!(
            s,
            "**This BRDF gains energy**: E reaches {:.6} (> 1 + {:e}). A multiple-scattering compensation of it is refused.\n",
            r.max,
            super::GAIN_TOLERANCE
        );
    } else {
        let _ = writeln!(s, "Largest value: {:.6} (no energy gained).\n", r.max);
    }
    let _ = writeln!(
        s,
        "Spot checks against {}:\n\n| mu | {} | table | reference | relative error |\n|---|---|---|---|---|",
        r.reference, param
    );
    for c in &r.spot_checks {
        let _ = writeln!(
            s,
            "| {:.4} | {:.4} | {:.8} | {:.8} | {:.2e} |",
            c.mu,
            c.r.unwrap_or_default(),
            mean(&c.table),
            mean(&c.reference),
            c.relative
        );
    }
    s.push_str("\n![E(mu) per parameter](e_mu.png)\n\n![E_avg](e_avg.png)\n\n");
    s.push_str("Files: `energy.exr` (layers E and E_avg, x = mu, y = the parameter; E_avg repeated along x), `energy.bin` with its layout in `energy.bin.json`, `energy.glsl` (the table as const arrays and a bilinear lookup), `energy.json` (every number).\n");
    s
}

/// e_mu.png (at `path`): E against mu, one series per row of the table, E = 1 marked.
pub(crate) fn e_mu_plot(title: &str, series: &[Series], path: &Path) -> Result<()> {
    plot::lines(path, &e_lines(title, series))
}

/// The energy plots' frame: E on a linear axis over mu in [0, 1], E = 1 marked.
pub(crate) fn e_lines<'a>(title: &'a str, series: &'a [Series]) -> LinePlot<'a> {
    LinePlot {
        title,
        x_label: "mu = <N,V>",
        y_label: "E (mean of r, g, b)",
        x_scale: Scale::Linear,
        y_scale: Scale::Linear,
        series,
        reference: Some((1.0, "E = 1")),
        marks: &[],
        x_range: Some((0.0, 1.0)),
        y_decades: None,
    }
}

pub(super) fn fmt_s(x: f64) -> String {
    format!("{x:.2} s")
}
