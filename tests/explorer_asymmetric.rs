//! A BRDF Explorer file that is not reciprocal (tests/data/asymmetric.brdf) on the device at
//! every precision against the test's own f64 transcription of its formula: every other
//! numeric check of the `.brdf` path uses a reciprocal file, where an L/V swap is invisible.
mod common;
use common::*;
use glam::DVec3;
use shadelab::eval::Rng;
use shadelab::models::tangent_frame;
use shadelab::pass::shadergen::{EvalTarget, Precision};
use std::path::PathBuf;

/// The file's formula at its defaults (a = 0.75, tint = (1, 0.5, 0.25)).
fn formula(l: DVec3, v: DVec3, n: DVec3, x: DVec3, y: DVec3) -> DVec3 {
    let (nl, nv) = (n.dot(l), n.dot(v));
    let s = (0.25 + 0.75 * nl * nl) * (1.5 + nv);
    DVec3::new(1.0, 0.5, 0.25) * DVec3::new(s, s * (1.25 + l.dot(x)), s * (1.25 + v.dot(y)))
}

/// Random (L, V, N, X, Y): N anywhere with its tangent frame, L and V in its upper hemisphere.
fn directions(count: usize) -> Vec<[DVec3; 5]> {
    let mut rng = Rng::new(17);
    let upper = |rng: &mut Rng, n: DVec3| loop {
        let d = rng.sphere();
        if d.dot(n) > 0.0 {
            return d;
        }
    };
    (0..count)
        .map(|_| {
            let n = rng.sphere();
            let (x, y) = tangent_frame(n);
            let (l, v) = (upper(&mut rng, n), upper(&mut rng, n));
            [l, v, n, x, y]
        })
        .collect()
}

fn rel(got: DVec3, want: DVec3) -> f64 {
    (0..3).map(|c| (got[c] - want[c]).abs() / want[c].abs()).fold(0.0, f64::max)
}

/// Bounds: 10x what lavapipe measured (see the comments), so a 5 % change fails at f16 too.
fn bound(p: Precision) -> f64 {
    match p {
        Precision::F16 => 3.5e-2, // measured 3.53e-3
        Precision::F32 => 4.5e-6, // measured 4.49e-7
        Precision::F64 => 1e-15,  // measured 0 (a few ulps allowed)
    }
}

#[test]
fn a_non_reciprocal_file_matches_its_formula_at_every_precision() {
    let file = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/asymmetric.brdf");
    let dir = scratch_dir("explorer-asymmetric");
    let toml = dir.join("b.toml");
    std::fs::write(&toml, format!("[brdf]\nmodel = \"explorer\"\nfile = \"{}\"\n", file.display())).unwrap();
    let b = shadelab::scene::load_brdf(&toml).unwrap();
    let dirs = directions(4000);
    let want: Vec<DVec3> = dirs.iter().map(|d| formula(d[0], d[1], d[2], d[3], d[4])).collect();
    // The property the test relies on: swapping L and V (or X and Y) moves the values by O(1).
    let swapped = dirs.iter().map(|d| rel(formula(d[1], d[0], d[2], d[3], d[4]), formula(d[0], d[1], d[2], d[3], d[4])));
    assert!(swapped.fold(0.0, f64::max) > 0.5, "the file must not be reciprocal");
    let gpu = lavapipe();
    // The device reads (V, L, N, X, Y).
    let samples: Vec<[DVec3; 5]> = dirs.iter().map(|d| [d[1], d[0], d[2], d[3], d[4]]).collect();
    for p in Precision::ALL {
        assert!(gpu.supports(p), "lavapipe supports {}", p.name());
        let got = gpu.eval_framed(&EvalTarget::Brdf(b.clone()), &samples, p).unwrap();
        let worst = got.iter().zip(&want).map(|((g, _), w)| rel(*g, *w)).fold(0.0, f64::max);
        eprintln!("asymmetric.brdf gpu-{}: {worst:.3e}", p.name());
        assert!(worst <= bound(p), "gpu-{}: {worst:.3e} > {:e}", p.name(), bound(p));
    }
    finish(&gpu);
}
