//! The shadelab command line: parse arguments, call the library, print.
use anyhow::{bail, Context, Result};
use clap::{Parser, Subcommand, ValueEnum};
use glam::DVec3;
use shadelab::output::Quantize;
use shadelab::pipeline::prepare;
use std::path::PathBuf;
use std::time::Instant;

#[derive(Parser)]
#[command(name = "shadelab", version, about = "Headless Vulkan compute shading lab with an f64 CPU reference")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum, PartialEq, Eq, Debug)]
enum Device {
    Gpu,
    Cpu,
}

#[derive(Subcommand)]
enum Command {
    /// Render a scene to PNG (8-bit) and optionally EXR (f32 linear radiance, A = coverage).
    Render {
        scene: PathBuf,
        #[arg(long, value_enum, default_value = "gpu")]
        device: Device,
        #[arg(short, long, default_value = "out.png")]
        output: PathBuf,
        #[arg(long)]
        exr: Option<PathBuf>,
        /// Exact convention only: encode the PNG with the sRGB curve instead of linear.
        #[arg(long)]
        srgb: bool,
        /// Print timings of each stage to stderr.
        #[arg(long)]
        timings: bool,
    },
    /// Rasterize a scene and dump its G-buffer: position.exr, normal.exr, depth.exr, previews.
    Gbuffer {
        scene: PathBuf,
        #[arg(short, long)]
        output: PathBuf,
    },
    /// Evaluate one BRDF ([brdf] table) at one direction triple: getRadiance, no cosine.
    Eval {
        brdf: PathBuf,
        #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
        l: DVec3,
        #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
        v: DVec3,
        #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true)]
        n: DVec3,
        #[arg(long)]
        json: bool,
    },
    /// Write the project's Utah teapot (Newell's Bezier patches, tessellated) as OBJ.
    Teapot {
        #[arg(long, default_value_t = 12)]
        segments: usize,
        #[arg(short, long)]
        output: PathBuf,
    },
}

fn parse_vec3(s: &str) -> Result<DVec3, String> {
    let parts: Vec<&str> = s.split(',').map(str::trim).collect();
    if parts.len() != 3 {
        return Err(format!("expected X,Y,Z (three numbers separated by commas), got \"{s}\""));
    }
    let mut v = [0.0; 3];
    for (i, p) in parts.iter().enumerate() {
        v[i] = p.parse::<f64>().map_err(|_| format!("\"{p}\" is not a number"))?;
        if !v[i].is_finite() {
            return Err(format!("\"{p}\" is not finite"));
        }
    }
    let d = DVec3::from(v);
    if d.length() == 0.0 {
        return Err("a direction must not be the zero vector".into());
    }
    Ok(d)
}

fn main() {
    let cli = Cli::parse();
    if let Err(e) = run(cli) {
        eprintln!("error: {e:#}");
        std::process::exit(1);
    }
}

fn run(cli: Cli) -> Result<()> {
    match cli.command {
        Command::Render { scene, device, output, exr, srgb, timings } => {
            let t0 = Instant::now();
            let prepared = prepare(&scene)?;
            let t_raster = t0.elapsed();
            let radiance = match device {
                Device::Cpu => shadelab::cpu::render(&prepared.scene, &prepared.gbuffer),
                Device::Gpu => bail!("the GPU path is not available in this build; use --device cpu"),
            };
            let t_shade = t0.elapsed();
            let q = Quantize::for_convention(prepared.scene.convention, srgb);
            radiance.write_png(&output, q)?;
            if let Some(exr) = &exr {
                radiance.write_exr(exr, &prepared.gbuffer)?;
            }
            if timings {
                eprintln!(
                    "load+raster {:.1} ms, shade {:.1} ms, write {:.1} ms",
                    t_raster.as_secs_f64() * 1e3,
                    (t_shade - t_raster).as_secs_f64() * 1e3,
                    (t0.elapsed() - t_shade).as_secs_f64() * 1e3
                );
            }
        }
        Command::Gbuffer { scene, output } => {
            let prepared = prepare(&scene)?;
            prepared.gbuffer.write_dir(&output)?;
            println!(
                "{}: {} of {} pixels covered",
                output.display(),
                prepared.gbuffer.covered_count(),
                prepared.gbuffer.texels.len()
            );
        }
        Command::Eval { brdf, l, v, n, json } => {
            let b = shadelab::scene::load_brdf(&brdf)?;
            let (l, v, n) = (l.normalize(), v.normalize(), n.normalize());
            let r = shadelab::models::brdf_radiance(&b, v, l, n);
            if json {
                let out = serde_json::json!({
                    "l": l.to_array(), "v": v.to_array(), "n": n.to_array(),
                    "cpu-f64": r.to_array(),
                });
                println!("{out}");
            } else {
                println!("L = {l:?}\nV = {v:?}\nN = {n:?}");
                println!("{:<8} {:>24} {:>24} {:>24}", "path", "r", "g", "b");
                println!("{:<8} {:>24.17e} {:>24.17e} {:>24.17e}", "cpu-f64", r.x, r.y, r.z);
            }
        }
        Command::Teapot { segments, output } => {
            if segments == 0 {
                bail!("--segments must be at least 1");
            }
            let mesh = shadelab::teapot::tessellate(segments);
            let header = shadelab::teapot::obj_header(segments);
            let text = shadelab::teapot::to_obj(&mesh, &header);
            let tmp = output.with_extension("partial.obj");
            std::fs::write(&tmp, text).with_context(|| format!("writing {}", tmp.display()))?;
            std::fs::rename(&tmp, &output).with_context(|| format!("writing {}", output.display()))?;
            println!("{}: {} vertices, {} triangles", output.display(), mesh.positions.len(), mesh.triangles.len());
        }
    }
    Ok(())
}
