//! FMI 2.0 Co-Simulation slave layer shared by every FMU of this project.
//!
//! A model implements [`Model`] (plain safe Rust) and declares its interface once in a
//! [`Variable`] table; this crate owns every rule of the standard: the C exports
//! ([`export_fmu!`]), the call-sequence state machine, argument checks, logging, FMU state,
//! modelDescription.xml and packaging.

pub mod model;
pub mod variable;

pub use model::{Model, StepError};
pub use variable::{Access, Causality, Dependencies, Initial, ScalarType, Variability, Variable};
