//! Record, submit and time a batch of dispatches of one pipeline.
//!
//! One command buffer per call: timestamps around all dispatches, a compute->compute barrier
//! only where a later dispatch touches a range an earlier one may have written (independent
//! chunks of an image run back to back), one compute->host barrier at the end. Everything the
//! GPU uses is checked first, so misuse becomes an error instead of undefined behaviour.

use super::context::GpuContext;
use super::device::DeviceInner;
use super::error::{usage, GpuError, VkCall};
use super::memory::Buffer;
use super::pipeline::ComputePipeline;
use super::timeout::WaitLimit;
use ash::vk;
use std::time::Instant;

/// A bound window of a buffer. `offset` must be a multiple of
/// `DeviceInfo::min_storage_buffer_offset_alignment`, `range` at most
/// `max_storage_buffer_range`.
#[derive(Debug, Clone, Copy)]
pub struct BufferRange<'a> {
    pub buffer: &'a Buffer,
    pub offset: u64,
    pub range: u64,
    /// The shader only reads this binding: no barrier is needed between dispatches that only
    /// read the same range (e.g. a shared parameter buffer bound by every chunk).
    pub read_only: bool,
    /// Bound as a uniform buffer (read-only), not a storage buffer.
    pub uniform: bool,
}

impl<'a> BufferRange<'a> {
    pub fn new(buffer: &'a Buffer, offset: u64, range: u64) -> Self {
        BufferRange { buffer, offset, range, read_only: false, uniform: false }
    }
    /// The whole buffer.
    pub fn whole(buffer: &'a Buffer) -> Self {
        Self::new(buffer, 0, buffer.size())
    }
    pub fn read_only(self) -> Self {
        BufferRange { read_only: true, ..self }
    }
    /// A uniform-buffer binding (after the pipeline's storage buffers).
    pub fn uniform(self) -> Self {
        BufferRange { read_only: true, uniform: true, ..self }
    }
}

#[derive(Debug, Clone)]
pub struct Dispatch<'a> {
    /// bindings[i] goes to `layout(binding = i)`: `pipeline.n_storage_buffers()` storage
    /// buffers, then `pipeline.n_uniform_buffers()` uniform ones.
    pub bindings: Vec<BufferRange<'a>>,
    /// Exactly `pipeline.push_constant_bytes()` bytes (use bytemuck::bytes_of).
    pub push: Vec<u8>,
    pub groups: [u32; 3],
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DispatchTiming {
    /// GPU time between the first and last timestamp, when the queue supports timestamps.
    pub gpu_ns: Option<f64>,
    /// CPU wall time from vkQueueSubmit until the fence signalled.
    pub submit_wait_ns: f64,
    /// compute->compute barriers inserted between dispatches (0 for independent chunks).
    pub barriers: u32,
}

