//! `diff`: a device render against its reference, and the metrics table `compare` prints too.
use super::{parse_tolerance, GpuArgs, Outcome};
use anyhow::{bail, Result};
use shadelab::cpu::Reference;
use shadelab::imageio::radiance::Quantize;
use shadelab::pass::shadergen::Precision;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct DiffArgs {
    /// The scene file (TOML).
    scene: PathBuf,
    #[command(flatten)]
    gpu: GpuArgs,
    /// The device's working precision, compared against the f64 reference.
    #[arg(long, value_enum, default_value = "f32")]
    precision: Precision,
    /// Per-pixel relative error map (log scale, with a colour bar).
    #[arg(long)]
    heatmap: Option<PathBuf>,
    /// Print one JSON object instead of the table.
    #[arg(long)]
    json: bool,
    /// Exit with status 2 (idiff's "fail") when the largest relative error exceeds this (a
    /// finite number > 0). NaN or Inf in either result always fails.
    #[arg(long, value_parser = parse_tolerance)]
    tolerance: Option<f64>,
}

pub fn run(args: DiffArgs) -> Result<Outcome> {
    let DiffArgs { scene, gpu, precision, heatmap, json, tolerance } = args;
    if let Some(h) = &heatmap {
        if !matches!(shadelab::imageio::format::image_format(h), Ok(image::ImageFormat::Png)) {
            bail!("{}: the heatmap is an 8-bit colour image; name it *.png", h.display());
        }
    }
    let loaded = shadelab::scene::Scene::load(&scene)?;
    if let Some(h) = &heatmap {
        shadelab::base::fsutil::Inputs::of_scenes("diff", std::slice::from_ref(&loaded)).check_file(h)?;
    }
    let (shader, prepared) = rayon::join(|| gpu.open(), || shadelab::scene::pipeline::prepare_scene(loaded));
    let (shader, p) = (shader?, prepared?);
    let (got, _) = shader.render(&p.scene, &p.gbuffer, precision)?;
    // Models without a CPU twin (BRDF Explorer files) are held to the device's f64 result,
    // asked for whatever the device reports (`true`: no fallback to f32 here).
    let held_to = shadelab::cpu::scene_reference(&p.scene, true);
    let reference = match held_to {
        Reference::Cpu => shadelab::cpu::render(&p.scene, &p.gbuffer),
        Reference::Device(pr) => shader.render(&p.scene, &p.gbuffer, pr)?.0,
    };
    let reference_name = held_to.name();
    let q = Quantize::for_convention(p.scene.convention, false);
    let m = shadelab::lab::compare::compare(&got, &reference, &p.gbuffer, q);
    if let Some(h) = &heatmap {
        shadelab::lab::compare::write_heatmap(h, &got, &reference, &p.gbuffer)?;
    }
    if json {
        let out = serde_json::json!({
            "scene": scene, "device": shader.ctx.info().name, "precision": precision.name(), "reference": reference_name,
            "metrics": m,
        });
        println!("{out}");
    } else {
        print_metrics(&format!("{} ({}) vs {reference_name}", precision.name(), shader.ctx.info().name), &m);
    }
    let (nan, inf) = (m.overall.nan, m.overall.inf);
    if nan + inf > 0 {
        bail!("{nan} NaN and {inf} Inf values in the {} result or the f64 reference", precision.name());
    }
    if let Some(tol) = tolerance {
        if m.overall.max_rel > tol {
            // A threshold exceeded is a result, not an error: idiff's exit status 2 ("fail"),
            // as `compare` has it; errors exit 1.
            return Ok(Outcome::Failed(format!("fail: largest relative error {:.3e} exceeds the tolerance {tol:e}", m.overall.max_rel)));
        }
    }
    Ok(Outcome::Done)
}

pub fn print_metrics(title: &str, m: &shadelab::lab::compare::Metrics) {
    println!("{title}: {} covered pixels", m.pixels);
    println!(
        "{:<8} {:>11} {:>11} {:>11} {:>11} {:>11} {:>9} {:>5} {:>5}",
        "channel", "max abs", "max rel", "rel>=1e-3", "rmse", "p99.9 abs", "max ulp", "nan", "inf"
    );
    for (name, c) in [("r", &m.r), ("g", &m.g), ("b", &m.b), ("all", &m.overall)] {
        println!(
            "{name:<8} {:>11.3e} {:>11.3e} {:>11.3e} {:>11.3e} {:>11.3e} {:>9} {:>5} {:>5}",
            c.max_abs, c.max_rel, c.max_rel_significant, c.rmse, c.p999_abs, c.max_ulp_f32, c.nan, c.inf
        );
    }
    println!("8-bit: {} pixels differ, largest difference {} levels", m.mismatches_8bit, m.max_diff_8bit);
}
