//! `shadelab explore` and `sweep`: the numbers behind each view checked against stated
//! properties (the mirror peak of a smooth Cook-Torrance, Lambert's half circle and its
//! albedo of pi x albedo in the sheet's getRadiance convention, the half/difference change of
//! variables), the files they write, and the sweep's images against plain renders.
mod common;
use common::{scratch_dir, shadelab};
use glam::DVec3;
use shadelab::eval::Evaluator;
use shadelab::lab::explore::views;
use shadelab::models::{find, Brdf, Role};
use std::path::PathBuf;

fn brdf(model: &str, overrides: &[(&str, &[f64])]) -> Brdf {
    Brdf::with(find(Role::Brdf, model).unwrap(), overrides)
}

const CPU: Evaluator = Evaluator { gpu: None };

#[test]
fn a_smooth_cook_torrance_peaks_at_the_mirror_direction() {
    let ct = |m: f64| brdf("cook-torrance", &[("albedo", &[1.0; 3]), ("roughness", &[m]), ("r0", &[0.2])]);
    let b = ct(0.01);
    for theta_i in [0.0, 30.0, 60.0] {
        let l = views::lobe(&CPU, &b, theta_i, 0.5).unwrap();
        assert!((l.peak_theta_o - theta_i).abs() <= 0.5, "light at {theta_i}: peak at {}", l.peak_theta_o);
    }
    // Rougher, the peak moves off the mirror direction toward grazing (G / <V,N>).
    // The 3D view's plane of incidence (phi = 0 and 180) holds the same values as the lobe.
    let l2 = views::lobe(&CPU, &b, 30.0, 5.0).unwrap();
    let l3 = views::lobe3d(&CPU, &b, 30.0, 5.0, 10.0).unwrap();
    let np = l3.phi.len();
    for (i, &t) in l3.theta.iter().enumerate() {
        let plane = l2.theta_o.iter().position(|&o| (o - t).abs() < 1e-9).unwrap();
        let (a, b) = (l3.f[i * np], l2.f[plane]);
        assert!((0..3).all(|c| (a[c] - b[c]).abs() <= 1e-12 * b[c].abs().max(1e-300)), "theta {t}: {a:?} vs {b:?}");
    }
    let rough = views::lobe(&CPU, &ct(0.4), 60.0, 0.5).unwrap();
    assert!(rough.peak_theta_o > 62.0, "{}", rough.peak_theta_o);
}

#[test]
fn lambert_is_a_half_circle_with_albedo_pi_a() {
    let a = [0.7, 0.5, 0.3];
    let b = brdf("lambert", &[("albedo", &a)]);
    for theta_i in [0.0, 45.0, 80.0] {
        let l = views::lobe(&CPU, &b, theta_i, 1.0).unwrap();
        // The same radius at every outgoing angle: a half circle in the polar plot.
        assert!(l.f.iter().all(|f| *f == a), "light at {theta_i}");
        assert_eq!(l.peak_theta_o, theta_i, "a flat lobe's peak is reported at the mirror direction");
        // Over the whole hemisphere too: a half sphere in the 3D view.
        let l3 = views::lobe3d(&CPU, &b, theta_i, 5.0, 10.0).unwrap();
        assert_eq!((l3.theta.len(), l3.phi.len(), l3.f.len()), (19, 37, 19 * 37));
        assert!(l3.f.iter().all(|f| *f == a));
    }
    // The sheet's getRadiance is not divided by pi: its directional albedo is pi * albedo.
    for (theta, alb) in views::albedo(&CPU, &b, &shadelab::lab::explore::ALBEDO_ANGLES).unwrap() {
        for c in 0..3 {
            let want = std::f64::consts::PI * a[c];
            assert!((alb[c] / want - 1.0).abs() < 1e-3, "theta_l {theta}: channel {c} {} vs {want}", alb[c]);
        }
    }
}

#[test]
fn the_slice_is_rusinkiewiczs_change_of_variables() {
    for (th, td, pd) in [(10.0, 20.0, 90.0), (45.0, 5.0, 90.0), (0.0, 60.0, 90.0), (70.0, 30.0, 0.0)] {
        let (v, l) = views::half_diff(th, td, pd);
        let h = (v + l).normalize();
        assert!((v.length() - 1.0).abs() < 1e-12 && (l.length() - 1.0).abs() < 1e-12);
        assert!((h.dot(DVec3::Z).acos().to_degrees() - th).abs() < 1e-9, "theta_h of ({th}, {td})");
        assert!((h.dot(l).acos().to_degrees() - td).abs() < 1e-9, "theta_d of ({th}, {td})");
    }
    // theta_h = 0: V is L's mirror image.
    let (v, l) = views::half_diff(0.0, 40.0, 90.0);
    assert!((v - DVec3::new(-l.x, -l.y, l.z)).length() < 1e-12);
    let s = views::slice(&CPU, &brdf("lambert", &[("albedo", &[1.0; 3])]), 30, 90.0).unwrap();
    assert_eq!(s.f.len(), 900);
    // At phi_d = 90 degrees both directions stay above the horizon.
    assert!(s.f.iter().all(|c| c.is_some()));
}

