//! The stress suite in small: no NaN or Inf anywhere, every model within its stated error
//! bound on a fixed seeded sample set, CPU and GPU agreeing on where each guard fires,
//! reciprocity where the model is reciprocal, and the directional-albedo integrator checked
//! against the Lambert BRDF's closed form.
mod common;
use common::*;
use glam::DVec3;
use shadelab::eval::{samples, well_conditioned, Family, Sample};
use shadelab::lab::stress::*;
use shadelab::models::cook_torrance::{self, CookTorrance};
use shadelab::models::lambert_brdf;
use shadelab::models::oren_nayar::{self, OrenNayar};
use shadelab::pass::shadergen::{EvalTarget, Precision};

/// 20 000 random pairs plus the sweeps and singular sets (seed 1, as docs/accuracy/accuracy.md).
fn sample_set() -> Vec<Sample> {
    samples(20_000, 1)
}

#[test]
fn no_nan_or_inf_and_every_model_within_its_bound() {
    let gpu = lavapipe();
    let s = sample_set();
    for model in models() {
        for case in cases(model) {
            let want = reference(&case, &s);
            for p in Precision::ALL {
                let row = run_case(&gpu, &case, p, &s, &want).unwrap();
                assert_eq!(row.nan + row.inf, 0, "{model} {} {}: {} NaN, {} Inf", case.label, p.name(), row.nan, row.inf);
                if case.label == "default" {
                    eprintln!("{model} {}: well-conditioned max rel {:.3e} (bound {:.1e})", p.name(), row.wc_max_rel, bound(model, p));
                    assert!(
                        row.wc_max_rel <= bound(model, p),
                        "{model} {}: {:.3e} > bound {:e}",
                        p.name(),
                        row.wc_max_rel,
                        bound(model, p)
                    );
                }
                if p != Precision::F16 {
                    // f64 and f32 compare at the same power-of-two thresholds: identical masks.
                    assert_eq!(row.guard_mismatches, 0, "{model} {} {}: guard masks differ", case.label, p.name());
                }
            }
        }
    }
    finish(&gpu);
}

#[test]
fn guards_fire_where_the_singularities_are() {
    // The suite's singular inputs must actually reach each guard, or the mask test is empty.
    let gpu = lavapipe();
    let s = sample_set();
    // Every guard a model declares (and NORMALIZE_MIN_LEN, which L = -V reaches) fires on some
    // input of one of its subjects' default cases.
    let mut fired = std::collections::BTreeMap::new();
    let mut expected = std::collections::BTreeSet::from(["NORMALIZE_MIN_LEN"]);
    for (m, subject) in shadelab::models::stress_subjects() {
        expected.extend(m.guards.iter().filter(|g| g.fires).map(|g| g.name));
        let case = cases(subject.id).remove(0);
        let row = run_case(&gpu, &case, Precision::F64, &s, &reference(&case, &s)).unwrap();
        for (g, n) in row.guards_fired {
            *fired.entry(g).or_insert(0) += n;
        }
    }
    for g in expected {
        assert!(fired.get(g).copied().unwrap_or(0) > 0, "guard {g} never fired");
    }
    finish(&gpu);
}

#[test]
fn geometric_hazards_through_the_shading_pass() {
    let gpu = lavapipe();
    for h in hazards(&gpu, &Precision::ALL, 7).unwrap() {
        assert_eq!(h.nan + h.inf, 0, "{} {} {}", h.hazard, h.convention, h.precision);
        let limit = Precision::from_name(h.precision).unwrap().pixel_bound();
        assert!(h.max_rel <= limit, "{} {} {}: {:.3e}", h.hazard, h.convention, h.precision, h.max_rel);
    }
    finish(&gpu);
}

#[test]
fn reciprocal_models_are_reciprocal_and_cook_torrance_is_not() {
    let s = sample_set();
    let albedo = DVec3::new(0.3, 0.6, 0.9);
    for b in [
        lambert_brdf::instance(albedo),
        OrenNayar { albedo, sigma2: 0.4, phi: oren_nayar::AZIMUTH }.instance(),
        OrenNayar { albedo, sigma2: 0.4, phi: oren_nayar::POLAR }.instance(),
    ] {
        // Measured 0 for all three (tests/model_claims.rs measures the same); a few ulps allowed.
        assert!(reciprocity(&b, &s) <= 1e-15, "{b:?}: {}", reciprocity(&b, &s));
    }
    let ct = CookTorrance { albedo, m: 0.4, r0: 0.2, denominator: 4.0, normalized: 0.0, multiscatter: 0.0 }.instance();
    assert!(reciprocity(&ct, &s) > 0.1, "the sheet's Cook-Torrance divides by <V,N> only");
}

