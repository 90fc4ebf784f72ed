//! Agreement of the co-simulated vehicle with the frequency-domain library (issue 5, item 8):
//! Ride.fmu (6-cyl, 7-DOF) + Seat.fmu (cushion) on random profiles of the identified test track
//! at 10 km/h, through the harness, against `fmu_ride::analysis::Vehicle::rms_band` for the same
//! vehicle, profile PSD and band (0.5-20 Hz, Tables 4-4/4-5): within 3%.
//!
//! Statistics as in agreement.rs: four seeds of 295 s each, mean squares averaged.
//! Measured: cab z -1.59%, body z -0.87%, body pitch -0.65%, operator -1.59%.

mod common;
use common::*;
use fmu_ride::analysis::{SeatLinear, Vehicle};
use fmu_ride::assembly::Variant;
use fmu_ride::params::{Machine, RideParams};
use cosim::system::System;

#[test]
fn co_simulated_transit_rms_matches_the_frequency_domain_library() {
    let ride = project_fmu("Ride");
    let seat = project_fmu("Seat");
    let p = RideParams::for_machine(Machine::SixCyl).unwrap();
    let s = SeatLinear::for_machine(Machine::SixCyl).unwrap();
    assert!(s.k_s.is_none(), "the committed 6-cyl data has the cushion-only seat");
    let vehicle = Vehicle::assemble(&p, Variant::Dof7, Some(&s)).unwrap();
    let v = 10.0 / 3.6;
    let spectrum = fmu_terrain::Spectrum::test_track();
    let s_terrain = |f: f64| spectrum.temporal_density_hz(f, v);
    let pairs = [("ride.cab.z.a", "cab.z"), ("ride.body.z.a", "body.z"), ("ride.body.phi.a", "body.phi"), ("seat.operator.a", "seat.z")];
    let seeds = [1, 2, 3, 4];
    let mut mean_square = [0.0; 4];
    for seed in seeds {
        let evaluate: String = pairs.iter().map(|(c, _)| format!("[[output.evaluate]]\nvariable = \"{c}\"\nweighting = \"Wk\"\nrange = \"transit\"\n")).collect();
        let record: Vec<String> = pairs.iter().map(|(c, _)| format!("\"{c}\"")).collect();
        let text = format!(
            r#"
[experiment]
stop = 300.0
step = 1e-3
order = ["ride", "seat"]
[signals.terrain]
kind = "terrain"
profile = "track"
seed = {seed}
speed_kmh = 10.0
wheelbase = {wb}
[instances.ride]
fmu = "{ride}"
parameters = {{ machine = 6, dof = 7 }}
[instances.seat]
fmu = "{seat}"
parameters = {{ configuration = 0, m_s = {m_s}, m_h = {m_h}, k_h = {k_h}, c_h = {c_h} }}
[[connections]]
from = "terrain.front.z"
to = "ride.drum.z"
[[connections]]
from = "terrain.front.v"
to = "ride.drum.v"
[[connections]]
from = "terrain.rear.z"
to = "ride.rear.z"
[[connections]]
from = "terrain.rear.v"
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
record = [{record}]
statistics_from = 5.0
{evaluate}"#,
            wb = vehicle.wheelbase,
            ride = ride.display(),
            seat = seat.display(),
            m_s = s.m_s,
            m_h = s.m_h,
            k_h = s.k_h,
            c_h = s.c_h,
            record = record.join(", ")
        );
        let path = scratch().join(format!("ride-transit-{seed}.toml"));
        std::fs::write(&path, text).unwrap();
        let out = cosim::run::run(&System::load(&path).unwrap(), None, false, false).unwrap_or_else(|e| panic!("{e}"));
        for (i, (c, _)) in pairs.iter().enumerate() {
            mean_square[i] += out.summary.evaluation[*c].a.powi(2) / seeds.len() as f64;
        }
    }
    for (i, (c, sensor)) in pairs.iter().enumerate() {
        let reference = vehicle.rms_band(sensor, 0.5, 20.0, vehicle.wheelbase, v, &s_terrain, 4000).unwrap();
        let ours = mean_square[i].sqrt();
        let rel = ours / reference - 1.0;
        eprintln!("{c}: co-simulation {ours:.4}, frequency domain {reference:.4} ({:+.2}%)", rel * 100.0);
        assert!(rel.abs() < 0.03, "{c}: co-simulation {ours:.4} vs frequency domain {reference:.4} ({:+.2}%)", rel * 100.0);
    }
}
