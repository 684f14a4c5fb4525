//! `shadelab bench --energy`: its rows travel through report.json (a --replot rebuilds the same
//! energy section and its plot), and the flags that cannot go together are refused.
mod common;
use common::*;

fn scene(name: &str) -> String {
    format!("{}/assets/scenes/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn the_energy_rows_are_rebuilt_from_the_report_json() {
    let dir = scratch_dir("bench-energy-replot");
    let report = dir.join("report");
    let r = report.to_str().unwrap();
    let args = ["bench", &scene("lambert.toml"), "--sizes", "32x24", "--precision", "f32", "--runs", "1", "--energy", "--report", r, "-q"];
    let (code, _, err) = shadelab(&args);
    assert_eq!(code, 0, "{err}");
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    assert!(md.contains("## Energy tables") && md.contains("12 x 5 x 2 (default)"), "{md}");
    // The four rules, each a row; the reference named.
    for rule in ["| 6 x 5 x 2 |", "| 8 x 5 x 2 |", "| 16 x 5 x 2 |", "order 24 x 5 x 2"] {
        assert!(md.contains(rule), "{rule}: {md}");
    }
    let json: serde_json::Value = serde_json::from_str(&std::fs::read_to_string(report.join("report.json")).unwrap()).unwrap();
    let rows = json["energy"].as_array().unwrap();
    assert_eq!(rows.len(), 4);
    // More nodes, a smaller error against the finer reference (the CPU twin: no f32 rounding).
    let errors: Vec<f64> = rows.iter().map(|r| r["cpu_twin_error"].as_f64().unwrap()).collect();
    assert!(errors.windows(2).all(|w| w[1] < w[0]), "{errors:?}");
    assert!(errors[2] <= 1e-4, "the default rule within the goal: {errors:?}");
    std::fs::remove_file(report.join("report.md")).unwrap();
    std::fs::remove_file(report.join("energy-runtime-vs-error.png")).unwrap();
    let (code, _, err) = shadelab(&["bench", "--replot", r, "-q"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(report.join("report.md")).unwrap(), md, "the same tables from the same numbers");
    assert!(report.join("energy-runtime-vs-error.png").is_file());
}

#[test]
fn energy_flags_that_cannot_go_together_are_refused() {
    for args in [
        vec!["bench", "--energy", "--sampling"],
        vec!["bench", "--energy", "--energy-only"],
        vec!["bench", "--energy", "--fit-only"],
        vec!["bench", "--energy-only", "--switches"],
        vec!["bench", "--energy-only", "--replot", "x"],
    ] {
        let (code, _, err) = shadelab(&args);
        assert_eq!(code, 2, "{args:?}: a usage error");
        assert!(err.contains("cannot be used with"), "{args:?}: {err}");
    }
}
