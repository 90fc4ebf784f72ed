//! One FMU instance: the FMI 2.0 co-simulation state machine and argument checks, in safe Rust.
//!
//! Every rule of the standard that concerns call order, value references, ranges and time lives
//! here, once, for all models. The C boundary ([`crate::ffi`]) only converts pointers to slices.

use crate::logging::{Category, Logger};
use crate::model::{Model, StepError};
use crate::variable::{Access, Causality, ScalarType, Variability, Variable};
use serde::{Deserialize, Serialize};

/// FMI 2.0 co-simulation states (Fig. 8 of the standard). `StepInProgress` and `StepCanceled`
/// cannot occur: our steps are synchronous (canRunAsynchronuously = false).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum State {
    Instantiated,
    InitializationMode,
    StepComplete,
    StepFailed,
    Terminated,
    Error,
    Fatal,
}

/// The functions whose legality depends on the state.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Call {
    SetDebugLogging,
    SetupExperiment,
    EnterInitializationMode,
    ExitInitializationMode,
    Terminate,
    Reset,
    Get,
    Set,
    FmuState,
    DirectionalDerivative,
    SetInputDerivatives,
    GetOutputDerivatives,
    DoStep,
    CancelStep,
    GetStatus,
    FreeInstance,
}

impl Call {
    pub fn function_name(self) -> &'static str {
        match self {
            Call::SetDebugLogging => "fmi2SetDebugLogging",
            Call::SetupExperiment => "fmi2SetupExperiment",
            Call::EnterInitializationMode => "fmi2EnterInitializationMode",
            Call::ExitInitializationMode => "fmi2ExitInitializationMode",
            Call::Terminate => "fmi2Terminate",
            Call::Reset => "fmi2Reset",
            Call::Get => "fmi2GetReal/Integer/Boolean/String",
            Call::Set => "fmi2SetReal/Integer/Boolean/String",
            Call::FmuState => "fmi2Get/Set/Free/SerializeFMUstate",
            Call::DirectionalDerivative => "fmi2GetDirectionalDerivative",
            Call::SetInputDerivatives => "fmi2SetRealInputDerivatives",
            Call::GetOutputDerivatives => "fmi2GetRealOutputDerivatives",
            Call::DoStep => "fmi2DoStep",
            Call::CancelStep => "fmi2CancelStep",
            Call::GetStatus => "fmi2GetStatus",
            Call::FreeInstance => "fmi2FreeInstance",
        }
    }
}

impl State {
    /// The standard's table of which function may be called in which state.
    pub fn allows(self, call: Call) -> bool {
        use State::*;
        match call {
            Call::SetDebugLogging | Call::Reset | Call::FmuState | Call::FreeInstance => self != Fatal || call == Call::FreeInstance,
            Call::SetupExperiment | Call::EnterInitializationMode => self == Instantiated,
            Call::ExitInitializationMode => self == InitializationMode,
            Call::Terminate => matches!(self, StepComplete | StepFailed),
            Call::Get | Call::DirectionalDerivative => matches!(self, InitializationMode | StepComplete | StepFailed | Terminated | Error),
            Call::Set | Call::SetInputDerivatives => matches!(self, Instantiated | InitializationMode | StepComplete),
            Call::GetOutputDerivatives => matches!(self, StepComplete | StepFailed | Terminated | Error),
            Call::DoStep => self == StepComplete,
            Call::CancelStep => false,
            Call::GetStatus => matches!(self, StepComplete | StepFailed | Terminated),
        }
    }
}

/// What an FMI function returns, before conversion to the C enum.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Status {
    Ok,
    Warning,
    Discard,
    Error,
    Fatal,
}

/// The values an FMU state carries: everything needed to continue exactly.
#[derive(Clone, Serialize, Deserialize)]
pub struct Snapshot<M> {
    pub state: State,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    pub last_step_status: u8,
    pub model: M,
}

pub struct Instance<M: Model> {
    pub logger: Logger,
    pub variables: Vec<Variable<M>>,
    dispatch: Dispatch<M>,
    pub state: State,
    pub model: M,
    pub time: f64,
    pub start_time: f64,
    pub stop_time: Option<f64>,
    /// Parameters or inputs changed in initialisation mode since `initialize` last ran.
    init_dirty: bool,
    /// 0 = OK, 2 = Discard: what fmi2GetStatus(fmi2DoStepStatus) reports.
    last_step_status: u8,
}

/// Result of an FMI call: the status; every non-OK status has been logged already.
pub type CallResult = Status;

