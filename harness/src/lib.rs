//! Co-simulation master for FMI 2.0 co-simulation FMUs.
//!
//! - [`fmu`]: import of any FMI 2.0 CS FMU (archive, model description, library, instance).
//! - [`system`]: the TOML system description and its checks against the model descriptions.
//! - [`master`]: fixed-step Jacobi and Gauss-Seidel coupling with a stability guard.
//! - [`record`]: recorded results, FMPy-compatible CSV and the run summary.

pub mod error;
pub mod fmu;

pub use error::{Error, Result};
pub mod inspect;
pub mod master;
pub mod record;
pub mod reproduce;
pub mod source;
pub mod system;
pub mod run;
pub mod study;
pub mod evaluate;
pub mod ssp;
pub mod bench;
pub mod shard;
