//! A safe wrapper over one FMI 2.0 co-simulation instance: every call's status is checked and
//! turned into an error that names the instance, the function and what the FMU logged.

use super::Loaded;
use super::logger::{LogContext, LogLevel, harness_fmi2_logger, status_name};
use crate::error::{Error, Result};
use fmi_sys::fmi2 as f;
use std::cell::Cell;
use std::ffi::{CStr, CString, c_void};
use std::sync::Arc;

/// The outcome of fmi2DoStep that the master may act on.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StepOutcome {
    Completed,
    /// fmi2Discard: the FMU could not complete the step but is intact.
    Discarded,
}

pub struct Instance {
    name: String,
    component: f::fmi2Component,
    // The FMU may keep both pointers until fmi2FreeInstance: boxed for stable addresses and
    // dropped after the component is freed (see Drop).
    _callbacks: Box<f::fmi2CallbackFunctions>,
    log: Box<LogContext>,
    /// After fmi2Fatal no function may be called any more, not even fmi2FreeInstance.
    fatal: Cell<bool>,
    fmu: Arc<Loaded>,
}

impl Instance {
    pub(super) fn new(fmu: Arc<Loaded>, name: &str, guid: &str, resource_uri: &str, level: LogLevel) -> Result<Self> {
        let log = Box::new(LogContext::new(name, level));
        let callbacks = Box::new(f::fmi2CallbackFunctions {
            logger: Some(harness_fmi2_logger),
            allocateMemory: Some(libc::calloc),
            freeMemory: Some(libc::free),
            stepFinished: None,
            componentEnvironment: &*log as *const LogContext as *mut c_void,
        });
        let cstr = |s: &str, what: &str| CString::new(s).map_err(|_| Error::Other(format!("{what} '{s}' contains a NUL character")));
        let c_name = cstr(name, "instance name")?;
        let c_guid = cstr(guid, "guid")?;
        let c_uri = cstr(resource_uri, "resource URI")?;
        // SAFETY: all strings are NUL-terminated and outlive the call; callbacks outlive the instance.
        let component =
            unsafe { (fmu.api.instantiate)(c_name.as_ptr(), f::fmi2Type_fmi2CoSimulation, c_guid.as_ptr(), c_uri.as_ptr(), &*callbacks, 0, level.logging_on() as i32) };
        if component.is_null() {
            let mut recent = log.take_recent();
            if super::python::is_pythonfmu(resource_uri) {
                recent.push(super::python::instantiate_hint());
            }
            return Err(Error::Fmi { instance: name.to_string(), function: "fmi2Instantiate", status: "NULL (instantiation failed)".into(), log: recent });
        }
        Ok(Instance { name: name.to_string(), component, _callbacks: callbacks, log, fatal: Cell::new(false), fmu })
    }

    pub fn name(&self) -> &str {
        &self.name
    }

    /// OK and Warning pass (the FMU has logged the warning); Discard is returned as such for
    /// the caller to decide; Error and Fatal become errors.
    #[cold]
    #[inline(never)]
    fn check(&self, function: &'static str, status: f::fmi2Status) -> Result<f::fmi2Status> {
        match status {
            f::fmi2Status_fmi2OK | f::fmi2Status_fmi2Warning => Ok(status),
            f::fmi2Status_fmi2Discard => Ok(status),
            other => {
                if other == f::fmi2Status_fmi2Fatal {
                    self.fatal.set(true);
                }
                Err(Error::Fmi { instance: self.name.clone(), function, status: status_text(other), log: self.log.take_recent() })
            }
        }
    }

    /// Like `check`, but Discard is an error too (it is only meaningful for fmi2DoStep).
    /// fmi2OK returns at once; every other status takes the out-of-line path.
    #[inline(always)]
    fn check_strict(&self, function: &'static str, status: f::fmi2Status) -> Result<()> {
        if status == f::fmi2Status_fmi2OK { Ok(()) } else { self.check_strict_slow(function, status) }
    }

