//! The six seed tests on the GPU path (lavapipe, f32): the same bar as the CPU reference.
#[macro_use]
mod common;
use common::*;
use shadelab::imageio::radiance::Quantize;
use shadelab::pass::shadergen::Precision;
use shadelab::scene::pipeline::prepare;

fn run(index: usize) {
    let Some(dir) = seed_dir() else { return };
    let (name, scene, gold, measured) = SEED_TESTS[index];
    let p = prepare(&dir.join("scenes").join(scene)).unwrap();
    let gpu = lavapipe();
    let (radiance, timing) = gpu.render(&p.scene, &p.gbuffer, Precision::F32).unwrap();
    assert_eq!(timing.invocations, p.gbuffer.covered_count(), "one invocation per covered pixel");
    // From the shader's side: outputs poisoned with NaN before the dispatch are all written,
    // and there are exactly as many as covered pixels.
    let mut pass = gpu.prepare(&p.scene, &p.gbuffer, Precision::F32).unwrap();
    pass.poison_outputs().unwrap();
    pass.dispatch().unwrap();
    let raw = pass.raw_outputs().unwrap();
    assert_eq!(raw.len(), p.gbuffer.covered_count());
    assert!(raw.iter().all(|v| v.is_finite()), "{} outputs were never written", raw.iter().filter(|v| !v.is_finite()).count());
    drop(pass);
    let img = radiance.to_rgba8(Quantize::Floor);
    let gold = image::open(dir.join("gold").join(gold)).unwrap().to_rgba8();
    assert_meets_seed_bar(name, &img, &gold, measured, false);
    finish(&gpu);
}

seed_tests!(run);
