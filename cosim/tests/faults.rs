//! Failing FMUs (tests/data/Fault.c): every way a run can stop keeps the results so far, marked
//! partial with the instance, time and FMI status; an FMU's request to terminate ends the run
//! normally; a step that does not divide the run and an unwritable output are refused first.

mod common;
use common::*;
use cosim::record::Status;
use cosim::run::{Config, Outcome, execute};
use cosim::system::System;
use std::path::Path;

/// One fault instance `f` (mode, at) on a 1 s run with step 0.1, recording f.y (= time);
/// `extra` adds TOML.
fn system(dir: &Path, name: &str, mode: i32, at: f64, extra: &str) -> System {
    let text = format!(
        "[experiment]\nstop = 1.0\nstep = 0.1\n[instances.f]\nfmu = \"{}\"\nparameters = {{ mode = {mode}, at = {at:?} }}\n{extra}",
        fault_fmu().display()
    );
    let text = if text.contains("[output]") { text } else { format!("{text}[output]\nrecord = [\"f.y\"]\n") };
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    System::load(&path).unwrap_or_else(|e| panic!("{e}"))
}

fn config(dir: &Path) -> Config<'_> {
    Config { out_dir: Some(dir), progress: false, write: true, keep: false, interrupt: None, timeout: None, timeout_exit: 1 }
}

/// The CSV's rows as (time, y).
fn csv_rows(out: &Outcome) -> Vec<(f64, f64)> {
    let text = std::fs::read_to_string(out.csv.as_ref().unwrap()).unwrap();
    let mut lines = text.lines();
    assert_eq!(lines.next(), Some("\"time\",\"f.y\""));
    lines
        .map(|l| {
            let v: Vec<f64> = l.split(',').map(|x| x.parse().unwrap()).collect();
            (v[0], v[1])
        })
        .collect()
}

fn summary_text(out: &Outcome) -> String {
    std::fs::read_to_string(out.summary_file.as_ref().unwrap()).unwrap()
}

/// No `.partial` file is left beside the results.
fn no_partial_files(dir: &Path) {
    let left: Vec<_> = std::fs::read_dir(dir).unwrap().flatten().map(|e| e.file_name()).filter(|n| n.to_string_lossy().ends_with(".partial")).collect();
    assert!(left.is_empty(), "left behind: {left:?}");
}

/// Discard, Error, Fatal, an undefined status and a failing GetReal at t = 0.5 s: the CSV holds
/// t = 0 .. 0.5 (y = t), the summary says partial, the instance, the time and the status.
#[test]
fn an_fmu_fault_keeps_the_results_so_far_marked_partial() {
    let dir = tempfile::tempdir().unwrap();
    for (mode, status, message) in [
        (1, "fmi2Discard", "instance 'f' discarded the step from t = 0.5 s (fmi2Discard, not terminated)"),
        (2, "fmi2Error", "at t = 0.5 s: f: fmi2DoStep returned fmi2Error; the FMU logged:\n  [f] Error logStatusError: injected error at t = 0.5"),
        (3, "fmi2Fatal", "at t = 0.5 s: f: fmi2DoStep returned fmi2Fatal"),
        (8, "the undefined status value 7", "at t = 0.5 s: f: fmi2DoStep returned the undefined status value 7"),
        (9, "fmi2Error", "at t = 0.5 s: f: fmi2GetReal returned fmi2Error"),
    ] {
        let sub = dir.path().join(format!("mode{mode}"));
        let sys = system(dir.path(), &format!("fault{mode}"), mode, 0.5, "");
        let out = execute(&sys, &config(&sub)).unwrap_or_else(|e| panic!("mode {mode}: {e}"));
        let e = out.error.as_ref().expect("the run stopped").to_string();
        assert!(e.contains(message), "mode {mode}: {e}");
        assert_eq!(out.summary.status, Status::Partial, "mode {mode}");
        let stopped = out.summary.stopped.as_ref().unwrap();
        assert_eq!((stopped.instance.as_deref(), stopped.time, stopped.fmi_status.as_deref()), (Some("f"), 0.5, Some(status)), "mode {mode}");
        let rows = csv_rows(&out);
        assert_eq!(rows.len(), 6, "mode {mode}: {rows:?}");
        for (k, (t, y)) in rows.iter().enumerate() {
            assert!((t - 0.1 * k as f64).abs() < 1e-12 && (y - t).abs() < 1e-12, "mode {mode}: row {k} = {t}, {y}");
        }
        assert_eq!(out.summary.end, 0.5);
        let s = summary_text(&out);
        assert!(s.contains("status = \"partial\"") && s.contains("[stopped]") && s.contains("instance = \"f\"") && s.contains(&format!("fmi_status = \"{status}\"")), "{s}");
        // Statistics of the six rows: y = 0, 0.1 .. 0.5.
        assert!((out.summary.variables["f.y"].mean - 0.25).abs() < 1e-12 && out.summary.variables["f.y"].peak == 0.5, "{s}");
        no_partial_files(&sub);
        // The library call returns the error after writing both files.
        assert!(cosim::run::run(&sys, Some(&sub), false, true).is_err());
        assert!(sub.join(format!("fault{mode}.csv")).is_file());
    }
}

