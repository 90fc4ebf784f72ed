//! The Rust side of the FMU logger: each instance has a `LogContext` (passed to the FMU as
//! componentEnvironment) that prints messages with the instance name and category and keeps the
//! most recent ones so an error report can quote what the FMU said.

use std::collections::VecDeque;
use std::ffi::{CStr, c_char, c_void};
use std::sync::Mutex;

/// How many recent messages are kept for error reports.
const KEPT: usize = 20;

/// Which FMU log messages are printed, and what the FMU is asked to log.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Default, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum LogLevel {
    /// Error and Fatal messages only.
    Error,
    /// Warning and worse (the default).
    #[default]
    Warning,
    /// Every message, fmi2OK ones too; the FMU is instantiated with loggingOn.
    Info,
    /// As Info, and fmi2SetDebugLogging switches the FMU's log categories on (all of them, or
    /// the ones asked for).
    Debug,
}

impl LogLevel {
    /// Whether a message of this FMI status is printed.
    pub fn prints(self, status: u32) -> bool {
        match self {
            LogLevel::Error => status >= 3,
            LogLevel::Warning => status >= 1,
            LogLevel::Info | LogLevel::Debug => true,
        }
    }

    /// fmi2Instantiate's loggingOn.
    pub fn logging_on(self) -> bool {
        self >= LogLevel::Info
    }
}

/// `verbose = true` of a system file's instance: everything.
impl From<bool> for LogLevel {
    fn from(verbose: bool) -> Self {
        if verbose { LogLevel::Debug } else { LogLevel::Warning }
    }
}

/// An instance's logging: its level, and at Debug the FMU log categories to switch on (none
/// named: all of them).
#[derive(Debug, Clone, Default, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
pub struct Logging {
    pub level: LogLevel,
    pub categories: Vec<String>,
}

impl<T: Into<LogLevel>> From<T> for Logging {
    fn from(level: T) -> Self {
        Logging { level: level.into(), categories: Vec::new() }
    }
}

pub struct LogContext {
    /// Our name for the instance (also the name passed to fmi2Instantiate).
    pub instance: String,
    pub level: LogLevel,
    recent: Mutex<VecDeque<String>>,
}

impl LogContext {
    pub fn new(instance: &str, level: LogLevel) -> Self {
        LogContext { instance: instance.to_string(), level, recent: Mutex::new(VecDeque::with_capacity(KEPT)) }
    }

    /// The recent messages, oldest first, and forgets them.
    pub fn take_recent(&self) -> Vec<String> {
        match self.recent.lock() {
            Ok(mut q) => q.drain(..).collect(),
            Err(_) => Vec::new(),
        }
    }

    fn record(&self, line: String) {
        if let Ok(mut q) = self.recent.lock() {
            if q.len() == KEPT {
                q.pop_front();
            }
            q.push_back(line);
        }
    }
}

pub fn status_name(status: u32) -> &'static str {
    match status {
        0 => "OK",
        1 => "Warning",
        2 => "Discard",
        3 => "Error",
        4 => "Fatal",
        5 => "Pending",
        _ => "unknown status",
    }
}

unsafe fn text<'a>(p: *const c_char, none: &'a str) -> std::borrow::Cow<'a, str> {
    if p.is_null() { none.into() } else { unsafe { CStr::from_ptr(p) }.to_string_lossy() }
}

unsafe extern "C" {
    /// Defined in logger.c; its address is the fmi2CallbackLogger handed to every FMU.
    pub fn harness_fmi2_logger(env: *mut c_void, instance: *const c_char, status: u32, category: *const c_char, message: *const c_char, ...);
}

/// Called by logger.c with the formatted message. Must never unwind into C.
///
/// # Safety
/// The string pointers are null or NUL-terminated; `env` is null or a live `LogContext`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn harness_log_message(env: *mut c_void, instance: *const c_char, status: u32, category: *const c_char, message: *const c_char) {
    let _ = std::panic::catch_unwind(|| {
        // SAFETY: the C strings come from the FMU for the duration of the call; env is either
        // null or the LogContext we passed as componentEnvironment, alive while the instance is.
        let (instance, category, message) = unsafe { (text(instance, "?"), text(category, ""), text(message, "")) };
        let ctx = unsafe { (env as *const LogContext).as_ref() };
        let line = format!("[{instance}] {} {category}: {message}", status_name(status));
        let print = ctx.map_or(true, |c| c.level.prints(status));
        if print {
            eprintln!("{line}");
        }
        if let Some(c) = ctx {
            c.record(line);
        }
    });
}
