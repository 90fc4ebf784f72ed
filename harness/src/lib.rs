//! co-simulation master
