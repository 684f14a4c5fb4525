//! Run time against error: every (scene, resolution, precision) cell timed on the device (GPU
//! pass from timestamps, upload, readback, end to end) and on the CPU (raster, f64 reference),
//! with the `diff` metrics of the result and the bandwidth bound of the pass; the samplers'
//! draws per second (`sampling`).
mod builtin;
mod cells;
mod energy_row;
mod fit_row;
mod power;
pub mod probe;
mod process;
mod sampling;
mod stamp;
mod switches;
mod timing;

pub use builtin::BuiltinScenes;
pub use cells::{bytes_per_pixel, BenchConfig, GpuCell, SceneCell};
pub use energy_row::{fastest_within, pareto_rows, EnergyOn, EnergyRow};
pub use fit_row::FitRow;
pub use power::{power, PowerRow, POWER_ALPHA};
pub use process::{process_costs, BatchCost, ProcessCost};
pub use sampling::{sampling, SamplingRow};
pub use stamp::{civil_from_days, machine_description, today};
pub use switches::{switch_variants, switches, SwitchRow, CACHE_VARIANTS};
pub use timing::{time, Timing};

use crate::pass::GpuShader;
use crate::scene::pipeline::load_meshes;
use crate::scene::raster::rasterize;
use crate::scene::Scene;
use crate::Result;
use cells::scene_cell;
use serde::{Deserialize, Serialize};

#[derive(Clone, Debug, Serialize, Deserialize)]
pub struct Report {
    pub date: String,
    pub machine: String,
    pub device: crate::vk::DeviceInfo,
    /// Streaming copy on the device, GB/s (read + write bytes over time).
    pub stream_gbps: f64,
    pub cells: Vec<SceneCell>,
    /// `render` of the scenes in one process against one process each (None: one scene).
    pub batch: Option<BatchCost>,
    /// Each scene's fresh-process `render`, GPU path against `--device cpu`.
    pub processes: Vec<ProcessCost>,
    /// `shadelab fit`'s run time against its residual (absent from older reports).
    #[serde(default)]
    pub fits: Vec<FitRow>,
    /// `shadelab energy`'s table, run time against error (absent from older reports).
    #[serde(default)]
    pub energy: Vec<EnergyRow>,
}

pub fn run(gpu: &GpuShader, cfg: &BenchConfig, progress: &indicatif::ProgressBar) -> Result<Report> {
    let stream_gbps = probe::stream_bandwidth_gbps(gpu, cfg.runs)?;
    let mut cells = Vec::new();
    for (k, path) in cfg.scenes.iter().enumerate() {
        let base = Scene::load(path)?;
        let meshes = load_meshes(&base)?;
        for &(w, h) in &cfg.resolutions {
            let scene = base.resized(w, h);
            progress.set_message(format!("{} {w}x{h}", path.file_name().unwrap_or_default().to_string_lossy()));
            // One untimed rasterization first in the first scene, so that its runs do not
            // carry the process's own first page faults (glibc's heap growing to hold a
            // frame): those belong to the fresh-process table.
            if k == 0 {
                std::hint::black_box(rasterize(&scene, &meshes));
            }
            cells.push(scene_cell(gpu, cfg, path, &scene, &meshes, stream_gbps, progress)?);
        }
    }
    Ok(Report {
        date: today(),
        machine: machine_description(),
        device: gpu.ctx.info().clone(),
        stream_gbps,
        cells,
        batch: None,
        processes: Vec::new(),
        fits: Vec::new(),
        energy: Vec::new(),
    })
}