/// fmi2Discard with fmi2Terminated = true (the Reference FMUs' Stair at its limit): a normal
/// end at the last communication point, as FMPy ends it.
#[test]
fn discard_with_terminated_ends_the_run_normally() {
    let dir = tempfile::tempdir().unwrap();
    let sys = system(dir.path(), "terminated", 7, 0.5, "");
    let out = cosim::run::run(&sys, Some(dir.path()), false, true).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(out.summary.status, Status::TerminatedByFmu);
    let stopped = out.summary.stopped.as_ref().unwrap();
    assert_eq!((stopped.instance.as_deref(), stopped.time), (Some("f"), 0.5));
    assert_eq!(csv_rows(&out).last(), Some(&(0.5, 0.5)));
    assert!(summary_text(&out).contains("status = \"terminated-by-fmu\""));
}

/// A NaN on a connection and a NaN only recorded: both stop the run; the NaN row is not
/// recorded, so the statistics are those of the finite rows (never a NaN mean beside a finite peak).
#[test]
fn a_nan_output_stops_the_run_with_finite_statistics() {
    let dir = tempfile::tempdir().unwrap();
    let sys = system(dir.path(), "nan", 4, 0.5, "");
    let out = execute(&sys, &config(dir.path())).unwrap();
    let e = out.error.as_ref().unwrap().to_string();
    assert!(e.contains("at t = 0.6000000000000001 s: recorded variable f.y is NaN (the row is not recorded)"), "{e}");
    assert_eq!((out.summary.status, out.summary.end, csv_rows(&out).len()), (Status::Partial, 0.5, 6));
    let st = &out.summary.variables["f.y"];
    assert!(st.mean.is_finite() && st.rms.is_finite() && st.peak == 0.5, "{st:?}");

    let coupled = system(
        dir.path(),
        "nan-coupled",
        4,
        0.5,
        "[instances.g]\nfmu = \"FMU\"\n[[connections]]\nfrom = \"f.y\"\nto = \"g.u\"\n[output]\nrecord = [\"g.y\"]\n".replace("FMU", &fault_fmu().display().to_string()).as_str(),
    );
    let out = execute(&coupled, &config(dir.path())).unwrap();
    let e = out.error.as_ref().unwrap().to_string();
    assert!(e.contains("connection f.y -> g.u carries NaN") && e.contains("t = 0.6000000000000001 s"), "{e}");
    assert_eq!(out.summary.stopped.as_ref().unwrap().instance.as_deref(), Some("f"));
}

/// A step that does not divide the run is refused naming both numbers (it ran 0 steps for
/// step 3 on 1 s, and ended at 1.2 s for step 0.6); steps within rounding of a whole count pass.
#[test]
fn a_step_that_does_not_divide_the_run_is_refused() {
    let dir = tempfile::tempdir().unwrap();
    for step in ["3", "0.6"] {
        let sys = system(dir.path(), "step", 0, 1e300, "").clone();
        let mut sys = sys;
        sys.experiment.step = step.parse().unwrap();
        let e = cosim::master::Master::new(&sys).err().unwrap_or_else(|| panic!("step {step} accepted")).to_string();
        assert!(e.contains(&format!("experiment.step = {step} s does not divide")) && e.contains("stop = 1 s"), "{e}");
    }
    let mut sys = system(dir.path(), "step", 0, 1e300, "");
    sys.experiment.stop = 0.3;
    sys.experiment.step = 0.1; // 2.9999999999999996 steps
    let out = cosim::run::run(&sys, None, false, false).unwrap();
    assert_eq!(out.recording.time().last(), Some(&0.30000000000000004));
    assert_eq!(out.summary.steps, 3);
}

