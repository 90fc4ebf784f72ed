//! FMU import through the FMI 2.0 C API: FMUs from two exporters (pythonfmu and a hand-written
//! C FMU), the logger, the resource URI, and the refusals of bad archives and descriptions.

mod common;
use common::*;
use cosim::fmu::{Fmu, StepOutcome};

fn oscillator(defines: &[&str], tag: &str) -> std::path::PathBuf {
    let lib = c_library("Oscillator.c", defines, &format!("Oscillator{tag}.so"));
    let xml = std::fs::read_to_string(data("Oscillator.xml")).unwrap();
    c_fmu(&format!("Oscillator{tag}"), &xml, &lib, "Oscillator")
}

#[test]
fn pythonfmu_fmu_loads_with_a_warning_and_computes() {
    let _py = python_runtime();
    let path = pythonfmu("Gain");
    let fmu = Fmu::load(&path).unwrap();
    assert!(fmu.description.warnings.iter().any(|w| w.contains("no <InitialUnknowns>")), "{:?}", fmu.description.warnings);
    let md = &fmu.description;
    let (k, u, y) = (md.variable("k").unwrap().value_reference, md.variable("u").unwrap().value_reference, md.variable("y").unwrap().value_reference);
    let mut inst = fmu.instantiate("gain", false).unwrap();
    inst.setup_experiment(None, 0.0, Some(1.0)).unwrap();
    inst.set_real(&[k], &[3.0]).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    inst.set_real(&[u], &[1.5]).unwrap();
    assert_eq!(inst.do_step(0.0, 0.01).unwrap(), StepOutcome::Completed);
    let mut out = [0.0];
    inst.get_real(&[y], &mut out).unwrap();
    assert_eq!(out[0], 4.5);
    inst.terminate().unwrap();
}

#[test]
fn c_fmu_step_response_matches_the_closed_form() {
    let fmu = Fmu::load(&oscillator(&[], "")).unwrap();
    assert!(fmu.description.warnings.is_empty(), "{:?}", fmu.description.warnings);
    // The unit comes from the declaredType.
    assert_eq!(fmu.description.variable("base.z").unwrap().unit.as_deref(), Some("m"));
    let mut inst = fmu.instantiate("osc", false).unwrap();
    inst.setup_experiment(None, 0.0, None).unwrap();
    inst.enter_initialization_mode().unwrap();
    inst.exit_initialization_mode().unwrap();
    let (u0, h) = (0.01, 1e-3);
    inst.set_real(&[3], &[u0]).unwrap();
    let mut t = 0.0;
    for _ in 0..1000 {
        inst.do_step(t, h).unwrap();
        t += h;
    }
    let mut x = [0.0];
    inst.get_real(&[5], &mut x).unwrap();
    // m x'' + c x' + k (x - u0) = 0 from rest: omega = 10 rad/s, zeta = c / (2 m omega) = 0.1.
    let (w, z) = (10.0_f64, 0.1_f64);
    let wd = w * (1.0 - z * z).sqrt();
    let exact = u0 * (1.0 - (-z * w * t).exp() * ((wd * t).cos() + z * w / wd * (wd * t).sin()));
    assert!((x[0] - exact).abs() < 1e-9, "x = {} vs closed form {exact}", x[0]);
}

#[test]
fn logger_carries_instance_category_and_a_file_uri() {
    let fmu = Fmu::load(&oscillator(&[], "")).unwrap();
    let inst = fmu.instantiate("osc_log", false).unwrap();
    let log = inst.recent_log();
    let line = log.iter().find(|l| l.contains("instantiated")).expect("the FMU logs at instantiation");
    let prefix = "[osc_log] OK logAll: instantiated with resources at file:///";
    assert!(line.starts_with(prefix), "{line}");
    let dir = &line[prefix.len() - 1..];
    assert!(std::path::Path::new(dir).is_dir(), "resource directory {dir} exists");
    assert!(dir.ends_with("/resources"));
}

#[test]
fn an_error_status_names_the_instance_function_and_the_fmu_message() {
    let fmu = Fmu::load(&oscillator(&[], "")).unwrap();
    let mut inst = fmu.instantiate("osc_bad", false).unwrap();
    inst.set_real(&[0], &[0.0]).unwrap();
    inst.enter_initialization_mode().unwrap();
    let e = inst.exit_initialization_mode().unwrap_err().to_string();
    assert!(e.contains("osc_bad") && e.contains("fmi2ExitInitializationMode returned fmi2Error") && e.contains("m = 0 must be > 0"), "{e}");
}

#[test]
fn a_missing_function_is_named() {
    let e = Fmu::load(&oscillator(&["OMIT_DOSTEP"], "NoStep")).err().expect("must fail").to_string();
    assert!(e.contains("fmi2DoStep") && e.contains("binaries/linux64/Oscillator.so"), "{e}");
}

const XML_TAIL: &str = r#"<ModelVariables/><ModelStructure/></fmiModelDescription>"#;

fn load_xml(name: &str, xml: &str) -> String {
    let p = zip_file(&format!("{name}.fmu"), &[("modelDescription.xml", xml.as_bytes())], &[]);
    Fmu::load(&p).err().expect("must be refused").to_string()
}

