//! The CPU models against values computed independently (Python, by hand) and against the
//! properties the exercise and the framework's unit tests state.
use glam::DVec3;
use shadelab::cpu::shade;
use shadelab::models::cook_torrance::CookTorrance;
use shadelab::models::oren_nayar::{OrenNayar, AZIMUTH, POLAR};
use shadelab::models::phong::Phong;
use shadelab::models::{brdf_radiance, lambert, lambert_brdf, Brdf, Convention, Shading, Surface};
use shadelab::scene::Light;

fn deg(a: f64) -> f64 {
    a.to_radians()
}
/// A unit vector in the xz plane at `a` degrees from +z (towards +x).
fn xz(a: f64) -> DVec3 {
    DVec3::new(deg(a).sin(), 0.0, deg(a).cos())
}
fn close(a: f64, b: f64, tol: f64) -> bool {
    (a - b).abs() <= tol * b.abs().max(1e-300)
}

const RED: DVec3 = DVec3::new(1.0, 0.0, 0.0);
const GREY: DVec3 = DVec3::new(0.7, 0.7, 0.7);

fn ct(albedo: DVec3, m: f64, r0: f64, denominator: f64) -> Brdf {
    CookTorrance { albedo, m, r0, denominator, normalized: 0.0, multiscatter: 0.0 }.instance()
}
fn on(albedo: DVec3, sigma2: f64, phi: f64) -> Brdf {
    OrenNayar { albedo, sigma2, phi }.instance()
}

/// Deterministic directions over the sphere (a fixed LCG, no dependency on a RNG crate).
fn directions(n: usize) -> Vec<DVec3> {
    let mut s: u64 = 0x9E37_79B9_7F4A_7C15;
    let mut next = || {
        s = s.wrapping_mul(6364136223846793005).wrapping_add(1442695040888963407);
        (s >> 11) as f64 / (1u64 << 53) as f64
    };
    (0..n)
        .map(|_| {
            let z = 2.0 * next() - 1.0;
            let phi = 2.0 * std::f64::consts::PI * next();
            let r = (1.0 - z * z).sqrt();
            DVec3::new(r * phi.cos(), r * phi.sin(), z)
        })
        .collect()
}

// ---- the framework's unit-test facts (seed-framework/README.md) ----

#[test]
fn lambert_renderer_leaves_faces_turned_away_from_the_light_untouched() {
    let s = Surface { position: DVec3::ZERO, raw_normal: DVec3::Z };
    let light = Light { position: DVec3::new(0.0, 0.0, -5.0), color: DVec3::ONE, ambient: DVec3::ZERO };
    for conv in [Convention::Seed, Convention::Exact] {
        let c = shade(&Shading::Model(lambert::instance(0.7)), std::slice::from_ref(&light), conv, DVec3::new(0.0, 0.0, 9.0), &s);
        assert_eq!(c, DVec3::ZERO);
    }
}

#[test]
fn cook_torrance_red_m1_r0_1_is_black_for_v_n_x_and_l_y() {
    let r = brdf_radiance(&ct(RED, 1.0, 1.0, 4.0), DVec3::X, DVec3::Y, DVec3::X);
    assert_eq!(r, DVec3::ZERO);
}

#[test]
fn oren_nayar_sigma2_0_returns_exactly_its_albedo_for_unit_axes() {
    let axes = [DVec3::X, DVec3::Y, DVec3::Z, DVec3::NEG_X, DVec3::NEG_Y, DVec3::NEG_Z];
    let albedo = DVec3::new(0.3, 0.5, 0.9);
    for phi in [POLAR, AZIMUTH] {
        for v in axes {
            for l in axes {
                for n in axes {
                    assert_eq!(brdf_radiance(&on(albedo, 0.0, phi), v, l, n), albedo, "{v} {l} {n}");
                    assert_eq!(brdf_radiance(&on(DVec3::ZERO, 20.0, phi), v, l, n), DVec3::ZERO);
                }
            }
        }
    }
}

#[test]
fn cook_torrance_is_finite_for_l_equal_minus_v() {
    // The framework's own test expects NaN here; shadelab returns a finite value on purpose.
    for v in directions(200) {
        let r = brdf_radiance(&ct(GREY, 0.4, 0.2, 1.0), v, -v, DVec3::Z);
        assert!(r.is_finite(), "{v}: {r}");
    }
}

// ---- values computed by hand / with an independent Python evaluation ----

#[test]
fn cook_torrance_at_normal_incidence_is_albedo_r0_over_4m2_denominator() {
    // H = N: D = 1/(4 m^2), G = 1, F = r0, <V,N> = 1.
    let r = brdf_radiance(&ct(GREY, 0.5, 0.2, 4.0), DVec3::Z, DVec3::Z, DVec3::Z);
    assert!((r - GREY * (0.2 / (4.0 * 0.25) / 4.0)).length() < 1e-15, "{r}");
}

