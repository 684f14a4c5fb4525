//! Every skip switch and math variant renders the same image as the default pass, within the
//! error the variant is documented to cost: switches change speed, not results.
mod common;
use common::*;
use shadelab::imageio::radiance::Quantize;
use shadelab::lab::compare::compare;
use shadelab::pass::shadergen::{MathVariant, Precision};
use shadelab::scene::pipeline::prepare;

#[test]
fn every_variant_matches_the_reference_within_its_cost() {
    let gpu = lavapipe();
    let mut scenes = vec![std::path::PathBuf::from(concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/demo.toml"))];
    if let Some(d) = seed_dir() {
        scenes.push(d.join("scenes/cook-torrance-lambert.toml"));
    }
    for path in scenes {
        let p = prepare(&path).unwrap();
        let reference = shadelab::cpu::render(&p.scene, &p.gbuffer);
        let (baseline, _) = gpu.render(&p.scene, &p.gbuffer, Precision::F32).unwrap();
        for (label, o) in shadelab::lab::bench::switch_variants() {
            let (got, t) = gpu.render_with(&p.scene, &p.gbuffer, Precision::F32, &o).unwrap();
            let m = compare(&got, &reference, &p.gbuffer, Quantize::Floor);
            // Against the default pass too: a switch may only move the image by rounding.
            let b = compare(&got, &baseline, &p.gbuffer, Quantize::Floor);
            let seed = p.scene.convention == shadelab::scene::Convention::Seed;
            let limit = if o.packed {
                // Octahedral normals lose the raw normal's length (the seed <L,N> weight).
                if seed {
                    0.3
                } else {
                    Precision::F16.pixel_bound()
                }
            } else if !matches!(o.math, MathVariant::Accurate | MathVariant::ErrorFree) {
                1e-4
            } else {
                Precision::F32.pixel_bound()
            };
            eprintln!("{} {label}: {:.3e} ({} invocations)", path.display(), m.overall.max_rel_significant, t.invocations);
            assert_eq!(m.overall.nan + m.overall.inf, 0);
            assert!(m.overall.max_rel_significant <= limit, "{label}: {:.3e} > {limit:e}", m.overall.max_rel_significant);
            assert!(
                b.overall.max_rel_significant <= 2.0 * limit,
                "{label} against the default pass: {:.3e}",
                b.overall.max_rel_significant
            );
            // Where the texels travel changes no bit: device addresses (the default where the
            // driver gathers them) against storage bindings.
            if !o.device_addresses {
                assert_eq!(b.overall.max_abs, 0.0, "{label}: the bindings path moved the image");
            }
            let all = p.gbuffer.pixel_count();
            if o.compact {
                assert_eq!(t.invocations, p.gbuffer.covered_count(), "{label}");
            } else {
                assert_eq!(t.invocations, all, "{label}");
            }
        }
    }
    finish(&gpu);
}

/// Scenes too large for per-scene code fall back (many materials: one pipeline with a switch;
/// many BRDF terms: the generic shader) and still render what the reference does.
#[test]
fn large_scenes_fall_back_to_bounded_build_cost() {
    use shadelab::pass::shadergen::{bounded_cost, PassOptions, MAX_MATERIAL_PIPELINES, MAX_SPECIALISED_TERMS};
    let gpu = lavapipe();
    let dir = scratch_dir("large-scenes");
    let teapot = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/teapot.obj");
    let head = "convention = \"exact\"\n[image]\nwidth = 160\nheight = 120\n[camera]\neye = [0.0, 2.0, 9.0]\ntarget = [0.0, 0.0, 0.0]\nup = [0.0, 1.0, 0.0]\n[[lights]]\nposition = [-3.0, 4.0, 5.0]\ncolor = [0.9, 0.85, 0.8]\n";
    // 24 materials, one object each (side by side); and one material of 100 BRDF terms.
    let mut many_materials = head.to_string();
    for m in 0..24 {
        let x = (m % 6) as f64 * 2.5 - 6.25;
        let y = (m / 6) as f64 * 2.0 - 3.0;
        many_materials += &format!("[[objects]]\nmesh = \"{teapot}\"\nmaterial = \"m{m}\"\nscale = 0.5\ntranslate = [{x}, {y}, 0.0]\n[materials.m{m}]\nshading = \"lambert\"\nalbedo = {}\n", 0.2 + 0.03 * m as f64);
    }
    let mut many_terms = format!("{head}[[objects]]\nmesh = \"{teapot}\"\nmaterial = \"m\"\n[materials.m]\nshading = \"brdf\"\n");
    for k in 0..100 {
        many_terms += &format!(
            "[[materials.m.brdfs]]\nmodel = \"cook-torrance\"\nalbedo = [0.005, 0.005, 0.005]\nroughness = {}\nr0 = 0.2\n",
            0.1 + 0.005 * k as f64
        );
    }
    for (name, text) in [("materials.toml", many_materials), ("terms.toml", many_terms)] {
        let path = dir.join(name);
        std::fs::write(&path, text).unwrap();
        let p = prepare(&path).unwrap();
        let o = bounded_cost(&p.scene, PassOptions::default());
        assert!(!(o.specialize && o.material_pipelines), "{name}: {o:?}");
        let t = std::time::Instant::now();
        let (got, timing) = gpu.render(&p.scene, &p.gbuffer, Precision::F32).unwrap();
        let reference = shadelab::cpu::render(&p.scene, &p.gbuffer);
        let m = compare(&got, &reference, &p.gbuffer, Quantize::Round);
        eprintln!(
            "{name}: {:.0} ms, compile {:.0} ms, pipeline {:.0} ms, max rel {:.2e}",
            t.elapsed().as_secs_f64() * 1e3,
            timing.compile_ms,
            timing.pipeline_ms,
            m.overall.max_rel_significant
        );
        assert!(p.gbuffer.covered_count() > 1000, "{name}: something is drawn");
        assert!(m.overall.max_rel_significant <= 1e-5, "{name}: {:.3e}", m.overall.max_rel_significant);
    }
    const { assert!(MAX_MATERIAL_PIPELINES < 24 && MAX_SPECIALISED_TERMS < 100) };
    finish(&gpu);
}

/// With compaction off every pixel gets an invocation: the background ones must write zero
/// radiance, and the covered ones what the compacted pass computes.
#[test]
fn without_compaction_the_background_is_written_black() {
    use shadelab::pass::shadergen::PassOptions;
    let gpu = lavapipe();
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("assets/scenes/cook-torrance.toml");
    let p = prepare(&path).unwrap();
    let o = PassOptions { compact: false, ..PassOptions::default() };
    let mut pass = gpu.prepare_with(&p.scene, &p.gbuffer, Precision::F32, &o).unwrap();
    pass.dispatch().unwrap();
    let raw = pass.raw_outputs().unwrap();
    assert_eq!(raw.len(), p.gbuffer.pixel_count());
    let (compacted, _) = gpu.render(&p.scene, &p.gbuffer, Precision::F32).unwrap();
    let dense = compacted.dense();
    let covered: std::collections::HashSet<u32> = p.gbuffer.index.iter().copied().collect();
    let mut background = 0;
    for (i, v) in raw.iter().enumerate() {
        if covered.contains(&(i as u32)) {
            assert!((*v - dense[i]).abs().max_element() <= 1e-6 * dense[i].abs().max_element().max(1e-3), "pixel {i}: {v} vs {}", dense[i]);
        } else {
            assert_eq!(*v, glam::DVec3::ZERO, "background pixel {i}");
            background += 1;
        }
    }
    assert!(background > 1000, "{background}");
    drop(pass);
    finish(&gpu);
}
