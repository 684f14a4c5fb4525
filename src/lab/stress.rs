//! The stress suite: every model at every precision over hemisphere sweeps, the singular
//! configurations, parameter extremes and seeded random directions, against the f64 CPU
//! reference; the geometric hazards through the real pixel path; guard masks compared between
//! CPU and GPU; reciprocity and directional albedo of the BRDFs.
use crate::eval::{samples, well_conditioned, Family, Rng, Sample};
use crate::models::guards::{self, take_fired};
use crate::models::registry::Stress;
use crate::models::{
    cook_torrance, shade_light, stress_subjects, Brdf, Convention, Geometry, Instance, Kind, Lit, Material, Model, Role, Shading,
};
use crate::pass::shadergen::{EvalTarget, Precision};
use crate::pass::GpuShader;
use crate::scene::gbuffer::{GBuffer, Texel};
use crate::scene::{Camera, Light, Object, Scene, Transform};
use crate::Result;
use glam::DVec3;
use rayon::prelude::*;
use serde::Serialize;

/// The subjects of the suite (`--model` takes these ids): every model's declared stress
/// subjects, in registry order.
pub fn models() -> Vec<&'static str> {
    stress_subjects().map(|(_, s)| s.id).collect()
}

fn subject(id: &str) -> Option<(&'static Model, &'static Stress)> {
    stress_subjects().find(|(_, s)| s.id == id)
}

/// Error bounds (max relative error in the well-conditioned region, see `well_conditioned`)
/// of a subject, as its model declares them: f32 and f16; 1e-12 at f64.
pub fn bound(id: &str, p: Precision) -> f64 {
    let (f32_bound, f16_bound) = subject(id).map_or((0.0, 0.0), |(_, s)| s.bounds);
    match p {
        Precision::F64 => Precision::F64.pixel_bound(),
        Precision::F32 => f32_bound,
        Precision::F16 => f16_bound,
    }
}

mod cases;
pub use cases::{cases, edge_overrides, edged};

/// One model with one parameter set.
#[derive(Clone, Debug)]
pub struct Case {
    pub model: &'static str,
    pub label: String,
    pub target: EvalTarget,
    /// Magnitude of the parameters (albedo x light colour): relative errors use
    /// max(|ref|, 1e-3 * scale) as denominator.
    pub scale: f64,
}

/// The BRDFs of the energy tables (reciprocity, directional albedo): each subject's base and
/// its declared `energy` variants, with every colour set to 1. Each comes with a short label
/// (the subject, and what the variant changes) and its scalar parameters in full.
pub fn energy_brdfs() -> Vec<(String, String, Brdf)> {
    let mut v = Vec::new();
    for (m, s) in stress_subjects().filter(|(m, _)| m.role == Role::Brdf) {
        for extra in std::iter::once(&[][..]).chain(s.energy.iter().copied()) {
            let mut set: Vec<(&str, &[f64])> = s.base.iter().chain(extra.iter()).copied().collect();
            set.extend(m.params.iter().filter(|p| p.kind == Kind::Color).map(|p| (p.key, &[1.0; 3][..])));
            let b = Instance::with(m, &set);
            let changes: Vec<String> = extra.iter().map(|(k, x)| format!("{k}={}", x[0])).collect();
            let label = if changes.is_empty() { s.id.to_string() } else { format!("{} {}", s.id, changes.join(" ")) };
            v.push((label, describe(s.id, &b), b));
        }
    }
    v
}

/// "cook-torrance roughness=0.4 r0=0.2 denominator=1": the subject and its scalar values
/// that differ from the model's defaults.
fn describe(id: &str, b: &Brdf) -> String {
    let mut s = id.to_string();
    let mut at = 0;
    for p in b.model.params {
        let x = b.values[at];
        if matches!(p.kind, Kind::Range | Kind::Shape) && p.default != Some(&[x][..]) {
            s.push_str(&format!(" {}={x}", p.key));
        }
        at += p.kind.width();
    }
    s
}

/// The CPU f64 value of `target` at a sample, with the guards that fired.
pub fn cpu_eval(target: &EvalTarget, s: &Sample) -> (DVec3, u32) {
    take_fired();
    let g = Geometry::from_directions(s.v, s.l, s.n);
    let r = match target {
        EvalTarget::Brdf(b) => b.eval(&Lit::NONE, &g),
        EvalTarget::Material { shading, color, ambient } => shade_light(shading, &Lit { color: *color, ambient: *ambient }, &g),
    };
    (r, take_fired())
}

