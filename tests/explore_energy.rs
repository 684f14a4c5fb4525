//! The explore report's Energy section: a GGX subject's table (device, f32) against the same
//! table from the f64 CPU twin, at the subject's own values (ks 0.7, not the white furnace),
//! its plots written and linked; a Lambertian says in one line why it has none; a `.brdf` file
//! that gains energy is flagged. energy's own reading of a `.brdf` file with --set is explore's.
//! The energy sweep sheet: `sweep` over GGX's alpha and multiscatter in one grid.
mod common;
use common::{scratch_dir, shadelab};
use shadelab::base::precision::Precision;
use shadelab::lab::energy;
use std::path::PathBuf;

fn cells(v: &serde_json::Value) -> Vec<f64> {
    v.as_array()
        .unwrap()
        .iter()
        .flat_map(|row| row.as_array().unwrap().iter().flat_map(|c| c.as_array().unwrap().clone()))
        .map(|x| x.as_f64().unwrap())
        .collect()
}

#[test]
fn a_ggx_report_has_the_energy_of_its_own_values_and_a_lambertian_says_why_not() {
    let dir = scratch_dir("explore-energy");
    let ggx = dir.join("ggx.toml");
    std::fs::write(&ggx, "[brdf]\nmodel = \"ggx\"\nkd = 0.0\nks = 0.7\nalpha = 0.4\n").unwrap();
    let lambert = dir.join("lambert.toml");
    std::fs::write(&lambert, "[brdf]\nmodel = \"lambert\"\nalbedo = [0.8, 0.8, 0.8]\n").unwrap();
    // E = (1 + roughness) everywhere: a file that gains energy.
    let gain = dir.join("gain.brdf");
    std::fs::write(&gain, "analytic\n::begin parameters\nfloat roughness 0.01 1 0.5\n::end parameters\n::begin shader\nvec3 BRDF( vec3 L, vec3 V, vec3 N, vec3 X, vec3 Y )\n{\n    return vec3((1.0 + roughness) / 3.14159265);\n}\n::end shader\n").unwrap();
    let out = dir.join("views");
    let files = [ggx.to_str().unwrap(), lambert.to_str().unwrap(), gain.to_str().unwrap()];
    let (code, _, err) = shadelab(&[&["explore"][..], &files, &["-o", out.to_str().unwrap(), "--angles", "0", "-q"]].concat());
    assert_eq!(code, 0, "{err}");
    let md = std::fs::read_to_string(out.join("index.md")).unwrap();
    let section = &md[md.find("## Energy").expect("an Energy section")..];
    for f in ["energy-ggx-e_mu.png", "energy-ggx-e_avg.png"] {
        assert!(section.contains(&format!("({f})")), "{f} linked");
        let img = image::open(out.join(f)).unwrap();
        assert!(img.width() > 500 && img.height() > 300, "{f}");
    }
    assert!(section.contains("Over `alpha` in 0.01..1") && section.contains("no energy gained"), "{section}");
    let why = section.lines().find(|l| l.starts_with("- `lambert`")).expect("a line for the Lambertian");
    assert!(why.contains("no roughness-like parameter"), "{why}");
    assert!(!out.join("energy-lambert-e_mu.png").exists());
    let gains = &section[section.find("### gain.brdf").expect("the .brdf file's section")..];
    assert!(gains.contains("gains energy") && gains.contains("refused"), "{gains}");
    assert!(section[..section.find("### gain.brdf").unwrap()].contains("no energy gained"));

    // The numbers: the same table from the f64 twin, over the same rows, at ks 0.7.
    let j: serde_json::Value = serde_json::from_slice(&std::fs::read(out.join("explore.json")).unwrap()).unwrap();
    let e = &j["subjects"][0]["energy"];
    assert!(j["subjects"][1]["energy"]["table"].is_null());
    let brdf = shadelab::scene::load_brdf(&ggx).unwrap();
    let (offset, p) = shadelab::lab::explore::energy::subject_param(&brdf).unwrap().unwrap();
    assert_eq!(p.key, "alpha");
    let s = energy::Subject { name: "ggx".into(), brdf, param: Some(p), offset };
    let o = shadelab::lab::explore::energy::options((0.01, 1.0));
    let hidden = indicatif::ProgressBar::hidden();
    let twin = energy::table(None, &s, &o, Precision::F64, &hidden).unwrap();
    let own = energy::table(None, &energy::Subject { param: None, ..s.clone() }, &o, Precision::F64, &hidden).unwrap();
    let close = |got: Vec<f64>, want: Vec<f64>, what: &str| {
        assert_eq!(got.len(), want.len(), "{what}");
        for (g, w) in got.iter().zip(&want) {
            assert!((g - w).abs() <= 1e-4 * w.abs(), "{what}: {g} against the twin's {w}");
        }
    };
    let flat = |t: &energy::Table| t.e.iter().flatten().flat_map(|c| c.to_vec()).collect::<Vec<f64>>();
    close(cells(&e["table"]["e"]), flat(&twin), "E");
    close(cells(&serde_json::json!([e["table"]["e_avg"]])), twin.e_avg.iter().flat_map(|c| c.to_vec()).collect(), "E_avg");
    close(cells(&e["own"]["e"]), flat(&own), "the subject's own E");
    // ks 0.7 scales the white lobe: below 0.7 everywhere, the own row between the table's.
    assert!(e["max"].as_f64().unwrap() < 0.7 && e["value"] == 0.4, "{e}");
}

