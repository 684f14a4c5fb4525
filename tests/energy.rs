//! `shadelab energy` and `eval::energy`: the GGX table (device f32) against an independent f64
//! integration written here (GGX again, integrated over the inverse CDF of D cos theta_H by a
//! dense midpoint rule); the rule's own f64 result against the adaptive quadrature; E_avg of a
//! Lambertian; an energy-gaining .brdf file flagged and its compensation refused; bad input
//! refused with the key named; the files' layouts.
mod common;
use common::*;
use glam::DVec3;
use shadelab::base::precision::Precision;
use shadelab::eval::energy::{albedo_and_average, Rule, Shape};
use shadelab::lab::energy::{self as lib, Options};
use shadelab::scene::setting::Setting;
use std::f64::consts::PI;

/// E of GGX (F = 1, ks = 1, kd = 0) at <N,V> = mu: tan^2 theta_H = alpha^2 t / (1 - t) maps t
/// uniform to D cos theta_H, so E = int G (V.H) / (<N,V> <N,H>) dt dphi / (2 pi), L = the
/// mirror of V about H, 0 where L is below the horizon; t = 1 - (1 - w)^2 takes the
/// integrand's (1 - t)^-1/2 at grazing views (H near the horizon), midpoint in w and phi.
fn ggx_reference(alpha: f64, mu: f64) -> f64 {
    let (nt, np) = (4000, 1000);
    let v = DVec3::new((1.0 - mu * mu).sqrt(), 0.0, mu);
    let a2 = alpha * alpha;
    let g1 = |c: f64| 2.0 * c / (c + (a2 + (1.0 - a2) * c * c).sqrt());
    let mut sum = 0.0;
    for i in 0..nt {
        let w = (i as f64 + 0.5) / nt as f64;
        let t = 1.0 - (1.0 - w) * (1.0 - w);
        let dt = 2.0 * (1.0 - w);
        let tan2 = a2 * t / (1.0 - t);
        let ct = 1.0 / (1.0 + tan2).sqrt();
        let st = (1.0 - ct * ct).sqrt();
        for j in 0..np {
            // phi over [0, pi], twice (GGX is symmetric about the plane of V and N).
            let p = (j as f64 + 0.5) / np as f64 * PI;
            let h = DVec3::new(st * p.cos(), st * p.sin(), ct);
            let vh = v.dot(h);
            let l = 2.0 * vh * h - v;
            if l.z <= 0.0 || vh <= 0.0 {
                continue;
            }
            sum += dt * g1(l.z) * g1(mu) * vh / (mu * ct);
        }
    }
    sum / (nt * np) as f64
}

fn ggx() -> lib::Subject {
    lib::load("ggx", &[], None).unwrap()
}

#[test]
fn the_ggx_table_on_the_device_matches_an_independent_f64_integration() {
    let gpu = lavapipe();
    let s = ggx();
    assert_eq!(s.param.unwrap().key, "alpha");
    let o = Options { range: (0.05, 1.0), res: 8, ..Default::default() };
    let t = lib::table(Some(&gpu), &s, &o, Precision::F32, &indicatif::ProgressBar::hidden()).unwrap();
    assert_eq!(t.mu[0], 1.0 / 16.0);
    for (k, i) in [(0, 0), (0, 7), (3, 2), (5, 5), (7, 0), (7, 7)] {
        let want = ggx_reference(t.r[k], t.mu[i]);
        let got = t.e[k][i][0];
        let rel = (got / want - 1.0).abs();
        println!("alpha {:.4} mu {:.4}: table {got:.8} reference {want:.8} relative {rel:.2e}", t.r[k], t.mu[i]);
        assert!(rel <= 1e-4, "alpha {} mu {}: {got} against {want}", t.r[k], t.mu[i]);
        assert_eq!(t.e[k][i][0], t.e[k][i][2], "F = 1: a white table");
    }
    finish(&gpu);
}

/// The goal of 1e-4 for every built-in with a roughness, Cook-Torrance's kinked G included (the
/// sheet's form and the textbook one, at the 32 x 32 table whose mu = 1/64 cells were the
/// hardest: 2.2e-3 without the kinks as panel ends, 1.8e-4 without the extra phi_H panel).
#[test]
fn the_rules_f64_result_agrees_with_the_adaptive_quadrature_of_the_twin() {
    let normalized = Setting { key: "normalized".into(), values: vec![toml::Value::Boolean(true)] };
    let subjects = [
        (ggx(), 4),
        (lib::load("cook-torrance", &[], None).unwrap(), 32),
        (lib::load("cook-torrance", &[normalized], None).unwrap(), 32),
        (lib::load("disney", &[], None).unwrap(), 4),
    ];
    for (s, res) in subjects {
        let o = Options { range: (0.01, 1.0), res, ..Default::default() };
        let t = lib::table(None, &s, &o, Precision::F64, &indicatif::ProgressBar::hidden()).unwrap();
        let (checks, what) = lib::spot_check(None, &s, &o, &t).unwrap();
        assert!(what.contains("adaptive"), "{what}");
        let worst = checks.iter().map(|c| c.relative).fold(0.0, f64::max);
        println!("{}: largest spot-check error {worst:.2e}", s.name);
        for c in &checks {
            assert!(c.relative <= 1e-4, "{}: {c:?}", s.name);
        }
    }
}

