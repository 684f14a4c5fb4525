//! GPU results against the f64 CPU reference on every seed and demo scene, at every precision;
//! point evaluations; a 7680x4320 render split over several dispatches.
mod common;
use common::*;
use glam::DVec3;
use shadelab::imageio::radiance::Quantize;
use shadelab::lab::compare::compare;
use shadelab::pass::shadergen::{PassOptions, Precision};
use shadelab::scene::pipeline::prepare;

/// Bounds this suite holds each precision to (relative error where |ref| >= 1e-3).
fn bound(p: Precision) -> f64 {
    p.pixel_bound()
}

/// Each scene's bound at each precision (max relative error where |ref| >= 1e-3): 10x what
/// lavapipe (Mesa 25) measured, in the comment, and never above the project's pixel bound.
/// The scenes differ by orders of magnitude (f16: the seed scenes' formulas against the
/// principled BRDFs'), so one bound per precision would let most of them get 100x worse.
fn scene_bound(name: &str, p: Precision) -> f64 {
    // (f16, f32, f64) measured: the bound is 10x, capped at the pixel bound (marked "cap").
    let (f16, f32, f64): (f64, f64, f64) = match name {
        "seed-framework/lambert-renderer.toml" => (5.9e-6, 5.9e-6, 1e-15), // 5.88e-7, 5.88e-7, 0
        "seed-framework/phong-reflectance-model.toml" => (2.6e-2, 6.3e-6, 2.3e-15), // 2.62e-3, 6.25e-7, 2.24e-16
        "seed-framework/reflectance-lambert.toml" => (5.4e-6, 5.4e-6, 1e-15), // 5.31e-7, 5.31e-7, 0
        "seed-framework/reflectance-lambert-multiple-lights.toml" => (5.1e-6, 5.1e-6, 1e-15), // 5.08e-7, 5.08e-7, 0
        "seed-framework/cook-torrance-lambert.toml" => (6.8e-3, 5.4e-6, 6.8e-15), // 6.79e-4, 5.31e-7, 6.75e-16
        "seed-framework/oren-nayar.toml" => (2.2e-2, 5.9e-6, 5.1e-15),     // 2.19e-3, 5.86e-7, 5.01e-16
        "assets/cook-torrance.toml" => (7.7e-3, 6.6e-6, 5.3e-15),          // 7.70e-4, 6.51e-7, 5.30e-16
        "assets/demo.toml" => (5e-2, 1e-5, 1.6e-14),                       // 2.62e-2 cap, 6.56e-6 cap, 1.56e-15
        "assets/heavy.toml" => (7.6e-3, 3.4e-6, 6.9e-15),                  // 7.58e-4, 3.30e-7, 6.80e-16
        "assets/lambert.toml" => (6.6e-6, 6.6e-6, 1e-15),                  // 6.51e-7, 6.51e-7, 0
        "assets/oren-nayar.toml" => (1.6e-2, 6.4e-6, 6.7e-15),             // 1.52e-3, 6.31e-7, 6.64e-16
        "assets/phong.toml" => (5e-2, 1e-5, 4.9e-15),                      // 1.70e-2 cap, 4.55e-6 cap, 4.84e-16
        "assets/principled.toml" => (5e-2, 1e-5, 4.4e-15),                 // 4.28e-2 cap, 5.38e-6 cap, 4.38e-16
        "assets/two-lights.toml" => (8.8e-3, 5.1e-6, 5.6e-15),             // 8.73e-4, 5.10e-7, 5.51e-16
        other => panic!("no measured bound for scene {other}: measure it and add it here"),
    };
    let b = match p {
        Precision::F16 => f16,
        Precision::F32 => f32,
        Precision::F64 => f64,
    };
    b.min(p.pixel_bound())
}

