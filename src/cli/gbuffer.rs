//! `gbuffer`: a scene's rasterized G-buffer as EXR files and previews.
use super::{note, refuse_terminal};
use anyhow::Result;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct GbufferArgs {
    /// The scene file (TOML).
    scene: PathBuf,
    /// FILE.exr: one multi-channel EXR (P, N, Z, materialId, A and the camera); a directory:
    /// position.exr, normal.exr, depth.exr and PNG previews.
    #[arg(short, long)]
    output: PathBuf,
}

pub fn run(args: GbufferArgs) -> Result<()> {
    let GbufferArgs { scene, output } = args;
    refuse_terminal(&output)?;
    let scene = shadelab::scene::Scene::load(&scene)?;
    let inputs = shadelab::base::fsutil::Inputs::of_scenes("gbuffer", std::slice::from_ref(&scene));
    let one_file = shadelab::imageio::format::image_format(&output).ok() == Some(image::ImageFormat::OpenExr) || output.as_os_str() == "-";
    if one_file {
        inputs.check_file(&output)?;
    } else {
        inputs.check_names(&output, &shadelab::imageio::gbuffer_files::DIR_FILES)?;
    }
    let prepared = shadelab::scene::pipeline::prepare_scene(scene)?;
    if one_file {
        prepared.gbuffer.write_exr(&output, &prepared.scene)?;
    } else {
        prepared.gbuffer.write_dir(&output)?;
    }
    note(format!("{}: {} of {} pixels covered", output.display(), prepared.gbuffer.covered_count(), prepared.gbuffer.pixel_count()));
    Ok(())
}
