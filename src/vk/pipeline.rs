//! A compute pipeline over N storage buffers (bindings 0..N of set 0), one push-constant block
//! and specialization constants, created through the context's pipeline cache; on a device
//! with shader objects, a compute shader object instead (shader_object.rs).
//!
//! Specialization (not recompiling) is how a scene's constants and the workgroup size reach
//! the shader: `layout(local_size_x_id = 0) in;` takes constant_id 0 as local_size_x.

use super::compile::SPIRV_MAGIC;
use super::context::GpuContext;
use super::device::DeviceInner;
use super::error::{usage, GpuError, VkCall};
use super::shader_object::ShaderSource;
pub use super::specialization::Specialization;
use ash::vk;
use std::sync::Arc;

impl From<&[(u32, u32)]> for Specialization {
    fn from(pairs: &[(u32, u32)]) -> Specialization {
        pairs.iter().fold(Specialization::new(), |s, &(id, v)| s.u32(id, v))
    }
}

impl<const N: usize> From<&[(u32, u32); N]> for Specialization {
    fn from(pairs: &[(u32, u32); N]) -> Specialization {
        Specialization::from(&pairs[..])
    }
}

/// What a dispatch binds: a compute pipeline, or a shader object where the device has them.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Program {
    Pipeline(vk::Pipeline),
    /// The shader, and whether it was made from a kept binary.
    Shader(vk::ShaderEXT, bool),
}

impl Program {
    /// Binds it for the compute dispatches recorded next into `cmd`.
    ///
    /// # Safety
    /// `cmd` is recording, on the device of `shared`, which made this program.
    pub(crate) unsafe fn bind(self, shared: &DeviceInner, cmd: vk::CommandBuffer) {
        match self {
            Program::Pipeline(p) => unsafe { shared.device.cmd_bind_pipeline(cmd, vk::PipelineBindPoint::COMPUTE, p) },
            Program::Shader(s, _) => unsafe { objects(shared).fns.cmd_bind_shaders(cmd, &[vk::ShaderStageFlags::COMPUTE], &[s]) },
        }
    }

    /// # Safety
    /// Made by `shared`'s device, and no submitted work uses it.
    unsafe fn destroy(self, shared: &DeviceInner) {
        match self {
            Program::Pipeline(p) => unsafe { shared.device.destroy_pipeline(p, None) },
            Program::Shader(s, _) => unsafe { objects(shared).destroy(s) },
        }
    }
}

/// The device's shader objects: a `Program::Shader` is only ever made where they exist.
fn objects(shared: &DeviceInner) -> &super::shader_object::ShaderObjects {
    shared.shader_objects.as_ref().expect("a shader object comes from a device with shader objects")
}

pub struct ComputePipeline {
    pub(crate) shared: Arc<DeviceInner>,
    pub(crate) set_layout: vk::DescriptorSetLayout,
    pub(crate) layout: vk::PipelineLayout,
    pub(crate) program: Program,
    n_storage_buffers: u32,
    n_uniform_buffers: u32,
    push_constant_bytes: u32,
}

impl std::fmt::Debug for ComputePipeline {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ComputePipeline")
            .field("n_storage_buffers", &self.n_storage_buffers)
            .field("n_uniform_buffers", &self.n_uniform_buffers)
            .field("push_constant_bytes", &self.push_constant_bytes)
            .finish()
    }
}

/// Destroys whatever of the three layout objects exists (creation error paths and Drop).
fn destroy_parts(dev: &ash::Device, set_layout: vk::DescriptorSetLayout, layout: vk::PipelineLayout, module: vk::ShaderModule) {
    // SAFETY: null handles are ignored by Vulkan's destroy functions.
    unsafe {
        dev.destroy_shader_module(module, None);
        dev.destroy_pipeline_layout(layout, None);
        dev.destroy_descriptor_set_layout(set_layout, None);
    }
}

/// The objects of a pipeline under construction: whatever exists is destroyed when this
/// drops, so every early return cleans up; `ComputePipeline::new` takes the layouts out on
/// success.
struct Parts<'a> {
    dev: &'a ash::Device,
    set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    module: vk::ShaderModule,
}

