//! Every shipped scenario (harness/scenarios/*.toml) exports to SSP 1.0, and the package, read
//! back, runs to the scenario's own result bit for bit: built-in terrain and analytic sources
//! become Terrain.fmu and Signal.fmu components, which step after their consumers as built-in
//! sources are read at the step's start. Each runs for at most [`STOP`].

mod common;
use common::*;
use cosim::system::System;
use std::path::{Path, PathBuf};

fn scenarios() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("../harness/scenarios");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|e| e == "toml")).collect();
    v.sort();
    v
}

/// A scenario's FMU that the build does not package (a supplier's seat) is built from its
/// source beside the scenarios, as harness/README.md says.
fn provide(fmu: &Path) -> PathBuf {
    if fmu.is_file() {
        return fmu.to_path_buf();
    }
    let stem = fmu.file_stem().unwrap().to_string_lossy();
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join(format!("../harness/scenarios/supplier/{stem}.py"));
    assert!(script.is_file(), "{} is neither packaged by `cargo xtask fmu` nor built from harness/scenarios/supplier", fmu.display());
    pythonfmu_at(&script)
}

/// Largest |ours - theirs| over the column's peak, per recorded column; fails on a missing
/// column or a recording where nothing moves.
fn deviations(name: &str, ours: &cosim::record::Recording, theirs: &cosim::record::Recording) -> Vec<(String, f64)> {
    assert_eq!(ours.time(), theirs.time(), "{name}");
    let mut out = Vec::new();
    for (column, _) in &ours.columns {
        let (x, y) = (ours.column(column).unwrap(), theirs.column(column).unwrap_or_else(|| panic!("{name}: the package records no {column}")));
        let peak = x.iter().fold(0.0f64, |m, v| m.max(v.abs()));
        let worst = x.iter().zip(&y).fold(0.0f64, |m, (p, q)| m.max((p - q).abs()));
        out.push((column.clone(), if peak > 0.0 { worst / peak } else { worst }));
    }
    assert!(ours.columns.iter().any(|(c, _)| ours.column(c).unwrap().iter().any(|v| *v != 0.0)), "{name}: nothing recorded moves: the comparison would prove nothing");
    out
}

/// Long enough for every scenario's events: the obstacles (10 s) and the compaction start (14 s)
/// run whole, compaction-passes.toml its first reversal (t = 12 s: table breakpoint, pass counter)
/// and two passes. An ordering defect shows from the first steps (it was 14% of a peak); running
/// compaction-passes.toml's whole 120 s cost 2.4 M coupled steps with every step recorded.
const STOP: f64 = 24.0;

/// Runs each shipped scenario, up to [`STOP`], and its exported package, with or without input
/// extrapolation; returns the deviations per scenario.
fn compare_all(extrapolate: bool) -> Vec<(String, Vec<(String, f64)>)> {
    let _py = python_runtime();
    let options = cosim::ssp::Options { terrain_fmu: project_fmu("Terrain"), signal_fmu: Some(project_fmu("Signal")), annotate_omsimulator: false };
    let all = scenarios();
    assert!(all.len() >= 5, "{all:?}");
    all.iter()
        .map(|path| {
            let name = path.file_stem().unwrap().to_string_lossy().into_owned();
            let mut sys = System::load(path).unwrap_or_else(|e| panic!("{name}: {e}"));
            for spec in sys.instances.values_mut() {
                spec.fmu = provide(&spec.fmu);
            }
            sys.output.statistics_from = None;
            sys.output.evaluate.clear();
            // SSP has no recording interval: every step on both sides.
            sys.output.every = None;
            sys.experiment.stop = sys.experiment.stop.min(STOP);
            sys.experiment.extrapolate_inputs = extrapolate;
            let ours = cosim::run::run(&sys, None, false, false).unwrap_or_else(|e| panic!("{name}: {e}")).recording;
            let ssp = scratch().join(format!("scenario-{name}.ssp"));
            cosim::ssp::export_with(&sys, &options, &ssp).unwrap_or_else(|e| panic!("{name}: export: {e}"));
            // The package's FMUs stay unpacked while `package` lives.
            let package = cosim::ssp_import::load(&ssp, &[], Some(sys.experiment.step)).unwrap_or_else(|e| panic!("{name}: import: {e}"));
            let mut imported = package.system.clone();
            imported.experiment.extrapolate_inputs = extrapolate;
            let theirs = cosim::run::run(&imported, None, false, false).unwrap_or_else(|e| panic!("{name}: package run: {e}")).recording;
            let d = deviations(&name, &ours, &theirs);
            (name, d)
        })
        .collect()
}

/// As shipped (input extrapolation on; without it the deviation was 0 too, in all 38 columns of
/// the 5 scenarios shipped when it was measured). Before FMUs without inputs stepped last, the package's Terrain.fmu
/// stepped first and its consumers saw the profile one step ahead: 14% of the body
/// acceleration's peak at the plank, 3.4% in transit.
#[test]
fn every_shipped_scenario_runs_from_its_exported_package_to_the_last_digit() {
    for (name, columns) in compare_all(true) {
        for (column, d) in columns {
            assert!(d == 0.0, "{name}: {column} deviates by {d:e} of its peak");
        }
    }
}
