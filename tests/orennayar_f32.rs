//! BRDF Explorer's orennayar.brdf at f32 on the device against its f64 evaluation, beside the
//! same formula evaluated in Rust f32 with the file's operation order and correctly rounded
//! elementary functions (f64's rounded to f32): with the accurate f32 library the device is
//! within 10x of that emulation and below 1e-5 at the file's defaults; with `--f32-math
//! driver` (the driver's acos, sin, tan, pow) it is far above it.
mod common;
use common::oren_nayar_f32::oren_nayar_f32;
use common::*;
use glam::DVec3;
use shadelab::base::precision::Precision;
use shadelab::models::brdf_file::{file::BrdfFile, model::model};
use shadelab::models::Instance;
use shadelab::pass::shadergen::{EvalTarget, F32Math};

/// The stress report's inputs (`shadelab stress` on the file: its default 1e6 random pairs,
/// seed 1, with the sweeps and singular configurations, rounded to f32 as the device gets
/// them), where it measures f32: the well-conditioned ones.
fn samples() -> Vec<[DVec3; 3]> {
    let set = shadelab::eval::samples(1_000_000, 1);
    set.iter().filter(|s| shadelab::eval::well_conditioned(s)).map(|s| [s.v, s.l, s.n]).collect()
}

/// The largest relative error of `got` against `want` (floor 1e-3 of the largest |want|, as
/// the stress report).
fn max_rel(got: &[f64], want: &[f64]) -> f64 {
    let floor = 1e-3 * want.iter().fold(0.0f64, |m, w| m.max(w.abs()));
    got.iter().zip(want).map(|(g, w)| (g - w).abs() / w.abs().max(floor)).fold(0.0, f64::max)
}

struct Errors {
    emulated: f64,
    accurate: f64,
    driver: f64,
}

fn errors(gpu: &shadelab::pass::GpuShader, values: Vec<f64>) -> Errors {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/brdf-explorer/orennayar.brdf");
    let m = model(BrdfFile::load(&path).unwrap());
    let (rho, sigma) = (values[0] as f32, values[1] as f32);
    let target = EvalTarget::Brdf(Instance::new(m, values));
    let set = samples();
    let eval = |p: Precision, math: F32Math| {
        let r = gpu.eval_points_with(&target, &set, p, math).unwrap();
        r.into_iter().map(|(v, _)| v.x).collect::<Vec<f64>>()
    };
    let reference = eval(Precision::F64, F32Math::Accurate);
    let f = |d: DVec3| d.as_vec3().to_array();
    let emulated: Vec<f64> = set.iter().map(|[v, l, n]| oren_nayar_f32(f(*l), f(*v), f(*n), rho, sigma) as f64).collect();
    Errors {
        emulated: max_rel(&emulated, &reference),
        accurate: max_rel(&eval(Precision::F32, F32Math::Accurate), &reference),
        driver: max_rel(&eval(Precision::F32, F32Math::Driver), &reference),
    }
}

#[test]
fn orennayar_f32_is_within_10x_of_correctly_rounded_f32_and_the_driver_is_not() {
    let gpu = lavapipe();
    // Measured (lavapipe, Mesa 25): defaults emulated 6.05e-6, accurate 7.08e-6 (bounds 6.05e-5
    // and 1e-5), driver 4.53e-4; rho 0.6, sigma 75: emulated 7.01e-5, accurate 6.30e-5 (bound
    // 7.01e-4), driver 1.38e-3. The emulation's own error is the formula's: near V = N or L = N
    // the azimuth (normalize of a small V - N<V,N>) loses digits in any f32.
    for (what, values) in [("defaults (rho 0.9, sigma 30)", vec![0.9, 30.0]), ("rho 0.6, sigma 75", vec![0.6, 75.0])] {
        let e = errors(&gpu, values);
        eprintln!("{what}: emulated f32 {:.3e}, device accurate {:.3e}, device driver {:.3e}", e.emulated, e.accurate, e.driver);
        assert!(e.accurate <= 10.0 * e.emulated, "{what}: {:e} > 10 x {:e}", e.accurate, e.emulated);
        assert!(e.driver > 10.0 * e.emulated, "{what}: the driver's functions are as good: {:e}", e.driver);
        if what.starts_with("defaults") {
            assert!(e.accurate < 1e-5, "{what}: {:e}", e.accurate);
        }
    }
    finish(&gpu);
}