fn check(ctx: &GpuContext, pipeline: &ComputePipeline, dispatches: &[Dispatch]) -> Result<(), GpuError> {
    let info = ctx.info();
    if !std::sync::Arc::ptr_eq(&pipeline.shared, &ctx.shared) {
        return Err(usage("the pipeline belongs to another GpuContext"));
    }
    for (d, disp) in dispatches.iter().enumerate() {
        let (n, u) = (pipeline.n_storage_buffers() as usize, pipeline.n_uniform_buffers() as usize);
        if disp.bindings.len() != n + u {
            return Err(usage(format!(
                "dispatch {d} binds {} buffers but the pipeline has {n} storage-buffer and {u} uniform-buffer bindings",
                disp.bindings.len(),
            )));
        }
        if let Some(b) = disp.bindings.iter().enumerate().position(|(b, r)| r.uniform != (b >= n)) {
            return Err(usage(format!(
                "dispatch {d} binding {b}: the pipeline declares a {} buffer there",
                if b >= n { "uniform" } else { "storage" }
            )));
        }
        if disp.push.len() != pipeline.push_constant_bytes() as usize {
            return Err(usage(format!(
                "dispatch {d} pushes {} bytes of constants but the pipeline declares {}",
                disp.push.len(),
                pipeline.push_constant_bytes()
            )));
        }
        for (axis, (&g, &max)) in disp.groups.iter().zip(&info.max_compute_workgroup_count).enumerate() {
            if g > max {
                return Err(GpuError::TooLarge {
                    what: format!("dispatch {d} workgroup count on axis {axis}"),
                    size: g as u64,
                    limit: max as u64,
                });
            }
        }
        for (b, r) in disp.bindings.iter().enumerate() {
            let name = r.buffer.label();
            if !r.buffer.same_device(&ctx.shared) {
                return Err(usage(format!("dispatch {d} binding {b}: buffer '{name}' belongs to another GpuContext")));
            }
            let (align, max_range, kind) = if r.uniform {
                (info.min_uniform_buffer_offset_alignment, info.max_uniform_buffer_range, "Uniform")
            } else {
                (info.min_storage_buffer_offset_alignment, info.max_storage_buffer_range, "Storage")
            };
            if !r.offset.is_multiple_of(align) {
                return Err(usage(format!(
                    "dispatch {d} binding {b}: offset {} into '{name}' is not a multiple of \
                     min{kind}BufferOffsetAlignment = {align}",
                    r.offset
                )));
            }
            if r.range == 0 || r.offset.checked_add(r.range).is_none_or(|end| end > r.buffer.size()) {
                return Err(usage(format!(
                    "dispatch {d} binding {b}: range [{}, +{}) is empty or outside '{name}' ({} bytes)",
                    r.offset,
                    r.range,
                    r.buffer.size()
                )));
            }
            if r.range > max_range {
                return Err(GpuError::TooLarge {
                    what: format!("dispatch {d} binding {b} range of '{name}'"),
                    size: r.range,
                    limit: max_range,
                });
            }
        }
    }
    Ok(())
}

/// Resources of one `run`; destroyed on every path, after the GPU is done with them.
struct Scratch<'a> {
    shared: &'a DeviceInner,
    pool: vk::CommandPool,
    cmd: vk::CommandBuffer,
    descriptor_pool: vk::DescriptorPool,
    query_pool: vk::QueryPool,
    fence: vk::Fence,
    /// Submitted but not known finished: wait for idle before destroying.
    in_flight: bool,
}

impl Drop for Scratch<'_> {
    fn drop(&mut self) {
        // A wait that ran out: the device may still run this command buffer (timeout.rs).
        if super::timeout::is_abandoned() {
            return;
        }
        let dev = &self.shared.device;
        // SAFETY: after the wait nothing here is in use; null handles are ignored.
        unsafe {
            if self.in_flight {
                let _ = dev.device_wait_idle();
            }
            if self.cmd != vk::CommandBuffer::null() {
                dev.free_command_buffers(self.pool, &[self.cmd]);
            }
            dev.destroy_descriptor_pool(self.descriptor_pool, None);
            dev.destroy_query_pool(self.query_pool, None);
            dev.destroy_fence(self.fence, None);
        }
    }
}

/// Whether dispatch `next` must wait for the dispatches recorded since the last barrier:
/// true when a range overlaps one of theirs and either side may write it.
fn needs_barrier(pending: &[(vk::Buffer, u64, u64, bool)], next: &[BufferRange]) -> bool {
    next.iter().any(|r| {
        pending.iter().any(|&(buf, start, end, wrote)| {
            buf == r.buffer.handle() && r.offset < end && start < r.offset + r.range && (wrote || !r.read_only)
        })
    })
}

/// Nanoseconds between two raw timestamps with `valid_bits` significant bits; the wrapping
/// difference within those bits stays right if the counter wrapped in between.
fn timestamp_ns(start: u64, end: u64, valid_bits: u32, period_ns: f32) -> f64 {
    let mask = if valid_bits >= 64 { u64::MAX } else { (1u64 << valid_bits) - 1 };
    (end.wrapping_sub(start) & mask) as f64 * period_ns as f64
}

