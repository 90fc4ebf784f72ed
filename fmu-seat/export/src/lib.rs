//! `Seat.fmu`'s shared library: the FMI 2.0 exports around [`fmu_seat::SeatFmu`].
fmi2_slave::export_fmu!(fmu_seat::SeatFmu);