/// Bit of a state in [`Slot::settable`]; only these three states allow fmi2SetXXX at all.
fn state_bit(state: State) -> u8 {
    match state {
        State::Instantiated => 1,
        State::InitializationMode => 2,
        State::StepComplete => 4,
        _ => 0,
    }
}

/// Whether the standard allows setting `v` in `state` (the one rule, for the dispatch table
/// and for the error message).
fn settable_in<M>(v: &Variable<M>, state: State) -> bool {
    v.is_settable()
        && match state {
            State::Instantiated | State::InitializationMode => v.variability != Variability::Constant,
            State::StepComplete => v.causality == Causality::Input || (v.causality == Causality::Parameter && v.variability == Variability::Tunable),
            _ => false,
        }
}

/// What get/set need of one value reference on the success path, built once per instance from
/// the variable table: the accessors, the range as one pair of comparisons (unbounded sides at
/// +-f64::MAX, so that NaN and infinities fail it too) and the states in which it may be set.
/// Anything that fails here is reported from the table itself (`Instance::refuse_set`).
pub struct Slot<M, T> {
    get: fn(&M) -> T,
    set: Option<fn(&mut M, T)>,
    lo: f64,
    hi: f64,
    settable: u8,
}

/// Per type, indexed by value reference; `None` where the reference is of another type.
pub struct Dispatch<M> {
    real: Vec<Option<Slot<M, f64>>>,
    integer: Vec<Option<Slot<M, i32>>>,
    boolean: Vec<Option<Slot<M, bool>>>,
}

impl<M> Dispatch<M> {
    fn new(variables: &[Variable<M>]) -> Self {
        fn none<S>(n: usize) -> Vec<Option<S>> {
            (0..n).map(|_| None).collect()
        }
        let n = variables.len();
        let mut d = Dispatch { real: none(n), integer: none(n), boolean: none(n) };
        for (i, v) in variables.iter().enumerate() {
            let lo = v.min.map_or(-f64::MAX, |x| x.max(-f64::MAX));
            let hi = v.max.map_or(f64::MAX, |x| x.min(f64::MAX));
            let settable = [State::Instantiated, State::InitializationMode, State::StepComplete]
                .into_iter()
                .filter(|&s| settable_in(v, s))
                .fold(0, |bits, s| bits | state_bit(s));
            match v.access {
                Access::Real { get, set } => d.real[i] = Some(Slot { get, set, lo, hi, settable }),
                Access::Integer { get, set } => d.integer[i] = Some(Slot { get, set, lo, hi, settable }),
                Access::Boolean { get, set } => d.boolean[i] = Some(Slot { get, set, lo, hi, settable }),
            }
        }
        d
    }
}

/// The value types of fmi2Get/SetReal, Integer and Boolean.
pub trait Scalar: Copy + 'static {
    const TYPE: ScalarType;
    fn table<M>(d: &Dispatch<M>) -> &[Option<Slot<M, Self>>];
    /// For the range check (booleans 0/1).
    fn as_f64(self) -> f64;
}

impl Scalar for f64 {
    const TYPE: ScalarType = ScalarType::Real;
    fn table<M>(d: &Dispatch<M>) -> &[Option<Slot<M, f64>>] {
        &d.real
    }
    fn as_f64(self) -> f64 {
        self
    }
}

impl Scalar for i32 {
    const TYPE: ScalarType = ScalarType::Integer;
    fn table<M>(d: &Dispatch<M>) -> &[Option<Slot<M, i32>>] {
        &d.integer
    }
    fn as_f64(self) -> f64 {
        self as f64
    }
}

impl Scalar for bool {
    const TYPE: ScalarType = ScalarType::Boolean;
    fn table<M>(d: &Dispatch<M>) -> &[Option<Slot<M, bool>>] {
        &d.boolean
    }
    fn as_f64(self) -> f64 {
        self as i32 as f64
    }
}

impl<M: Model> Instance<M> {
    pub fn new(logger: Logger) -> Self {
        let variables = M::variables();
        Instance {
            logger,
            dispatch: Dispatch::new(&variables),
            variables,
            state: State::Instantiated,
            model: M::default(),
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            init_dirty: true,
            last_step_status: 0,
        }
    }

