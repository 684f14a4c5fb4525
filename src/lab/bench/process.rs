//! Whole-process costs: this executable's `render` run afresh per scene (GPU path and CPU
//! path) and all scenes in one process against one process each.
use super::timing::{time, Timing};
use crate::scene::Scene;
use crate::Result;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Whole-process wall times of one scene's `shadelab render` at its own size (warm SPIR-V
/// and Mesa shader caches), GPU path and `--device cpu`.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct ProcessCost {
    pub scene: String,
    pub gpu_ms: Timing,
    /// None where a model of the scene has no CPU twin (BRDF Explorer files).
    pub cpu_ms: Option<Timing>,
}

/// Whole-process wall times of `shadelab render` (device start, caches, load, raster, shading,
/// PNG): every scene in one process against one process per scene, at the scenes' own sizes.
#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct BatchCost {
    pub scenes: Vec<String>,
    pub one_process_ms: Timing,
    pub separate_processes_ms: Timing,
}

impl BatchCost {
    pub fn per_scene_ms(&self) -> f64 {
        self.one_process_ms.median / self.scenes.len().max(1) as f64
    }
    pub fn per_process_ms(&self) -> f64 {
        self.separate_processes_ms.median / self.scenes.len().max(1) as f64
    }
}

/// Runs this executable's `render` with `args`; returns the wall time.
fn render_process(exe: &Path, args: &[std::ffi::OsString]) -> Result<f64> {
    let t = Instant::now();
    let out = std::process::Command::new(exe).arg("render").args(args).output().map_err(|e| crate::Error::io(exe, e))?;
    if !out.status.success() {
        return Err(crate::Error::Image {
            path: exe.to_path_buf(),
            message: format!("render failed: {}", String::from_utf8_lossy(&out.stderr).trim()),
        });
    }
    Ok(t.elapsed().as_secs_f64() * 1e3)
}

/// Fresh-process renders of each scene (GPU and CPU path, `runs` times each, interleaved)
/// and of all scenes in one process against one process each (distinct file stems; later
/// duplicates left out), into a temporary directory that is removed after. `gpu` is passed
/// on as `--gpu` (the device the rest of the benchmark ran on).
pub fn process_costs(scenes: &[PathBuf], runs: usize, gpu: Option<&str>) -> Result<(Vec<ProcessCost>, Option<BatchCost>)> {
    let exe = std::env::current_exe().map_err(|e| crate::Error::io(Path::new("current executable"), e))?;
    let dir = std::env::temp_dir().join(format!("shadelab-bench-{}", std::process::id()));
    std::fs::create_dir_all(&dir).map_err(|e| crate::Error::io(&dir, e))?;
    let png = dir.join("one.png").into_os_string();
    let gpu_arg: Vec<std::ffi::OsString> = gpu.map(|g| vec!["--gpu".into(), g.into()]).unwrap_or_default();
    let render = |args: &[std::ffi::OsString]| render_process(&exe, &[args, &gpu_arg[..]].concat());
    let result = (|| {
        let mut costs = Vec::new();
        for p in scenes {
            let args =
                |device: &str| -> Vec<std::ffi::OsString> { vec![p.into(), "-o".into(), png.clone(), "--device".into(), device.into()] };
            let (on_gpu, on_cpu) = (args("gpu"), args("cpu"));
            let twin = crate::cpu::missing_twin(&Scene::load(p)?).is_none();
            render(&on_gpu)?; // warm: SPIR-V and Mesa shader caches
            let (mut g, mut c) = (Vec::new(), Vec::new());
            for _ in 0..runs.max(1) {
                g.push(render(&on_gpu)?);
                if twin {
                    c.push(render(&on_cpu)?);
                }
            }
            costs.push(ProcessCost { scene: p.display().to_string(), gpu_ms: Timing::of(g), cpu_ms: twin.then(|| Timing::of(c)) });
        }
        let mut stems = std::collections::BTreeSet::new();
        let distinct: Vec<&PathBuf> = scenes.iter().filter(|p| stems.insert(p.file_stem().map(|s| s.to_os_string()))).collect();
        if distinct.len() < 2 {
            return Ok((costs, None));
        }
        let all: Vec<std::ffi::OsString> =
            distinct.iter().map(|p| p.as_os_str().to_owned()).chain(["-o".into(), dir.as_os_str().to_owned()]).collect();
        let (one_process_ms, _) = time(runs, true, || render(&all))?;
        let (separate_processes_ms, _) =
            time(runs, true, || distinct.iter().map(|p| render(&[p.into(), "-o".into(), png.clone()])).sum::<Result<f64>>())?;
        let batch = BatchCost { scenes: distinct.iter().map(|p| p.display().to_string()).collect(), one_process_ms, separate_processes_ms };
        Ok((costs, Some(batch)))
    })();
    let _ = std::fs::remove_dir_all(&dir);
    result
}
