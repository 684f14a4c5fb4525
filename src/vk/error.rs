//! The GPU layer's error (`GpuError`, defined in src/error.rs) and the helpers that make it.
//! One error type for the whole GPU layer. Every variant renders as a sentence a user can act
//! on: a bare `VkResult` ("ERROR_INCOMPATIBLE_DRIVER") tells nobody to install a driver.

pub use crate::error::GpuError;
use ash::vk;

/// `result.vk("vkCreateBuffer")?` turns an ash `VkResult` into a `GpuError::Vulkan`.
pub(crate) trait VkCall<T> {
    fn vk(self, call: &'static str) -> Result<T, GpuError>;
}

impl<T> VkCall<T> for Result<T, vk::Result> {
    fn vk(self, call: &'static str) -> Result<T, GpuError> {
        self.map_err(|result| GpuError::Vulkan { call, result })
    }
}

pub(crate) fn usage(detail: impl Into<String>) -> GpuError {
    GpuError::Usage { detail: detail.into() }
}