    /// The state a call's status leaves the instance in (FMI 2.0 section 2.1.3): after fmi2Error
    /// the simulation cannot be continued, only restored (fmi2SetFMUstate), reset or freed; after
    /// fmi2Fatal only freed. The C boundary applies it to every call, so no path can forget it.
    pub fn settle(&mut self, status: Status) -> Status {
        match status {
            Status::Error if self.state != State::Fatal => self.state = State::Error,
            Status::Fatal => self.state = State::Fatal,
            _ => {}
        }
        status
    }

    pub fn error(&self, message: impl AsRef<str>) -> Status {
        self.logger.log(Status::Error, Category::StatusError, message.as_ref());
        Status::Error
    }

    fn log_call(&self, message: impl FnOnce() -> String) {
        if self.logger.enabled(Category::Calls) {
            self.logger.log(Status::Ok, Category::Calls, &message());
        }
    }

    /// Refuses a call the state machine does not allow, naming the call and the state.
    #[inline]
    pub fn check_state(&self, call: Call) -> Result<(), Status> {
        if self.state.allows(call) { Ok(()) } else { Err(self.refuse_call(call)) }
    }

    #[cold]
    #[inline(never)]
    fn refuse_call(&self, call: Call) -> Status {
        let why = match self.state {
            State::Error => ": a call returned fmi2Error; continue with fmi2SetFMUstate, fmi2Reset or fmi2FreeInstance",
            State::Fatal => ": a call returned fmi2Fatal; only fmi2FreeInstance is allowed",
            _ => " (see the FMI 2.0 co-simulation state machine)",
        };
        self.error(format!("{} is not allowed in state {:?}{why}", call.function_name(), self.state))
    }

    pub fn setup_experiment(&mut self, tolerance: Option<f64>, start_time: f64, stop_time: Option<f64>) -> Status {
        if let Err(s) = self.check_state(Call::SetupExperiment) {
            return s;
        }
        self.log_call(|| format!("fmi2SetupExperiment(tolerance={tolerance:?}, startTime={start_time}, stopTime={stop_time:?})"));
        if !start_time.is_finite() {
            return self.error(format!("fmi2SetupExperiment: startTime = {start_time} is not finite"));
        }
        if let Some(stop) = stop_time {
            if !(stop.is_finite() && stop >= start_time) {
                return self.error(format!("fmi2SetupExperiment: stopTime = {stop} must be finite and >= startTime = {start_time}"));
            }
        }
        if tolerance.is_some_and(|t| !(t.is_finite() && t > 0.0)) {
            return self.error(format!("fmi2SetupExperiment: tolerance = {tolerance:?} must be a positive finite number"));
        }
        self.start_time = start_time;
        self.time = start_time;
        self.stop_time = stop_time;
        Status::Ok
    }

