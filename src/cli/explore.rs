//! `explore`: BRDF Explorer's views as files.
use super::{note, parse_vec3, progress, GpuArgs};
use anyhow::{bail, Result};
use glam::DVec3;
use shadelab::base::fsutil::OutputSet;
use std::path::PathBuf;

#[derive(clap::Args)]
pub struct ExploreArgs {
    /// BRDFs: [brdf] files as `eval` takes, scenes (each BRDF of their materials), or BRDF
    /// Explorer .brdf files. Several overlay in one plot each.
    #[arg(required = true, num_args = 1..)]
    files: Vec<PathBuf>,
    /// The output directory.
    #[arg(short, long)]
    output: PathBuf,
    /// KEY=A..B:N, KEY=a,b,c or KEY=x: each value becomes a further subject, overlaid (KEY as
    /// in the [brdf] table: `roughness`; a scene's full path: materials.NAME.brdfs.1.roughness).
    #[arg(long = "set", value_parser = shadelab::scene::setting::parse)]
    set: Vec<shadelab::scene::setting::Setting>,
    /// Incidence angles of the lobe plots, degrees, comma separated.
    #[arg(long, value_delimiter = ',', default_values_t = shadelab::lab::explore::Options::default().angles)]
    angles: Vec<f64>,
    // The default is explore::Options's; tests::explore_defaults_are_the_librarys holds them equal.
    /// Direction to the light of the lit sphere, x,y,z (camera on +z, y up).
    #[arg(long, value_parser = parse_vec3, allow_hyphen_values = true, default_value = "-1,1,1")]
    light: DVec3,
    #[command(flatten)]
    gpu: GpuArgs,
}

pub fn run(args: ExploreArgs) -> Result<()> {
    let ExploreArgs { files, output, set, angles, light, gpu } = args;
    if light.length() == 0.0 || !light.is_finite() {
        bail!("--light must be a non-zero direction, got {light}");
    }
    if let Some(a) = angles.iter().find(|a| !(0.0..90.0).contains(*a)) {
        bail!("--angles: {a} is not an incidence angle in [0, 90) degrees");
    }
    let subjects = shadelab::lab::explore::load_all(&files, &set)?;
    let mut inputs = shadelab::base::fsutil::Inputs::new("explore");
    files.iter().for_each(|f| inputs.add(f));
    subjects.iter().for_each(|s| inputs.add_brdfs(std::slice::from_ref(&s.brdf)));
    let opts = shadelab::lab::explore::Options { angles, light, ..Default::default() };
    let out = OutputSet::begin(&output, &inputs, &shadelab::lab::explore::file_names(&subjects, &opts))?;
    let shader = gpu.open()?;
    let bar = progress(0);
    let r = shadelab::lab::explore::run(&shader, &subjects, &opts, out.dir(), &bar)?;
    out.commit()?;
    bar.finish_and_clear();
    for s in &r.subjects {
        let peaks: Vec<String> = s.lobes.iter().map(|l| format!("{}:{}", l.theta_i, l.peak_theta_o)).collect();
        println!("{:<40} {:<8} peak theta_o {}", s.name, s.source, peaks.join(" "));
    }
    note(format!("views in {} (index.md, report.html, explore.json)", output.display()));
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::super::{Cli, Command};
    use clap::Parser;

    #[test]
    fn explore_defaults_are_the_librarys() {
        let cli = Cli::try_parse_from(["shadelab", "explore", "a.brdf", "-o", "out"]).unwrap();
        let Command::Explore(a) = cli.command else { panic!("parsed as another command") };
        let d = shadelab::lab::explore::Options::default();
        assert_eq!(a.angles, d.angles);
        assert_eq!(a.light, d.light);
    }
}
