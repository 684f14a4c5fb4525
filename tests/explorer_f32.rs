//! Every BRDF Explorer file (but the three diagnostic views) at f32 on the device against its
//! f64 evaluation, beside an independent f32 emulation of the same file (tests/common/glsl_f32:
//! an interpreter of its GLSL, each operation rounded once in the file's order, the elementary
//! functions correctly rounded): with the accurate f32 library the device is within 10x of the
//! emulation (or of 4 f32 ulp where the emulation is better than that). The inputs are the
//! folder report's (sweeps, singular configurations, random pairs; fewer random ones), its
//! error measure too: per channel, over the well-conditioned samples where f64 is finite,
//! floor 1e-3 x the largest |f64| there.
mod common;
#[path = "common/glsl_f32/mod.rs"]
mod glsl_f32;

use common::*;
use glam::DVec3;
use shadelab::base::precision::Precision;
use shadelab::eval::{samples, well_conditioned, Sample};
use shadelab::models::brdf_file::{file::BrdfFile, model::model, model::DIAGNOSTIC};
use shadelab::models::Instance;
use shadelab::pass::shadergen::{EvalTarget, F32Math};
use shadelab::pass::GpuShader;
use std::path::{Path, PathBuf};

/// Random pairs beside the sweeps and singular configurations (the folder report's 1e6 would
/// take minutes here).
const RANDOM: usize = 2_000;

/// 4 f32 ulp (4 x 2^-23, 4.8e-7): below it the emulation's error is no yardstick.
const ULP4: f64 = 4.0 * f32::EPSILON as f64;

/// Files whose emulation is further than 1e-3 from f64 on well-conditioned samples, with what
/// was measured (the bar is twice that). d_exponential: exp(-acos(<N,H>) / c) at c = 0.1, where
/// L and V are mirror images (H = N): f32's <N,H> is 1 - 2^-24, acos of it 3.45e-4, so the
/// result is 3.45e-3 low (acos's slope is infinite at 1). The device's H rounds otherwise
/// there: its worst is 4.3e-5, elsewhere; so for this file the 10x bar is a loose one.
const EMULATION_LOOSER: [(&str, f64); 1] = [("d_exponential.brdf", 3.45e-3)];

fn folder() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/brdf-explorer")
}

fn files() -> Vec<PathBuf> {
    let mut v: Vec<PathBuf> = std::fs::read_dir(folder())
        .expect("../shared/brdf-explorer")
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "brdf"))
        .filter(|p| !DIAGNOSTIC.contains(&p.file_name().unwrap().to_str().unwrap()))
        .collect();
    v.sort();
    v
}

/// The largest error and the sample it is at.
struct Worst {
    err: f64,
    at: usize,
}

/// The folder report's measure: per channel |got - f64| / max(|f64|, floor), NaN as inf, over
/// the well-conditioned samples where f64 is finite.
fn worst(set: &[Sample], got: &[DVec3], reference: &[DVec3], floor: f64) -> Worst {
    let mut w = Worst { err: 0.0, at: 0 };
    for (i, ((s, g), r)) in set.iter().zip(got).zip(reference).enumerate() {
        if well_conditioned(s) && r.is_finite() {
            let e = (0..3).map(|c| (g[c] - r[c]).abs() / r[c].abs().max(floor)).fold(0.0, f64::max);
            let e = if e.is_nan() { f64::INFINITY } else { e };
            if e > w.err {
                w = Worst { err: e, at: i };
            }
        }
    }
    w
}

/// The sample's (V, L, N, X, Y) as the device gets them at f32.
fn inputs(s: &Sample) -> [[f32; 3]; 5] {
    let (x, y) = shadelab::models::geometry::tangent_frame(s.n);
    [s.v, s.l, s.n, x, y].map(|d| d.as_vec3().to_array())
}