/// Runs `dispatches` in order in one submission and waits for them, at most the context's
/// limit for a small submission (`GpuContext::wait_limit` of no work).
pub fn run(ctx: &GpuContext, pipeline: &ComputePipeline, dispatches: &[Dispatch]) -> Result<DispatchTiming, GpuError> {
    run_within(ctx, pipeline, dispatches, &ctx.wait_limit(0, &[]))
}

/// `run`, waiting at most `limit`: past it the device is abandoned and `GpuError::Timeout`
/// returned (timeout.rs), as it is at once by every later call.
pub fn run_within(
    ctx: &GpuContext,
    pipeline: &ComputePipeline,
    dispatches: &[Dispatch],
    limit: &WaitLimit,
) -> Result<DispatchTiming, GpuError> {
    if let Some(e) = super::timeout::abandoned() {
        return Err(e);
    }
    check(ctx, pipeline, dispatches)?;
    if dispatches.is_empty() {
        return Ok(DispatchTiming { gpu_ns: None, submit_wait_ns: 0.0, barriers: 0 });
    }
    let info = ctx.info();
    // The pool and the queue need external synchronisation: hold the lock for the whole run.
    let sub = ctx.submission.lock().unwrap_or_else(|p| p.into_inner());
    let mut s = Scratch {
        shared: &ctx.shared,
        pool: sub.command_pool,
        cmd: vk::CommandBuffer::null(),
        descriptor_pool: vk::DescriptorPool::null(),
        query_pool: vk::QueryPool::null(),
        fence: vk::Fence::null(),
        in_flight: false,
    };
    let sets = s.descriptor_sets(pipeline, dispatches)?;
    if info.timestamps_supported {
        s.create_query_pool()?;
    }
    let barriers = s.record(pipeline, dispatches, &sets)?;
    let submit_wait_ns = s.submit_and_wait(sub.queue, limit)?;
    let gpu_ns = s.gpu_ns(info.timestamp_valid_bits, info.timestamp_period)?;
    Ok(DispatchTiming { gpu_ns, submit_wait_ns, barriers })
}

