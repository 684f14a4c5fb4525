//! orennayar.brdf's BRDF transcribed by hand, line by line in Rust f32 with correctly rounded
//! elementary functions: the cross-check of the GLSL interpreter (glsl_f32) and the emulation
//! tests/orennayar_f32.rs measures the device against.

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
pub fn oren_nayar_f32(l: [f32; 3], v: [f32; 3], n: [f32; 3], rho: f32, sigma: f32) -> f32 {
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
