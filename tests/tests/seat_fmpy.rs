//! Seat.fmu in FMPy: `fmpy simulate` with a base-motion input CSV against the Rust model stepped
//! in-process with the same inputs, within 1e-6 relative.

use fmu_seat::SeatFmu;
use interop_tests::{fmpy_simulate, in_process, worst_relative_difference};

#[test]
fn fmpy_simulation_matches_the_rust_model() {
    let h: f64 = 1e-3;
    let steps = 3000;
    let w = 2.0 * std::f64::consts::PI * 1.7;
    // Floor motion rich enough to stick, slip and hit the stops of the suspension seat.
    let floor = move |t: f64| [0.025 * (w * t).sin() + 0.004 * (5.3 * w * t).sin(), 0.025 * w * (w * t).cos() + 0.004 * 5.3 * w * (5.3 * w * t).cos()];
    let table: Vec<Vec<f64>> = (0..=steps).map(|i| [vec![i as f64 * h], floor(i as f64 * h).to_vec()].concat()).collect();
    let start = [("configuration", 2.0), ("f_ns", 1.5), ("zeta_s", 0.2), ("f_s", 30.0), ("delta_s", 0.012)];
    let outputs = ["seat.force", "operator.a", "suspension.travel", "endstop.contact"];
    let fmpy = fmpy_simulate("Seat", &start, Some((&["floor.z", "floor.v"], &table)), h, steps as f64 * h, &outputs);
    let ours = in_process::<SeatFmu>(&start, |t| {
        let [z, v] = floor(t);
        vec![("floor.z", z), ("floor.v", v)]
    }, h, steps, &outputs);
    assert!(fmpy.iter().any(|row| row[4] == 1.0), "the case must reach the end stops");
    let worst = worst_relative_difference(&ours, &fmpy);
    assert!(worst < 1e-6, "largest difference FMPy vs Rust model: {worst:e} of the peak");
}
