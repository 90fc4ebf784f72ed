//! Terrain excitation of the compactor ride models (thesis sections 1.3, 3.2.2, 4.2.2, 4.3).
//!
//! - [`spectrum`]: spatial PSDs: ISO 8608 classes A-H (waviness form) and the two-slope form
//!   of Eqs 1.9/4.2 with the identified test track; temporal PSD at a speed (Eq 4.3).
//! - [`profile`]: a seeded random realisation by harmonic superposition, evaluated at any x
//!   with its slope.
//! - [`obstacle`]: the 5 cm x 10 cm plank of section 3.2.2.
//! - [`terrain`]: drum and rear-tire inputs at time t for a speed and wheelbase, the rear
//!   delayed by tau = wheelbase / v (Eq 4.8).
//! - [`fmu`]: the same as an FMI 2.0 co-simulation model (`TerrainFmu`).
//! - [`data`]: the numbers, from `data/terrain.toml` with their provenance.
//!
//! Units: x along the travel direction in m, z positive up in m, spatial frequency n in
//! cycle/m, spatial PSD in m^3 (m^2 per cycle/m).

pub mod data;
pub mod fmu;
pub mod obstacle;
pub mod profile;
pub mod spectrum;
pub mod terrain;

pub use fmu::TerrainFmu;
pub use obstacle::Plank;
pub use profile::{Band, RandomProfile};
pub use spectrum::Spectrum;
pub use terrain::{Surface, Terrain, TerrainInputs};

/// A bad parameter: names it, its value and the allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{name} = {value} is invalid: allowed {allowed}")]
pub struct ParamError {
    pub name: &'static str,
    pub value: String,
    pub allowed: String,
}

pub(crate) fn param_error(name: &'static str, value: impl std::fmt::Display, allowed: impl Into<String>) -> ParamError {
    ParamError { name, value: value.to_string(), allowed: allowed.into() }
}

/// Checks `lo < value <= hi` style ranges with a finite value.
pub(crate) fn check_range(name: &'static str, value: f64, lo: f64, hi: f64, lo_inclusive: bool) -> Result<(), ParamError> {
    let above = if lo_inclusive { value >= lo } else { value > lo };
    if value.is_finite() && above && value <= hi {
        Ok(())
    } else {
        let open = if lo_inclusive { '[' } else { '(' };
        Err(param_error(name, value, format!("{open}{lo}, {hi}]")))
    }
}
