//! The one trait a model implements to become an FMU. It never sees a pointer or a status code.

use crate::variable::Variable;
use serde::{Serialize, de::DeserializeOwned};

/// Why a step did not complete.
#[derive(Debug, Clone, PartialEq)]
pub enum StepError {
    /// The step could not be completed but the instance is intact (fmi2Discard): e.g. a
    /// diverging input the master may retry with a smaller step.
    Discard(String),
    /// The instance is unusable until reset (fmi2Error).
    Error(String),
}

/// An FMI 2.0 co-simulation model: plain safe Rust.
///
/// `Default` gives the start values; `Clone` gives fmi2GetFMUstate; `Serialize`/`Deserialize`
/// give fmi2SerializeFMUstate. Implementations must keep `Default` free of allocation-heavy work:
/// it is also used to read start values when the model description is written.
pub trait Model: Default + Clone + Send + Serialize + DeserializeOwned + 'static {
    /// modelName and modelIdentifier (the shared library is `binaries/<platform>/<NAME>.so`).
    const NAME: &'static str;
    /// One line for the `description` attribute.
    const DESCRIPTION: &'static str;
    /// Markdown: equations, assumptions and sources, written into documentation/index.html
    /// together with the generated variable table.
    const DOCUMENTATION: &'static str;
    /// Bump when the serialized state layout changes; a state of another version is refused.
    const STATE_VERSION: u32 = 1;
    /// Suggested communication step for masters (DefaultExperiment stepSize).
    const DEFAULT_STEP: f64 = 1e-3;
    /// DefaultExperiment stopTime.
    const DEFAULT_STOP: f64 = 10.0;

    /// The variable table (see [`Variable`]). Called once per instance and when the
    /// model description is written; must return the same table every time.
    fn variables() -> Vec<Variable<Self>>;

    /// Brings the model to its initial state at `start_time` from the current parameters and
    /// inputs (static equilibrium, derived matrices, ...). Must be idempotent: the adapter calls
    /// it whenever outputs are read during initialisation mode and again when it is left.
    /// An `Err` names the offending parameter(s) and the allowed range.
    fn initialize(&mut self, start_time: f64) -> Result<(), String>;

    /// Advances the model from `time` to `time + step` with the inputs held as set.
    fn do_step(&mut self, time: f64, step: f64) -> Result<(), StepError>;
}
