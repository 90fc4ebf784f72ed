//! The C boundary: generic bodies of the FMI 2.0 functions that [`crate::export_fmu!`] exports.
//!
//! Here, and only here, raw pointers become references and slices. Every body
//! - checks each pointer it dereferences (null, alignment, and for components and FMU states a
//!   tag written at creation and erased when freed, plus the model's type),
//! - runs inside `catch_unwind`, so no panic unwinds into the master,
//! - returns a status and logs the reason for anything other than fmi2OK.
//! There is no global state: everything an instance needs is in its own allocation.

use crate::description;
use crate::instance::{Call, Instance, Scalar, Snapshot, State, Status};
use crate::logging::{Category, Logger};
use crate::model::Model;
use fmi_sys::fmi2::*;
use std::any::TypeId;
use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

const COMPONENT_TAG: u64 = 0x4632_534c_4156_4521; // "F2SLAVE!"
const STATE_TAG: u64 = 0x4632_5354_4154_4521; // "F2STATE!"
const FREED_TAG: u64 = 0xdead_dead_dead_dead;

/// Serialized FMU states start with this, then the format version, the model's state version
/// and the GUID, so a state is only ever restored into an instance of the same interface.
const SERIAL_MAGIC: &[u8; 8] = b"RSFMU2ST";
const SERIAL_FORMAT: u32 = 1;
const GUID_LEN: usize = 38;

#[repr(C)]
struct Component<M: Model> {
    tag: u64,
    model_type: TypeId,
    instance: Instance<M>,
}

#[repr(C)]
struct StateBox<M: Model> {
    tag: u64,
    model_type: TypeId,
    snapshot: Snapshot<M>,
}

fn status(s: Status) -> fmi2Status {
    match s {
        Status::Ok => fmi2Status_fmi2OK,
        Status::Warning => fmi2Status_fmi2Warning,
        Status::Discard => fmi2Status_fmi2Discard,
        Status::Error => fmi2Status_fmi2Error,
        Status::Fatal => fmi2Status_fmi2Fatal,
    }
}

fn panic_text(payload: &(dyn std::any::Any + Send)) -> String {
    payload
        .downcast_ref::<&str>()
        .map(|s| s.to_string())
        .or_else(|| payload.downcast_ref::<String>().cloned())
        .unwrap_or_else(|| "unknown panic".into())
}

/// Turns the master's component pointer into our instance, or `None` if it is not one.
///
/// # Safety
/// `c` must be null or point to readable memory of at least a tag's size: the standard requires
/// the master to pass the pointer fmi2Instantiate returned. A pointer that was freed cannot be
/// detected without global state; the erased tag catches a double free as long as the memory has
/// not been reused.
unsafe fn component<'a, M: Model>(c: fmi2Component) -> Option<&'a mut Component<M>> {
    if c.is_null() || (c as usize) % std::mem::align_of::<Component<M>>() != 0 {
        return None;
    }
    let candidate = c as *mut Component<M>;
    // SAFETY: non-null, aligned; tag and type are checked before the rest is used.
    unsafe {
        if (*candidate).tag != COMPONENT_TAG || (*candidate).model_type != TypeId::of::<M>() {
            return None;
        }
        Some(&mut *candidate)
    }
}

/// Runs `body` on the instance behind `c`, guarding against foreign pointers and panics.
unsafe fn with_instance<M: Model>(c: fmi2Component, body: impl FnOnce(&mut Instance<M>) -> Status) -> fmi2Status {
    // SAFETY: see `component`.
    let Some(component) = (unsafe { component::<M>(c) }) else {
        return fmi2Status_fmi2Error;
    };
    let instance = &mut component.instance;
    match catch_unwind(AssertUnwindSafe(|| body(&mut *instance))) {
        Ok(s) => status(instance.settle(s)),
        Err(payload) => {
            instance.state = State::Error;
            instance.error(format!("internal error (caught panic: {}); call fmi2Reset or fmi2FreeInstance", panic_text(payload.as_ref())));
            fmi2Status_fmi2Error
        }
    }
}

