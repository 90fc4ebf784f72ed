//! The compaction FMU coupled through the harness to a separate frame FMU (the hand-written C
//! oscillator as the sprung frame m_1 - m_d on the drum mounts k_d, c_d) against the compaction
//! FMU's stand-alone mode, which holds the same frame inside. The only difference is the
//! coupling: the mount force is held over each communication step (the compaction FMU does not
//! interpolate inputs), an error of first order in the step.

mod common;
use common::*;
use cosim::system::System;

fn start(md: &cosim::fmu::ModelDescription, name: &str) -> f64 {
    md.variable(name).and_then(|v| v.start.as_deref()).and_then(|s| s.parse().ok()).unwrap_or_else(|| panic!("start value of {name}"))
}

fn run(text: &str, name: &str) -> cosim::run::Outcome {
    let path = scratch().join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    cosim::run::run(&System::load(&path).unwrap(), None, false, false).unwrap_or_else(|e| panic!("{e}"))
}

#[test]
fn coupled_drum_matches_the_stand_alone_compaction_fmu() {
    let comp = project_fmu("Compaction");
    let md = cosim::fmu::Fmu::load(&comp).unwrap().description;
    // The frame of the stand-alone mode, from the FMU's own start values (Tables 4-1, 4-6).
    let (m1, md_, kd, cd) = (start(&md, "m_1"), start(&md, "m_d"), start(&md, "k_d"), start(&md, "c_d"));
    let lib = c_library("Oscillator.c", &[], "Oscillator.so");
    let osc = c_fmu("Oscillator", &std::fs::read_to_string(data("Oscillator.xml")).unwrap(), &lib, "Oscillator");
    let common = |mode: i32| format!("fmu = \"{}\"\nparameters = {{ mode = {mode}, eps = 0.72, \"drum.ground_following\" = false }}\n", comp.display());
    let record = "[output]\nrecord = [\"comp.drum.z\", \"comp.soil.force\"]\nstatistics_from = 1.0\n";
    let alone = run(&format!("[experiment]\nstop = 2.0\nstep = 1e-4\n[instances.comp]\n{}{record}", common(0)), "comp-alone");
    let reference = alone.summary.variables.clone();
    let mut deviations = Vec::new();
    for h in [4e-4, 2e-4, 1e-4] {
        let text = format!(
            "[experiment]\nstop = 2.0\nstep = {h}\norder = [\"comp\", \"frame\"]\n[instances.comp]\n{}[instances.frame]\nfmu = \"{}\"\nparameters = {{ m = {}, k = {kd}, c = {cd} }}\n\
             [[connections]]\nfrom = \"comp.drum.z\"\nto = \"frame.base.z\"\n[[connections]]\nfrom = \"comp.drum.v\"\nto = \"frame.base.v\"\n\
             [[connections]]\nfrom = \"frame.base.force\"\nto = \"comp.mount.force\"\n{record}",
            common(1),
            osc.display(),
            m1 - md_
        );
        let coupled = run(&text, &format!("comp-coupled-{h}"));
        let rel = |name: &str, f: fn(&cosim::record::Stats) -> f64| f(&coupled.summary.variables[name]) / f(&reference[name]) - 1.0;
        let d = [rel("comp.drum.z", |s| s.rms_ac), rel("comp.drum.z", |s| s.peak), rel("comp.soil.force", |s| s.rms_ac), rel("comp.soil.force", |s| s.peak)];
        deviations.push(d.iter().fold(0.0_f64, |m, x| m.max(x.abs())));
    }
    // Within 0.1% at the scenario's step of 1e-4 s, and first order: halving the step halves it.
    assert!(deviations[2] < 1e-3, "deviation at h = 1e-4 s: {deviations:?}");
    for w in deviations.windows(2) {
        let ratio = w[0] / w[1];
        assert!((1.5..2.6).contains(&ratio), "deviation ratio {ratio} per halved step ({deviations:?})");
    }
}