#[derive(Clone, Debug, Serialize)]
pub struct Worst {
    pub v: [f64; 3],
    pub l: [f64; 3],
    pub got: [f64; 3],
    pub want: [f64; 3],
    pub rel: f64,
    pub family: Family,
}

#[derive(Clone, Debug, Serialize)]
pub struct Row {
    pub model: &'static str,
    pub params: String,
    pub precision: &'static str,
    pub samples: usize,
    pub nan: usize,
    pub inf: usize,
    /// Over the well-conditioned samples (see `well_conditioned`).
    pub wc_samples: usize,
    pub wc_max_abs: f64,
    pub wc_max_rel: f64,
    /// Over all samples.
    pub max_rel: f64,
    pub worst: Vec<Worst>,
    /// How often each guard fired on the CPU, by FIRED_* name.
    pub guards_fired: Vec<(String, usize)>,
    /// Samples whose CPU and GPU guard bits differ.
    pub guard_mismatches: usize,
    /// Largest relative error of the sweep samples per light angle (degrees, 2-degree bins).
    pub by_theta_l: Vec<(f64, f64)>,
}

fn rel_err(got: DVec3, want: DVec3, scale: f64) -> f64 {
    let floor = if scale > 0.0 { 1e-3 * scale } else { 1e-3 };
    (0..3).map(|c| (got[c] - want[c]).abs() / want[c].abs().max(floor)).fold(0.0, f64::max)
}

/// The CPU f64 reference of a case over `samples` (computed once, shared by the precisions).
pub fn reference(case: &Case, samples: &[Sample]) -> Vec<(DVec3, u32)> {
    samples.par_iter().with_min_len(4096).map(|s| cpu_eval(&case.target, s)).collect()
}

/// One case at one precision over `samples`, against `want` = `reference(case, samples)`.
pub fn run_case(gpu: &GpuShader, case: &Case, p: Precision, samples: &[Sample], want: &[(DVec3, u32)]) -> Result<Row> {
    let triples: Vec<[DVec3; 3]> = samples.iter().map(|s| [s.v, s.l, s.n]).collect();
    let got = gpu.eval_points(&case.target, &triples, p)?;
    let mut row = Row {
        model: case.model,
        params: case.label.clone(),
        precision: p.name(),
        samples: samples.len(),
        nan: 0,
        inf: 0,
        wc_samples: 0,
        wc_max_abs: 0.0,
        wc_max_rel: 0.0,
        max_rel: 0.0,
        worst: Vec::new(),
        guards_fired: guards::all().iter().map(|g| (g.name.to_string(), 0)).collect(),
        guard_mismatches: 0,
        by_theta_l: Vec::new(),
    };
    let mut worst: Vec<(f64, usize)> = Vec::new();
    let mut by_theta = [0.0f64; 46];
    for (i, ((g, gbits), (w, wbits))) in got.iter().zip(want).enumerate() {
        row.nan += (g.is_nan() || w.is_nan()) as usize;
        row.inf += (inf3(*g) || inf3(*w)) as usize;
        for (k, g) in guards::all().iter().enumerate() {
            row.guards_fired[k].1 += (wbits & guards::bit(g) != 0) as usize;
        }
        row.guard_mismatches += (gbits != wbits) as usize;
        let e = rel_err(*g, *w, case.scale);
        let e = if e.is_nan() { f64::INFINITY } else { e };
        row.max_rel = row.max_rel.max(e);
        if samples[i].family == Family::Sweep {
            let deg = samples[i].l.z.clamp(-1.0, 1.0).acos().to_degrees();
            let k = ((deg / 2.0).round() as usize).min(45);
            by_theta[k] = by_theta[k].max(e);
        }
        if well_conditioned(&samples[i]) {
            row.wc_samples += 1;
            row.wc_max_rel = row.wc_max_rel.max(e);
            row.wc_max_abs = row.wc_max_abs.max((*g - *w).abs().max_element());
        }
        if worst.len() < 3 || e > worst[worst.len() - 1].0 {
            worst.push((e, i));
            worst.sort_by(|a, b| b.0.total_cmp(&a.0));
            worst.truncate(3);
        }
    }
    row.by_theta_l = by_theta.iter().enumerate().map(|(k, &e)| (k as f64 * 2.0, e)).collect();
    row.worst = worst
        .into_iter()
        .map(|(e, i)| Worst {
            v: samples[i].v.to_array(),
            l: samples[i].l.to_array(),
            got: got[i].0.to_array(),
            want: want[i].0.to_array(),
            rel: e,
            family: samples[i].family,
        })
        .collect();
    Ok(row)
}

