//! `harness run X.ssp`: our export read back runs to the system file's result bit for bit, and
//! packages written as other tools write them (inline parameter values, FMUs in nested folders,
//! system-level bindings, units, an .ssm mapping) run to the equivalent system file's result; every
//! unsupported construct is refused by name.

mod common;
use common::*;
use cosim::system::System;
use std::path::{Path, PathBuf};

fn run(sys: &System) -> cosim::record::Recording {
    cosim::run::run(sys, None, false, false).unwrap_or_else(|e| panic!("{e}")).recording
}

/// Every column of `a` is in `b` with the same bits.
fn assert_same(a: &cosim::record::Recording, b: &cosim::record::Recording) {
    assert_eq!(a.time(), b.time());
    assert!(!a.columns.is_empty());
    for (name, _) in &a.columns {
        let (x, y) = (a.column(name).unwrap(), b.column(name).unwrap_or_else(|| panic!("the import records no {name}")));
        let moved = x.iter().any(|v| *v != x[0]);
        assert!(moved, "{name} is constant: the comparison would prove nothing");
        let diff = x.iter().zip(&y).position(|(p, q)| p.to_bits() != q.to_bits());
        assert!(diff.is_none(), "{name} differs at row {}: {} vs {}", diff.unwrap(), x[diff.unwrap()], y[diff.unwrap()]);
    }
}

