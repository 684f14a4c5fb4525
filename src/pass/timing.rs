//! Where the time of a pass went.
pub(super) use crate::base::timing::ms;

/// Where the time of one GPU render went, in milliseconds.
#[derive(Clone, Debug, Default, serde::Serialize)]
pub struct GpuTiming {
    /// The confinement checks of the `.brdf` files' code (compile and SPIR-V check; 0 without
    /// user code).
    pub confine_ms: f64,
    pub compile_ms: f64,
    pub spirv_from_cache: bool,
    /// Every pipeline is a shader object made from a driver binary an earlier process kept.
    pub binaries_from_cache: bool,
    pub pipeline_ms: f64,
    pub upload_ms: f64,
    /// The dispatches alone, from timestamp queries (None where the queue has none).
    pub gpu_ms: Option<f64>,
    /// Submit to fence signalled, seen from the host.
    pub dispatch_wall_ms: f64,
    pub readback_ms: f64,
    pub chunks: usize,
    /// The input buffer is the G-buffer's own memory (host-memory import), not a copy.
    pub input_in_place: bool,
    pub invocations: usize,
    /// Outputs that were NaN or Inf when read back (the numeric contract says none).
    pub nonfinite: usize,
    /// The model files the specialised shader compiled in.
    pub models: Vec<&'static str>,
}