/// A geometric hazard checked through the shading pass itself.
#[derive(Clone, Debug, Serialize)]
pub struct HazardRow {
    pub hazard: &'static str,
    pub precision: &'static str,
    pub convention: &'static str,
    pub pixels: usize,
    pub nan: usize,
    pub inf: usize,
    pub max_rel: f64,
}

/// One material per model, for the pixel-path hazards.
fn hazard_materials() -> Vec<Material> {
    models()
        .iter()
        .map(|m| {
            let case = cases(m).remove(0);
            let shading = match case.target {
                EvalTarget::Material { shading, .. } => shading,
                EvalTarget::Brdf(b) => Shading::Brdf { brdfs: vec![b] },
            };
            Material { name: m.to_string(), shading }
        })
        .collect()
}

/// Makes the (position, raw normal) of the i-th texel of a hazard.
type TexelMaker<'a> = dyn Fn(&mut Rng, usize) -> (DVec3, DVec3) + 'a;

/// Zero-length, unnormalized and -z normals, a light at the surface point and one at 1e6,
/// through the real shading pass (G-buffer -> GPU, and the CPU reference).
pub fn hazards(gpu: &GpuShader, precisions: &[Precision], seed: u64) -> Result<Vec<HazardRow>> {
    let materials = hazard_materials();
    let light_near = DVec3::new(1.0, 2.0, 3.0);
    let mut rng = Rng::new(seed);
    let mut rows = Vec::new();
    // Normals at and near -z, where the tangent frame has its pole (FRAME_R2_MIN).
    let pole = |r: &mut Rng, i: usize| {
        let e = [0.0, 1e-30, 1e-12, 1e-9, 1e-6, 1e-3][i % 6];
        (r.sphere() * 2.0, DVec3::new(e, -0.5 * e, -1.0))
    };
    let hazards: [(&'static str, DVec3, &TexelMaker); 5] = [
        ("normal at and near -z (the tangent frame's pole)", DVec3::new(0.5, -0.3, -4.0), &pole),
        ("zero-length normal", light_near, &|r: &mut Rng, _| (r.sphere() * 2.0, DVec3::ZERO)),
        ("unnormalized normal (1e-6..1e6)", light_near, &|r: &mut Rng, i| (r.sphere() * 2.0, r.sphere() * 10f64.powi((i % 13) as i32 - 6))),
        ("light at the surface point", light_near, &|r: &mut Rng, _| (light_near, r.sphere())),
        ("light at distance 1e6", DVec3::new(1e6, 2e6, -1e6) / 3f64.sqrt(), &|r: &mut Rng, _| (r.sphere() * 2.0, r.sphere())),
    ];
    for (name, light, make) in hazards.iter() {
        for convention in [Convention::Seed, Convention::Exact] {
            let per = 512;
            let mut texels = Vec::new();
            for m in 0..materials.len() {
                for i in 0..per {
                    let (p, n) = make(&mut rng, i);
                    texels.push(Texel { position: p.as_vec3().to_array(), depth: 1.0, normal: n.as_vec3().to_array(), material: m as u32 });
                }
            }
            let gb = GBuffer::from_dense(texels.len() as u32, 1, &texels);
            let scene = Scene {
                path: "stress".into(),
                convention,
                width: gb.width,
                height: 1,
                camera: Camera {
                    eye: DVec3::new(0.0, 0.0, 9.0),
                    target: DVec3::ZERO,
                    up: DVec3::Y,
                    focal: [1.0, 1.0],
                    principal: [0.0, 0.0],
                },
                lights: vec![Light { position: *light, color: DVec3::splat(0.8), ambient: DVec3::splat(0.1) }],
                objects: (0..materials.len())
                    .map(|m| Object { mesh: "stress".into(), mesh_origin: String::new(), material: m, transform: Transform::IDENTITY })
                    .collect(),
                materials: materials.clone(),
            };
            let reference = crate::cpu::render(&scene, &gb);
            for &p in precisions {
                if !gpu.supports(p) {
                    continue;
                }
                let (got, _) = gpu.render(&scene, &gb, p)?;
                let mut row = HazardRow {
                    hazard: name,
                    precision: p.name(),
                    convention: if convention == Convention::Seed { "seed" } else { "exact" },
                    pixels: gb.pixel_count(),
                    nan: 0,
                    inf: 0,
                    max_rel: 0.0,
                };
                for (g, w) in got.values.iter().zip(&reference.values) {
                    row.nan += (g.is_nan() || w.is_nan()) as usize;
                    row.inf += (inf3(*g) || inf3(*w)) as usize;
                    row.max_rel = row.max_rel.max(rel_err(*g, *w, 1.0));
                }
                rows.push(row);
            }
        }
    }
    Ok(rows)
}

/// max |f(V,L) - f(L,V)| / max(|f|, 1e-3) over upper-hemisphere samples (CPU f64).
pub fn reciprocity(b: &Brdf, samples: &[Sample]) -> f64 {
    samples
        .iter()
        .filter(|s| s.l.dot(s.n) > 0.0 && s.v.dot(s.n) > 0.0)
        .map(|s| {
            let a = b.eval(&Lit::NONE, &Geometry::from_directions(s.v, s.l, s.n));
            let r = b.eval(&Lit::NONE, &Geometry::from_directions(s.l, s.v, s.n));
            (a - r).abs().max_element() / a.abs().max_element().max(r.abs().max_element()).max(1e-3)
        })
        .fold(0.0, f64::max)
}

/// Directional albedo of the green channel (the caller passes an albedo-1 BRDF): explore's
/// white furnace on the CPU twin, on a finer 180 x 360 grid.
pub fn directional_albedo(b: &Brdf, theta_l_deg: f64) -> f64 {
    let cpu = crate::eval::Evaluator { gpu: None };
    crate::eval::directional_albedo(&|p| cpu.eval(b, p), theta_l_deg, (180, 360)).map_or(f64::NAN, |a| a.y)
}

fn inf3(v: DVec3) -> bool {
    v.to_array().iter().any(|c| c.is_infinite())
}

/// When, where and on what inputs a suite ran (the stress suite, the BRDF Explorer report).
#[derive(Clone, Debug, Serialize)]
pub struct RunInfo {
    pub date: String,
    pub machine: String,
    pub device: crate::vk::DeviceInfo,
    pub random_samples: usize,
    pub seed: u64,
}

impl RunInfo {
    pub fn now(gpu: &GpuShader, random_samples: usize, seed: u64) -> RunInfo {
        RunInfo {
            date: crate::lab::bench::today(),
            machine: crate::lab::bench::machine_description(),
            device: gpu.ctx.info().clone(),
            random_samples,
            seed,
        }
    }

    /// "on DATE, MACHINE; device NAME (driver D). Seed S." for a report's first line.
    pub fn line(&self) -> String {
        format!("on {}, {}; device {} (driver {}). Seed {}.", self.date, self.machine, self.device.name, self.device.driver, self.seed)
    }
}

#[derive(Clone, Debug, Serialize)]
pub struct StressReport {
    #[serde(flatten)]
    pub run: RunInfo,
    pub rows: Vec<Row>,
    pub hazards: Vec<HazardRow>,
    /// (brdf, max relative asymmetry) over upper-hemisphere samples, CPU f64.
    pub reciprocity: Vec<(String, f64)>,
    /// (brdf, [(theta_l degrees, directional albedo)]), CPU f64, albedo 1.
    pub directional_albedo: Vec<(String, Vec<(f64, f64)>)>,
    /// (brdf label, its scalar parameters): what the two tables above evaluated.
    pub energy_params: Vec<(String, String)>,
    /// (precision, [(m, max rel error over well-conditioned sweep samples)]), Cook-Torrance.
    pub error_vs_roughness: Vec<(String, Vec<(f64, f64)>)>,
}

/// A documented bound exceeded: a row of default parameters whose largest relative error in
/// the well-conditioned region is over its subject's bound (`bound`).
#[derive(Clone, Debug, PartialEq)]
pub struct OverBound {
    pub model: &'static str,
    pub precision: &'static str,
    pub wc_max_rel: f64,
    pub bound: f64,
}

/// What a suite's report says of the models.
#[derive(Clone, Debug, PartialEq)]
pub enum Verdict {
    Pass,
    /// This many outputs (cases and hazards) were NaN or Inf: an error.
    NonFinite(usize),
    /// Bounds exceeded: a result (the check failed), not an error.
    OverBounds(Vec<OverBound>),
}

impl StressReport {
    pub fn verdict(&self) -> Verdict {
        let bad: usize = self.rows.iter().map(|x| x.nan + x.inf).sum::<usize>() + self.hazards.iter().map(|h| h.nan + h.inf).sum::<usize>();
        if bad > 0 {
            return Verdict::NonFinite(bad);
        }
        let over: Vec<OverBound> = self
            .rows
            .iter()
            .filter_map(|row| {
                let p = Precision::from_name(row.precision)?;
                let b = bound(row.model, p);
                (row.params == "default" && row.wc_max_rel > b).then_some(OverBound {
                    model: row.model,
                    precision: row.precision,
                    wc_max_rel: row.wc_max_rel,
                    bound: b,
                })
            })
            .collect();
        if over.is_empty() {
            Verdict::Pass
        } else {
            Verdict::OverBounds(over)
        }
    }
}

/// The whole suite: every case of every model at every precision, hazards, reciprocity,
/// directional albedo, error against roughness.
pub fn run_suite(
    gpu: &GpuShader,
    models: &[&str],
    precisions: &[Precision],
    random: usize,
    seed: u64,
    bar: &indicatif::ProgressBar,
) -> Result<StressReport> {
    let samples = samples(random, seed);
    let cases: Vec<Case> = models.iter().flat_map(|m| cases(m)).collect();
    let precisions: Vec<Precision> = precisions.iter().copied().filter(|&p| gpu.supports(p)).collect();
    bar.set_length((cases.len() * precisions.len() + 16 * 2 + 1) as u64);
    let mut rows = Vec::new();
    for c in &cases {
        let want = reference(c, &samples);
        for &p in &precisions {
            bar.set_message(format!("{} {} {}", c.model, c.label, p.name()));
            rows.push(run_case(gpu, c, p, &samples, &want)?);
            bar.inc(1);
        }
    }
    bar.set_message("geometric hazards");
    let hazards = hazards(gpu, &precisions, seed)?;
    bar.inc(1);
    let brdfs = energy_brdfs();
    let upper: Vec<Sample> = samples.iter().filter(|s| s.family == Family::Random).take(200_000).copied().collect();
    let reciprocity = brdfs.iter().map(|(n, _, b)| (n.to_string(), self::reciprocity(b, &upper))).collect();
    let energy_params = brdfs.iter().map(|(n, p, _)| (n.to_string(), p.to_string())).collect();
    let angles = [0.0, 15.0, 30.0, 45.0, 60.0, 70.0, 80.0, 85.0, 89.0];
    let directional_albedo =
        brdfs.iter().map(|(n, _, b)| (n.to_string(), angles.iter().map(|&a| (a, directional_albedo(b, a))).collect())).collect();
    let sweep: Vec<Sample> = samples.iter().filter(|s| s.family == Family::Sweep).copied().collect();
    let mut error_vs_roughness = Vec::new();
    for &p in precisions.iter().filter(|&&p| p != Precision::F64) {
        let mut pts = Vec::new();
        for k in 0..16 {
            let m = 10f64.powf(-4.0 + 5.0 * k as f64 / 15.0);
            bar.set_message(format!("cook-torrance m={m:.1e} {}", p.name()));
            let b = Instance::with(
                &cook_torrance::MODEL,
                &[("albedo", &[0.7; 3]), ("roughness", &[m]), ("r0", &[0.2]), ("denominator", &[1.0])],
            );
            let c = Case { model: "cook-torrance", label: "m".into(), target: EvalTarget::Brdf(b), scale: 0.7 };
            let r = run_case(gpu, &c, p, &sweep, &reference(&c, &sweep))?;
            pts.push((m, r.wc_max_rel));
            bar.inc(1);
        }
        error_vs_roughness.push((p.name().to_string(), pts));
    }
    Ok(StressReport {
        run: RunInfo::now(gpu, random, seed),
        rows,
        hazards,
        reciprocity,
        directional_albedo,
        energy_params,
        error_vs_roughness,
    })
}
