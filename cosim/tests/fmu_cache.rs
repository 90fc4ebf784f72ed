//! The importer's per-process reuse of unpacked, loaded FMUs (harness/src/fmu/cache.rs). One
//! test function: the cache is process-wide, and a scope opened by a parallel test would keep
//! this test's FMUs alive.

mod common;
use common::*;
use cosim::fmu::{Fmu, keep_loaded};
use std::path::PathBuf;

fn oscillator_fmu(name: &str, only_once: bool) -> PathBuf {
    let lib = c_library("Oscillator.c", &[], "CacheOscillator.so");
    let mut xml = std::fs::read_to_string(data("Oscillator.xml")).unwrap();
    if only_once {
        xml = xml.replace("<CoSimulation ", "<CoSimulation canBeInstantiatedOnlyOncePerProcess=\"true\" ");
    }
    c_fmu(name, &xml, &lib, "Oscillator")
}

/// Steps the oscillator 100 steps from rest under a 1 cm base step; returns the position.
fn response(fmu: &Fmu) -> f64 {
    let mut inst = fmu.instantiate("osc", false).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst.set_real(&[3], &[0.01]).unwrap();
    for k in 0..100 {
        inst.do_step(k as f64 * 1e-3, 1e-3).unwrap();
    }
    let mut x = [0.0];
    inst.get_real(&[5], &mut x).unwrap();
    x[0]
}

#[test]
fn loaded_fmus_are_shared_kept_in_scopes_and_released() {
    let path = oscillator_fmu("CacheOscillator", false);

    // Two loads while one is alive: one unpacked directory, one library; instances of both
    // compute the same.
    let a = Fmu::load(&path).unwrap();
    let b = Fmu::load(&path).unwrap();
    assert_eq!(a.unpacked_dir(), b.unpacked_dir());
    let dir = a.unpacked_dir().to_path_buf();
    let x = response(&a);
    assert!(x != 0.0);
    assert_eq!(response(&b), x);
    // An instance keeps the directory after its Fmu is gone; the last holder deletes it.
    let inst = b.instantiate("kept", false).unwrap();
    drop((a, b));
    assert!(dir.is_dir(), "an instance still uses {}", dir.display());
    drop(inst);
    assert!(!dir.exists(), "{} not deleted after the last use", dir.display());

    // No scope: loads one after another unpack again.
    let d1 = Fmu::load(&path).unwrap().unpacked_dir().to_path_buf();
    assert!(!d1.exists());

    // In a scope: loaded once for jobs that run one after another, released at its end.
    let scope = keep_loaded();
    let first = Fmu::load(&path).unwrap();
    let kept = first.unpacked_dir().to_path_buf();
    assert_eq!(response(&first), x);
    drop(first);
    assert!(kept.is_dir(), "the scope keeps {}", kept.display());
    let again = Fmu::load(&path).unwrap();
    assert_eq!(again.unpacked_dir(), kept);
    assert_eq!(response(&again), x);
    drop(again);
    // Nested scopes: released by the last one.
    let inner = keep_loaded();
    drop(scope);
    assert!(kept.is_dir());
    drop(inner);
    assert!(!kept.exists(), "{} not deleted at the end of the scope", kept.display());

    // A file rewritten in place (same path, same size, maybe the same timestamp) is another FMU.
    let held = Fmu::load(&path).unwrap();
    let original = std::fs::read(&path).unwrap();
    let xml = std::fs::read_to_string(data("Oscillator.xml")).unwrap().replace("hand-written C", "hand-written c");
    let lib = std::fs::read(c_library("Oscillator.c", &[], "CacheOscillator.so")).unwrap();
    let rewritten = zip_file("CacheOscillator.fmu", &[("modelDescription.xml", xml.as_bytes()), ("binaries/linux64/Oscillator.so", &lib)], &[]);
    assert_eq!(rewritten, path);
    assert_eq!(std::fs::metadata(&path).unwrap().len(), original.len() as u64, "same size: only the content tells them apart");
    let fresh = Fmu::load(&path).unwrap();
    assert_ne!(fresh.unpacked_dir(), held.unpacked_dir(), "a changed file must not be served from the cache");
    assert_eq!(fresh.description.generation_tool.as_deref(), Some("hand-written c (harness tests)"));
    drop((held, fresh));

    // canBeInstantiatedOnlyOncePerProcess: never shared; one live instance per load.
    let once = oscillator_fmu("CacheOscillatorOnce", true);
    let _scope = keep_loaded();
    let p = Fmu::load(&once).unwrap();
    let q = Fmu::load(&once).unwrap();
    assert_ne!(p.unpacked_dir(), q.unpacked_dir(), "an only-once FMU must get its own copy of the binary");
    let i1 = p.instantiate("one", false).unwrap();
    let e = p.instantiate("two", false).err().expect("a second live instance of one load must be refused").to_string();
    assert!(e.contains("canBeInstantiatedOnlyOncePerProcess") && e.contains("CacheOscillatorOnce.fmu"), "{e}");
    let i2 = q.instantiate("two", false).unwrap();
    drop((i1, i2));
    let pd = p.unpacked_dir().to_path_buf();
    drop(p);
    assert!(!pd.exists(), "an only-once FMU is not kept by a scope");
    assert_eq!(response(&q), x);
}
