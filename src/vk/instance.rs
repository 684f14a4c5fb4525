//! Loader and instance: driver pinning, the Vulkan environment lock, the validation layer and
//! its debug messenger.

use super::error::{GpuError, VkCall};
use ash::vk;
use std::ffi::{c_void, CStr};
use std::path::Path;
use std::sync::{Arc, Mutex, MutexGuard};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Validation {
    #[default]
    Off,
    /// Enable VK_LAYER_KHRONOS_validation when installed, else run without it.
    IfAvailable,
    /// Fail with `MissingFeature` when the layer is not installed.
    Required,
    /// Off even when SHADELAB_VALIDATION=1 asks for it: for tests that hand the driver input the
    /// layer itself cannot survive (it crashes on a module with no entry point).
    Never,
}

pub(crate) fn version_string(v: u32) -> String {
    format!("{}.{}.{}", vk::api_version_major(v), vk::api_version_minor(v), vk::api_version_patch(v))
}

/// Mesa's CPU driver as the system installs it: Mesa 22 names its manifest
/// lvp_icd.x86_64.json, Mesa 25 lvp_icd.json.
pub const SYSTEM_LAVAPIPE_ICDS: [&str; 2] = ["/usr/share/vulkan/icd.d/lvp_icd.x86_64.json", "/usr/share/vulkan/icd.d/lvp_icd.json"];

/// The lavapipe pinned by default, so that instance creation does not probe other ICDs
/// (Intel/Radeon ICDs on machines without those GPUs cost time and print noise): the
/// project-local Mesa 25 copy that `make` puts in target/mesa25 (tools/mesa-local.sh) when it
/// lies beside this executable (target/release/shadelab, or target/release/deps/* for tests),
/// unless SHADELAB_SYSTEM_MESA=1; else the system's.
pub fn lavapipe_icd() -> Option<std::path::PathBuf> {
    let local = (!env_flag("SHADELAB_SYSTEM_MESA")).then(|| std::env::current_exe().ok()).flatten().into_iter().flat_map(|exe| {
        let dir = exe.parent().map(Path::to_path_buf).unwrap_or_default();
        [dir.join("../mesa25/lvp_icd.json"), dir.join("../../mesa25/lvp_icd.json")]
    });
    local.filter_map(|p| p.canonicalize().ok()).chain(SYSTEM_LAVAPIPE_ICDS.iter().map(std::path::PathBuf::from)).find(|p| p.is_file())
}
pub const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";
/// Upper bound on stored validation messages, so a message storm cannot exhaust memory.
const MAX_MESSAGES: usize = 10_000;

/// Serialises everything that reads or writes the Vulkan loader's environment variables
/// (VK_DRIVER_FILES is read by the C loader with getenv, which is not safe against a
/// concurrent setenv). `GpuContext::new` takes it; code that changes such variables (tests)
/// should hold it while doing so and call `GpuContext::new_with_env_lock`.
pub fn vulkan_env_lock() -> MutexGuard<'static, ()> {
    static LOCK: Mutex<()> = Mutex::new(());
    LOCK.lock().unwrap_or_else(|poisoned| poisoned.into_inner())
}

pub(crate) type Messages = Arc<Mutex<Vec<String>>>;

/// Instance plus the debug messenger; destroyed after the device (see `DeviceInner`).
pub(crate) struct InstanceOwner {
    pub(crate) instance: ash::Instance,
    /// The apiVersion the instance was created with.
    pub(crate) api_version: u32,
    pub(crate) debug: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    /// Target of the messenger's user-data pointer; must outlive the messenger.
    pub(crate) messages: Option<Box<Messages>>,
    /// Keeps libvulkan loaded until the instance is gone.
    _entry: ash::Entry,
}

impl Drop for InstanceOwner {
    fn drop(&mut self) {
        // Its device was abandoned, not destroyed (timeout.rs).
        if super::timeout::is_abandoned() {
            return;
        }
        // SAFETY: the device (if any) was destroyed by DeviceInner::drop before this runs.
        unsafe {
            if let Some((loader, messenger)) = &self.debug {
                loader.destroy_debug_utils_messenger(*messenger, None);
            }
            self.instance.destroy_instance(None);
        }
    }
}