#[test]
fn every_scene_at_every_precision_is_within_its_bound() {
    let gpu = lavapipe();
    for path in all_scenes() {
        let p = prepare(&path).unwrap();
        let reference = shadelab::cpu::render(&p.scene, &p.gbuffer);
        for prec in Precision::ALL {
            if !gpu.supports(prec) {
                eprintln!("{}: {} not supported, skipped", path.display(), prec.name());
                continue;
            }
            let (got, _) = gpu.render(&p.scene, &p.gbuffer, prec).unwrap();
            let m = compare(&got, &reference, &p.gbuffer, Quantize::Floor);
            let name = path.file_name().unwrap().to_string_lossy();
            // "seed-framework/NAME" or "assets/NAME" (two folders hold an oren-nayar.toml).
            let key = format!("{}/{name}", path.parent().and_then(|d| d.parent()).and_then(|d| d.file_name()).unwrap().to_string_lossy());
            eprintln!(
                "{name} {}: max rel (|ref|>=1e-3) {:.3e}, max abs {:.3e}",
                prec.name(),
                m.overall.max_rel_significant,
                m.overall.max_abs
            );
            assert_eq!(m.overall.nan + m.overall.inf, 0, "{name} {}: NaN/Inf", prec.name());
            let b = scene_bound(&key, prec);
            assert!(m.overall.max_rel_significant <= b, "{name} {}: {:.3e} > {b:e}", prec.name(), m.overall.max_rel_significant);
        }
    }
    finish(&gpu);
}

// Point-evaluation bounds (f32, f64, f64 against the source formula), 10x the value lavapipe
// (Mesa 25) measured, in the comment; "0" measured: a few ulps allowed. All were 1e-4 (f32)
// and 1e-11 (f64) before, ten times the pixel bound.
// (The third is unused where the model has no formula: 0.)
const LAMBERT: (f64, f64, f64) = (1.7e-7, 1e-15, 0.0); // 1.70e-8, 0
const CT: (f64, f64, f64) = (1.5e-5, 3.3e-14, 0.0); // 1.45e-6, 3.25e-15
const ON: (f64, f64, f64) = (1.6e-6, 1e-15, 0.0); // 1.58e-7, 0
const ONA: (f64, f64, f64) = (1.3e-6, 2.2e-15, 0.0); // 1.28e-7, 2.11e-16
const GGX: (f64, f64, f64) = (2.8e-6, 2.6e-15, 3.7e-14); // 2.73e-7, 2.57e-16, 3.70e-15
const DISNEY: (f64, f64, f64) = (4e-6, 1e-15, 1.7e-14); // 3.91e-7, 0, 1.61e-15
const DISNEY_SET: (f64, f64, f64) = (4.2e-6, 2.2e-15, 1.8e-14); // 4.13e-7, 2.14e-16, 1.76e-15

