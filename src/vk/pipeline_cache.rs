//! VkPipelineCache persistence: a cache file is only handed to the driver when its header
//! names exactly this device (some drivers crash on foreign data).

use super::error::{GpuError, VkCall};
use ash::vk;
use std::path::Path;

/// Size of VkPipelineCacheHeaderVersionOne.
const CACHE_HEADER_LEN: usize = 32;

/// True when `data` starts with a version-one header for exactly this device. Foreign or
/// corrupt files are not handed to the driver (some drivers crash on them).
fn pipeline_cache_matches(data: &[u8], props: &vk::PhysicalDeviceProperties) -> bool {
    if data.len() < CACHE_HEADER_LEN {
        return false;
    }
    let word = |i: usize| u32::from_le_bytes(data[i * 4..i * 4 + 4].try_into().unwrap());
    word(0) as usize >= CACHE_HEADER_LEN
        && word(1) == vk::PipelineCacheHeaderVersion::ONE.as_raw() as u32
        && word(2) == props.vendor_id
        && word(3) == props.device_id
        && data[16..32] == props.pipeline_cache_uuid
}

/// True when `data` starts with a version-one pipeline cache header of any device: a file
/// the pipeline cache wrote (and may replace).
pub(crate) fn is_pipeline_cache(data: &[u8]) -> bool {
    data.len() >= CACHE_HEADER_LEN
        && u32::from_le_bytes(data[0..4].try_into().unwrap()) as usize >= CACHE_HEADER_LEN
        && u32::from_le_bytes(data[4..8].try_into().unwrap()) == vk::PipelineCacheHeaderVersion::ONE.as_raw() as u32
}

pub(crate) fn create_pipeline_cache(
    dev: &ash::Device,
    props: &vk::PhysicalDeviceProperties,
    path: Option<&Path>,
) -> Result<vk::PipelineCache, GpuError> {
    let data = path.and_then(|p| std::fs::read(p).ok()).filter(|d| pipeline_cache_matches(d, props)).unwrap_or_default();
    let create = |bytes: &[u8]| {
        let ci = vk::PipelineCacheCreateInfo::default().initial_data(bytes);
        // SAFETY: valid device; data was checked against this device's header.
        unsafe { dev.create_pipeline_cache(&ci, None) }
    };
    match create(&data) {
        Ok(c) => Ok(c),
        // A driver may still reject a file with a matching header: start empty.
        Err(_) if !data.is_empty() => create(&[]).vk("vkCreatePipelineCache"),
        Err(e) => Err(GpuError::Vulkan { call: "vkCreatePipelineCache", result: e }),
    }
}

#[cfg(test)]
mod tests {
    /// A header of the layout the Vulkan spec gives (length, version one, vendor, device,
    /// UUID) is a pipeline cache; a user's text of that length is not.
    #[test]
    fn only_pipeline_cache_headers_are_ours() {
        let mut h = 32u32.to_le_bytes().to_vec();
        h.extend(1u32.to_le_bytes());
        h.extend([0x10u8; 24]);
        assert!(super::is_pipeline_cache(&h));
        assert!(!super::is_pipeline_cache(b"my notes, thirty-two bytes long!"));
        assert!(!super::is_pipeline_cache(&h[..31]));
    }
}