unsafe extern "system" fn debug_callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut c_void,
) -> vk::Bool32 {
    // Never unwind into C: a panic here would abort the process.
    let _ = std::panic::catch_unwind(|| {
        if data.is_null() || user.is_null() {
            return;
        }
        // SAFETY: the layer passes valid data; `user` is the Box<Messages> in InstanceOwner.
        let (text, id, messages) = unsafe {
            let d = &*data;
            let text = d.message_as_c_str().map(|c| c.to_string_lossy().into_owned()).unwrap_or_default();
            let id = d.message_id_name_as_c_str().map(|c| c.to_string_lossy().into_owned());
            (text, id, &*(user as *const Messages))
        };
        let sev = if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) { "ERROR" } else { "WARNING" };
        let line = match id {
            Some(id) => format!("[{sev} {types:?}] {id}: {text}"),
            None => format!("[{sev} {types:?}] {text}"),
        };
        let mut m = messages.lock().unwrap_or_else(|p| p.into_inner());
        if m.len() < MAX_MESSAGES {
            m.push(line);
        }
    });
    vk::FALSE
}

pub(crate) fn env_flag(name: &str) -> bool {
    std::env::var(name).map(|v| matches!(v.trim(), "1" | "true" | "yes" | "on")).unwrap_or(false)
}

/// Describes the loader's driver configuration for NoDriver messages.
pub(crate) fn driver_env() -> String {
    let show = |k: &str| match std::env::var(k) {
        Ok(v) => format!("{k}={v}"),
        Err(_) => format!("{k} unset"),
    };
    format!("{}, {}", show("VK_DRIVER_FILES"), show("VK_ICD_FILENAMES"))
}

/// Pin lavapipe unless the user configured drivers or asked for a specific device.
/// Called with the env lock held.
pub(crate) fn pin_driver(gpu: Option<&str>) {
    let configured = std::env::var_os("VK_DRIVER_FILES").is_some() || std::env::var_os("VK_ICD_FILENAMES").is_some();
    // The ICD this process pinned itself (None: it pinned nothing), so that an explicit `gpu`
    // choice can undo exactly that pin.
    static PIN: Mutex<Option<std::ffi::OsString>> = Mutex::new(None);
    let mut pin = PIN.lock().unwrap_or_else(|p| p.into_inner());
    match gpu {
        None if !configured => {
            if let Some(icd) = lavapipe_icd() {
                std::env::set_var("VK_DRIVER_FILES", &icd);
                // The system Mesa's implicit device-select layer has no business with a
                // pinned CPU driver (and may not match a newer local Mesa).
                std::env::set_var("NODEVICE_SELECT", "1");
                *pin = Some(icd.into_os_string());
            }
        }
        Some(_) if pin.is_some() => {
            // An explicit choice must see every driver, not the pin an earlier context set.
            let ours = pin.take();
            if std::env::var_os("VK_DRIVER_FILES") == ours {
                std::env::remove_var("VK_DRIVER_FILES");
                std::env::remove_var("NODEVICE_SELECT");
            }
        }
        None if lavapipe_only() && std::env::var_os("NODEVICE_SELECT").is_none() => {
            // The same for drivers the caller pinned to lavapipe alone (`make`'s MESA_ENV):
            // loading the layer cost 1-3 ms of every start-up.
            std::env::set_var("NODEVICE_SELECT", "1");
        }
        _ => {}
    }
}

/// VK_DRIVER_FILES (or VK_ICD_FILENAMES) names lavapipe manifests only.
pub(crate) fn lavapipe_only() -> bool {
    let Some(list) = std::env::var_os("VK_DRIVER_FILES").or_else(|| std::env::var_os("VK_ICD_FILENAMES")) else { return false };
    let mut files = std::env::split_paths(&list).filter(|p| !p.as_os_str().is_empty()).peekable();
    files.peek().is_some() && files.all(|p| p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("lvp_icd")))
}

