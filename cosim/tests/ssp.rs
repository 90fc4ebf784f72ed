//! `export-ssp`: the system as an SSP 1.0 package run by a third-party master (libcosim via
//! libcosimpy) gives the harness's own result: terrain (built-in here, Terrain.fmu there) into
//! the suspension seat, Jacobi on both sides.

mod common;
use common::*;
use cosim::system::System;

#[test]
fn libcosim_runs_the_exported_package_to_the_same_result() {
    let seat = project_fmu("Seat");
    let terrain = project_fmu("Terrain");
    let text = format!(
        r#"
name = "terrain-seat"
[experiment]
stop = 5.0
step = 1e-3
algorithm = "jacobi"
[signals.terrain]
kind = "terrain"
profile = "track"
seed = 3
speed_kmh = 10.0
wheelbase = 2.9
[instances.seat]
fmu = "{}"
parameters = {{ configuration = 2, f_ns = 1.5, zeta_s = 0.3 }}
[[connections]]
from = "terrain.front.z"
to = "seat.floor.z"
[[connections]]
from = "terrain.front.v"
to = "seat.floor.v"
[output]
record = ["seat.operator.z"]
"#,
        seat.display()
    );
    let path = scratch().join("terrain-seat.toml");
    std::fs::write(&path, text).unwrap();
    let sys = System::load(&path).unwrap();
    let ours = *cosim::run::run(&sys, None, false, false).unwrap().recording.column("seat.operator.z").unwrap().last().unwrap();
    let ssp = scratch().join("terrain-seat.ssp");
    cosim::ssp::export(&sys, &terrain, &ssp).unwrap();
    let script = format!(
        r#"
from libcosimpy.CosimLogging import log_output_level, CosimLogLevel
log_output_level(CosimLogLevel.ERROR)
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
ex = CosimExecution.from_ssp_file(ssp_path="{}", step_size=1000000)
obs = CosimObserver.create_last_value()
ex.add_observer(obs)
seat = ex.slave_index_from_instance_name("seat")
refs = {{v.name.decode(): v.reference for v in ex.slave_variables(seat)}}
ex.simulate_until(target_time=5000000000)
print(repr(obs.last_real_values(seat, [refs["operator.z"]])[0]))
"#,
        ssp.display()
    );
    let o = std::process::Command::new(python()).args(["-c", &script]).output().unwrap();
    assert!(o.status.success(), "libcosimpy failed (pip install libcosimpy):\n{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let theirs: f64 = stdout.lines().last().unwrap().trim().parse().unwrap_or_else(|_| panic!("libcosim printed {stdout}"));
    assert!(ours.abs() > 1e-3, "the seat moves: {ours}");
    // Same FMUs, same algorithm: equal up to the time argument's rounding.
    assert!((theirs - ours).abs() <= 1e-12 * ours.abs(), "libcosim {theirs} vs harness {ours}");
}

#[test]
fn analytic_signals_cannot_be_exported() {
    let text = "[experiment]\nstop = 1.0\nstep = 0.01\n[signals.s]\nkind = \"sine\"\namplitude = 1.0\nfrequency = 1.0\n";
    let sys = System::parse(text, std::path::Path::new("sine.toml")).unwrap();
    let e = cosim::ssp::export(&sys, std::path::Path::new("Terrain.fmu"), &scratch().join("sine.ssp")).err().unwrap().to_string();
    assert!(e.contains("signal 's' is a built-in analytic source: give the signal FMU"), "{e}");
}

/// The compaction scenario with the rolling drum (`soil.model = 1`, set explicitly so that a change
/// of the default does not drop it; its constant ground is a Signal.fmu component in the package)
/// run by libcosim equals the harness's Jacobi run of the system file, the drum's travel and rut
/// included; the OMSimulator annotation is written only when asked for, and libcosim ignores it.
#[test]
fn libcosim_runs_the_exported_compaction_scenario_to_the_same_result() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../harness/scenarios/compaction.toml");
    let text = std::fs::read_to_string(&path).unwrap().replacen("record = [", r#"record = ["compaction.drum.x", "compaction.soil.rut_depth", "#, 1);
    let mut sys = System::parse_with(&text, &path, &["compaction.soil.model=1".to_string()]).unwrap_or_else(|e| panic!("{e}"));
    sys.experiment.stop = 0.3;
    sys.experiment.algorithm = cosim::system::Algorithm::Jacobi;
    sys.output.statistics_from = None;
    sys.output.evaluate.clear();
    let ours = cosim::run::run(&sys, None, false, false).unwrap().recording;
    let ours_z = *ours.column("compaction.drum.z").unwrap().last().unwrap();
    let ours_a = *ours.column("seat.operator.a").unwrap().last().unwrap();
    let ours_x = *ours.column("compaction.drum.x").unwrap().last().unwrap();
    let ours_rut = *ours.column("compaction.soil.rut_depth").unwrap().last().unwrap();
    // The drum rolls at the data file's 3 km/h: 0.25 m in 0.3 s, leaving a rut behind its patch.
    assert!((ours_x - 0.3 / 3.6 * 3.0).abs() < 1e-9, "drum.x {ours_x}");
    assert!(ours_rut > 1e-3, "rut depth {ours_rut}");
    let mut options = cosim::ssp::Options { terrain_fmu: project_fmu("Terrain"), signal_fmu: Some(project_fmu("Signal")), annotate_omsimulator: false };
    let plain = scratch().join("compaction-plain.ssp");
    cosim::ssp::export_with(&sys, &options, &plain).unwrap_or_else(|e| panic!("{e}"));
    options.annotate_omsimulator = true;
    let ssp = scratch().join("compaction-oms.ssp");
    cosim::ssp::export_with(&sys, &options, &ssp).unwrap_or_else(|e| panic!("{e}"));
    let ssd = |p: &std::path::Path| {
        let mut z = zip::ZipArchive::new(std::fs::File::open(p).unwrap()).unwrap();
        std::io::read_to_string(z.by_name("SystemStructure.ssd").unwrap()).unwrap()
    };
    assert!(!ssd(&plain).contains("org.openmodelica"), "standard only by default");
    let annotated = ssd(&ssp);
    assert!(annotated.contains(r#"<ssc:Annotation type="org.openmodelica">"#) && annotated.contains(r#"<oms:FixedStepMaster description="oms-ma" stepSize="0.0001""#), "{annotated}");
    let script = format!(
        r#"
from libcosimpy.CosimLogging import log_output_level, CosimLogLevel
log_output_level(CosimLogLevel.ERROR)
from libcosimpy.CosimExecution import CosimExecution
from libcosimpy.CosimObserver import CosimObserver
ex = CosimExecution.from_ssp_file(ssp_path="{}", step_size=100000)
obs = CosimObserver.create_last_value()
ex.add_observer(obs)
c = ex.slave_index_from_instance_name("compaction")
s = ex.slave_index_from_instance_name("seat")
rc = {{v.name.decode(): v.reference for v in ex.slave_variables(c)}}
rs = {{v.name.decode(): v.reference for v in ex.slave_variables(s)}}
ex.simulate_until(target_time=300000000)
print(repr(obs.last_real_values(c, [rc["drum.x"]])[0]))
print(repr(obs.last_real_values(c, [rc["soil.rut_depth"]])[0]))
print(repr(obs.last_real_values(c, [rc["drum.z"]])[0]))
print(repr(obs.last_real_values(s, [rs["operator.a"]])[0]))
"#,
        ssp.display()
    );
    let o = std::process::Command::new(python()).args(["-c", &script]).output().unwrap();
    assert!(o.status.success(), "libcosimpy failed (pip install libcosimpy):\n{}", String::from_utf8_lossy(&o.stderr));
    let stdout = String::from_utf8_lossy(&o.stdout);
    let lines: Vec<f64> = stdout.lines().rev().take(4).map(|l| l.trim().parse().unwrap_or_else(|_| panic!("libcosim printed {stdout}"))).collect();
    let (theirs_a, theirs_z, theirs_rut, theirs_x) = (lines[0], lines[1], lines[2], lines[3]);
    println!("rolling drum, libcosim vs harness: drum.z {:.1e}, operator.a {:.1e}, rut {:.1e}, drum.x {:.1e} (relative)", (theirs_z / ours_z - 1.0).abs(), (theirs_a / ours_a - 1.0).abs(), (theirs_rut / ours_rut - 1.0).abs(), (theirs_x / ours_x - 1.0).abs());
    assert!((theirs_x - ours_x).abs() <= 1e-12 * ours_x, "drum.x: libcosim {theirs_x} vs harness {ours_x}");
    // Measured 9.8e-10, and 1.3e-9 after the session-7 recalibration moved the vehicle: the same
    // unexplained 1e-9..1e-7 gap as operator.a (rounding in libcosim's own stepping, not a model
    // difference: drum.x agrees to 2e-16).
    assert!((theirs_rut - ours_rut).abs() <= 1e-8 * ours_rut, "soil.rut_depth: libcosim {theirs_rut} vs harness {ours_rut}");
    assert!(ours_z.abs() > 1e-5 && ours_a.abs() > 1e-3, "the drum and the operator move: {ours_z} {ours_a}");
    // Measured 9e-11 of drum.z and 7e-9 of operator.a on the stationary soil, 4.3e-8 of
    // operator.a with the rolling drum; after the session-7 recalibration 2.1e-9 (drum.z) and
    // 8.7e-8 (operator.a). The terrain-seat package above agrees to 1e-12; the cause of the larger
    // difference here is not established, so the bounds are an order above what was measured.
    assert!((theirs_z - ours_z).abs() <= 1e-8 * ours_z.abs(), "drum.z: libcosim {theirs_z} vs harness {ours_z}");
    assert!((theirs_a - ours_a).abs() <= 1e-6 * ours_a.abs(), "operator.a: libcosim {theirs_a} vs harness {ours_a}");
}
