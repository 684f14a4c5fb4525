//! `shadelab compare` against the field's tools on the same files: OpenImageIO's idiff
//! (Debian's openimageio-tools; `make test` installs it) for PSNR and failing pixels, NVIDIA's
//! FLIP 1.7 (`flip-evaluator` from PyPI, in a virtual environment made under target/) for
//! LDR-FLIP and HDR-FLIP; and one render's PNG and EXR giving the same figures.
mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

fn scene(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes").join(name).to_str().unwrap().to_string()
}

fn s(p: &Path) -> String {
    p.to_str().unwrap().to_string()
}

fn render(scene: &str, extra: &[&str], png: &Path, exr: &Path) {
    let mut a = vec!["render", scene, "-o", png.to_str().unwrap(), "--exr", exr.to_str().unwrap()];
    a.extend_from_slice(extra);
    let (code, _, err) = shadelab(&a);
    assert_eq!(code, 0, "{err}");
}

fn compare(args: &[&str]) -> serde_json::Value {
    let mut a = vec!["compare", "--json"];
    a.extend_from_slice(args);
    let (code, out, err) = shadelab(&a);
    assert!(code <= 2, "compare {args:?}: {code} {err}");
    serde_json::from_str(out.trim()).unwrap_or_else(|e| panic!("{e}: {out}"))
}

/// idiff's output: (Peak SNR, pixels over the failure threshold).
fn idiff(a: &Path, b: &Path) -> (f64, usize) {
    let out = Command::new("idiff")
        .arg("-v")
        .arg(a)
        .arg(b)
        .output()
        .expect("idiff not found: apt-get install openimageio-tools (`make test` does)");
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    let psnr = text.lines().find_map(|l| l.trim().strip_prefix("Peak SNR = ")).map(|v| v.trim().parse().unwrap());
    let over = text.lines().find_map(|l| l.trim().split_once(" pixels (").map(|(n, _)| n.parse::<usize>().unwrap())).unwrap_or(0);
    (psnr.unwrap_or_else(|| panic!("no Peak SNR in idiff's output: {text}")), over)
}

/// NVIDIA's `flip` from flip-evaluator, installed once into target/flip-venv.
fn flip_tool() -> PathBuf {
    let venv = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("target/flip-venv");
    let flip = venv.join("bin/flip");
    if !flip.is_file() {
        let ok = Command::new("python3").args(["-m", "venv"]).arg(&venv).status().is_ok_and(|s| s.success())
            && Command::new(venv.join("bin/pip")).args(["install", "-q", "flip-evaluator==1.7.*"]).status().is_ok_and(|s| s.success());
        assert!(ok && flip.is_file(), "cannot install NVIDIA's FLIP (python3 -m venv {}; pip install flip-evaluator)", venv.display());
    }
    flip
}

/// NVIDIA's mean FLIP, and for HDR-FLIP its (start, stop, count) exposures.
fn nvidia_flip(reference: &Path, test: &Path, dir: &Path) -> (f64, Option<(f64, f64, usize)>) {
    let out = Command::new(flip_tool()).arg("-r").arg(reference).arg("-t").arg(test).arg("-d").arg(dir).output().unwrap();
    let text = String::from_utf8_lossy(&out.stdout).to_string();
    let field = |key: &str| text.lines().find_map(|l| l.trim().strip_prefix(key).map(|v| v.trim().to_string()));
    let mean = field("Mean:").unwrap_or_else(|| panic!("no mean in flip's output: {text}")).parse().unwrap();
    let bracket = field("Start exposure:").map(|a| {
        (a.parse().unwrap(), field("Stop exposure:").unwrap().parse().unwrap(), field("Number of exposures:").unwrap().parse().unwrap())
    });
    (mean, bracket)
}

fn num(v: &serde_json::Value) -> f64 {
    v.as_f64().unwrap_or_else(|| panic!("not a number: {v}"))
}

/// An 8x4 EXR of the named channels, channel c of pixel i = f(i, c).
fn exr(path: &Path, names: &[&str], f: impl Fn(usize, usize) -> f32) {
    let samples: Vec<f32> = (0..32).flat_map(|i| (0..names.len()).map(move |c| (i, c))).map(|(i, c)| f(i, c)).collect();
    shadelab::imageio::exr::write(path, 8, 4, shadelab::imageio::exr::planar(names, &samples).unwrap(), Default::default()).unwrap();
}