#[test]
fn cook_torrance_off_axis_matches_python() {
    // L at 30 deg, V at -20 deg, m = 0.4, r0 = 0.2, denominator 1 (F*D*G/<V,N> = 0.32190...).
    let r = brdf_radiance(&ct(DVec3::ONE, 0.4, 0.2, 1.0), xz(-20.0), xz(30.0), DVec3::Z);
    assert!(close(r.x, 0.3219019131941735, 1e-12), "{r}");
}

#[test]
fn oren_nayar_matches_python() {
    // sigma2 = 0.1, L at 60 deg, V at -45 deg; polar: cos(theta_i - theta_o) = cos 15 deg.
    let r = brdf_radiance(&on(DVec3::ONE, 0.1, POLAR), xz(-45.0), xz(60.0), DVec3::Z);
    assert!(close(r.x, 1.0818151979367743, 1e-12), "{r}");
    // Azimuth 60 deg apart: cos phi = 0.5.
    let v = DVec3::new(deg(45.0).sin() * deg(60.0).cos(), deg(45.0).sin() * deg(60.0).sin(), deg(45.0).cos());
    let r = brdf_radiance(&on(DVec3::ONE, 0.1, AZIMUTH), v, xz(60.0), DVec3::Z);
    assert!(close(r.x, 0.9862620686475347, 1e-12), "{r}");
    // V = N: beta = 0, tan(beta) = 0, only A remains (A = 1 - 0.05/0.43).
    let r = brdf_radiance(&on(DVec3::ONE, 0.1, POLAR), DVec3::Z, xz(60.0), DVec3::Z);
    assert!(close(r.x, 1.0 - 0.05 / 0.43, 1e-15), "{r}");
}

fn at(dir: DVec3) -> DVec3 {
    dir * 10.0
}

#[test]
fn phong_matches_hand_values() {
    let m = Phong { ambient: DVec3::splat(0.4), diffuse: DVec3::new(0.6, 0.2, 0.2), specular: DVec3::splat(0.7), shininess: 2.0 };
    let light = Light { position: at(xz(30.0)), color: DVec3::splat(0.3), ambient: DVec3::new(0.2, 0.2, 0.4) };
    let s = Surface { position: DVec3::ZERO, raw_normal: DVec3::Z };
    let c = shade(&Shading::Model(m.instance()), &[light], Convention::Exact, at(xz(-20.0)), &s);
    // ln = cos 30; <R,V>^2 = 0.96984631... (Python)
    let ln = deg(30.0).cos();
    let expect = m.ambient * DVec3::new(0.2, 0.2, 0.4) + m.diffuse * 0.3 * ln + m.specular * 0.3 * 0.9698463103929543;
    assert!((c - expect).length() < 1e-12, "{c} vs {expect}");
}

// ---- properties ----

#[test]
fn oren_nayar_with_sigma2_0_equals_lambert() {
    let dirs = directions(64);
    for phi in [POLAR, AZIMUTH] {
        for (i, &v) in dirs.iter().enumerate() {
            let l = dirs[(i * 7 + 3) % dirs.len()];
            let n = dirs[(i * 13 + 5) % dirs.len()];
            let a = brdf_radiance(&on(GREY, 0.0, phi), v, l, n);
            assert_eq!(a, brdf_radiance(&lambert_brdf::instance(GREY), v, l, n));
        }
    }
}

#[test]
fn cook_torrance_denominator_4_is_a_quarter_of_1() {
    let dirs = directions(200);
    for (i, &v) in dirs.iter().enumerate() {
        let l = dirs[(i * 7 + 3) % dirs.len()];
        let a = brdf_radiance(&ct(GREY, 0.3, 0.5, 4.0), v, l, DVec3::Z);
        let b = brdf_radiance(&ct(GREY, 0.3, 0.5, 1.0), v, l, DVec3::Z);
        assert!((a * 4.0 - b).length() <= 1e-13 * b.length().max(1e-300), "{a} {b}");
    }
}

#[test]
fn phong_with_shininess_0_has_a_view_independent_specular() {
    let m = Phong { ambient: DVec3::ZERO, diffuse: DVec3::ZERO, specular: DVec3::ONE, shininess: 0.0 };
    let light = Light { position: at(xz(40.0)), color: DVec3::splat(0.5), ambient: DVec3::ZERO };
    let s = Surface { position: DVec3::ZERO, raw_normal: DVec3::Z };
    for v in directions(50) {
        // x^0 = 1 even where <R,V> <= 0: the specular term is rS * IC wherever <L,N> > 0.
        let c = shade(&Shading::Model(m.instance()), std::slice::from_ref(&light), Convention::Exact, at(v), &s);
        assert_eq!(c, DVec3::splat(0.5), "{v}");
    }
}

