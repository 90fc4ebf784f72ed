//! The command line as a user meets it: help, inspect, check, run (files written), errors.

#[path = "../../cosim/tests/common/mod.rs"]
mod common;
use common::*;
use std::process::Command;

fn harness(args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_harness")).args(args).output().expect("running the harness binary");
    (o.status.success(), String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

#[test]
fn help_names_every_command() {
    let (ok, out, _) = harness(&["--help"]);
    assert!(ok);
    for cmd in ["inspect", "check", "run", "study", "export-ssp", "--preload"] {
        assert!(out.contains(cmd), "--help mentions {cmd}:\n{out}");
    }
    let (ok, out, _) = harness(&["run", "--help"]);
    assert!(ok && out.contains("--set") && out.contains("--out") && out.contains("--step"), "{out}");
}

#[test]
fn inspect_check_and_run_a_system() {
    let osc = {
        let lib = c_library("Oscillator.c", &[], "Oscillator.so");
        c_fmu("Oscillator", &std::fs::read_to_string(data("Oscillator.xml")).unwrap(), &lib, "Oscillator")
    };
    let (ok, out, err) = harness(&["inspect", osc.to_str().unwrap()]);
    assert!(ok, "{err}");
    assert!(out.contains("base.z") && out.contains("[m]") && out.contains("interpolates inputs yes"), "{out}");

    let dir = scratch().join("cli");
    std::fs::create_dir_all(&dir).unwrap();
    let sys = dir.join("cli-system.toml");
    std::fs::write(
        &sys,
        format!(
            "[experiment]\nstop = 1.0\nstep = 0.01\n[signals.road]\nkind = \"sine\"\namplitude = 0.01\nfrequency = 1.0\nunit = \"m\"\n\
             [instances.osc]\nfmu = \"{}\"\n[[connections]]\nfrom = \"road.y\"\nto = \"osc.base.z\"\n[[connections]]\nfrom = \"road.dy\"\nto = \"osc.base.v\"\n\
             [output]\nrecord = [\"osc.mass.z\"]\n",
            osc.display()
        ),
    )
    .unwrap();
    let (ok, out, err) = harness(&["check", sys.to_str().unwrap()]);
    assert!(ok && out.contains("1 instance(s), 1 signal(s), 2 connection(s), 100 steps"), "{out}{err}");
    let out_dir = dir.join("out");
    let (ok, out, err) = harness(&["run", sys.to_str().unwrap(), "--out", out_dir.to_str().unwrap(), "--set", "osc.k=400", "-q"]);
    assert!(ok, "{err}");
    assert!(out.contains("osc.mass.z"), "{out}");
    let csv = std::fs::read_to_string(out_dir.join("cli-system.csv")).unwrap();
    assert!(csv.starts_with("\"time\",\"osc.mass.z\"\n") && csv.lines().count() == 102, "{}", &csv[..200.min(csv.len())]);
    assert!(std::fs::read_to_string(out_dir.join("cli-system-summary.toml")).unwrap().contains("[variables.\"osc.mass.z\"]"));

    // Errors: non-zero exit, one line naming the problem.
    let (ok, _, err) = harness(&["run", sys.to_str().unwrap(), "--set", "osc.kk=1"]);
    assert!(!ok && err.starts_with("error: ") && err.contains("no variable 'kk'"), "{err}");
    let (ok, _, err) = harness(&["inspect", "/nonexistent.fmu"]);
    assert!(!ok && err.contains("FMU /nonexistent.fmu not found") && err.contains("HARNESS_FMU_PATH"), "{err}");
}
