//! The debug messenger: validation messages go to `log` and are counted per instance.
//!
//! The counter is the messenger's user data, so two instances (two tests) never share a count,
//! and the same create-info is chained into `vkCreateInstance` so messages about creating and
//! destroying the instance itself are counted too.

use ash::vk;
use std::ffi::{c_void, CStr};
use std::sync::atomic::{AtomicU32, Ordering};
use std::sync::Mutex;

/// How many validation errors and warnings one instance has reported, and their text.
#[derive(Debug, Default)]
pub struct ValidationCounts {
    errors: AtomicU32,
    warnings: AtomicU32,
    /// The text of every error and warning, kept so a failing test can show what went wrong.
    messages: Mutex<Vec<ValidationMessage>>,
}

#[derive(Clone, Debug)]
pub struct ValidationMessage {
    pub severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    /// The VUID or `SYNC-HAZARD-...` name, when the layer gives one.
    pub id: String,
    pub text: String,
}

impl ValidationCounts {
    pub fn errors(&self) -> u32 {
        self.errors.load(Ordering::SeqCst)
    }

    pub fn warnings(&self) -> u32 {
        self.warnings.load(Ordering::SeqCst)
    }

    pub fn messages(&self) -> Vec<ValidationMessage> {
        self.messages.lock().map(|m| m.clone()).unwrap_or_default()
    }

    /// The errors' ids and text, one per line, for a test's failure message.
    pub fn error_report(&self) -> String {
        self.messages()
            .iter()
            .filter(|m| m.severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR))
            .map(|m| format!("[{}] {}", m.id, m.text))
            .collect::<Vec<_>>()
            .join("\n")
    }

    fn record(&self, severity: vk::DebugUtilsMessageSeverityFlagsEXT, id: String, text: String) {
        if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
            self.errors.fetch_add(1, Ordering::SeqCst);
        } else if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING) {
            self.warnings.fetch_add(1, Ordering::SeqCst);
        } else {
            return;
        }
        if let Ok(mut messages) = self.messages.lock() {
            messages.push(ValidationMessage { severity, id, text });
        }
    }
}

/// The messenger create-info: warnings and errors of every type, counted into `counts`.
///
/// `counts` must outlive the instance and the messenger; `Instance` keeps it in an `Arc` that
/// is dropped only after both are destroyed.
pub fn messenger_info(counts: &ValidationCounts) -> vk::DebugUtilsMessengerCreateInfoEXT<'static> {
    vk::DebugUtilsMessengerCreateInfoEXT::default()
        .message_severity(
            vk::DebugUtilsMessageSeverityFlagsEXT::ERROR
                | vk::DebugUtilsMessageSeverityFlagsEXT::WARNING
                | vk::DebugUtilsMessageSeverityFlagsEXT::INFO,
        )
        .message_type(
            vk::DebugUtilsMessageTypeFlagsEXT::GENERAL
                | vk::DebugUtilsMessageTypeFlagsEXT::VALIDATION
                | vk::DebugUtilsMessageTypeFlagsEXT::PERFORMANCE,
        )
        .pfn_user_callback(Some(on_message))
        .user_data(counts as *const ValidationCounts as *mut c_void)
}

unsafe extern "system" fn on_message(
    severity: vk::DebugUtilsMessageSeverityFlagsEXT,
    kind: vk::DebugUtilsMessageTypeFlagsEXT,
    data: *const vk::DebugUtilsMessengerCallbackDataEXT<'_>,
    user_data: *mut c_void,
) -> vk::Bool32 {
    // SAFETY: the layer passes a valid callback-data pointer for the duration of the call, and
    // user_data is the `ValidationCounts` the owning instance keeps alive.
    let (id, text) = unsafe {
        let data = &*data;
        (c_text(data.p_message_id_name), c_text(data.p_message))
    };
    let level = if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR) {
        log::Level::Error
    } else if severity.contains(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING) {
        log::Level::Warn
    } else {
        log::Level::Debug
    };
    log::log!(target: "vulkan", level, "{kind:?} [{id}] {text}");
    if !user_data.is_null() {
        // SAFETY: see above.
        let counts = unsafe { &*(user_data as *const ValidationCounts) };
        counts.record(severity, id, text);
    }
    vk::FALSE
}

/// # Safety
/// `p` is null or a NUL-terminated string valid for the call.
unsafe fn c_text(p: *const std::ffi::c_char) -> String {
    if p.is_null() {
        String::new()
    } else {
        // SAFETY: the layer passes a NUL-terminated string that lives for the callback's duration.
        unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn counts_errors_and_warnings_separately_and_ignores_info() {
        let c = ValidationCounts::default();
        c.record(vk::DebugUtilsMessageSeverityFlagsEXT::ERROR, "VUID-x".into(), "bad".into());
        c.record(vk::DebugUtilsMessageSeverityFlagsEXT::WARNING, "W".into(), "meh".into());
        c.record(vk::DebugUtilsMessageSeverityFlagsEXT::INFO, "I".into(), "fyi".into());
        assert_eq!((c.errors(), c.warnings()), (1, 1));
        assert_eq!(c.error_report(), "[VUID-x] bad");
    }
}