/// The emulation of `path` at every sample (an unsupported construct fails, naming the file).
fn emulate(path: &Path, set: &[Sample]) -> Vec<DVec3> {
    let name = path.file_name().unwrap().to_string_lossy();
    let text = std::fs::read_to_string(path).unwrap();
    let program = glsl_f32::Program::parse(&text).unwrap_or_else(|e| panic!("{name}: the emulation does not parse it: {e}"));
    let mut it = program.interp().unwrap_or_else(|e| panic!("{name}: the emulation does not support {e}"));
    set.iter()
        .map(|s| {
            let [v, l, n, x, y] = inputs(s);
            let r = it.brdf(l, v, n, x, y).unwrap_or_else(|e| panic!("{name}: the emulation does not support {e}"));
            DVec3::from_array(r.map(f64::from))
        })
        .collect()
}

struct Row {
    file: String,
    emulated: Worst,
    accurate: Worst,
    driver: Worst,
}

fn measure(gpu: &GpuShader, path: &Path, set: &[Sample]) -> Row {
    let file = path.file_name().unwrap().to_string_lossy().into_owned();
    let m = model(BrdfFile::load(path).unwrap());
    let target = EvalTarget::Brdf(Instance::new(m, m.defaults().unwrap_or_default()));
    let triples: Vec<[DVec3; 3]> = set.iter().map(|s| [s.v, s.l, s.n]).collect();
    let eval = |p: Precision, math: F32Math| {
        let r = gpu.eval_points_with(&target, &triples, p, math).unwrap_or_else(|e| panic!("{file}: {e}"));
        r.into_iter().map(|(v, _)| v).collect::<Vec<DVec3>>()
    };
    let reference = eval(Precision::F64, F32Math::Accurate);
    let floor = shadelab::eval::samples::relative_floor(set, &reference);
    let emulated = emulate(path, set);
    // Outside the well-conditioned region f32 may overflow where f64 does not (g_duer's 1e64).
    for (i, (e, r)) in emulated.iter().zip(&reference).enumerate() {
        let s = &set[i];
        assert!(!well_conditioned(s) || !r.is_finite() || e.is_finite(), "{file}: emulation {e} where f64 is {r} at {}", at(s));
    }
    let row = Row {
        emulated: worst(set, &emulated, &reference, floor),
        accurate: worst(set, &eval(Precision::F32, F32Math::Accurate), &reference, floor),
        driver: worst(set, &eval(Precision::F32, F32Math::Driver), &reference, floor),
        file,
    };
    let sane = EMULATION_LOOSER.iter().find(|(f, _)| *f == row.file).map_or(1e-3, |(_, measured)| 2.0 * measured);
    let (e, s) = (row.emulated.err, at(&set[row.emulated.at]));
    assert!(e <= sane, "{}: the emulation is {e:e} from f64 (bar {sane:e}) at {s}", row.file);
    row
}

/// A sample's place: its cosines with N and the azimuth between L and V.
fn at(s: &Sample) -> String {
    let (nl, nv) = (s.l.dot(s.n), s.v.dot(s.n));
    let phi = (s.l.y.atan2(s.l.x) - s.v.y.atan2(s.v.x)).to_degrees();
    format!("{:?} <N,L> {nl:.4} <N,V> {nv:.4} dphi {phi:.1}", s.family)
}

/// orennayar.brdf's interpretation against the hand transcription: within 2.4e-7 relative.
fn check_hand_transcription(set: &[Sample]) {
    let text = std::fs::read_to_string(folder().join("orennayar.brdf")).unwrap();
    let program = glsl_f32::Program::parse(&text).unwrap();
    let mut it = program.interp().unwrap();
    let mut max: f64 = 0.0;
    for s in set.iter().filter(|s| well_conditioned(s)) {
        let [v, l, n, x, y] = inputs(s);
        let got = it.brdf(l, v, n, x, y).unwrap()[0] as f64;
        let want = oren_nayar_f32::oren_nayar_f32(l, v, n, 0.9, 30.0) as f64;
        let e = if got == want || (got.is_nan() && want.is_nan()) { 0.0 } else { (got - want).abs() / want.abs() };
        assert!(e <= 2.4e-7, "orennayar.brdf: interpreted {got:e}, transcribed {want:e} at {}", at(s));
        max = max.max(e);
    }
    eprintln!("orennayar.brdf: interpreter against the hand transcription, largest relative difference {max:.2e}");
}

