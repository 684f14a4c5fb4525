//! GLSL's built-in functions in f32: the elementary functions correctly rounded (the f64
//! function of the exact f32 argument, rounded once), the others by the GLSL specification's
//! formulas, each operation in f32.
use super::value::{zip, Value, R};

/// Correctly rounded: f64's function of the exact argument, rounded once to f32.
fn cr(f: fn(f64) -> f64) -> impl Fn(f32) -> f32 {
    move |x| f(x as f64) as f32
}

fn cr2(f: fn(f64, f64) -> f64) -> impl Fn(f32, f32) -> f32 {
    move |x, y| f(x as f64, y as f64) as f32
}

/// The f32 dot product, left to right: a0*b0 + a1*b1 + a2*b2.
pub fn dot(a: &[f32], b: &[f32]) -> f32 {
    let mut s = a[0] * b[0];
    for i in 1..a.len() {
        s += a[i] * b[i];
    }
    s
}

fn inversesqrt(x: f32) -> f32 {
    (1.0 / (x as f64).sqrt()) as f32
}

fn min(x: f32, y: f32) -> f32 {
    if y < x {
        y
    } else {
        x
    }
}

fn max(x: f32, y: f32) -> f32 {
    if x < y {
        y
    } else {
        x
    }
}

fn sign(x: f32) -> f32 {
    if x > 0.0 {
        1.0
    } else if x < 0.0 {
        -1.0
    } else {
        0.0
    }
}

/// The elementary and componentwise functions of one argument.
fn unary(name: &str) -> Option<Box<dyn Fn(f32) -> f32>> {
    Some(match name {
        "sin" => Box::new(cr(f64::sin)),
        "cos" => Box::new(cr(f64::cos)),
        "tan" => Box::new(cr(f64::tan)),
        "asin" => Box::new(cr(f64::asin)),
        "acos" => Box::new(cr(f64::acos)),
        "atan" => Box::new(cr(f64::atan)),
        "sinh" => Box::new(cr(f64::sinh)),
        "cosh" => Box::new(cr(f64::cosh)),
        "tanh" => Box::new(cr(f64::tanh)),
        "asinh" => Box::new(cr(f64::asinh)),
        "acosh" => Box::new(cr(f64::acosh)),
        "atanh" => Box::new(cr(f64::atanh)),
        "exp" => Box::new(cr(f64::exp)),
        "exp2" => Box::new(cr(f64::exp2)),
        "log" => Box::new(cr(f64::ln)),
        "log2" => Box::new(cr(f64::log2)),
        "sqrt" => Box::new(f32::sqrt),
        "inversesqrt" => Box::new(inversesqrt),
        "abs" => Box::new(f32::abs),
        "sign" => Box::new(sign),
        "floor" => Box::new(f32::floor),
        "ceil" => Box::new(f32::ceil),
        "trunc" => Box::new(f32::trunc),
        "round" => Box::new(f32::round),
        "roundEven" => Box::new(f32::round_ties_even),
        "fract" => Box::new(|x: f32| x - x.floor()),
        "radians" => Box::new(|x: f32| std::f32::consts::PI / 180.0 * x),
        "degrees" => Box::new(|x: f32| 180.0 / std::f32::consts::PI * x),
        _ => return None,
    })
}

/// The componentwise functions of two arguments.
fn binary(name: &str) -> Option<Box<dyn Fn(f32, f32) -> f32>> {
    Some(match name {
        "pow" => Box::new(cr2(f64::powf)),
        "atan" => Box::new(cr2(f64::atan2)),
        "min" => Box::new(min),
        "max" => Box::new(max),
        "mod" => Box::new(|x: f32, y: f32| x - y * (x / y).floor()),
        "step" => Box::new(|edge: f32, x: f32| if x < edge { 0.0 } else { 1.0 }),
        _ => return None,
    })
}

/// `name(args)` if it is a built-in this interpreter knows; None if it is not one.
pub fn call(name: &str, args: &[Value]) -> Option<R<Value>> {
    match (args, unary(name), binary(name)) {
        // abs and sign keep ints ints.
        ([Value::Int(i)], _, _) if name == "abs" => Some(Ok(Value::Int(i.wrapping_abs()))),
        ([Value::Int(i)], _, _) if name == "sign" => Some(Ok(Value::Int(i.signum()))),
        ([Value::Int(a), Value::Int(b)], _, _) if name == "min" || name == "max" => {
            Some(Ok(Value::Int(if name == "min" { *a.min(b) } else { *a.max(b) })))
        }
        ([x], Some(f), _) => Some(x.map(f)),
        ([x, y], _, Some(f)) => Some(zip(x, y, f)),
        _ => geometric(name, args),
    }
}

/// The geometric functions and those of three arguments.
fn geometric(name: &str, args: &[Value]) -> Option<R<Value>> {
    let f = |i: usize| args[i].floats();
    let run = || -> R<Value> {
        Ok(match (name, args.len()) {
            ("dot", 2) => Value::Float(dot(&f(0)?, &f(1)?)),
            ("length", 1) => Value::Float(dot(&f(0)?, &f(0)?).sqrt()),
            ("distance", 2) => {
                let d = zip(&args[0], &args[1], |x, y| x - y)?.floats()?;
                Value::Float(dot(&d, &d).sqrt())
            }
            ("normalize", 1) => {
                let r = inversesqrt(dot(&f(0)?, &f(0)?));
                args[0].map(|c| c * r)?
            }
            ("cross", 2) => {
                let (a, b) = (f(0)?, f(1)?);
                Value::vec(&[a[1] * b[2] - b[1] * a[2], a[2] * b[0] - b[2] * a[0], a[0] * b[1] - b[0] * a[1]])
            }
            ("reflect", 2) => {
                let (i, n) = (&args[0], &args[1]);
                let k = 2.0 * dot(&n.floats()?, &i.floats()?);
                zip(i, &n.map(|c| k * c)?, |a, b| a - b)?
            }
            ("clamp", 3) => zip(&zip(&args[0], &args[1], max)?, &args[2], min)?,
            ("mix", 3) => mix(&args[0], &args[1], &args[2])?,
            ("smoothstep", 3) => {
                let t = zip(&zip(&args[2], &args[0], |x, e0| x - e0)?, &zip(&args[1], &args[0], |e1, e0| e1 - e0)?, |a, b| a / b)?;
                let t = zip(&zip(&t, &Value::Float(0.0), max)?, &Value::Float(1.0), min)?;
                t.map(|t| t * t * (3.0 - 2.0 * t))?
            }
            ("faceforward", 3) => {
                let d = dot(&f(2)?, &f(1)?);
                if d < 0.0 {
                    args[0]
                } else {
                    args[0].map(|c| -c)?
                }
            }
            _ => return Err(String::new()),
        })
    };
    match run() {
        Err(e) if e.is_empty() => None,
        r => Some(r),
    }
}

/// mix(x, y, a) = x * (1 - a) + y * a.
fn mix(x: &Value, y: &Value, a: &Value) -> R<Value> {
    let one_minus = a.map(|a| 1.0 - a)?;
    zip(&zip(x, &one_minus, |x, b| x * b)?, &zip(y, a, |y, a| y * a)?, |p, q| p + q)
}
