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

impl<M: Model> Instance<M> {
    pub fn new(logger: Logger) -> Self {
        Instance {
            logger,
            variables: M::variables(),
            state: State::Instantiated,
            model: M::default(),
            time: 0.0,
            start_time: 0.0,
            stop_time: None,
            init_dirty: true,
            last_step_status: 0,
        }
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
    pub fn check_state(&self, call: Call) -> Result<(), Status> {
        if self.state.allows(call) {
            Ok(())
        } else {
            Err(self.error(format!("{} is not allowed in state {:?} (see the FMI 2.0 co-simulation state machine)", call.function_name(), self.state)))
        }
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

    /// The getters: values are read through the table's accessors.
    pub fn get_values<T>(&mut self, vrs: &[u32], out: &mut [T], ty: ScalarType, read: impl Fn(&Access<M>, &M) -> Option<T>) -> Status {
        if let Err(s) = self.check_state(Call::Get) {
            return s;
        }
        let status = self.initialize_if_dirty();
        if status != Status::Ok {
            return status;
        }
        for (slot, &vr) in out.iter_mut().zip(vrs) {
            let variable = match self.variable(vr, ty) {
                Ok(v) => v,
                Err(s) => return s,
            };
            match read(&variable.access, &self.model) {
                Some(value) => *slot = value,
                None => return self.error(format!("internal: accessor of '{}' has the wrong type", variable.name)),
            }
        }
        Status::Ok
    }

    /// Whether the standard allows setting this variable in the current state.
    fn settable_now(&self, v: &Variable<M>) -> Result<(), String> {
        if !v.is_settable() {
            return Err(format!("'{}' ({:?}) cannot be set: only parameters and inputs can", v.name, v.causality));
        }
        let ok = match self.state {
            State::Instantiated | State::InitializationMode => v.variability != Variability::Constant,
            State::StepComplete => v.causality == Causality::Input || (v.causality == Causality::Parameter && v.variability == Variability::Tunable),
            _ => false,
        };
        if ok {
            Ok(())
        } else {
            Err(format!("'{}' ({:?}, {:?}) cannot be set in state {:?}: fixed parameters only before fmi2ExitInitializationMode", v.name, v.causality, v.variability, self.state))
        }
    }

    /// The setters: every value is checked (type, legality now, finiteness, declared range) before
    /// any is applied, so a refused call leaves the model untouched.
    pub fn set_values<T: Copy>(&mut self, vrs: &[u32], values: &[T], ty: ScalarType, as_f64: impl Fn(T) -> f64, write: impl Fn(&Access<M>, &mut M, T)) -> Status {
        if let Err(s) = self.check_state(Call::Set) {
            return s;
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            let variable = match self.variable(vr, ty) {
                Ok(v) => v,
                Err(s) => return s,
            };
            if let Err(message) = self.settable_now(variable).and_then(|_| variable.check_range(as_f64(value))) {
                return self.error(message);
            }
        }
        for (&vr, &value) in vrs.iter().zip(values) {
            write(&self.variables[vr as usize].access, &mut self.model, value);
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
