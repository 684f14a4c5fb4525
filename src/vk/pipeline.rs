//! A compute pipeline over N storage buffers (bindings 0..N of set 0), one push-constant block
//! and specialization constants, created through the context's pipeline cache.
//!
//! Specialization (not recompiling) is how a scene's constants and the workgroup size reach
//! the shader: `layout(local_size_x_id = 0) in;` takes constant_id 0 as local_size_x.

use super::compile::SPIRV_MAGIC;
use super::context::GpuContext;
use super::device::DeviceInner;
use super::error::{usage, GpuError, VkCall};
use ash::vk;
use std::sync::Arc;

/// Specialization constants: (constant_id, value) entries, each 4 or 8 bytes (32-bit integers
/// and floats, doubles).
#[derive(Clone, Debug, Default)]
pub struct Specialization {
    entries: Vec<vk::SpecializationMapEntry>,
    data: Vec<u8>,
}

impl Specialization {
    pub fn new() -> Specialization {
        Specialization::default()
    }
    fn push(mut self, id: u32, bytes: &[u8]) -> Specialization {
        self.entries.push(vk::SpecializationMapEntry { constant_id: id, offset: self.data.len() as u32, size: bytes.len() });
        self.data.extend_from_slice(bytes);
        self
    }
    pub fn u32(self, id: u32, v: u32) -> Specialization {
        self.push(id, &v.to_ne_bytes())
    }
    pub fn f32(self, id: u32, v: f32) -> Specialization {
        self.push(id, &v.to_ne_bytes())
    }
    pub fn f64(self, id: u32, v: f64) -> Specialization {
        self.push(id, &v.to_ne_bytes())
    }
    /// These entries followed by `other`'s.
    pub fn extend(mut self, other: &Specialization) -> Specialization {
        let base = self.data.len() as u32;
        self.entries.extend(other.entries.iter().map(|e| vk::SpecializationMapEntry { offset: e.offset + base, ..*e }));
        self.data.extend_from_slice(&other.data);
        self
    }
    pub fn len(&self) -> usize {
        self.entries.len()
    }
    pub fn is_empty(&self) -> bool {
        self.entries.is_empty()
    }
}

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

pub struct ComputePipeline {
    pub(crate) shared: Arc<DeviceInner>,
    pub(crate) set_layout: vk::DescriptorSetLayout,
    pub(crate) layout: vk::PipelineLayout,
    pub(crate) pipeline: vk::Pipeline,
    n_storage_buffers: u32,
    push_constant_bytes: u32,
}

impl std::fmt::Debug for ComputePipeline {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("ComputePipeline")
            .field("n_storage_buffers", &self.n_storage_buffers)
            .field("push_constant_bytes", &self.push_constant_bytes)
            .finish()
    }
}

/// Destroys whatever of the three layout objects exists (creation error paths and Drop).
fn destroy_parts(
    dev: &ash::Device,
    set_layout: vk::DescriptorSetLayout,
    layout: vk::PipelineLayout,
    module: vk::ShaderModule,
) {
    // SAFETY: null handles are ignored by Vulkan's destroy functions.
    unsafe {
        dev.destroy_shader_module(module, None);
        dev.destroy_pipeline_layout(layout, None);
        dev.destroy_descriptor_set_layout(set_layout, None);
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
        let spec: Specialization = spec.into();
        let info = ctx.info();
        if spirv.len() < 5 || spirv[0] != SPIRV_MAGIC {
            return Err(usage(
                "the shader code is not SPIR-V (bad magic number or too short)",
            ));
        }
        if !push_constant_bytes.is_multiple_of(4) {
            return Err(usage(format!(
                "push-constant size {push_constant_bytes} is not a multiple of 4"
            )));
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
                return Err(usage(format!(
                    "specialization constant_id {id} given twice"
                )));
            }
        }
        let shared = ctx.shared.clone();
        let dev = &shared.device;

        let bindings: Vec<_> = (0..n_storage_buffers)
            .map(|b| {
                vk::DescriptorSetLayoutBinding::default()
                    .binding(b)
                    .descriptor_type(vk::DescriptorType::STORAGE_BUFFER)
                    .descriptor_count(1)
                    .stage_flags(vk::ShaderStageFlags::COMPUTE)
            })
            .collect();
        let dsl_info = vk::DescriptorSetLayoutCreateInfo::default().bindings(&bindings);
        // SAFETY (this block): valid device and create infos; on failure, what was created is
        // destroyed by destroy_parts.
        let set_layout = unsafe { dev.create_descriptor_set_layout(&dsl_info, None) }
            .vk("vkCreateDescriptorSetLayout")?;
        let ranges = [vk::PushConstantRange::default()
            .stage_flags(vk::ShaderStageFlags::COMPUTE)
            .offset(0)
            .size(push_constant_bytes)];
        let set_layouts = [set_layout];
        let mut pl_info = vk::PipelineLayoutCreateInfo::default().set_layouts(&set_layouts);
        if push_constant_bytes > 0 {
            pl_info = pl_info.push_constant_ranges(&ranges);
        }
        let layout = match unsafe { dev.create_pipeline_layout(&pl_info, None) } {
            Ok(l) => l,
            Err(e) => {
                destroy_parts(
                    dev,
                    set_layout,
                    vk::PipelineLayout::null(),
                    vk::ShaderModule::null(),
                );
                return Err(GpuError::Vulkan {
                    call: "vkCreatePipelineLayout",
                    result: e,
                });
            }
        };
        let module = match unsafe {
            dev.create_shader_module(&vk::ShaderModuleCreateInfo::default().code(spirv), None)
        } {
            Ok(m) => m,
            Err(e) => {
                destroy_parts(dev, set_layout, layout, vk::ShaderModule::null());
                return Err(GpuError::Vulkan {
                    call: "vkCreateShaderModule",
                    result: e,
                });
            }
        };
        let spec_info = vk::SpecializationInfo::default()
            .map_entries(&spec.entries)
            .data(&spec.data);
        let stage = vk::PipelineShaderStageCreateInfo::default()
            .stage(vk::ShaderStageFlags::COMPUTE)
            .module(module)
            .name(c"main")
            .specialization_info(&spec_info);
        let ci = [vk::ComputePipelineCreateInfo::default()
            .stage(stage)
            .layout(layout)];
        let created = unsafe { dev.create_compute_pipelines(ctx.pipeline_cache, &ci, None) };
        // The module is only needed during pipeline creation.
        unsafe { dev.destroy_shader_module(module, None) };
        let pipeline = match created {
            Ok(p) => p[0],
            Err((_, e)) => {
                destroy_parts(dev, set_layout, layout, vk::ShaderModule::null());
                return Err(GpuError::Vulkan {
                    call: "vkCreateComputePipelines",
                    result: e,
                });
            }
        };
        Ok(ComputePipeline {
            shared,
            set_layout,
            layout,
            pipeline,
            n_storage_buffers,
            push_constant_bytes,
        })
    }

    pub fn n_storage_buffers(&self) -> u32 {
        self.n_storage_buffers
    }
    pub fn push_constant_bytes(&self) -> u32 {
        self.push_constant_bytes
    }
    pub fn handle(&self) -> vk::Pipeline {
        self.pipeline
    }
}

impl Drop for ComputePipeline {
    fn drop(&mut self) {
        // SAFETY: dispatch::run waits for completion, so the pipeline is idle.
        unsafe { self.shared.device.destroy_pipeline(self.pipeline, None) };
        destroy_parts(
            &self.shared.device,
            self.set_layout,
            self.layout,
            vk::ShaderModule::null(),
        );
    }
}
