//! Seat.fmu in FMPy: `fmpy simulate` with a base-motion input CSV against the Rust model stepped
//! in-process with the same inputs.

use fmi2_slave::Model;
use fmu_seat::SeatFmu;
use interop_tests::{fmu_path, python_tool};
use std::process::Command;

/// Reads an FMPy result CSV: quoted header, then numbers.
fn read_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(|h| h.trim_matches('"').to_string()).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    (header, rows)
}

#[test]
fn fmpy_simulation_matches_the_rust_model() {
    let dir = tempfile::tempdir().unwrap();
    let h = 1e-3;
    let n = 3000;
    let w = 2.0 * std::f64::consts::PI * 1.7;
    // Floor motion rich enough to stick, slip and hit the stops of the suspension seat.
    let floor = |t: f64| (0.025 * (w * t).sin() + 0.004 * (5.3 * w * t).sin(), 0.025 * w * (w * t).cos() + 0.004 * 5.3 * w * (5.3 * w * t).cos());
    let mut csv = String::from("time,floor.z,floor.v\n");
    for i in 0..=n {
        let t = i as f64 * h;
        let (z, v) = floor(t);
        csv.push_str(&format!("{t:?},{z:?},{v:?}\n"));
    }
    let input = dir.path().join("input.csv");
    let output = dir.path().join("output.csv");
    std::fs::write(&input, csv).unwrap();
    let parameters = [("configuration", 2.0), ("f_ns", 1.5), ("zeta_s", 0.2), ("f_s", 30.0), ("delta_s", 0.012)];
    let mut fmpy = Command::new(python_tool("fmpy"));
    fmpy.arg("simulate").arg(fmu_path("Seat")).arg("--input-file").arg(&input).args(["--output-interval", &format!("{h}"), "--stop-time", &format!("{}", n as f64 * h)]);
    fmpy.arg("--start-values");
    for (name, value) in parameters {
        fmpy.args([name.to_string(), format!("{value}")]);
    }
    fmpy.args(["--output-variables", "seat.force", "operator.a", "suspension.travel", "--output-file"]).arg(&output);
    let run = fmpy.output().unwrap();
    assert!(run.status.success(), "fmpy simulate failed: {}", String::from_utf8_lossy(&run.stderr));
    let (header, rows) = read_csv(&output);
    assert_eq!(header, ["time", "seat.force", "operator.a", "suspension.travel"]);
    assert_eq!(rows.len(), n + 1);

    // The same run in-process: inputs at t_n, step to t_n+1, outputs recorded at t_n+1.
    let mut seat = SeatFmu::default();
    seat.params.configuration = 2;
    seat.params.f_ns = 1.5;
    seat.params.zeta_s = 0.2;
    seat.params.f_s = 30.0;
    seat.params.delta_s = 0.012;
    let (z0, v0) = floor(0.0);
    seat.set_floor(z0, v0);
    seat.initialize(0.0).unwrap();
    let mut worst: f64 = 0.0;
    let mut stops = 0;
    for (i, row) in rows.iter().enumerate().skip(1) {
        let t = (i - 1) as f64 * h;
        let (z, v) = floor(t);
        seat.set_floor(z, v);
        seat.do_step(t, h).unwrap();
        assert!((row[0] - (t + h)).abs() < 1e-12, "row {i} is labelled {}, expected {}", row[0], t + h);
        let ours = [seat.force(), seat.operator_acceleration(), seat.travel()];
        stops += (ours[2].abs() > 0.012) as usize;
        for (k, (a, b)) in ours.iter().zip(&row[1..]).enumerate() {
            let scale = [100.0, 1.0, 0.01][k]; // N, m/s^2, m: typical magnitudes for the relative test
            worst = worst.max((a - b).abs() / (b.abs() + 1e-3 * scale));
        }
    }
    assert!(stops > 0, "the case must reach the end stops");
    assert!(worst < 1e-6, "largest relative difference FMPy vs Rust model: {worst:e}");
}
