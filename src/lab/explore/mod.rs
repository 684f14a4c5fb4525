//! `shadelab explore`: BRDF Explorer's views as files, for any BRDF the lab knows (a `[brdf]`
//! file as `eval` takes, a scene's BRDF materials, a BRDF Explorer `.brdf` file), several in
//! one plot, and `--set` values overlaid as further subjects.
pub mod energy;
pub mod plots;
pub mod sphere;
pub mod views;

pub use crate::lab::subjects::{load, Subject};

use crate::base::precision::Precision;
use crate::eval::Evaluator;
use crate::models::{Brdf, Convention};
use crate::pass::GpuShader;
use crate::scene::setting::Setting;
use crate::{Error, Result};
use glam::DVec3;
use serde::Serialize;
use std::path::{Path, PathBuf};
use views::{Lobe, Lobe3d, LobeError, Slice};

/// What `explore` draws and how finely.
#[derive(Clone, Debug)]
pub struct Options {
    /// Incidence angles of the lobe plots, degrees.
    pub angles: Vec<f64>,
    /// Direction to the light of the lit sphere.
    pub light: DVec3,
    /// The lobe's outgoing-angle step, degrees.
    pub step: f64,
    /// Cells per side of the image slice.
    pub cells: usize,
    /// The lit sphere's image side, pixels.
    pub sphere_px: u32,
}

impl Default for Options {
    fn default() -> Self {
        Options { angles: vec![0.0, 30.0, 60.0, 80.0], light: DVec3::new(-1.0, 1.0, 1.0), step: 0.5, cells: 90, sphere_px: 320 }
    }
}

/// Albedo angles: every 5 degrees and grazing.
pub const ALBEDO_ANGLES: [f64; 20] =
    [0.0, 5.0, 10.0, 15.0, 20.0, 25.0, 30.0, 35.0, 40.0, 45.0, 50.0, 55.0, 60.0, 65.0, 70.0, 75.0, 80.0, 85.0, 88.0, 89.0];

#[derive(Clone, Debug, Serialize)]
pub struct SubjectViews {
    pub name: String,
    pub model: String,
    /// Where the numbers come from: cpu-f64 (the model's twin) or gpu-f64.
    pub source: &'static str,
    pub lobes: Vec<Lobe>,
    /// Each lobe over the whole view hemisphere (every 5 degrees of theta, 10 of phi).
    pub lobes_3d: Vec<Lobe3d>,
    /// The device's f32 and f16 along each lobe against its f64 values.
    pub lobe_errors: Vec<LobeError>,
    pub slice: Slice,
    /// (theta_l, albedo per channel).
    pub albedo: Vec<(f64, [f64; 3])>,
    /// The lit sphere's file, and the device precision it was shaded at.
    pub sphere: String,
    pub sphere_precision: &'static str,
    /// E(mu) over the roughness-like parameter, or why the subject has none.
    pub energy: energy::EnergyView,
}

#[derive(Clone, Debug, Serialize)]
pub struct ExploreReport {
    pub date: String,
    pub machine: String,
    pub device: crate::vk::DeviceInfo,
    pub light: [f64; 3],
    pub subjects: Vec<SubjectViews>,
}

/// Subjects of several files; names that two subjects share get " (2)", " (3)" (their files
/// are named for them).
pub fn load_all(files: &[PathBuf], sets: &[Setting]) -> Result<Vec<Subject>> {
    use crate::lab::limits::{check, set_factors, MAX_EXPLORE_SUBJECTS};
    let mut factors = vec![("files".to_string(), files.len())];
    factors.extend(set_factors(sets));
    check("explore", "subjects", &factors, MAX_EXPLORE_SUBJECTS)?;
    let mut out: Vec<Subject> = Vec::new();
    for f in files {
        for mut s in load(f, sets)? {
            let base = s.name.clone();
            let mut k = 1;
            while out.iter().any(|o| slug(&o.name) == slug(&s.name)) {
                k += 1;
                s.name = format!("{base} ({k})");
            }
            out.push(s);
        }
        // A scene file gives one subject per BRDF of its materials.
        check("explore", "subjects", &[("BRDFs of the files and --set values".into(), out.len())], MAX_EXPLORE_SUBJECTS)?;
    }
    Ok(out)
}

/// A file name for a subject: letters, digits, '-' and '.', the rest '_'.
pub fn slug(name: &str) -> String {
    name.chars().map(|c| if c.is_ascii_alphanumeric() || c == '-' || c == '.' { c } else { '_' }).collect()
}

