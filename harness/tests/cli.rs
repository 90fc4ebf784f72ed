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
    // A variant's outputs are named after its overrides.
    let csv = std::fs::read_to_string(out_dir.join("cli-system+osc.k=400.csv")).unwrap();
    assert!(csv.starts_with("\"time\",\"osc.mass.z\"\n") && csv.lines().count() == 102, "{}", &csv[..200.min(csv.len())]);
    let summary: toml::Table = toml::from_str(&std::fs::read_to_string(out_dir.join("cli-system+osc.k=400-summary.toml")).unwrap()).unwrap();
    assert!(summary["variables"].get("osc.mass.z").is_some(), "{summary}");

    // The summary says what ran: tool, system file, overrides, each FMU's path, checksum, GUID.
    assert!(summary["tool"].as_str().unwrap().starts_with("harness (cosim "), "{summary}");
    assert_eq!(summary["system_file"].as_str(), sys.to_str());
    assert_eq!(summary["overrides"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect::<Vec<_>>(), ["osc.k=400"]);
    let fmu = &summary["fmus"]["osc"];
    assert_eq!(fmu["path"].as_str(), osc.canonicalize().unwrap().to_str());
    assert_eq!(fmu["guid"].as_str(), Some(cosim::fmu::read_description(&osc).unwrap().0.guid.as_str()));
    let sha = Command::new("sha256sum").arg(&osc).output().expect("sha256sum (coreutils)");
    assert_eq!(fmu["sha256"].as_str(), String::from_utf8_lossy(&sha.stdout).split_whitespace().next(), "the checksum is the file's SHA-256");

    // Two variants side by side; --name picks the name; a shorter stop is no variant of its own.
    let (ok, _, err) = harness(&["run", sys.to_str().unwrap(), "--out", out_dir.to_str().unwrap(), "--set", "osc.k=100", "--stop", "0.5", "-q"]);
    assert!(ok, "{err}");
    let (ok, _, err) = harness(&["run", sys.to_str().unwrap(), "--out", out_dir.to_str().unwrap(), "--set", "osc.k=900", "--name", "stiff", "-q"]);
    assert!(ok, "{err}");
    let rows = |name: &str| std::fs::read_to_string(out_dir.join(name)).unwrap().lines().count();
    assert_eq!((rows("cli-system+osc.k=400.csv"), rows("cli-system+osc.k=100.csv"), rows("stiff.csv")), (102, 52, 102));
    assert!(out_dir.join("stiff-summary.toml").is_file());
    let (ok, _, err) = harness(&["run", sys.to_str().unwrap(), "--name", "../up"]);
    assert!(!ok && err.contains("--name '../up'"), "{err}");

    // Errors: non-zero exit, one line naming the problem.
    let (ok, _, err) = harness(&["run", sys.to_str().unwrap(), "--set", "osc.kk=1"]);
    assert!(!ok && err.starts_with("error: ") && err.contains("no variable 'kk'"), "{err}");
    let (ok, _, err) = harness(&["inspect", "/nonexistent.fmu"]);
    assert!(!ok && err.contains("FMU /nonexistent.fmu not found") && err.contains("HARNESS_FMU_PATH"), "{err}");
}

#[test]
fn log_levels_choose_which_fmu_messages_are_printed() {
    // The oscillator logs "instantiated with resources at ..." with status OK, category logAll.
    let osc = {
        let lib = c_library("Oscillator.c", &[], "Oscillator.so");
        c_fmu("Oscillator", &std::fs::read_to_string(data("Oscillator.xml")).unwrap(), &lib, "Oscillator")
    };
    let sys = scratch().join("cli-log.toml");
    std::fs::write(&sys, format!("[experiment]\nstop = 0.1\nstep = 0.01\n[instances.osc]\nfmu = \"{}\"\n", osc.display())).unwrap();
    let message = "[osc] OK logAll: instantiated with resources at file:///";
    let stderr_of = |flags: &[&str]| {
        let mut args = vec!["check", sys.to_str().unwrap()];
        args.extend_from_slice(flags);
        let (ok, _, err) = harness(&args);
        assert!(ok, "{flags:?}: {err}");
        err
    };
    assert!(!stderr_of(&[]).contains(message), "warning level (default) hides OK messages");
    assert!(stderr_of(&["-v"]).contains(message), "-v prints them");
    assert!(stderr_of(&["--log-level", "info"]).contains(message));
    assert!(stderr_of(&["-vv"]).contains(message));
    assert!(!stderr_of(&["--log-level", "error"]).contains(message));
    // The oscillator declares no log categories: naming one is refused with what is declared.
    let (ok, _, err) = harness(&["check", sys.to_str().unwrap(), "-vv", "--log-categories", "logEvents"]);
    assert!(!ok && err.contains("log category 'logEvents': no FMU of the system declares it (they declare: none)"), "{err}");
}
