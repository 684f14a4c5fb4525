//! One error type for the whole GPU layer. Every variant renders as a sentence a user can act
//! on: a bare `VkResult` ("ERROR_INCOMPATIBLE_DRIVER") tells nobody to install a driver.

use ash::vk;
use std::path::PathBuf;

#[derive(thiserror::Error, Debug)]
pub enum GpuError {
    /// The loader, the instance or the device list is missing: nothing to run shaders on.
    #[error(
        "no Vulkan driver/device found: {detail}\n\
         hint: install a Vulkan driver, e.g. `apt-get install mesa-vulkan-drivers libvulkan1` \
         (lavapipe, Mesa's CPU Vulkan driver), or use `--device cpu`"
    )]
    NoDriver { detail: String },

    /// `--gpu`/`ContextOptions::gpu` named a device that is not there.
    #[error("no Vulkan device matches {wanted:?}; available devices:\n{}", list_devices(available))]
    NoSuchDevice { wanted: String, available: Vec<String> },

    /// The device lacks something this operation needs (f64, a compute queue, a layer...).
    #[error("{feature} is not supported by {device}")]
    MissingFeature { feature: String, device: String },

    /// A Vulkan call failed; `call` is the entry point's name (e.g. "vkCreateBuffer").
    #[error("Vulkan call {call} failed: {result:?}\nhint: {}", vk_hint(*result))]
    Vulkan { call: &'static str, result: vk::Result },

    /// A GLSL compile error, mapped to the embedded source file (an included file when the
    /// error is in one) and its 1-based line (0 when glslang gives none).
    #[error("shader compile error in {file}:{line}: {message}")]
    Compile { file: String, line: u32, message: String },

    /// A `.brdf` file's compiled code does more than compute (explorer::confine).
    #[error(
        "{origin}: refused: {message}. A .brdf shader may only read its arguments, its parameters \
         and its locals, call its own functions and GLSL's built-ins, and return a colour"
    )]
    Confined { origin: String, message: String },

    #[error("{what} {}: {cause}", path.display())]
    Io { what: &'static str, path: PathBuf, cause: std::io::Error },

    /// A size over a device limit; the caller is expected to chunk the work.
    #[error("not enough memory: {:.2} GB needed for {what}, which could not be allocated", *bytes as f64 / 1e9)]
    OutOfHostMemory { what: String, bytes: usize },
    #[error("{what} is too large: {size} > limit {limit} (split the work into smaller chunks)")]
    TooLarge { what: String, size: u64, limit: u64 },

    /// The API was used in a way Vulkan forbids (misaligned offset, wrong push-constant size,
    /// binding count mismatch...). Caught here instead of becoming undefined behaviour.
    #[error("invalid GPU request: {detail}")]
    Usage { detail: String },

    /// A submission did not finish within its limit (`timeout::WaitLimit`); the device is
    /// abandoned (`timeout::abandoned`), the process should end.
    #[error(
        "the shader did not finish in {} s{}; the device was abandoned (raise the limit with --timeout SECONDS)",
        (seconds * 10.0).round() / 10.0,
        super::timeout::naming(user_code)
    )]
    Timeout { seconds: f64, user_code: Vec<String> },

    /// The Khronos validation layer reported problems (only when validation is on).
    #[error("the Vulkan validation layer reported {} message(s):\n{}", messages.len(), messages.join("\n"))]
    Validation { messages: Vec<String> },
}

fn list_devices(available: &[String]) -> String {
    if available.is_empty() {
        return "  (none)".into();
    }
    available.iter().map(|d| format!("  {d}")).collect::<Vec<_>>().join("\n")
}

/// What a user can do about a failed call; generic advice where Vulkan gives no clue.
fn vk_hint(result: vk::Result) -> &'static str {
    match result {
        vk::Result::ERROR_OUT_OF_HOST_MEMORY => "the host ran out of memory",
        vk::Result::ERROR_OUT_OF_DEVICE_MEMORY => "the device ran out of memory; use a smaller image or smaller chunks",
        vk::Result::ERROR_DEVICE_LOST => "the device was lost (driver crash or timeout); rerun with SHADELAB_VALIDATION=1",
        vk::Result::ERROR_INCOMPATIBLE_DRIVER | vk::Result::ERROR_INITIALIZATION_FAILED => {
            "the Vulkan driver could not be initialised; install mesa-vulkan-drivers or use --device cpu"
        }
        vk::Result::ERROR_LAYER_NOT_PRESENT => "a requested layer is missing; install vulkan-validationlayers or disable validation",
        vk::Result::ERROR_EXTENSION_NOT_PRESENT | vk::Result::ERROR_FEATURE_NOT_PRESENT => {
            "the driver lacks a required extension or feature; try another device (--gpu)"
        }
        vk::Result::ERROR_TOO_MANY_OBJECTS => "too many objects; use fewer, larger dispatches",
        vk::Result::ERROR_INVALID_SHADER_NV => "the driver rejected the shader module",
        _ => "rerun with SHADELAB_VALIDATION=1 for details",
    }
}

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
