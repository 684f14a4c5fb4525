//! `GpuContext`: the device plus its queue, command pool and pipeline cache, and the options
//! that choose them. Creation steps live in instance.rs and device.rs.

use super::device::{choose_device, create_device, DeviceInfo, DeviceInner};
use super::error::{GpuError, VkCall};
pub use super::instance::Validation;
use super::instance::{create_instance, env_flag, pin_driver, vulkan_env_lock, Messages};
use super::pipeline_cache::create_pipeline_cache;
use super::shader_object::ShaderObjects;
use crate::base::fsutil::write_atomic_in_new_dirs;
use ash::vk;
use std::path::PathBuf;
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::Instant;

#[derive(Debug, Clone, Default)]
pub struct ContextOptions {
    /// Decimal index into the device list, or a case-insensitive substring of the device name.
    /// `None`: pin lavapipe when nothing else is configured, prefer a CPU device.
    pub gpu: Option<String>,
    /// Raised to at least `IfAvailable` by the environment variable `SHADELAB_VALIDATION=1`.
    pub validation: Validation,
    /// VkPipelineCache file: loaded when present and valid for this device, written by
    /// `GpuContext::save_pipeline_cache`.
    pub pipeline_cache: Option<PathBuf>,
    /// Where shader objects' driver binaries are kept (`<key>.sob`, pruned with the SPIR-V
    /// cache it normally shares); None keeps none.
    pub shader_binaries: Option<PathBuf>,
    /// Compute pipelines even where the device offers shader objects (to measure them; also
    /// `SHADELAB_COMPUTE_PIPELINES=1`, should a driver's shader objects misbehave). With the
    /// validation layer on, pipelines are used anyway: Debian 12's layer (1.3.239) predates
    /// VK_EXT_shader_object and would report every dispatch as unbound.
    pub compute_pipelines: bool,
    /// The longest one submission may take (the CLI's `--timeout`); None: derived from each
    /// submission's work (`timeout::WaitLimit::for_work`).
    pub timeout: Option<std::time::Duration>,
}

/// Queue and command pool: both need external synchronisation, hence one mutex.
pub(crate) struct Submission {
    pub(crate) queue: vk::Queue,
    pub(crate) command_pool: vk::CommandPool,
}

pub struct GpuContext {
    pub(crate) shared: Arc<DeviceInner>,
    pub(crate) submission: Mutex<Submission>,
    pub(crate) pipeline_cache: vk::PipelineCache,
    pipeline_cache_path: Option<PathBuf>,
    physical_device: vk::PhysicalDevice,
    instance: ash::Instance,
    info: DeviceInfo,
    messages: Option<Messages>,
    creation_ms: f64,
    timeout: Option<std::time::Duration>,
}

impl Drop for GpuContext {
    fn drop(&mut self) {
        // A wait that ran out: waiting for idle would hang (timeout.rs).
        if super::timeout::is_abandoned() {
            return;
        }
        let sub = self.submission.get_mut().unwrap_or_else(|p| p.into_inner());
        // SAFETY: waiting for idle first, so neither object is in use.
        unsafe {
            let _ = self.shared.device.device_wait_idle();
            self.shared.device.destroy_command_pool(sub.command_pool, None);
            self.shared.device.destroy_pipeline_cache(self.pipeline_cache, None);
        }
    }
}

impl std::fmt::Debug for GpuContext {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("GpuContext").field("info", &self.info).field("validation", &self.validation_enabled()).finish_non_exhaustive()
    }
}

impl GpuContext {
    /// Create instance and device. Takes `vulkan_env_lock()` for the whole creation.
    pub fn new(opts: &ContextOptions) -> Result<GpuContext, GpuError> {
        let guard = vulkan_env_lock();
        Self::new_with_env_lock(opts, &guard)
    }

