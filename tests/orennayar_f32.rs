//! BRDF Explorer's orennayar.brdf at f32 on the device against its f64 evaluation, beside the
//! same formula evaluated in Rust f32 with the file's operation order and correctly rounded
//! elementary functions (f64's rounded to f32): with the accurate f32 library the device is
//! within 10x of that emulation and below 1e-5 at the file's defaults; with `--f32-math
//! driver` (the driver's acos, sin, tan, pow) it is far above it.
mod common;
use common::*;
use glam::DVec3;
use shadelab::base::precision::Precision;
use shadelab::models::brdf_file::{file::BrdfFile, model::model};
use shadelab::models::Instance;
use shadelab::pass::shadergen::{EvalTarget, F32Math};

/// Correctly rounded f32 functions: the f64 function of the exact argument, rounded once.
fn cr(f: fn(f64) -> f64, x: f32) -> f32 {
    f(x as f64) as f32
}

fn dot(a: [f32; 3], b: [f32; 3]) -> f32 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// normalize as v * inversesqrt(dot(v, v)), the inverse square root correctly rounded.
fn normalize(v: [f32; 3]) -> [f32; 3] {
    let r = (1.0 / (dot(v, v) as f64).sqrt()) as f32;
    v.map(|c| c * r)
}

/// orennayar.brdf's BRDF, line by line in f32.
fn oren_nayar_f32(l: [f32; 3], v: [f32; 3], n: [f32; 3], rho: f32, sigma: f32) -> f32 {
    const PI: f32 = std::f32::consts::PI;
    let powi = |x: f32, k: i32| (x as f64).powi(k) as f32;
    let vdotn = dot(v, n);
    let ldotn = dot(l, n);
    let theta_r = cr(f64::acos, vdotn);
    let sigma2 = powi(sigma * PI / 180.0, 2);
    let a = normalize([v[0] - n[0] * vdotn, v[1] - n[1] * vdotn, v[2] - n[2] * vdotn]);
    let b = normalize([l[0] - n[0] * ldotn, l[1] - n[1] * ldotn, l[2] - n[2] * ldotn]);
    let cos_phi_diff = dot(a, b);
    let theta_i = cr(f64::acos, ldotn);
    let alpha = theta_i.max(theta_r);
    let beta = theta_i.min(theta_r);
    if alpha > PI / 2.0 {
        return 0.0;
    }
    let c1 = 1.0 - 0.5 * sigma2 / (sigma2 + 0.33);
    let mut c2 = 0.45 * sigma2 / (sigma2 + 0.09);
    if cos_phi_diff >= 0.0 {
        c2 *= cr(f64::sin, alpha);
    } else {
        c2 *= cr(f64::sin, alpha) - powi(2.0 * beta / PI, 3);
    }
    let c3 = 0.125 * sigma2 / (sigma2 + 0.09) * powi((4.0 * alpha * beta) / (PI * PI), 2);
    let l1 =
        rho / PI * (c1 + cos_phi_diff * c2 * cr(f64::tan, beta) + (1.0 - cos_phi_diff.abs()) * c3 * cr(f64::tan, (alpha + beta) / 2.0));
    let l2 = 0.17 * rho * rho / PI * sigma2 / (sigma2 + 0.13) * (1.0 - cos_phi_diff * (4.0 * beta * beta) / (PI * PI));
    l1 + l2
}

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
        gpu.set_f32_math(math);
        let r = gpu.eval_points(&target, &set, p).unwrap();
        gpu.set_f32_math(F32Math::Accurate);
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
