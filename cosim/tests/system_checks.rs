//! System checks against the model descriptions: Integer and Enumeration parameters in their
//! declared range (from the file and from --set), alias inputs driven twice, and output paths
//! that would overwrite an input.

mod common;
use common::*;
use cosim::fmu::ModelDescription;
use cosim::system::System;
use std::path::{Path, PathBuf};

const XML: &str = r#"<fmiModelDescription fmiVersion="2.0" modelName="m" guid="g">
<CoSimulation modelIdentifier="m"/>
<TypeDefinitions>
<SimpleType name="Mode"><Enumeration><Item name="off" value="1"/><Item name="low" value="2"/><Item name="high" value="3"/></Enumeration></SimpleType>
</TypeDefinitions>
<ModelVariables>
<ScalarVariable name="n" valueReference="1" causality="parameter" variability="fixed"><Integer start="1" min="0" max="5"/></ScalarVariable>
<ScalarVariable name="mode" valueReference="2" causality="parameter" variability="fixed"><Enumeration declaredType="Mode" start="1"/></ScalarVariable>
<ScalarVariable name="flag" valueReference="3" causality="parameter" variability="fixed"><Boolean start="false"/></ScalarVariable>
<ScalarVariable name="k" valueReference="4" causality="parameter" variability="fixed"><Real start="1" min="0"/></ScalarVariable>
<ScalarVariable name="u1" valueReference="10" causality="input"><Real start="0"/></ScalarVariable>
<ScalarVariable name="u2" valueReference="10" causality="input"><Real start="0"/></ScalarVariable>
<ScalarVariable name="u3" valueReference="11" causality="input"><Real start="0"/></ScalarVariable>
<ScalarVariable name="y" valueReference="20" causality="output" initial="exact"><Real start="0"/></ScalarVariable>
<ScalarVariable name="z" valueReference="21" causality="output" initial="exact"><Real start="0"/></ScalarVariable>
</ModelVariables>
<ModelStructure><Outputs><Unknown index="8"/><Unknown index="9"/></Outputs></ModelStructure>
</fmiModelDescription>"#;

const HEAD: &str = "[experiment]\nstop = 1.0\nstep = 0.1\n[instances.a]\nfmu = \"m.fmu\"\n[instances.b]\nfmu = \"m.fmu\"\n";

/// Resolves `toml` (with `--set` overrides) against two instances of XML; the error as text.
fn resolve(toml: &str, sets: &[&str]) -> Result<(), String> {
    let md = ModelDescription::parse(XML, "m.xml").unwrap();
    let sets: Vec<String> = sets.iter().map(|s| s.to_string()).collect();
    let sys = System::parse_with(toml, Path::new("checks.toml"), &sets).map_err(|e| e.to_string())?;
    sys.resolve(&[&md, &md], &[]).map(|_| ()).map_err(|e| e.to_string())
}

#[test]
fn integer_and_enumeration_parameters_are_range_checked() {
    assert_eq!(resolve(&format!("{HEAD}[instances.b.parameters]\nn = 5\nmode = 3\nflag = true\n"), &[]), Ok(()));
    let e = resolve(&format!("{HEAD}[instances.b.parameters]\nn = 7\n"), &[]).unwrap_err();
    assert!(e.contains("checks.toml") && e.contains("instance 'b': parameter 'n' (Integer) = 7 is outside its declared range [0, 5]"), "{e}");
    let e = resolve(HEAD, &["a.n=-1"]).unwrap_err();
    assert!(e.contains("instance 'a': parameter 'n' (Integer) = -1 is outside its declared range [0, 5]"), "{e}");
    // An enumeration's range is its type's items, 1..3, unless the variable narrows it.
    let e = resolve(HEAD, &["b.mode=4"]).unwrap_err();
    assert!(e.contains("instance 'b': parameter 'mode' (Enumeration) = 4 is outside its declared range [1, 3]"), "{e}");
    let e = resolve(HEAD, &["b.mode=0"]).unwrap_err();
    assert!(e.contains("'mode' (Enumeration) = 0 is outside"), "{e}");
    // A Boolean has no range, only its type; a Real keeps its check.
    let e = resolve(HEAD, &["b.flag=2"]).unwrap_err();
    assert!(e.contains("instance 'b': parameter 'flag' (Boolean): the value 2 does not have this type"), "{e}");
    let e = resolve(HEAD, &["b.k=-0.5"]).unwrap_err();
    assert!(e.contains("parameter 'k' (Real) = -0.5 is outside its declared range [0, +inf]"), "{e}");
}

