//! Co-simulation engine for FMI 2.0 co-simulation FMUs from any exporter.
//!
//! - [`fmu`]: import (archive, model description, library, instance), every FMU as untrusted input.
//! - [`system`]: the TOML system description and its checks against the model descriptions.
//! - [`ssp`]: SSP 1.0 export of a system; [`ssp_import`]: an SSP 1.0 package as a system.
//! - [`source`]: signal sources (constant, sine, built-in terrain) feeding FMU inputs.
//! - [`master`]: fixed-step Jacobi and Gauss-Seidel coupling with a stability guard.
//! - [`record`]: recorded results, FMPy-compatible CSV and the run summary.
//! - [`run`]: a whole run of a system file (master, recording, evaluation, files written);
//!   [`single`]: one FMU alone, as `fmpy simulate` runs it.
//! - [`evaluate`]: ISO 2631-1 evaluation of recorded channels.
//! - [`study`]: communication-step convergence study.
//! - [`shard`]: batches of independent jobs split for cluster arrays.
//!
//! ```no_run
//! let sys = cosim::system::System::load(std::path::Path::new("transit.toml"))?;
//! let outcome = cosim::run::run(&sys, Some(std::path::Path::new("out")), false, true)?;
//! println!("{} rows", outcome.recording.rows());
//! # Ok::<(), cosim::Error>(())
//! ```

pub mod error;
pub mod evaluate;
pub mod fmu;
pub mod inspect;
pub mod master;
pub mod record;
pub mod run;
pub mod segments;
pub mod shard;
pub mod single;
pub mod source;
pub mod ssp;
pub mod ssp_import;
pub mod study;
pub mod system;

pub use error::{Error, Result};