#[test]
fn the_exported_compaction_scenario_runs_from_its_package_to_the_last_digit() {
    project_fmu("Ride");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../harness/scenarios/compaction.toml");
    let mut sys = System::load(&path).unwrap_or_else(|e| panic!("{e}"));
    sys.experiment.stop = 0.3;
    sys.output.statistics_from = None;
    sys.output.evaluate.clear();
    // SSP has no recording interval: record every step on both sides.
    sys.output.every = None;
    let ours = run(&sys);
    let ssp = scratch().join("compaction.ssp");
    let options = cosim::ssp::Options { terrain_fmu: project_fmu("Terrain"), signal_fmu: Some(project_fmu("Signal")), annotate_omsimulator: false };
    cosim::ssp::export_with(&sys, &options, &ssp).unwrap_or_else(|e| panic!("{e}"));
    // SSP 1.0 carries no step: give it as `harness run X.ssp --step` does.
    let package = cosim::ssp_import::load(&ssp, &[], Some(sys.experiment.step)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(package.system.instances.len(), 4, "compaction, ground (Signal.fmu), ride, seat");
    assert_eq!((package.system.experiment.start, package.system.experiment.stop), (0.0, 0.3));
    assert_same(&ours, &run(&package.system));

    // --set reaches an imported parameter as it does a system file's.
    let soft = cosim::ssp_import::load(&ssp, &["compaction.eps=0.87".into()], Some(sys.experiment.step)).unwrap();
    assert_eq!(soft.system.instances["compaction"].parameters["eps"].as_float(), Some(0.87));
    // Without --step: the smallest DefaultExperiment stepSize of the package's FMUs.
    let default = cosim::ssp_import::load(&ssp, &[], None).unwrap();
    assert!(default.system.experiment.step > 0.0);
}

const SEAT_TOML: &str = r#"
[experiment]
stop = 2.0
step = 1e-3
[instances.floor]
fmu = "SIGNAL"
parameters = { kind = 1, amplitude = 0.01, frequency = 2.0 }
[instances.vel]
fmu = "SIGNAL"
parameters = { kind = 1, amplitude = 0.12566370614359174, frequency = 2.0, phase = 1.5707963267948966 }
[instances.seat]
fmu = "SEAT"
parameters = { configuration = 2, f_ns = 1.5, zeta_s = 0.3 }
[[connections]]
from = "floor.y"
to = "seat.floor.z"
[[connections]]
from = "vel.y"
to = "seat.floor.v"
gain = 0.5
[output]
record = ["seat.operator.z"]
"#;

fn seat_toml() -> System {
    let text = SEAT_TOML.replace("SIGNAL", &project_fmu("Signal").display().to_string()).replace("SEAT", &project_fmu("Seat").display().to_string());
    System::parse(&text, &scratch().join("seat-by-hand.toml")).unwrap_or_else(|e| panic!("{e}"))
}

fn package(name: &str, ssd: &str, extra: &[(&str, &str)]) -> PathBuf {
    let seat = std::fs::read(project_fmu("Seat")).unwrap();
    let signal = std::fs::read(project_fmu("Signal")).unwrap();
    let mut files: Vec<(&str, &[u8])> = vec![("SystemStructure.ssd", ssd.as_bytes()), ("resources/fmus/seat/Seat.fmu", &seat), ("resources/sources/Signal.fmu", &signal)];
    for (n, t) in extra {
        files.push((n, t.as_bytes()));
    }
    zip_file(name, &files, &[])
}

/// The seat system as another tool writes it: FMUs in nested folders, the seat's parameters
/// inline (f_ns in mHz, converted by the package's units), the sources' at the system level, the
/// velocity's gain as ssc:LinearTransformation, the connector units of one dimension.
const INLINE_SSD: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssd:SystemStructureDescription xmlns:ssd="http://ssp-standard.org/SSP1/SystemStructureDescription" xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="by-hand">
  <ssd:System name="Root">
    <ssd:Elements>
      <ssd:Component name="seat" type="application/x-fmu-sharedlibrary" source="resources/fmus/seat/Seat.fmu">
        <ssd:Connectors>
          <ssd:Connector name="floor.z" kind="input"><ssc:Real unit="m"/></ssd:Connector>
          <ssd:Connector name="floor.v" kind="input"><ssc:Real/></ssd:Connector>
          <ssd:Connector name="operator.z" kind="output"><ssc:Real unit="m"/></ssd:Connector>
        </ssd:Connectors>
        <ssd:ParameterBindings>
          <ssd:ParameterBinding>
            <ssd:ParameterValues>
              <ssv:ParameterSet version="1.0" name="seat">
                <ssv:Parameters>
                  <ssv:Parameter name="configuration"><ssv:Integer value="2"/></ssv:Parameter>
                  <ssv:Parameter name="f_ns"><ssv:Real value="1500" unit="mHz"/></ssv:Parameter>
                  <ssv:Parameter name="zeta_s"><ssv:Real value="0.3"/></ssv:Parameter>
                </ssv:Parameters>
              </ssv:ParameterSet>
            </ssd:ParameterValues>
          </ssd:ParameterBinding>
        </ssd:ParameterBindings>
        <ssd:ElementGeometry x1="0" y1="0" x2="10" y2="10"/>
      </ssd:Component>
      <ssd:Component name="floor" source="resources/sources/Signal.fmu">
        <ssd:Connectors><ssd:Connector name="y" kind="output"><ssc:Real unit="m"/></ssd:Connector></ssd:Connectors>
      </ssd:Component>
      <ssd:Component name="vel" source="resources/sources/Signal.fmu">
        <ssd:Connectors><ssd:Connector name="y" kind="output"><ssc:Real/></ssd:Connector></ssd:Connectors>
      </ssd:Component>
    </ssd:Elements>
    <ssd:Connections>
      <ssd:Connection startElement="floor" startConnector="y" endElement="seat" endConnector="floor.z"/>
      <ssd:Connection startElement="vel" startConnector="y" endElement="seat" endConnector="floor.v">
        <ssc:LinearTransformation factor="0.5"/>
      </ssd:Connection>
    </ssd:Connections>
    <ssd:ParameterBindings>
      <ssd:ParameterBinding source="resources/sources.ssv"/>
    </ssd:ParameterBindings>
  </ssd:System>
  <ssd:Units>
    <ssc:Unit name="Hz"><ssc:BaseUnit s="-1"/></ssc:Unit>
    <ssc:Unit name="mHz"><ssc:BaseUnit s="-1" factor="0.001"/></ssc:Unit>
    <ssc:Unit name="m"><ssc:BaseUnit m="1"/></ssc:Unit>
    <ssc:Unit name="mm"><ssc:BaseUnit m="1" factor="0.001"/></ssc:Unit>
  </ssd:Units>
  <ssd:DefaultExperiment startTime="0" stopTime="2"/>
</ssd:SystemStructureDescription>
"#;

/// The sources' parameters, at the system level (`component.variable`, SSP's dot notation).
const SOURCES_SSV: &str = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssv:ParameterSet xmlns:ssv="http://ssp-standard.org/SSP1/SystemStructureParameterValues" version="1.0" name="sources">
  <ssv:Parameters>
    <ssv:Parameter name="floor.kind"><ssv:Integer value="1"/></ssv:Parameter>
    <ssv:Parameter name="floor.amplitude"><ssv:Real value="0.01"/></ssv:Parameter>
    <ssv:Parameter name="floor.frequency"><ssv:Real value="2.0"/></ssv:Parameter>
    <ssv:Parameter name="vel.kind"><ssv:Integer value="1"/></ssv:Parameter>
    <ssv:Parameter name="vel.amplitude"><ssv:Real value="0.12566370614359174"/></ssv:Parameter>
    <ssv:Parameter name="vel.frequency"><ssv:Real value="2.0"/></ssv:Parameter>
    <ssv:Parameter name="vel.phase"><ssv:Real value="1.5707963267948966"/></ssv:Parameter>
  </ssv:Parameters>
</ssv:ParameterSet>
"#;

#[test]
fn a_package_with_inline_values_nested_resources_and_units_runs_as_its_system_file() {
    let ssp = package("inline.ssp", INLINE_SSD, &[("resources/sources.ssv", SOURCES_SSV)]);
    let p = cosim::ssp_import::load(&ssp, &[], Some(1e-3)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(p.system.instances["seat"].parameters["f_ns"].as_float(), Some(1500.0 * 0.001), "mHz converted to the FMU's Hz");
    assert_same(&run(&seat_toml()), &run(&p.system));

    // A connector-unit factor scales the connection: the floor's output in mm into the seat's m.
    let ssd = INLINE_SSD.replace(r#"<ssd:Connector name="y" kind="output"><ssc:Real unit="m"/>"#, r#"<ssd:Connector name="y" kind="output"><ssc:Real unit="mm"/>"#);
    let ssp = package("inline-mm.ssp", &ssd, &[("resources/sources.ssv", SOURCES_SSV)]);
    let p = cosim::ssp_import::load(&ssp, &[], Some(1e-3)).unwrap();
    let gain = p.system.connections.iter().find(|c| c.to == "seat.floor.z").unwrap().gain;
    assert_eq!(gain, Some(0.001));
}

#[test]
fn an_ssm_parameter_mapping_renames_and_transforms() {
    // The seat's set names the frequency "fn" in mHz as another tool's variable; the mapping
    // renames it to f_ns with a factor 1e-3.
    let ssd = INLINE_SSD.replace(
        r#"<ssv:Parameter name="f_ns"><ssv:Real value="1500" unit="mHz"/></ssv:Parameter>"#,
        r#"<ssv:Parameter name="fn"><ssv:Real value="1500"/></ssv:Parameter>"#,
    );
    let ssd = ssd.replace("</ssd:ParameterValues>", r#"</ssd:ParameterValues><ssd:ParameterMapping source="resources/seat.ssm"/>"#);
    let ssm = r#"<?xml version="1.0" encoding="UTF-8"?>
<ssm:ParameterMapping xmlns:ssm="http://ssp-standard.org/SSP1/SystemStructureParameterMapping" xmlns:ssc="http://ssp-standard.org/SSP1/SystemStructureCommon" version="1.0">
  <ssm:MappingEntry source="fn" target="f_ns"><ssc:LinearTransformation factor="0.001" offset="0"/></ssm:MappingEntry>
</ssm:ParameterMapping>"#;
    let ssp = package("mapped.ssp", &ssd, &[("resources/sources.ssv", SOURCES_SSV), ("resources/seat.ssm", ssm)]);
    let p = cosim::ssp_import::load(&ssp, &[], Some(1e-3)).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!(p.system.instances["seat"].parameters["f_ns"].as_float(), Some(1500.0 * 0.001));
    assert_same(&run(&seat_toml()), &run(&p.system));
}

#[test]
fn unsupported_constructs_are_refused_by_name() {
    let base = INLINE_SSD.to_string();
    let cases: Vec<(String, &str)> = vec![
        (base.replace(r#"version="1.0" name="by-hand""#, r#"version="2.0" name="by-hand""#), "version Some(\"2.0\") is not supported"),
        (base.replace("<ssd:Elements>", r#"<ssd:Elements><ssd:System name="inner"/>"#), "the nested ssd:System 'inner' is not supported"),
        (base.replace(r#"name="vel" source"#, r#"name="vel" type="application/x-ssp-package" source"#), "type 'application/x-ssp-package' is not supported"),
        (base.replace(r#"name="vel" source"#, r#"name="vel" implementation="ModelExchange" source"#), "implementation=\"ModelExchange\" is not supported"),
        (base.replace(r#"startElement="floor" "#, ""), "connections to the system's own connectors are not supported"),
        (base.replace(r#"factor="0.5""#, r#"factor="0.5" offset="0.1""#), "offset = 0.1 is not supported"),
        (base.replace(r#"<ssc:LinearTransformation factor="0.5"/>"#, r#"<ssc:MapTransformation/>"#), "ssc:MapTransformation is not supported"),
        (base.replace("</ssd:System>", "<ssd:SignalDictionaries/></ssd:System>"), "ssd:SignalDictionaries are not supported"),
        (base.replace(r#"<ssv:Integer value="2"/>"#, r#"<ssv:Enumeration value="two"/>"#), "parameter 'configuration' is ssv:Enumeration, which is not supported"),
        (base.replace(r#"<ssd:ParameterBinding source="resources/sources.ssv"/>"#, r#"<ssd:ParameterBinding source="resources/sources.ssv" sourceBase="component"/>"#), "sourceBase=\"component\""),
        (base.replace(r#"unit="mHz""#, r#"unit="rpm""#), "the package defines no ssc:Unit for both"),
        (base.replace("resources/fmus/seat/Seat.fmu", "resources/Seat.fmu"), "source 'resources/Seat.fmu' is not in the package"),
    ];
    for (i, (ssd, expected)) in cases.iter().enumerate() {
        let ssp = package(&format!("refused-{i}.ssp"), ssd, &[("resources/sources.ssv", SOURCES_SSV)]);
        let e = cosim::ssp_import::load(&ssp, &[], Some(1e-3)).err().unwrap_or_else(|| panic!("case {i} ({expected}) was accepted")).to_string();
        assert!(e.contains(expected), "case {i}: expected '{expected}' in: {e}");
        assert!(e.contains(&format!("refused-{i}.ssp")), "the message names the package: {e}");
    }
}
