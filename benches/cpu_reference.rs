//! The f64 CPU reference (`cpu::render`) over the six seed scenes and the project's four
//! per-model scenes, at 500x480 and 1920x1080. Each G-buffer is rasterized once, outside the
//! timed loop; throughput counts covered (shaded) pixels, so criterion's elem/s is pixels/s.
mod common;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode, Throughput};
use shadelab::cpu::render;
use shadelab::scene::pipeline::prepare_scene;
use shadelab::scene::Scene;
use std::hint::black_box;
use std::path::{Path, PathBuf};

const SEED_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/seed-framework/scenes");
const ASSET_DIR: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes");

const SEED_SCENES: [&str; 6] = [
    "lambert-renderer",
    "phong-reflectance-model",
    "reflectance-lambert",
    "reflectance-lambert-multiple-lights",
    "cook-torrance-lambert",
    "oren-nayar",
];
const DEMO_SCENES: [&str; 4] = ["lambert", "phong", "cook-torrance", "oren-nayar"];
const SIZES: [(u32, u32); 2] = [(500, 480), (1920, 1080)];

/// (benchmark group name, scene file). Seed scenes keep their file names; the project's own
/// scenes get a `demo-` prefix (both sets have an `oren-nayar`).
fn scenes() -> Vec<(String, PathBuf)> {
    let mut v = Vec::new();
    for s in SEED_SCENES {
        let p = Path::new(SEED_DIR).join(format!("{s}.toml"));
        if p.is_file() {
            v.push((s.to_string(), p));
        } else {
            eprintln!("note: {} not found; skipping seed scene {s}", p.display());
        }
    }
    for s in DEMO_SCENES {
        v.push((format!("demo-{s}"), Path::new(ASSET_DIR).join(format!("{s}.toml"))));
    }
    v
}

fn cpu_reference(c: &mut Criterion) {
    for (name, path) in scenes() {
        let base = Scene::load(&path).unwrap_or_else(|e| panic!("loading {}: {e}", path.display()));
        let mut group = c.benchmark_group(&name);
        for (w, h) in SIZES {
            let prepared = prepare_scene(base.resized(w, h)).unwrap_or_else(|e| panic!("preparing {} at {w}x{h}: {e}", path.display()));
            let covered = prepared.gbuffer.covered_count() as u64;
            group.throughput(Throughput::Elements(covered));
            // Full-HD passes take tens of ms: equal-sized samples fit the 3 s budget, where
            // linear sampling's 1..=10 ramp would not.
            group.sampling_mode(if w * h > 500 * 480 { SamplingMode::Flat } else { SamplingMode::Auto });
            group.bench_with_input(BenchmarkId::from_parameter(format!("{w}x{h}")), &prepared, |b, p| {
                b.iter(|| render(black_box(&p.scene), black_box(&p.gbuffer)))
            });
        }
        group.finish();
    }
}

criterion_group! {
    name = benches;
    config = common::config();
    targets = cpu_reference
}
criterion_main!(benches);
