//! BRDF Explorer files in the lab: the folder report over all 40 files, eval of walter.brdf and
//! disney.brdf against the files' formulas transcribed independently (and the built-in ggx and
//! disney), compile errors mapped to the .brdf line, parameter errors and warnings, and a scene
//! with an explorer model (rendered on the device, diffed against the device's f64, refused on
//! the CPU path with the reason).
mod common;
use common::*;
use glam::DVec3;
use shadelab::models::{disney, ggx};
use std::path::PathBuf;

fn explorer_dir() -> PathBuf {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/brdf-explorer");
    assert!(d.join("walter.brdf").is_file(), "BRDF Explorer's files belong in {}", d.display());
    d
}

fn eval_json(toml: &str, dir: &std::path::Path, tag: &str, d: [DVec3; 5]) -> serde_json::Value {
    let path = dir.join(format!("{tag}.toml"));
    std::fs::write(&path, toml).unwrap();
    eval_json_at(&path, d)
}

fn col(j: &serde_json::Value, key: &str) -> DVec3 {
    DVec3::from_slice(
        &j[key]
            .as_array()
            .unwrap_or_else(|| panic!("no {key} in {j}"))
            .iter()
            .map(|x| x.as_f64().unwrap_or_else(|| panic!("{key} of {j} is not a number")))
            .collect::<Vec<_>>(),
    )
}

fn rel(a: DVec3, b: DVec3) -> f64 {
    (0..3).map(|c| (a[c] - b[c]).abs() / b[c].abs().max(1e-12)).fold(0.0, f64::max)
}

/// A few upper-hemisphere direction sets with N = +z and BRDF Explorer's frame.
fn directions() -> Vec<[DVec3; 5]> {
    let mut rng = shadelab::eval::Rng::new(9);
    (0..6)
        .map(|_| {
            let mut up = || loop {
                let d = rng.sphere();
                if d.z > 0.05 {
                    return d;
                }
            };
            let (l, v) = (up(), up());
            [l, v, DVec3::Z, DVec3::X, DVec3::Y]
        })
        .collect()
}

// Bounds, 10x the value measured on lavapipe (Mesa 25) beside each. The f32 ones depend on
// lavapipe's f32 exp/pow/trigonometry inside the .brdf code (an accurate f32 math library for
// .brdf files lowers them).
const WALTER_F64: f64 = 5.2e-15; // measured 5.11e-16 (was 1e-9)
const WALTER_BUILTIN_F64: f64 = 8.8e-15; // measured 8.73e-16 (was 1e-9)
const WALTER_F32: f64 = 1.6e-5; // measured 1.52e-6 (was 2e-4)
const DISNEY_F64: f64 = 1.1e-14; // measured 1.03e-15 (was 1e-9)
const DISNEY_F32: f64 = 2.6e-6; // measured 2.53e-7 (was 2e-4)
const SCENE_F32: f64 = 9.7e-6; // measured 9.63e-7 (was 1e-4)