#[test]
fn a_light_behind_the_surface_contributes_nothing() {
    let s = Surface { position: DVec3::ZERO, raw_normal: DVec3::Z };
    let behind = Light { position: DVec3::new(1.0, 2.0, -3.0), color: DVec3::ONE, ambient: DVec3::splat(0.25) };
    let phong = Phong { ambient: DVec3::splat(0.4), diffuse: DVec3::ONE, specular: DVec3::ONE, shininess: 8.0 };
    let shadings = [
        Shading::Model(lambert::instance(0.7)),
        Shading::Brdf { brdfs: vec![lambert_brdf::instance(GREY), ct(GREY, 0.4, 0.2, 1.0), on(GREY, 0.3, AZIMUTH)] },
    ];
    for conv in [Convention::Seed, Convention::Exact] {
        for sh in &shadings {
            assert_eq!(shade(sh, std::slice::from_ref(&behind), conv, DVec3::new(0.0, 0.0, 9.0), &s), DVec3::ZERO);
        }
        // Phong keeps only its ambient term.
        let c = shade(&Shading::Model(phong.instance()), std::slice::from_ref(&behind), conv, DVec3::new(0.0, 0.0, 9.0), &s);
        assert_eq!(c, DVec3::splat(0.1));
    }
}

#[test]
fn two_lights_equal_the_sum_of_one_light_renders() {
    let dir = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes");
    let path = dir.join("two-lights.toml");
    let p = shadelab::scene::pipeline::prepare(&path).unwrap();
    assert_eq!(p.scene.lights.len(), 2);
    let both = shadelab::cpu::render(&p.scene, &p.gbuffer);
    let mut sum = vec![DVec3::ZERO; both.values.len()];
    for l in &p.scene.lights {
        let mut one = p.scene.clone();
        one.lights = vec![l.clone()];
        for (s, c) in sum.iter_mut().zip(shadelab::cpu::render(&one, &p.gbuffer).values) {
            *s += c;
        }
    }
    let mut lit = 0;
    for (a, b) in both.values.iter().zip(&sum) {
        assert!((*a - *b).length() <= 1e-12 * b.length().max(1e-12), "{a} vs {b}");
        lit += (a.length() > 0.0) as usize;
    }
    assert!(lit > 1000, "the scene must light a good part of the image ({lit} pixels)");
}

/// `normalized`: the textbook Cook-Torrance, written again here from its published form
/// (Cook and Torrance 1982 with Walter et al. 2007's 4 <N,L><N,V>): albedo F D G /
/// (4 <N,L><N,V>), D = exp(-tan^2 theta_H / m^2) / (pi m^2 cos^4 theta_H), the V-groove G and
/// Schlick's F; and the sheet's form is it times pi <N,L> / denominator.
#[test]
fn cook_torrance_normalized_is_the_textbook_lobe_and_the_sheet_rescales_it() {
    let albedo = DVec3::new(0.9, 0.6, 0.3);
    let dirs = directions(4000);
    for (m, r0) in [(0.05, 0.04), (0.3, 0.5), (1.0, 0.9)] {
        let textbook = CookTorrance { albedo, m, r0, denominator: 4.0, normalized: 1.0, multiscatter: 0.0 }.instance();
        let sheet = ct(albedo, m, r0, 2.5);
        let n = DVec3::Z;
        let mut checked = 0;
        for w in dirs.chunks(2) {
            let (v, l) = (w[0], w[1]);
            let (nl, nv) = (n.dot(l), n.dot(v));
            let got = brdf_radiance(&textbook, v, l, n);
            if !(nl > 1e-3 && nv > 1e-3) {
                if nl <= 0.0 || nv <= 0.0 {
                    assert_eq!(got, DVec3::ZERO, "{v} {l}");
                }
                continue;
            }
            let h = (l + v).normalize();
            let (nh, vh) = (n.dot(h), v.dot(h));
            let tan2 = (1.0 - nh * nh) / (nh * nh);
            let d = (-tan2 / (m * m)).exp() / (std::f64::consts::PI * m * m * nh.powi(4));
            let g = 1f64.min(2.0 * nh * nv / vh).min(2.0 * nh * nl / vh);
            let f = r0 + (1.0 - r0) * (1.0 - vh).powi(5);
            let want = albedo * (f * d * g / (4.0 * nl * nv));
            assert!((got - want).abs().max_element() <= 1e-11 * want.max_element().max(1e-6), "m {m}: {got} against {want}");
            let rescaled = want * (std::f64::consts::PI * nl / 2.5);
            let s = brdf_radiance(&sheet, v, l, n);
            assert!((s - rescaled).abs().max_element() <= 1e-11 * rescaled.max_element().max(1e-6), "m {m}: sheet {s} against {rescaled}");
            checked += 1;
        }
        assert!(checked > 400, "{checked}");
    }
}