#[test]
fn a_ggx_sweep_over_alpha_and_multiscatter_makes_one_grid_sheet() {
    let scene = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/energy/ggx.toml");
    let out = scratch_dir("energy-sheet").join("ggx");
    let b = "materials.sphere.brdfs.0";
    let (code, stdout, err) = shadelab(&[
        "sweep",
        scene.to_str().unwrap(),
        "--set",
        &format!("{b}.alpha=0.1..1:10"),
        "--set",
        &format!("{b}.multiscatter=false,true"),
        "-o",
        out.to_str().unwrap(),
        "-q",
    ]);
    assert_eq!(code, 0, "{err}");
    assert!(stdout.contains("20 steps"), "{stdout}");
    // Step k is alpha k / 2, multiscatter k % 2 (the first setting varies slowest): the
    // compensation adds light, and more of it at alpha 1 (single scatter E_avg 0.3) than at
    // 0.1 (E_avg near 0.95).
    let sum =
        |k: usize| image::open(out.join(format!("{k:02}.png"))).unwrap().to_rgb8().pixels().map(|p| p.0[0] as u64).sum::<u64>() as f64;
    let (gain_01, gain_1) = (sum(1) / sum(0), sum(19) / sum(18));
    assert!(gain_01 >= 1.0 && gain_1 > gain_01 + 0.3, "brightness ratios {gain_01} at alpha 0.1, {gain_1} at alpha 1");
    // One sheet: ten columns of 200 px tiles and two rows, beside the row labels.
    let sheet = image::open(out.join("sheet.png")).unwrap();
    assert!(sheet.width() > 10 * 200 && sheet.width() < 10 * 200 + 400, "{}", sheet.width());
    assert!(sheet.height() > 2 * 200 && sheet.height() < 3 * 200, "{}", sheet.height());
}

#[test]
fn energy_reads_a_brdf_file_with_its_settings_as_explore_does() {
    let walter = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/brdf-explorer/walter.brdf");
    let sets = [shadelab::scene::setting::parse("alphaG=0.3").unwrap()];
    let e = energy::load(walter.to_str().unwrap(), &sets, None).unwrap();
    let x = shadelab::lab::explore::load(&walter, &sets).unwrap().pop().unwrap();
    assert_eq!((e.name.as_str(), &e.brdf.values), (x.name.as_str(), &x.brdf.values));
    assert_eq!(e.name, "walter.brdf alphaG=0.3");
    assert_eq!(e.brdf.values[e.offset], 0.3);
    let bad = [shadelab::scene::setting::parse("nope=1").unwrap()];
    let err = energy::load(walter.to_str().unwrap(), &bad, None).unwrap_err().to_string();
    assert!(err.contains("walter.brdf") && err.contains("nope"), "{err}");
}
