//! `Compaction.fmu`'s shared library: the FMI 2.0 exports around [`fmu_compaction::CompactionFmu`].
fmi2_slave::export_fmu!(fmu_compaction::CompactionFmu);
