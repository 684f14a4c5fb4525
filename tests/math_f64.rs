//! glsl/math_f64.glsl's double functions (exp, log, pow, sin, cos, tan, asin, acos, atan,
//! atan2, exp2, log2, sinh, cosh, tanh, radians, degrees, and the expm1 under sinh and tanh) on
//! the device against Rust's f64 functions: ulp distance over each whole domain (log-uniform
//! magnitudes over every exponent, both signs, and a dense log sweep 2^-1074..2^10 where 0 is
//! a hard point), near the hard points (multiples of pi/2, 1 for log, the overflow and
//! underflow edges) and at the IEEE special values, the sign of a zero included.
mod common;
use common::*;
use shadelab::eval::Rng;

/// Distance in units in the last place; NaN against NaN is 0, NaN against a number is max.
fn ulps(a: f64, b: f64) -> u64 {
    if a.is_nan() || b.is_nan() {
        return if a.is_nan() && b.is_nan() { 0 } else { u64::MAX };
    }
    if a == b {
        return 0;
    }
    let key = |x: f64| {
        let i = x.to_bits() as i64;
        if i < 0 {
            i64::MIN - i
        } else {
            i
        }
    };
    key(a).abs_diff(key(b))
}

/// A double of uniformly random exponent in [lo, hi] (powers of two) and random mantissa and
/// sign.
fn any(rng: &mut Rng, lo: i32, hi: i32, signed: bool) -> f64 {
    let e = lo + (rng.next_u64() % (hi - lo + 1) as u64) as i32;
    let m = 1.0 + rng.uniform();
    let x = m * 2f64.powi(e);
    if signed && rng.next_u64() & 1 == 1 {
        -x
    } else {
        x
    }
}

const SPECIALS: [f64; 12] = [0.0, -0.0, 1.0, -1.0, 0.5, -0.5, 2.0, f64::INFINITY, f64::NEG_INFINITY, f64::NAN, f64::MIN_POSITIVE, 5e-324];

/// `n` magnitudes log-spaced over [2^lo, 2^hi] (every exponent, evenly in between), both signs
/// where `signed`: the dense sweep that reaches the tiny and huge arguments.
fn log_sweep(lo: f64, hi: f64, n: usize, signed: bool) -> Vec<f64> {
    let mut v = Vec::with_capacity(2 * n);
    for i in 0..=n {
        let x = (lo + (hi - lo) * i as f64 / n as f64).exp2();
        v.push(x);
        if signed {
            v.push(-x);
        }
    }
    v
}

/// A random argument of the one-argument functions added with sinh and tanh.
fn random_unary(name: &str, rng: &mut Rng) -> f64 {
    let u = rng.uniform() * 2.0 - 1.0;
    match name {
        "exp2" => u * 1080.0,
        "log2" => any(rng, -1074, 1023, false),
        "expm1" => u * 760.0,
        "sinh" | "cosh" => u * 715.0,
        "tanh" => u * 25.0,
        _ => any(rng, -1074, 1023, true),
    }
}

/// Arguments of `name`'s hard places: the overflow edges, integers (exp2) and powers of two
/// (log2), and the dense log sweep of magnitudes for the functions that are odd or near 1 at 0.
fn edges(name: &str) -> Vec<f64> {
    let ulp_around = |x: f64| [f64::from_bits(x.to_bits() - 1), x, f64::from_bits(x.to_bits() + 1)];
    let mut v: Vec<f64> = match name {
        "exp2" => (-1080..=1030).flat_map(|k| [k as f64, k as f64 + 0.5, k as f64 - 1e-9]).collect(),
        "log2" => (-1074..=1023)
            .flat_map(|k| ulp_around(2f64.powi(k)))
            .chain((1..2000).flat_map(|k| [1.0 + k as f64 * 1e-13, 1.0 - k as f64 * 1e-13, 1.0 + k as f64 * f64::EPSILON]))
            .collect(),
        "expm1" => [709.782712893384, -37.42994775023705, -40.0, 36.04365338911715, 0.34657359027997264]
            .iter()
            .flat_map(|&x| ulp_around(x))
            .collect(),
        "sinh" | "cosh" => {
            [710.4758600739439, 709.782712893384, 22.0, 1.0, 0.34657359027997264].iter().flat_map(|&x| ulp_around(x)).collect()
        }
        "tanh" => [22.0, 1.0, 2.7755575615628914e-17, 19.061547465398498].iter().flat_map(|&x| ulp_around(x)).collect(),
        "radians" => ulp_around(f64::MAX).to_vec(),
        "degrees" => ulp_around(f64::MAX / 57.29577951308232).to_vec(),
        _ => Vec::new(),
    };
    let signed: Vec<f64> = v.iter().map(|x| -x).collect();
    v.extend(signed);
    if name != "log2" {
        v.extend(log_sweep(-1074.0, 10.0, 200_000, true));
    }
    v
}