    #[cold]
    #[inline(never)]
    fn check_strict_slow(&self, function: &'static str, status: f::fmi2Status) -> Result<()> {
        if self.check(function, status)? == f::fmi2Status_fmi2Discard {
            return Err(Error::Fmi { instance: self.name.clone(), function, status: "fmi2Discard".into(), log: self.log.take_recent() });
        }
        Ok(())
    }

    #[inline(always)]
    fn alive(&self, function: &'static str) -> Result<()> {
        if self.fatal.get() { self.dead(function) } else { Ok(()) }
    }

    #[cold]
    #[inline(never)]
    fn dead(&self, function: &'static str) -> Result<()> {
        Err(Error::Fmi { instance: self.name.clone(), function, status: "not called: the instance returned fmi2Fatal before".into(), log: vec![] })
    }

    #[inline(always)]
    fn same_len(&self, function: &'static str, a: usize, b: usize) -> Result<()> {
        if a != b { self.length_mismatch(function, a, b) } else { Ok(()) }
    }

    #[cold]
    #[inline(never)]
    fn length_mismatch(&self, function: &'static str, a: usize, b: usize) -> Result<()> {
        Err(Error::Other(format!("{}: {function} called with {a} value references but {b} values", self.name)))
    }

    pub fn set_debug_logging(&mut self, on: bool, categories: &[&str]) -> Result<()> {
        self.alive("fmi2SetDebugLogging")?;
        let owned: Vec<CString> = categories.iter().filter_map(|c| CString::new(*c).ok()).collect();
        let ptrs: Vec<*const std::ffi::c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: the category strings outlive the call.
        let s = unsafe { (self.fmu.api.set_debug_logging)(self.component, on as i32, ptrs.len(), ptrs.as_ptr()) };
        self.check_strict("fmi2SetDebugLogging", s)
    }

    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start: f64, stop: Option<f64>) -> Result<()> {
        self.alive("fmi2SetupExperiment")?;
        // SAFETY: plain values.
        let s = unsafe {
            (self.fmu.api.setup_experiment)(
                self.component,
                tolerance.is_some() as i32,
                tolerance.unwrap_or(0.0),
                start,
                stop.is_some() as i32,
                stop.unwrap_or(0.0),
            )
        };
        self.check_strict("fmi2SetupExperiment", s)
    }

    pub fn enter_initialization_mode(&mut self) -> Result<()> {
        self.alive("fmi2EnterInitializationMode")?;
        // SAFETY: valid component.
        let s = unsafe { (self.fmu.api.enter_initialization_mode)(self.component) };
        self.check_strict("fmi2EnterInitializationMode", s)
    }

    pub fn exit_initialization_mode(&mut self) -> Result<()> {
        self.alive("fmi2ExitInitializationMode")?;
        // SAFETY: valid component.
        let s = unsafe { (self.fmu.api.exit_initialization_mode)(self.component) };
        self.check_strict("fmi2ExitInitializationMode", s)
    }

    pub fn terminate(&mut self) -> Result<()> {
        self.alive("fmi2Terminate")?;
        // SAFETY: valid component.
        let s = unsafe { (self.fmu.api.terminate)(self.component) };
        self.check_strict("fmi2Terminate", s)
    }

    pub fn reset(&mut self) -> Result<()> {
        self.alive("fmi2Reset")?;
        // SAFETY: valid component.
        let s = unsafe { (self.fmu.api.reset)(self.component) };
        self.check_strict("fmi2Reset", s)
    }

    #[inline]
    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> Result<()> {
        self.alive("fmi2SetReal")?;
        self.same_len("fmi2SetReal", vrs.len(), values.len())?;
        // SAFETY: both slices hold vrs.len() elements.
        let s = unsafe { (self.fmu.api.set_real)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check_strict("fmi2SetReal", s)
    }

    #[inline]
    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> Result<()> {
        self.alive("fmi2GetReal")?;
        self.same_len("fmi2GetReal", vrs.len(), out.len())?;
        // SAFETY: both slices hold vrs.len() elements.
        let s = unsafe { (self.fmu.api.get_real)(self.component, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check_strict("fmi2GetReal", s)
    }

    pub fn set_integer(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        self.alive("fmi2SetInteger")?;
        self.same_len("fmi2SetInteger", vrs.len(), values.len())?;
        // SAFETY: both slices hold vrs.len() elements.
        let s = unsafe { (self.fmu.api.set_integer)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check_strict("fmi2SetInteger", s)
    }

    pub fn get_integer(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()> {
        self.alive("fmi2GetInteger")?;
        self.same_len("fmi2GetInteger", vrs.len(), out.len())?;
        // SAFETY: both slices hold vrs.len() elements.
        let s = unsafe { (self.fmu.api.get_integer)(self.component, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check_strict("fmi2GetInteger", s)
    }

    /// Booleans as fmi2Boolean (0/1).
    pub fn set_boolean(&mut self, vrs: &[u32], values: &[i32]) -> Result<()> {
        self.alive("fmi2SetBoolean")?;
        self.same_len("fmi2SetBoolean", vrs.len(), values.len())?;
        // SAFETY: both slices hold vrs.len() elements.
        let s = unsafe { (self.fmu.api.set_boolean)(self.component, vrs.as_ptr(), vrs.len(), values.as_ptr()) };
        self.check_strict("fmi2SetBoolean", s)
    }

    pub fn get_boolean(&mut self, vrs: &[u32], out: &mut [i32]) -> Result<()> {
        self.alive("fmi2GetBoolean")?;
        self.same_len("fmi2GetBoolean", vrs.len(), out.len())?;
        // SAFETY: both slices hold vrs.len() elements.
        let s = unsafe { (self.fmu.api.get_boolean)(self.component, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) };
        self.check_strict("fmi2GetBoolean", s)
    }

    pub fn set_string(&mut self, vrs: &[u32], values: &[&str]) -> Result<()> {
        self.alive("fmi2SetString")?;
        self.same_len("fmi2SetString", vrs.len(), values.len())?;
        let owned: Vec<CString> = values
            .iter()
            .map(|v| CString::new(*v).map_err(|_| Error::Other(format!("{}: string value '{v}' contains a NUL character", self.name))))
            .collect::<Result<_>>()?;
        let ptrs: Vec<*const std::ffi::c_char> = owned.iter().map(|c| c.as_ptr()).collect();
        // SAFETY: the strings outlive the call (the FMU copies them).
        let s = unsafe { (self.fmu.api.set_string)(self.component, vrs.as_ptr(), vrs.len(), ptrs.as_ptr()) };
        self.check_strict("fmi2SetString", s)
    }

    pub fn get_string(&mut self, vrs: &[u32]) -> Result<Vec<String>> {
        self.alive("fmi2GetString")?;
        let mut ptrs = vec![std::ptr::null(); vrs.len()];
        // SAFETY: ptrs holds vrs.len() elements; the FMU owns the returned strings until the next call.
        let s = unsafe { (self.fmu.api.get_string)(self.component, vrs.as_ptr(), vrs.len(), ptrs.as_mut_ptr()) };
        self.check_strict("fmi2GetString", s)?;
        Ok(ptrs.iter().map(|&p| if p.is_null() { String::new() } else { unsafe { CStr::from_ptr(p) }.to_string_lossy().into_owned() }).collect())
    }

    /// fmi2SetRealInputDerivatives (only for FMUs with canInterpolateInputs).
    pub fn set_real_input_derivatives(&mut self, vrs: &[u32], orders: &[i32], values: &[f64]) -> Result<()> {
        self.alive("fmi2SetRealInputDerivatives")?;
        self.same_len("fmi2SetRealInputDerivatives", vrs.len(), values.len())?;
        self.same_len("fmi2SetRealInputDerivatives", vrs.len(), orders.len())?;
        let Some(func) = self.fmu.api.set_real_input_derivatives else {
            return Err(Error::Other(format!("{}: the FMU does not export fmi2SetRealInputDerivatives", self.name)));
        };
        // SAFETY: the three slices hold vrs.len() elements.
        let s = unsafe { func(self.component, vrs.as_ptr(), vrs.len(), orders.as_ptr(), values.as_ptr()) };
        self.check_strict("fmi2SetRealInputDerivatives", s)
    }

    /// fmi2GetRealOutputDerivatives (only for FMUs with maxOutputDerivativeOrder > 0).
    pub fn get_real_output_derivatives(&mut self, vrs: &[u32], orders: &[i32], out: &mut [f64]) -> Result<()> {
        self.alive("fmi2GetRealOutputDerivatives")?;
        self.same_len("fmi2GetRealOutputDerivatives", vrs.len(), out.len())?;
        self.same_len("fmi2GetRealOutputDerivatives", vrs.len(), orders.len())?;
        let Some(func) = self.fmu.api.get_real_output_derivatives else {
            return Err(Error::Other(format!("{}: the FMU does not export fmi2GetRealOutputDerivatives", self.name)));
        };
        // SAFETY: the three slices hold vrs.len() elements.
        let s = unsafe { func(self.component, vrs.as_ptr(), vrs.len(), orders.as_ptr(), out.as_mut_ptr()) };
        self.check_strict("fmi2GetRealOutputDerivatives", s)
    }

    /// fmi2DoStep with noSetFMUStatePriorToCurrentPoint = true (the harness never rolls back).
    #[inline]
    pub fn do_step(&mut self, time: f64, step: f64) -> Result<StepOutcome> {
        self.alive("fmi2DoStep")?;
        // SAFETY: plain values.
        let s = unsafe { (self.fmu.api.do_step)(self.component, time, step, f::fmi2True as i32) };
        if s == f::fmi2Status_fmi2OK { Ok(StepOutcome::Completed) } else { self.step_status(s) }
    }

    #[cold]
    #[inline(never)]
    fn step_status(&self, s: f::fmi2Status) -> Result<StepOutcome> {
        if s == f::fmi2Status_fmi2Pending {
            return Err(Error::Fmi {
                instance: self.name.clone(),
                function: "fmi2DoStep",
                status: "fmi2Pending (asynchronous steps are not supported)".into(),
                log: self.log.take_recent(),
            });
        }
        Ok(if self.check("fmi2DoStep", s)? == f::fmi2Status_fmi2Discard { StepOutcome::Discarded } else { StepOutcome::Completed })
    }

    /// After fmi2Discard: whether fmi2GetBooleanStatus(fmi2Terminated) says the FMU wants the
    /// simulation to end (false when the FMU does not export the function or does not answer).
    pub fn terminated(&self) -> bool {
        let Some(func) = self.fmu.api.get_boolean_status else { return false };
        if self.fatal.get() {
            return false;
        }
        let mut value: f::fmi2Boolean = f::fmi2False as f::fmi2Boolean;
        // SAFETY: `value` is a valid out pointer for the call.
        let s = unsafe { func(self.component, f::fmi2StatusKind_fmi2Terminated, &mut value) };
        s == f::fmi2Status_fmi2OK && value != f::fmi2False as f::fmi2Boolean
    }

    /// The directory the FMU was unpacked into (deleted when the last user of the FMU drops).
    pub fn unpacked_dir(&self) -> &std::path::Path {
        self.fmu.dir.path()
    }

    /// The messages the FMU logged most recently (and forgets them).
    pub fn recent_log(&self) -> Vec<String> {
        self.log.take_recent()
    }
}

/// "fmi2Error" etc.; a value outside the standard's enumeration is named by its number.
fn status_text(status: f::fmi2Status) -> String {
    match status_name(status) {
        "unknown status" => format!("the undefined status value {status}"),
        name => format!("fmi2{name}"),
    }
}

impl Drop for Instance {
    fn drop(&mut self) {
        if !self.fatal.get() {
            // SAFETY: the component is valid and freed exactly once; the log context and the
            // callbacks are dropped only after this call returns.
            unsafe { (self.fmu.api.free_instance)(self.component) };
        }
    }
}
