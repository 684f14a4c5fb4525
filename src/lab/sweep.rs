//! `shadelab sweep`: one scene rendered for each value of `--set` (a grid for several), in one
//! process on one device. The G-buffer is rasterized once unless a swept key changes geometry
//! (anything outside `materials.` and `lights.`); values reach the shader through a buffer
//! (the uniform one where the device runs it, else the params storage buffer:
//! `GpuShader::value_free_options`), so the code is compiled and its pipelines built once,
//! and a step that changes only values rewrites only that buffer.
use crate::base::precision::Precision;
use crate::pass::GpuShader;
use crate::pass::ScenePipelines;
use crate::scene::pipeline::{prepare_scene, Prepared};
use crate::scene::setting::{self, Setting};
use crate::scene::Scene;
use crate::{Error, Result};
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::time::Instant;

#[derive(Clone, Debug, Serialize)]
pub struct Step {
    pub label: String,
    pub file: String,
    /// Raster (when geometry changed), pipelines (or the params buffer), upload, pass,
    /// readback and the PNG write, in ms (the scene texts are edited and parsed beforehand).
    pub ms: f64,
    pub rasterized: bool,
    /// The previous step's pipelines served (only the params buffer was rewritten).
    pub pipelines_kept: bool,
    pub spirv_from_cache: bool,
}

#[derive(Clone, Debug, Serialize)]
pub struct SweepReport {
    pub scene: String,
    pub precision: &'static str,
    pub steps: Vec<Step>,
    /// The first step, which also rasterizes and compiles, in ms.
    pub first_ms: f64,
    /// Median of the later steps, in ms.
    pub step_median_ms: f64,
    /// The same renders as one `shadelab render` process each (with --vs-processes): the
    /// median of one such process, and all of them together, in ms.
    pub process_median_ms: Option<f64>,
    pub processes_total_ms: Option<f64>,
    pub total_ms: f64,
}

/// The scene text for one combination of values, with mesh paths made absolute so that the
/// text is valid wherever it is written.
pub fn edited(path: &Path, doc: &toml::Table, combo: &[(String, toml::Value)]) -> Result<String> {
    let mut d = doc.clone();
    for (k, v) in combo {
        setting::apply(&mut d, k, v).map_err(|m| Error::Setting { file: path.to_path_buf(), message: format!("--set {m}") })?;
    }
    let base = path.parent().unwrap_or(Path::new("."));
    if let Some(objs) = d.get_mut("objects").and_then(|o| o.as_array_mut()) {
        for o in objs.iter_mut().filter_map(|o| o.as_table_mut()) {
            if let Some(m) = o.get("mesh").and_then(|m| m.as_str()) {
                let abs = std::path::absolute(base.join(m)).unwrap_or_else(|_| base.join(m));
                o.insert("mesh".into(), toml::Value::String(abs.display().to_string()));
            }
        }
    }
    toml::to_string(&d).map_err(|e| Error::Setting { file: path.to_path_buf(), message: e.to_string() })
}

/// Whether a key can change the G-buffer (camera, image, objects, convention).
fn changes_geometry(key: &str) -> bool {
    !(key.starts_with("materials.") || key.starts_with("lights."))
}

/// A sweep read and checked: the file once, every combination of the settings edited into its
/// text and parsed, so a bad value fails before anything is rendered.
pub struct Plan {
    pub path: PathBuf,
    pub sets: Vec<Setting>,
    pub combos: Vec<Vec<(String, toml::Value)>>,
    /// The scene text of each combination (mesh paths absolute), and its scene.
    pub texts: Vec<String>,
    pub scenes: Vec<Scene>,
}

impl Plan {
    pub fn new(path: &Path, sets: &[Setting]) -> Result<Plan> {
        let text = crate::base::fsutil::read_input_text(path, 1 << 20).map_err(|e| Error::io(path, e))?;
        let doc: toml::Table = toml::from_str(&text).map_err(|e| Error::Setting { file: path.to_path_buf(), message: e.to_string() })?;
        // The product first: the grid itself would take the memory.
        crate::lab::limits::check("sweep", "steps", &crate::lab::limits::set_factors(sets), crate::lab::limits::MAX_SWEEP_STEPS)?;
        let combos = setting::grid(sets);
        let texts = combos.iter().map(|c| edited(path, &doc, c)).collect::<Result<Vec<_>>>()?;
        let scenes =
            texts.iter().zip(&combos).map(|(t, c)| Scene::parse(t, path).map_err(|e| setting::blame(e, c))).collect::<Result<_>>()?;
        Ok(Plan { path: path.to_path_buf(), sets: sets.to_vec(), combos, texts, scenes })
    }
}

/// The width of a contact sheet's tiles.
const SHEET_TILE: u32 = 320;

