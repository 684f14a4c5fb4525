//! The command line as a user meets it: render on both devices, gbuffer, diff, eval, and the
//! messages when no Vulkan driver or no such device exists.
mod common;
use common::*;
use std::process::Command;

fn scene(name: &str) -> String {
    format!("{}/assets/scenes/{name}", env!("CARGO_MANIFEST_DIR"))
}

#[test]
fn render_on_gpu_and_cpu_agree_in_8_bit() {
    let dir = scratch_dir("cli-render");
    let (g, c) = (dir.join("gpu.png"), dir.join("cpu.png"));
    let exr = dir.join("gpu.exr");
    let (code, _, err) = shadelab(&["render", &scene("demo.toml"), "-o", g.to_str().unwrap(), "--exr", exr.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let (code, _, err) = shadelab(&["render", &scene("demo.toml"), "--device", "cpu", "-o", c.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let (a, b) = (image::open(&g).unwrap().to_rgba8(), image::open(&c).unwrap().to_rgba8());
    let (max, _) = image_diff(&a, &b);
    assert!(max <= 1, "{max}");
    let e = image::open(&exr).unwrap().to_rgba32f();
    assert_eq!(e.dimensions(), (1280, 540));
    assert!(e.pixels().any(|p| p.0[3] == 1.0) && e.pixels().any(|p| p.0[3] == 0.0), "alpha is coverage");
}

#[test]
fn gbuffer_command_writes_the_dump() {
    let dir = scratch_dir("cli-gbuffer");
    let (code, out, err) = shadelab(&["gbuffer", &scene("two-lights.toml"), "-o", dir.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    // The status line is a human message: stderr, and gone under --quiet.
    assert!(err.contains("pixels covered") && out.is_empty(), "{out} / {err}");
    let (code, out, err) = shadelab(&["gbuffer", &scene("two-lights.toml"), "-o", dir.to_str().unwrap(), "--quiet"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.is_empty() && err.is_empty(), "{out} / {err}");
    for f in ["position.exr", "normal.exr", "depth.exr", "normal.png", "depth.png", "coverage.png"] {
        assert!(dir.join(f).is_file(), "{f}");
    }
}

#[test]
fn diff_reports_metrics_json_heatmap_and_tolerance() {
    let dir = scratch_dir("cli-diff");
    let heat = dir.join("heat.png");
    let (code, out, err) = shadelab(&["diff", &scene("cook-torrance.toml"), "--json", "--heatmap", heat.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).expect("one JSON object");
    let rel = v["metrics"]["overall"]["max_rel_significant"].as_f64().unwrap();
    assert!(rel > 0.0 && rel <= 1e-5, "{rel}");
    assert_eq!(v["metrics"]["overall"]["nan"], 0);
    let h = image::open(&heat).unwrap();
    assert!(h.height() > 480, "heatmap has a colour bar below the image");
    // f16 misses a 1e-6 tolerance: exit status 2 (idiff's "fail"; errors are 1) and a message.
    let (code, _, err) = shadelab(&["diff", &scene("cook-torrance.toml"), "--precision", "f16", "--tolerance", "1e-6"]);
    assert_eq!(code, 2);
    assert!(err.contains("exceeds the tolerance"), "{err}");
    let (code, out, _) = shadelab(&["diff", &scene("cook-torrance.toml"), "--precision", "f64", "--tolerance", "1e-12"]);
    assert_eq!(code, 0, "{out}");
    assert!(out.contains("max rel") && out.contains("8-bit"), "{out}");
}

#[test]
fn eval_prints_cpu_and_gpu_columns() {
    let dir = scratch_dir("cli-eval");
    let f = dir.join("ct.toml");
    std::fs::write(&f, "[brdf]\nmodel = \"cook-torrance\"\nalbedo = [1, 0, 0]\nroughness = 1\nr0 = 1\n").unwrap();
    // The framework's fact: black for V = N = x, L = y.
    let (code, out, err) = shadelab(&["eval", f.to_str().unwrap(), "--l=0,1,0", "--v=1,0,0", "--n=1,0,0", "--json"]);
    assert_eq!(code, 0, "{err}");
    let v: serde_json::Value = serde_json::from_str(out.trim()).unwrap();
    for k in ["cpu-f64", "gpu-f32", "gpu-f64", "gpu-f16"] {
        assert_eq!(v[k], serde_json::json!([0.0, 0.0, 0.0]), "{k}: {out}");
    }
    let (code, out, _) = shadelab(&["eval", f.to_str().unwrap(), "--l=0.3,-0.2,1", "--v=-0.4,0.1,1", "--n=0,0,1"]);
    assert_eq!(code, 0);
    assert!(out.contains("cpu-f64") && out.contains("gpu-f32") && out.contains("gpu-f64"), "{out}");
}

#[test]
fn unwritable_output_formats_are_refused_before_any_work() {
    let (code, _, err) = shadelab(&["render", &scene("lambert.toml"), "--device", "cpu", "-o", "out.jpg"]);
    assert_eq!(code, 1);
    assert!(err.contains("out.jpg") && err.contains("PNG"), "{err}");
    let (code, _, err) = shadelab(&["render", "no-such-scene.toml", "--device", "cpu", "-o", "x.png"]);
    assert_eq!(code, 1);
    // The cause appears once, not repeated by the error chain.
    assert_eq!(err.matches("No such file").count(), 1, "{err}");
}

#[test]
fn no_vulkan_driver_gives_a_clear_message() {
    let png = scratch_dir("cli-no-driver").join("out.png");
    let out = Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(["render", &scene("lambert.toml"), "-o", png.to_str().unwrap()])
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    eprintln!("{err}");
    assert_eq!(out.status.code(), Some(1));
    assert!(!err.contains("panicked"));
    assert!(err.contains("no Vulkan driver") && err.contains("mesa-vulkan-drivers") && err.contains("--device cpu"), "{err}");
}

#[test]
fn an_unknown_device_lists_the_available_ones() {
    let png = scratch_dir("cli-no-device").join("out.png");
    let (code, _, err) = shadelab(&["render", &scene("lambert.toml"), "-o", png.to_str().unwrap(), "--gpu", "no-such-gpu"]);
    assert_eq!(code, 1);
    assert!(err.contains("no-such-gpu") && err.contains("llvmpipe"), "{err}");
}

#[test]
fn render_of_several_scenes_in_one_process_matches_single_renders() {
    let dir = scratch_dir("cli-render-many");
    let out = dir.join("out");
    let exr = dir.join("exr");
    let scenes = [scene("cook-torrance.toml"), scene("two-lights.toml"), scene("phong.toml")];
    let mut args = vec!["render"];
    args.extend(scenes.iter().map(String::as_str));
    args.extend(["-o", out.to_str().unwrap(), "--exr", exr.to_str().unwrap(), "--timings"]);
    let (code, _, err) = shadelab(&args);
    assert_eq!(code, 0, "{err}");
    assert!(err.contains("3 scenes in"), "a summary line: {err}");
    for name in ["cook-torrance", "two-lights", "phong"] {
        let single = dir.join(format!("{name}.png"));
        let (code, _, err) = shadelab(&["render", &scene(&format!("{name}.toml")), "-o", single.to_str().unwrap()]);
        assert_eq!(code, 0, "{err}");
        let (a, b) = (image::open(out.join(format!("{name}.png"))).unwrap().to_rgba8(), image::open(&single).unwrap().to_rgba8());
        assert_eq!(image_diff(&a, &b), (0, 0), "{name}: one process renders what separate processes do");
        assert!(exr.join(format!("{name}.exr")).is_file(), "{name}.exr");
    }
}

#[test]
fn render_of_several_scenes_refuses_file_outputs_and_clashing_names() {
    let dir = scratch_dir("cli-render-many-bad");
    let two = [scene("cook-torrance.toml"), scene("phong.toml")];
    let (code, _, err) = shadelab(&["render", &two[0], &two[1]]);
    assert_eq!(code, 1);
    assert!(err.contains("-o DIR"), "{err}");
    let png = dir.join("x.png");
    let (code, _, err) = shadelab(&["render", &two[0], &two[1], "-o", png.to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("name directories"), "{err}");
    assert!(!png.exists(), "nothing written");
    let (code, _, err) = shadelab(&["render", &two[0], &two[0], "-o", dir.join("o").to_str().unwrap()]);
    assert_eq!(code, 1);
    assert!(err.contains("would both write"), "{err}");
}

#[test]
fn counts_and_tolerances_are_bounded() {
    for (args, needle) in [
        (vec!["bench", "--runs", "0"], "outside 1..=1000"),
        (vec!["bench", "--runs", "18446744073709551615"], "outside 1..=1000"),
        (vec!["stress", "--samples", "18446744073709551615"], "outside 1..=10000000"),
        (vec!["diff", "x.toml", "--tolerance=nan"], "finite number > 0"),
        (vec!["diff", "x.toml", "--tolerance=-1"], "finite number > 0"),
    ] {
        let (code, _, err) = shadelab(&args);
        assert_eq!(code, 2, "{args:?}: a usage error");
        assert!(err.contains(needle), "{args:?}: {err}");
    }
}

/// A scene of the project at another size, written into `dir` (mesh path made absolute).
fn sized_scene(dir: &std::path::Path, name: &str, w: u32, h: u32) -> std::path::PathBuf {
    let text = std::fs::read_to_string(scene(name)).unwrap();
    let teapot = format!("{}/assets/teapot.obj", env!("CARGO_MANIFEST_DIR"));
    let text = text
        .replace("width = 500", &format!("width = {w}"))
        .replace("height = 480", &format!("height = {h}"))
        .replace("../teapot.obj", &teapot);
    let path = dir.join(name);
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn a_failed_exr_write_replaces_neither_output() {
    let dir = scratch_dir("cli-all-or-nothing");
    let png = dir.join("out.png");
    std::fs::write(&png, b"previous").unwrap();
    let exr = dir.join("missing-dir").join("out.exr");
    for device in ["cpu", "gpu"] {
        let (code, _, err) = shadelab(&[
            "render",
            &scene("cook-torrance.toml"),
            "--device",
            device,
            "-o",
            png.to_str().unwrap(),
            "--exr",
            exr.to_str().unwrap(),
        ]);
        assert_eq!(code, 1, "{err}");
        assert!(err.contains("out.exr"), "{err}");
        assert_eq!(std::fs::read(&png).unwrap(), b"previous", "{device}: the PNG of the failed command must not replace the old one");
        assert!(temporaries(&dir).is_empty(), "{:?}", temporaries(&dir));
    }
}

#[test]
fn temporaries_of_a_killed_run_are_removed_by_the_next() {
    let dir = scratch_dir("cli-stale-temporaries");
    let png = dir.join("out.png");
    // A process id that is not running.
    let dead = (4_000_000u32..).find(|p| !std::path::Path::new(&format!("/proc/{p}")).exists()).unwrap();
    let stale = dir.join(format!("out.png.tmp.{dead}.0"));
    std::fs::write(&stale, b"left by a killed run").unwrap();
    let (code, _, err) = shadelab(&["render", &scene("cook-torrance.toml"), "--device", "cpu", "-o", png.to_str().unwrap()]);
    assert_eq!(code, 0, "{err}");
    assert!(!stale.exists(), "the stale temporary is removed");
    assert!(png.is_file());
}

#[test]
fn sigterm_during_a_render_leaves_the_previous_outputs() {
    let dir = scratch_dir("cli-sigterm");
    let big = sized_scene(&dir, "cook-torrance.toml", 3840, 2160);
    let (png, exr) = (dir.join("out.png"), dir.join("out.exr"));
    std::fs::write(&png, b"previous png").unwrap();
    std::fs::write(&exr, b"previous exr").unwrap();
    let mut child = std::process::Command::new(env!("CARGO_BIN_EXE_shadelab"))
        .args(["render", big.to_str().unwrap(), "--device", "cpu", "-o", png.to_str().unwrap(), "--exr", exr.to_str().unwrap()])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    // Wait until it is writing (a temporary exists), then terminate it.
    let t = std::time::Instant::now();
    while temporaries(&dir).is_empty() && t.elapsed().as_secs() < 30 && child.try_wait().unwrap().is_none() {
        std::thread::sleep(std::time::Duration::from_millis(2));
    }
    assert!(!temporaries(&dir).is_empty(), "the render never started writing");
    std::process::Command::new("kill").args(["-TERM", &child.id().to_string()]).status().unwrap();
    let out = child.wait_with_output().unwrap();
    match out.status.code() {
        Some(130) => {
            assert_eq!(std::fs::read(&png).unwrap(), b"previous png");
            assert_eq!(std::fs::read(&exr).unwrap(), b"previous exr");
        }
        // It finished (both files renamed) before the signal landed: nothing to check there.
        Some(0) => {}
        other => panic!("exit {other:?}: {}", String::from_utf8_lossy(&out.stderr)),
    }
    assert!(temporaries(&dir).is_empty(), "left behind: {:?}", temporaries(&dir));
}

#[test]
fn out_of_memory_is_an_error_that_names_the_allocation() {
    // A 16384x16384 G-buffer dump needs a 4 GiB position frame: under a 1.5 GB address-space
    // limit that is a message and exit status 1, not an abort, and no directory is left.
    let dir = scratch_dir("cli-oom");
    let big = sized_scene(&dir, "cook-torrance.toml", 16384, 16384);
    let out = dir.join("dump");
    let cmd = format!("ulimit -v 1500000; exec '{}' gbuffer '{}' -o '{}'", env!("CARGO_BIN_EXE_shadelab"), big.display(), out.display());
    let o = std::process::Command::new("sh").args(["-c", &cmd]).output().unwrap();
    let err = String::from_utf8_lossy(&o.stderr);
    assert_eq!(o.status.code(), Some(1), "{err}");
    assert!(err.contains("not enough memory: ") && err.contains(" GB needed for ") && err.contains("16384x16384"), "{err}");
    assert!(!out.exists(), "the directory the failed dump created is removed");
}

/// The text of `file` (relative to the crate) between `<!-- NAME:begin -->` and `<!-- NAME:end -->`.
fn between_markers(file: &str, name: &str) -> String {
    let text = std::fs::read_to_string(std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join(file)).unwrap();
    let (begin, end) = (format!("<!-- {name}:begin -->\n"), format!("<!-- {name}:end -->"));
    text.split(begin.as_str())
        .nth(1)
        .and_then(|r| r.split(end.as_str()).next())
        .unwrap_or_else(|| panic!("{file} has no {name} block"))
        .to_string()
}

/// docs/models.md's model, key and guard tables are what the registry declares today, and
/// the README's model list is their first table.
#[test]
fn readme_model_tables_are_the_registrys() {
    let (code, out, err) = shadelab(&["models", "--markdown"]);
    assert_eq!(code, 0, "{err}");
    let block = between_markers("docs/models.md", "models");
    assert_eq!(block, out, "docs/models.md's model tables are stale: paste `shadelab models --markdown` between the markers");
    for m in shadelab::models::MODELS {
        assert!(out.contains(m.summary), "{} missing", m.id);
    }
    let first = out.split("\n\n").next().unwrap();
    assert_eq!(
        between_markers("README.md", "model-list").trim_end(),
        first.trim_end(),
        "README's model list is stale: paste the first table of `shadelab models --markdown` between its markers"
    );
}

/// The README's example scene is the asset it names, byte for byte.
#[test]
fn readme_example_scene_is_the_asset() {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let readme = std::fs::read_to_string(root.join("README.md")).unwrap();
    let scene = std::fs::read_to_string(root.join("assets/scenes/cook-torrance.toml")).unwrap();
    assert!(readme.contains(&format!("```toml\n{scene}```")), "README's example scene differs from assets/scenes/cook-torrance.toml");
}

#[test]
fn completions_and_man_page_are_generated() {
    let (code, out, err) = shadelab(&["completions", "bash"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains("_shadelab()") && out.contains("compare"), "a bash completion naming the subcommands");
    let (code, out, err) = shadelab(&["man"]);
    assert_eq!(code, 0, "{err}");
    assert!(out.contains(".TH shadelab 1") && out.contains("render"), "a roff man page");
    let (code, _, _) = shadelab(&["completions", "tcsh"]);
    assert_eq!(code, 2, "an unknown shell is a usage error");
}

#[test]
fn a_bench_report_is_rebuilt_from_its_json() {
    let dir = scratch_dir("cli-bench-replot");
    let report = dir.join("report");
    let r = report.to_str().unwrap();
    let (code, _, err) =
        shadelab(&["bench", &scene("lambert.toml"), "--sizes", "64x48", "--precision", "f32", "--runs", "1", "--report", r, "-q"]);
    assert_eq!(code, 0, "{err}");
    let md = std::fs::read_to_string(report.join("report.md")).unwrap();
    std::fs::remove_file(report.join("report.md")).unwrap();
    std::fs::remove_file(report.join("runtime-vs-error.png")).unwrap();
    let (code, _, err) = shadelab(&["bench", "--replot", r, "-q"]);
    assert_eq!(code, 0, "{err}");
    assert_eq!(std::fs::read_to_string(report.join("report.md")).unwrap(), md, "the same tables from the same numbers");
    assert!(report.join("runtime-vs-error.png").is_file() && report.join("report.html").is_file());
    // Without its JSON there is nothing to rebuild from: an error naming the file.
    std::fs::remove_file(report.join("report.json")).unwrap();
    let (code, _, err) = shadelab(&["bench", "--replot", r]);
    assert_ne!(code, 0);
    assert!(err.contains("report.json"), "{err}");
}
