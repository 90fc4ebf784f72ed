//! Swapping the seat for a supplier's FMU from another exporter (pythonfmu, other port names):
//! both seats on the same floor motion in one system give the same operator response.

mod common;
use common::*;
use cosim::system::System;

#[test]
fn a_supplier_seat_with_other_port_names_matches_ours() {
    let _py = python_runtime();
    let ours = project_fmu("Seat");
    let supplier = pythonfmu_at(&std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../harness/scenarios/supplier/CushionSeat.py"));
    let text = format!(
        r#"
[experiment]
stop = 6.0
step = 5e-4
[signals.floor]
kind = "sine"
amplitude = 0.01
frequency = 3.0
unit = "m"
[instances.ours]
fmu = "{ours}"
parameters = {{ configuration = 0 }}
[instances.supplier]
fmu = "{supplier}"
[[connections]]
from = "floor.y"
to = "ours.floor.z"
[[connections]]
from = "floor.dy"
to = "ours.floor.v"
[[connections]]
from = "floor.y"
to = "supplier.base_displacement"
[[connections]]
from = "floor.dy"
to = "supplier.base_velocity"
[output]
record = ["ours.operator.z", "supplier.operator_displacement", "ours.operator.a", "supplier.operator_acceleration"]
"#,
        ours = ours.display(),
        supplier = supplier.display()
    );
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("seats.toml");
    std::fs::write(&path, text).unwrap();
    let out = cosim::run::run(&System::load(&path).unwrap(), None, false, false).unwrap();
    // The supplier FMU declares no units: loading warns, it does not refuse.
    assert!(out.summary.warnings.iter().any(|w| w.contains("only one side declares a unit")), "{:?}", out.summary.warnings);
    let a = out.recording.column("ours.operator.z").unwrap();
    let b = out.recording.column("supplier.operator_displacement").unwrap();
    let peak = a.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let diff = a.iter().zip(&b).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    // Same equations, same input hold, independent integrators: agreement to 0.1% of the peak.
    assert!(diff < 1e-3 * peak, "max difference {diff} m vs peak {peak} m");
}
