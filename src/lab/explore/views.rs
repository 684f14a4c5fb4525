//! The numbers behind BRDF Explorer's views, for one BRDF at N = +z with the tangent frame of
//! `models::geometry::tangent_frame`: the lobe in the plane of incidence (the X-N plane), the
//! theta_h/theta_d image slice (Burley 2012, phi_d = 90 degrees) and the directional albedo.
use crate::base::precision::Precision;
use crate::eval::albedo::{directional_albedo, ALBEDO_GRID};
use crate::eval::directions::{frame, hemisphere_direction, in_plane};
use crate::eval::evaluator::Evaluator;
use crate::models::brdf_file::f32_math::F32Math;
use crate::models::Brdf;
use crate::pass::GpuShader;
use crate::Result;
use glam::DVec3;
use serde::Serialize;

/// The scalar a plot shows of an RGB value: the mean of the channels.
pub fn mean(c: DVec3) -> f64 {
    (c.x + c.y + c.z) / 3.0
}

/// The lobe for light at incidence `theta_i` (on the -X side): f(V, L) for V across the plane
/// of incidence, theta_o from -90 to 90 degrees in `step` (positive: the mirror side).
#[derive(Clone, Debug, Serialize)]
pub struct Lobe {
    pub theta_i: f64,
    pub theta_o: Vec<f64>,
    pub f: Vec<[f64; 3]>,
    /// The outgoing angle of the largest mean value (the lobe's peak).
    pub peak_theta_o: f64,
}

pub fn lobe(e: &Evaluator, b: &Brdf, theta_i: f64, step: f64) -> Result<Lobe> {
    let n = (180.0 / step).round() as usize;
    let theta_o: Vec<f64> = (0..=n).map(|k| -90.0 + k as f64 * step).collect();
    let l = in_plane(-theta_i);
    let pairs: Vec<(DVec3, DVec3)> = theta_o.iter().map(|&t| (in_plane(t), l)).collect();
    let f = e.eval(b, &pairs)?;
    Ok(Lobe { theta_i, peak_theta_o: peak(theta_i, &theta_o, &f), theta_o, f: f.iter().map(|v| v.to_array()).collect() })
}

/// The outgoing angle of the largest finite mean value; among equal ones (a flat lobe) the
/// one nearest the mirror direction; NaN where nothing is reflected.
fn peak(theta_i: f64, theta_o: &[f64], f: &[DVec3]) -> f64 {
    let mut best = (f64::NAN, 0.0);
    for (&t, v) in theta_o.iter().zip(f).filter(|(_, v)| v.is_finite()) {
        let m = mean(*v);
        let tie = (m - best.1).abs() <= 1e-12 * m.abs();
        if (m > best.1 && !tie) || (tie && m > 0.0 && (t - theta_i).abs() < (best.0 - theta_i).abs()) {
            best = (t, m);
        }
    }
    best.0
}

/// The lobe over the whole view hemisphere (BRDF Explorer's 3D view): f at V(theta, phi) for
/// light at incidence `theta_i` on the -X side, `f[i * phi.len() + j]`.
#[derive(Clone, Debug, Serialize)]
pub struct Lobe3d {
    pub theta_i: f64,
    pub theta: Vec<f64>,
    pub phi: Vec<f64>,
    pub f: Vec<[f64; 3]>,
}

pub fn lobe3d(e: &Evaluator, b: &Brdf, theta_i: f64, d_theta: f64, d_phi: f64) -> Result<Lobe3d> {
    let theta: Vec<f64> = (0..=(90.0 / d_theta).round() as usize).map(|k| k as f64 * d_theta).collect();
    let phi: Vec<f64> = (0..=(360.0 / d_phi).round() as usize).map(|k| k as f64 * d_phi).collect();
    let (x, y, n) = frame();
    let l = in_plane(-theta_i);
    let mut pairs = Vec::with_capacity(theta.len() * phi.len());
    for &t in &theta {
        for &p in &phi {
            pairs.push((hemisphere_direction((x, y, n), t.to_radians(), p.to_radians()), l));
        }
    }
    let f = e.eval(b, &pairs)?.iter().map(|v| v.to_array()).collect();
    Ok(Lobe3d { theta_i, theta, phi, f })
}

/// What a working precision costs along a lobe: the device's f16 or f32 result against the
/// lobe's f64 values, relative (largest channel; values below 1e-3 of the lobe's largest are
/// measured against that floor; NaN or Inf against a finite value is infinite).
#[derive(Clone, Debug, Serialize)]
pub struct LobeError {
    pub precision: &'static str,
    pub theta_i: f64,
    pub rel: Vec<f64>,
}