/// Point evaluations of one BRDF per model on the device against the CPU twin and, for the
/// models with a source formula (ggx, disney), against that formula too: the twin and the
/// shader share the host-side derived terms, the formula does not. Error: max channel
/// |got - want| / max(|want|, 1e-3). Bounds: (f32, f64), 10x the measured value beside each.
#[test]
fn point_evaluations_match_the_cpu() {
    let gpu = lavapipe();
    let dir = scratch_dir("eval-brdfs");
    let brdfs: [(&str, (f64, f64, f64)); 7] = [
        ("model = \"lambert\"\nalbedo = [0.7, 0.5, 0.2]", LAMBERT),
        ("model = \"cook-torrance\"\nalbedo = [0.7, 0.7, 0.7]\nroughness = 0.4\nr0 = 0.2\ndenominator = 1.0", CT),
        ("model = \"oren-nayar\"\nalbedo = [0.5, 0.5, 0.0]\nsigma2 = 0.1", ON),
        ("model = \"oren-nayar\"\nalbedo = [0.5, 0.5, 0.0]\nsigma2 = 0.3\nphi = \"azimuth\"", ONA),
        ("model = \"ggx\"\nkd = 0.3\nks = 0.5\nalpha = 0.3\nior = 1.5\nfresnel = true", GGX),
        ("model = \"disney\"", DISNEY),
        (
            "model = \"disney\"\nbase_color = [0.6, 0.3, 0.1]\nmetallic = 0.3\nsubsurface = 0.5\nspecular = 0.7\nroughness = 0.3\nspecular_tint = 0.4\nanisotropic = 0.6\nsheen = 0.5\nsheen_tint = 0.3\nclearcoat = 0.6\nclearcoat_gloss = 0.4",
            DISNEY_SET,
        ),
    ];
    let dirs = |a: f64, b: f64| DVec3::new(a.sin() * b.cos(), a.sin() * b.sin(), a.cos());
    let samples: Vec<[DVec3; 3]> = (0..500)
        .map(|i| {
            let f = i as f64;
            // Unit vectors (the models' inputs are directions: `eval` normalizes its own) near
            // f32-representable ones, so that f32 rounding moves them by an ulp only.
            let r = |d: DVec3| d.as_vec3().as_dvec3().normalize();
            [r(dirs(0.003 * f % 1.5, f)), r(dirs(0.0029 * f % 1.5, 2.0 * f)), r(DVec3::Z)]
        })
        .collect();
    let err = |g: DVec3, want: DVec3| (g - want).abs().max_element() / want.abs().max_element().max(1e-3);
    for (k, &(text, (b32, b64, b64_formula))) in brdfs.iter().enumerate() {
        let f = dir.join(format!("b{k}.toml"));
        std::fs::write(&f, format!("[brdf]\n{text}\n")).unwrap();
        let b = shadelab::scene::load_brdf(&f).unwrap();
        let formula = b.model.reference.as_ref().map(|r| r.formula);
        if let Some(formula) = formula {
            let worst = samples
                .iter()
                .map(|s| {
                    let (x, y) = shadelab::models::tangent_frame(s[2]);
                    err(shadelab::models::brdf_radiance(&b, s[0], s[1], s[2]), formula(&b.values, &[s[1], s[0], s[2], x, y]))
                })
                .fold(0.0, f64::max);
            eprintln!("{text}: cpu-f64 against the formula {worst:.2e}");
            assert!(worst <= b64_formula, "{text}: cpu-f64 against the formula {worst:.3e} > {b64_formula:e}");
        }
        for (prec, bound, formula_bound) in [(Precision::F32, b32, b32), (Precision::F64, b64, b64_formula)] {
            let got: Vec<glam::DVec3> = gpu
                .eval_points(&shadelab::pass::shadergen::EvalTarget::Brdf(b.clone()), &samples, prec)
                .unwrap()
                .into_iter()
                .map(|r| r.0)
                .collect();
            let (mut vs_cpu, mut vs_formula) = (0.0f64, 0.0f64);
            for (s, g) in samples.iter().zip(&got) {
                vs_cpu = vs_cpu.max(err(*g, shadelab::models::brdf_radiance(&b, s[0], s[1], s[2])));
                if let Some(formula) = formula {
                    let (x, y) = shadelab::models::tangent_frame(s[2]);
                    vs_formula = vs_formula.max(err(*g, formula(&b.values, &[s[1], s[0], s[2], x, y])));
                }
            }
            eprintln!("{text} {}: against the cpu {vs_cpu:.2e}, the formula {vs_formula:.2e}", prec.name());
            assert!(vs_cpu <= bound, "{text} {}: against the cpu {vs_cpu:.3e} > {bound:e}", prec.name());
            assert!(vs_formula <= formula_bound, "{text} {}: against the formula {vs_formula:.3e} > {formula_bound:e}", prec.name());
        }
    }
    finish(&gpu);
}

#[test]
fn an_8k_render_is_split_over_dispatches_and_matches_the_cpu() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/demo.toml");
    let mut scene = shadelab::scene::Scene::load(&path).unwrap();
    // Same view at 7680x4320: focal length and principal point scale with the image.
    let k = 7680.0 / scene.width as f64;
    scene.camera.focal = scene.camera.focal.map(|f| f * k);
    scene.camera.principal = [3840.0, 2160.0];
    scene.width = 7680;
    scene.height = 4320;
    let p = shadelab::scene::pipeline::prepare_scene(scene).unwrap();
    let gpu = lavapipe();
    let (got, timing) = gpu.render(&p.scene, &p.gbuffer, Precision::F32).unwrap();
    let covered_bytes = p.gbuffer.covered_count() * 32;
    eprintln!("8K: {} covered pixels ({} MiB of texels), {} chunks", p.gbuffer.covered_count(), covered_bytes >> 20, timing.chunks);
    assert!(covered_bytes as u64 > gpu.ctx.info().max_storage_buffer_range, "the test must exceed one storage range");
    assert!(timing.chunks >= 2);
    let reference = shadelab::cpu::render(&p.scene, &p.gbuffer);
    let m = compare(&got, &reference, &p.gbuffer, Quantize::Round);
    assert_eq!(m.overall.nan + m.overall.inf, 0);
    assert!(m.overall.max_rel_significant <= 1e-5, "{:.3e}", m.overall.max_rel_significant);
    assert_eq!(m.max_diff_8bit.min(1), m.max_diff_8bit, "8-bit differences of at most 1 level");
    finish(&gpu);
}