#[test]
fn statistics_from_beyond_stop_is_refused_and_stats_have_no_infinities() {
    let dir = tempfile::tempdir().unwrap();
    let sys = system(dir.path(), "from", 0, 1e300, "[output]\nrecord = [\"f.y\"]\nstatistics_from = 5.0\n");
    let e = execute(&sys, &config(dir.path())).err().unwrap().to_string();
    assert!(e.contains("output.statistics_from = 5 s is after experiment.stop = 1 s") && e.contains("no samples"), "{e}");
    // No samples, and a non-finite sample: NaN figures, not inf / -inf / -0.
    let cols = vec![("x".to_string(), None)];
    let mut s = cosim::record::Statistics::new(&cols, 5.0);
    s.row(0.0, &[1.0]);
    let st = &s.finish()[0].1;
    assert!(st.min.is_nan() && st.max.is_nan() && st.rms.is_nan() && st.peak.is_nan(), "{st:?}");
    let mut s = cosim::record::Statistics::new(&cols, 0.0);
    s.row(0.0, &[2.0]);
    s.row(1.0, &[f64::NAN]);
    let st = &s.finish()[0].1;
    assert!(st.mean.is_nan() && st.peak.is_nan(), "{st:?}");
    let mut s = cosim::record::Statistics::new(&cols, 0.0);
    for v in [1.0, -3.0] {
        s.row(0.0, &[v]);
    }
    let st = &s.finish()[0].1;
    assert_eq!((st.mean, st.rms, st.rms_ac, st.min, st.max, st.peak), (-1.0, 5f64.sqrt(), 2.0, -3.0, 1.0, 3.0));
}

/// An unwritable output location fails before the first step: an FMU that errs at t = 0 is
/// never stepped (the old harness simulated first and then failed on the file).
#[test]
fn an_unwritable_output_fails_before_the_run() {
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("a-file");
    std::fs::write(&file, "").unwrap();
    let sys = system(dir.path(), "unwritable", 2, 0.0, "");
    let e = execute(&sys, &config(&file.join("out"))).err().expect("must fail").to_string();
    assert!(e.contains("a-file/out") && !e.contains("fmi2DoStep"), "{e}");
}

/// A new run replaces the previous results as a pair: the old summary does not survive beside
/// a new CSV, and a run refused before it starts leaves the old pair untouched.
#[test]
fn results_replace_the_previous_pair_whole() {
    let dir = tempfile::tempdir().unwrap();
    let (csv, summary) = (dir.path().join("pair.csv"), dir.path().join("pair-summary.toml"));
    std::fs::write(&csv, "old").unwrap();
    std::fs::write(&summary, "old").unwrap();
    let mut refused = system(dir.path(), "pair", 0, 1e300, "");
    refused.experiment.step = 0.3;
    assert!(execute(&refused, &config(dir.path())).is_err());
    assert_eq!((std::fs::read_to_string(&csv).unwrap(), std::fs::read_to_string(&summary).unwrap()), ("old".into(), "old".into()));
    let out = execute(&system(dir.path(), "pair", 2, 0.2, ""), &config(dir.path())).unwrap();
    assert_eq!(csv_rows(&out).len(), 3);
    assert!(std::fs::read_to_string(&summary).unwrap().contains("status = \"partial\""));
    no_partial_files(dir.path());
}

/// A recording that must be held in memory and cannot fit is refused with its size (a 1e9-step
/// run reserved 24 GB up front and was killed).
#[test]
fn a_recording_that_cannot_fit_in_memory_is_refused_with_its_size() {
    let dir = tempfile::tempdir().unwrap();
    let fmu = fault_fmu().display().to_string();
    let mut sys = system(
        dir.path(),
        "huge",
        0,
        1e300,
        &format!("[instances.g]\nfmu = \"{fmu}\"\n[instances.h]\nfmu = \"{fmu}\"\n[output]\nrecord = [\"f.y\", \"g.y\", \"h.y\", \"f.u\", \"g.u\", \"h.u\"]\n"),
    );
    sys.experiment.step = 1e-3;
    sys.experiment.stop = 1e6;
    let e = cosim::run::run(&sys, None, false, false).err().expect("refused").to_string();
    assert!(e.contains("1000000002 rows x 7 values needs 56.0 GB in memory"), "{e}");
}