/// The lobe's f32 and f16 errors against its f64 values; for a BRDF Explorer file also f32 with
/// the other f32 math (`--f32-math`): the driver's built-ins beside the accurate library, so a
/// reader sees the formula's own f32 error and what the driver's functions add.
pub fn lobe_errors(gpu: &GpuShader, b: &Brdf, lobe: &Lobe) -> Result<Vec<LobeError>> {
    let (x, y, n) = frame();
    let l = in_plane(-lobe.theta_i);
    let framed: Vec<[DVec3; 5]> = lobe.theta_o.iter().map(|&t| [in_plane(t), l, n, x, y]).collect();
    let want: Vec<DVec3> = lobe.f.iter().map(|v| DVec3::from_array(*v)).collect();
    let scale = want.iter().filter(|v| v.is_finite()).map(|v| v.abs().max_element()).fold(0.0, f64::max);
    let floor = 1e-3 * if scale > 0.0 { scale } else { 1.0 };
    let rel = |got: Vec<DVec3>| -> Vec<f64> {
        got.iter()
            .zip(&want)
            .map(|(g, w)| match (g.is_finite(), w.is_finite()) {
                (_, false) => f64::NAN,
                (false, true) => f64::INFINITY,
                _ => (0..3).map(|c| (g[c] - w[c]).abs() / w[c].abs().max(floor)).fold(0.0, f64::max),
            })
            .collect()
    };
    let mut out = Vec::new();
    for p in [Precision::F32, Precision::F16].into_iter().filter(|&p| gpu.supports(p)) {
        out.push(LobeError { precision: p.name(), theta_i: lobe.theta_i, rel: rel(gpu.eval_brdf(b, &framed, p)?) });
    }
    if b.model.is_user_code() && gpu.supports(Precision::F32) {
        let (other, label) = match gpu.f32_math() {
            F32Math::Accurate => (F32Math::Driver, "f32-driver"),
            F32Math::Driver => (F32Math::Accurate, "f32-accurate"),
        };
        let got = gpu.eval_brdf_with(b, &framed, Precision::F32, other)?;
        out.push(LobeError { precision: label, theta_i: lobe.theta_i, rel: rel(got) });
    }
    Ok(out)
}

/// The image slice: f at (theta_h, theta_d) cell centres, `cells` per side over [0, 90)
/// degrees, phi_d = 90 degrees. Row r holds theta_d = (r + 0.5) * 90 / cells, column c theta_h.
/// None where L or V falls below the horizon.
#[derive(Clone, Debug, Serialize)]
pub struct Slice {
    pub cells: usize,
    pub phi_d: f64,
    pub f: Vec<Option<[f64; 3]>>,
}

/// L and V from the half vector at theta_h (phi_h = 0) and the difference vector at
/// (theta_d, phi_d) in the half vector's frame (Rusinkiewicz's change of variables).
pub fn half_diff(theta_h: f64, theta_d: f64, phi_d: f64) -> (DVec3, DVec3) {
    let (th, td, pd) = (theta_h.to_radians(), theta_d.to_radians(), phi_d.to_radians());
    let d = DVec3::new(td.sin() * pd.cos(), td.sin() * pd.sin(), td.cos());
    // Rotate the difference vector from the half vector's frame: by theta_h about Y.
    let l = DVec3::new(d.x * th.cos() + d.z * th.sin(), d.y, -d.x * th.sin() + d.z * th.cos());
    let h = DVec3::new(th.sin(), 0.0, th.cos());
    let v = 2.0 * h.dot(l) * h - l;
    let (x, y, n) = frame();
    let to = |w: DVec3| x * w.x + y * w.y + n * w.z;
    (to(v), to(l))
}

pub fn slice(e: &Evaluator, b: &Brdf, cells: usize, phi_d: f64) -> Result<Slice> {
    let w = 90.0 / cells as f64;
    let mut pairs = Vec::new();
    let mut at = Vec::new();
    for r in 0..cells {
        for c in 0..cells {
            let (v, l) = half_diff((c as f64 + 0.5) * w, (r as f64 + 0.5) * w, phi_d);
            let ok = v.z > 0.0 && l.z > 0.0;
            at.push(ok.then_some(pairs.len()));
            if ok {
                pairs.push((v, l));
            }
        }
    }
    let f = e.eval(b, &pairs)?;
    Ok(Slice { cells, phi_d, f: at.iter().map(|i| i.map(|i| f[i].to_array())).collect() })
}

/// Directional albedo at each of `angles`.
pub fn albedo(e: &Evaluator, b: &Brdf, angles: &[f64]) -> Result<Vec<(f64, [f64; 3])>> {
    angles.iter().map(|&a| Ok((a, directional_albedo(&|p| e.eval(b, p), a, ALBEDO_GRID)?.to_array()))).collect()
}
