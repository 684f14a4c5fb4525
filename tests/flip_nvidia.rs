//! `shadelab compare`'s FLIP (the nv-flip crate) against NVIDIA's own implementation (the
//! `flip-evaluator` package from PyPI, 1.7) on a fixed pair of images: the docs claim they
//! agree to four digits. The package goes into a virtual environment under target/ that the
//! test creates; where pip cannot get it the test fails with pip's message (CI has PyPI).
mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

/// The venv's python, with flip_evaluator importable (installed on first use).
fn nvidia_flip_python() -> PathBuf {
    let venv = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("flip-venv");
    let python = venv.join("bin/python");
    let importable = |py: &Path| Command::new(py).args(["-c", "import flip_evaluator, numpy"]).output().is_ok_and(|o| o.status.success());
    if importable(&python) {
        return python;
    }
    let out = Command::new("python3").args(["-m", "venv"]).arg(&venv).output().expect("python3 (needed for NVIDIA's FLIP)");
    assert!(out.status.success(), "python3 -m venv {}: {}", venv.display(), String::from_utf8_lossy(&out.stderr));
    let out = Command::new(&python).args(["-m", "pip", "install", "-q", "flip-evaluator==1.7", "numpy"]).output().unwrap();
    assert!(
        out.status.success() && importable(&python),
        "pip could not install flip-evaluator (NVIDIA's FLIP) into {}: {}{}",
        venv.display(),
        String::from_utf8_lossy(&out.stdout),
        String::from_utf8_lossy(&out.stderr)
    );
    python
}

/// A fixed 96x64 test pattern (gradients and a checkerboard), and the same with a shifted
/// blob and a colour cast: differences FLIP weighs by colour and by edge.
fn pattern(perturbed: bool) -> image::RgbImage {
    image::RgbImage::from_fn(96, 64, |x, y| {
        let (fx, fy) = (x as f32 / 95.0, y as f32 / 63.0);
        let check = ((x / 8 + y / 8) % 2) as f32;
        let mut c = [fx, fy, 0.3 + 0.4 * check];
        if perturbed {
            let (dx, dy) = (x as f32 - 50.0, y as f32 - 30.0);
            let blob = (-(dx * dx + dy * dy) / 120.0).exp();
            c = [c[0] * 0.9 + 0.3 * blob, c[1], (c[2] + 0.05).min(1.0)];
        }
        image::Rgb(c.map(|v| (v.clamp(0.0, 1.0) * 255.0).round() as u8))
    })
}

#[test]
fn compare_flip_agrees_with_nvidias_flip_to_four_digits() {
    let dir = scratch_dir("flip-nvidia");
    let (a, b) = (dir.join("ref.png"), dir.join("test.png"));
    pattern(false).save(&a).unwrap();
    pattern(true).save(&b).unwrap();
    let (code, out, err) = shadelab(&["compare", a.to_str().unwrap(), b.to_str().unwrap(), "--json"]);
    assert!(code == 2, "two different images fail: {code} {err}");
    let j: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    let ours = j["flip_mean"].as_f64().unwrap();
    let script = "import sys, flip_evaluator as f\nprint(repr(float(f.evaluate(sys.argv[1], sys.argv[2], 'LDR')[1])))";
    let out = Command::new(nvidia_flip_python()).args(["-c", script]).arg(&a).arg(&b).output().unwrap();
    assert!(out.status.success(), "flip_evaluator: {}", String::from_utf8_lossy(&out.stderr));
    let nvidia: f64 = String::from_utf8_lossy(&out.stdout).trim().parse().unwrap();
    eprintln!("FLIP: shadelab {ours:.6}, NVIDIA {nvidia:.6}");
    assert!(nvidia > 0.01, "the pair must differ visibly: {nvidia}");
    // Four digits: equal when both are rounded to 4 decimals (within half a unit of the 4th).
    assert!((ours - nvidia).abs() < 5e-5, "shadelab {ours} against NVIDIA {nvidia}");
}
