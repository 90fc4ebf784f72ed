//! The shipped scenario files parse, name the packaged FMUs, and their overrides work.

use cosim::system::System;
use std::path::{Path, PathBuf};

fn scenarios() -> Vec<PathBuf> {
    let dir = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios");
    let mut v: Vec<PathBuf> = std::fs::read_dir(&dir).unwrap().map(|e| e.unwrap().path()).filter(|p| p.extension().is_some_and(|e| e == "toml")).collect();
    v.sort();
    v
}

#[test]
fn every_scenario_parses_and_names_packaged_fmus() {
    let all = scenarios();
    let names: Vec<String> = all.iter().map(|p| p.file_stem().unwrap().to_string_lossy().into_owned()).collect();
    for expected in ["transit", "transit-supplier-seat", "obstacle-6kmh", "obstacle-10kmh", "compaction"] {
        assert!(names.iter().any(|n| n == expected), "scenario {expected}.toml is shipped ({names:?})");
    }
    for p in &all {
        let sys = System::load(p).unwrap_or_else(|e| panic!("{e}"));
        assert!(!sys.instances.is_empty(), "{}", p.display());
        for (name, inst) in &sys.instances {
            let rel = inst.fmu.strip_prefix(p.parent().unwrap()).unwrap();
            assert!(rel.starts_with("../../target/fmu"), "{}: instance {name} uses {} (the packaged FMUs are in target/fmu)", p.display(), rel.display());
        }
        assert!(sys.experiment.step > 0.0 && sys.steps() > 0);
    }
}

#[test]
fn overrides_reach_parameters_and_signals() {
    let p = Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/transit.toml");
    let text = std::fs::read_to_string(&p).unwrap();
    let sys = System::parse_with(&text, &p, &["ride.dof=12".into(), "terrain.profile=iso-C".into(), "seat.f_ns=1.5".into()]).unwrap();
    assert_eq!(sys.instances["ride"].parameters["dof"].as_integer(), Some(12));
    assert_eq!(sys.instances["seat"].parameters["f_ns"].as_float(), Some(1.5));
    match &sys.signals["terrain"] {
        cosim::source::SignalSpec::Terrain(t) => assert_eq!(t.profile, "iso-C"),
        other => panic!("{other:?}"),
    }
    let e = System::parse_with(&text, &p, &["cab.k=1".into()]).err().unwrap().to_string();
    assert!(e.contains("no instance or signal named 'cab'"), "{e}");
}

#[test]
fn cushion_seat_scenarios_use_the_adopted_vehicle_cushion() {
    // The scenario files repeat the adopted (calibrated) cushion of fmu-ride's data; they must not drift.
    let seat = fmu_ride::analysis::SeatLinear::for_machine(fmu_ride::params::Machine::SixCyl).unwrap();
    for p in scenarios() {
        let sys = System::load(&p).unwrap();
        let Some(inst) = sys.instances.get("seat").filter(|i| i.fmu.ends_with("Seat.fmu")) else { continue };
        let get = |k: &str| inst.parameters.get(k).and_then(|v| v.as_float()).unwrap_or_else(|| panic!("{}: seat.{k} is not set", p.display()));
        assert_eq!(get("k_h"), seat.k_h, "{}: seat.k_h", p.display());
        assert_eq!(get("c_h"), seat.c_h, "{}: seat.c_h", p.display());
    }
}

/// `harness reproduce --calibrate` rewrites the scenarios' cushion with this: on the committed
/// files and values it changes nothing; with other values it changes exactly the seat's k_h and
/// c_h (and the comment's f_h, zeta_h).
#[test]
fn calibrate_rewrites_the_scenarios_cushion_and_nothing_else() {
    let cal = fmu_ride::calibration::Calibration::committed().unwrap();
    let x = |n: &str| cal.x[fmu_ride::calibration::UNKNOWNS.iter().position(|u| u.name == n).unwrap()];
    let seat = fmu_ride::analysis::SeatLinear::for_machine(fmu_ride::params::Machine::SixCyl).unwrap();
    let mut with_seat = 0;
    // The table scenarios are written whole (harness/tests/table_scenarios.rs checks them).
    for p in scenarios().into_iter().filter(|p| !reproduction::scenarios::written_whole(p)) {
        let text = std::fs::read_to_string(&p).unwrap();
        assert_eq!(reproduction::with_adopted_cushion(&text, seat.k_h, seat.c_h, x("f_h"), x("zeta_h")), text, "{}", p.display());
        let new = reproduction::with_adopted_cushion(&text, 1234.5, 67.25, 4.0, 0.3);
        if new == text {
            continue;
        }
        with_seat += 1;
        let changed: Vec<(&str, &str)> = text.lines().zip(new.lines()).filter(|(a, b)| a != b).collect();
        assert_eq!(text.lines().count(), new.lines().count());
        assert_eq!(changed.len(), 3, "{}: {changed:?}", p.display());
        assert!(new.contains("k_h = 1234.5, c_h = 67.25 }") && new.contains("f_h = 4.000 Hz, zeta_h =\n# 0.300, calibrated"), "{}", p.display());
        let sys = System::parse_with(&new, &p, &[]).unwrap();
        assert_eq!(sys.instances["seat"].parameters.get("k_h").and_then(|v| v.as_float()), Some(1234.5));
    }
    assert!(with_seat >= 4, "the cushion-seat scenarios ({with_seat})");
}
