//! `eval`: one BRDF at one direction triple, CPU and device.
use super::{parse_vec3, GpuArgs};
use anyhow::{bail, Result};
use glam::DVec3;
use shadelab::pass::shadergen::Precision;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct EvalArgs {
    /// The TOML file with the [brdf] table.
    brdf: PathBuf,
    /// Direction to the light, x,y,z (normalized here).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    l: DVec3,
    /// Direction to the eye, x,y,z (normalized here).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    v: DVec3,
    /// The normal, x,y,z (normalized here).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
    n: DVec3,
    /// The tangent X of the frame anisotropic models read (with --y; default: the frame
    /// derived from N, models::geometry::tangent_frame).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, requires = "y")]
    x: Option<DVec3>,
    /// The bitangent Y (with --x).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, requires = "x")]
    y: Option<DVec3>,
    #[arg(long)]
    json: bool,
    /// Only the CPU f64 column (no Vulkan device needed).
    #[arg(long)]
    cpu_only: bool,
    #[command(flatten)]
    gpu: GpuArgs,
}

pub fn run(args: EvalArgs) -> Result<()> {
    let EvalArgs { brdf, l, v, n, x, y, json, cpu_only, gpu } = args;
    let b = shadelab::scene::load_brdf(&brdf)?;
    // Scaled before normalising: a component near f64's range would overflow the length
    // and normalise to 0.
    let unit = |d: DVec3| (d / d.abs().max_element()).normalize();
    let (l, v, n) = (unit(l), unit(v), unit(n));
    let (x, y) = match (x, y) {
        (Some(x), Some(y)) => {
            let (x, y) = (unit(x), unit(y));
            if x.dot(n).abs() > 1e-6 || y.dot(n).abs() > 1e-6 || x.dot(y).abs() > 1e-6 {
                bail!("--x and --y must be orthogonal to --n and to each other (a tangent frame), got <X,N> = {:.3e}, <Y,N> = {:.3e}, <X,Y> = {:.3e}", x.dot(n), y.dot(n), x.dot(y));
            }
            (x, y)
        }
        _ => shadelab::models::geometry::tangent_frame(n),
    };
    let g = shadelab::models::Geometry::with_frame(v, l, n, x, y);
    // Without a CPU twin the device's f64 is the reference (`true`: named so whatever the
    // device reports).
    let held_to = shadelab::cpu::reference_for([b.model], true);
    let twin = held_to == shadelab::cpu::Reference::Cpu;
    if !twin && cpu_only {
        bail!("{} (model = \"explorer\") has no CPU twin: its reference is the device's f64 evaluation (drop --cpu-only)", b.model.summary);
    }
    let mut rows = Vec::new();
    if twin {
        rows.push(("cpu-f64".to_string(), b.eval(&shadelab::models::Lit::NONE, &g)));
    }
    if !cpu_only {
        let shader = gpu.open()?;
        for p in Precision::ALL {
            if shader.supports(p) {
                let r = shader.eval_brdf(&b, &[[v, l, n, x, y]], p)?;
                rows.push((format!("gpu-{}", p.name()), r[0]));
            }
        }
    }
    if json {
        let reference = held_to.name();
        let mut out = serde_json::json!({ "l": l.to_array(), "v": v.to_array(), "n": n.to_array(), "x": x.to_array(), "y": y.to_array(), "reference": reference });
        for (k, r) in &rows {
            out[k] = serde_json::json!(r.to_array());
        }
        println!("{out}");
    } else {
        let show = |d: DVec3| format!("[{}, {}, {}]", d.x, d.y, d.z);
        println!("L = {}\nV = {}\nN = {}\nX = {}\nY = {}", show(l), show(v), show(n), show(x), show(y));
        if !twin {
            println!("reference: {} ({} has no CPU twin; f16 and f32 compare against the device's f64)", held_to.name(), b.model.summary);
        }
        println!("{:<8} {:>24} {:>24} {:>24}", "path", "r", "g", "b");
        for (k, r) in &rows {
            println!("{k:<8} {:>24.17e} {:>24.17e} {:>24.17e}", r.x, r.y, r.z);
        }
    }
    Ok(())
}