#[test]
fn psnr_and_failing_pixels_agree_with_idiff() {
    let dir = scratch_dir("field-idiff");
    let p = |n: &str| dir.join(n);
    render(&scene("cook-torrance.toml"), &["--precision", "f32"], &p("ct32.png"), &p("ct32.exr"));
    render(&scene("cook-torrance.toml"), &["--precision", "f64"], &p("ct64.png"), &p("ct64.exr"));
    // 1- and 2-channel EXRs (Z; Y A), which idiff compares and compare used to refuse.
    exr(&p("z1.exr"), &["Z"], |i, _| 1.0 + i as f32 / 8.0);
    exr(&p("z2.exr"), &["Z"], |i, _| 1.0 + i as f32 / 8.0 + if i % 3 == 0 { 1e-3 } else { 0.0 });
    exr(&p("ya1.exr"), &["Y", "A"], |i, c| if c == 0 { 0.5 + i as f32 / 64.0 } else { 1.0 });
    exr(&p("ya2.exr"), &["Y", "A"], |i, c| if c == 0 { 0.5 + i as f32 / 64.0 + 2e-4 * (i % 5) as f32 } else { 0.9 });
    // (Not PNGs: idiff compares their encoded values, shadelab their linear ones.)
    for (a, b) in [("ct64.exr", "ct32.exr"), ("z1.exr", "z2.exr"), ("ya1.exr", "ya2.exr")] {
        let (want_psnr, want_over) = idiff(&p(a), &p(b));
        let j = compare(&[&s(&p(a)), &s(&p(b)), "--psnr", "idiff"]);
        let psnr = num(&j["psnr_db"]);
        assert!((psnr - want_psnr).abs() < 0.01, "{a} {b}: shadelab {psnr} dB, idiff {want_psnr} dB");
        assert_eq!(j["failing_pixels"].as_u64(), Some(want_over as u64), "{a} {b}: {j}");
        assert!(j["psnr_definition"].as_str().unwrap().starts_with("idiff's"), "{j}");
    }
    // shadelab's own convention is named, and on an EXR pair with alpha 1 it differs.
    let j = compare(&[&s(&p("ct64.exr")), &s(&p("ct32.exr"))]);
    assert_eq!(j["psnr_definition"], "10 log10(1/MSE): R G B, peak 1", "{j}");
}

