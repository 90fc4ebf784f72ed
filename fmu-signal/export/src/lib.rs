//! `Signal.fmu`'s shared library: the FMI 2.0 exports around [`fmu_signal::SignalFmu`].
fmi2_slave::export_fmu!(fmu_signal::SignalFmu);
