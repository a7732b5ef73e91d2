//! The Vulkan instance: loader, optional validation (core + synchronization + best
//! practices through VK_EXT_validation_features) and the debug messenger with its canary.

use super::debug::{messenger_info, ValidationCanary};
use super::error::{GpuError, GpuResult, VkContext};
use ash::vk;
use std::ffi::{c_char, CStr};
use std::sync::Arc;

pub const VALIDATION_LAYER: &CStr = c"VK_LAYER_KHRONOS_validation";

/// Creation parameters of an [`Instance`].
#[derive(Clone, Debug, Default)]
pub struct InstanceDesc {
    /// Enable the Khronos validation layer; fails if it is not installed.
    pub validation: bool,
    /// Extra instance extensions, e.g. those a window surface needs.
    pub extensions: Vec<&'static CStr>,
}

pub struct Instance {
    pub entry: ash::Entry,
    pub raw: ash::Instance,
    debug_utils: Option<(ash::ext::debug_utils::Instance, vk::DebugUtilsMessengerEXT)>,
    /// Shared so the pointer handed to the callback stays put, and so a test can read the
    /// count after the instance (and its leak reports) are gone.
    canary: Arc<ValidationCanary>,
    pub validation: bool,
}

impl Instance {
    pub fn new(desc: &InstanceDesc) -> GpuResult<Self> {
        // SAFETY: loading libvulkan runs its initialisers; we trust the system loader.
        let entry = unsafe { ash::Entry::load() }.map_err(|e| GpuError::Loader(e.to_string()))?;
        let canary = Arc::new(ValidationCanary::default());

        let mut layers: Vec<*const c_char> = Vec::new();
        let mut extensions: Vec<*const c_char> = desc.extensions.iter().map(|e| e.as_ptr()).collect();
        if desc.validation {
            if !layer_available(&entry, VALIDATION_LAYER)? {
                return Err(GpuError::Setup(
                    "validation requested but VK_LAYER_KHRONOS_validation is not installed \
                     (Debian/Ubuntu: apt-get install vulkan-validationlayers)"
                        .into(),
                ));
            }
            layers.push(VALIDATION_LAYER.as_ptr());
            extensions.push(ash::ext::debug_utils::NAME.as_ptr());
            extensions.push(ash::ext::validation_features::NAME.as_ptr());
        }

        let app_info = vk::ApplicationInfo::default()
            .application_name(c"illum")
            .application_version(vk::make_api_version(0, 0, 1, 0))
            .engine_name(c"illum")
            .api_version(vk::API_VERSION_1_2);
        let enables = [
            vk::ValidationFeatureEnableEXT::SYNCHRONIZATION_VALIDATION,
            vk::ValidationFeatureEnableEXT::BEST_PRACTICES,
        ];
        let mut features = vk::ValidationFeaturesEXT::default().enabled_validation_features(&enables);
        // Chained into vkCreateInstance too, so messages raised while the instance is created
        // and destroyed (leak reports) reach the canary.
        let mut messenger_ci = messenger_info(&*canary);
        let mut create_info = vk::InstanceCreateInfo::default()
            .application_info(&app_info)
            .enabled_layer_names(&layers)
            .enabled_extension_names(&extensions);
        if desc.validation {
            create_info = create_info.push_next(&mut features).push_next(&mut messenger_ci);
        }
        // SAFETY: every pointer in create_info refers to locals that outlive the call.
        let raw = unsafe { entry.create_instance(&create_info, None) }.ctx("vkCreateInstance")?;

        let debug_utils = if desc.validation {
            let loader = ash::ext::debug_utils::Instance::new(&entry, &raw);
            let info = messenger_info(&*canary);
            // SAFETY: the canary outlives the messenger (destroyed in Drop before it is freed).
            match unsafe { loader.create_debug_utils_messenger(&info, None) } {
                Ok(m) => Some((loader, m)),
                Err(result) => {
                    // SAFETY: nothing was created from this instance yet.
                    unsafe { raw.destroy_instance(None) };
                    return Err(GpuError::Vk { context: "vkCreateDebugUtilsMessengerEXT", result });
                }
            }
        } else {
            None
        };
        Ok(Self { entry, raw, debug_utils, canary, validation: desc.validation })
    }

    /// The validation messages counted so far (0 on a clean run, always 0 without validation).
    pub fn canary(&self) -> Arc<ValidationCanary> {
        self.canary.clone()
    }
}

fn layer_available(entry: &ash::Entry, name: &CStr) -> GpuResult<bool> {
    // SAFETY: plain enumeration call.
    let layers = unsafe { entry.enumerate_instance_layer_properties() }.ctx("vkEnumerateInstanceLayerProperties")?;
    Ok(layers.iter().any(|l| l.layer_name_as_c_str().is_ok_and(|n| n == name)))
}

impl Drop for Instance {
    fn drop(&mut self) {
        // SAFETY: every object created from this instance (devices, surfaces) holds an Arc
        // to it and is dropped first; our Arc of the canary is released after this returns.
        unsafe {
            if let Some((loader, messenger)) = self.debug_utils.take() {
                loader.destroy_debug_utils_messenger(messenger, None);
            }
            self.raw.destroy_instance(None);
        }
    }
}