    /// As `new`, for a caller that already holds `vulkan_env_lock()` (e.g. to set
    /// VK_DRIVER_FILES for a test without racing other threads).
    pub fn new_with_env_lock(opts: &ContextOptions, _lock: &MutexGuard<'static, ()>) -> Result<GpuContext, GpuError> {
        let start = Instant::now();
        let mut validation = opts.validation;
        if env_flag("SHADELAB_VALIDATION") && validation == Validation::Off {
            validation = Validation::IfAvailable;
        }
        if validation == Validation::Never {
            validation = Validation::Off;
        }
        // An empty name means no preference, like None.
        let gpu = opts.gpu.as_deref().map(str::trim).filter(|s| !s.is_empty());
        pin_driver(gpu);

        // SAFETY: loading libvulkan runs its initialisers; nothing else to uphold.
        let entry = unsafe { ash::Entry::load() }
            .map_err(|e| GpuError::NoDriver { detail: format!("cannot load the Vulkan loader (libvulkan.so.1): {e}") })?;
        let instance_owner = create_instance(entry, validation)?;
        let instance = instance_owner.instance.clone();

        let (cand, family) = choose_device(&instance, gpu)?;
        let cand = &cand;
        let objects = !opts.compute_pipelines && !env_flag("SHADELAB_COMPUTE_PIPELINES") && instance_owner.messages.is_none();
        let (device, info, memory_properties, binary_id) = create_device(&instance, instance_owner.api_version, cand, family, objects)?;
        let debug_utils = instance_owner.debug.as_ref().map(|_| ash::ext::debug_utils::Device::new(&instance, &device));
        let host_memory = (info.host_import_alignment > 0).then(|| ash::ext::external_memory_host::Device::new(&instance, &device));
        let shader_objects = binary_id.map(|id| ShaderObjects::new(&instance, &device, id, opts.shader_binaries.clone()));
        let messages = instance_owner.messages.as_deref().cloned();
        let shared = Arc::new(DeviceInner {
            device,
            memory_properties,
            buffer_device_address: info.buffer_device_address,
            non_coherent_atom_size: info.non_coherent_atom_size,
            max_memory_allocation_size: info.max_memory_allocation_size,
            debug_utils,
            host_memory,
            shader_objects,
            _instance: instance_owner,
        });
        let dev = &shared.device;

        // SAFETY: family index was validated above; queue 0 exists (we asked for one).
        let queue = unsafe { dev.get_device_queue(family, 0) };
        let pool_info = vk::CommandPoolCreateInfo::default().queue_family_index(family).flags(vk::CommandPoolCreateFlags::TRANSIENT);
        // SAFETY: valid device. On error `shared` drops and destroys device and instance.
        let command_pool = unsafe { dev.create_command_pool(&pool_info, None) }.vk("vkCreateCommandPool")?;
        let pipeline_cache = match create_pipeline_cache(dev, &cand.props, opts.pipeline_cache.as_deref()) {
            Ok(c) => c,
            Err(e) => {
                // SAFETY: pool unused so far.
                unsafe { dev.destroy_command_pool(command_pool, None) };
                return Err(e);
            }
        };
        shared.set_name(command_pool, "shadelab command pool");
        Ok(GpuContext {
            submission: Mutex::new(Submission { queue, command_pool }),
            pipeline_cache,
            pipeline_cache_path: opts.pipeline_cache.clone(),
            physical_device: cand.handle,
            instance,
            info,
            messages,
            creation_ms: start.elapsed().as_secs_f64() * 1e3,
            timeout: opts.timeout,
            shared,
        })
    }

    pub fn info(&self) -> &DeviceInfo {
        &self.info
    }

    /// Wall time `new` took (loader, instance, device, pool, pipeline cache), in ms.
    pub fn creation_ms(&self) -> f64 {
        self.creation_ms
    }

    /// How long a submission of `units` of work (items x lights x terms) running `user_code`
    /// may take: the fixed `ContextOptions::timeout`, else derived from the work.
    pub fn wait_limit(&self, units: u64, user_code: &[String]) -> super::WaitLimit {
        super::WaitLimit::for_work(units, user_code, self.timeout)
    }

    pub fn validation_enabled(&self) -> bool {
        self.messages.is_some()
    }

    /// The shared message list (for tests that check messages after the context is gone).
    #[cfg(test)]
    pub(crate) fn message_sink(&self) -> Option<Messages> {
        self.messages.clone()
    }

    /// Drains the WARNING and ERROR messages the validation layer (and loader) reported.
    pub fn take_validation_messages(&self) -> Vec<String> {
        match &self.messages {
            Some(m) => std::mem::take(&mut *m.lock().unwrap_or_else(|p| p.into_inner())),
            None => Vec::new(),
        }
    }

    /// Writes the pipeline cache to `ContextOptions::pipeline_cache` (atomically); a no-op
    /// without a path.
    pub fn save_pipeline_cache(&self) -> Result<(), GpuError> {
        let Some(path) = &self.pipeline_cache_path else {
            return Ok(());
        };
        // SAFETY: the cache is internally synchronised.
        let data = unsafe { self.shared.device.get_pipeline_cache_data(self.pipeline_cache) }.vk("vkGetPipelineCacheData")?;
        // Unchanged (always so on lavapipe, whose cache is a bare header): no write.
        // A file there that is no pipeline cache (someone else's) is not written over.
        if std::fs::read(path).is_ok_and(|old| old == data || !super::pipeline_cache::is_pipeline_cache(&old)) {
            return Ok(());
        }
        write_atomic_in_new_dirs(path, &data).map_err(|cause| GpuError::Io {
            what: "cannot write the pipeline cache",
            path: path.clone(),
            cause,
        })
    }

    /// Raw handles for code that needs Vulkan beyond this module (tests, experiments).
    pub fn ash_device(&self) -> &ash::Device {
        &self.shared.device
    }
    pub fn ash_instance(&self) -> &ash::Instance {
        &self.instance
    }
    pub fn physical_device(&self) -> vk::PhysicalDevice {
        self.physical_device
    }
}
