//! The master algorithms against exact recurrences and closed forms, the stability guard, the
//! connection checks and the CSV, with FMUs from pythonfmu and a hand-written C FMU.

mod common;
use common::*;
use cosim::system::System;
use std::path::{Path, PathBuf};

fn write_system(name: &str, toml: &str) -> PathBuf {
    // Unique per call: tests run in parallel.
    static N: std::sync::atomic::AtomicUsize = std::sync::atomic::AtomicUsize::new(0);
    let n = N.fetch_add(1, std::sync::atomic::Ordering::Relaxed);
    let p = scratch().join(format!("{name}-{n}.toml"));
    std::fs::write(&p, toml).unwrap();
    p
}

fn run(path: &Path) -> cosim::run::Outcome {
    let sys = System::load(path).unwrap();
    cosim::run::run(&sys, None, false, false).unwrap_or_else(|e| panic!("{e}"))
}

fn oscillator() -> PathBuf {
    let lib = c_library("Oscillator.c", &[], "Oscillator.so");
    let xml = std::fs::read_to_string(data("Oscillator.xml")).unwrap();
    c_fmu("Oscillator", &xml, &lib, "Oscillator")
}

fn chain(algorithm: &str) -> String {
    let gain = pythonfmu("Gain");
    format!(
        r#"
[experiment]
stop = 0.1
step = 0.01
algorithm = "{algorithm}"
order = ["g1", "g2"]
[signals.src]
kind = "sine"
amplitude = 1.0
frequency = 3.0
[instances.g1]
fmu = "{g}"
parameters = {{ k = 2.0 }}
[instances.g2]
fmu = "{g}"
parameters = {{ k = 3.0 }}
[[connections]]
from = "src.y"
to = "g1.u"
[[connections]]
from = "g1.y"
to = "g2.u"
[output]
record = ["g1.y", "g2.y"]
"#,
        g = gain.display()
    )
}

#[test]
fn gauss_seidel_and_jacobi_follow_their_exact_recurrences() {
    let _py = python_runtime();
    let s = |t: f64| (2.0 * std::f64::consts::PI * 3.0 * t).sin();
    for (algorithm, delay) in [("gauss-seidel", 0usize), ("jacobi", 1)] {
        let out = run(&write_system(algorithm, &chain(algorithm)));
        let t = out.recording.time();
        let (y1, y2) = (out.recording.column("g1.y").unwrap(), out.recording.column("g2.y").unwrap());
        assert_eq!(t.len(), 11);
        assert!((t[10] - 0.1).abs() < 1e-15);
        for k in 2..t.len() {
            // g1 holds the sine sampled at t_{k-1}; g2 sees g1 at t_k (Gauss-Seidel) or t_{k-1} (Jacobi).
            assert!((y1[k] - 2.0 * s(t[k - 1])).abs() < 1e-12, "{algorithm} y1 at {k}");
            assert!((y2[k] - 6.0 * s(t[k - 1 - delay])).abs() < 1e-12, "{algorithm} y2 at {k}: {} vs {}", y2[k], 6.0 * s(t[k - 1 - delay]));
        }
    }
}

fn feedback(algorithm: &str, step: f64, a: f64) -> String {
    format!(
        r#"
[experiment]
stop = 1.0
step = {step}
algorithm = "{algorithm}"
[instances.int]
fmu = "{i}"
parameters = {{ x0 = 1.0 }}
[instances.gain]
fmu = "{g}"
parameters = {{ k = {k} }}
[[connections]]
from = "int.x"
to = "gain.u"
[[connections]]
from = "gain.y"
to = "int.u"
[output]
record = ["int.x"]
"#,
        i = pythonfmu("Integrator").display(),
        g = pythonfmu("Gain").display(),
        k = -a
    )
}