// SAFETY (every block below): the handles come from this device and live in Scratch, which
// destroys them after the GPU is done; the buffers and the pipeline are borrowed by `run`'s
// caller until it returns, and the submission lock is held for the whole run.
impl Scratch<'_> {
    fn dev(&self) -> &ash::Device {
        &self.shared.device
    }

    /// One descriptor set per dispatch, its storage buffers written in binding order.
    fn descriptor_sets(&mut self, pipeline: &ComputePipeline, dispatches: &[Dispatch]) -> Result<Vec<vk::DescriptorSet>, GpuError> {
        let n_buffers: u32 = dispatches.iter().map(|d| d.bindings.len() as u32).sum();
        if n_buffers == 0 {
            return Ok(Vec::new());
        }
        let n_uniform: u32 = dispatches.iter().map(|d| d.bindings.iter().filter(|r| r.uniform).count() as u32).sum();
        let sizes: Vec<_> = [(false, n_buffers - n_uniform), (true, n_uniform)]
            .into_iter()
            .filter(|&(_, n)| n > 0)
            .map(|(u, n)| vk::DescriptorPoolSize { ty: super::pipeline::descriptor_type(u), descriptor_count: n })
            .collect();
        let dp = vk::DescriptorPoolCreateInfo::default().max_sets(dispatches.len() as u32).pool_sizes(&sizes);
        self.descriptor_pool = unsafe { self.dev().create_descriptor_pool(&dp, None) }.vk("vkCreateDescriptorPool")?;
        let layouts = vec![pipeline.set_layout; dispatches.len()];
        let alloc = vk::DescriptorSetAllocateInfo::default().descriptor_pool(self.descriptor_pool).set_layouts(&layouts);
        let sets = unsafe { self.dev().allocate_descriptor_sets(&alloc) }.vk("vkAllocateDescriptorSets")?;
        let infos: Vec<Vec<vk::DescriptorBufferInfo>> = dispatches
            .iter()
            .map(|d| {
                d.bindings
                    .iter()
                    .map(|r| vk::DescriptorBufferInfo { buffer: r.buffer.handle(), offset: r.offset, range: r.range })
                    .collect()
            })
            .collect();
        // `check` made sure that the uniform bindings are the ones after the storage buffers.
        let n_storage = pipeline.n_storage_buffers() as usize;
        let writes: Vec<vk::WriteDescriptorSet> = sets
            .iter()
            .zip(&infos)
            .flat_map(|(&set, infos)| {
                infos.iter().enumerate().map(move |(b, bi)| {
                    vk::WriteDescriptorSet::default()
                        .dst_set(set)
                        .dst_binding(b as u32)
                        .descriptor_type(super::pipeline::descriptor_type(b >= n_storage))
                        .buffer_info(std::slice::from_ref(bi))
                })
            })
            .collect();
        unsafe { self.dev().update_descriptor_sets(&writes, &[]) };
        Ok(sets)
    }

    fn create_query_pool(&mut self) -> Result<(), GpuError> {
        let qp = vk::QueryPoolCreateInfo::default().query_type(vk::QueryType::TIMESTAMP).query_count(2);
        self.query_pool = unsafe { self.dev().create_query_pool(&qp, None) }.vk("vkCreateQueryPool")?;
        Ok(())
    }

    /// Records the command buffer: timestamps around everything, the dispatches with the
    /// barriers they need, one compute->host barrier. Returns the barriers inserted.
    fn record(&mut self, pipeline: &ComputePipeline, dispatches: &[Dispatch], sets: &[vk::DescriptorSet]) -> Result<u32, GpuError> {
        let alloc =
            vk::CommandBufferAllocateInfo::default().command_pool(self.pool).level(vk::CommandBufferLevel::PRIMARY).command_buffer_count(1);
        self.cmd = unsafe { self.dev().allocate_command_buffers(&alloc) }.vk("vkAllocateCommandBuffers")?[0];
        let (dev, cmd, timed) = (self.dev(), self.cmd, self.query_pool != vk::QueryPool::null());
        let begin = vk::CommandBufferBeginInfo::default().flags(vk::CommandBufferUsageFlags::ONE_TIME_SUBMIT);
        unsafe { dev.begin_command_buffer(cmd, &begin) }.vk("vkBeginCommandBuffer")?;
        unsafe {
            if timed {
                dev.cmd_reset_query_pool(cmd, self.query_pool, 0, 2);
                dev.cmd_write_timestamp(cmd, vk::PipelineStageFlags::TOP_OF_PIPE, self.query_pool, 0);
            }
            pipeline.program.bind(self.shared, cmd);
        }
        let barriers = self.record_dispatches(pipeline, dispatches, sets);
        // Make shader writes visible to the host's reads of the mapped memory.
        let to_host =
            vk::MemoryBarrier::default().src_access_mask(vk::AccessFlags::SHADER_WRITE).dst_access_mask(vk::AccessFlags::HOST_READ);
        unsafe {
            dev.cmd_pipeline_barrier(
                cmd,
                vk::PipelineStageFlags::COMPUTE_SHADER,
                vk::PipelineStageFlags::HOST,
                vk::DependencyFlags::empty(),
                &[to_host],
                &[],
                &[],
            );
            if timed {
                dev.cmd_write_timestamp(cmd, vk::PipelineStageFlags::BOTTOM_OF_PIPE, self.query_pool, 1);
            }
            dev.end_command_buffer(cmd).vk("vkEndCommandBuffer")?;
        }
        Ok(barriers)
    }

    /// The dispatches, a compute->compute barrier before any that touches a range an earlier
    /// one since the last barrier may have written.
    fn record_dispatches(&self, pipeline: &ComputePipeline, dispatches: &[Dispatch], sets: &[vk::DescriptorSet]) -> u32 {
        let (dev, cmd) = (self.dev(), self.cmd);
        let mut pending: Vec<(vk::Buffer, u64, u64, bool)> = Vec::new();
        let mut barriers = 0;
        for (i, d) in dispatches.iter().enumerate() {
            if needs_barrier(&pending, &d.bindings) {
                let mb = vk::MemoryBarrier::default()
                    .src_access_mask(vk::AccessFlags::SHADER_WRITE)
                    .dst_access_mask(vk::AccessFlags::SHADER_READ | vk::AccessFlags::SHADER_WRITE);
                unsafe {
                    dev.cmd_pipeline_barrier(
                        cmd,
                        vk::PipelineStageFlags::COMPUTE_SHADER,
                        vk::PipelineStageFlags::COMPUTE_SHADER,
                        vk::DependencyFlags::empty(),
                        &[mb],
                        &[],
                        &[],
                    )
                };
                barriers += 1;
                pending.clear();
            }
            pending.extend(d.bindings.iter().map(|r| (r.buffer.handle(), r.offset, r.offset + r.range, !r.read_only)));
            unsafe {
                if !sets.is_empty() {
                    dev.cmd_bind_descriptor_sets(cmd, vk::PipelineBindPoint::COMPUTE, pipeline.layout, 0, &sets[i..=i], &[]);
                }
                if !d.push.is_empty() {
                    dev.cmd_push_constants(cmd, pipeline.layout, vk::ShaderStageFlags::COMPUTE, 0, &d.push);
                }
                if d.groups.iter().all(|&g| g > 0) {
                    dev.cmd_dispatch(cmd, d.groups[0], d.groups[1], d.groups[2]);
                }
            }
        }
        barriers
    }

    /// Submits the command buffer and waits on its fence, at most `limit`; the wall time in ns.
    fn submit_and_wait(&mut self, queue: vk::Queue, limit: &WaitLimit) -> Result<f64, GpuError> {
        self.fence = unsafe { self.dev().create_fence(&vk::FenceCreateInfo::default(), None) }.vk("vkCreateFence")?;
        let cmds = [self.cmd];
        let submit = [vk::SubmitInfo::default().command_buffers(&cmds)];
        let t0 = Instant::now();
        unsafe { self.dev().queue_submit(queue, &submit, self.fence) }.vk("vkQueueSubmit")?;
        self.in_flight = true;
        match unsafe { self.dev().wait_for_fences(&[self.fence], true, limit.nanos()) } {
            Err(vk::Result::TIMEOUT) => return Err(super::timeout::abandon(limit)),
            r => r.vk("vkWaitForFences")?,
        }
        self.in_flight = false;
        Ok(t0.elapsed().as_secs_f64() * 1e9)
    }

    /// The time between the two timestamps, where the queue has them.
    fn gpu_ns(&self, valid_bits: u32, period_ns: f32) -> Result<Option<f64>, GpuError> {
        if self.query_pool == vk::QueryPool::null() {
            return Ok(None);
        }
        let mut ts = [0u64; 2];
        unsafe {
            self.dev().get_query_pool_results(self.query_pool, 0, &mut ts, vk::QueryResultFlags::TYPE_64 | vk::QueryResultFlags::WAIT)
        }
        .vk("vkGetQueryPoolResults")?;
        Ok(Some(timestamp_ns(ts[0], ts[1], valid_bits, period_ns)))
    }
}

#[cfg(test)]
mod unit {
    use super::timestamp_ns;

    #[test]
    fn timestamps_respect_valid_bits_and_period() {
        let top = (1u64 << 36) - 1;
        assert_eq!(timestamp_ns(top - 5, 10 | (7 << 40), 36, 1.0), 16.0);
        assert_eq!(timestamp_ns(100, 250, 64, 2.5), 375.0);
    }
}