fn inputs(name: &str) -> Vec<[f64; 2]> {
    let mut rng = Rng::new(42);
    let mut v: Vec<[f64; 2]> = Vec::new();
    let binary = name == "pow" || name == "atan2";
    for &a in &SPECIALS {
        for &b in &SPECIALS {
            v.push([a, b]);
        }
    }
    if ADDED.contains(&name) {
        v.extend((0..200_000).map(|_| [random_unary(name, &mut rng), 0.0]));
        v.extend(edges(name).into_iter().map(|x| [x, 0.0]));
        return v;
    }
    for _ in 0..200_000 {
        let (a, b) = match name {
            "exp" => ((rng.uniform() * 2.0 - 1.0) * 760.0, 0.0),
            "log" => (any(&mut rng, -1074, 1023, false), 0.0),
            "pow" => {
                // Bases over the whole range with exponents that keep |y log x| near the
                // representable range, plus integer exponents of negative bases.
                let negative = rng.next_u64().is_multiple_of(8);
                let x = any(&mut rng, -1022, 1023, negative);
                let lim = 750.0 / x.abs().ln().abs().max(1e-300);
                let mut y = (rng.uniform() * 2.0 - 1.0) * lim.min(1e6);
                if x < 0.0 {
                    y = y.round();
                }
                (x, y)
            }
            "sin" | "cos" | "tan" => (any(&mut rng, -30, 1023, true), 0.0),
            "asin" | "acos" => {
                let scale = if rng.next_u64() & 1 == 0 { 1.0 } else { 1e-3 };
                ((rng.uniform() * 2.0 - 1.0) * scale, 0.0)
            }
            "atan" => (any(&mut rng, -1022, 1023, true), 0.0),
            _ => {
                let y = any(&mut rng, -1022, 1023, true);
                (y, any(&mut rng, -1022, 1023, true))
            }
        };
        v.push([a, if binary { b } else { 0.0 }]);
    }
    // The hard points: near multiples of pi/2 (trig), near 1 (log), the edges (exp).
    for k in 1..2000 {
        let m = k as f64 * std::f64::consts::FRAC_PI_2;
        v.push([m, 0.0]);
        v.push([f64::from_bits(m.to_bits() + 1), 0.0]);
        v.push([1.0 + k as f64 * 1e-13, 0.0]);
        v.push([1.0 - k as f64 * 1e-13, 0.0]);
    }
    for x in [709.782712893384, 709.78, -708.39, -745.13, -745.1332191019412, -744.5, 1e-300, 6.0e5, 1e22, 1e300, f64::MAX] {
        v.push([x, 0.5]);
    }
    v
}

/// The functions of the second group (the GLSL float functions that have no double form).
const ADDED: [&str; 8] = ["exp2", "log2", "expm1", "sinh", "cosh", "tanh", "radians", "degrees"];

fn reference(name: &str, a: f64, b: f64) -> f64 {
    match name {
        "exp" => a.exp(),
        "log" => a.ln(),
        "pow" => a.powf(b),
        "sin" => a.sin(),
        "cos" => a.cos(),
        "tan" => a.tan(),
        "asin" => a.asin(),
        "acos" => a.acos(),
        "atan" => a.atan(),
        "atan2" => a.atan2(b),
        "exp2" => a.exp2(),
        "log2" => a.log2(),
        "expm1" => a.exp_m1(),
        "sinh" => a.sinh(),
        "cosh" => a.cosh(),
        "tanh" => a.tanh(),
        "radians" => a.to_radians(),
        _ => a.to_degrees(),
    }
}

/// The largest ulp distance any function may have from Rust's: the docs' 2 ulp. Measured worst
/// on these inputs (lavapipe): exp, log, pow, sin, cos, atan, atan2, exp2, expm1 1; tan, asin,
/// acos, sinh, cosh, tanh 2; log2, radians, degrees 0. Where it is 2 the point is 1 ulp from
/// the exact value on one side and Rust's on the other (mpmath: cosh(710.143) ours 1 ulp above,
/// Rust's 1 below; tanh(-0.2477) ours correctly rounded, Rust's 2 ulp off).
const BOUND: u64 = 2;

/// Ulp distance, with a zero of the wrong sign counted as a failure (ulps treats them equal).
fn distance(got: f64, want: f64) -> u64 {
    if got == 0.0 && want == 0.0 && got.is_sign_negative() != want.is_sign_negative() {
        return u64::MAX;
    }
    ulps(got, want)
}

#[test]
fn every_f64_function_is_within_2_ulp_of_rusts() {
    let gpu = lavapipe();
    if !gpu.supports(shadelab::base::precision::Precision::F64) {
        panic!("the device has no shaderFloat64");
    }
    let mut report = Vec::new();
    for (name, _) in shadelab::pass::math_check::FUNCTIONS {
        let args = inputs(name);
        let got = gpu.eval_f64_math(name, &args).unwrap();
        let mut worst = (0u64, [0.0, 0.0], 0.0, 0.0);
        for (a, g) in args.iter().zip(&got) {
            let want = reference(name, a[0], a[1]);
            let d = distance(*g, want);
            if d > worst.0 {
                worst = (d, *a, *g, want);
            }
        }
        eprintln!("{name}: {} inputs, worst {} ulp at {:?}: {:e} vs {:e}", args.len(), worst.0, worst.1, worst.2, worst.3);
        report.push((name, worst));
    }
    for (name, (d, a, g, w)) in &report {
        assert!(*d <= BOUND, "{name}: {d} ulp at {a:?}: {g:e} vs {w:e} (bound {BOUND})");
    }
    finish(&gpu);
}

/// The suite covers every double function the library defines (its MATH_D_VEC1/2 lines).
#[test]
fn every_library_function_is_tested() {
    let src = include_str!("../glsl/math_f64.glsl");
    let tested: Vec<String> = shadelab::pass::math_check::FUNCTIONS.iter().map(|f| format!("{}_d", f.0)).collect();
    let mut n = 0;
    for line in src.lines().filter_map(|l| l.strip_prefix("MATH_D_VEC")) {
        let f = line.split(['(', ')']).nth(1).unwrap();
        assert!(tested.iter().any(|t| t == f), "{f} is not in math_check::FUNCTIONS");
        n += 1;
    }
    assert_eq!(n, 18, "the library's 17 GLSL functions and expm1");
}
