//! GPU results against the f64 CPU reference on every seed and demo scene, at every precision;
//! point evaluations; a 7680x4320 render split over several dispatches.
mod common;
use common::*;
use glam::DVec3;
use shadelab::compare::compare;
use shadelab::output::Quantize;
use shadelab::pass::shadergen::{PassOptions, Precision};
use shadelab::pipeline::prepare;

/// Bounds this suite holds each precision to (relative error where |ref| >= 1e-3).
fn bound(p: Precision) -> f64 {
    p.pixel_bound()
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
            eprintln!(
                "{name} {}: max rel (|ref|>=1e-3) {:.3e}, max abs {:.3e}",
                prec.name(),
                m.overall.max_rel_significant,
                m.overall.max_abs
            );
            assert_eq!(m.overall.nan + m.overall.inf, 0, "{name} {}: NaN/Inf", prec.name());
            assert!(
                m.overall.max_rel_significant <= bound(prec),
                "{name} {}: {:.3e} > {:e}",
                prec.name(),
                m.overall.max_rel_significant,
                bound(prec)
            );
        }
    }
    finish(&gpu);
}

#[test]
fn point_evaluations_match_the_cpu() {
    let gpu = lavapipe();
    let dir = scratch_dir("eval-brdfs");
    let brdfs = [
        "model = \"lambert\"\nalbedo = [0.7, 0.5, 0.2]",
        "model = \"cook-torrance\"\nalbedo = [0.7, 0.7, 0.7]\nroughness = 0.4\nr0 = 0.2\ndenominator = 1.0",
        "model = \"oren-nayar\"\nalbedo = [0.5, 0.5, 0.0]\nsigma2 = 0.1",
        "model = \"oren-nayar\"\nalbedo = [0.5, 0.5, 0.0]\nsigma2 = 0.3\nphi = \"azimuth\"",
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
    for (k, text) in brdfs.iter().enumerate() {
        let f = dir.join(format!("b{k}.toml"));
        std::fs::write(&f, format!("[brdf]\n{text}\n")).unwrap();
        let b = shadelab::scene::load_brdf(&f).unwrap();
        for prec in [Precision::F32, Precision::F64] {
            let got: Vec<glam::DVec3> = gpu
                .eval_points(&shadelab::pass::shadergen::EvalTarget::Brdf(b.clone()), &samples, prec)
                .unwrap()
                .into_iter()
                .map(|r| r.0)
                .collect();
            for (s, g) in samples.iter().zip(&got) {
                let want = shadelab::models::brdf_radiance(&b, s[0], s[1], s[2]);
                let err = (*g - want).abs().max_element() / want.abs().max_element().max(1e-3);
                assert!(err <= bound(prec) * 10.0, "{text} {}: {g} vs {want} at {s:?}", prec.name());
            }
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
    let p = shadelab::pipeline::prepare_scene(scene).unwrap();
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
    let p = shadelab::pipeline::prepare_scene(shadelab::scene::Scene::load(&path).unwrap().resized(320, 180)).unwrap();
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
        let p = shadelab::pipeline::prepare_scene(scene).unwrap();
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
