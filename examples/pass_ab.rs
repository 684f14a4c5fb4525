//! Profiling aid: the shading pass of each scene under several pass variants, dispatched in
//! interleaved rounds on one device (so that a noisy machine slows every variant alike), with
//! the median pass time and the error against the f64 CPU reference (as `bench` reports it).
//!
//! `cargo run --release --example pass_ab ROUNDS SCENE... [-- VARIANT...]`, variants from:
//! accurate (the default), error-free, f64-products, fast, unrolled (up to 32 lights), loop (lights as a
//! loop over constant arrays), spec-values (values as specialization constants), buffer
//! (values from the params storage buffer), no-exit (lights behind evaluated), literal (values as
//! GLSL literals), literal-fast (literals and plain f32 cosines: the fastest shader at f32).
use shadelab::pass::shadergen::{Constants, MathVariant, PassOptions, Precision};
use shadelab::pass::GpuShader;

fn variant(name: &str) -> PassOptions {
    let base = PassOptions::default();
    match name {
        "accurate" => base,
        "error-free" => PassOptions { math: MathVariant::ErrorFree, ..base },
        "f64-products" => PassOptions { math: MathVariant::F64Products, ..base },
        "fast" => PassOptions { math: MathVariant::Fast, ..base },
        "unrolled" => PassOptions { max_unrolled_lights: 32, ..base },
        "loop" => PassOptions { max_unrolled_lights: 0, ..base },
        "spec-values" => PassOptions { uniform_values: false, ..base },
        "buffer" => PassOptions { constants: Constants::Buffer, ..base },
        "no-exit" => PassOptions { early_exit: false, ..base },
        "literal" => PassOptions { constants: Constants::Literal, ..base },
        "literal-fast" => PassOptions { constants: Constants::Literal, math: MathVariant::Fast, ..base },
        other => panic!("unknown variant {other}"),
    }
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let rounds: usize = args[0].parse().expect("ROUNDS");
    let (scenes, names) = match args[1..].iter().position(|a| a == "--") {
        Some(i) => (&args[1..1 + i], args[2 + i..].to_vec()),
        None => (&args[1..], ["accurate", "f64-products", "fast"].map(String::from).to_vec()),
    };
    let shader = GpuShader::new(&Default::default()).expect("a device");
    for path in scenes {
        let p = shadelab::scene::pipeline::prepare(std::path::Path::new(path)).expect("the scene");
        let compiled: Vec<_> = names
            .iter()
            .map(|n| {
                let sp = shader.compile_scene(&p.scene, Precision::F32, &variant(n)).expect("pipelines");
                shader.warm_up(&sp).expect("warm-up");
                sp
            })
            .collect();
        let mut times = vec![Vec::new(); names.len()];
        let mut images = vec![None; names.len()];
        for _ in 0..rounds {
            for (k, sp) in compiled.iter().enumerate() {
                let mut pass = shader.upload(sp, &p.scene, &p.gbuffer).expect("upload");
                times[k].push(pass.dispatch().expect("dispatch").unwrap_or(pass.timing.dispatch_wall_ms));
                if images[k].is_none() {
                    images[k] = Some(pass.readback(&p.gbuffer).expect("readback"));
                }
            }
        }
        println!("{path}");
        let reference = shadelab::cpu::render(&p.scene, &p.gbuffer);
        let q = shadelab::imageio::radiance::Quantize::for_convention(p.scene.convention, true);
        for (k, n) in names.iter().enumerate() {
            times[k].sort_by(f64::total_cmp);
            let m = shadelab::lab::compare::compare(images[k].as_ref().expect("a round"), &reference, &p.gbuffer, q);
            println!(
                "  {n:24} median {:7.2} ms  min {:7.2}  max rel err {:.2e}  max abs err {:.2e}",
                times[k][rounds / 2],
                times[k][0],
                m.overall.max_rel_significant,
                m.overall.max_abs
            );
        }
    }
}