/// A slice from a C array, refusing null pointers (unless empty) and absurd lengths.
unsafe fn slice<'a, T>(ptr: *const T, len: usize, what: &str, instance: &Instance<impl Model>) -> Result<&'a [T], Status> {
    if len == 0 {
        return Ok(&[]);
    }
    if ptr.is_null() || (ptr as usize) % std::mem::align_of::<T>() != 0 || len > (isize::MAX as usize) / std::mem::size_of::<T>().max(1) {
        return Err(instance.error(format!("{what} is a null or misaligned pointer for {len} elements")));
    }
    // SAFETY: non-null, aligned, bounded length; the master guarantees `len` valid elements.
    Ok(unsafe { std::slice::from_raw_parts(ptr, len) })
}

unsafe fn slice_mut<'a, T>(ptr: *mut T, len: usize, what: &str, instance: &Instance<impl Model>) -> Result<&'a mut [T], Status> {
    if len == 0 {
        return Ok(&mut []);
    }
    if ptr.is_null() || (ptr as usize) % std::mem::align_of::<T>() != 0 || len > (isize::MAX as usize) / std::mem::size_of::<T>().max(1) {
        return Err(instance.error(format!("{what} is a null or misaligned pointer for {len} elements")));
    }
    // SAFETY: as in `slice`.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, len) })
}

unsafe fn c_str<'a>(ptr: fmi2String) -> Option<&'a str> {
    if ptr.is_null() {
        return None;
    }
    // SAFETY: non-null; the master passes NUL-terminated strings.
    unsafe { CStr::from_ptr(ptr) }.to_str().ok()
}

pub fn types_platform() -> *const c_char {
    c"default".as_ptr()
}

pub fn version() -> *const c_char {
    c"2.0".as_ptr()
}

/// # Safety
/// Arguments as in fmi2Instantiate.
pub unsafe fn instantiate<M: Model>(
    instance_name: fmi2String,
    fmu_type: fmi2Type,
    guid: fmi2String,
    _resource_location: fmi2String,
    functions: *const fmi2CallbackFunctions,
    _visible: fmi2Boolean,
    logging_on: fmi2Boolean,
) -> fmi2Component {
    let result = catch_unwind(AssertUnwindSafe(|| {
        let (callback, environment) = if functions.is_null() || (functions as usize) % std::mem::align_of::<fmi2CallbackFunctions>() != 0 {
            (None, std::ptr::null_mut())
        } else {
            // SAFETY: non-null and aligned; the standard requires a valid struct. It is copied,
            // so the master need not keep it alive.
            let f = unsafe { &*functions };
            (f.logger, f.componentEnvironment)
        };
        // SAFETY: strings from the master, checked for null.
        let name = unsafe { c_str(instance_name) };
        let logger = Logger::new(callback, environment, name.unwrap_or("?"), logging_on != 0);
        let refuse = |message: String| {
            logger.log(Status::Error, Category::StatusError, &message);
            std::ptr::null_mut()
        };
        if functions.is_null() {
            return std::ptr::null_mut();
        }
        let Some(name) = name.filter(|n| !n.is_empty()) else {
            return refuse("fmi2Instantiate: instanceName must be a non-empty UTF-8 string".into());
        };
        if fmu_type != fmi2Type_fmi2CoSimulation {
            return refuse(format!("fmi2Instantiate: {} supports Co-Simulation only (fmuType = {fmu_type}, expected fmi2CoSimulation = 1)", M::NAME));
        }
        let expected = description::guid::<M>();
        // SAFETY: checked for null.
        match unsafe { c_str(guid) } {
            Some(g) if g == expected => {}
            other => return refuse(format!("fmi2Instantiate: GUID {other:?} does not match this binary's {expected}: modelDescription.xml and binary are from different builds")),
        }
        let boxed = Box::new(Component { tag: COMPONENT_TAG, model_type: TypeId::of::<M>(), instance: Instance::<M>::new(logger) });
        boxed.instance.logger.log(Status::Ok, Category::Calls, &format!("fmi2Instantiate: instance '{name}' of {}", M::NAME));
        Box::into_raw(boxed) as fmi2Component
    }));
    result.unwrap_or(std::ptr::null_mut())
}