#[test]
fn other_fmi_versions_and_model_exchange_are_refused_by_name() {
    let e = load_xml("fmi1", r#"<fmiModelDescription fmiVersion="1.0" modelName="a" modelIdentifier="a" guid="g"><ModelVariables/></fmiModelDescription>"#);
    assert!(e.contains("fmi1.fmu/modelDescription.xml") && e.contains("FMI 1.0 is not supported"), "{e}");
    let e = load_xml(
        "fmi3",
        &format!(r#"<fmiModelDescription fmiVersion="3.0" modelName="a" instantiationToken="g"><CoSimulation modelIdentifier="a"/>{XML_TAIL}"#),
    );
    assert!(e.contains("fmi3.fmu/modelDescription.xml") && e.contains("FMI 3.0 is not supported"), "{e}");
    let e = load_xml("me", &format!(r#"<fmiModelDescription fmiVersion="2.0" modelName="a" guid="g"><ModelExchange modelIdentifier="a"/>{XML_TAIL}"#));
    assert!(e.contains("me.fmu/modelDescription.xml") && e.contains("Model Exchange FMU only"), "{e}");
}

#[test]
fn malformed_descriptions_are_refused_with_the_problem() {
    let e = load_xml("unclosed", r#"<fmiModelDescription fmiVersion="2.0" modelName="a" guid="g"><CoSimulation modelIdentifier="a"/><ModelVariables>"#);
    assert!(e.contains("unclosed.fmu/modelDescription.xml") && e.contains("ends inside <ModelVariables>"), "{e}");
    let e = load_xml(
        "mismatch",
        r#"<fmiModelDescription fmiVersion="2.0" modelName="a" guid="g"><CoSimulation modelIdentifier="a"></ModelVariables></fmiModelDescription>"#,
    );
    assert!(e.contains("malformed XML"), "{e}");
    let e = load_xml(
        "novr",
        r#"<fmiModelDescription fmiVersion="2.0" modelName="a" guid="g"><CoSimulation modelIdentifier="a"/><ModelVariables><ScalarVariable name="x"><Real/></ScalarVariable></ModelVariables><ModelStructure/></fmiModelDescription>"#,
    );
    assert!(e.contains("variable 'x' has no valueReference"), "{e}");
    let e = load_xml("nobinary", &format!(r#"<fmiModelDescription fmiVersion="2.0" modelName="a" guid="g"><CoSimulation modelIdentifier="a"/>{XML_TAIL}"#));
    assert!(e.contains("binaries/linux64/<modelIdentifier>.so is missing"), "{e}");
    let p = zip_file("noxml.fmu", &[("readme.txt", b"x")], &[]);
    let e = Fmu::load(&p).err().unwrap().to_string();
    assert!(e.contains("no modelDescription.xml"), "{e}");
    std::fs::write(p.with_file_name("notzip.fmu"), b"not a zip").unwrap();
    let e = Fmu::load(&p.with_file_name("notzip.fmu")).err().unwrap().to_string();
    assert!(e.contains("notzip.fmu") && e.contains("not a valid FMU (zip) archive"), "{e}");
}

#[test]
fn archive_entries_that_leave_the_directory_are_refused() {
    let p = zip_file("dotdot.fmu", &[("modelDescription.xml", b"<x/>"), ("resources/../../evil.txt", b"x")], &[]);
    let e = Fmu::load(&p).err().unwrap().to_string();
    assert!(e.contains("dotdot.fmu") && e.contains("resources/../../evil.txt") && e.contains("'..'"), "{e}");
    let p = zip_file("absolute.fmu", &[("/tmp/evil.txt", b"x")], &[]);
    let e = Fmu::load(&p).err().unwrap().to_string();
    assert!(e.contains("absolute path"), "{e}");
    let p = zip_file("link.fmu", &[("modelDescription.xml", b"<x/>")], &[("resources/passwd", "../../etc/passwd")]);
    let e = Fmu::load(&p).err().unwrap().to_string();
    assert!(e.contains("refusing entry 'resources/passwd'") && e.contains("symbolic link"), "{e}");
    // Links that stay inside too (an FMU needs none; see hostile_archives.rs for chains).
    let p = zip_file("innerlink.fmu", &[("modelDescription.xml", b"<x/>"), ("resources/a.txt", b"a")], &[("resources/b.txt", "a.txt")]);
    let e = Fmu::load(&p).err().unwrap().to_string();
    assert!(e.contains("refusing entry 'resources/b.txt'"), "{e}");
}

#[test]
fn the_c_fmu_passes_fmpy_validate() {
    // The fixture is a standard-conforming FMU by FMPy's checks, so the import tests above test
    // a valid FMU from a third exporter.
    let fmu = oscillator(&[], "");
    let script = format!("from fmpy.validation import validate_fmu\nprint(validate_fmu('{}'))", fmu.display());
    let o = std::process::Command::new(python()).args(["-c", &script]).output().unwrap();
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert_eq!(String::from_utf8_lossy(&o.stdout).trim(), "[]");
}
