//! Seat.fmu driven through its C API: call-sequence refusals, argument checks, lifecycle,
//! threads, FMU state. These hold for every FMU built on fmi2-slave; the seat is the proof.

use fmi_sys::fmi2::*;
use interop_tests::{RawFmu, c, c_str, take_messages};
use std::ptr::{null, null_mut};

const OK: fmi2Status = fmi2Status_fmi2OK;
const ERROR: fmi2Status = fmi2Status_fmi2Error;

/// The seat's functions, typed by fmi-sys.
struct Seat {
    fmu: RawFmu,
    instantiate: unsafe extern "C" fn(fmi2String, fmi2Type, fmi2String, fmi2String, *const fmi2CallbackFunctions, fmi2Boolean, fmi2Boolean) -> fmi2Component,
    free: unsafe extern "C" fn(fmi2Component),
    setup: unsafe extern "C" fn(fmi2Component, fmi2Boolean, f64, f64, fmi2Boolean, f64) -> fmi2Status,
    enter: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    exit: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    terminate: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    reset: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    get_real: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut f64) -> fmi2Status,
    set_real: unsafe extern "C" fn(fmi2Component, *const u32, usize, *const f64) -> fmi2Status,
    set_integer: unsafe extern "C" fn(fmi2Component, *const u32, usize, *const i32) -> fmi2Status,
    do_step: unsafe extern "C" fn(fmi2Component, f64, f64, fmi2Boolean) -> fmi2Status,
    get_state: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status,
    set_state: unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status,
    free_state: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status,
    state_size: unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut usize) -> fmi2Status,
    serialize: unsafe extern "C" fn(fmi2Component, fmi2FMUstate, *mut fmi2Byte, usize) -> fmi2Status,
    deserialize: unsafe extern "C" fn(fmi2Component, *const fmi2Byte, usize, *mut fmi2FMUstate) -> fmi2Status,
    callbacks: fmi2CallbackFunctions,
}

// SAFETY: the callbacks hold a null environment pointer and are only read; the library handle
// and function pointers are shareable.
unsafe impl Sync for Seat {}

macro_rules! f {
    ($fmu:expr, $ty:ty, $name:literal) => {
        $fmu.function::<$ty>($name).expect(concat!($name, " exported"))
    };
}

impl Seat {
    fn open() -> Seat {
        let fmu = RawFmu::open("Seat");
        Seat {
            instantiate: f!(fmu, fmi2InstantiateTYPE, "fmi2Instantiate"),
            free: f!(fmu, fmi2FreeInstanceTYPE, "fmi2FreeInstance"),
            setup: f!(fmu, fmi2SetupExperimentTYPE, "fmi2SetupExperiment"),
            enter: f!(fmu, fmi2EnterInitializationModeTYPE, "fmi2EnterInitializationMode"),
            exit: f!(fmu, fmi2ExitInitializationModeTYPE, "fmi2ExitInitializationMode"),
            terminate: f!(fmu, fmi2TerminateTYPE, "fmi2Terminate"),
            reset: f!(fmu, fmi2ResetTYPE, "fmi2Reset"),
            get_real: f!(fmu, fmi2GetRealTYPE, "fmi2GetReal"),
            set_real: f!(fmu, fmi2SetRealTYPE, "fmi2SetReal"),
            set_integer: f!(fmu, fmi2SetIntegerTYPE, "fmi2SetInteger"),
            do_step: f!(fmu, fmi2DoStepTYPE, "fmi2DoStep"),
            get_state: f!(fmu, fmi2GetFMUstateTYPE, "fmi2GetFMUstate"),
            set_state: f!(fmu, fmi2SetFMUstateTYPE, "fmi2SetFMUstate"),
            free_state: f!(fmu, fmi2FreeFMUstateTYPE, "fmi2FreeFMUstate"),
            state_size: f!(fmu, fmi2SerializedFMUstateSizeTYPE, "fmi2SerializedFMUstateSize"),
            serialize: f!(fmu, fmi2SerializeFMUstateTYPE, "fmi2SerializeFMUstate"),
            deserialize: f!(fmu, fmi2DeSerializeFMUstateTYPE, "fmi2DeSerializeFMUstate"),
            callbacks: RawFmu::callbacks(),
            fmu,
        }
    }

