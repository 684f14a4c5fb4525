//! `multiscatter = true` (Kulla and Conty 2017, docs/energy.md) on ggx, cook-torrance
//! (`normalized`, the textbook form) and disney's specular lobe: the white furnace of each
//! compensated lobe within 1e-3 of 1 over roughness 0.01..1 and <N,V> 0.05..1, through the f64
//! twin and through the device at f64 (E by the energy rule, Cook-Torrance's G kinks as panel
//! ends), the uncompensated loss printed beside it; the device against the twin at f32 and f64
//! at points; the compensated lobes' reciprocity (exact for the added lobe, the stress suite's
//! measure for the sum); the Fresnel averages against a midpoint rule written here.
mod common;
use common::*;
use glam::DVec3;
use shadelab::base::precision::Precision;
use shadelab::eval::energy::{albedo, Rule};
use shadelab::lab::energy as lib;
use shadelab::models::cook_torrance::CookTorrance;
use shadelab::models::ggx::{multiscatter, Ggx};
use shadelab::models::Instance;
use shadelab::pass::GpuShader;
use shadelab::scene::setting::Setting;

const ROUGH: [f64; 10] = [0.01, 0.015, 0.03, 0.1, 0.2, 0.35, 0.5, 0.7, 0.85, 1.0];
const MU: [f64; 11] = [0.05, 0.06, 0.08, 0.1, 0.2, 0.35, 0.5, 0.7, 0.85, 0.95, 1.0];

