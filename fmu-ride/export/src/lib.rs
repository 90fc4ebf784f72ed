//! `Ride.fmu`'s shared library: the FMI 2.0 exports around [`fmu_ride::RideFmu`].
fmi2_slave::export_fmu!(fmu_ride::RideFmu);