/// # Safety
/// `c` as returned by [`instantiate`].
pub unsafe fn free_instance<M: Model>(c: fmi2Component) {
    // SAFETY: see `component`.
    let Some(component) = (unsafe { component::<M>(c) }) else { return };
    if component.instance.check_state(Call::FreeInstance).is_err() {
        return;
    }
    component.tag = FREED_TAG;
    // SAFETY: the pointer came from Box::into_raw in `instantiate` and the tag was valid.
    let boxed = unsafe { Box::from_raw(component as *mut Component<M>) };
    let _ = catch_unwind(AssertUnwindSafe(move || drop(boxed)));
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn set_debug_logging<M: Model>(c: fmi2Component, logging_on: fmi2Boolean, n: usize, categories: *const fmi2String) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, |inst| {
            if let Err(s) = inst.check_state(Call::SetDebugLogging) {
                return s;
            }
            let names = match slice(categories, n, "categories", inst) {
                Ok(v) => v,
                Err(s) => return s,
            };
            let mut list = Vec::with_capacity(n);
            for &p in names {
                match c_str(p) {
                    Some(s) => list.push(s),
                    None => return inst.error("fmi2SetDebugLogging: a category is a null or non-UTF-8 string"),
                }
            }
            match inst.logger.set_categories(logging_on != 0, &list) {
                Ok(()) => Status::Ok,
                Err(message) => inst.error(format!("fmi2SetDebugLogging: {message}")),
            }
        })
    }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn setup_experiment<M: Model>(c: fmi2Component, tol_defined: fmi2Boolean, tol: f64, start: f64, stop_defined: fmi2Boolean, stop: f64) -> fmi2Status {
    unsafe { with_instance::<M>(c, |inst| inst.setup_experiment((tol_defined != 0).then_some(tol), start, (stop_defined != 0).then_some(stop))) }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn enter_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance::<M>(c, |inst| inst.enter_initialization_mode()) }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn exit_initialization_mode<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance::<M>(c, |inst| inst.exit_initialization_mode()) }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn terminate<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance::<M>(c, |inst| inst.terminate()) }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn reset<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { with_instance::<M>(c, |inst| inst.reset()) }
}

unsafe fn get<M: Model, T: Scalar, C>(c: fmi2Component, vr: *const u32, nvr: usize, value: *mut C, convert: impl Fn(T) -> C) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, |inst| {
            let vrs = match slice(vr, nvr, "vr", inst) {
                Ok(v) => v,
                Err(s) => return s,
            };
            let out = match slice_mut(value, nvr, "value", inst) {
                Ok(v) => v,
                Err(s) => return s,
            };
            inst.get_values(vrs, out, convert)
        })
    }
}