/// Every file `run` writes for `subjects` (plots.rs and `run` name them).
pub fn file_names(subjects: &[Subject], o: &Options) -> Vec<String> {
    let mut v: Vec<String> = ["explore.json", "index.md", "report.html", "albedo.png"].map(String::from).to_vec();
    for a in &o.angles {
        v.extend(["-polar", "", "-log", "-3d", "-error"].map(|s| format!("lobe-{a}{s}.png")));
    }
    for s in subjects {
        v.extend([format!("sphere-{}.png", slug(&s.name)), format!("slice-{}.png", slug(&s.name))]);
        v.extend(energy::file_names(&s.name, &s.brdf));
    }
    v
}

/// Computes every view of every subject, then writes the plots, the lit spheres, explore.json,
/// index.md and report.html into `dir` (a subject that fails on the device writes nothing).
pub fn run(gpu: &GpuShader, subjects: &[Subject], o: &Options, dir: &Path, bar: &indicatif::ProgressBar) -> Result<ExploreReport> {
    let factors = [("subjects".to_string(), subjects.len()), ("--angles".to_string(), o.angles.len())];
    crate::lab::limits::check("explore", "lobes", &factors, crate::lab::limits::MAX_EXPLORE_LOBES)?;
    let e = Evaluator { gpu: Some(gpu) };
    let mut views = Vec::new();
    let mut spheres = Vec::new();
    bar.set_length(subjects.len() as u64);
    for s in subjects {
        bar.set_message(s.name.clone());
        let lobes = o.angles.iter().map(|&a| views::lobe(&e, &s.brdf, a, o.step)).collect::<Result<Vec<_>>>()?;
        let lobes_3d = o.angles.iter().map(|&a| views::lobe3d(&e, &s.brdf, a, 5.0, 10.0)).collect::<Result<Vec<_>>>()?;
        let mut lobe_errors = Vec::new();
        for l in &lobes {
            lobe_errors.extend(views::lobe_errors(gpu, &s.brdf, l)?);
        }
        let slice = views::slice(&e, &s.brdf, o.cells, 90.0)?;
        let albedo = views::albedo(&e, &s.brdf, &ALBEDO_ANGLES)?;
        let sphere = format!("sphere-{}.png", slug(&s.name));
        let (precision, radiance) = render_sphere(gpu, &s.brdf, o)?;
        spheres.push((sphere.clone(), radiance));
        let energy = energy::view(gpu, &s.name, &s.brdf)?;
        views.push(SubjectViews {
            name: s.name.clone(),
            model: s.brdf.label(),
            source: e.source(&s.brdf),
            lobes,
            lobes_3d,
            lobe_errors,
            slice,
            albedo,
            sphere,
            sphere_precision: precision.name(),
            energy,
        });
        bar.inc(1);
    }
    let report = ExploreReport {
        date: crate::lab::bench::today(),
        machine: crate::lab::bench::machine_description(),
        device: gpu.ctx.info().clone(),
        light: o.light.normalize().to_array(),
        subjects: views,
    };
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let (q, tag) =
        crate::imageio::radiance::png_encoding(Convention::Exact, false, false).expect("the exact convention's default encoding");
    let mut batch = crate::base::fsutil::Batch::new();
    for (file, radiance) in &spheres {
        crate::imageio::png::save_png_in(&mut batch, &dir.join(file), &sphere::image(radiance, q)?, tag)?;
    }
    batch.commit().map_err(|e| Error::io(dir, e))?;
    let files = plots::write(&report, o, dir)?;
    let json = serde_json::to_string(&report).expect("the report serializes");
    crate::base::fsutil::write_atomic(&dir.join("explore.json"), json.as_bytes()).map_err(|e| Error::io(dir.join("explore.json"), e))?;
    energy::write(&report, dir)?;
    let md = plots::markdown(&report, &files) + &energy::markdown(&report);
    crate::base::fsutil::write_atomic(&dir.join("index.md"), md.as_bytes()).map_err(|e| Error::io(dir.join("index.md"), e))?;
    crate::figure::html::write(&dir.join("report.html"), "shadelab explore", &md, dir)?;
    Ok(report)
}

/// The lit sphere through the shading pass, at f32 (f64 where f32 is missing).
fn render_sphere(gpu: &GpuShader, b: &Brdf, o: &Options) -> Result<(Precision, crate::imageio::radiance::Radiance)> {
    let scene = sphere::scene(b, o.light, o.sphere_px);
    let gb = sphere::gbuffer(&scene);
    let p = if gpu.supports(Precision::F32) { Precision::F32 } else { Precision::F64 };
    let (radiance, _) = gpu.render(&scene, &gb, p)?;
    Ok((p, radiance))
}
