//! The suspension seat and seated operator (thesis Eq 2.8, Eq 2.10, Eqs 5.4-5.5).
//!
//! - [`params`]: parameters, configurations (cushion only / suspension), checks;
//! - [`dynamics`]: the nonlinear 2-DOF model with event-located friction and end stops;
//! - [`linear`]: the linear seat (Eq 2.9) in closed form: modes and transmissibility;
//! - [`fmu`]: the FMI 2.0 co-simulation model (`Seat.fmu`).

pub mod dynamics;
pub mod fmu;
pub mod linear;
pub mod params;

pub use fmu::SeatFmu;
