//! physics of the terrain FMU
