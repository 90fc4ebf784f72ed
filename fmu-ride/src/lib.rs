//! physics of the ride FMU
