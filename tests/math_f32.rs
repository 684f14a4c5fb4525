//! The f32 elementary functions on the device: the driver's built-ins and glsl/math_f32.glsl's
//! replacements, each against Rust's f64 function rounded to f32 (correctly rounded but for
//! rare double roundings), in ulp over each whole domain (log-uniform magnitudes over every
//! normal exponent, both signs) and near the hard points.
mod common;
use common::*;
use shadelab::eval::Rng;
use shadelab::models::brdf_file::f32_math::{F32Math, REPLACED};
use shadelab::pass::math_check_f32::FUNCTIONS;

/// Distance in units in the last place; NaN against NaN is 0, NaN against a number is max. A
/// reference below the normal range against 0 or another subnormal is 0: lavapipe flushes f32
/// subnormals to zero.
fn ulps(got: f32, want: f32) -> u32 {
    if got.is_nan() || want.is_nan() {
        return if got.is_nan() && want.is_nan() { 0 } else { u32::MAX };
    }
    if want.abs() < f32::MIN_POSITIVE && got.abs() < f32::MIN_POSITIVE {
        return 0;
    }
    let key = |x: f32| {
        let i = x.to_bits() as i32;
        if i < 0 {
            i32::MIN - i
        } else {
            i
        }
    };
    key(got).abs_diff(key(want))
}

/// A float of uniformly random exponent in [lo, hi] and random mantissa, either sign where
/// `signed`.
fn any(rng: &mut Rng, lo: i32, hi: i32, signed: bool) -> f32 {
    let e = lo + (rng.next_u64() % (hi - lo + 1) as u64) as i32;
    let x = ((1.0 + rng.uniform()) * 2f64.powi(e)) as f32;
    if signed && rng.next_u64() & 1 == 1 {
        -x
    } else {
        x
    }
}

const SPECIALS: [f32; 10] = [0.0, -0.0, 1.0, -1.0, 0.5, -0.5, 2.0, f32::INFINITY, f32::NEG_INFINITY, f32::NAN];

/// One random argument pair of `name` over its domain.
fn random(name: &str, rng: &mut Rng) -> [f32; 2] {
    let u = (rng.uniform() * 2.0 - 1.0) as f32;
    match name {
        "exp" => [u * 104.0, 0.0],
        "exp2" => [u * 150.0, 0.0],
        "sinh" | "cosh" => [u * 90.0, 0.0],
        "tanh" | "atanh" if rng.next_u64() & 1 == 0 => [any(rng, -126, -1, true), 0.0],
        "tanh" => [u * 10.0, 0.0],
        "atanh" => [u, 0.0],
        "asin" | "acos" if rng.next_u64() & 1 == 0 => [any(rng, -126, -1, true), 0.0],
        "asin" | "acos" => [u, 0.0],
        "acosh" => [1.0 + any(rng, -23, 126, false), 0.0],
        "log" | "log2" | "sqrt" | "inversesqrt" => [any(rng, -126, 127, false), 0.0],
        "pow" => {
            // Integer exponents of negative bases too (the files' pow(g - c, 2)).
            let negative = rng.next_u64().is_multiple_of(8);
            let x = any(rng, -126, 127, negative);
            let lim = 127.0 / (x as f64).abs().log2().abs().max(1e-30);
            let y = ((rng.uniform() * 2.0 - 1.0) * lim.min(1e4)) as f32;
            [x, if negative { y.round() } else { y }]
        }
        "atan2" | "div" => [any(rng, -126, 127, true), any(rng, -126, 127, true)],
        _ => [any(rng, -126, 127, true), 0.0],
    }
}

/// Arguments at the hard places: near 1 and -1 (the inverse trigonometry's ends), near
/// multiples of pi/2, exact quotients of atan2's quadrants.
fn edges(name: &str) -> Vec<[f32; 2]> {
    let mut v = Vec::new();
    let near = |x: f32, k: u32| [f32::from_bits(x.to_bits() - k), f32::from_bits(x.to_bits() + k)];
    for k in 1..4000u32 {
        for x in near(1.0, k).into_iter().chain(near(-1.0, k)) {
            v.push([x, 1.0]);
        }
        let m = (k as f64 * std::f64::consts::FRAC_PI_2) as f32;
        v.push([m, -1.0]);
        v.push([f32::from_bits(m.to_bits() + 1), 0.5]);
    }
    if name == "atan2" {
        for &a in &SPECIALS {
            for &b in &SPECIALS {
                v.push([a, b]);
            }
        }
    }
    v.extend(SPECIALS.iter().map(|&a| [a, 2.0]));
    v.retain(|a| in_domain(name, a[0], a[1]));
    v
}

