//! `shadelab compare REF TEST` on any two images: two renders of one scene at f32 and f64 pass,
//! two different scenes fail, thresholds warn, and idiff's exit codes (0 pass, 1 warn, 2 fail,
//! 3 size mismatch, 4 unreadable); the metrics in JSON; the error and FLIP maps written.
mod common;
use common::*;
use std::path::{Path, PathBuf};

fn scene(name: &str) -> String {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("assets/scenes").join(name).to_str().unwrap().to_string()
}

fn render(scene: &str, precision: &str, png: &Path, exr: &Path) {
    let (code, _, err) =
        shadelab(&["render", scene, "--precision", precision, "-o", png.to_str().unwrap(), "--exr", exr.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
}

fn compare(args: &[&str]) -> (i32, serde_json::Value, String) {
    let mut a = vec!["compare", "--json"];
    a.extend_from_slice(args);
    let (code, out, err) = shadelab(&a);
    let j = serde_json::from_str(out.trim()).unwrap_or(serde_json::Value::Null);
    (code, j, err)
}

#[test]
fn compare_gives_idiffs_verdicts_and_exit_codes() {
    let dir = scratch_dir("compare");
    let p = |n: &str| dir.join(n);
    render(&scene("cook-torrance.toml"), "f32", &p("ct32.png"), &p("ct32.exr"));
    render(&scene("cook-torrance.toml"), "f64", &p("ct64.png"), &p("ct64.exr"));
    render(&scene("phong.toml"), "f32", &p("phong.png"), &p("phong.exr"));
    let s = |n: &str| p(n).to_str().unwrap().to_string();
    // The same scene at f32 and f64: within idiff's default 1e-6, and FLIP sees nothing.
    let (code, j, err) = compare(&[&s("ct64.exr"), &s("ct32.exr"), "--flip", &s("flip.png"), "--error-map", &s("err.exr")]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(j["verdict"], "Pass");
    let max_abs = j["metrics"]["overall"]["max_abs"].as_f64().unwrap();
    assert!(max_abs > 0.0 && max_abs < 1e-6, "{max_abs}");
    assert!(j["flip_mean"].as_f64().unwrap() < 1e-3 && j["psnr_db"].as_f64().unwrap() > 100.0, "{j}");
    assert!(p("flip.png").is_file() && p("err.exr").is_file());
    // A threshold below the f32 error: fail; the same as a warning only: warn.
    let (code, j, _) = compare(&[&s("ct64.exr"), &s("ct32.exr"), "--fail", "1e-9"]);
    assert_eq!((code, j["verdict"].as_str()), (2, Some("Fail")));
    let (code, j, _) = compare(&[&s("ct64.exr"), &s("ct32.exr"), "--fail", "1", "--warn", "1e-9"]);
    assert_eq!((code, j["verdict"].as_str()), (1, Some("Warn")));
    // Allowed a percentage of failing pixels, it passes.
    let (code, _, _) = compare(&[&s("ct64.exr"), &s("ct32.exr"), "--fail", "1e-9", "--fail-percent", "100"]);
    assert_eq!(code, 0);
    // Two different scenes: fail, with a FLIP error a person would see.
    let (code, j, _) = compare(&[&s("ct64.png"), &s("phong.png")]);
    assert_eq!(code, 2);
    assert!(j["flip_mean"].as_f64().unwrap() > 0.01, "{j}");
    // A size mismatch and an unreadable file.
    let (code, _, err) = compare(&[&s("ct64.png"), &scene("demo.toml")]);
    assert_eq!(code, 4, "{err}");
    render(&scene("two-lights.toml"), "f32", &p("other.png"), &p("other.exr"));
    // (two-lights is 320x240, cook-torrance 500x480.)
    let (code, _, err) = compare(&[&s("ct64.png"), &s("other.png")]);
    assert_eq!(code, 3, "{err}");
    assert!(err.contains("differ in size"), "{err}");
    let (code, _, err) = compare(&[&s("nowhere.png"), &s("ct64.png")]);
    assert_eq!(code, 4);
    assert!(err.contains("nowhere.png"), "{err}");
}

/// An 8x4 R G B EXR of `pixel(i)` for pixel i.
fn exr(path: &Path, pixel: impl Fn(usize) -> [f32; 3]) {
    let samples: Vec<f32> = (0..32).flat_map(&pixel).collect();
    shadelab::imageio::exr::write(path, 8, 4, shadelab::imageio::exr::planar(&["R", "G", "B"], &samples).unwrap(), Default::default())
        .unwrap();
}

#[test]
fn a_nan_or_infinite_channel_fails_its_pixel_and_the_means_say_nan() {
    let dir = scratch_dir("compare-nonfinite");
    let s = |n: &str| dir.join(n).to_str().unwrap().to_string();
    let grey = |i: usize| [0.25 + i as f32 / 64.0, 0.5, 0.75];
    exr(&dir.join("ref.exr"), grey);
    exr(&dir.join("same.exr"), grey);
    // Red all NaN (green and blue exact): the case that passed with "PSNR inf dB".
    exr(&dir.join("red-nan.exr"), |i| [f32::NAN, grey(i)[1], grey(i)[2]]);
    // One pixel's green infinite, the rest exact.
    exr(&dir.join("one-inf.exr"), |i| if i == 5 { [grey(i)[0], f32::INFINITY, grey(i)[2]] } else { grey(i) });
    // The control: identical images pass, and their PSNR is infinite, not NaN.
    let (code, j, err) = compare(&[&s("ref.exr"), &s("same.exr")]);
    assert_eq!((code, j["verdict"].as_str(), j["psnr_db"].as_str()), (0, Some("Pass"), Some("inf")), "{err} {j}");
    assert_eq!(j["mse"].as_f64(), Some(0.0), "{j}");
    for (file, failing) in [("red-nan.exr", 32), ("one-inf.exr", 1)] {
        let (code, j, err) = compare(&[&s("ref.exr"), &s(file)]);
        assert_eq!((code, j["verdict"].as_str()), (2, Some("Fail")), "{file}: {err} {j}");
        assert_eq!(j["failing_pixels"].as_u64(), Some(failing), "{file}: {j}");
        for key in ["mse", "rel_mse", "psnr_db"] {
            assert_eq!(j[key].as_str(), Some("NaN"), "{file}: {key} in {j}");
        }
        // The text form says so too.
        let (_, out, _) = shadelab(&["compare", &s("ref.exr"), &s(file)]);
        assert!(out.contains("PSNR NaN dB"), "{file}: {out}");
    }
    // Even with every pixel allowed to fail (--fail-percent 100) the figures stay NaN.
    let (code, j, _) = compare(&[&s("ref.exr"), &s("red-nan.exr"), "--fail-percent", "100"]);
    assert_eq!((code, j["psnr_db"].as_str()), (0, Some("NaN")), "{j}");
}