#[test]
fn walter_and_disney_files_agree_with_their_formulas_and_the_built_in_models() {
    let dir = scratch_dir("explorer-eval");
    let files = explorer_dir();
    let walter = [
        ("defaults", "", ggx::Ggx { kd: 0.0, ks: 0.1, alpha: 0.1, ior: 2.0, fresnel: 0.0, multiscatter: 0.0 }),
        (
            "set",
            "Kd = 0.3\nKs = 0.5\nalphaG = 0.3\nior = 1.5\nuseFresnel = true\n",
            ggx::Ggx { kd: 0.3, ks: 0.5, alpha: 0.3, ior: 1.5, fresnel: 1.0, multiscatter: 0.0 },
        ),
    ];
    for (tag, params, p) in walter {
        let toml = format!("[brdf]\nmodel = \"explorer\"\nfile = \"{}\"\n[brdf.params]\n{params}", files.join("walter.brdf").display());
        let builtin = format!(
            "[brdf]\nmodel = \"ggx\"\nkd = {}\nks = {}\nalpha = {}\nior = {}\nfresnel = {}\n",
            p.kd,
            p.ks,
            p.alpha,
            p.ior,
            p.fresnel != 0.0
        );
        for (k, d) in directions().into_iter().enumerate() {
            let j = eval_json(&toml, &dir, &format!("w-{tag}-{k}"), d);
            assert_eq!(j["reference"], "gpu-f64");
            assert!(j.get("cpu-f64").is_none(), "an explorer file has no CPU twin");
            let want = (ggx::MODEL.reference.as_ref().unwrap().formula)(
                &p.instance().values,
                &[col(&j, "l"), col(&j, "v"), col(&j, "n"), col(&j, "x"), col(&j, "y")],
            );
            let (e64, e32) = (rel(col(&j, "gpu-f64"), want), rel(col(&j, "gpu-f32"), want));
            let b = eval_json(&builtin, &dir, &format!("g-{tag}-{k}"), d);
            let eb = rel(col(&j, "gpu-f64"), col(&b, "cpu-f64"));
            eprintln!("walter {tag} {k}: gpu-f64 {e64:.2e}, gpu-f32 {e32:.2e}, against the built-in {eb:.2e}");
            assert!(e64 <= WALTER_F64, "walter {tag} f64: {e64:.3e}");
            assert!(e32 <= WALTER_F32, "walter {tag} f32: {e32:.3e}");
            assert!(eb <= WALTER_BUILTIN_F64, "walter.brdf against the built-in ggx: {eb:.3e}");
        }
    }
    disney_file_agrees_with_its_formula(&dir, &files);
}

/// disney.brdf at its defaults and at set values against the file's formula written again.
fn disney_file_agrees_with_its_formula(dir: &std::path::Path, files: &std::path::Path) {
    let set = disney::Disney {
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
        multiscatter: 0.0,
    };
    let defaults = disney::Disney {
        base_color: DVec3::new(0.82, 0.67, 0.16),
        metallic: 0.0,
        subsurface: 0.0,
        specular: 0.5,
        roughness: 0.5,
        specular_tint: 0.0,
        anisotropic: 0.0,
        sheen: 0.0,
        sheen_tint: 0.5,
        clearcoat: 0.0,
        clearcoat_gloss: 1.0,
        multiscatter: 0.0,
    };
    let set_params = "baseColor = [0.6, 0.3, 0.1]\nmetallic = 0.3\nsubsurface = 0.5\nspecular = 0.7\nroughness = 0.3\nspecularTint = 0.4\nanisotropic = 0.6\nsheen = 0.5\nsheenTint = 0.3\nclearcoat = 0.6\nclearcoatGloss = 0.4\n";
    for (tag, params, p) in [("defaults", "", defaults), ("set", set_params, set)] {
        let toml = format!("[brdf]\nmodel = \"explorer\"\nfile = \"{}\"\n[brdf.params]\n{params}", files.join("disney.brdf").display());
        for (k, d) in directions().into_iter().enumerate() {
            let j = eval_json(&toml, dir, &format!("d-{tag}-{k}"), d);
            let want = (disney::MODEL.reference.as_ref().unwrap().formula)(
                &p.instance().values,
                &[col(&j, "l"), col(&j, "v"), col(&j, "n"), col(&j, "x"), col(&j, "y")],
            );
            let (e64, e32) = (rel(col(&j, "gpu-f64"), want), rel(col(&j, "gpu-f32"), want));
            eprintln!("disney {tag} {k}: gpu-f64 {e64:.2e}, gpu-f32 {e32:.2e}");
            assert!(e64 <= DISNEY_F64, "disney {tag} f64: {e64:.3e}");
            assert!(e32 <= DISNEY_F32, "disney {tag} f32: {e32:.3e}");
        }
    }
}

