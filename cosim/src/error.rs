//! One error type for the harness: every variant names the file, instance or variable at fault.

use std::path::PathBuf;

#[derive(Debug, thiserror::Error)]
pub enum Error {
    #[error("{path}: {source}")]
    Io { path: PathBuf, source: std::io::Error },

    /// The .fmu archive is unreadable or unsafe to unpack.
    #[error("{fmu}: {problem}")]
    Archive { fmu: PathBuf, problem: String },

    /// modelDescription.xml is malformed or not an FMI 2.0 co-simulation description.
    #[error("{file}: {problem}")]
    Description { file: String, problem: String },

    /// The shared library could not be loaded or lacks a function.
    #[error("{library}: {problem}")]
    Library { library: PathBuf, problem: String },

    /// An FMI function returned fmi2Error/fmi2Fatal (or an unexpected status).
    #[error("{instance}: {function} returned {status}{}", log_suffix(.log))]
    Fmi { instance: String, function: &'static str, status: String, log: Vec<String> },

    /// The system description is invalid.
    #[error("{file}: {problem}")]
    System { file: PathBuf, problem: String },

    /// The coupled simulation stopped (divergence, discarded step, ...).
    #[error("{0}")]
    Simulation(String),

    #[error("{0}")]
    Other(String),

    /// The run stopped early at simulation time `time` (an FMU call failed, a value went
    /// non-finite, a step was discarded): `instance` is the one to blame, if any, and `status`
    /// the FMI status it returned, if it returned one.
    #[error("at t = {time} s: {source}")]
    Stopped { time: f64, instance: Option<String>, status: Option<String>, source: Box<Error> },

    /// SIGINT or SIGTERM: the run stopped at the next communication point.
    #[error("interrupted by {signal} at t = {time} s")]
    Interrupted { signal: &'static str, time: f64 },
}

fn log_suffix(log: &[String]) -> String {
    if log.is_empty() { String::new() } else { format!("; the FMU logged:\n  {}", log.join("\n  ")) }
}

pub type Result<T> = std::result::Result<T, Error>;