#[test]
fn gbuffer_exrs_compare_layer_by_layer() {
    let dir = scratch_dir("field-gbuffer");
    let gb = dir.join("gb.exr");
    let (code, _, err) = shadelab(&["gbuffer", &scene("cook-torrance.toml"), "-o", &s(&gb)]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = shadelab(&["gbuffer", &scene("cook-torrance.toml"), "-o", &s(&dir.join("dump"))]);
    assert_eq!(code, 0, "{err}");
    // Every layer of the G-buffer against itself: pass, as idiff says.
    let j = compare(&[&s(&gb), &s(&gb)]);
    let layers: Vec<&str> = j["layers"].as_array().unwrap().iter().map(|l| l["layer"].as_str().unwrap()).collect();
    assert_eq!(layers, ["N", "P", "RGBA", "Z", "materialId"], "{j}");
    assert_eq!(j["verdict"], "Pass");
    let out = Command::new("idiff").arg(&gb).arg(&gb).output().unwrap();
    assert!(String::from_utf8_lossy(&out.stdout).contains("PASS"));
    // The dump's depth.exr (Z alone) against the G-buffer's Z: the same depths, background +inf
    // on both sides (equal infinities are no error).
    let j = compare(&[&s(&dir.join("dump/depth.exr")), &s(&gb), "--layer", "Z"]);
    assert_eq!((j["verdict"].as_str(), j["mse"].as_f64()), (Some("Pass"), Some(0.0)), "{j}");
    assert!(j["channel_stats"][0]["inf"].as_u64().unwrap() > 0, "{j}");
    // A layer one file lacks: idiff's "cannot read" status, naming the layers there are.
    let (code, _, err) = shadelab(&["compare", &s(&dir.join("dump/depth.exr")), &s(&gb), "--layer", "P"]);
    assert_eq!(code, 4);
    assert!(err.contains("has no layer P (it has Z)"), "{err}");
}

#[test]
fn flip_agrees_with_nvidias_tool() {
    let dir = scratch_dir("field-flip");
    let p = |n: &str| dir.join(n);
    render(&scene("cook-torrance.toml"), &[], &p("ct.png"), &p("ct.exr"));
    render(&scene("phong.toml"), &[], &p("phong.png"), &p("phong.exr"));
    // LDR-FLIP on two sRGB PNGs: NVIDIA's own code on the same bytes.
    let (want, _) = nvidia_flip(&p("ct.png"), &p("phong.png"), &dir);
    let j = compare(&[&s(&p("ct.png")), &s(&p("phong.png"))]);
    assert!(j["flip_definition"].as_str().unwrap().starts_with("LDR-FLIP"), "{j}");
    let got = num(&j["flip_mean"]);
    assert!((got - want).abs() <= 1e-6 + 1e-3 * want, "LDR-FLIP: shadelab {got}, NVIDIA {want}");
    // HDR-FLIP on two EXRs: the same exposure bracket; the mean within 15% (shadelab's
    // exposures are 8-bit, NVIDIA's float).
    let (want, bracket) = nvidia_flip(&p("ct.exr"), &p("phong.exr"), &dir);
    let (start, stop, n) = bracket.expect("HDR-FLIP's exposures");
    let j = compare(&[&s(&p("ct.exr")), &s(&p("phong.exr"))]);
    assert!(j["flip_definition"].as_str().unwrap().starts_with("HDR-FLIP"), "{j}");
    let e = &j["flip_exposures"];
    assert!((num(&e[0]) - start).abs() < 1e-3 && (num(&e[1]) - stop).abs() < 1e-3 && e[2].as_u64() == Some(n as u64), "{e} {bracket:?}");
    let got = num(&j["flip_mean"]);
    assert!((got - want).abs() <= 0.15 * want, "HDR-FLIP: shadelab {got}, NVIDIA {want}");
}

#[test]
fn a_renders_png_and_exr_give_the_same_figures() {
    let dir = scratch_dir("field-formats");
    let p = |n: &str| dir.join(n);
    let ct = scene("cook-torrance.toml");
    render(&ct, &[], &p("srgb.png"), &p("render.exr"));
    render(&ct, &["--linear"], &p("linear.png"), &p("linear.exr"));
    // The sRGB PNG against the EXR: the 8-bit encodings agree (to a level where an f32 value
    // lies on a rounding threshold), and FLIP sees nothing.
    let j = compare(&[&s(&p("srgb.png")), &s(&p("render.exr")), "--flip-kind", "ldr"]);
    assert!(j["decoding"]["reference"].as_str().unwrap().contains("sRGB chunk"), "{j}");
    assert!(j["metrics"]["max_diff_8bit"].as_u64().unwrap() <= 1, "{j}");
    assert!(num(&j["flip_mean"]) < 1e-4, "{j}");
    // The gAMA 1.0 PNG is read as linear: the figures say the same small error (8-bit steps),
    // where reading its bytes as sRGB made PSNR 14 dB and FLIP 0.33.
    let j = compare(&[&s(&p("linear.png")), &s(&p("render.exr")), "--flip-kind", "ldr"]);
    assert!(j["decoding"]["reference"].as_str().unwrap().contains("gAMA 1"), "{j}");
    assert!(num(&j["psnr_db"]) > 40.0 && num(&j["flip_mean"]) < 0.05, "{j}");
    let j2 = compare(&[&s(&p("linear.png")), &s(&p("render.exr")), "--untagged-png", "linear", "--flip-kind", "ldr"]);
    assert_eq!(j["psnr_db"], j2["psnr_db"], "the tag decides, not the flag");
}

#[test]
fn a_16_bit_png_holds_the_render_to_16_bits() {
    let dir = scratch_dir("field-png16");
    let p = |n: &str| dir.join(n);
    let ct = scene("cook-torrance.toml");
    render(&ct, &["--png16"], &p("16.png"), &p("render.exr"));
    render(&ct, &[], &p("8.png"), &p("render8.exr"));
    // The EXR clamped to [0, 1] (what a PNG holds), by OpenImageIO.
    let ok = Command::new("oiiotool").arg(p("render.exr")).args(["--clamp:min=0:max=1", "-o"]).arg(p("clamped.exr")).status();
    assert!(ok.is_ok_and(|s| s.success()), "oiiotool (openimageio-tools)");
    // Half a 16-bit step through the sRGB curve's steepest slope above 0.04 (2.27): 1.7e-5;
    // the 8-bit PNG is 257 times coarser.
    let j = compare(&[&s(&p("16.png")), &s(&p("clamped.exr")), "--layer", "RGBA"]);
    assert!(j["decoding"]["reference"].as_str().unwrap().starts_with("PNG 16-bit RGB, sRGB chunk"), "{j}");
    let max16 = num(&j["metrics"]["overall"]["max_abs"]);
    assert!(max16 < 2e-5, "{max16}");
    let j = compare(&[&s(&p("8.png")), &s(&p("clamped.exr")), "--layer", "RGBA"]);
    let max8 = num(&j["metrics"]["overall"]["max_abs"]);
    assert!(max8 > 50.0 * max16, "8-bit {max8}, 16-bit {max16}");
    // The seed convention keeps the framework's 8-bit PNG.
    if let Some(seed) = seed_dir() {
        let scene = seed.join("scenes/lambert-renderer.toml");
        let (code, _, err) = shadelab(&["render", &s(&scene), "--png16", "-o", &s(&p("seed.png"))]);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains("--png16 applies to the exact convention"), "{err}");
    }
}