unsafe fn set<M: Model, T: Scalar, C: Copy>(c: fmi2Component, vr: *const u32, nvr: usize, value: *const C, convert: impl Fn(C) -> T) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, |inst| {
            let vrs = match slice(vr, nvr, "vr", inst) {
                Ok(v) => v,
                Err(s) => return s,
            };
            let values = match slice(value, nvr, "value", inst) {
                Ok(v) => v,
                Err(s) => return s,
            };
            inst.set_values(vrs, values, convert)
        })
    }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn get_real<M: Model>(c: fmi2Component, vr: *const u32, nvr: usize, value: *mut f64) -> fmi2Status {
    unsafe { get::<M, f64, f64>(c, vr, nvr, value, |v| v) }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn get_integer<M: Model>(c: fmi2Component, vr: *const u32, nvr: usize, value: *mut i32) -> fmi2Status {
    unsafe { get::<M, i32, i32>(c, vr, nvr, value, |v| v) }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn get_boolean<M: Model>(c: fmi2Component, vr: *const u32, nvr: usize, value: *mut i32) -> fmi2Status {
    unsafe { get::<M, bool, i32>(c, vr, nvr, value, |v| v as i32) }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn set_real<M: Model>(c: fmi2Component, vr: *const u32, nvr: usize, value: *const f64) -> fmi2Status {
    unsafe { set::<M, f64, f64>(c, vr, nvr, value, |v| v) }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn set_integer<M: Model>(c: fmi2Component, vr: *const u32, nvr: usize, value: *const i32) -> fmi2Status {
    unsafe { set::<M, i32, i32>(c, vr, nvr, value, |v| v) }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn set_boolean<M: Model>(c: fmi2Component, vr: *const u32, nvr: usize, value: *const i32) -> fmi2Status {
    unsafe { set::<M, bool, i32>(c, vr, nvr, value, |v| v != 0) }
}

/// We declare no String variables: any value reference is unknown.
///
/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn get_string<M: Model>(c: fmi2Component, vr: *const u32, nvr: usize, _value: *mut fmi2String) -> fmi2Status {
    unsafe { no_strings::<M>(c, vr, nvr, Call::Get) }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn set_string<M: Model>(c: fmi2Component, vr: *const u32, nvr: usize, _value: *const fmi2String) -> fmi2Status {
    unsafe { no_strings::<M>(c, vr, nvr, Call::Set) }
}

unsafe fn no_strings<M: Model>(c: fmi2Component, vr: *const u32, nvr: usize, call: Call) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, |inst| {
            if let Err(s) = inst.check_state(call) {
                return s;
            }
            match slice(vr, nvr, "vr", inst) {
                Ok([]) => Status::Ok,
                Ok([first, ..]) => inst.error(format!("unknown String value reference {first}: {} has no String variables", M::NAME)),
                Err(s) => s,
            }
        })
    }
}

/// # Safety
/// `s` must be null or a pointer created by [`get_fmu_state`] / [`deserialize_fmu_state`].
unsafe fn state_box<'a, M: Model>(s: fmi2FMUstate) -> Option<&'a mut StateBox<M>> {
    if s.is_null() || (s as usize) % std::mem::align_of::<StateBox<M>>() != 0 {
        return None;
    }
    let candidate = s as *mut StateBox<M>;
    unsafe {
        if (*candidate).tag != STATE_TAG || (*candidate).model_type != TypeId::of::<M>() {
            return None;
        }
        Some(&mut *candidate)
    }
}

fn new_state_box<M: Model>(snapshot: Snapshot<M>) -> fmi2FMUstate {
    Box::into_raw(Box::new(StateBox { tag: STATE_TAG, model_type: TypeId::of::<M>(), snapshot })) as fmi2FMUstate
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn get_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, |inst| {
            if let Err(s) = inst.check_state(Call::FmuState) {
                return s;
            }
            if state.is_null() {
                return inst.error("fmi2GetFMUstate: FMUstate is a null pointer");
            }
            // A non-null *state is a previous state of ours to be overwritten (FMI 2.0, 2.1.8).
            if (*state).is_null() {
                *state = new_state_box(inst.snapshot());
                return Status::Ok;
            }
            match state_box::<M>(*state) {
                Some(existing) => {
                    existing.snapshot = inst.snapshot();
                    Status::Ok
                }
                None => inst.error("fmi2GetFMUstate: *FMUstate is neither NULL nor a state of this FMU"),
            }
        })
    }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn set_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, |inst| {
            if let Err(s) = inst.check_state(Call::FmuState) {
                return s;
            }
            match state_box::<M>(state) {
                Some(b) => {
                    inst.restore(&b.snapshot);
                    Status::Ok
                }
                None => inst.error("fmi2SetFMUstate: FMUstate is not a state of this FMU (null, freed or foreign)"),
            }
        })
    }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn free_fmu_state<M: Model>(c: fmi2Component, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, |inst| {
            if let Err(s) = inst.check_state(Call::FmuState) {
                return s;
            }
            if state.is_null() || (*state).is_null() {
                return Status::Ok; // freeing nothing is allowed
            }
            match state_box::<M>(*state) {
                Some(b) => {
                    b.tag = FREED_TAG;
                    drop(Box::from_raw(b as *mut StateBox<M>));
                    *state = std::ptr::null_mut();
                    Status::Ok
                }
                None => inst.error("fmi2FreeFMUstate: *FMUstate is not a state of this FMU (already freed or foreign)"),
            }
        })
    }
}

