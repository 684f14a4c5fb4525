//! Compute shaders as shader objects (VK_EXT_shader_object) where the device offers them, and
//! their driver binaries kept on disk beside the SPIR-V cache.
//!
//! Why: lavapipe turns SPIR-V into a compute pipeline in 4-30 ms per shader (SPIR-V to NIR and
//! NIR's optimisation loops; its VkPipelineCache keeps nothing), on the critical path of every
//! fresh `render`. A shader object made from the binary lavapipe hands back (its serialised,
//! specialised NIR) takes about 0.5 ms. The binary is valid for one driver build
//! (shaderBinaryUUID, shaderBinaryVersion): both are part of the key, and a binary the driver
//! refuses anyway is dropped and made anew from SPIR-V.

use super::error::{GpuError, VkCall};
use super::specialization::Specialization;
use crate::base::cache;
use ash::vk;
use std::path::PathBuf;

/// First bytes of a binary entry (the layout of compile.rs's SPIR-V entries).
const BINARY_MAGIC: &[u8; 16] = b"shadelab-sob v1\n";

/// The device's shader-object functions and binary identity, and where binaries are kept.
pub(crate) struct ShaderObjects {
    pub(crate) fns: ash::ext::shader_object::Device,
    /// shaderBinaryUUID, then shaderBinaryVersion (little-endian).
    binary_id: [u8; 20],
    dir: Option<PathBuf>,
}

/// What a compute shader object is made of.
pub(crate) struct ShaderSource<'a> {
    pub(crate) spirv: &'a [u32],
    pub(crate) spec: &'a Specialization,
    pub(crate) set_layout: vk::DescriptorSetLayout,
    pub(crate) n_storage_buffers: u32,
    pub(crate) n_uniform_buffers: u32,
    pub(crate) push_constant_bytes: u32,
}

impl ShaderObjects {
    pub(crate) fn new(instance: &ash::Instance, device: &ash::Device, binary_id: [u8; 20], dir: Option<PathBuf>) -> ShaderObjects {
        ShaderObjects { fns: ash::ext::shader_object::Device::new(instance, device), binary_id, dir }
    }

    /// Hex sha256 over everything the binary depends on.
    fn key(&self, s: &ShaderSource) -> String {
        let (entries, data) = s.spec.parts();
        // Uniform bindings only where there are some: the keys of the others are unchanged.
        let uniforms = (s.n_uniform_buffers > 0).then_some(s.n_uniform_buffers);
        let layout: Vec<u8> = [s.n_storage_buffers, s.push_constant_bytes].into_iter().chain(uniforms).flat_map(u32::to_le_bytes).collect();
        let map: Vec<u8> = entries.iter().flat_map(|e| [e.constant_id, e.offset, e.size as u32]).flat_map(u32::to_le_bytes).collect();
        cache::key_of(&[&self.binary_id, &layout, &map, data, bytemuck::cast_slice(s.spirv)])
    }

    /// The shader object of `s`, from its kept binary where one is valid (then `true`), else
    /// from SPIR-V (its binary then kept for the next process). A binary the driver refuses
    /// is removed, to be made anew.
    pub(crate) fn create(&self, s: &ShaderSource) -> Result<(vk::ShaderEXT, bool), GpuError> {
        let key = self.key(s);
        let path = self.dir.as_ref().map(|d| d.join(format!("{key}.sob")));
        let set_layouts = [s.set_layout];
        let ranges = [vk::PushConstantRange::default().stage_flags(vk::ShaderStageFlags::COMPUTE).size(s.push_constant_bytes)];
        let info = vk::ShaderCreateInfoEXT::default().stage(vk::ShaderStageFlags::COMPUTE).name(c"main").set_layouts(&set_layouts);
        let info = if s.push_constant_bytes > 0 { info.push_constant_ranges(&ranges) } else { info };
        if let Some((p, binary)) = path.as_ref().and_then(|p| Some((p, cache::read(p, BINARY_MAGIC, &key)?))) {
            // The binary must be 16-byte aligned (VUID-VkShaderCreateInfoEXT-pCode-08492).
            let mut aligned = vec![0u128; binary.len().div_ceil(16)];
            let code = &mut bytemuck::cast_slice_mut::<u128, u8>(&mut aligned)[..binary.len()];
            code.copy_from_slice(&binary);
            // SAFETY: the driver checks the binary's identity and refuses what it cannot use.
            match unsafe { self.fns.create_shaders(&[info.code_type(vk::ShaderCodeTypeEXT::BINARY).code(code)], None) } {
                Ok(v) => return Ok((v[0], true)),
                Err(_) => {
                    let _ = std::fs::remove_file(p);
                }
            }
        }
        let (entries, data) = s.spec.parts();
        let spec = vk::SpecializationInfo::default().map_entries(entries).data(data);
        let info = info.code_type(vk::ShaderCodeTypeEXT::SPIRV).code(bytemuck::cast_slice(s.spirv)).specialization_info(&spec);
        // SAFETY: checked SPIR-V, a live set layout of this device.
        let shader = unsafe { self.fns.create_shaders(&[info], None) }.map(|v| v[0]).map_err(|(_, e)| e).vk("vkCreateShadersEXT")?;
        if let Some(p) = &path {
            // SAFETY: a shader of this device.
            if let Ok(binary) = unsafe { self.fns.get_shader_binary_data(shader) } {
                cache::store(p, BINARY_MAGIC, &key, &binary);
            }
        }
        Ok((shader, false))
    }

    /// SAFETY: `shader` belongs to this device and no submitted work uses it.
    pub(crate) unsafe fn destroy(&self, shader: vk::ShaderEXT) {
        unsafe { self.fns.destroy_shader(shader, None) };
    }
}