/// The compensated models in their white-furnace settings (`lib::load`'s: ggx kd 0, ks 1,
/// Fresnel off; cook-torrance albedo 1, r0 1, here its textbook form; disney base colour 1,
/// metallic 1, no clearcoat or sheen), and the parameter the rows run over.
/// (model, its flags besides `multiscatter`, its roughness key).
type Compensated = (&'static str, &'static [(&'static str, bool)], &'static str);
const MODELS: [Compensated; 3] =
    [("ggx", &[], "alpha"), ("cook-torrance", &[("normalized", true)], "roughness"), ("disney", &[], "roughness")];

/// A model in its white-furnace setting, compensated or not.
fn white(model: &str, extra: &[(&str, bool)], compensated: bool) -> lib::Subject {
    let set = |k: &str, v: bool| Setting { key: k.into(), values: vec![toml::Value::Boolean(v)] };
    let sets: Vec<Setting> = extra.iter().map(|&(k, v)| set(k, v)).chain([set("multiscatter", compensated)]).collect();
    lib::load(model, &sets, None).unwrap()
}

/// The furnace's integration: the half-vector rule at twice the order and more panels than
/// the tables are built with (so the rule's own error does not cancel between the table and
/// the measurement; 1e-7 and below against the adaptive quadrature at these cells).
const FINE: Rule = Rule { order: 24, theta_panels: 7, phi_panels: 4 };

/// E at MU for every roughness of ROUGH: on the device at `precision`, else (None) the f64 twin.
fn furnace(gpu: Option<&GpuShader>, s: &lib::Subject, precision: Precision) -> Vec<Vec<f64>> {
    ROUGH
        .iter()
        .map(|&r| {
            let b = lib::at(s, r);
            let eval = lib::pair_eval(gpu, &b, precision);
            albedo(&eval, &MU, &FINE, &lib::shape(&b)).unwrap().iter().map(|e| e.x).collect()
        })
        .collect()
}

/// Prints the three.js-style table and returns the largest |E - 1| of the compensated lobe.
fn report(what: &str, single: &[Vec<f64>], multi: &[Vec<f64>]) -> f64 {
    println!("{what}\n| roughness | NoV | single scatter | compensated |\n|---|---|---|---|");
    let mut worst: f64 = 0.0;
    for (k, &r) in ROUGH.iter().enumerate() {
        for (i, &mu) in MU.iter().enumerate() {
            println!("| {r} | {mu} | {:.5} | {:.6} |", single[k][i], multi[k][i]);
            worst = worst.max((multi[k][i] - 1.0).abs());
        }
    }
    println!("{what}: largest |compensated - 1| {worst:.2e}");
    worst
}

#[test]
fn every_compensated_lobe_keeps_the_white_furnace_within_1e3_on_the_twin_and_the_device() {
    let gpu = lavapipe();
    for (model, extra, param) in MODELS {
        let (off, on) = (white(model, extra, false), white(model, extra, true));
        assert_eq!(on.param.unwrap().key, param);
        let single = furnace(None, &off, Precision::F64);
        let twin = furnace(None, &on, Precision::F64);
        let worst = report(&format!("{model} twin f64"), &single, &twin);
        assert!(worst <= 1e-3, "{model} twin: {worst}");
        // The loss the compensation restores is real (so the bound above is not met trivially).
        assert!(single[9][10] < 0.6, "{model}: {}", single[9][10]);
        if gpu.supports(Precision::F64) {
            let dev_single = furnace(Some(&gpu), &off, Precision::F64);
            let dev = furnace(Some(&gpu), &on, Precision::F64);
            let worst = report(&format!("{model} device f64"), &dev_single, &dev);
            assert!(worst <= 1e-3, "{model} device: {worst}");
            let apart = dev.iter().flatten().zip(twin.iter().flatten()).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
            println!("{model} device f64 against the twin: largest |difference| {apart:.2e}");
            assert!(apart <= 1e-9, "{model}: {apart}");
        } else {
            eprintln!("f64 not supported on this device: the device furnace skipped");
        }
    }
    finish(&gpu);
}

/// Disney's anisotropic lobes read the isotropic table at alpha = sqrt(ax ay): the furnace
/// error that approximation leaves, measured over ROUGH x MU (docs/energy.md: 3.9e-2 at
/// anisotropic 0.5, where single scattering loses up to 0.72; 0.36 at 1, where it loses 0.89
/// and ax = 3.2 at roughness 1 lies beyond the table), held to 1.25 times that, and below the
/// loss it compensates.
#[test]
fn disneys_anisotropic_compensation_stays_near_the_furnace() {
    for (aniso, measured, share) in [(0.5, 3.9e-2, 0.1), (1.0, 0.36, 0.5)] {
        let load = |ms: bool| {
            let set = |k: &str, v: toml::Value| Setting { key: k.into(), values: vec![v] };
            let sets = [set("multiscatter", toml::Value::Boolean(ms)), set("anisotropic", toml::Value::Float(aniso))];
            lib::load("disney", &sets, None).unwrap()
        };
        let worst = |s: &lib::Subject| furnace(None, s, Precision::F64).iter().flatten().map(|e| (e - 1.0).abs()).fold(0.0, f64::max);
        let (single, compensated) = (worst(&load(false)), worst(&load(true)));
        println!("disney anisotropic {aniso}: largest |E - 1| single scattering {single:.3e}, compensated {compensated:.3e}");
        assert!(compensated <= 1.25 * measured, "anisotropic {aniso}: {compensated}");
        assert!(compensated <= share * single, "anisotropic {aniso}: {compensated} against {single}");
    }
}

/// Point samples over the hemisphere, grazing ones included (gpu_vs_cpu.rs's construction).
fn points() -> Vec<[DVec3; 3]> {
    let dirs = |a: f64, b: f64| DVec3::new(a.sin() * b.cos(), a.sin() * b.sin(), a.cos());
    let r = |d: DVec3| d.as_vec3().as_dvec3().normalize();
    (0..500).map(|i| i as f64).map(|f| [r(dirs(0.003 * f % 1.55, f)), r(dirs(0.0029 * f % 1.55, 2.0 * f)), r(DVec3::Z)]).collect()
}

/// The compensated instances the point tests use, with their f32 and f64 bounds against the
/// twin (10x what lavapipe, Mesa 25, measured; printed).
fn cases() -> Vec<(Instance, f64, f64)> {
    let ggx = |kd, ks, alpha, fresnel| Ggx { kd, ks, alpha, ior: 1.5, fresnel, multiscatter: 1.0 }.instance();
    let ct = |m, r0, normalized| {
        CookTorrance { albedo: DVec3::new(0.9, 0.7, 0.5), m, r0, denominator: 4.0, normalized, multiscatter: 1.0 }.instance()
    };
    let disney = |roughness, anisotropic| {
        Instance::with(
            &shadelab::models::disney::MODEL,
            &[
                ("base_color", &[0.9, 0.6, 0.3]),
                ("metallic", &[0.8]),
                ("roughness", &[roughness]),
                ("anisotropic", &[anisotropic]),
                ("multiscatter", &[1.0]),
            ],
        )
    };
    vec![
        // A Fresnel-tinted case, a narrow lobe, the roughest (measured 3.0e-7, 2.2e-16;
        // 2.6e-5, 2.8e-14; 3.8e-7, 2.2e-16).
        (ggx(0.3, 0.5, 0.3, 1.0), 3e-6, 3e-15),
        (ggx(0.0, 1.0, 0.02, 0.0), 3e-4, 3e-13),
        (ggx(0.1, 0.9, 1.0, 1.0), 4e-6, 3e-15),
        (ct(0.3, 0.4, 1.0), 1e-4, 1e-13),
        (ct(0.05, 0.9, 1.0), 1e-4, 1e-13),
        (ct(0.5, 0.2, 0.0), 1e-4, 1e-13),
        (disney(0.5, 0.0), 1e-4, 1e-13),
        (disney(0.9, 0.7), 1e-4, 1e-13),
    ]
}

/// The instance with its `multiscatter` key off.
fn uncompensated(b: &Instance) -> Instance {
    let (at, _) = b.model.offset("multiscatter").unwrap();
    let mut v = b.values.clone();
    v[at] = 0.0;
    Instance::new(b.model, v)
}

#[test]
fn the_device_matches_the_twin_with_multiscatter_on() {
    let gpu = lavapipe();
    let samples = points();
    let err = |g: DVec3, want: DVec3| (g - want).abs().max_element() / want.abs().max_element().max(1e-3);
    for (b, b32, b64) in cases() {
        let label = b.label();
        let off = uncompensated(&b);
        let twin: Vec<DVec3> = samples.iter().map(|s| shadelab::models::brdf_radiance(&b, s[0], s[1], s[2])).collect();
        let single: Vec<DVec3> = samples.iter().map(|s| shadelab::models::brdf_radiance(&off, s[0], s[1], s[2])).collect();
        let added = twin.iter().zip(&single).map(|(a, b)| (a.x - b.x) / a.x.max(1e-3)).fold(0.0, f64::max);
        assert!(added > 1e-3, "{label}: the compensation adds {added} at most");
        for (prec, bound) in [(Precision::F32, b32), (Precision::F64, b64)] {
            if !gpu.supports(prec) {
                continue;
            }
            let target = shadelab::pass::shadergen::EvalTarget::Brdf(b.clone());
            let got = gpu.eval_points(&target, &samples, prec).unwrap();
            let worst = got.iter().zip(&twin).map(|((g, _), w)| err(*g, *w)).fold(0.0, f64::max);
            println!("{label}: device {} against the twin {worst:.2e}", prec.name());
            assert!(worst <= bound, "{label} {}: {worst:.3e} > {bound:e}", prec.name());
        }
    }
    finish(&gpu);
}

#[test]
fn the_compensated_lobes_are_reciprocal() {
    let p = Ggx { kd: 0.2, ks: 0.8, alpha: 0.4, ior: 1.5, fresnel: 1.0, multiscatter: 1.0 };
    for (v, l) in points().iter().map(|s| (s[0], s[1])) {
        // The added lobe alone: symmetric by construction, so exactly.
        assert_eq!(multiscatter::lobe(&p, l.z, v.z), multiscatter::lobe(&p, v.z, l.z));
    }
    // Every compensated instance whose single-scattering lobe is reciprocal (the sheet's
    // Cook-Torrance, 1/<V,N> alone, is not), pointwise and by the stress suite's measure over
    // its own sample set (sweeps, singular pairs, random ones), as every model's reciprocity
    // is checked.
    let set = shadelab::eval::samples(20_000, 1);
    let n = DVec3::Z;
    let sheet = |b: &Instance| b.model.name == "cook-torrance" && b.values[b.model.offset("normalized").unwrap().0] == 0.0;
    for (b, _, _) in cases().into_iter().filter(|(b, _, _)| !sheet(b)) {
        for (v, l) in points().iter().map(|s| (s[0], s[1])) {
            let (a, c) = (shadelab::models::brdf_radiance(&b, v, l, n), shadelab::models::brdf_radiance(&b, l, v, n));
            assert!((a - c).abs().max_element() <= 1e-12 * a.abs().max_element().max(1.0), "{}: {v} {l}: {a} against {c}", b.label());
        }
        let r = shadelab::lab::stress::reciprocity(&b, &set);
        println!("{}: reciprocity {r:.2e}", b.label());
        assert!(r <= 1e-13, "{}: {r}", b.label());
    }
}

#[test]
fn the_fresnel_average_matches_a_midpoint_rule() {
    for ior in [1.05, 1.5, 3.0] {
        let n = 200_000;
        let want: f64 = (0..n)
            .map(|i| {
                let mu = (i as f64 + 0.5) / n as f64;
                2.0 * mu * shadelab::models::ggx::fresnel(mu, ior) / n as f64
            })
            .sum();
        let got = multiscatter::f_avg(ior);
        assert!((got - want).abs() <= 1e-8, "ior {ior}: {got} against {want}");
        // The tint is 1 at F_avg = 1 (Fresnel off) and below F_avg where F_avg < 1.
        assert!(multiscatter::tint(got, 0.6) < got);
    }
    assert_eq!(multiscatter::tint(1.0, 0.6), 1.0);
    // Schlick's average, F0 + (1 - F0)/21, against the same midpoint rule.
    for f0 in [0.0, 0.04, 0.5, 1.0] {
        let n = 200_000;
        let want: f64 =
            (0..n).map(|i| (i as f64 + 0.5) / n as f64).map(|mu| 2.0 * mu * (f0 + (1.0 - f0) * (1.0 - mu).powi(5)) / n as f64).sum();
        let got = shadelab::models::energy::schlick_average(f0);
        assert!((got - want).abs() <= 1e-9, "f0 {f0}: {got} against {want}");
    }
}
