//! The six seed tests on the CPU path: the f64 reference reproduces the framework's images.
#[macro_use]
mod common;
use common::*;
use shadelab::imageio::radiance::Quantize;
use shadelab::scene::pipeline::prepare;

fn run(index: usize) {
    let Some(dir) = seed_dir() else { return };
    let (name, scene, gold, measured) = SEED_TESTS[index];
    let p = prepare(&dir.join("scenes").join(scene)).unwrap();
    let img = shadelab::cpu::render(&p.scene, &p.gbuffer).to_rgba8(Quantize::Floor);
    let gold = image::open(dir.join("gold").join(gold)).unwrap().to_rgba8();
    assert_meets_seed_bar(name, &img, &gold, measured, true);
}

seed_tests!(run);
