//! The project's Seat.fmu through the harness, like any third-party FMU: the cushion-only seat
//! under a sinusoidal floor motion against the closed-form base-excitation transmissibility.

mod common;
use common::*;
use cosim::system::System;

/// Relative error of the steady-state operator amplitude against the closed form, at floor
/// frequency `f` (Hz) and communication step `h` (s).
fn amplitude_error(seat: &std::path::Path, f: f64, h: f64, m: f64, k: f64, c: f64) -> f64 {
    let dir = tempfile::tempdir().unwrap();
    let text = format!(
        r#"
[experiment]
stop = 12.0
step = {h}
[signals.floor]
kind = "sine"
amplitude = 0.01
frequency = {f}
unit = "m"
[instances.seat]
fmu = "{fmu}"
parameters = {{ configuration = 0 }}
[[connections]]
from = "floor.y"
to = "seat.floor.z"
[[connections]]
from = "floor.dy"
to = "seat.floor.v"
[output]
record = ["seat.operator.z"]
"#,
        fmu = seat.display()
    );
    let path = dir.path().join("seat.toml");
    std::fs::write(&path, text).unwrap();
    let out = cosim::run::run(&System::load(&path).unwrap(), None, false, false).unwrap();
    let (t, z) = (out.recording.time(), out.recording.column("seat.operator.z").unwrap());
    // Steady state: the last 6 s, a whole number of periods (the transient decays as
    // e^{-zeta w t} with zeta w ~ 5 1/s).
    let tail: Vec<f64> = t.iter().zip(&z).filter(|(t, _)| **t > 6.0).map(|(_, z)| *z).collect();
    let amplitude = (tail.iter().map(|z| z * z).sum::<f64>() / tail.len() as f64).sqrt() * 2f64.sqrt();
    let w = 2.0 * std::f64::consts::PI * f;
    let transmissibility = ((k * k + (c * w).powi(2)) / ((k - m * w * w).powi(2) + (c * w).powi(2))).sqrt();
    amplitude / (0.01 * transmissibility) - 1.0
}

#[test]
fn cushion_seat_transmissibility_matches_the_closed_form() {
    let seat = project_fmu("Seat");
    let fmu = cosim::fmu::Fmu::load(&seat).unwrap();
    let start = |n: &str| fmu.description.variable(n).and_then(|v| v.start.clone()).unwrap().parse::<f64>().unwrap();
    let (m, k, c) = (start("m_h"), start("k_h"), start("c_h"));
    for f in [1.0, 3.0, 8.0] {
        // The seat does not interpolate inputs: floor.v is held over each step, a lag of h/2
        // in the damper path, so the amplitude error is first order in h. Two steps show it,
        // and their Richardson extrapolation removes it.
        let (e1, e2) = (amplitude_error(&seat, f, 4e-4, m, k, c), amplitude_error(&seat, f, 2e-4, m, k, c));
        assert!(e2.abs() < 3e-3, "f = {f} Hz, h = 2e-4 s: amplitude off by {:+.3}%", e2 * 100.0);
        assert!((2.0 * e2 - e1).abs() < 3e-4, "f = {f} Hz: Richardson-extrapolated error {:+.4}% (errors {e1:e}, {e2:e})", (2.0 * e2 - e1) * 100.0);
    }
}
