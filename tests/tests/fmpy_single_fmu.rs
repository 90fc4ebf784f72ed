//! `harness run X.fmu` (cosim::single) against `fmpy simulate` on the same FMU, start values and
//! input file: the same CSV columns and every value equal to the last bit. The input is sampled
//! off the communication grid and has a step (a repeated time on the grid), so FMPy's
//! interpolation rules (linear `w0 v0 + w1 v1`, held ends, the later row at a repeated time) are
//! what is compared.

use interop_tests::{fmu_path, python_tool};
use std::process::Command;

fn read(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(|s| s.trim_matches('"').to_string()).collect();
    (header, lines.map(|l| l.split(',').map(|v| v.parse().unwrap_or_else(|_| panic!("{}: {v}", path.display()))).collect()).collect())
}

#[test]
fn a_single_fmu_run_equals_fmpy_simulate_to_the_last_digit() {
    let dir = tempfile::tempdir().unwrap();
    let input = dir.path().join("floor.csv");
    // Samples every 13.7 ms from -0.1 s (before the start: held/interpolated), a 5 mm step at
    // t = 0.5 s (on the 1 ms grid), ending at 1.6 s before the stop (the last value held).
    let w = 2.0 * std::f64::consts::PI * 1.7;
    let row = |t: f64, step: f64| format!("{t:?},{:?},{:?}\n", 0.01 * (w * t).sin() + step, 0.01 * w * (w * t).cos());
    let mut csv = String::from("time,floor.z,floor.v\n");
    for k in 0..126 {
        let t = ((-0.1 + 0.0137 * k as f64) * 1e4).round() / 1e4;
        if t > 0.5 && !csv.contains("\n0.5,") {
            csv.push_str(&row(0.5, 0.0));
            csv.push_str(&row(0.5, 0.005));
        }
        csv.push_str(&row(t, if t > 0.5 { 0.005 } else { 0.0 }));
    }
    std::fs::write(&input, &csv).unwrap();
    assert_eq!(csv.matches("\n0.5,").count(), 2, "the step is in the file");
    assert!(csv.trim_end().lines().last().unwrap().starts_with("1.6"), "the record ends before the stop");

    let seat = fmu_path("Seat");
    let outputs = ["operator.a", "operator.z"];
    let theirs = dir.path().join("fmpy.csv");
    let run = Command::new(python_tool("fmpy"))
        .arg("simulate")
        .arg(&seat)
        .args(["--stop-time", "2.0", "--output-interval", "0.001", "--start-values", "configuration", "2", "f_ns", "1.5", "zeta_s", "0.3"])
        .arg("--input-file")
        .arg(&input)
        .arg("--output-variables")
        .args(outputs)
        .arg("--output-file")
        .arg(&theirs)
        .output()
        .unwrap();
    assert!(run.status.success(), "fmpy simulate: {}{}", String::from_utf8_lossy(&run.stdout), String::from_utf8_lossy(&run.stderr));

    let ours = dir.path().join("harness.csv");
    let options = cosim::single::Options {
        stop: Some(2.0),
        step: Some(0.001),
        input_file: Some(input.clone()),
        outputs: outputs.iter().map(|s| s.to_string()).collect(),
        start_values: [("configuration", "2"), ("f_ns", "1.5"), ("zeta_s", "0.3")].iter().map(|(a, b)| (a.to_string(), b.to_string())).collect(),
        ..Default::default()
    };
    cosim::single::run(&seat, &options, &ours, false).unwrap_or_else(|e| panic!("{e}"));

    let (h1, r1) = read(&theirs);
    let (h2, r2) = read(&ours);
    assert_eq!(h1, h2, "the same columns in the same order");
    assert_eq!(r1.len(), 2001);
    assert_eq!(r1.len(), r2.len());
    let peak = r1.iter().map(|r| r[2].abs()).fold(0.0, f64::max);
    assert!(peak > 5e-3, "the seat moves: operator.z peak {peak}");
    for (i, (a, b)) in r1.iter().zip(&r2).enumerate() {
        for (j, (x, y)) in a.iter().zip(b).enumerate() {
            assert!(x.to_bits() == y.to_bits(), "row {i} column {}: FMPy {x:?}, harness {y:?}", h1[j]);
        }
    }
}