#[test]
fn a_feedback_loop_converges_to_the_ode_solution_at_first_order() {
    let _py = python_runtime();
    let a = 2.0;
    let exact = (-a * 1.0_f64).exp();
    for algorithm in ["gauss-seidel", "jacobi"] {
        let mut errors = Vec::new();
        for h in [0.02, 0.01, 0.005] {
            let out = run(&write_system("fb", &feedback(algorithm, h, a)));
            let x = *out.recording.column("int.x").unwrap().last().unwrap();
            if algorithm == "gauss-seidel" {
                // Gauss-Seidel with the gain first: explicit Euler, x_N = (1 - a h)^N exactly.
                let n = (1.0 / h).round() as i32;
                assert!((x - (1.0 - a * h).powi(n)).abs() < 1e-12, "x = {x}");
            }
            errors.push((x - exact).abs());
        }
        for w in errors.windows(2) {
            let ratio = w[0] / w[1];
            assert!((1.8..2.2).contains(&ratio), "{algorithm}: error ratio {ratio} for halved steps (errors {errors:?})");
        }
    }
}

#[test]
fn the_guard_stops_a_diverging_coupling_and_names_the_connection() {
    let _py = python_runtime();
    // x' = -a x coupled through a held input: x_{k+1} = (1 - a h) x_k, unstable for a h > 2.
    // Here a h = 3: the coupling (not the physics, which decays) diverges by -2 per step.
    let sys = System::load(&write_system("diverge", &feedback("gauss-seidel", 0.01, 300.0).replace("stop = 1.0", "stop = 10.0"))).unwrap();
    let e = cosim::run::run(&sys, None, false, false).err().expect("must stop").to_string();
    assert!(e.contains("diverges") && (e.contains("int.x -> gain.u") || e.contains("gain.y -> int.u")) && e.contains("smaller communication step"), "{e}");
    // It stops at the first sign of geometric growth, long before overflow (t << 10 s).
    let t: f64 = e.split("t = ").nth(1).unwrap().split(' ').next().unwrap().parse().unwrap();
    assert!(t < 1.5, "{e}");
    // The same loop with a stable step runs to the end.
    let ok = System::load(&write_system("stable", &feedback("gauss-seidel", 0.001, 300.0))).unwrap();
    assert!(cosim::run::run(&ok, None, false, false).is_ok());
}

fn ramp_system(extrapolate: bool) -> String {
    format!(
        r#"
[experiment]
stop = 1.0
step = 0.01
extrapolate_inputs = {extrapolate}
[signals.road]
kind = "ramp"
slope = 0.1
unit = "m"
[instances.osc]
fmu = "{o}"
[[connections]]
from = "road.y"
to = "osc.base.z"
[[connections]]
from = "road.dy"
to = "osc.base.v"
[output]
record = ["osc.mass.z"]
"#,
        o = oscillator().display()
    )
}

#[test]
fn input_derivatives_reach_an_fmu_that_interpolates_inputs() {
    // Base ramp u = s t into m x'' = -k (x - u) - c (x' - s): x = s t - s/wd e^{-zeta w t} sin(wd t).
    let (s, w, z) = (0.1_f64, 10.0_f64, 0.1_f64);
    let wd = w * (1.0 - z * z).sqrt();
    let exact = |t: f64| s * t - s / wd * (-z * w * t).exp() * (wd * t).sin();
    let err = |extrapolate: bool| {
        let out = run(&write_system("ramp", &ramp_system(extrapolate)));
        let (t, x) = (out.recording.time(), out.recording.column("osc.mass.z").unwrap());
        t.iter().zip(&x).map(|(t, x)| (x - exact(*t)).abs()).fold(0.0, f64::max)
    };
    let (with, without) = (err(true), err(false));
    assert!(with < 1e-9, "with input derivatives: max error {with}");
    assert!(without > 1e-4, "held inputs lag the ramp: max error {without}");
}