pub(crate) fn create_instance(entry: ash::Entry, validation: Validation) -> Result<InstanceOwner, GpuError> {
    // SAFETY: plain queries on a loaded entry.
    let loader_version = unsafe { entry.try_enumerate_instance_version() }.ok().flatten().unwrap_or(vk::API_VERSION_1_0);
    if loader_version < vk::API_VERSION_1_1 {
        return Err(GpuError::NoDriver {
            detail: format!("the Vulkan loader only offers {}; 1.1 is needed", version_string(loader_version)),
        });
    }
    let api = loader_version.min(vk::API_VERSION_1_3);

    let mut use_validation = false;
    if validation != Validation::Off {
        let layers = unsafe { entry.enumerate_instance_layer_properties() }.unwrap_or_default();
        let has_layer = layers.iter().any(|l| l.layer_name_as_c_str() == Ok(VALIDATION_LAYER));
        // debug_utils may come from the loader/ICD or from the layer itself.
        let has_debug_utils = |layer: Option<&CStr>| {
            unsafe { entry.enumerate_instance_extension_properties(layer) }
                .unwrap_or_default()
                .iter()
                .any(|e| e.extension_name_as_c_str() == Ok(ash::ext::debug_utils::NAME))
        };
        use_validation = has_layer && (has_debug_utils(None) || has_debug_utils(Some(VALIDATION_LAYER)));
        if !use_validation && validation == Validation::Required {
            return Err(GpuError::MissingFeature {
                feature: "VK_LAYER_KHRONOS_validation with VK_EXT_debug_utils (install vulkan-validationlayers)".into(),
                device: "this Vulkan installation".into(),
            });
        }
    }

    let app = vk::ApplicationInfo::default().application_name(c"shadelab").application_version(1).engine_name(c"shadelab").api_version(api);
    let layers = [VALIDATION_LAYER.as_ptr()];
    let exts = [ash::ext::debug_utils::NAME.as_ptr()];
    let messages: Option<Box<Messages>> = use_validation.then(|| Box::new(Arc::new(Mutex::new(Vec::new()))));
    let user_data = messages.as_ref().map_or(std::ptr::null_mut(), |b| &**b as *const Messages as *mut c_void);
    let mut messenger_info = vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR)
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(debug_callback))
        .user_data(user_data);
    let mut create = vk::InstanceCreateInfo::default().application_info(&app);
    if use_validation {
        // Chained messenger: also catches messages from vkCreateInstance/vkDestroyInstance.
        create = create.enabled_layer_names(&layers).enabled_extension_names(&exts).push_next(&mut messenger_info);
    }
    // SAFETY: all pointers in `create` outlive the call.
    let instance = unsafe { entry.create_instance(&create, None) }.map_err(|e| match e {
        vk::Result::ERROR_INCOMPATIBLE_DRIVER | vk::Result::ERROR_INITIALIZATION_FAILED => {
            GpuError::NoDriver {
                detail: format!(
                    "vkCreateInstance failed with {e:?}: no usable Vulkan driver ({})",
                    driver_env()
                ),
            }
        }
        // The loader answers a malformed driver manifest (JSON) with "out of host memory".
        vk::Result::ERROR_OUT_OF_HOST_MEMORY if std::env::var_os("VK_DRIVER_FILES").is_some() || std::env::var_os("VK_ICD_FILENAMES").is_some() => GpuError::NoDriver {
            detail: format!(
                "vkCreateInstance failed with {e:?}, which the Vulkan loader also reports for a driver manifest it cannot parse: check the JSON files named by {}",
                driver_env()
            ),
        },
        other => GpuError::Vulkan {
            call: "vkCreateInstance",
            result: other,
        },
    })?;
    let mut owner = InstanceOwner { instance, api_version: api, debug: None, messages, _entry: entry };
    if use_validation {
        let loader = ash::ext::debug_utils::Instance::new(&owner._entry, &owner.instance);
        // SAFETY: valid instance with debug_utils enabled; user data outlives the messenger.
        let messenger = unsafe { loader.create_debug_utils_messenger(&messenger_info, None) }.vk("vkCreateDebugUtilsMessengerEXT")?;
        owner.debug = Some((loader, messenger));
    }
    Ok(owner)
}
