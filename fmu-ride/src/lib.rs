//! Pitch-plane ride model of a soil compactor (thesis Chapter 2, Eqs 2.1-2.19), its modal analysis
//! (Eqs 4.4-4.7), the frequency-domain response library (Eqs 4.8-4.17, 5.1) and the FMI 2.0
//! co-simulation model of the chassis (`RideFmu`).
//!
//! - [`params`]: parameters, data files with provenance, validation
//! - [`assembly`]: M, C, K and input matrices from named parameters (2/7/12-DOF)
//! - [`modal`]: eigenvalues, frequencies, damping, mode shapes, mode labelling
//! - [`analysis`]: chassis + seat linear model, FRF, PSD response, band rms
//! - [`calibration`]: the joint calibration layer applied on top of the identified data
//! - [`identify`]: the fit of the parameters the thesis omits (used by `identify-ride`)
//! - [`fmu`]: the FMU model (exact discretisation between communication points)

pub mod analysis;
pub mod assembly;
pub mod calibration;
pub mod fmu;
pub mod identify;
pub mod modal;
pub mod params;
pub use fmu::RideFmu;