fn check_err(text: &str) -> String {
    let sys = System::load(&write_system("bad", text)).unwrap();
    match cosim::master::Master::new(&sys) {
        Ok(_) => panic!("should be refused:\n{text}"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn connections_are_checked_against_the_model_descriptions() {
    let o = oscillator();
    let head = format!("[experiment]\nstop = 1.0\nstep = 0.01\n[instances.a]\nfmu = \"{0}\"\n[instances.b]\nfmu = \"{0}\"\n", o.display());
    let e = check_err(&format!("{head}[[connections]]\nfrom = \"a.mass.v\"\nto = \"b.base.z\"\n"));
    assert!(e.contains("unit mismatch") && e.contains("m/s") && e.contains("'b.base.z' is in m") && e.contains("bad-"), "{e}");
    let e = check_err(&format!("{head}[[connections]]\nfrom = \"a.mass.z\"\nto = \"b.mass.z\"\n"));
    assert!(e.contains("'b.mass.z' has causality output") && e.contains("must end at an input"), "{e}");
    let e = check_err(&format!("{head}[[connections]]\nfrom = \"a.base.z\"\nto = \"b.base.z\"\n"));
    assert!(e.contains("'a.base.z' has causality input") && e.contains("must start at an output"), "{e}");
    let e = check_err(&format!("{head}[[connections]]\nfrom = \"a.mass.zz\"\nto = \"b.base.z\"\n"));
    assert!(e.contains("instance 'a' has no variable 'mass.zz'") && e.contains("did you mean"), "{e}");
    let e = check_err(&format!("{head}[[connections]]\nfrom = \"c.mass.z\"\nto = \"b.base.z\"\n"));
    assert!(e.contains("no instance or signal named 'c'") && e.contains("known: a, b"), "{e}");
    let e = check_err(&format!("{head}[[connections]]\nfrom = \"a.mass.z\"\nto = \"b.base.z\"\n[[connections]]\nfrom = \"b.mass.z\"\nto = \"b.base.z\"\n"));
    assert!(e.contains("driven by two connections"), "{e}");
    let e = check_err(&format!("{head}[instances.a.parameters]\nk = \"stiff\"\n"));
    assert!(e.contains("parameter 'k' (Real)") && e.contains("does not have this type"), "{e}");
    let e = check_err(&format!("{head}[instances.a.parameters]\n\"base.force\" = 1.0\n"));
    assert!(e.contains("'base.force' is a continuous output variable and cannot be set"), "{e}");
    let e = System::load(&write_system("bad", "[experiment]\nstop = 1.0\nstep = -0.01\n")).err().unwrap().to_string();
    assert!(e.contains("experiment.step = -0.01") && e.contains("> 0"), "{e}");
    let e = System::load(&write_system("bad", "[experiment]\nstop = 1.0\nstep = 0.01\nalgoritm = \"jacobi\"\n")).err().unwrap().to_string();
    assert!(e.contains("algoritm"), "{e}");
}

#[test]
fn the_csv_reads_back_in_fmpy() {
    let _py = python_runtime();
    let sys = System::load(&write_system("chain", &chain("gauss-seidel"))).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let out = cosim::run::run(&sys, Some(dir.path()), false, true).unwrap();
    let csv = out.csv.unwrap();
    let script = format!(
        "from fmpy.util import read_csv\nr = read_csv('{}')\nprint(','.join(r.dtype.names)); print(repr(float(r['g2.y'][-1])), repr(float(r['time'][-1])))",
        csv.display()
    );
    let o = std::process::Command::new(python()).args(["-c", &script]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    let mut lines = text.lines();
    assert_eq!(lines.next().unwrap(), "time,g1.y,g2.y");
    let nums: Vec<f64> = lines.next().unwrap().split(' ').map(|v| v.parse().unwrap()).collect();
    assert_eq!(nums[0], *out.recording.column("g2.y").unwrap().last().unwrap());
    assert_eq!(nums[1], 0.1);
    // The summary names the variables with their statistics.
    let summary = std::fs::read_to_string(out.summary_file.unwrap()).unwrap();
    assert!(summary.contains("[variables.\"g2.y\"]") && summary.contains("rms = "), "{summary}");
}
