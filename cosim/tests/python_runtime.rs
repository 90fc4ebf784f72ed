//! A pythonfmu FMU loads without --preload: the harness finds libpython itself. Its own test
//! process, so that nothing has loaded the Python runtime before.

mod common;
use common::*;
use cosim::fmu::{Fmu, StepOutcome};

#[test]
fn a_pythonfmu_fmu_loads_and_computes_without_preload() {
    let path = pythonfmu("Gain");
    let (lib, exe, _) = cosim::fmu::python::find_libpython().unwrap_or_else(|tried| panic!("no libpython found: {tried}"));
    assert!(lib.is_file() && lib.to_string_lossy().contains("libpython3"), "{} (of {exe})", lib.display());
    let fmu = Fmu::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let md = &fmu.description;
    let (k, u, y) = (md.variable("k").unwrap().value_reference, md.variable("u").unwrap().value_reference, md.variable("y").unwrap().value_reference);
    let mut inst = match fmu.instantiate("gain", false) {
        Ok(i) => i,
        Err(e) => {
            let e = e.to_string();
            assert!(e.contains("pythonfmu FMU") && e.contains("PYTHONPATH="), "the failure says which interpreter and PYTHONPATH to use: {e}");
            panic!("{e}");
        }
    };
    inst.setup_experiment(None, 0.0, Some(1.0)).unwrap();
    inst.set_real(&[k], &[3.0]).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst.set_real(&[u], &[1.5]).unwrap();
    assert_eq!(inst.do_step(0.0, 0.01).unwrap(), StepOutcome::Completed);
    let mut out = [0.0];
    inst.get_real(&[y], &mut out).unwrap();
    assert_eq!(out[0], 4.5);
}

#[test]
fn a_pythonfmu_fmu_that_cannot_import_its_packages_is_told_the_interpreter_and_pythonpath() {
    let fmu = Fmu::load(&pythonfmu("NeedsPackage")).unwrap_or_else(|e| panic!("{e}"));
    let e = fmu.instantiate("needs", false).err().expect("the import fails, so fmi2Instantiate returns NULL").to_string();
    let (_, exe, site) = cosim::fmu::python::find_libpython().unwrap_or_else(|tried| panic!("no libpython found: {tried}"));
    assert!(e.contains("fmi2Instantiate"), "{e}");
    assert!(e.contains(&format!("interpreter {exe}")), "names the interpreter {exe}: {e}");
    assert!(!site.is_empty() && e.contains(&format!("PYTHONPATH={site}")), "names the PYTHONPATH {site}: {e}");
}