#[test]
fn a_lambertian_of_albedo_one_has_e_avg_one() {
    // The sheet's Lambert BRDF is f = albedo (no 1/pi): albedo 1/pi reflects all it receives.
    let gpu = lavapipe();
    let b = shadelab::models::lambert_brdf::instance(DVec3::splat(1.0 / PI));
    for p in [Precision::F32, Precision::F64] {
        let eval = lib::pair_eval(Some(&gpu), &b, p);
        let (e, avg) = albedo_and_average(&eval, &[0.05, 0.5, 1.0], &Rule::DEFAULT, 8, &Shape::SYMMETRIC).unwrap();
        let tol = if p == Precision::F32 { 1e-6 } else { 1e-12 };
        assert!((avg - 1.0).abs().max_element() < tol, "{p:?}: E_avg {avg}");
        assert!(e.iter().all(|e| (*e - 1.0).abs().max_element() < tol), "{p:?}: E {e:?}");
    }
    finish(&gpu);
    // It has no roughness-like parameter: the command says so.
    let (code, _, err) = shadelab(&["energy", "lambert-brdf", "-o", scratch_dir("energy-lambert").join("o").to_str().unwrap()]);
    assert_eq!(code, 1, "{err}");
    assert!(err.contains("no roughness-like parameter") && err.contains("--param"), "{err}");
}

const GAINING: &str = "analytic\n::begin parameters\nfloat roughness 0.01 1 0.5\n::end parameters\n::begin shader\nvec3 BRDF( vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y )\n{\n    return vec3((1.0 + roughness) / 3.14159265);\n}\n::end shader\n";

#[test]
fn a_brdf_file_that_gains_energy_is_flagged_and_its_compensation_refused() {
    let dir = scratch_dir("energy-gain");
    let file = dir.join("gain.brdf");
    std::fs::write(&file, GAINING).unwrap();
    let out = dir.join("out");
    let (code, stdout, err) = shadelab(&["energy", file.to_str().unwrap(), "--res", "4", "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("GAINS ENERGY"), "{stdout}");
    assert!(err.contains("gains energy") && err.contains("refused"), "{err}");
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("energy.json")).unwrap()).unwrap();
    assert_eq!(j["gains_energy"], true);
    // E = 1 + r exactly: the table's parameter is the file's slider.
    let r = j["table"]["r"][0].as_f64().unwrap();
    let e = j["table"]["e"][0][0][0].as_f64().unwrap();
    assert!((e / (1.0 + r) - 1.0).abs() < 1e-6, "{e} at roughness {r}");
    let s = lib::load(file.to_str().unwrap(), &[], None).unwrap();
    let o = Options { res: 2, ..Default::default() };
    let gpu = lavapipe();
    let t = lib::table(Some(&gpu), &s, &o, Precision::F32, &indicatif::ProgressBar::hidden()).unwrap();
    let e = t.for_compensation("gain.brdf").unwrap_err().to_string();
    assert!(e.contains("gain.brdf") && e.contains("gains energy") && e.contains("refused"), "{e}");
    assert!(ggx_table_small().for_compensation("ggx").is_ok());
    finish(&gpu);
}

fn ggx_table_small() -> lib::Table {
    let o = Options { res: 2, ..Default::default() };
    lib::table(None, &ggx(), &o, Precision::F64, &indicatif::ProgressBar::hidden()).unwrap()
}

#[test]
fn bad_input_is_refused_with_the_key_named() {
    let dir = scratch_dir("energy-bad");
    let out = dir.join("o");
    let o = out.to_str().unwrap();
    for (args, says) in [
        (vec!["ggx", "--param", "sheen"], "--param sheen: ggx has no such key"),
        (vec!["ggx", "--param", "fresnel"], "not a number"),
        (vec!["disney", "--range", "0.5..2"], "roughness = 2 is outside its bounds"),
        (vec!["ggx", "--range", "1..0.5"], "LO < HI"),
        (vec!["ggx", "--range", "abc"], "expected LO..HI"),
        (vec!["ggx", "--res", "0"], "--res 0: expected 1..=1024"),
        (vec!["ggx", "--res", "1025"], "--res 1025"),
        (vec!["phong"], "unknown BRDF \"phong\""),
        (vec!["ggx", "--set", "alpha=0.1,0.2"], "one value per key"),
    ] {
        let mut a = vec!["energy"];
        a.extend(&args);
        a.extend(["-o", o]);
        let (code, _, err) = shadelab(&a);
        assert_eq!(code, 1, "{args:?}: {err}");
        assert!(err.contains(says), "{args:?}: {err}");
        assert!(!out.exists(), "{args:?} wrote an output");
    }
}