/// Renders every combination; writes `<n>.png` per step and `sheet.png` into `dir` (the CLI's
/// output set adds sweep.json: `file_names`).
pub fn run(gpu: &GpuShader, plan: &Plan, precision: Precision, dir: &Path, bar: &indicatif::ProgressBar) -> Result<SweepReport> {
    let t0 = Instant::now();
    let (path, sets) = (plan.path.as_path(), plan.sets.as_slice());
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let geometry = sets.iter().any(|s| changes_geometry(&s.key));
    bar.set_length(plan.combos.len() as u64);
    let mut prepared: Option<Prepared> = None;
    // Values in a buffer, not in the code: one set of pipelines serves every step.
    let options = plan.scenes.first().map(|s| gpu.value_free_options(s, precision)).unwrap_or_default();
    let mut pipelines: Option<ScenePipelines> = None;
    let (mut steps, mut tiles) = (Vec::new(), Vec::new());
    for (k, (combo, scene)) in plan.combos.iter().zip(&plan.scenes).enumerate() {
        let t = Instant::now();
        let rasterized = geometry || prepared.is_none();
        if rasterized {
            prepared = Some(prepare_scene(scene.clone())?);
        }
        let p = prepared.as_ref().expect("rasterized above");
        let (sp, kept) = match pipelines.take() {
            Some(sp) => gpu.retarget(sp, scene)?,
            None => (gpu.compile_scene(scene, precision, &options)?, false),
        };
        let mut pass = gpu.upload(&sp, scene, &p.gbuffer)?;
        pass.dispatch()?;
        let (q, tag) = crate::imageio::radiance::png_encoding(scene.convention, false, false)
            .map_err(|m| Error::Setting { file: path.to_path_buf(), message: m })?;
        let img = pass.readback_rgb8(&p.gbuffer, q)?;
        if pass.timing.nonfinite > 0 {
            return Err(Error::Setting {
                file: path.to_path_buf(),
                message: format!("{} pixels came out NaN or Inf at {}", pass.timing.nonfinite, combo_label(combo, &plan.sets)),
            });
        }
        let from_cache = sp.timing.spirv_from_cache;
        drop(pass);
        pipelines = Some(sp);
        let file = step_file(k);
        let mut batch = crate::base::fsutil::Batch::new();
        crate::imageio::png::save_png_in(&mut batch, &dir.join(&file), &img, tag)?;
        batch.commit().map_err(|e| Error::io(dir.join(&file), e))?;
        let ms = t.elapsed().as_secs_f64() * 1e3;
        let label = combo_label(combo, &plan.sets);
        steps.push(Step { label: label.clone(), file, ms, rasterized, pipelines_kept: kept, spirv_from_cache: from_cache });
        // A thumbnail, not the frame: a thousand 1080p frames would be 6 GB.
        tiles.push((label, crate::figure::plot::thumbnail(&img, SHEET_TILE)));
        bar.inc(1);
    }
    let stem = path.file_stem().map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let title = format!("{stem}: {}", sets.iter().map(|s| s.key.as_str()).collect::<Vec<_>>().join(" x "));
    if let Some(g) = crate::lab::sweep_grid::Grid::of(sets) {
        let cells: Vec<_> = tiles.into_iter().enumerate().map(|(k, (_, img))| (g.cell(k), img)).collect();
        let title = format!("{stem}: {} (columns) x {} (rows)", sets[0].key, sets[1].key);
        crate::figure::plot::grid_sheet(&dir.join("sheet.png"), &title, &g.cols, &g.rows, &cells, SHEET_TILE)?;
    } else {
        let cols = sets.get(1).map_or(4, |s| s.values.len());
        crate::figure::plot::contact_sheet(&dir.join("sheet.png"), &title, &tiles, cols, SHEET_TILE)?;
    }
    let mut later: Vec<f64> = steps.iter().skip(1).map(|s| s.ms).collect();
    later.sort_by(f64::total_cmp);
    Ok(SweepReport {
        scene: path.display().to_string(),
        precision: precision.name(),
        first_ms: steps.first().map_or(0.0, |s| s.ms),
        step_median_ms: later.get(later.len() / 2).copied().unwrap_or(f64::NAN),
        steps,
        process_median_ms: None,
        processes_total_ms: None,
        total_ms: t0.elapsed().as_secs_f64() * 1e3,
    })
}

/// The image of step `k`.
fn step_file(k: usize) -> String {
    format!("{k:02}.png")
}

/// Every file a sweep of `steps` steps writes into its directory.
pub fn file_names(steps: usize) -> Vec<String> {
    (0..steps).map(step_file).chain(["sheet.png".into(), "sweep.json".into()]).collect()
}

/// "roughness=0.333": each value with the digits its setting needs (`setting::show_among`).
fn combo_label(combo: &[(String, toml::Value)], sets: &[Setting]) -> String {
    let show = |k: &String, v| match sets.iter().find(|s| s.key == *k) {
        Some(s) => setting::show_among(v, &s.values),
        None => setting::show(v),
    };
    combo.iter().map(|(k, v)| format!("{}={}", k.rsplit('.').next().unwrap_or(k), show(k, v))).collect::<Vec<_>>().join(" ")
}

/// The same renders, one `shadelab render` process each (the scene texts written to
/// `scratch`): (median per process, total), in ms.
pub fn separate_processes(exe: &Path, plan: &Plan, precision: Precision, scratch: &Path) -> Result<(f64, f64)> {
    std::fs::create_dir_all(scratch).map_err(|e| Error::io(scratch, e))?;
    let mut files: Vec<PathBuf> = Vec::new();
    for (k, text) in plan.texts.iter().enumerate() {
        let f = scratch.join(format!("step-{k:02}.toml"));
        std::fs::write(&f, text).map_err(|e| Error::io(&f, e))?;
        files.push(f);
    }
    let t0 = Instant::now();
    let mut each = Vec::new();
    for f in &files {
        let t = Instant::now();
        let out = std::process::Command::new(exe)
            .args(["render", "-q", "--precision", precision.name()])
            .arg(f)
            .arg("-o")
            .arg(f.with_extension("png"))
            .output()
            .map_err(|e| Error::io(exe, e))?;
        if !out.status.success() {
            return Err(Error::Setting {
                file: f.clone(),
                message: format!("render failed: {}", String::from_utf8_lossy(&out.stderr).trim()),
            });
        }
        each.push(t.elapsed().as_secs_f64() * 1e3);
    }
    let total = t0.elapsed().as_secs_f64() * 1e3;
    each.sort_by(f64::total_cmp);
    Ok((each[each.len() / 2], total))
}