    fn new_instance(&self, name: &str) -> fmi2Component {
        let c = unsafe { (self.instantiate)(c(name).as_ptr(), fmi2Type_fmi2CoSimulation, self.fmu.guid.as_ptr(), c("file:///tmp").as_ptr(), &self.callbacks, 0, 0) };
        assert!(!c.is_null(), "fmi2Instantiate failed: {:?}", take_messages(name));
        c
    }

    fn set(&self, inst: fmi2Component, names: &[&str], values: &[f64]) -> fmi2Status {
        let vrs: Vec<u32> = names.iter().map(|n| self.fmu.vr(n)).collect();
        unsafe { (self.set_real)(inst, vrs.as_ptr(), vrs.len(), values.as_ptr()) }
    }

    fn get(&self, inst: fmi2Component, names: &[&str]) -> Vec<f64> {
        let vrs: Vec<u32> = names.iter().map(|n| self.fmu.vr(n)).collect();
        let mut out = vec![f64::NAN; vrs.len()];
        assert_eq!(unsafe { (self.get_real)(inst, vrs.as_ptr(), vrs.len(), out.as_mut_ptr()) }, OK);
        out
    }

    /// A suspension seat with friction, ready to step at t = 0.
    fn initialised(&self, name: &str) -> fmi2Component {
        self.initialised_with(name, 25.0)
    }

