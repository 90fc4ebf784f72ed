//! The ride FMU's sine response repeated through the harness (issue 5, item 8): Ride.fmu
//! (6-cyl, 7-DOF) + Seat.fmu (cushion) with a sinusoidal drum input (rear tires on flat ground):
//! the steady-state amplitude of the cab and operator accelerations equals |H(j w)| w^2 A of the
//! frequency-domain library for the same vehicle, within 1.5% (the held floor velocity costs
//! up to 0.9% on the operator at 13.4 Hz with 2.5e-4 s).
//!
//! The cushion-only seat's frame m_s moves with the floor: Ride.fmu carries it (its
//! `seat.floor_mass`, start m_s), as the library bolts m_s to the floor.

mod common;
use common::*;
use fmu_ride::analysis::{SeatLinear, Vehicle};
use fmu_ride::assembly::Variant;
use fmu_ride::params::{Machine, RideParams};
use cosim::system::System;

#[test]
fn sine_response_through_the_harness_matches_the_frf() {
    let ride = project_fmu("Ride");
    let seat = project_fmu("Seat");
    let p = RideParams::for_machine(Machine::SixCyl).unwrap();
    let s = SeatLinear::for_machine(Machine::SixCyl).unwrap();
    let vehicle = Vehicle::assemble(&p, Variant::Dof7, Some(&s)).unwrap();
    let amplitude = 1e-3;
    for f in [1.65, 4.85, 8.2, 13.4] {
        let text = format!(
            r#"
[experiment]
stop = 20.0
step = 2.5e-4
order = ["ride", "seat"]
[signals.drum]
kind = "sine"
amplitude = {amplitude}
frequency = {f}
unit = "m"
[signals.ground]
kind = "constant"
value = 0.0
unit = "m"
[instances.ride]
fmu = "{ride}"
parameters = {{ machine = 6, dof = 7 }}
[instances.seat]
fmu = "{seat}"
parameters = {{ configuration = 0, m_s = {m_s}, m_h = {m_h}, k_h = {k_h}, c_h = {c_h} }}
[[connections]]
from = "drum.y"
to = "ride.drum.z"
[[connections]]
from = "drum.dy"
to = "ride.drum.v"
[[connections]]
from = "ground.y"
to = "ride.rear.z"
[[connections]]
from = "ground.dy"
to = "ride.rear.v"
[[connections]]
from = "ride.floor.z"
to = "seat.floor.z"
[[connections]]
from = "ride.floor.v"
to = "seat.floor.v"
[[connections]]
from = "seat.seat.force"
to = "ride.seat.force"
[output]
record = ["ride.cab.z.a", "seat.operator.a"]
statistics_from = 10.0
"#,
            ride = ride.display(),
            seat = seat.display(),
            m_s = s.m_s,
            m_h = s.m_h,
            k_h = s.k_h,
            c_h = s.c_h
        );
        let path = scratch().join(format!("ride-sine-{f}.toml"));
        std::fs::write(&path, text).unwrap();
        let out = cosim::run::run(&System::load(&path).unwrap(), None, false, false).unwrap_or_else(|e| panic!("{e}"));
        let w = 2.0 * std::f64::consts::PI * f;
        for (column, sensor) in [("ride.cab.z.a", "cab.z"), ("seat.operator.a", "seat.z")] {
            // Steady state over the last 10 s: amplitude = sqrt(2) x rms about the mean.
            let ours = out.summary.variables[column].rms_ac * 2f64.sqrt();
            let reference = vehicle.sensor_frf(sensor, 0, w).unwrap().norm() * w * w * amplitude;
            let rel = ours / reference - 1.0;
            eprintln!("{f} Hz {column}: harness {ours:.5e}, FRF {reference:.5e} ({:+.3}%)", rel * 100.0);
            assert!(rel.abs() < 0.015, "{f} Hz {column}: harness {ours:.5e} vs FRF {reference:.5e} ({:+.3}%)", rel * 100.0);
        }
    }
}