fn serialize<M: Model>(snapshot: &Snapshot<M>) -> Result<Vec<u8>, String> {
    let mut bytes = Vec::with_capacity(64);
    bytes.extend_from_slice(SERIAL_MAGIC);
    bytes.extend_from_slice(&SERIAL_FORMAT.to_le_bytes());
    bytes.extend_from_slice(&M::STATE_VERSION.to_le_bytes());
    let guid = description::guid::<M>();
    debug_assert_eq!(guid.len(), GUID_LEN);
    bytes.extend_from_slice(guid.as_bytes());
    postcard::to_extend(snapshot, bytes).map_err(|e| format!("cannot serialize the FMU state: {e}"))
}

fn deserialize<M: Model>(bytes: &[u8]) -> Result<Snapshot<M>, String> {
    let header = SERIAL_MAGIC.len() + 8 + GUID_LEN;
    if bytes.len() < header || &bytes[..8] != SERIAL_MAGIC {
        return Err("the bytes are not a serialized FMU state of this project's FMUs".into());
    }
    let format = u32::from_le_bytes(bytes[8..12].try_into().unwrap_or_default());
    let version = u32::from_le_bytes(bytes[12..16].try_into().unwrap_or_default());
    if format != SERIAL_FORMAT || version != M::STATE_VERSION {
        return Err(format!("serialized state has format {format}, state version {version}; this binary reads format {SERIAL_FORMAT}, version {}", M::STATE_VERSION));
    }
    let guid = std::str::from_utf8(&bytes[16..header]).unwrap_or("?");
    let expected = description::guid::<M>();
    if guid != expected {
        return Err(format!("serialized state belongs to GUID {guid}, this FMU is {expected}"));
    }
    postcard::from_bytes(&bytes[header..]).map_err(|e| format!("the serialized state is corrupt: {e}"))
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn serialized_fmu_state_size<M: Model>(c: fmi2Component, state: fmi2FMUstate, size: *mut usize) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, |inst| {
            if let Err(s) = inst.check_state(Call::FmuState) {
                return s;
            }
            let Some(b) = state_box::<M>(state) else {
                return inst.error("fmi2SerializedFMUstateSize: FMUstate is not a state of this FMU");
            };
            if size.is_null() {
                return inst.error("fmi2SerializedFMUstateSize: size is a null pointer");
            }
            match serialize(&b.snapshot) {
                Ok(bytes) => {
                    *size = bytes.len();
                    Status::Ok
                }
                Err(message) => inst.error(message),
            }
        })
    }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn serialize_fmu_state<M: Model>(c: fmi2Component, state: fmi2FMUstate, out: *mut fmi2Byte, size: usize) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, |inst| {
            if let Err(s) = inst.check_state(Call::FmuState) {
                return s;
            }
            let Some(b) = state_box::<M>(state) else {
                return inst.error("fmi2SerializeFMUstate: FMUstate is not a state of this FMU");
            };
            let bytes = match serialize(&b.snapshot) {
                Ok(bytes) => bytes,
                Err(message) => return inst.error(message),
            };
            if size < bytes.len() {
                return inst.error(format!("fmi2SerializeFMUstate: buffer of {size} bytes is smaller than the state's {} bytes (fmi2SerializedFMUstateSize)", bytes.len()));
            }
            let target = match slice_mut(out as *mut u8, bytes.len(), "serializedState", inst) {
                Ok(t) => t,
                Err(s) => return s,
            };
            target.copy_from_slice(&bytes);
            Status::Ok
        })
    }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn deserialize_fmu_state<M: Model>(c: fmi2Component, bytes: *const fmi2Byte, size: usize, state: *mut fmi2FMUstate) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, |inst| {
            if let Err(s) = inst.check_state(Call::FmuState) {
                return s;
            }
            if state.is_null() {
                return inst.error("fmi2DeSerializeFMUstate: FMUstate is a null pointer");
            }
            let data = match slice(bytes as *const u8, size, "serializedState", inst) {
                Ok(d) => d,
                Err(s) => return s,
            };
            let snapshot = match deserialize::<M>(data) {
                Ok(s) => s,
                Err(message) => return inst.error(format!("fmi2DeSerializeFMUstate: {message}")),
            };
            if !(*state).is_null() {
                match state_box::<M>(*state) {
                    Some(existing) => {
                        existing.snapshot = snapshot;
                        return Status::Ok;
                    }
                    None => return inst.error("fmi2DeSerializeFMUstate: *FMUstate is neither NULL nor a state of this FMU"),
                }
            }
            *state = new_state_box(snapshot);
            Status::Ok
        })
    }
}