    /// A suspension seat with friction `f_s` (0: the exact step of the smooth motion), ready to step at t = 0.
    fn initialised_with(&self, name: &str, f_s: f64) -> fmi2Component {
        let inst = self.new_instance(name);
        unsafe {
            let configuration = [self.fmu.vr("configuration")];
            assert_eq!((self.set_integer)(inst, configuration.as_ptr(), 1, [2].as_ptr()), OK);
            assert_eq!(self.set(inst, &["f_s", "delta_s"], &[f_s, 0.01]), OK);
            assert_eq!((self.setup)(inst, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!((self.enter)(inst), OK);
            assert_eq!((self.exit)(inst), OK);
        }
        inst
    }

    /// Steps `n` times from `t0` under a 2 Hz floor motion; returns the seat force after each step.
    fn run(&self, inst: fmi2Component, t0: f64, n: usize) -> Vec<f64> {
        let h = 1e-3;
        let w = 2.0 * std::f64::consts::PI * 2.0;
        let mut forces = Vec::with_capacity(n);
        for i in 0..n {
            let t = t0 + i as f64 * h;
            assert_eq!(self.set(inst, &["floor.z", "floor.v"], &[0.02 * (w * t).sin(), 0.02 * w * (w * t).cos()]), OK);
            assert_eq!(unsafe { (self.do_step)(inst, t, h, 0) }, OK);
            forces.push(self.get(inst, &["seat.force"])[0]);
        }
        forces
    }
}

fn assert_refused(status: fmi2Status, name: &str, expected: &str) {
    assert_eq!(status, ERROR);
    let messages = take_messages(name);
    assert!(messages.iter().any(|m| m.contains(expected)), "expected a message containing {expected:?}, got {messages:?}");
}

#[test]
fn version_and_platform() {
    let seat = Seat::open();
    let version: fmi2GetVersionTYPE = seat.fmu.function("fmi2GetVersion");
    let platform: fmi2GetTypesPlatformTYPE = seat.fmu.function("fmi2GetTypesPlatform");
    assert_eq!(c_str(unsafe { version.unwrap()() }), "2.0");
    assert_eq!(c_str(unsafe { platform.unwrap()() }), "default");
}

#[test]
fn illegal_call_sequences_are_refused_and_reset_recovers() {
    let seat = Seat::open();
    let name = "sequence";
    let inst = seat.new_instance(name);
    let vr = [seat.fmu.vr("seat.force")];
    let mut out = [0.0];
    unsafe {
        // Each refusal is an fmi2Error, after which only a reset (or a state restore) continues.
        for call in [0, 1, 2, 3] {
            let (status, expected) = match call {
                0 => ((seat.do_step)(inst, 0.0, 1e-3, 0), "fmi2DoStep is not allowed in state Instantiated"),
                1 => ((seat.get_real)(inst, vr.as_ptr(), 1, out.as_mut_ptr()), "not allowed in state Instantiated"),
                2 => ((seat.exit)(inst), "fmi2ExitInitializationMode is not allowed"),
                _ => ((seat.terminate)(inst), "fmi2Terminate is not allowed"),
            };
            assert_refused(status, name, expected);
            assert_eq!((seat.reset)(inst), OK);
        }
        for call in [0, 1] {
            assert_eq!((seat.enter)(inst), OK);
            let (status, expected) = match call {
                0 => ((seat.enter)(inst), "fmi2EnterInitializationMode is not allowed in state InitializationMode"),
                _ => ((seat.setup)(inst, 0, 0.0, 0.0, 0, 0.0), "fmi2SetupExperiment is not allowed"),
            };
            assert_refused(status, name, expected);
            assert_eq!((seat.reset)(inst), OK);
        }
        assert_eq!((seat.enter)(inst), OK);
        assert_eq!((seat.exit)(inst), OK);
        // A fixed parameter after initialisation, an output at any time; the state restore
        // brings the instance back to where it was.
        let mut stepping: fmi2FMUstate = null_mut();
        assert_eq!((seat.get_state)(inst, &mut stepping), OK);
        assert_refused(seat.set(inst, &["m_h"], &[80.0]), name, "'m_h' (Parameter, Fixed) cannot be set in state StepComplete");
        assert_eq!((seat.set_state)(inst, stepping), OK);
        assert_refused(seat.set(inst, &["seat.force"], &[1.0]), name, "'seat.force' (Output) cannot be set");
        assert_eq!((seat.set_state)(inst, stepping), OK);
        assert_eq!((seat.terminate)(inst), OK);
        assert_refused((seat.do_step)(inst, 0.0, 1e-3, 0), name, "fmi2DoStep is not allowed in state Terminated");
        assert_eq!((seat.free_state)(inst, &mut stepping), OK);
        assert_eq!((seat.reset)(inst), OK);
    }
    // After the reset the instance behaves exactly like a new one.
    let fresh = seat.initialised("fresh");
    unsafe {
        assert_eq!((seat.set_integer)(inst, [seat.fmu.vr("configuration")].as_ptr(), 1, [2].as_ptr()), OK);
        assert_eq!(seat.set(inst, &["f_s", "delta_s"], &[25.0, 0.01]), OK);
        assert_eq!((seat.setup)(inst, 0, 0.0, 0.0, 0, 0.0), OK);
        assert_eq!((seat.enter)(inst), OK);
        assert_eq!((seat.exit)(inst), OK);
    }
    assert_eq!(seat.run(inst, 0.0, 500), seat.run(fresh, 0.0, 500));
    unsafe {
        (seat.free)(inst);
        (seat.free)(fresh);
    }
}

/// FMI 2.0 section 2.1.3: after fmi2Error "the simulation cannot be continued"; only a state
/// restore, a reset or freeing the instance (and reading values, for debugging) is allowed.
#[test]
fn after_an_error_only_restore_reset_and_free_continue() {
    let seat = Seat::open();
    let name = "error-state";
    let reference = seat.initialised("error-reference");
    let (head, tail) = (seat.run(reference, 0.0, 100), seat.run(reference, 0.1, 200));
    let inst = seat.initialised(name);
    assert_eq!(seat.run(inst, 0.0, 100), head);
    unsafe {
        let mut saved: fmi2FMUstate = null_mut();
        assert_eq!((seat.get_state)(inst, &mut saved), OK);
        let mut out = [0.0];
        assert_refused((seat.get_real)(inst, [9999].as_ptr(), 1, out.as_mut_ptr()), name, "unknown Real value reference 9999");
        // The step a failed GetReal used to let through.
        assert_refused((seat.do_step)(inst, 0.1, 1e-3, 0), name, "fmi2DoStep is not allowed in state Error: a call returned fmi2Error");
        assert_refused(seat.set(inst, &["floor.z"], &[0.0]), name, "fmi2SetReal/Integer/Boolean/String is not allowed in state Error");
        assert_refused((seat.terminate)(inst), name, "fmi2Terminate is not allowed in state Error");
        // Values stay readable (for debugging) and are those of the last step.
        assert_eq!(seat.get(inst, &["seat.force"]), [head[99]]);
        // A state saved before the error continues exactly as if nothing had happened.
        assert_eq!((seat.set_state)(inst, saved), OK);
        assert_eq!(seat.run(inst, 0.1, 200), tail);
        // An out-of-range input is an error too; the reset recovers, like a new instance.
        assert_refused(seat.set(inst, &["floor.z"], &[f64::INFINITY]), name, "floor.z = inf is not a finite number");
        assert_refused((seat.do_step)(inst, 0.3, 1e-3, 0), name, "fmi2DoStep is not allowed in state Error");
        assert_eq!((seat.reset)(inst), OK);
        assert_eq!((seat.set_integer)(inst, [seat.fmu.vr("configuration")].as_ptr(), 1, [2].as_ptr()), OK);
        assert_eq!(seat.set(inst, &["f_s", "delta_s"], &[25.0, 0.01]), OK);
        assert_eq!((seat.enter)(inst), OK);
        // An error in initialisation mode: ExitInitializationMode is refused until the reset.
        assert_refused((seat.get_real)(inst, [9999].as_ptr(), 1, out.as_mut_ptr()), name, "unknown Real value reference 9999");
        assert_refused((seat.exit)(inst), name, "fmi2ExitInitializationMode is not allowed in state Error");
        assert_eq!((seat.reset)(inst), OK);
        assert_eq!((seat.set_integer)(inst, [seat.fmu.vr("configuration")].as_ptr(), 1, [2].as_ptr()), OK);
        assert_eq!(seat.set(inst, &["f_s", "delta_s"], &[25.0, 0.01]), OK);
        assert_eq!((seat.enter)(inst), OK);
        assert_eq!((seat.exit)(inst), OK);
        assert_eq!((seat.run(inst, 0.0, 100), seat.run(inst, 0.1, 200)), (head, tail));
        assert_eq!((seat.free_state)(inst, &mut saved), OK);
        (seat.free)(inst);
        (seat.free)(reference);
    }
}

#[test]
fn invalid_arguments_are_refused_with_the_variable_and_range() {
    let seat = Seat::open();
    let name = "arguments";
    let inst = seat.new_instance(name);
    let mut out = [0.0];
    unsafe {
        // Each refusal puts the instance in the error state; the refused value was not applied
        // (values stay readable there), and restoring the state saved before continues.
        let mut saved: fmi2FMUstate = null_mut();
        assert_eq!((seat.get_state)(inst, &mut saved), OK);
        let m_h = [seat.fmu.vr("m_h")];
        let configuration = [seat.fmu.vr("configuration")];
        for case in 0..6 {
            let (status, expected) = match case {
                0 => (seat.set(inst, &["m_h"], &[f64::NAN]), "m_h = NaN is not a finite number (allowed range [1, 500])"),
                1 => (seat.set(inst, &["m_h"], &[900.0]), "m_h = 900 is outside the allowed range [1, 500] kg"),
                2 => ((seat.set_real)(inst, null(), 1, [1.0].as_ptr()), "vr is a null or misaligned pointer"),
                3 => ((seat.set_real)(inst, [9999].as_ptr(), 1, [1.0].as_ptr()), "unknown Real value reference 9999"),
                4 => ((seat.set_real)(inst, configuration.as_ptr(), 1, [1.0].as_ptr()), "is Integer 'configuration', not a Real variable"),
                _ => ((seat.set_integer)(inst, configuration.as_ptr(), 1, [5].as_ptr()), "configuration = 5 is outside the allowed range [0, 2]"),
            };
            assert_refused(status, name, expected);
            assert_eq!((seat.get_real)(inst, m_h.as_ptr(), 1, out.as_mut_ptr()), OK);
            assert_eq!(out[0], 53.0);
            assert_eq!((seat.set_state)(inst, saved), OK);
        }
        // The defaults still initialise.
        assert_eq!((seat.enter)(inst), OK);
        assert_eq!((seat.get_state)(inst, &mut saved), OK);
        assert_refused((seat.get_real)(inst, [0].as_ptr(), 1, null_mut()), name, "value is a null or misaligned pointer");
        assert_eq!((seat.set_state)(inst, saved), OK);
        assert_eq!((seat.get_real)(inst, m_h.as_ptr(), 1, out.as_mut_ptr()), OK);
        assert_eq!(out[0], 53.0);
        assert_eq!((seat.exit)(inst), OK);
        assert_eq!((seat.get_state)(inst, &mut saved), OK);
        for case in 0..4 {
            let (status, expected) = match case {
                0 => ((seat.do_step)(inst, 0.0, 0.0, 0), "communicationStepSize = 0 must be a positive finite number"),
                1 => ((seat.do_step)(inst, 0.0, f64::NAN, 0), "communicationStepSize = NaN"),
                2 => ((seat.do_step)(inst, 0.0, -1e-3, 0), "must be a positive finite number"),
                _ => ((seat.do_step)(inst, 0.5, 1e-3, 0), "currentCommunicationPoint = 0.5 does not match the FMU's time 0"),
            };
            assert_refused(status, name, expected);
            assert_eq!((seat.set_state)(inst, saved), OK);
        }
        assert_eq!((seat.do_step)(inst, 0.0, 1e-3, 0), OK);
        // Foreign pointers are refused without being used.
        assert_eq!((seat.do_step)(null_mut(), 0.0, 1e-3, 0), ERROR);
        let mut not_an_instance = [0u64; 64];
        assert_eq!((seat.do_step)(not_an_instance.as_mut_ptr() as fmi2Component, 0.0, 1e-3, 0), ERROR);
        assert_eq!(not_an_instance, [0u64; 64]);
        assert_eq!((seat.free_state)(inst, &mut saved), OK);
        (seat.free)(inst);
    }
}

#[test]
fn instantiate_refuses_wrong_guid_and_model_exchange() {
    let seat = Seat::open();
    unsafe {
        let wrong = (seat.instantiate)(c("guid").as_ptr(), fmi2Type_fmi2CoSimulation, c("{00000000-0000-0000-0000-000000000000}").as_ptr(), null(), &seat.callbacks, 0, 0);
        assert!(wrong.is_null());
        assert!(take_messages("guid").iter().any(|m| m.contains("does not match this binary's")));
        let me = (seat.instantiate)(c("me").as_ptr(), fmi2Type_fmi2ModelExchange, seat.fmu.guid.as_ptr(), null(), &seat.callbacks, 0, 0);
        assert!(me.is_null());
        assert!(take_messages("me").iter().any(|m| m.contains("supports Co-Simulation only")));
        assert!((seat.instantiate)(c("nocallbacks").as_ptr(), fmi2Type_fmi2CoSimulation, seat.fmu.guid.as_ptr(), null(), null(), 0, 0).is_null());
    }
}

#[test]
fn thousand_instantiate_free_cycles() {
    let seat = Seat::open();
    for i in 0..1000 {
        let inst = seat.initialised("cycle");
        if i % 100 == 0 {
            assert_eq!(seat.run(inst, 0.0, 5).len(), 5);
        }
        unsafe { (seat.free)(inst) };
    }
}

#[test]
fn two_instances_on_two_threads_equal_one_alone() {
    let seat = Seat::open();
    let alone = {
        let inst = seat.initialised("alone");
        let f = seat.run(inst, 0.0, 2000);
        unsafe { (seat.free)(inst) };
        f
    };
    let results: Vec<Vec<f64>> = std::thread::scope(|s| {
        let handles: Vec<_> = (0..2)
            .map(|k| {
                let seat = &seat;
                s.spawn(move || {
                    let inst = seat.initialised(&format!("thread{k}"));
                    let f = seat.run(inst, 0.0, 2000);
                    unsafe { (seat.free)(inst) };
                    f
                })
            })
            .collect();
        handles.into_iter().map(|h| h.join().unwrap()).collect()
    });
    assert!(alone.iter().any(|f| f.abs() > 1.0), "the run must excite the seat");
    for r in results {
        assert_eq!(r, alone);
    }
}

/// Bit for bit (`assert_eq!` on f64), also without friction, where the steps off the stops are
/// exact and their cached exponential is not in the serialized state (issue 13).
#[test]
fn fmu_state_get_set_and_serialize_reproduce_the_continuation() {
    let seat = Seat::open();
    for f_s in [25.0, 0.0] {
        let (name_a, name_b) = (format!("state-a-{f_s}"), format!("state-b-{f_s}"));
        state_round_trip(&seat, &name_a, &name_b, f_s);
    }
}

fn state_round_trip(seat: &Seat, name_a: &str, name_b: &str, f_s: f64) {
    let a = seat.initialised_with(name_a, f_s);
    seat.run(a, 0.0, 700);
    unsafe {
        let mut state: fmi2FMUstate = null_mut();
        assert_eq!((seat.get_state)(a, &mut state), OK);
        let continuation = seat.run(a, 0.7, 800);
        // Back in time, same instance.
        assert_eq!((seat.set_state)(a, state), OK);
        assert_eq!(seat.run(a, 0.7, 800), continuation);
        // Serialized, restored into another instance.
        let mut size = 0usize;
        assert_eq!((seat.state_size)(a, state, &mut size), OK);
        let mut bytes = vec![0 as fmi2Byte; size];
        assert_refused((seat.serialize)(a, state, bytes.as_mut_ptr(), size - 1), name_a, "is smaller than the state's");
        assert_eq!((seat.serialize)(a, state, bytes.as_mut_ptr(), size), OK);
        let b = seat.new_instance(name_b);
        let mut restored: fmi2FMUstate = null_mut();
        assert_eq!((seat.deserialize)(b, bytes.as_ptr(), size, &mut restored), OK);
        assert_eq!((seat.set_state)(b, restored), OK);
        assert_eq!(seat.run(b, 0.7, 800), continuation);
        // Corrupt or foreign bytes are refused, with the reason.
        bytes[3] ^= 0x55;
        let mut bad: fmi2FMUstate = null_mut();
        assert_refused((seat.deserialize)(b, bytes.as_ptr(), size, &mut bad), name_b, "not a serialized FMU state");
        assert_eq!((seat.free_state)(a, &mut state), OK);
        assert!(state.is_null());
        assert_eq!((seat.free_state)(b, &mut restored), OK);
        (seat.free)(a);
        (seat.free)(b);
    }
}

#[test]
fn log_categories_are_filtered_per_set_debug_logging() {
    let seat = Seat::open();
    let set_debug: fmi2SetDebugLoggingTYPE = seat.fmu.function("fmi2SetDebugLogging");
    let set_debug = set_debug.unwrap();
    let name = "logging";
    let inst = seat.new_instance(name);
    unsafe {
        assert_eq!((seat.setup)(inst, 0, 0.0, 0.0, 0, 0.0), OK);
        assert!(take_messages(name).is_empty(), "logCalls is off unless asked for");
        let calls = [c("logCalls")];
        let categories = [calls[0].as_ptr()];
        assert_eq!(set_debug(inst, 1, 1, categories.as_ptr()), OK);
        assert_eq!((seat.enter)(inst), OK);
        assert_eq!(take_messages(name), ["fmi2EnterInitializationMode"]);
        // Errors are reported unless their category is switched off.
        let errors = [c("logStatusError")];
        assert_eq!(set_debug(inst, 0, 1, [errors[0].as_ptr()].as_ptr()), OK);
        assert_eq!((seat.enter)(inst), ERROR);
        assert_eq!(take_messages(name), Vec::<String>::new());
        assert_eq!(set_debug(inst, 1, 0, null()), OK);
        let unknown = [c("logEverything")];
        assert_eq!(set_debug(inst, 1, 1, [unknown[0].as_ptr()].as_ptr()), ERROR);
        assert!(take_messages(name).iter().any(|m| m.contains("unknown log category 'logEverything' (declared: logCalls, logStatusWarning, logStatusDiscard, logStatusError)")));
        (seat.free)(inst);
    }
}