#[test]
fn the_files_hold_the_table_in_their_documented_layouts() {
    let dir = scratch_dir("energy-files");
    let out = dir.join("o");
    let (code, stdout, err) = shadelab(&["energy", "cook-torrance", "--res", "4", "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("cook-torrance: 4 x 4 table over roughness"), "{stdout}");
    let j: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("energy.json")).unwrap()).unwrap();
    let side: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(out.join("energy.bin.json")).unwrap()).unwrap();
    assert_eq!(side["channels"], 1);
    let bin = std::fs::read(out.join("energy.bin")).unwrap();
    assert_eq!(bin.len(), 4 * (16 + 4));
    let f = |at: usize| f32::from_le_bytes(bin[4 * at..4 * at + 4].try_into().unwrap());
    let avg_at = side["E_avg"]["offset_bytes"].as_u64().unwrap() as usize / 4;
    for k in 0..4 {
        for i in 0..4 {
            assert_eq!(f(k * 4 + i), j["table"]["e"][k][i][0].as_f64().unwrap() as f32);
        }
        assert_eq!(f(avg_at + k), j["table"]["e_avg"][k][0].as_f64().unwrap() as f32);
    }
    let glsl = std::fs::read_to_string(out.join("energy.glsl")).unwrap();
    assert!(glsl.contains("const float ENERGY_E[16] = float[](") && glsl.contains("const float ENERGY_E_AVG[4]"), "{glsl}");
    let exr = exr::prelude::read_all_flat_layers_from_file(out.join("energy.exr")).unwrap();
    let names: Vec<String> = exr.layer_data[0].channel_data.list.iter().map(|c| c.name.to_string()).collect();
    assert_eq!(names, ["E.Y", "E_avg.Y"]);
    for name in ["e_mu.png", "e_avg.png", "index.md"] {
        assert!(out.join(name).is_file(), "{name}");
    }
}

/// The F = 1 GGX lobe at alpha, single scattering plus (with `compensated`) the table's lobe
/// (1 - E(<N,L>))(1 - E(<N,V>)) / (pi (1 - E_avg)) added here, apart from the unit's
/// `multiscatter` key, at (V, L) pairs in the evaluation frame.
fn ggx_white(alpha: f64, compensated: bool) -> impl Fn(&[(DVec3, DVec3)]) -> Vec<DVec3> + Sync {
    use shadelab::models::ggx::{get_radiance, multiscatter};
    let t = multiscatter::table();
    let (x, y) = shadelab::models::tangent_frame(DVec3::Z);
    move |pairs: &[(DVec3, DVec3)]| {
        let single = |v, l| get_radiance(&multiscatter::white(alpha), &shadelab::models::Geometry::with_frame(v, l, DVec3::Z, x, y));
        let added = |v: DVec3, l: DVec3| if compensated && l.z > 0.0 && v.z > 0.0 { t.lobe(l.z, v.z, alpha) } else { 0.0 };
        pairs.iter().map(|&(v, l)| single(v, l) + added(v, l)).collect()
    }
}

/// The white furnace of GGX's F = 1 lobe compensated by the table (f64, through the
/// half-vector rule) and of its single-scattering lobe, over roughness and view; prints the
/// table docs/energy.md shows and returns the largest |E - 1| of the compensated one.
fn ggx_furnace(rough: &[f64], mus: &[f64]) -> f64 {
    use shadelab::models::energy::rule::albedo_of;
    let mut worst: f64 = 0.0;
    println!("| alpha | NoV | single scatter | compensated |\n|---|---|---|---|");
    for &r in rough {
        let e1 = albedo_of(&ggx_white(r, false), mus, &Rule::DEFAULT, &Shape::SYMMETRIC);
        let e2 = albedo_of(&ggx_white(r, true), mus, &Rule::DEFAULT, &Shape::SYMMETRIC);
        for ((mu, a), b) in mus.iter().zip(&e1).zip(&e2) {
            println!("| {r} | {mu} | {:.5} | {:.6} |", a.x, b.x);
            worst = worst.max((b.x - 1.0).abs());
        }
    }
    worst
}

const FURNACE_ROUGH: [f64; 10] = [0.01, 0.015, 0.03, 0.1, 0.2, 0.35, 0.5, 0.7, 0.85, 1.0];
const FURNACE_MU: [f64; 11] = [0.05, 0.06, 0.08, 0.1, 0.2, 0.35, 0.5, 0.7, 0.85, 0.95, 1.0];

#[test]
fn compensated_ggx_keeps_the_white_furnace_within_1e3() {
    let worst = ggx_furnace(&FURNACE_ROUGH, &FURNACE_MU);
    println!("largest |furnace - 1|: {worst:.2e}");
    assert!(worst <= 1e-3, "{worst}");
    // The lobe is reciprocal by its form; the table's reading is too (the same E at both ends).
    let t = shadelab::models::ggx::multiscatter::table();
    for (a, b) in [(0.1, 0.7), (0.05, 1.0), (0.3, 0.31)] {
        assert_eq!(t.lobe(a, b, 0.4), t.lobe(b, a, 0.4));
    }
}
