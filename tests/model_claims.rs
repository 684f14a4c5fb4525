//! What docs/accuracy-notes.md claims of the built-in BRDFs, tested on the BRDFs of its
//! energy tables (`stress::energy_brdfs`, every colour 1) with this file's own sampling and
//! quadrature (CPU f64): reciprocity to rounding for Lambert, both Oren-Nayar forms, GGX and
//! Disney; the sheet's Cook-Torrance off by exactly <L,N>/<V,N>; directional albedo pi for a
//! Lambert BRDF, Oren-Nayar up to 3.8, Disney up to 1.18 (1.26 without metal, clearcoat and
//! sheen) at grazing incidence, GGX below 1.
use glam::DVec3;
use shadelab::eval::Rng;
use shadelab::models::{brdf_radiance, Brdf};
use std::f64::consts::PI;

/// The energy tables' BRDFs by label (the labels of docs/accuracy/accuracy.md).
fn brdfs() -> Vec<(String, Brdf)> {
    shadelab::lab::stress::energy_brdfs().into_iter().map(|(label, _, b)| (label, b)).collect()
}

fn brdf(label: &str) -> Brdf {
    brdfs().into_iter().find(|(l, _)| l == label).unwrap_or_else(|| panic!("no energy BRDF {label}")).1
}

/// Random (L, V) pairs in the upper hemisphere of N = +z.
fn pairs(count: usize) -> Vec<(DVec3, DVec3)> {
    let mut rng = Rng::new(23);
    let mut up = || loop {
        let d = rng.sphere();
        if d.z > 1e-3 {
            return d;
        }
    };
    (0..count).map(|_| (up(), up())).collect()
}

/// max |f(V,L) - f(L,V)| / max(|f|, 1e-3) (the docs' measure).
fn asymmetry(b: &Brdf) -> f64 {
    pairs(20_000)
        .into_iter()
        .map(|(l, v)| {
            let (a, r) = (brdf_radiance(b, v, l, DVec3::Z), brdf_radiance(b, l, v, DVec3::Z));
            (a - r).abs().max_element() / a.abs().max_element().max(r.abs().max_element()).max(1e-3)
        })
        .fold(0.0, f64::max)
}

#[test]
fn lambert_oren_nayar_ggx_disney_and_the_textbook_cook_torrance_are_reciprocal_to_rounding() {
    let mut checked = 0;
    // The sheet's Cook-Torrance is not (below); its `normalized` form is.
    let sheet = |l: &str| l.starts_with("cook-torrance") && !l.contains("normalized");
    for (label, b) in brdfs().into_iter().filter(|(l, _)| !sheet(l)) {
        let a = asymmetry(&b);
        eprintln!("{label}: asymmetry {a:.2e}");
        // Measured: at most 3.70e-16 (ggx), 0 for lambert-brdf, oren-nayar, disney and the
        // textbook cook-torrance.
        assert!(a <= 3.4e-15, "{label}: {a:.3e}");
        checked += 1;
    }
    assert_eq!(checked, 13, "lambert-brdf, 3 oren-nayar, 4 ggx (one multiscatter), 3 disney (one), 2 cook-torrance (one)");
}

/// The sheet's Cook-Torrance divides by <V,N> alone: f(V,L) / f(L,V) = <L,N> / <V,N>.
#[test]
fn cook_torrance_is_not_reciprocal_by_exactly_the_cosine_ratio() {
    for label in ["cook-torrance", "cook-torrance denominator=4"] {
        let b = brdf(label);
        let mut worst: f64 = 0.0;
        for (l, v) in pairs(5000) {
            let (a, r) = (brdf_radiance(&b, v, l, DVec3::Z), brdf_radiance(&b, l, v, DVec3::Z));
            if r.y > 1e-12 {
                let e = (a.y / r.y - l.z / v.z).abs() / (l.z / v.z);
                worst = worst.max(e);
            }
        }
        eprintln!("{label}: ratio error {worst:.2e}");
        assert!(worst <= 1e-13, "{label}: {worst:.3e}"); // measured 1.71e-14
        let a = asymmetry(&b);
        assert!(a > 0.99, "{label}: asymmetry {a} (the docs: up to 1)");
    }
}

/// Directional albedo at incidence theta_l (degrees), largest channel: the integral of
/// f(L, V) cos(theta_v) over the view hemisphere, midpoint rule 256 x 512.
fn albedo(b: &Brdf, theta_l: f64) -> f64 {
    let t = theta_l.to_radians();
    let l = DVec3::new(t.sin(), 0.0, t.cos());
    let (nt, np) = (256, 512);
    let (dt, dp) = (PI / 2.0 / nt as f64, 2.0 * PI / np as f64);
    let mut sum = DVec3::ZERO;
    for i in 0..nt {
        let th = (i as f64 + 0.5) * dt;
        for j in 0..np {
            let ph = (j as f64 + 0.5) * dp;
            let v = DVec3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos());
            sum += brdf_radiance(b, v, l, DVec3::Z) * (th.cos() * th.sin() * dt * dp);
        }
    }
    sum.max_element()
}

const ANGLES: [f64; 9] = [0.0, 15.0, 30.0, 45.0, 60.0, 70.0, 80.0, 85.0, 89.0];

fn albedos(label: &str) -> Vec<f64> {
    let b = brdf(label);
    let a: Vec<f64> = ANGLES.iter().map(|&t| albedo(&b, t)).collect();
    eprintln!("{label}: {a:.4?}");
    a
}

fn max(a: &[f64]) -> f64 {
    a.iter().copied().fold(f64::NEG_INFINITY, f64::max)
}

#[test]
fn a_lambert_brdf_reflects_pi_times_its_albedo() {
    for a in albedos("lambert-brdf") {
        assert!((a - PI).abs() < 1e-3, "{a}");
    }
}

#[test]
fn oren_nayar_reflects_up_to_3_8_times() {
    let a = max(&albedos("oren-nayar"));
    assert!((3.7..=3.8).contains(&a), "{a}");
}

#[test]
fn ggx_stays_below_1() {
    let mut n = 0;
    for (label, _) in brdfs().into_iter().filter(|(l, _)| l.starts_with("ggx")) {
        let a = max(&albedos(&label));
        // The compensated lobe reaches 1 within its table's interpolation (the furnace bound of
        // docs/energy.md, 1e-3); single scattering stays below.
        let bound = if label.contains("multiscatter=1") { 1.0 + 1e-3 } else { 1.0 };
        assert!(a < bound, "{label}: {a}");
        n += 1;
    }
    assert_eq!(n, 4);
}

/// Disney gains energy at grazing incidence: up to 1.18, 1.26 without metal, clearcoat and
/// sheen (the docs' figures to their 3 digits), and not at normal incidence.
#[test]
fn disney_reflects_up_to_1_18_and_1_26_without_metal_clearcoat_and_sheen() {
    for (label, claim) in [("disney", 1.18), ("disney metallic=0 clearcoat=0 sheen=0", 1.26)] {
        let a = albedos(label);
        let top = max(&a);
        assert!((top - claim).abs() <= 0.005, "{label}: up to {top}, the docs say {claim}");
        assert!(a[0] < 1.0, "{label} at normal incidence: {}", a[0]);
        let at = ANGLES[a.iter().position(|&x| x == top).unwrap()];
        assert!(at >= 70.0, "{label}: the gain is at grazing incidence, found at {at} deg");
    }
}
