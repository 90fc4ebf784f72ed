//! Transit rms (Tables 4-4/4-5 sensors) for the committed data and for variations of the
//! cushion stiffness and mount damping: `cargo run --release -p fmu-ride --example rms_check`.
use fmu_ride::analysis::{track_psd, SeatLinear, Vehicle};
use fmu_ride::assembly::Variant;
use fmu_ride::params::{Machine, RideParams};
fn main() {
    let v = 10.0 / 3.6;
    let psd = track_psd(4.0e-4, 3.0, 4.0, v);
    for mach in Machine::all() {
        let p0 = RideParams::for_machine(mach).unwrap();
        let s0 = SeatLinear::for_machine(mach).unwrap();
        let mut s22 = s0.clone();
        s22.k_h = 22.0e3;
        s22.c_h = 2.0 * 0.25 * (22.0e3 * s22.m_h).sqrt();
        let mut p2 = p0.clone();
        for n in ["c_cf_z", "c_cr_z", "c_cf_x", "c_cr_x", "c_ef_z", "c_er_z", "c_ef_x", "c_er_x"] {
            p2.set(n, 2.0 * p0.get(n).unwrap());
        }
        for (name, p, s) in [("committed", &p0, &s0), ("k_h=22kN/m", &p0, &s22), ("mount zeta x2", &p2, &s0), ("both", &p2, &s22)] {
            for var in [Variant::Dof7, Variant::Dof12] {
                let veh = Vehicle::assemble(p, var, Some(s)).unwrap();
                let r: Vec<String> = ["ff.z", "axle.z", "body.z", "cab.z", "seat.z", "body.phi", "cab.phi", "ff.x", "body.x", "cab.x"].iter().map(|n| format!("{:.2}", veh.rms_band(n, 0.5, 20.0, veh.wheelbase, v, &psd, 2000).unwrap())).collect();
                println!("{} {:14} {:?}: {}", mach.key(), name, var, r.join(" "));
            }
        }
    }
}
