//! FMI 2.0 Co-Simulation slave layer shared by every FMU of this project.
//!
//! A model implements [`Model`] (plain safe Rust) and declares its interface once in a
//! [`Variable`] table; this crate owns every rule of the standard:
//! - [`export_fmu!`]: the C exports, signature-checked against `fmi-sys`;
//! - [`ffi`]: pointer checks and panic guards at the boundary;
//! - [`instance`]: the call-sequence state machine, value-reference, range and time checks;
//! - [`logging`]: the master's logger, per category;
//! - [`description`]: modelDescription.xml and the GUID, generated from the table;
//! - [`structure`]: its ModelStructure dependencies, measured on the model by perturbing inputs;
//! - [`package`]: the .fmu archive with its documentation page.

pub mod description;
mod export;
pub mod ffi;
pub mod instance;
pub mod logging;
pub mod model;
pub mod package;
pub mod structure;
pub mod units;
pub mod variable;

/// The official FMI 2.0 C types, for the export macro and for tests that drive a built FMU.
pub use fmi_sys::fmi2;
pub use model::{Model, StepError};
pub use variable::{Access, Causality, Initial, ScalarType, Variability, Variable};