/// An asset scene at 320x180 shaded by the default pass and by a pass with `copied`
/// options: asserts the second reads no texels in place and shades the same values; returns
/// whether the default pass read them in place, its chunk count and the device.
fn in_place_against_copies(scene: &str, copied: PassOptions) -> (bool, usize, shadelab::vk::DeviceInfo) {
    let gpu = lavapipe();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes").join(scene);
    let p = shadelab::scene::pipeline::prepare_scene(shadelab::scene::Scene::load(&path).unwrap().resized(320, 180)).unwrap();
    let shade = |o: &PassOptions| {
        let mut pass = gpu.prepare_with(&p.scene, &p.gbuffer, Precision::F32, o).unwrap();
        pass.dispatch().unwrap();
        (pass.readback(&p.gbuffer).unwrap().values, pass.timing.input_in_place, pass.timing.chunks)
    };
    let (in_place, was_in_place, chunks) = shade(&PassOptions::default());
    let (copy, copy_in_place, _) = shade(&copied);
    assert!(!copy_in_place);
    assert_eq!(copy, in_place);
    let info = gpu.ctx.info().clone();
    finish(&gpu);
    (was_in_place, chunks, info)
}

/// Where the device imports host memory, the pass reads the G-buffer in place instead of a
/// copy, and shades exactly what a pass over copied texels (compaction off) shades.
#[test]
fn the_gbuffer_is_read_in_place_where_the_device_imports_host_memory() {
    let (in_place, _, info) = in_place_against_copies("heavy.toml", PassOptions { compact: false, ..Default::default() });
    assert_eq!(in_place, info.host_import_alignment > 0);
}

/// A scene of several materials, through device addresses: each material's bin is a list of
/// indices into the G-buffer read in place, and shades exactly what binned copies of the
/// texels (storage bindings) shade.
#[test]
fn material_bins_index_the_gbuffer_in_place_where_device_addresses_are_fast() {
    let (in_place, chunks, info) = in_place_against_copies("demo.toml", PassOptions { device_addresses: false, ..Default::default() });
    assert!(chunks >= 4, "one bin per material");
    assert_eq!(in_place, info.fast_device_addresses() && info.host_import_alignment > 0);
}

/// Pipelines compiled once for a scene (after a warm-up dispatch) shade G-buffers of other
/// sizes exactly as a pass prepared from scratch does.
#[test]
fn compiled_scene_pipelines_serve_several_gbuffers() {
    let gpu = lavapipe();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/heavy.toml");
    let base = shadelab::scene::Scene::load(&path).unwrap();
    let sp = gpu.compile_scene(&base, Precision::F32, &Default::default()).unwrap();
    gpu.warm_up(&sp).unwrap();
    for (w, h) in [(320, 180), (640, 360)] {
        let scene = base.resized(w, h);
        let p = shadelab::scene::pipeline::prepare_scene(scene).unwrap();
        let mut pass = gpu.upload(&sp, &p.scene, &p.gbuffer).unwrap();
        pass.dispatch().unwrap();
        let reused = pass.readback(&p.gbuffer).unwrap();
        let (fresh, _) = gpu.render(&p.scene, &p.gbuffer, Precision::F32).unwrap();
        assert_eq!(reused.values, fresh.values, "{w}x{h}");
        let reference = shadelab::cpu::render(&p.scene, &p.gbuffer);
        let m = compare(&reused, &reference, &p.gbuffer, Quantize::Round);
        assert!(m.overall.max_rel_significant <= bound(Precision::F32), "{w}x{h}: {:.3e}", m.overall.max_rel_significant);
    }
    finish(&gpu);
}