#[test]
fn directional_albedo_of_lambert_is_pi_times_albedo() {
    let b = lambert_brdf::instance(DVec3::splat(0.5));
    for theta in [0.0, 45.0, 89.0] {
        let a = directional_albedo(&b, theta);
        assert!((a - 0.5 * std::f64::consts::PI).abs() < 1e-4, "{theta}: {a}");
    }
}

/// Inputs one f32 ulp either side of a guard's threshold, and on it: CPU (f64 on the same f32
/// inputs) and GPU (f32 and f64) must cut at the same value, so the guard fires below the
/// threshold on both sides and not at or above it.
#[test]
fn guards_cut_at_the_same_value_one_ulp_either_side() {
    let (ct_vn_min, on_proj_min) = (cook_torrance::CT_VN_MIN.value, oren_nayar::ON_PROJ_MIN.value);
    let gpu = lavapipe();
    let around = |t: f64| {
        let t = t as f32;
        [f32::from_bits(t.to_bits() - 1), t, f32::from_bits(t.to_bits() + 1)].map(|x| x as f64)
    };
    let n = DVec3::Z;
    let s = |v: DVec3, l: DVec3| Sample { v, l, n, family: Family::Singular };
    // <V,N> at CT_VN_MIN: V's z component is exactly that cosine against N = z.
    let ct: Vec<Sample> = around(ct_vn_min).iter().map(|&c| s(DVec3::new(1.0, 0.0, c), DVec3::new(0.3, 0.4, 0.866))).collect();
    // The tangent projection of L at ON_PROJ_MIN: L = (p, 0, 1) projects to (p, 0, 0).
    let on: Vec<Sample> = around(on_proj_min).iter().map(|&p| s(DVec3::new(0.6, 0.0, 0.8), DVec3::new(p, 0.0, 1.0))).collect();
    for (model, set, guard) in [("cook-torrance", ct, "CT_VN_MIN"), ("oren-nayar-azimuth", on, "ON_PROJ_MIN")] {
        let case = cases(model).remove(0);
        let want = reference(&case, &set);
        let cpu_fired: Vec<bool> = want.iter().map(|(_, bits)| *bits != 0).collect();
        assert_eq!(cpu_fired, [true, false, false], "{model}: the CPU fires {guard} below the threshold only");
        for p in [Precision::F32, Precision::F64] {
            let row = run_case(&gpu, &case, p, &set, &want).unwrap();
            assert_eq!(row.guard_mismatches, 0, "{model} {}: {guard} cuts elsewhere on the GPU", p.name());
            let fired = row.guards_fired.iter().find(|(g, _)| g == guard).map_or(0, |(_, n)| *n);
            assert_eq!(fired, 1, "{model} {}: {guard} fires once of three", p.name());
        }
    }
    finish(&gpu);
}

/// Every model with a CPU twin has stress subjects, and each subject has a case at each end of
/// each bounded number or colour parameter's accepted interval (the registry's min and max,
/// and 0 where 0 is also accepted), the other values at the subject's base.
#[test]
fn every_subject_has_a_case_at_each_end_of_each_bounded_parameter() {
    use shadelab::models::{Kind, Shading, MODELS};
    for m in MODELS.iter().filter(|m| m.has_cpu_twin()) {
        assert!(!m.stress.is_empty(), "{} has no stress subject", m.id);
    }
    for (m, s) in shadelab::models::stress_subjects() {
        let values: Vec<Vec<f64>> = cases(s.id)
            .into_iter()
            .map(|c| match c.target {
                EvalTarget::Brdf(b) | EvalTarget::Material { shading: Shading::Model(b), .. } => b.values,
                EvalTarget::Material { .. } => panic!("{}: a case that is not one model", s.id),
            })
            .collect();
        for p in m.params.iter().filter(|p| matches!(p.kind, Kind::Range | Kind::Shape | Kind::Color)) {
            let (at, _) = m.offset(p.key).unwrap();
            let ends = if p.zero { vec![0.0, p.min, p.max] } else { vec![p.min, p.max] };
            for end in ends {
                let hit = values.iter().any(|v| v[at..at + p.kind.width()].iter().all(|&x| x == end));
                assert!(hit, "{}: no stress case with {} = {end}", s.id, p.key);
            }
        }
    }
}