#[test]
fn alias_inputs_driven_by_two_connections_are_refused() {
    let c = |from: &str, to: &str| format!("[[connections]]\nfrom = \"{from}\"\nto = \"{to}\"\n");
    assert_eq!(resolve(&format!("{HEAD}{}{}", c("a.y", "b.u1"), c("a.z", "b.u3")), &[]), Ok(()));
    let e = resolve(&format!("{HEAD}{}{}", c("a.y", "b.u1"), c("a.z", "b.u2")), &[]).unwrap_err();
    assert!(
        e.contains("inputs 'b.u1' and 'b.u2' share value reference 10")
            && e.contains("driven by two connections: a.y -> b.u1 and a.z -> b.u2"),
        "{e}"
    );
    // The same inputs on two instances are separate variables.
    assert_eq!(resolve(&format!("{HEAD}{}{}", c("a.y", "b.u1"), c("b.z", "a.u2")), &[]), Ok(()));
}

/// A directory with a system file and (dummy) FMU; returns the system file.
fn setup(name: &str, output: &str) -> PathBuf {
    let dir = scratch().join(format!("outputs-{name}"));
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(dir.join("sub")).unwrap();
    std::fs::write(dir.join("m.fmu"), b"not read by these checks").unwrap();
    let path = dir.join("sys.toml");
    std::fs::write(&path, format!("[experiment]\nstop = 1.0\nstep = 0.1\n[instances.a]\nfmu = \"m.fmu\"\n[output]\n{output}\n")).unwrap();
    path
}

fn output_error(name: &str, output: &str, out_dir: Option<&str>) -> String {
    let path = setup(name, output);
    let dir = out_dir.map(|d| path.parent().unwrap().join(d));
    System::load(&path).unwrap().output_files(dir.as_deref()).unwrap_err().to_string()
}

#[test]
fn outputs_that_would_overwrite_an_input_are_refused() {
    let e = output_error("sys", "csv = \"sys.toml\"", None);
    assert!(e.contains("output.csv") && e.contains("is the system file") && e.contains("would overwrite it"), "{e}");
    let e = output_error("summary-sys", "summary = \"sub/../sys.toml\"", None);
    assert!(e.contains("output.summary") && e.contains("is the system file"), "{e}");
    let e = output_error("fmu", "csv = \"m.fmu\"", None);
    assert!(e.contains("output.csv") && e.contains("is the FMU of instance 'a'"), "{e}");
    // --out keeps the file name only: out/m.fmu is the FMU when --out is its directory.
    let e = output_error("out-fmu", "summary = \"elsewhere/m.fmu\"", Some("."));
    assert!(e.contains("output.summary") && e.contains("is the FMU of instance 'a'"), "{e}");
    let e = output_error("same", "csv = \"r.csv\"\nsummary = \"./sub/../r.csv\"", None);
    assert!(e.contains("the results CSV and the summary are the same file"), "{e}");
    // Through a link and through a hard link.
    let path = setup("symlink", "csv = \"link.csv\"");
    std::os::unix::fs::symlink("sys.toml", path.with_file_name("link.csv")).unwrap();
    let e = System::load(&path).unwrap().output_files(None).unwrap_err().to_string();
    assert!(e.contains("is the system file"), "{e}");
    let path = setup("hardlink", "csv = \"hard.csv\"");
    std::fs::hard_link(path.with_file_name("m.fmu"), path.with_file_name("hard.csv")).unwrap();
    let e = System::load(&path).unwrap().output_files(None).unwrap_err().to_string();
    assert!(e.contains("is the FMU of instance 'a'"), "{e}");
    // Distinct files are fine.
    let path = setup("fine", "csv = \"r.csv\"");
    let (csv, summary) = System::load(&path).unwrap().output_files(None).unwrap();
    assert_eq!((csv, summary), (path.with_file_name("r.csv"), PathBuf::from("sys-summary.toml")));
}

#[test]
fn a_run_refuses_to_overwrite_its_system_file_before_simulating() {
    let lib = c_library("Oscillator.c", &[], "Oscillator.so");
    let fmu = c_fmu("Oscillator", &std::fs::read_to_string(data("Oscillator.xml")).unwrap(), &lib, "Oscillator");
    let dir = scratch().join("outputs-run");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join("run.toml");
    let text = format!(
        "[experiment]\nstop = 0.1\nstep = 0.01\n[instances.osc]\nfmu = \"{}\"\n[output]\nrecord = [\"osc.mass.z\"]\ncsv = \"run.toml\"\n",
        fmu.display()
    );
    std::fs::write(&path, &text).unwrap();
    let e = cosim::run::run(&System::load(&path).unwrap(), None, false, true).err().expect("refused").to_string();
    assert!(e.contains("output.csv") && e.contains("is the system file"), "{e}");
    assert_eq!(std::fs::read_to_string(&path).unwrap(), text, "the system file is unchanged");
    // The FMU being run, named as the summary.
    let text2 = text.replace("csv = \"run.toml\"", &format!("summary = \"{}\"", fmu.display()));
    std::fs::write(&path, &text2).unwrap();
    let before = std::fs::read(&fmu).unwrap();
    let e = cosim::run::run(&System::load(&path).unwrap(), None, false, true).err().expect("refused").to_string();
    assert!(e.contains("output.summary") && e.contains("is the FMU of instance 'osc'"), "{e}");
    assert_eq!(std::fs::read(&fmu).unwrap(), before, "the FMU is unchanged");
}