/// Unsupported capability: refuse with the capability flag that says so.
unsafe fn unsupported<M: Model>(c: fmi2Component, call: Call, reason: &'static str) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, |inst| {
            if let Err(s) = inst.check_state(call) {
                return s;
            }
            inst.error(format!("{} is not supported: {reason}", call.function_name()))
        })
    }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn get_directional_derivative<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { unsupported::<M>(c, Call::DirectionalDerivative, "providesDirectionalDerivative=\"false\" in modelDescription.xml") }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn set_real_input_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { unsupported::<M>(c, Call::SetInputDerivatives, "canInterpolateInputs=\"false\": inputs are held constant over a step") }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn get_real_output_derivatives<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { unsupported::<M>(c, Call::GetOutputDerivatives, "maxOutputDerivativeOrder=\"0\"") }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn do_step<M: Model>(c: fmi2Component, t: f64, h: f64, _no_set_prior: fmi2Boolean) -> fmi2Status {
    unsafe { with_instance::<M>(c, |inst| inst.do_step(t, h)) }
}

/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn cancel_step<M: Model>(c: fmi2Component) -> fmi2Status {
    unsafe { unsupported::<M>(c, Call::CancelStep, "canRunAsynchronuously=\"false\": no step is ever pending") }
}

/// fmi2GetXXXStatus: only fmi2LastSuccessfulTime (Real) and fmi2Terminated (Boolean) exist for a
/// synchronous slave; other kinds are not available and return fmi2Discard, as the standard says.
///
/// # Safety
/// FMI 2.0 arguments.
pub unsafe fn get_status<M: Model, T>(c: fmi2Component, kind: fmi2StatusKind, value: *mut T, answer: impl FnOnce(fmi2StatusKind, &Instance<M>) -> Option<T>) -> fmi2Status {
    unsafe {
        with_instance::<M>(c, |inst| {
            if let Err(s) = inst.check_state(Call::GetStatus) {
                return s;
            }
            if value.is_null() {
                return inst.error("fmi2GetXXXStatus: value is a null pointer");
            }
            match answer(kind, inst) {
                Some(v) => {
                    *value = v;
                    Status::Ok
                }
                None => {
                    inst.logger.log(Status::Discard, Category::StatusDiscard, &format!("status kind {kind} is not available from this type of fmi2GetXXXStatus (steps are synchronous)"));
                    Status::Discard
                }
            }
        })
    }
}

pub fn real_status<M: Model>(kind: fmi2StatusKind, inst: &Instance<M>) -> Option<f64> {
    (kind == fmi2StatusKind_fmi2LastSuccessfulTime).then_some(inst.time)
}

