//! The `harness` command line over the [`cosim`] engine and the [`reproduction`]; this library
//! part holds what the CLI adds: `harness bench` (also used by the criterion benches) and
//! `harness seats` (seat selection).

pub mod bench;
pub mod seats;