/// Where GLSL defines the function (outside, any result is allowed).
fn in_domain(name: &str, a: f32, b: f32) -> bool {
    match name {
        "log" | "log2" | "sqrt" => a >= 0.0,
        "inversesqrt" => a > 0.0,
        "pow" => a > 0.0 || (a == 0.0 && b > 0.0) || (a < 0.0 && b.fract() == 0.0),
        "asin" | "acos" => a.abs() <= 1.0,
        "acosh" => a >= 1.0,
        "atanh" => a.abs() < 1.0,
        "atan2" => !(a == 0.0 && b == 0.0),
        "div" => b != 0.0,
        _ => true,
    }
}

fn inputs(name: &str) -> Vec<[f32; 2]> {
    let mut rng = Rng::new(42);
    let mut v: Vec<[f32; 2]> = (0..200_000).map(|_| random(name, &mut rng)).collect();
    v.extend(edges(name));
    v
}

fn reference(name: &str, a: f32, b: f32) -> f32 {
    let (a, b) = (a as f64, b as f64);
    (match name {
        "exp" => a.exp(),
        "exp2" => a.exp2(),
        "log" => a.ln(),
        "log2" => a.log2(),
        "pow" => a.powf(b),
        "sqrt" => a.sqrt(),
        "inversesqrt" => 1.0 / a.sqrt(),
        "sin" => a.sin(),
        "cos" => a.cos(),
        "tan" => a.tan(),
        "asin" => a.asin(),
        "acos" => a.acos(),
        "atan" => a.atan(),
        "atan2" => a.atan2(b),
        "sinh" => a.sinh(),
        "cosh" => a.cosh(),
        "tanh" => a.tanh(),
        "asinh" => a.asinh(),
        "acosh" => a.acosh(),
        "atanh" => a.atanh(),
        _ => a / b,
    }) as f32
}

/// The worst ulp distance of `name` by `math` over its inputs, and where.
fn worst(gpu: &shadelab::pass::GpuShader, name: &str, math: F32Math) -> (u32, [f32; 2], f32, f32) {
    let args = inputs(name);
    let got = gpu.eval_f32_math(name, &args, math).unwrap();
    let mut w = (0, [0.0; 2], 0.0, 0.0);
    for (a, g) in args.iter().zip(&got) {
        let want = reference(name, a[0], a[1]);
        let d = ulps(*g, want);
        if d > w.0 {
            w = (d, *a, *g, want);
        }
    }
    w
}

/// The largest ulp distance from Rust's f64 function rounded to f32 that a function of the
/// library, or a built-in it does not replace, may have. Measured worst on these inputs
/// (lavapipe, Mesa 25): every library function 0 ulp; the built-ins kept: sqrt 0, inversesqrt 1,
/// division 0.
const BOUND: u32 = 2;

#[test]
fn every_f32_function_is_within_2_ulp_and_the_driver_is_not() {
    let gpu = lavapipe();
    let mut failures = Vec::new();
    for (name, _) in FUNCTIONS {
        let replaced = REPLACED.contains(name);
        let mut line = format!("{name}:");
        for math in [F32Math::Driver, F32Math::Accurate] {
            let (d, a, g, w) = worst(&gpu, name, math);
            line += &format!(" {} {d} ulp at {a:?} ({g:e} vs {w:e});", math.name());
            // What the library does not replace must be within the bound as the driver has it.
            if (math == F32Math::Accurate || !replaced) && d > BOUND {
                failures.push(format!("{name} {}: {d} ulp at {a:?}: {g:e} vs {w:e}", math.name()));
            }
            // The switch is real: each replaced built-in is worse than the bound somewhere.
            if math == F32Math::Driver && replaced && d <= BOUND {
                failures.push(format!("{name}: the driver's is within {BOUND} ulp ({d}): no need to replace it"));
            }
        }
        eprintln!("{line}");
    }
    assert!(failures.is_empty(), "{failures:#?}");
    finish(&gpu);
}

/// Every NAME_f the library defines is measured (REPLACED), and the other way round.
#[test]
fn every_library_function_is_tested() {
    let src = include_str!("../glsl/math_f32.glsl");
    let defined: Vec<&str> =
        src.lines().filter_map(|l| l.strip_prefix("MATH_F_VEC")).map(|l| l.split(['(', ')']).nth(1).unwrap()).collect();
    let tested: Vec<String> = REPLACED.iter().map(|f| format!("{f}_f")).collect();
    assert_eq!(defined, tested);
}
