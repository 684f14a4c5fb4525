//! `ggx` and `disney` against BRDF Explorer's own formulas: walter.brdf and disney.brdf
//! transcribed literally (same operations, same order, f64) as the independent reference. The
//! CPU twin and the device's f64 column must agree to 1e-9 relative, the f32 column to 2e-4,
//! over random directions in the upper hemisphere with non-default parameters; the declared
//! defaults must be the files' own.
mod common;
use common::*;
use glam::DVec3;
use shadelab::models::disney::Disney;
use shadelab::models::ggx::Ggx;
use shadelab::models::{tangent_frame, Brdf, Geometry, Lit};
use shadelab::pass::shadergen::{EvalTarget, Precision};
use shadelab::stress::Rng;
use std::f64::consts::PI;

fn sqr(x: f64) -> f64 {
    x * x
}
fn mix(a: f64, b: f64, t: f64) -> f64 {
    a * (1.0 - t) + b * t
}

/// walter.brdf's BRDF(), line by line.
fn walter(l: DVec3, v: DVec3, n: DVec3, p: &Ggx) -> f64 {
    let (kd, ks, alpha_g, ior, use_fresnel) = (p.kd, p.ks, p.alpha, p.ior, p.fresnel != 0.0);
    let ggx = |ndoth: f64| alpha_g * alpha_g / (PI * sqr(ndoth * ndoth * (alpha_g * alpha_g - 1.0) + 1.0));
    let smith_g_ggx = |ndotv: f64| 2.0 / (1.0 + (1.0 + alpha_g * alpha_g * (1.0 - ndotv * ndotv) / (ndotv * ndotv)).sqrt());
    let ndotl = n.dot(l);
    let ndotv = n.dot(v);
    if ndotl < 0.0 || ndotv < 0.0 {
        return 0.0;
    }
    let h = (l + v).normalize();
    let ndoth = n.dot(h);
    let vdoth = v.dot(h);
    let d = ggx(ndoth);
    let g = smith_g_ggx(ndotl) * smith_g_ggx(ndotv);
    let c = vdoth;
    let gg = (ior * ior + c * c - 1.0).sqrt();
    let f = if use_fresnel {
        0.5 * (gg - c).powi(2) / (gg + c).powi(2) * (1.0 + (c * (gg + c) - 1.0).powi(2) / (c * (gg - c) + 1.0).powi(2))
    } else {
        1.0
    };
    kd / PI + ks * d * g * f / (4.0 * ndotl * ndotv)
}

/// disney.brdf's BRDF(), line by line.
fn disney(l: DVec3, v: DVec3, n: DVec3, x: DVec3, y: DVec3, p: &Disney) -> DVec3 {
    let schlick = |u: f64| {
        let m = (1.0 - u).clamp(0.0, 1.0);
        let m2 = m * m;
        m2 * m2 * m
    };
    let gtr1 = |ndoth: f64, a: f64| {
        if a >= 1.0 {
            return 1.0 / PI;
        }
        let a2 = a * a;
        let t = 1.0 + (a2 - 1.0) * ndoth * ndoth;
        (a2 - 1.0) / (PI * a2.ln() * t)
    };
    let gtr2_aniso = |ndoth: f64, hdotx: f64, hdoty: f64, ax: f64, ay: f64| {
        1.0 / (PI * ax * ay * sqr(sqr(hdotx / ax) + sqr(hdoty / ay) + ndoth * ndoth))
    };
    let smith_g_ggx = |ndotv: f64, alpha_g: f64| {
        let a = alpha_g * alpha_g;
        let b = ndotv * ndotv;
        1.0 / (ndotv + (a + b - a * b).sqrt())
    };
    let smith_g_ggx_aniso =
        |ndotv: f64, vdotx: f64, vdoty: f64, ax: f64, ay: f64| 1.0 / (ndotv + (sqr(vdotx * ax) + sqr(vdoty * ay) + sqr(ndotv)).sqrt());
    let mix3 = |a: DVec3, b: DVec3, t: f64| a * (1.0 - t) + b * t;
    let ndotl = n.dot(l);
    let ndotv = n.dot(v);
    if ndotl < 0.0 || ndotv < 0.0 {
        return DVec3::ZERO;
    }
    let h = (l + v).normalize();
    let ndoth = n.dot(h);
    let ldoth = l.dot(h);
    let cdlin = DVec3::new(p.base_color.x.powf(2.2), p.base_color.y.powf(2.2), p.base_color.z.powf(2.2));
    let cdlum = 0.3 * cdlin[0] + 0.6 * cdlin[1] + 0.1 * cdlin[2];
    let ctint = if cdlum > 0.0 { cdlin / cdlum } else { DVec3::ONE };
    let cspec0 = mix3(p.specular * 0.08 * mix3(DVec3::ONE, ctint, p.specular_tint), cdlin, p.metallic);
    let csheen = mix3(DVec3::ONE, ctint, p.sheen_tint);
    let fl = schlick(ndotl);
    let fv = schlick(ndotv);
    let fd90 = 0.5 + 2.0 * ldoth * ldoth * p.roughness;
    let fd = mix(1.0, fd90, fl) * mix(1.0, fd90, fv);
    let fss90 = ldoth * ldoth * p.roughness;
    let fss = mix(1.0, fss90, fl) * mix(1.0, fss90, fv);
    let ss = 1.25 * (fss * (1.0 / (ndotl + ndotv) - 0.5) + 0.5);
    let aspect = (1.0 - p.anisotropic * 0.9).sqrt();
    let ax = 0.001f64.max(sqr(p.roughness) / aspect);
    let ay = 0.001f64.max(sqr(p.roughness) * aspect);
    let ds = gtr2_aniso(ndoth, h.dot(x), h.dot(y), ax, ay);
    let fh = schlick(ldoth);
    let fs = mix3(cspec0, DVec3::ONE, fh);
    let mut gs = smith_g_ggx_aniso(ndotl, l.dot(x), l.dot(y), ax, ay);
    gs *= smith_g_ggx_aniso(ndotv, v.dot(x), v.dot(y), ax, ay);
    let fsheen = fh * p.sheen * csheen;
    let dr = gtr1(ndoth, mix(0.1, 0.001, p.clearcoat_gloss));
    let fr = mix(0.04, 1.0, fh);
    let gr = smith_g_ggx(ndotl, 0.25) * smith_g_ggx(ndotv, 0.25);
    ((1.0 / PI) * mix(fd, ss, p.subsurface) * cdlin + fsheen) * (1.0 - p.metallic)
        + gs * fs * ds
        + DVec3::splat(0.25 * p.clearcoat * gr * fr * dr)
}

