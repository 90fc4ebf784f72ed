//! Each FMU alone, same inputs and step, in FMPy and in the harness: the recorded outputs agree
//! within 1e-9 of each column's peak. The inputs are the harness's analytic sine sources; FMPy gets
//! the same values sampled at the communication points in its input CSV (FMPy interpolates
//! linearly between rows, so at the communication points it applies exactly the sampled values).

use cosim::system::System;
use interop_tests::{fmpy_simulate, fmu_path, worst_relative_difference};
use std::f64::consts::PI;

/// A sine input: (input variable of the FMU, amplitude, frequency Hz, phase, derivative input).
struct Sine {
    to: &'static str,
    rate_to: Option<&'static str>,
    amplitude: f64,
    frequency: f64,
    phase: f64,
}

impl Sine {
    /// The harness's sine source (harness/src/source.rs): y = A sin(2 pi f t + phase), dy its rate.
    fn at(&self, t: f64) -> [f64; 2] {
        let w = 2.0 * PI * self.frequency;
        let a = w * t + self.phase;
        [self.amplitude * a.sin(), self.amplitude * w * a.cos()]
    }
}

fn compare(fmu: &str, parameters: &[(&str, f64)], sines: &[Sine], h: f64, stop: f64, outputs: &[&str]) {
    let dir = tempfile::tempdir().unwrap();
    let mut system = format!("[experiment]\nstop = {stop:?}\nstep = {h:?}\n\n[instances.fmu]\nfmu = \"{}\"\n", fmu_path(fmu).display());
    let params: Vec<String> = parameters.iter().map(|(n, v)| format!("\"{n}\" = {}", if v.fract() == 0.0 { format!("{}", *v as i64) } else { format!("{v:?}") })).collect();
    system.push_str(&format!("parameters = {{ {} }}\n", params.join(", ")));
    for (i, s) in sines.iter().enumerate() {
        system.push_str(&format!("\n[signals.s{i}]\nkind = \"sine\"\namplitude = {:?}\nfrequency = {:?}\nphase = {:?}\n", s.amplitude, s.frequency, s.phase));
        system.push_str(&format!("\n[[connections]]\nfrom = \"s{i}.y\"\nto = \"fmu.{}\"\n", s.to));
        if let Some(rate) = s.rate_to {
            system.push_str(&format!("\n[[connections]]\nfrom = \"s{i}.dy\"\nto = \"fmu.{rate}\"\n"));
        }
    }
    let record: Vec<String> = outputs.iter().map(|o| format!("\"fmu.{o}\"")).collect();
    system.push_str(&format!("\n[output]\nrecord = [{}]\n", record.join(", ")));
    let path = dir.path().join(format!("{fmu}-alone.toml"));
    std::fs::write(&path, &system).unwrap();
    let outcome = cosim::run::run(&System::load(&path).unwrap(), Some(dir.path()), false, false).unwrap();
    let time = outcome.recording.time();
    let columns: Vec<Vec<f64>> = outputs.iter().map(|o| outcome.recording.column(&format!("fmu.{o}")).unwrap_or_else(|| panic!("harness did not record fmu.{o}"))).collect();
    let ours: Vec<Vec<f64>> = (0..time.len()).map(|r| std::iter::once(time[r]).chain(columns.iter().map(|c| c[r])).collect()).collect();

    let steps = (stop / h).round() as usize;
    let names: Vec<&str> = sines.iter().flat_map(|s| std::iter::once(s.to).chain(s.rate_to)).collect();
    let table: Vec<Vec<f64>> = (0..=steps)
        .map(|n| {
            let t = n as f64 * h;
            std::iter::once(t).chain(sines.iter().flat_map(|s| {
                let [y, dy] = s.at(t);
                std::iter::once(y).chain(s.rate_to.map(|_| dy))
            })).collect()
        })
        .collect();
    let inputs = (!sines.is_empty()).then_some((names.as_slice(), table.as_slice()));
    let fmpy = fmpy_simulate(fmu, parameters, inputs, h, stop, outputs);
    assert_eq!(ours.len(), fmpy.len(), "{fmu}: harness recorded {} rows, FMPy {}", ours.len(), fmpy.len());
    for (a, b) in ours.iter().zip(&fmpy) {
        assert!((a[0] - b[0]).abs() < 1e-12, "{fmu}: row times differ ({} vs {})", a[0], b[0]);
    }
    let worst = worst_relative_difference(&ours, &fmpy);
    assert!(worst < 1e-9, "{fmu}: harness vs FMPy differ by {worst:e} of the peak");
}

#[test]
fn seat_alone_in_fmpy_equals_the_harness() {
    let floor = Sine { to: "floor.z", rate_to: Some("floor.v"), amplitude: 0.02, frequency: 1.9, phase: 0.3 };
    compare("Seat", &[("configuration", 2.0), ("f_s", 20.0), ("delta_s", 0.015)], &[floor], 1e-3, 3.0, &["seat.force", "operator.a", "suspension.travel"]);
}

#[test]
fn ride_alone_in_fmpy_equals_the_harness() {
    let drum = Sine { to: "drum.z", rate_to: Some("drum.v"), amplitude: 0.01, frequency: 1.7, phase: 0.0 };
    let rear = Sine { to: "rear.z", rate_to: Some("rear.v"), amplitude: 0.01, frequency: 1.7, phase: -1.1 };
    let seat = Sine { to: "seat.force", rate_to: None, amplitude: 50.0, frequency: 6.1, phase: 0.0 };
    compare("Ride", &[("machine", 6.0), ("dof", 12.0)], &[drum, rear, seat], 1e-3, 3.0, &["floor.z", "floor.v", "drum_mount.force"]);
}

#[test]
fn compaction_alone_in_fmpy_equals_the_harness() {
    compare("Compaction", &[("mode", 0.0), ("eps", 0.72)], &[], 2e-4, 1.0, &["soil.force", "drum.z"]);
}

#[test]
fn terrain_alone_in_fmpy_equals_the_harness() {
    compare("Terrain", &[("profile", 0.0), ("seed", 7.0)], &[], 1e-3, 5.0, &["front.z", "front.v", "rear.z", "rear.v"]);
}

