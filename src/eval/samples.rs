//! The direction sets the suites evaluate on: sweeps of the hemisphere, the singular
//! configurations and seeded random pairs over the sphere, N = +z, with the region where
//! errors are the formula's, not a singularity's.
use super::directions::dir;
use super::rng::Rng;
use glam::DVec3;
use serde::Serialize;

/// Which family of inputs a sample belongs to.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize)]
pub enum Family {
    Sweep,
    Singular,
    Random,
}

#[derive(Clone, Copy, Debug)]
pub struct Sample {
    pub v: DVec3,
    pub l: DVec3,
    pub n: DVec3,
    pub family: Family,
}

/// Rounds to what the GPU reads (f32), so both sides evaluate the same inputs.
fn f32_exact(d: DVec3) -> DVec3 {
    d.as_vec3().as_dvec3()
}

/// Polar-angle cosines of the sweeps: 0..90 degrees every 2 degrees plus cosines 1e-8..1e-1.
pub fn sweep_cosines() -> Vec<f64> {
    let mut c: Vec<f64> = (0..=45).map(|k| (k as f64 * 2.0).to_radians().cos()).collect();
    c.extend((1..=7).map(|e| 10f64.powi(-(9 - e))));
    c
}

/// Sweeps (theta_l, theta_v, phi difference 0..180), the singular configurations and
/// `random` seeded random pairs over the whole sphere (below-horizon included), N = +z.
pub fn samples(random: usize, seed: u64) -> Vec<Sample> {
    let n = DVec3::Z;
    let mut s = Vec::new();
    let mut push = |v: DVec3, l: DVec3, family: Family| s.push(Sample { v: f32_exact(v), l: f32_exact(l), n, family });
    let cosines = sweep_cosines();
    for &cl in &cosines {
        for &cv in &cosines {
            for k in 0..=12 {
                let phi = (k as f64 * 15.0).to_radians();
                push(dir(cv, 0.0), dir(cl, phi), Family::Sweep);
            }
        }
    }
    let mut rng = Rng::new(seed ^ 0x5EED);
    for _ in 0..200 {
        let a = rng.sphere();
        let a = DVec3::new(a.x, a.y, a.z.abs().max(1e-3)).normalize();
        push(a, a, Family::Singular); // L = V
        push(a, -a, Family::Singular); // L = -V
        push(a, n, Family::Singular); // L = N
        push(n, a, Family::Singular); // V = N
    }
    for e in 1..=8 {
        let eps = 10f64.powi(-e);
        for k in 0..16 {
            let az = k as f64 / 16.0 * std::f64::consts::PI;
            // <N,H> -> 0: L and V near the horizon, mirrored across the azimuth plane.
            push(dir(eps, az), dir(eps, -az), Family::Singular);
            // |L+V| -> 0: V = -L + a small perturbation.
            let l = dir(0.5, az);
            push((-l + DVec3::new(eps, -eps, 0.5 * eps)).normalize(), l, Family::Singular);
            // <V,N> <= 0 with <L,N> > 0.
            push(dir(-eps, az), dir(0.7, az + 1.0), Family::Singular);
            push(dir(0.0, az), dir(0.7, az + 1.0), Family::Singular);
            // Grazing L and V together.
            push(dir(eps, az), dir(eps, az + 0.5), Family::Singular);
        }
    }
    for _ in 0..random {
        let (v, l) = (rng.sphere(), rng.sphere());
        push(v, l, Family::Random);
    }
    s
}

/// Where errors are a property of the formula and its precision, not of a singularity:
/// both directions at least 0.01 above the horizon, <N,H> at least 0.01, and L and V at
/// least 0.1 from opposite (|L+V| >= 0.1; closer, the half vector is a cancellation that
/// costs f16 directions 1 % and more).
pub fn well_conditioned(s: &Sample) -> bool {
    let (nl, nv) = (s.l.dot(s.n), s.v.dot(s.n));
    let h = s.l + s.v;
    nl >= 0.01 && nv >= 0.01 && h.length() >= 0.1 && h.normalize().dot(s.n) >= 0.01
}

/// The floor of a relative error against `reference` over `set`: 1e-3 of the largest |value| at
/// the well-conditioned samples where it is finite (1e-3 where there is none), so that a value
/// near zero is held to the scale of the function, not to itself.
pub fn relative_floor(set: &[Sample], reference: &[glam::DVec3]) -> f64 {
    let scale = set
        .iter()
        .zip(reference)
        .filter(|(s, r)| well_conditioned(s) && r.is_finite())
        .map(|(_, r)| r.abs().max_element())
        .fold(0.0, f64::max);
    1e-3 * if scale > 0.0 { scale } else { 1.0 }
}
