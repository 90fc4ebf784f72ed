//! Logging through the master's callback, filtered per category (fmi2SetDebugLogging).
//!
//! Messages are always passed as the argument of a "%s" format, so a '%' in a variable name or
//! message can never be interpreted by the master's printf.

use crate::instance::Status;
use fmi_sys::fmi2;
use std::ffi::CString;

/// The log categories declared in modelDescription.xml.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Category {
    /// Every FMI call with its arguments (off unless asked for).
    Calls,
    StatusWarning,
    StatusDiscard,
    StatusError,
}

impl Category {
    pub const ALL: [Category; 4] = [Category::Calls, Category::StatusWarning, Category::StatusDiscard, Category::StatusError];

    pub fn name(self) -> &'static str {
        match self {
            Category::Calls => "logCalls",
            Category::StatusWarning => "logStatusWarning",
            Category::StatusDiscard => "logStatusDiscard",
            Category::StatusError => "logStatusError",
        }
    }

    pub fn description(self) -> &'static str {
        match self {
            Category::Calls => "Every FMI function call with its arguments",
            Category::StatusWarning => "Warnings",
            Category::StatusDiscard => "Discarded steps and why",
            Category::StatusError => "Errors: refused calls and invalid arguments, naming the variable and the allowed range",
        }
    }

    fn index(self) -> usize {
        self as usize
    }
}

pub struct Logger {
    callback: fmi2::fmi2CallbackLogger,
    environment: fmi2::fmi2ComponentEnvironment,
    instance_name: CString,
    enabled: [bool; 4],
}

// SAFETY: the component environment is an opaque pointer owned by the master; we never
// dereference it, only hand it back to the master's logger, as the standard requires.
unsafe impl Send for Logger {}

impl Logger {
    /// `logging_on` (fmi2Instantiate) enables the debug category `logCalls`; status categories
    /// are on by default so that a refused call always says why, unless the master turns them
    /// off explicitly with fmi2SetDebugLogging.
    pub fn new(callback: fmi2::fmi2CallbackLogger, environment: fmi2::fmi2ComponentEnvironment, instance_name: &str, logging_on: bool) -> Self {
        Logger {
            callback,
            environment,
            instance_name: to_c_string(instance_name),
            enabled: [logging_on, true, true, true],
        }
    }

    /// A logger that drops everything (for in-process use and tests).
    pub fn silent(instance_name: &str) -> Self {
        Logger::new(None, std::ptr::null_mut(), instance_name, false)
    }

    pub fn instance_name(&self) -> &str {
        self.instance_name.to_str().unwrap_or("?")
    }

    pub fn enabled(&self, category: Category) -> bool {
        self.enabled[category.index()]
    }

    /// fmi2SetDebugLogging: no categories means all of them.
    pub fn set_categories(&mut self, logging_on: bool, categories: &[&str]) -> Result<(), String> {
        if categories.is_empty() {
            self.enabled = [logging_on; 4];
            return Ok(());
        }
        for name in categories {
            match Category::ALL.iter().find(|c| c.name() == *name) {
                Some(c) => self.enabled[c.index()] = logging_on,
                None => {
                    let known: Vec<_> = Category::ALL.iter().map(|c| c.name()).collect();
                    return Err(format!("unknown log category '{name}' (declared: {})", known.join(", ")));
                }
            }
        }
        Ok(())
    }

    pub fn log(&self, status: Status, category: Category, message: &str) {
        if !self.enabled(category) {
            return;
        }
        let Some(callback) = self.callback else { return };
        let status = match status {
            Status::Ok => fmi2::fmi2Status_fmi2OK,
            Status::Warning => fmi2::fmi2Status_fmi2Warning,
            Status::Discard => fmi2::fmi2Status_fmi2Discard,
            Status::Error => fmi2::fmi2Status_fmi2Error,
            Status::Fatal => fmi2::fmi2Status_fmi2Fatal,
        };
        let category = to_c_string(category.name());
        let message = to_c_string(message);
        // SAFETY: the callback was given to us by the master in fmi2Instantiate; all strings are
        // valid NUL-terminated C strings that outlive the call.
        unsafe {
            callback(self.environment, self.instance_name.as_ptr(), status, category.as_ptr(), c"%s".as_ptr(), message.as_ptr());
        }
    }
}

fn to_c_string(text: &str) -> CString {
    CString::new(text.replace('\0', " ")).unwrap_or_default()
}