fn write(dir: &std::path::Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn explore_writes_every_view_for_several_subjects() {
    let dir = scratch_dir("explore-cli");
    let ct = write(&dir, "ct.toml", "[brdf]\nmodel = \"cook-torrance\"\nalbedo = [0.8, 0.8, 0.8]\nroughness = 0.1\nr0 = 0.2\n");
    let walter = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/brdf-explorer/walter.brdf");
    let out = dir.join("views");
    let args = [
        "explore",
        ct.to_str().unwrap(),
        walter.to_str().unwrap(),
        "-o",
        out.to_str().unwrap(),
        "--set",
        "roughness=0.1,0.3",
        "--angles",
        "0,45",
        "-q",
    ];
    // walter.brdf has no 'roughness' (its slider is alpha): the error names the file and key.
    let (code, _, err) = shadelab(&args);
    assert_ne!(code, 0);
    assert!(err.contains("walter.brdf") && err.contains("roughness"), "{err}");
    let (code, stdout, err) =
        shadelab(&["explore", ct.to_str().unwrap(), "-o", out.to_str().unwrap(), "--set", "roughness=0.1,0.3", "--angles", "0,45", "-q"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(stdout.lines().count(), 2, "{stdout}");
    let (code, _, err) = shadelab(&["explore", walter.to_str().unwrap(), "-o", dir.join("w").to_str().unwrap(), "--angles", "30", "-q"]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_slice(&std::fs::read(dir.join("w/explore.json")).unwrap()).unwrap();
    assert_eq!(j["subjects"][0]["source"], "gpu-f64", "a BRDF Explorer file is evaluated on the device");
    // A .brdf file's sliders take --set by their own names; a rougher GGX peaks lower.
    let w2 = dir.join("w2");
    let (code, _, err) =
        shadelab(&["explore", walter.to_str().unwrap(), "-o", w2.to_str().unwrap(), "--angles", "0", "--set", "alphaG=0.1,0.5", "-q"]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_slice(&std::fs::read(w2.join("explore.json")).unwrap()).unwrap();
    let peak = |k: usize| -> f64 {
        let f = j["subjects"][k]["lobes"][0]["f"].as_array().unwrap();
        f.iter().map(|v| v[1].as_f64().unwrap()).fold(0.0, f64::max)
    };
    assert_eq!(j["subjects"][1]["name"], "walter.brdf alphaG=0.5");
    assert!(peak(0) > 5.0 * peak(1), "{} vs {}", peak(0), peak(1));
    let j: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("explore.json")).unwrap()).unwrap();
    let subjects = j["subjects"].as_array().unwrap();
    assert_eq!(subjects.len(), 2);
    assert_eq!(subjects[1]["name"], "ct roughness=0.3");
    for f in ["lobe-0-polar.png", "lobe-45.png", "lobe-45-log.png", "albedo.png", "slice-ct_roughness_0.1.png", "index.md", "report.html"] {
        assert!(out.join(f).is_file(), "{f}");
    }
    // The lit sphere, light from the upper left: its upper-left quarter is the brighter.
    let sphere = image::open(out.join(subjects[0]["sphere"].as_str().unwrap())).unwrap().to_rgb8();
    let (w, h) = sphere.dimensions();
    // Around the sphere, the neutral grey background (the shadow side's black stands out).
    let bg = shadelab::lab::explore::sphere::BACKGROUND;
    assert_eq!([sphere.get_pixel(0, 0).0, sphere.get_pixel(w - 1, h - 1).0], [bg, bg]);
    // The sphere's own pixels only: the background would add the same to every quarter.
    let quarter = |x0: u32, y0: u32| {
        (x0..x0 + w / 2)
            .flat_map(|x| (y0..y0 + h / 2).map(move |y| (x, y)))
            .map(|(x, y)| sphere.get_pixel(x, y).0)
            .filter(|p| *p != bg)
            .map(|p| p.iter().map(|&c| c as u64).sum::<u64>())
            .sum::<u64>()
    };
    assert!(quarter(0, 0) > 4 * quarter(w / 2, h / 2), "{} vs {}", quarter(0, 0), quarter(w / 2, h / 2));
    // A scene: each BRDF of its materials is a subject.
    let Some(seed) = common::seed_dir() else { return };
    let s = dir.join("scene");
    let scene = seed.join("scenes/cook-torrance-lambert.toml");
    let (code, stdout, err) = shadelab(&["explore", scene.to_str().unwrap(), "-o", s.to_str().unwrap(), "--angles", "0", "-q"]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("teapot/lambert-brdf") && stdout.contains("teapot/cook-torrance"), "{stdout}");
}

#[test]
fn a_sweep_renders_each_value_once_compiled() {
    let Some(seed) = common::seed_dir() else { return };
    let scene = seed.join("scenes/cook-torrance-lambert.toml");
    let dir = scratch_dir("sweep-cli");
    let out = dir.join("sweep");
    let key = "materials.teapot.brdfs.1.roughness";
    let (code, stdout, err) =
        shadelab(&["sweep", scene.to_str().unwrap(), "--set", &format!("{key}=0.2,0.4,0.6"), "-o", out.to_str().unwrap(), "-q"]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("3 steps"), "{stdout}");
    let j: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("sweep.json")).unwrap()).unwrap();
    let steps = j["steps"].as_array().unwrap();
    assert_eq!(steps.len(), 3);
    // Rasterized once; the later steps keep the first step's pipelines.
    assert_eq!(steps.iter().filter(|s| s["rasterized"] == true).count(), 1);
    assert!(steps[1..].iter().all(|s| s["pipelines_kept"] == true));
    assert!(out.join("sheet.png").is_file());
    // The step at the file's own roughness (0.4) is the plain render, within one 8-bit level.
    let plain = dir.join("plain.png");
    let (code, _, err) = shadelab(&["render", scene.to_str().unwrap(), "-o", plain.to_str().unwrap(), "-q"]);
    assert_eq!(code, 0, "{err}");
    let (a, b) = (image::open(&plain).unwrap().to_rgba8(), image::open(out.join("01.png")).unwrap().to_rgba8());
    let (max, n) = common::image_diff(&a, &b);
    assert!(max <= 1, "largest difference {max} levels in {n} pixels");
    let other = image::open(out.join("00.png")).unwrap().to_rgba8();
    assert!(common::image_diff(&a, &other).1 > 1000, "another roughness gives another image");
    // A grid: two --set, every combination, light colours as lists of arrays.
    let grid = dir.join("grid");
    let (code, _, err) = shadelab(&[
        "sweep",
        scene.to_str().unwrap(),
        "--set",
        &format!("{key}=0.2,0.6"),
        "--set",
        "lights.0.color=[0.7, 0.2, 0.2],[0.2, 0.7, 0.2]",
        "-o",
        grid.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    let j: serde_json::Value = serde_json::from_slice(&std::fs::read(grid.join("sweep.json")).unwrap()).unwrap();
    let steps = j["steps"].as_array().unwrap();
    let labels: Vec<&str> = steps.iter().map(|s| s["label"].as_str().unwrap()).collect();
    assert_eq!(
        labels,
        [
            "roughness=0.2 color=[0.7, 0.2, 0.2]",
            "roughness=0.2 color=[0.2, 0.7, 0.2]",
            "roughness=0.6 color=[0.7, 0.2, 0.2]",
            "roughness=0.6 color=[0.2, 0.7, 0.2]"
        ]
    );
    assert!(steps[1..].iter().all(|s| s["pipelines_kept"] == true && s["rasterized"] == false), "a light's colour is a value too");
    let (red, green) = (image::open(grid.join("00.png")).unwrap().to_rgb8(), image::open(grid.join("01.png")).unwrap().to_rgb8());
    let sum = |img: &image::RgbImage, c: usize| img.pixels().map(|p| p.0[c] as u64).sum::<u64>();
    assert!(sum(&red, 0) > 2 * sum(&red, 1) && sum(&green, 1) > 2 * sum(&green, 0), "the light colour reached the image");
    // A value out of bounds, last of three: nothing is rendered or written.
    let bad = dir.join("bad");
    let (code, _, err) =
        shadelab(&["sweep", scene.to_str().unwrap(), "--set", &format!("{key}=0.2,0.3,-1"), "-o", bad.to_str().unwrap(), "-q"]);
    assert_ne!(code, 0);
    assert!(err.contains("roughness"), "{err}");
    assert!(!bad.join("00.png").exists(), "no step rendered before the bad value was found");
    // A key that is not in the file: the file and the path walked.
    let (code, _, err) = shadelab(&["sweep", scene.to_str().unwrap(), "--set", "materials.pot.m=1,2", "-o", out.to_str().unwrap(), "-q"]);
    assert_ne!(code, 0);
    assert!(err.contains("cook-torrance-lambert.toml") && err.contains("has no 'pot'"), "{err}");
}

/// The report page in a real browser: Debian's headless Chromium renders report.html from the
/// file alone (images embedded) and the screenshot shows the plots' colours and the sphere.
#[test]
fn the_report_page_renders_in_headless_chromium() {
    let chromium = ["chromium", "chromium-browser"]
        .into_iter()
        .find(|c| std::process::Command::new(c).arg("--version").output().is_ok_and(|o| o.status.success()));
    let chromium = chromium.expect("chromium not found: `make test` installs Debian's chromium package (apt-get install chromium)");
    let dir = scratch_dir("explore-html");
    let ct = write(&dir, "ct.toml", "[brdf]\nmodel = \"cook-torrance\"\nalbedo = [0.8, 0.8, 0.8]\nroughness = 0.1\nr0 = 0.2\n");
    let out = dir.join("views");
    let (code, _, err) = shadelab(&["explore", ct.to_str().unwrap(), "-o", out.to_str().unwrap(), "--angles", "30", "-q"]);
    assert_eq!(code, 0, "{err}");
    // Moved away from its PNGs: the page must carry them itself.
    let page = dir.join("alone.html");
    std::fs::rename(out.join("report.html"), &page).unwrap();
    std::fs::remove_dir_all(&out).unwrap();
    let shot = dir.join("screenshot.png");
    let o = std::process::Command::new(chromium)
        .args(["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run", "--disable-background-networking"])
        .args(["--disable-component-update", "--disable-sync", "--hide-scrollbars", "--window-size=1400,1600"])
        .arg(format!("--user-data-dir={}", dir.join("profile").display()))
        .arg(format!("--screenshot={}", shot.display()))
        .arg(format!("file://{}", page.display()))
        .output()
        .unwrap();
    assert!(shot.is_file(), "no screenshot: {}", String::from_utf8_lossy(&o.stderr));
    println!("screenshot of the report page: {}", shot.display());
    let img = image::open(&shot).unwrap().to_rgb8();
    // The first subject's colour (the polar plot's lobe) and near-white sphere pixels.
    let lobe = img.pixels().filter(|p| p.0 == [0, 119, 187]).count();
    let bright = img.pixels().filter(|p| p.0.iter().all(|&c| c > 200) && p.0 != [255, 255, 255]).count();
    assert!(lobe > 200, "{lobe} lobe-coloured pixels");
    assert!(bright > 50, "{bright} highlight pixels");
}

#[test]
fn the_lobe_errors_measure_the_device_precisions() {
    let gpu = common::lavapipe();
    let b = brdf("cook-torrance", &[("albedo", &[0.7; 3]), ("roughness", &[0.4]), ("r0", &[0.2]), ("denominator", &[1.0])]);
    let lobe = views::lobe(&CPU, &b, 30.0, 1.0).unwrap();
    let errors = views::lobe_errors(&gpu, &b, &lobe).unwrap();
    let max = |p: &str| errors.iter().find(|e| e.precision == p).unwrap().rel.iter().copied().fold(0.0, f64::max);
    // f32 near its rounding (the stress suite's bound for this model is 2e-6), f16 near its own
    // (2^-11 = 4.9e-4 per operation), and f16 clearly the worse.
    assert!(max("f32") < 1e-5, "f32 {}", max("f32"));
    assert!(max("f16") < 5e-2 && max("f16") > 10.0 * max("f32"), "f16 {}", max("f16"));
    common::finish(&gpu);
}

#[test]
fn a_brdf_files_lobe_errors_show_what_the_drivers_f32_math_adds() {
    use shadelab::models::brdf_file::{file::BrdfFile, model::model};
    let gpu = common::lavapipe();
    let m = model(BrdfFile::load(&PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/brdf-explorer/orennayar.brdf")).unwrap());
    let b = Brdf::new(m, m.defaults().unwrap());
    let device = Evaluator { gpu: Some(&gpu) };
    let lobe = views::lobe(&device, &b, 30.0, 1.0).unwrap();
    let errors = views::lobe_errors(&gpu, &b, &lobe).unwrap();
    let max = |p: &str| errors.iter().find(|e| e.precision == p).unwrap().rel.iter().copied().filter(|x| !x.is_nan()).fold(0.0, f64::max);
    // tests/orennayar_f32.rs: the accurate library's f32 within 1e-5 at the defaults, the
    // driver's acos, sin, tan and pow about 4e-4 (lavapipe's asin/acos are 1e3 ulp off).
    assert!(max("f32") < 1e-5, "f32 {}", max("f32"));
    assert!(max("f32-driver") > 10.0 * max("f32"), "driver {} accurate {}", max("f32-driver"), max("f32"));
    common::finish(&gpu);
}
