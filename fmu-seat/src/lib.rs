//! physics of the seat FMU