/// Random (L, V, N, X, Y): N anywhere on the sphere with its tangent frame, L and V in its
/// upper hemisphere at least 1e-3 above the horizon (the file's formulas are 0/0 on it).
fn directions(count: usize, seed: u64) -> Vec<[DVec3; 5]> {
    let mut rng = Rng::new(seed);
    let upper = |rng: &mut Rng, n: DVec3| loop {
        let d = rng.sphere();
        if d.dot(n) > 1e-3 {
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

fn ggx_sets() -> Vec<Ggx> {
    vec![Ggx { kd: 0.3, ks: 0.6, alpha: 0.25, ior: 1.5, fresnel: 1.0 }, Ggx { kd: 0.05, ks: 0.9, alpha: 0.6, ior: 2.5, fresnel: 0.0 }]
}

fn disney_sets() -> Vec<Disney> {
    vec![
        Disney {
            base_color: DVec3::new(0.6, 0.3, 0.1),
            metallic: 0.3,
            subsurface: 0.5,
            specular: 0.7,
            roughness: 0.3,
            specular_tint: 0.4,
            anisotropic: 0.6,
            sheen: 0.5,
            sheen_tint: 0.3,
            clearcoat: 0.6,
            clearcoat_gloss: 0.4,
        },
        Disney {
            base_color: DVec3::new(0.2, 0.7, 0.5),
            metallic: 0.0,
            subsurface: 0.0,
            specular: 0.4,
            roughness: 0.7,
            specular_tint: 0.0,
            anisotropic: 0.0,
            sheen: 1.0,
            sheen_tint: 0.8,
            clearcoat: 1.0,
            clearcoat_gloss: 0.9,
        },
    ]
}

/// The file's value at (L, V, N, X, Y).
type FileBrdf = Box<dyn Fn(&[DVec3; 5]) -> DVec3>;

/// (the model, the file's formula) for every parameter set.
fn subjects() -> Vec<(Brdf, FileBrdf)> {
    let mut v: Vec<(Brdf, FileBrdf)> = Vec::new();
    for p in ggx_sets() {
        v.push((p.instance(), Box::new(move |d: &[DVec3; 5]| DVec3::splat(walter(d[0], d[1], d[2], &p)))));
    }
    for p in disney_sets() {
        v.push((p.instance(), Box::new(move |d: &[DVec3; 5]| disney(d[0], d[1], d[2], d[3], d[4], &p))));
    }
    v
}

fn rel(got: DVec3, want: DVec3) -> f64 {
    (0..3).map(|c| (got[c] - want[c]).abs() / want[c].abs().max(1e-12)).fold(0.0, f64::max)
}

#[test]
fn the_f64_twins_and_the_device_agree_with_the_files_formulas() {
    let gpu = lavapipe();
    let dirs = directions(20_000, 3);
    for (b, file) in subjects() {
        let want: Vec<DVec3> = dirs.iter().map(&file).collect();
        let cpu = dirs.iter().map(|d| b.eval(&Lit::NONE, &Geometry::with_frame(d[1], d[0], d[2], d[3], d[4])));
        let worst = cpu.zip(&want).map(|(g, w)| rel(g, *w)).fold(0.0, f64::max);
        eprintln!("{} cpu-f64: {worst:.2e}", b.label());
        assert!(worst <= 1e-9, "{}: cpu-f64 {worst:.3e}", b.label());
        // The device reads (V, L, N, X, Y).
        let samples: Vec<[DVec3; 5]> = dirs.iter().map(|d| [d[1], d[0], d[2], d[3], d[4]]).collect();
        for (p, bound) in [(Precision::F64, 1e-9), (Precision::F32, 2e-4)] {
            let got = gpu.eval_framed(&EvalTarget::Brdf(b.clone()), &samples, p).unwrap();
            let worst = got.iter().zip(&want).map(|((g, _), w)| rel(*g, *w)).fold(0.0, f64::max);
            eprintln!("{} gpu-{}: {worst:.2e}", b.label(), p.name());
            assert!(worst <= bound, "{} gpu-{}: {worst:.3e} > {bound:e}", b.label(), p.name());
        }
    }
    finish(&gpu);
}

/// The same through the command a user runs: `shadelab eval --json`, every column.
#[test]
fn eval_json_agrees_with_the_files_formulas() {
    let dir = scratch_dir("explorer-eval");
    let toml = |b: &Brdf| {
        let mut s = format!("[brdf]\nmodel = \"{}\"\n", b.model.name);
        let mut at = 0;
        for p in b.model.params {
            let v = &b.values[at..at + p.kind.width()];
            let value = match p.kind {
                shadelab::models::Kind::Color => format!("[{}, {}, {}]", v[0], v[1], v[2]),
                shadelab::models::Kind::Bool => (v[0] != 0.0).to_string(),
                _ => v[0].to_string(),
            };
            s.push_str(&format!("{} = {value}\n", p.key));
            at += p.kind.width();
        }
        s
    };
    for (k, (b, file)) in subjects().into_iter().enumerate() {
        let path = dir.join(format!("b{k}.toml"));
        std::fs::write(&path, toml(&b)).unwrap();
        for d in directions(4, 10 + k as u64) {
            let arg = |v: DVec3| format!("{},{},{}", v.x, v.y, v.z);
            let (code, out, err) = shadelab(&[
                "eval",
                path.to_str().unwrap(),
                "--json",
                "--l",
                &arg(d[0]),
                "--v",
                &arg(d[1]),
                "--n",
                &arg(d[2]),
                "--x",
                &arg(d[3]),
                "--y",
                &arg(d[4]),
            ]);
            assert_eq!(code, 0, "{err}");
            let j: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
            let vec = |key: &str| DVec3::from_slice(&j[key].as_array().unwrap().iter().map(|x| x.as_f64().unwrap()).collect::<Vec<_>>());
            // The reference at the directions eval used (it normalizes what it is given).
            let want = file(&[vec("l"), vec("v"), vec("n"), vec("x"), vec("y")]);
            for (col, bound) in [("cpu-f64", 1e-9), ("gpu-f64", 1e-9), ("gpu-f32", 2e-4)] {
                let e = rel(vec(col), want);
                assert!(e <= bound, "{} {col}: {e:.3e} at {d:?}", b.label());
            }
        }
    }
}

/// The declared keys and defaults are the files' own parameters (BRDF Explorer's names
/// mapped to the scene keys).
#[test]
fn declared_defaults_are_the_files_defaults() {
    let dir = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/brdf-explorer");
    for (model, file, names) in [
        (
            &shadelab::models::ggx::MODEL,
            "walter.brdf",
            &[("kd", "Kd"), ("ks", "Ks"), ("alpha", "alphaG"), ("ior", "ior"), ("fresnel", "useFresnel")][..],
        ),
        (
            &shadelab::models::disney::MODEL,
            "disney.brdf",
            &[
                ("base_color", "baseColor"),
                ("metallic", "metallic"),
                ("subsurface", "subsurface"),
                ("specular", "specular"),
                ("roughness", "roughness"),
                ("specular_tint", "specularTint"),
                ("anisotropic", "anisotropic"),
                ("sheen", "sheen"),
                ("sheen_tint", "sheenTint"),
                ("clearcoat", "clearcoat"),
                ("clearcoat_gloss", "clearcoatGloss"),
            ][..],
        ),
    ] {
        let text = std::fs::read_to_string(dir.join(file))
            .unwrap_or_else(|e| panic!("{}: {e} (BRDF Explorer's files belong in ../shared/brdf-explorer)", dir.join(file).display()));
        let block = text.split("::begin parameters").nth(1).unwrap().split("::end parameters").next().unwrap();
        assert_eq!(model.params.len(), names.len());
        for (key, name) in names {
            let line = block
                .lines()
                .map(str::split_whitespace)
                .map(Iterator::collect::<Vec<_>>)
                .find(|w| w.len() > 1 && w[1] == *name)
                .unwrap_or_else(|| panic!("{file}: no {name}"));
            let want: Vec<f64> = match line[0] {
                "float" => vec![line[4].parse().unwrap()],
                "bool" => vec![line[2].parse().unwrap()],
                "color" => line[2..5].iter().map(|x| x.parse().unwrap()).collect(),
                other => panic!("{other}"),
            };
            let p = model.params.iter().find(|p| p.key == *key).unwrap();
            assert_eq!(p.default, Some(&want[..]), "{file}: {name} -> {key}");
        }
    }
}
