//! disney.brdf's BRDF(), transcribed line by line (f64): the independent check of the twin.
use super::Disney;
use glam::DVec3;
use std::f64::consts::PI;

fn sqr(x: f64) -> f64 {
    x * x
}
fn mix(a: f64, b: f64, t: f64) -> f64 {
    a * (1.0 - t) + b * t
}
fn mix3(a: DVec3, b: DVec3, t: f64) -> DVec3 {
    a * (1.0 - t) + b * t
}
fn schlick_fresnel(u: f64) -> f64 {
    let m = (1.0 - u).clamp(0.0, 1.0);
    let m2 = m * m;
    m2 * m2 * m // pow(m,5)
}
fn gtr1(ndoth: f64, a: f64) -> f64 {
    if a >= 1.0 {
        return 1.0 / PI;
    }
    let a2 = a * a;
    let t = 1.0 + (a2 - 1.0) * ndoth * ndoth;
    (a2 - 1.0) / (PI * a2.ln() * t)
}
fn gtr2_aniso(ndoth: f64, hdotx: f64, hdoty: f64, ax: f64, ay: f64) -> f64 {
    1.0 / (PI * ax * ay * sqr(sqr(hdotx / ax) + sqr(hdoty / ay) + ndoth * ndoth))
}
fn smith_g_ggx(ndotv: f64, alpha_g: f64) -> f64 {
    let a = alpha_g * alpha_g;
    let b = ndotv * ndotv;
    1.0 / (ndotv + (a + b - a * b).sqrt())
}
fn smith_g_ggx_aniso(ndotv: f64, vdotx: f64, vdoty: f64, ax: f64, ay: f64) -> f64 {
    1.0 / (ndotv + (sqr(vdotx * ax) + sqr(vdoty * ay) + sqr(ndotv)).sqrt())
}
fn mon2lin(x: DVec3) -> DVec3 {
    DVec3::new(x[0].powf(2.2), x[1].powf(2.2), x[2].powf(2.2))
}

/// d = [L, V, N, X, Y].
pub fn disney(p: &Disney, d: &[DVec3; 5]) -> DVec3 {
    let (l, v, n, x, y) = (d[0], d[1], d[2], d[3], d[4]);
    let ndotl = n.dot(l);
    let ndotv = n.dot(v);
    if ndotl < 0.0 || ndotv < 0.0 {
        return DVec3::ZERO;
    }
    let h = (l + v).normalize();
    let ndoth = n.dot(h);
    let ldoth = l.dot(h);
    let cdlin = mon2lin(p.base_color);
    let cdlum = 0.3 * cdlin[0] + 0.6 * cdlin[1] + 0.1 * cdlin[2]; // luminance approx.
    let ctint = if cdlum > 0.0 { cdlin / cdlum } else { DVec3::ONE }; // normalize lum. to isolate hue+sat
    let cspec0 = mix3(p.specular * 0.08 * mix3(DVec3::ONE, ctint, p.specular_tint), cdlin, p.metallic);
    let csheen = mix3(DVec3::ONE, ctint, p.sheen_tint);
    // Diffuse fresnel - go from 1 at normal incidence to .5 at grazing
    // and mix in diffuse retro-reflection based on roughness
    let fl = schlick_fresnel(ndotl);
    let fv = schlick_fresnel(ndotv);
    let fd90 = 0.5 + 2.0 * ldoth * ldoth * p.roughness;
    let fd = mix(1.0, fd90, fl) * mix(1.0, fd90, fv);
    // Based on Hanrahan-Krueger brdf approximation of isotropic bssrdf
    // 1.25 scale is used to (roughly) preserve albedo
    // Fss90 used to "flatten" retroreflection based on roughness
    let fss90 = ldoth * ldoth * p.roughness;
    let fss = mix(1.0, fss90, fl) * mix(1.0, fss90, fv);
    let ss = 1.25 * (fss * (1.0 / (ndotl + ndotv) - 0.5) + 0.5);
    // specular
    let aspect = (1.0 - p.anisotropic * 0.9).sqrt();
    let ax = 0.001f64.max(sqr(p.roughness) / aspect);
    let ay = 0.001f64.max(sqr(p.roughness) * aspect);
    let ds = gtr2_aniso(ndoth, h.dot(x), h.dot(y), ax, ay);
    let fh = schlick_fresnel(ldoth);
    let fs = mix3(cspec0, DVec3::ONE, fh);
    let mut gs = smith_g_ggx_aniso(ndotl, l.dot(x), l.dot(y), ax, ay);
    gs *= smith_g_ggx_aniso(ndotv, v.dot(x), v.dot(y), ax, ay);
    // sheen
    let fsheen = fh * p.sheen * csheen;
    // clearcoat (ior = 1.5 -> F0 = 0.04)
    let dr = gtr1(ndoth, mix(0.1, 0.001, p.clearcoat_gloss));
    let fr = mix(0.04, 1.0, fh);
    let gr = smith_g_ggx(ndotl, 0.25) * smith_g_ggx(ndotv, 0.25);
    ((1.0 / PI) * mix(fd, ss, p.subsurface) * cdlin + fsheen) * (1.0 - p.metallic) + gs * fs * ds + DVec3::splat(0.25 * p.clearcoat * gr * fr * dr)
}
