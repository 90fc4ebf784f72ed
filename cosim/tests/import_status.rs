//! The importer's handling of every fmi2Status from fmi2SetReal and fmi2DoStep (harness/src/fmu/
//! instance.rs): OK and Warning pass, Discard is an outcome of a step and an error elsewhere,
//! Error and Pending are errors, Fatal is an error after which nothing is called any more.

mod common;
use common::*;
use cosim::fmu::{Fmu, Instance, StepOutcome};

const C: u32 = 2; // the parameter whose value the FMU returns as status (-DSTATUS_FROM_C)

fn fmu() -> Fmu {
    let lib = c_library("Oscillator.c", &["STATUS_FROM_C"], "StatusOscillator.so");
    let xml = std::fs::read_to_string(data("Oscillator.xml")).unwrap();
    Fmu::load(&c_fmu("StatusOscillator", &xml, &lib, "Oscillator")).unwrap()
}

fn stepping(fmu: &Fmu) -> Instance {
    let mut inst = fmu.instantiate("probe", false).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst
}

fn message<T: std::fmt::Debug>(r: cosim::error::Result<T>) -> String {
    r.expect_err("an error").to_string()
}

#[test]
fn every_status_is_handled() {
    let fmu = fmu();
    let mut inst = stepping(&fmu);
    for s in [0.0, 1.0] {
        inst.set_real(&[C], &[s]).unwrap();
        assert_eq!(inst.do_step(0.0, 1e-3).unwrap(), StepOutcome::Completed, "status {s}");
    }
    let e = message(inst.set_real(&[C], &[2.0]));
    assert!(e.contains("fmi2SetReal returned fmi2Discard"), "{e}");
    assert_eq!(inst.do_step(0.0, 1e-3).unwrap(), StepOutcome::Discarded);
    let e = message(inst.set_real(&[C], &[3.0]));
    assert!(e.contains("probe: fmi2SetReal returned fmi2Error"), "{e}");
    let e = message(inst.do_step(0.0, 1e-3));
    assert!(e.contains("fmi2DoStep returned fmi2Error"), "{e}");
    let e = message(inst.set_real(&[C], &[5.0]));
    assert!(e.contains("fmi2SetReal returned fmi2Pending"), "{e}");
    let e = message(inst.do_step(0.0, 1e-3));
    assert!(e.contains("fmi2DoStep returned fmi2Pending (asynchronous steps are not supported)"), "{e}");
    // Not fatal so far: calls still reach the FMU.
    inst.set_real(&[C], &[0.0]).unwrap();
    assert_eq!(inst.do_step(0.0, 1e-3).unwrap(), StepOutcome::Completed);
    let e = message(inst.set_real(&[C], &[4.0]));
    assert!(e.contains("fmi2SetReal returned fmi2Fatal"), "{e}");
    for e in [message(inst.do_step(0.0, 1e-3)), message(inst.set_real(&[C], &[0.0])), message(inst.get_real(&[5], &mut [0.0]))] {
        assert!(e.contains("not called: the instance returned fmi2Fatal before"), "{e}");
    }
    // A length mismatch never reaches the FMU.
    let mut ok = stepping(&fmu);
    let e = message(ok.set_real(&[C, 3], &[0.0]));
    assert!(e.contains("fmi2SetReal called with 2 value references but 1 values"), "{e}");
}
