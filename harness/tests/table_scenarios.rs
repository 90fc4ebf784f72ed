//! The shipped table scenarios (harness/scenarios/table-*.toml) are the adopted set-ups, and
//! co-simulated through Terrain + Ride.fmu + Seat.fmu they give the reproduction's
//! frequency-domain table cells: band rms over one profile period (the profile is periodic, so
//! the periodogram holds each harmonic's power exactly and no record statistics enter).

use cosim::system::System;
use evaluation::bands::third_octave_bands;
use fmu_ride::assembly::Variant;
use fmu_ride::params::Machine;
use reproduction::scenarios::{self, SETTLE_S};
use reproduction::tables::{self, Inputs, Operating, PLATFORM, TRANSIT_BAND};
use std::path::{Path, PathBuf};

/// Co-simulation against the frequency domain: a 1 ms first-order-hold co-simulation step and
/// the frequency-domain grid (measured: well inside).
const TOLERANCE: f64 = 0.03;

fn inputs() -> Inputs {
    Inputs::load(reproduction::thesis::Thesis::embedded().unwrap()).unwrap()
}

fn scenario(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name)
}

#[test]
fn shipped_table_scenarios_are_the_adopted_set_ups() {
    for (name, text) in scenarios::table_scenarios(&inputs()).unwrap() {
        let shipped = std::fs::read_to_string(scenario(&name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(shipped, text, "harness/scenarios/{name} differs from what `harness reproduce --calibrate` writes");
    }
}

/// One profile period after the settling time, of every recorded column: its periodogram.
fn periodograms(name: &str, sets: &[String]) -> Vec<(String, evaluation::Psd)> {
    let path = scenario(name);
    let sys = System::parse_with(&std::fs::read_to_string(&path).unwrap(), &path, sets).unwrap();
    let out = cosim::run::run(&sys, None, false, false).unwrap_or_else(|e| panic!("{name}: {e}"));
    let t = out.recording.time();
    let k0 = t.iter().position(|&x| x > SETTLE_S + 0.5 * sys.experiment.step).unwrap();
    let fs = 1.0 / sys.experiment.step;
    let period = ((sys.experiment.stop - SETTLE_S) * fs).round() as usize;
    assert_eq!(t.len() - k0, period, "{name}: one period recorded");
    sys.output.record.clone().unwrap().into_iter().map(|c| {
        let x = out.recording.column(&c).unwrap();
        let psd = evaluation::psd::periodogram(&x[k0..], fs).unwrap();
        (c, psd)
    }).collect()
}

fn check(what: &str, cosim: f64, fd: f64, worst: &mut f64) {
    let d = cosim / fd - 1.0;
    println!("{what}: co-simulated {cosim:.5}, frequency domain {fd:.5}, {:+.3}%", 100.0 * d);
    assert!(d.abs() < TOLERANCE, "{what}: co-simulated {cosim} vs the table's frequency-domain cell {fd}");
    *worst = worst.max(d.abs());
}

#[test]
fn transit_table_scenarios_cosimulate_their_table_cells() {
    let inp = inputs();
    let syms = inp.thesis.strings(&["rms_transit", "sensors"]).unwrap();
    let mut worst: f64 = 0.0;
    for m in Machine::all() {
        let name = format!("table-{}.toml", tables::table_id("transit", m));
        for (v, sets) in [(Variant::Dof7, vec![]), (Variant::Dof12, vec!["ride.dof=12".to_string()])] {
            let fd = tables::transit_values(&inp, m, v, &syms).unwrap();
            let cosim = periodograms(&name, &sets);
            assert_eq!(cosim.len(), syms.len());
            for ((sym, fd), (col, psd)) in syms.iter().zip(fd).zip(&cosim) {
                let a = psd.mean_square_between(TRANSIT_BAND.0, TRANSIT_BAND.1).unwrap().sqrt();
                check(&format!("{name} {}-DOF {sym} ({col})", v.dof()), a, fd.unwrap(), &mut worst);
            }
        }
    }
    println!("worst {:.3}%", 100.0 * worst);
}

#[test]
fn operating_table_scenario_cosimulates_table_5_1s_cell() {
    let inp = inputs();
    let (speed_kmh, class) = scenarios::OPERATING_CASE;
    let (p, s) = inp.machine(Machine::SixCyl);
    let fd = Operating::of(&inp).at(p, s, speed_kmh, class, &PLATFORM).unwrap();
    let cosim = periodograms("table-5-1.toml", &[]);
    let (lo, hi) = tables::OPERATING_BAND;
    let mut worst: f64 = 0.0;
    for (((_, w), (a_fd, aw_fd)), (col, psd)) in PLATFORM.iter().zip(fd).zip(&cosim) {
        let a = psd.mean_square_between(lo, hi).unwrap().sqrt();
        // a_w as the frequency domain forms it: band mean squares times the table factors.
        let aw = third_octave_bands(lo, hi).unwrap().iter().map(|b| w.table_factor(b.nominal).unwrap().powi(2) * psd.mean_square_between(b.lower, b.upper).unwrap()).sum::<f64>().sqrt();
        check(&format!("table-5-1 {col} a"), a, a_fd, &mut worst);
        check(&format!("table-5-1 {col} a_w"), aw, aw_fd, &mut worst);
    }
    println!("worst {:.3}%", 100.0 * worst);
}