/// Values worked out by hand at L = V = N (so <N,H> = <L,H> = 1): walter.brdf is
/// Kd/pi + Ks D G F / 4 with D = 1/(pi alphaG^2), G = F = 1; disney.brdf with metallic 1,
/// anisotropic, sheen and clearcoat 0 is Cdlin D Gs with D = 1/(pi r^4) and Gs = (1/2)^2.
#[test]
fn eval_of_two_files_at_l_v_n_matches_hand_values() {
    let dir = scratch_dir("explorer-hand");
    let files = explorer_dir();
    let z = [DVec3::Z, DVec3::Z, DVec3::Z, DVec3::X, DVec3::Y];
    let w = format!(
        "[brdf]\nmodel = \"explorer\"\nfile = \"{}\"\n[brdf.params]\nKd = 0.3\nKs = 0.5\nalphaG = 0.3\n",
        files.join("walter.brdf").display()
    );
    let want = 0.3 / std::f64::consts::PI + 0.5 / (std::f64::consts::PI * 0.09) / 4.0;
    let j = eval_json(&w, &dir, "walter", z);
    assert!(rel(col(&j, "gpu-f64"), DVec3::splat(want)) <= 1e-12, "{j}");
    let d = format!(
        "[brdf]\nmodel = \"explorer\"\nfile = \"{}\"\n[brdf.params]\nbaseColor = [0.5, 0.5, 0.5]\nmetallic = 1\nroughness = 0.5\n",
        files.join("disney.brdf").display()
    );
    let want = 0.5f64.powf(2.2) / (std::f64::consts::PI * 0.0625) / 4.0;
    let j = eval_json(&d, &dir, "disney", z);
    assert!(rel(col(&j, "gpu-f64"), DVec3::splat(want)) <= 1e-12, "{j}");
    // And the built-in model agrees.
    let b = eval_json("[brdf]\nmodel = \"disney\"\nbase_color = [0.5, 0.5, 0.5]\nmetallic = 1\nroughness = 0.5\n", &dir, "builtin", z);
    assert!(rel(col(&b, "cpu-f64"), DVec3::splat(want)) <= 1e-12, "{b}");
}

#[test]
fn a_compile_error_names_the_brdf_file_and_line() {
    let dir = scratch_dir("explorer-broken");
    let brdf = "analytic\n::begin parameters\nfloat a 0 1 .5\n::end parameters\n::begin shader\nvec3 BRDF(vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y)\n{\n    return vec3(undefined_thing * a);\n}\n::end shader\n";
    std::fs::write(dir.join("broken.brdf"), brdf).unwrap();
    std::fs::write(dir.join("b.toml"), "[brdf]\nmodel = \"explorer\"\nfile = \"broken.brdf\"\n").unwrap();
    let (code, _, err) = shadelab(&["eval", dir.join("b.toml").to_str().unwrap(), "--l", "0,0,1", "--v", "0,0,1", "--n", "0,0,1"]);
    assert_eq!(code, 1);
    assert!(err.contains("broken.brdf:8") && err.contains("undefined_thing"), "{err}");
}

#[test]
fn parameters_are_checked_against_the_file() {
    let dir = scratch_dir("explorer-params");
    let walter = explorer_dir().join("walter.brdf");
    let run = |tag: &str, params: &str| {
        let p = dir.join(format!("{tag}.toml"));
        std::fs::write(&p, format!("[brdf]\nmodel = \"explorer\"\nfile = \"{}\"\n[brdf.params]\n{params}", walter.display())).unwrap();
        shadelab(&["eval", p.to_str().unwrap(), "--l", "0,0.6,0.8", "--v", "0,0,1", "--n", "0,0,1"])
    };
    let (code, _, err) = run("unknown", "roughness = 0.3\n");
    assert_eq!(code, 1);
    assert!(err.contains("unknown.toml:5:") && err.contains("no parameter `roughness`") && err.contains("alphaG"), "{err}");
    let (code, _, err) = run("outside", "alphaG = 1.5\n");
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("warning:") && err.contains("alphaG") && err.contains("1e-3..=1"), "{err}");
    let (code, _, err) = run("badtype", "useFresnel = \"yes\"\n");
    assert_eq!(code, 1);
    assert!(err.contains("brdf.params.useFresnel") && err.contains("true or false"), "{err}");
}