impl Drop for Parts<'_> {
    fn drop(&mut self) {
        destroy_parts(self.dev, self.set_layout, self.layout, self.module);
    }
}

impl Parts<'_> {
    /// The descriptor set layout (`n` storage buffers, then `u` uniform buffers) and the
    /// pipeline layout.
    fn create_layouts(&mut self, n: u32, u: u32, push_constant_bytes: u32) -> Result<(), GpuError> {
        let bindings: Vec<_> = (0..n + u)
            .map(|b| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(b)
                    .descriptor_type(descriptor_type(b >= n))
                    .descriptor_count(1)
                    .stage_flags(vk::ShaderStageFlags::COMPUTE)
            })
            .collect();
        let dsl_info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY: a valid device and create info; Drop destroys the result.
        self.set_layout = unsafe { self.dev.create_descriptor_set_layout(&dsl_info, None) }.vk("vkCreateDescriptorSetLayout")?;
        let ranges = [vk::PushConstantRange::default().stage_flags(vk::ShaderStageFlags::COMPUTE).offset(0).size(push_constant_bytes)];
        let set_layouts = [self.set_layout];
        let mut pl_info = vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts);
        if push_constant_bytes > 0 {
            pl_info = pl_info.push_constant_ranges(&ranges);
        }
        // SAFETY: as above.
        self.layout = unsafe { self.dev.create_pipeline_layout(&pl_info, None) }.vk("vkCreatePipelineLayout")?;
        Ok(())
    }

    /// The compute pipeline of `spirv` with `spec`, through the context's pipeline cache; the
    /// shader module lives only as long as the creation needs it.
    fn create_pipeline(&mut self, cache: vk::PipelineCache, spirv: &[u32], spec: &Specialization) -> Result<vk::Pipeline, GpuError> {
        let code = vk::ShaderModuleCreateInfo::default().code(spirv);
        // SAFETY: valid device and code (checked SPIR-V magic); Drop destroys the module.
        self.module = unsafe { self.dev.create_shader_module(&code, None) }.vk("vkCreateShaderModule")?;
        let spec_info = vk::SpecializationInfo::default().map_entries(&spec.entries).data(&spec.data);
        let stage = vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::COMPUTE)
            .module(self.module)
            .name(c"main")
            .specialization_info(&spec_info);
        let ci = [vk::ComputePipelineCreateInfo::default().stage(stage).layout(self.layout)];
        // SAFETY: the module and the layout are alive; the cache belongs to this device.
        let created = unsafe { self.dev.create_compute_pipelines(cache, &ci, None) };
        // SAFETY: the module is only needed during pipeline creation.
        unsafe { self.dev.destroy_shader_module(self.module, None) };
        self.module = vk::ShaderModule::null();
        created.map(|p| p[0]).map_err(|(_, result)| GpuError::Vulkan { call: "vkCreateComputePipelines", result })
    }
}

/// What the device and the arguments must allow before anything is created.
fn check_args(
    info: &super::device::DeviceInfo,
    spirv: &[u32],
    n_storage_buffers: u32,
    push_constant_bytes: u32,
    spec: &Specialization,
) -> Result<(), GpuError> {
    if spirv.len() < 5 || spirv[0] != SPIRV_MAGIC {
        return Err(usage("the shader code is not SPIR-V (bad magic number or too short)"));
    }
    if !push_constant_bytes.is_multiple_of(4) {
        return Err(usage(format!("push-constant size {push_constant_bytes} is not a multiple of 4")));
    }
    if push_constant_bytes > info.max_push_constants_size {
        return Err(GpuError::TooLarge {
            what: "push-constant block".into(),
            size: push_constant_bytes as u64,
            limit: info.max_push_constants_size as u64,
        });
    }
    if n_storage_buffers > info.max_storage_buffers_per_stage {
        return Err(GpuError::TooLarge {
            what: "number of storage buffers".into(),
            size: n_storage_buffers as u64,
            limit: info.max_storage_buffers_per_stage as u64,
        });
    }
    for (i, e) in spec.entries.iter().enumerate() {
        let id = e.constant_id;
        if spec.entries[..i].iter().any(|o| o.constant_id == id) {
            return Err(usage(format!("specialization constant_id {id} given twice")));
        }
    }
    Ok(())
}