    pub fn enter_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.check_state(Call::EnterInitializationMode) {
            return s;
        }
        self.log_call(|| "fmi2EnterInitializationMode".into());
        self.state = State::InitializationMode;
        self.init_dirty = true;
        Status::Ok
    }

    fn initialize_if_dirty(&mut self) -> Status {
        if self.state == State::InitializationMode && self.init_dirty {
            if let Err(message) = self.model.initialize(self.start_time) {
                self.state = State::Error;
                return self.error(format!("initialisation failed: {message}"));
            }
            self.init_dirty = false;
        }
        Status::Ok
    }

    pub fn exit_initialization_mode(&mut self) -> Status {
        if let Err(s) = self.check_state(Call::ExitInitializationMode) {
            return s;
        }
        self.log_call(|| "fmi2ExitInitializationMode".into());
        self.init_dirty = true;
        let status = self.initialize_if_dirty();
        if status == Status::Ok {
            self.time = self.start_time;
            self.state = State::StepComplete;
        }
        status
    }

    pub fn terminate(&mut self) -> Status {
        if let Err(s) = self.check_state(Call::Terminate) {
            return s;
        }
        self.log_call(|| "fmi2Terminate".into());
        self.state = State::Terminated;
        Status::Ok
    }

    pub fn reset(&mut self) -> Status {
        if let Err(s) = self.check_state(Call::Reset) {
            return s;
        }
        self.log_call(|| "fmi2Reset".into());
        self.model = M::default();
        self.state = State::Instantiated;
        self.time = 0.0;
        self.start_time = 0.0;
        self.stop_time = None;
        self.init_dirty = true;
        self.last_step_status = 0;
        Status::Ok
    }

    /// Looks a value reference up and checks its type; the error names the reference.
    fn variable(&self, vr: u32, ty: ScalarType) -> Result<&Variable<M>, Status> {
        match self.variables.get(vr as usize) {
            Some(v) if v.scalar_type() == ty => Ok(v),
            Some(v) => Err(self.error(format!("value reference {vr} is {} '{}', not a {} variable", v.scalar_type().xml_name(), v.name, ty.xml_name()))),
            None => Err(self.error(format!("unknown {} value reference {vr} (this FMU has value references 0..{})", ty.xml_name(), self.variables.len()))),
        }
    }

    /// The getters: values are read through the dispatch table's accessors.
    pub fn get_values<T: Scalar, C>(&mut self, vrs: &[u32], out: &mut [C], convert: impl Fn(T) -> C) -> Status {
        if let Err(s) = self.check_state(Call::Get) {
            return s;
        }
        let status = self.initialize_if_dirty();
        if status != Status::Ok {
            return status;
        }
        let table = T::table(&self.dispatch);
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            match table.get(vr as usize) {
                Some(Some(s)) => *slot = convert((s.get)(&self.model)),
                _ => return self.refuse_get(vr, T::TYPE),
            }
        }
        Status::Ok
    }

    #[cold]
    #[inline(never)]
    fn refuse_get(&self, vr: u32, ty: ScalarType) -> Status {
        match self.variable(vr, ty) {
            Err(s) => s,
            Ok(v) => self.error(format!("internal: accessor of '{}' has the wrong type", v.name)),
        }
    }

    /// Whether the standard allows setting this variable in the current state.
    fn settable_now(&self, v: &Variable<M>) -> Result<(), String> {
        if !v.is_settable() {
            return Err(format!("'{}' ({:?}) cannot be set: only parameters and inputs can", v.name, v.causality));
        }
        if settable_in(v, self.state) {
            Ok(())
        } else {
            Err(format!("'{}' ({:?}, {:?}) cannot be set in state {:?}: fixed parameters only before fmi2ExitInitializationMode", v.name, v.causality, v.variability, self.state))
        }
    }

    /// A value the dispatch table did not pass, judged and reported from the variable table
    /// (unknown or wrongly typed reference, not settable now, not finite, out of range).
    /// `None`: acceptable after all (the table's check is only the fast sufficient one).
    #[cold]
    #[inline(never)]
    fn refuse_set(&self, vr: u32, ty: ScalarType, value: f64) -> Option<Status> {
        let variable = match self.variable(vr, ty) {
            Ok(v) => v,
            Err(s) => return Some(s),
        };
        match self.settable_now(variable).and_then(|_| variable.check_range(value)) {
            Err(message) => Some(self.error(message)),
            Ok(()) => None,
        }
    }

    /// The setters: every value is checked (type, legality now, finiteness, declared range) before
    /// any is applied, so a refused call leaves the model untouched.
    pub fn set_values<T: Scalar, C: Copy>(&mut self, vrs: &[u32], values: &[C], convert: impl Fn(C) -> T) -> Status {
        if let Err(s) = self.check_state(Call::Set) {
            return s;
        }
        let bit = state_bit(self.state);
        let table = T::table(&self.dispatch);
        // The setters of a short call's values, kept from the check for applying them.
        const SHORT: usize = 8;
        let mut setters: [Option<fn(&mut M, T)>; SHORT] = [None; SHORT];
        for (k, (&vr, &value)) in vrs.iter().zip(values).enumerate() {
            let x = convert(value).as_f64();
            let slot = match table.get(vr as usize) {
                Some(Some(s)) => Some(s),
                _ => None,
            };
            let ok = slot.is_some_and(|s| s.set.is_some() && s.settable & bit != 0 && x >= s.lo && x <= s.hi);
            if !ok && let Some(s) = self.refuse_set(vr, T::TYPE, x) {
                return s;
            }
            if k < SHORT {
                setters[k] = slot.and_then(|s| s.set);
            }
        }
        if vrs.len().min(values.len()) <= SHORT {
            for (set, &value) in setters.iter().zip(values) {
                if let Some(set) = set {
                    set(&mut self.model, convert(value));
                }
            }
        } else {
            for (&vr, &value) in vrs.iter().zip(values) {
                if let Some(Some(Slot { set: Some(set), .. })) = table.get(vr as usize) {
                    set(&mut self.model, convert(value));
                }
            }
        }
        if self.state == State::InitializationMode {
            self.init_dirty = true;
        }
        Status::Ok
    }

    pub fn do_step(&mut self, current_time: f64, step: f64) -> Status {
        if let Err(s) = self.check_state(Call::DoStep) {
            return s;
        }
        self.log_call(|| format!("fmi2DoStep(currentCommunicationPoint={current_time}, communicationStepSize={step})"));
        if !(step.is_finite() && step > 0.0) {
            return self.error(format!("fmi2DoStep: communicationStepSize = {step} must be a positive finite number"));
        }
        if !current_time.is_finite() || (current_time - self.time).abs() > 1e-9 * (1.0 + self.time.abs()) + 1e-6 * step {
            return self.error(format!("fmi2DoStep: currentCommunicationPoint = {current_time} does not match the FMU's time {} (the previous step ended there)", self.time));
        }
        if let Some(stop) = self.stop_time {
            if current_time + step > stop + 1e-9 * (1.0 + stop.abs()) {
                return self.error(format!("fmi2DoStep: the step to {} passes the stopTime {stop} set in fmi2SetupExperiment", current_time + step));
            }
        }
        match self.model.do_step(current_time, step) {
            Ok(()) => {
                self.time = current_time + step;
                self.last_step_status = 0;
                Status::Ok
            }
            Err(StepError::Discard(message)) => {
                self.state = State::StepFailed;
                self.last_step_status = 2;
                self.logger.log(Status::Discard, Category::StatusDiscard, &format!("step from t = {current_time} discarded: {message}"));
                Status::Discard
            }
            Err(StepError::Error(message)) => {
                self.state = State::Error;
                self.error(format!("step from t = {current_time} failed: {message}"))
            }
        }
    }

    pub fn snapshot(&self) -> Snapshot<M> {
        Snapshot {
            state: self.state,
            time: self.time,
            start_time: self.start_time,
            stop_time: self.stop_time,
            last_step_status: self.last_step_status,
            model: self.model.clone(),
        }
    }

    pub fn restore(&mut self, snapshot: &Snapshot<M>) {
        self.state = snapshot.state;
        self.time = snapshot.time;
        self.start_time = snapshot.start_time;
        self.stop_time = snapshot.stop_time;
        self.last_step_status = snapshot.last_step_status;
        self.model = snapshot.model.clone();
        self.init_dirty = true;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::logging::Logger;

    #[derive(Debug, Clone, Default, Serialize, Deserialize)]
    struct Probe {
        k: f64,
        gain: f64,
        u: f64,
        free: f64,
        n: i32,
        on: bool,
        y: f64,
    }

    impl Model for Probe {
        const NAME: &'static str = "Probe";
        const DESCRIPTION: &'static str = "";
        const DOCUMENTATION: &'static str = "";
        fn variables() -> Vec<Variable<Self>> {
            type V = Variable<Probe>;
            vec![
                V::parameter("k", "", |m| m.k, |m, v| m.k = v).unit("N/m").range(1.0, 500.0),
                V::parameter("gain", "", |m| m.gain, |m, v| m.gain = v).tunable().min(f64::NEG_INFINITY),
                V::input("u", "", |m| m.u, |m, v| m.u = v).range(-1.0, 1.0),
                V::input("free", "", |m| m.free, |m, v| m.free = v),
                V::integer_parameter("n", "", |m| m.n, |m, v| m.n = v).range(0.0, 2.0),
                V::boolean_parameter("on", "", |m| m.on, |m, v| m.on = v),
                V::output("y", "", |m| m.y),
            ]
        }
        fn initialize(&mut self, _start_time: f64) -> Result<(), String> {
            self.y = self.u;
            Ok(())
        }
        fn do_step(&mut self, _time: f64, _step: f64) -> Result<(), StepError> {
            Ok(())
        }
    }

    fn in_state(state: State) -> Instance<Probe> {
        let mut inst = Instance::<Probe>::new(Logger::silent("probe"));
        inst.state = state;
        inst
    }

    /// The dispatch table's fast check accepts exactly what the variable table accepts.
    #[test]
    fn fast_check_agrees_with_the_variable_table() {
        let values = [0.0, 0.5, 1.0, 1.5, 250.0, 500.0, 501.0, -1.0, -2.0, 1e300, -f64::MAX, f64::MAX, f64::INFINITY, f64::NEG_INFINITY, f64::NAN];
        for state in [State::Instantiated, State::InitializationMode, State::StepComplete] {
            let inst = in_state(state);
            for (vr, v) in inst.variables.iter().enumerate() {
                let Access::Real { .. } = v.access else { continue };
                let slot = inst.dispatch.real[vr].as_ref().expect("a Real slot");
                assert_eq!(slot.settable & state_bit(state) != 0, settable_in(v, state), "{} in {state:?}", v.name);
                for &x in &values {
                    let fast = slot.set.is_some() && slot.settable & state_bit(state) != 0 && x >= slot.lo && x <= slot.hi;
                    let table = inst.settable_now(v).and_then(|_| v.check_range(x)).is_ok();
                    assert_eq!(fast, table, "{} = {x} in {state:?}", v.name);
                }
            }
        }
    }

    #[test]
    fn refusals_name_the_variable_and_leave_the_model_untouched() {
        let mut inst = in_state(State::InitializationMode);
        assert_eq!(inst.set_values(&[0, 2], &[10.0, 0.5], |v: f64| v), Status::Ok);
        assert_eq!((inst.model.k, inst.model.u), (10.0, 0.5));
        // The second value is refused: neither is applied.
        for (vr, x) in [(2, 2.0), (2, f64::NAN), (1, f64::NEG_INFINITY), (3, f64::INFINITY)] {
            assert_eq!(inst.set_values(&[0, vr], &[20.0, x], |v: f64| v), Status::Error);
            assert_eq!((inst.model.k, inst.model.u, inst.model.gain, inst.model.free), (10.0, 0.5, 0.0, 0.0));
        }
        // Longer than the setters kept from the check: the same rules.
        assert_eq!(inst.set_values(&[2; 10], &[0.25; 10], |v: f64| v), Status::Ok);
        assert_eq!(inst.model.u, 0.25);
        let mut long = [0.75; 10];
        long[9] = 1.5;
        assert_eq!(inst.set_values(&[2; 10], &long, |v: f64| v), Status::Error);
        assert_eq!(inst.model.u, 0.25);
        inst.model.u = 0.5;
        assert_eq!(inst.set_values(&[4], &[3], |v: i32| v), Status::Error);
        assert_eq!(inst.set_values(&[4], &[2], |v: i32| v), Status::Ok);
        assert_eq!(inst.set_values(&[5], &[7], |v: i32| v != 0), Status::Ok);
        assert_eq!((inst.model.n, inst.model.on), (2, true));
        // Unknown and wrongly typed references, outputs.
        assert_eq!(inst.set_values(&[99], &[1.0], |v: f64| v), Status::Error);
        assert_eq!(inst.set_values(&[4], &[1.0], |v: f64| v), Status::Error);
        assert_eq!(inst.set_values(&[6], &[1.0], |v: f64| v), Status::Error);
        let mut out = [0.0; 2];
        assert_eq!(inst.get_values(&[2, 6], &mut out, |v: f64| v), Status::Ok);
        assert_eq!(out, [0.5, 0.5]);
        assert_eq!(inst.get_values(&[4], &mut out[..1], |v: f64| v), Status::Error);
        assert_eq!(inst.get_values(&[7], &mut out[..1], |v: f64| v), Status::Error);
        let mut b = [0];
        assert_eq!(inst.get_values(&[5], &mut b, |v: bool| v as i32), Status::Ok);
        assert_eq!(b, [1]);
        // After initialisation a fixed parameter is refused, a tunable one and inputs are not.
        inst.state = State::StepComplete;
        assert_eq!(inst.set_values(&[0], &[20.0], |v: f64| v), Status::Error);
        assert_eq!(inst.set_values(&[1, 2, 3], &[-1e300, -1.0, 1e300], |v: f64| v), Status::Ok);
        assert_eq!(inst.model.k, 10.0);
    }

    #[test]
    fn messages_name_the_variable_and_the_range() {
        let inst = in_state(State::InitializationMode);
        let text = |vr: u32, ty: ScalarType, x: f64| -> String {
            let v = match inst.variable(vr, ty) {
                Ok(v) => v,
                Err(_) => return "unknown or wrong type".into(),
            };
            inst.settable_now(v).and_then(|_| v.check_range(x)).err().unwrap_or_default()
        };
        assert_eq!(text(0, ScalarType::Real, 900.0), "k = 900 is outside the allowed range [1, 500] N/m");
        assert_eq!(text(0, ScalarType::Real, f64::NAN), "k = NaN is not a finite number (allowed range [1, 500])");
        assert_eq!(text(6, ScalarType::Real, 1.0), "'y' (Output) cannot be set: only parameters and inputs can");
        assert!(inst.refuse_set(0, ScalarType::Real, 900.0).is_some());
        assert!(inst.refuse_set(0, ScalarType::Real, 9.0).is_none());
    }
}
