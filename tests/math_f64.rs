//! glsl/math_f64.glsl's double exp, log, pow, sin, cos, tan, asin, acos, atan and atan2 on the
//! device against Rust's f64 functions: ulp distance over each whole domain (log-uniform
//! magnitudes over every exponent, both signs), near the hard points (multiples of pi/2, 1 for
//! log, the overflow and underflow edges) and at the IEEE special values.
mod common;
use common::*;
use shadelab::stress::Rng;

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

fn inputs(name: &str) -> Vec<[f64; 2]> {
    let mut rng = Rng::new(42);
    let mut v: Vec<[f64; 2]> = Vec::new();
    let binary = name == "pow" || name == "atan2";
    for &a in &SPECIALS {
        for &b in &SPECIALS {
            v.push([a, b]);
        }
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
        _ => a.atan2(b),
    }
}

#[test]
fn every_f64_function_is_within_a_few_ulp_of_rusts() {
    let gpu = lavapipe();
    if !gpu.supports(shadelab::precision::Precision::F64) {
        panic!("the device has no shaderFloat64");
    }
    let mut report = Vec::new();
    for (name, _) in shadelab::pass::math_check::FUNCTIONS {
        let args = inputs(name);
        let got = gpu.eval_f64_math(name, &args).unwrap();
        let mut worst = (0u64, [0.0, 0.0], 0.0, 0.0);
        for (a, g) in args.iter().zip(&got) {
            let want = reference(name, a[0], a[1]);
            let d = ulps(*g, want);
            if d > worst.0 {
                worst = (d, *a, *g, want);
            }
        }
        eprintln!("{name}: {} inputs, worst {} ulp at {:?}: {:e} vs {:e}", args.len(), worst.0, worst.1, worst.2, worst.3);
        report.push((name, worst));
    }
    for (name, (d, a, g, w)) in &report {
        assert!(*d <= 4, "{name}: {d} ulp at {a:?}: {g:e} vs {w:e}");
    }
    finish(&gpu);
}
