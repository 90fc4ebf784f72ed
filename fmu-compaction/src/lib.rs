//! physics of the compaction FMU
