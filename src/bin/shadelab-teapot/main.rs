//! shadelab-teapot: writes the project's Utah teapot (Newell's Bezier patches, tessellated) as
//! OBJ. A tool beside the library, not part of it: `assets/teapot.obj` is its output, and
//! tests/teapot_asset.rs checks that the committed file is exactly what it generates.
mod patches;
mod tessellate;

use clap::Parser;
use std::path::PathBuf;

#[derive(Parser)]
#[command(name = "shadelab-teapot", about = "Write the Utah teapot (Newell's Bezier patches, tessellated) as OBJ")]
struct Args {
    /// Subdivisions of each Bezier patch edge, 1..=256 (32 x 2 x segments^2 triangles).
    #[arg(long, default_value_t = 12, value_parser = clap::value_parser!(u16).range(1..=256))]
    segments: u16,
    /// The OBJ file to write (replaced atomically).
    #[arg(short, long)]
    output: PathBuf,
}

fn main() {
    let args = Args::parse();
    let segments = args.segments as usize;
    let mesh = tessellate::tessellate(segments);
    let text = tessellate::to_obj(&mesh, &tessellate::obj_header(segments));
    if let Err(e) = shadelab::base::fsutil::write_atomic(&args.output, text.as_bytes()) {
        eprintln!("error: {}: {e}", args.output.display());
        std::process::exit(1);
    }
    println!("{}: {} vertices, {} triangles", args.output.display(), mesh.positions.len(), mesh.triangles.len());
}