#[test]
fn a_scene_with_an_explorer_model_renders_on_the_device_and_diffs_against_its_f64() {
    let dir = scratch_dir("explorer-scene");
    let teapot = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/teapot.obj");
    let scene = format!(
        "convention = \"exact\"\n[image]\nwidth = 160\nheight = 120\n[camera]\neye = [0.0, 2.0, 9.0]\ntarget = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\n[[lights]]\nposition = [-3.0, 4.0, 5.0]\ncolor = [1.0, 1.0, 1.0]\n[[objects]]\nmesh = \"{}\"\nmaterial = \"m\"\n[materials.m]\nshading = \"brdf\"\n[[materials.m.brdfs]]\nmodel = \"explorer\"\nfile = \"{}\"\n[materials.m.brdfs.params]\nroughness = 0.4\nanisotropic = 0.5\n",
        teapot.display(),
        explorer_dir().join("disney.brdf").display()
    );
    let path = dir.join("scene.toml");
    std::fs::write(&path, scene).unwrap();
    let out = dir.join("out.png");
    let (code, _, err) = shadelab(&["render", path.to_str().unwrap(), "-o", out.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(out.is_file());
    let (code, _, err) = shadelab(&["render", path.to_str().unwrap(), "--device", "cpu", "-o", dir.join("cpu.png").to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("has no f64 CPU twin") && err.contains("disney.brdf"), "{err}");
    let (code, out, err) = shadelab(&["diff", path.to_str().unwrap(), "--json"]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    assert_eq!(j["reference"], "gpu-f64");
    let max_rel = j["metrics"]["overall"]["max_rel_significant"].as_f64().unwrap();
    eprintln!("explorer scene: f32 against the device's f64 {max_rel:.3e}");
    assert!(max_rel <= SCENE_F32, "f32 against the device's f64: {max_rel:.3e} > {SCENE_F32:e}");
}

/// The folder report's counts over all 40 files (at a small sample count).
#[test]
fn the_folder_report_covers_every_file() {
    let gpu = lavapipe();
    let mut files: Vec<PathBuf> = std::fs::read_dir(explorer_dir())
        .unwrap()
        .map(|e| e.unwrap().path())
        .filter(|p| p.extension().is_some_and(|e| e == "brdf"))
        .collect();
    files.sort();
    assert_eq!(files.len(), 40);
    let r = shadelab::lab::folder::run(&gpu, &files, 2000, 1, &indicatif::ProgressBar::hidden()).unwrap();
    assert_eq!(r.rows.len(), 40);
    assert_eq!(r.rows.iter().filter(|x| x.compiles).count(), 40, "every file compiles at every precision");
    let diag: Vec<&str> = r.rows.iter().filter(|x| x.status == "diagnostic view").map(|x| x.file.as_str()).collect();
    assert_eq!(diag, ["compare.brdf", "showAngles.brdf", "showVectors.brdf"]);
    let row = |n: &str| r.rows.iter().find(|x| x.file == n).unwrap();
    // Lambert: albedo 1 at every angle (1/pi * pi), reciprocal, no NaN.
    let lambert = row("lambert.brdf");
    assert!(lambert.albedo.iter().all(|(_, a)| (a.unwrap() - 1.0).abs() < 1e-4), "{:?}", lambert.albedo);
    assert_eq!(lambert.reciprocity, Some(0.0));
    // walter.brdf is 0/0 at <N,V> = 0 (the built-in ggx is not); disney.brdf is finite at f64.
    let walter = row("walter.brdf");
    assert!(
        walter.precisions[0].singular.nan > 0 && walter.first_nonfinite.as_deref().unwrap().contains("<N,V> = 0.000e0"),
        "{:?}",
        walter.first_nonfinite
    );
    let d = &row("disney.brdf").precisions[0];
    assert_eq!(d.singular.nan + d.singular.inf + d.random.nan + d.random.inf, 0);
    finish(&gpu);
}