pub fn boolean_status<M: Model>(kind: fmi2StatusKind, _inst: &Instance<M>) -> Option<fmi2Boolean> {
    // The slave never asks to terminate on its own.
    (kind == fmi2StatusKind_fmi2Terminated).then_some(0)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::StepError;
    use crate::variable::Variable;
    use serde::{Deserialize, Serialize};

    #[derive(Debug, Clone, Default, Serialize, Deserialize)]
    struct Probe {
        u: f64,
    }

    impl Model for Probe {
        const NAME: &'static str = "Probe";
        const DESCRIPTION: &'static str = "";
        const DOCUMENTATION: &'static str = "";
        fn variables() -> Vec<Variable<Self>> {
            vec![Variable::input("u", "", |m: &Probe| m.u, |m: &mut Probe, x| m.u = x)]
        }
        fn initialize(&mut self, _t: f64) -> Result<(), String> {
            Ok(())
        }
        fn do_step(&mut self, _t: f64, _h: f64) -> Result<(), StepError> {
            Ok(())
        }
    }

    fn stepping() -> fmi2Component {
        let guid = std::ffi::CString::new(description::guid::<Probe>()).unwrap();
        let functions = fmi2CallbackFunctions { logger: None, allocateMemory: None, freeMemory: None, stepFinished: None, componentEnvironment: std::ptr::null_mut() };
        unsafe {
            let c = instantiate::<Probe>(c"p".as_ptr(), fmi2Type_fmi2CoSimulation, guid.as_ptr(), std::ptr::null(), &functions, 0, 0);
            assert!(!c.is_null());
            assert_eq!(enter_initialization_mode::<Probe>(c), fmi2Status_fmi2OK);
            assert_eq!(exit_initialization_mode::<Probe>(c), fmi2Status_fmi2OK);
            c
        }
    }

    /// Whatever returned the status, the boundary moves the instance: Error allows only restore,
    /// reset and free (and the getters); Fatal only free.
    #[test]
    fn error_and_fatal_statuses_set_the_state() {
        unsafe {
            let c = stepping();
            let mut saved: fmi2FMUstate = std::ptr::null_mut();
            assert_eq!(get_fmu_state::<Probe>(c, &mut saved), fmi2Status_fmi2OK);
            assert_eq!(with_instance::<Probe>(c, |_| Status::Error), fmi2Status_fmi2Error);
            assert_eq!(do_step::<Probe>(c, 0.0, 1e-3, 0), fmi2Status_fmi2Error);
            assert_eq!(set_real::<Probe>(c, [0].as_ptr(), 1, [1.0].as_ptr()), fmi2Status_fmi2Error);
            let mut u = [f64::NAN];
            assert_eq!(get_real::<Probe>(c, [0].as_ptr(), 1, u.as_mut_ptr()), fmi2Status_fmi2OK);
            assert_eq!(set_fmu_state::<Probe>(c, saved), fmi2Status_fmi2OK);
            assert_eq!(do_step::<Probe>(c, 0.0, 1e-3, 0), fmi2Status_fmi2OK);
            assert_eq!(with_instance::<Probe>(c, |_| Status::Error), fmi2Status_fmi2Error);
            assert_eq!(reset::<Probe>(c), fmi2Status_fmi2OK);
            assert_eq!(enter_initialization_mode::<Probe>(c), fmi2Status_fmi2OK);
            assert_eq!(with_instance::<Probe>(c, |_| Status::Fatal), fmi2Status_fmi2Fatal);
            for status in [reset::<Probe>(c), set_fmu_state::<Probe>(c, saved), get_real::<Probe>(c, [0].as_ptr(), 1, u.as_mut_ptr()), exit_initialization_mode::<Probe>(c)] {
                assert_eq!(status, fmi2Status_fmi2Error);
            }
            // A refusal in the fatal state does not make it merely erroneous.
            assert_eq!(component::<Probe>(c).map(|c| c.instance.state), Some(State::Fatal));
            assert_eq!(free_fmu_state::<Probe>(c, &mut saved), fmi2Status_fmi2Error);
            free_instance::<Probe>(c);
        }
    }
}