/// A binding's descriptor type: a uniform or a storage buffer.
pub(crate) fn descriptor_type(uniform: bool) -> vk::DescriptorType {
    if uniform {
        vk::DescriptorType::UNIFORM_BUFFER
    } else {
        vk::DescriptorType::STORAGE_BUFFER
    }
}

impl ComputePipeline {
    /// `spec`: the specialization constants, as a [`Specialization`] or (constant_id,
    /// 32-bit value) pairs.
    pub fn new(
        ctx: &GpuContext,
        spirv: &[u32],
        n_storage_buffers: u32,
        push_constant_bytes: u32,
        spec: impl Into<Specialization>,
    ) -> Result<ComputePipeline, GpuError> {
        Self::with_uniforms(ctx, spirv, n_storage_buffers, 0, push_constant_bytes, spec)
    }

    /// As `new`, with `n_uniform_buffers` uniform-buffer bindings after the storage buffers
    /// (values every invocation reads alike: lavapipe loads them once per SIMD group, where a
    /// storage buffer inside divergent code is read lane by lane).
    pub fn with_uniforms(
        ctx: &GpuContext,
        spirv: &[u32],
        n_storage_buffers: u32,
        n_uniform_buffers: u32,
        push_constant_bytes: u32,
        spec: impl Into<Specialization>,
    ) -> Result<ComputePipeline, GpuError> {
        let spec: Specialization = spec.into();
        check_args(ctx.info(), spirv, n_storage_buffers, push_constant_bytes, &spec)?;
        let shared = ctx.shared.clone();
        let mut parts = Parts {
            dev: &shared.device,
            set_layout: vk::DescriptorSetLayout::null(),
            layout: vk::PipelineLayout::null(),
            module: vk::ShaderModule::null(),
        };
        parts.create_layouts(n_storage_buffers, n_uniform_buffers, push_constant_bytes)?;
        let source =
            ShaderSource { spirv, spec: &spec, set_layout: parts.set_layout, n_storage_buffers, n_uniform_buffers, push_constant_bytes };
        // A shader the driver will not make as an object may still make a pipeline (and a
        // module it refuses outright fails as a pipeline too, with the pipeline's error).
        let program = match shared.shader_objects.as_ref().map(|objects| objects.create(&source)) {
            Some(Ok((shader, kept))) => Program::Shader(shader, kept),
            Some(Err(_)) | None => Program::Pipeline(parts.create_pipeline(ctx.pipeline_cache, spirv, &spec)?),
        };
        // Success: the layouts now belong to the pipeline (its Drop destroys them).
        let (set_layout, layout) = (parts.set_layout, parts.layout);
        parts.set_layout = vk::DescriptorSetLayout::null();
        parts.layout = vk::PipelineLayout::null();
        drop(parts);
        Ok(ComputePipeline { shared, set_layout, layout, program, n_storage_buffers, n_uniform_buffers, push_constant_bytes })
    }

    /// A shader object made from the driver binary kept by an earlier process (no SPIR-V
    /// translation).
    pub fn from_kept_binary(&self) -> bool {
        matches!(self.program, Program::Shader(_, true))
    }

    pub fn n_storage_buffers(&self) -> u32 {
        self.n_storage_buffers
    }
    pub fn n_uniform_buffers(&self) -> u32 {
        self.n_uniform_buffers
    }
    pub fn push_constant_bytes(&self) -> u32 {
        self.push_constant_bytes
    }
}

impl Drop for ComputePipeline {
    fn drop(&mut self) {
        // A wait that ran out: the device may still run this code (timeout.rs).
        if super::timeout::is_abandoned() {
            return;
        }
        // SAFETY: dispatch::run waits for completion, so the pipeline or shader is idle.
        unsafe { self.program.destroy(&self.shared) };
        destroy_parts(&self.shared.device, self.set_layout, self.layout, vk::ShaderModule::null());
    }
}