/// 10x the larger of cpu-f64 and gpu-f64 measured (lavapipe, Mesa 25) against the source
/// formula, per case where a case stands out; the rest measured 0 to 3.72e-14.
fn formula_bound(subject: &str, case: &str) -> f64 {
    match (subject, case) {
        ("ggx", "alpha=0.01") => 1.1e-11,                // 1.01e-12
        ("ggx", "alpha=0.0001") => 2.1e-12,              // 2.07e-13
        ("disney", "roughness=0") => 1.3e-12,            // 1.22e-13
        ("disney", "roughness=1") => 1.4e-12,            // 1.39e-13
        ("disney", "edge clearcoat=1e6") => 1.9e-12,     // 1.84e-13
        ("disney", "edge clearcoat_gloss=1") => 3.1e-12, // 3.02e-13
        ("disney", "base_color=0") => 5.8e-13,           // 5.79e-14
        _ => 3.8e-13,                                    // at most 3.72e-14 (disney anisotropic=1)
    }
}

/// The stress suite's truth (the CPU twin, `reference`) and the device's f64 on the same
/// inputs, for every model with a source formula (ggx, disney), in every case, against that
/// formula: both sides consume the host-side derived terms, so only an independent
/// transcription catches an error there (Disney's diffuse losing its 1/pi passed the rest).
#[test]
fn the_stress_reference_and_the_device_f64_agree_with_the_source_formulas() {
    let gpu = lavapipe();
    // The random pairs of the suite's well-conditioned region (the files are 0/0 on the
    // horizon and take <V,H> apart from <L,H> where L nears -V).
    // Renormalized in f64: the suite rounds its samples to f32, off unit length by up to 6e-8,
    // and the twins (unlike the files' formulas) take L and V as unit vectors.
    let s: Vec<Sample> = sample_set()
        .into_iter()
        .filter(|x| x.family == Family::Random && well_conditioned(x))
        .map(|x| Sample { l: x.l.normalize(), v: x.v.normalize(), ..x })
        .collect();
    assert!(s.len() > 4000, "{}", s.len());
    let frame = |x: &Sample| {
        let (tx, ty) = shadelab::models::tangent_frame(x.n);
        [x.l, x.v, x.n, tx, ty]
    };
    let mut checked = 0;
    for (m, subject) in shadelab::models::stress_subjects().filter(|(m, _)| m.reference.is_some()) {
        let formula = m.reference.as_ref().unwrap().formula;
        for case in cases(subject.id) {
            let EvalTarget::Brdf(b) = &case.target else { continue };
            // The source file has no multiple-scattering term: those cases have no formula
            // (tests/multiscatter.rs checks them against the furnace and the twin).
            if b.model.offset("multiscatter").is_some_and(|(o, _)| b.values[o] != 0.0) {
                continue;
            }
            let want: Vec<DVec3> = s.iter().map(|x| formula(&b.values, &frame(x))).collect();
            let floor = 1e-3 * want.iter().map(|w| w.abs().max_element()).fold(0.0, f64::max);
            let rel = |got: &[DVec3]| {
                got.iter().zip(&want).map(|(g, w)| (*g - *w).abs().max_element() / w.abs().max_element().max(floor)).fold(0.0, f64::max)
            };
            let cpu: Vec<DVec3> = reference(&case, &s).into_iter().map(|r| r.0).collect();
            let triples: Vec<[DVec3; 3]> = s.iter().map(|x| [x.v, x.l, x.n]).collect();
            let dev: Vec<DVec3> = gpu.eval_points(&case.target, &triples, Precision::F64).unwrap().into_iter().map(|r| r.0).collect();
            let (ec, ed) = (rel(&cpu), rel(&dev));
            eprintln!("{} {}: cpu-f64 {ec:.2e}, gpu-f64 {ed:.2e}", subject.id, case.label);
            let b = formula_bound(subject.id, &case.label);
            assert!(ec <= b && ed <= b, "{} {}: cpu-f64 {ec:.3e}, gpu-f64 {ed:.3e} > {b:e}", subject.id, case.label);
            checked += 1;
        }
    }
    assert!(checked >= 10, "{checked} cases");
    finish(&gpu);
}
