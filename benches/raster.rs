//! CPU rasterizer throughput: the seed teapot scene and the project's demo scene, each at its
//! own size and at 3840x2160. Meshes are loaded once, outside the timed loop.
mod common;
use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, SamplingMode, Throughput};
use shadelab::scene::pipeline::load_meshes;
use shadelab::scene::raster::rasterize;
use shadelab::scene::Scene;
use std::hint::black_box;
use std::path::{Path, PathBuf};

const SEED_TEAPOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/../shared/seed-framework/scenes/cook-torrance-lambert.toml");
const FALLBACK_TEAPOT: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/cook-torrance.toml");
const DEMO: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/assets/scenes/demo.toml");

fn load(path: &Path) -> Scene {
    Scene::load(path).unwrap_or_else(|e| panic!("loading {}: {e}", path.display()))
}

/// The seed teapot scene, or the project's own Cook-Torrance scene when shared/ is absent.
fn teapot() -> (&'static str, PathBuf) {
    let seed = PathBuf::from(SEED_TEAPOT);
    if seed.is_file() {
        ("raster-cook-torrance-lambert", seed)
    } else {
        eprintln!("note: {} not found; benchmarking {} instead", seed.display(), FALLBACK_TEAPOT);
        ("raster-cook-torrance", PathBuf::from(FALLBACK_TEAPOT))
    }
}

fn bench_scene(c: &mut Criterion, name: &str, base: &Scene, sizes: &[(u32, u32)]) {
    // Object transforms do not depend on the image size: one mesh load serves every size.
    let meshes = load_meshes(base).unwrap_or_else(|e| panic!("meshes of {}: {e}", base.path.display()));
    let mut group = c.benchmark_group(name);
    for &(w, h) in sizes {
        let scene = base.resized(w, h);
        group.throughput(Throughput::Elements(u64::from(w) * u64::from(h)));
        // 4K frames take 100+ ms: equal-sized samples instead of linear sampling's ramp.
        group.sampling_mode(if w >= 3840 { SamplingMode::Flat } else { SamplingMode::Auto });
        group.bench_with_input(BenchmarkId::from_parameter(format!("{w}x{h}")), &scene, |b, s| {
            b.iter(|| rasterize(black_box(s), black_box(&meshes)))
        });
    }
    group.finish();
}

fn raster(c: &mut Criterion) {
    let (name, path) = teapot();
    bench_scene(c, name, &load(&path), &[(500, 480), (3840, 2160)]);
    let demo = load(Path::new(DEMO));
    let native = (demo.width, demo.height);
    bench_scene(c, "raster-demo", &demo, &[native, (3840, 2160)]);
}

criterion_group! {
    name = benches;
    config = common::config();
    targets = raster
}
criterion_main!(benches);
