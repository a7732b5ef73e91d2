//! The debug-utils messenger callback and its canary.
//!
//! The callback never panics and never blocks: it counts every warning and error (apart from
//! the allowlist below) into atomics and keeps the first messages for the report. Tests and
//! `--validation` runs read the count; a clean run has zero.

use ash::vk;
use std::ffi::CStr;
use std::io::Write as _;
use std::sync::atomic::{AtomicU64, Ordering};
use std::sync::Mutex;

/// Messages that are inherent to validating at all, by message ID number, each with its reason.
const ALLOWLIST: &[(i32, &str)] = &[(
    // UNASSIGNED-BestPractices-vkCreateInstance-specialuse-extension-debugging: the layer's
    // best-practices check (Khronos validation layer 1.3.239) warns about every extension the
    // Vulkan registry marks special-use "debugging", which VK_EXT_debug_utils and
    // VK_EXT_validation_features are: exactly what validating requires.
    0x822806fa_u32 as i32,
    "enabling the debugging extensions themselves",
)];

/// UNASSIGNED-BestPractices-SuboptimalSwapchain: vkQueuePresentKHR returned VK_SUBOPTIMAL_KHR.
/// Counted like every message, and also apart, so the viewer can match each one against a
/// present it proved raced a window resize (see `app::presenter`).
pub const SUBOPTIMAL_SWAPCHAIN_ID: i32 = 0x441764b3;

/// How many messages we keep verbatim for the report; the count goes on past it.
const KEPT_MESSAGES: usize = 32;

/// Shared between the callback (through `p_user_data`) and the instance that owns it.
#[derive(Default)]
pub struct ValidationCanary {
    counted: AtomicU64,
    suboptimal: AtomicU64,
    messages: Mutex<Vec<String>>,
}

impl ValidationCanary {
    /// Warnings and errors seen so far, excluding allowlisted ones.
    pub fn count(&self) -> u64 {
        self.counted.load(Ordering::SeqCst)
    }

    /// How many of [`count`](Self::count) were SuboptimalSwapchain warnings.
    pub fn suboptimal_swapchain(&self) -> u64 {
        self.suboptimal.load(Ordering::SeqCst)
    }

    /// The first messages, verbatim.
    pub fn messages(&self) -> Vec<String> {
        match self.messages.lock() {
            Ok(m) => m.clone(),
            Err(poisoned) => poisoned.into_inner().clone(),
        }
    }

    fn record(&self, id: i32, text: String) {
        if ALLOWLIST.iter().any(|(allowed, _)| *allowed == id) {
            return;
        }
        self.counted.fetch_add(1, Ordering::SeqCst);
        if id == SUBOPTIMAL_SWAPCHAIN_ID {
            self.suboptimal.fetch_add(1, Ordering::SeqCst);
        }
        // try_lock: a callback must never block a driver thread.
        if let Ok(mut kept) = self.messages.try_lock() {
            if kept.len() < KEPT_MESSAGES {
                kept.push(text.clone());
            }
        }
        let _ = writeln!(std::io::stderr(), "[vulkan] {text}");
    }
}

/// The severities and types we subscribe to: every warning and error of every type.
pub fn messenger_info(canary: *const ValidationCanary) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING | vk::DebugUtilsMessageSeverityFlagsEXT::ERROR)
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(callback))
        .user_data(canary as *mut std::ffi::c_void)
}

unsafe extern "system" fn callback(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    types: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user: *mut std::ffi::c_void,
) -> vk::Bool32 {
    // A panic must not unwind into the driver: catch everything.
    let _ = std::panic::catch_unwind(|| {
        if user.is_null() || data.is_null() {
            return;
        }
        // SAFETY: `user` is the `ValidationCanary` owned by the `Instance`, which outlives the
        // messenger and the instance (it is freed after vkDestroyInstance); `data` is valid
        // for the duration of the callback by the Vulkan spec.
        let (canary, data) = unsafe { (&*(user as *const ValidationCanary), &*data) };
        let text = |p: *const std::ffi::c_char| {
            if p.is_null() {
                String::new()
            } else {
                // SAFETY: the strings, when non-null, are NUL-terminated and live for the callback.
                unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
            }
        };
        let line = format!("{severity:?} {types:?} [{}] {}", text(data.p_message_id_name), text(data.p_message));
        canary.record(data.message_id_number, line);
    });
    vk::FALSE
}
