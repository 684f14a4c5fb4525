//! The device's memory bandwidth, measured by a streaming copy: the bound `bench` reports each
//! pass against.
use crate::pass::session::LOCAL_SIZE;
use crate::pass::GpuShader;
use crate::vk::{run, Buffer, BufferRange, ComputePipeline, Dispatch, GpuError};

/// Device bandwidth of a streaming copy (bytes read + written per second, in GB/s):
/// 48 MiB in, 48 MiB out (within one storage range and one dispatch's workgroup count),
/// median of `runs` timed dispatches after a warm-up.
pub fn stream_bandwidth_gbps(gpu: &GpuShader, runs: usize) -> Result<f64, GpuError> {
    let compiled = gpu.compiler().compile("stream_copy.comp", &[])?;
    let pipeline = ComputePipeline::new(&gpu.ctx, &compiled.spirv, 2, 4, &[(0, LOCAL_SIZE)])?;
    let i = gpu.ctx.info();
    let max_groups = i.max_compute_workgroup_count[0] as u64 * LOCAL_SIZE as u64 * 16;
    let bytes = (48u64 << 20).min(i.max_storage_buffer_range).min(max_groups);
    let count = (bytes / 16) as u32;
    let mut src = Buffer::new(&gpu.ctx, bytes, "stream-src")?;
    src.write(&vec![1.0f32; (bytes / 4) as usize])?;
    let dst = Buffer::new(&gpu.ctx, bytes, "stream-dst")?;
    let d = [Dispatch {
        bindings: vec![BufferRange::whole(&src).read_only(), BufferRange::whole(&dst)],
        push: count.to_le_bytes().to_vec(),
        groups: [count.div_ceil(LOCAL_SIZE), 1, 1],
    }];
    run(&gpu.ctx, &pipeline, &d)?;
    let mut ns = Vec::new();
    for _ in 0..runs.max(1) {
        let t = run(&gpu.ctx, &pipeline, &d)?;
        ns.push(t.gpu_ns.unwrap_or(t.submit_wait_ns));
    }
    gpu.check_validation()?;
    ns.sort_by(f64::total_cmp);
    Ok(2.0 * bytes as f64 / ns[ns.len() / 2])
}
