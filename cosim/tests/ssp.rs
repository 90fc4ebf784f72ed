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
    assert!(e.contains("signal 's' is a built-in analytic source with no FMU"), "{e}");
}