#[test]
fn explorer_f32_within_10x_of_correctly_rounded_f32() {
    let gpu = lavapipe();
    let set = samples(RANDOM, 1);
    check_hand_transcription(&set);
    let rows: Vec<Row> = files().iter().map(|p| measure(&gpu, p, &set)).collect();
    assert_eq!(rows.len(), 37, "BRDF Explorer's 40 files less the 3 diagnostic views");
    eprintln!("{:<24} {:>10} {:>10} {:>10}  worst device-accurate sample", "file", "emulation", "accurate", "driver");
    for r in &rows {
        eprintln!(
            "{:<24} {:>10.3e} {:>10.3e} {:>10.3e}  {}",
            r.file,
            r.emulated.err,
            r.accurate.err,
            r.driver.err,
            at(&set[r.accurate.at])
        );
    }
    let mut failed = Vec::new();
    for r in &rows {
        let bound = 10.0 * r.emulated.err.max(ULP4);
        if r.accurate.err > bound {
            failed.push(format!("{}: {:e} > {bound:e} at {}", r.file, r.accurate.err, at(&set[r.accurate.at])));
        }
    }
    assert!(failed.is_empty(), "device accurate f32 above 10x the emulation: {failed:#?}");
    finish(&gpu);
}

/// The constructs no BRDF Explorer file uses, on a file of their own: integer arithmetic,
/// loops, out and inout parameters, swizzle and index assignment, overloads.
#[test]
fn interpreter_constructs() {
    let text = "::begin parameters\nfloat a 0 1 .25\nbool b 1\ncolor c .1 .2 .3\n::end parameters\n::begin shader\n\
        const int K = 7;\n\
        void split(float x, out float lo, inout float acc) { lo = floor(x); acc += fract(x); }\n\
        float f(float x) { return 2.0 * x; }\n\
        float f(int x) { return float(x / 2); }\n\
        vec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) {\n\
            int s = 0;\n\
            for (int i = 0; i < K; i++) { if (i == 5) break; if (i == 1) continue; s += i; }\n\
            int w = 10; while (w > 3) w -= 4;\n\
            float lo, acc = 1.0; split(2.75, lo, acc);\n\
            vec3 v = c; v.yz = vec2(K / 2, K % 4); v[0] = f(3) + f(0.5);\n\
            float t = b ? mix(1.0, 3.0, a) : 0.0;\n\
            return vec3(s, w, lo + acc) + vec3(t) * 0.0 + v * vec3(1, 1, 1) + vec3(0, 0, smoothstep(0.0, 1.0, a));\n\
        }\n::end shader\n";
    let program = glsl_f32::Program::parse(text).unwrap();
    let mut it = program.interp().unwrap();
    let z = [0.0, 0.0, 1.0];
    let r = it.brdf(z, z, z, z, z).unwrap();
    // s = 0 + 2 + 3 + 4, w = 2, lo + acc = 2 + 1.75; v = (1 + 1, 3, 3); smoothstep(0, 1, .25).
    let want = [9.0 + 2.0, 2.0 + 3.0, 3.75 + 3.0 + 0.25 * 0.25 * (3.0 - 2.0 * 0.25)];
    assert_eq!(r, want);
    let bad = "::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y) { mat3 m; return L; }\n::end shader\n";
    let e = glsl_f32::Program::parse(bad).unwrap().interp().unwrap().brdf(z, z, z, z, z).unwrap_err();
    assert!(e.contains("Mat3"), "{e}");
}
