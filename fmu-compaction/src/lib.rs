//! Drum-soil compaction model of the thesis (section 2.3, Table 4-6): physics in plain safe Rust,
//! the FMI 2.0 CS model in [`fmu`], and in-process simulations for the section 5.3 studies in [`sim`].

pub mod ccc;
pub mod engine;
pub mod fmu;
pub mod params;
pub mod regime;
pub mod sim;
pub mod strip;
pub mod sweep;

pub use engine::{Cycle, Engine, Mode, Phase};
pub use fmu::CompactionFmu;
pub use params::{Data, Machine, Numerics, ParamError, Params, PhaseRule, Soil, SoilTable, UnloadingLaw, baseline};
pub use regime::{Regime, classify};
pub use sim::{Summary, simulate_standalone};
