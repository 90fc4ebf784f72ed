//! `harness export-ssp`: the system as an SSP 1.0 package, so that third-party masters (libcosim,
//! FMPy, OMSimulator, ...) run the same vehicle.
//!
//! The package (a zip, `.ssp`) holds
//! - `SystemStructure.ssd`: one `ssd:System` with a `ssd:Component` per FMU instance, plain
//!   component-to-component `ssd:Connection`s, `ssd:Units` with the SI base-unit exponents taken
//!   from the FMUs' own UnitDefinitions, and `ssd:DefaultExperiment` (start, stop);
//! - `resources/<file>.fmu`: each distinct FMU once;
//! - `resources/<component>.ssv`: the component's parameter values as an SSV 1.0 parameter set,
//!   referenced from the component's `ssd:ParameterBinding source=...`.
//!
//! Why separate .ssv files rather than inline `ssd:ParameterValues`: both are SSP 1.0 and both
//! are read by libcosim 0.0.6 and FMPy 0.3.32, but a file per component is the form every SSP tool
//! we know of writes and reads (OMSimulator exports `resources/*.ssv`), and it lets a user swap a
//! parameter set without touching the SSD. Parameter names are the FMU's variable names (the
//! standard's rule for component bindings: no prefix). Every bound parameter is also declared as a
//! connector of kind `parameter` (or `input` for an input's start value) with its type and unit,
//! so tools that map parameters through connectors find them.
//!
//! The built-in terrain becomes a component of the terrain FMU with the same parameters (one
//! library computes both, so the profile is the same for the same seed). Analytic signal sources
//! have no FMU and are refused by name. What SSP 1.0 cannot say: the communication step (give it to
//! the tool when running; libcosim requires it) and the master algorithm or Gauss-Seidel order
//! (each tool uses its own: libcosim's fixed-step master and FMPy's `simulate_ssp` are Jacobi-type).
//! A connection gain becomes an `ssc:LinearTransformation`, which libcosim applies and FMPy's
//! `simulate_ssp` ignores (a warning says so).

use crate::error::{Error, Result};
use crate::fmu::{Causality, ModelDescription, VarType};
use crate::source::{Signal, SignalSpec};
use crate::system::{Endpoint, System, Value};
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};
use std::collections::BTreeMap;
use std::io::Write;
use std::path::{Path, PathBuf};

pub const NS_SSD: &str = "http://ssp-standard.org/SSP1/SystemStructureDescription";
pub const NS_SSC: &str = "http://ssp-standard.org/SSP1/SystemStructureCommon";
pub const NS_SSV: &str = "http://ssp-standard.org/SSP1/SystemStructureParameterValues";
/// OMSimulator's annotation schema, as OMSimulator writes it.
pub const NS_OMS: &str = "https://raw.githubusercontent.com/OpenModelica/OMSimulator/master/schema/oms.xsd";

/// SI base-unit exponents and factor/offset of one unit, as FMI 2.0 and SSP 1.0 both write them.
#[derive(Debug, Clone, PartialEq)]
struct BaseUnit(Vec<(String, String)>);

/// One connector of a component: FMU variable name, SSP kind, type, unit.
#[derive(Debug, Clone)]
struct Connector {
    name: String,
    kind: &'static str,
    ty: VarType,
    unit: Option<String>,
}

struct Component {
    name: String,
    fmu: PathBuf,
    description: ModelDescription,
    units: BTreeMap<String, BaseUnit>,
    parameters: Vec<(String, Value)>,
    connectors: Vec<Connector>,
}

/// What replaces the built-in sources, and the tool annotations to add.
#[derive(Debug, Clone, Default)]
pub struct Options {
    /// The terrain FMU that replaces built-in terrain signals.
    pub terrain_fmu: PathBuf,
    /// The signal FMU (fmu-signal's Signal.fmu) that replaces constant, sine, ramp and table
    /// sources; without it they are refused.
    pub signal_fmu: Option<PathBuf>,
    /// Add the `org.openmodelica` annotation with a fixed-step master and the system's step, which
    /// OMSimulator's command line requires (OMSimulator issue 1094); not part of SSP 1.0.
    pub annotate_omsimulator: bool,
}

/// Writes `out` (.ssp) for `system`. `terrain_fmu` is the terrain FMU that replaces built-in
/// terrain signals. Returns the warnings (also printed): what a consumer may not honour.
pub fn export(system: &System, terrain_fmu: &Path, out: &Path) -> Result<Vec<String>> {
    export_with(system, &Options { terrain_fmu: terrain_fmu.to_path_buf(), ..Default::default() }, out)
}

/// [`export`] with every option: analytic and table sources become Signal.fmu components
/// (one per table column, named `<signal>_<column>`, its output `y`).
pub fn export_with(system: &System, options: &Options, out: &Path) -> Result<Vec<String>> {
    let terrain_fmu = options.terrain_fmu.as_path();
    let err = |p: String| Error::System { file: system.file.clone(), problem: p };
    let mut warnings = Vec::new();

    // Resolve the system exactly as a run does (names, causality, types, units, parameter
    // ranges), from the model descriptions only: no FMU code is loaded.
    let mut components = Vec::new();
    for (name, spec) in &system.instances {
        let (description, dir) = crate::fmu::read_description(&spec.fmu)?;
        let units = unit_definitions(dir.path(), &spec.fmu)?;
        components.push(Component { name: name.clone(), fmu: spec.fmu.clone(), description, units, parameters: Vec::new(), connectors: Vec::new() });
    }
    let mut ports = Vec::new();
    for (name, spec) in &system.signals {
        ports.push(Signal::new(spec, name, system.experiment.start).map_err(&err)?.ports());
    }
    let refs: Vec<&ModelDescription> = components.iter().map(|c| &c.description).collect();
    let resolved = system.resolve(&refs, &ports)?;
    warnings.extend(resolved.warnings.iter().cloned());
    for (c, params) in components.iter_mut().zip(&resolved.parameters) {
        c.parameters = params.iter().map(|(i, v)| (c.description.variables[*i].name.clone(), v.clone())).collect();
    }

    // Signal sources: the terrain becomes a terrain-FMU component, the others signal-FMU
    // components. `renamed`: (signal, port) -> (component, variable) where they differ.
    let mut renamed: BTreeMap<(String, String), (String, String)> = BTreeMap::new();
    for (name, spec) in &system.signals {
        let SignalSpec::Terrain(t) = spec else {
            let Some(signal_fmu) = &options.signal_fmu else {
                return Err(err(format!("signal '{name}' is a built-in analytic source: give the signal FMU (Signal.fmu, `cargo xtask fmu`; export-ssp --signal-fmu) to export it")));
            };
            for (component, port, parameters) in signal_components(name, spec).map_err(&err)? {
                let (description, dir) = crate::fmu::read_description(signal_fmu)?;
                let units = unit_definitions(dir.path(), signal_fmu)?;
                for (var, value) in &parameters {
                    if !description.variable(var).is_some_and(|v| v.causality == Causality::Parameter && v.ty == value_type(value)) {
                        return Err(err(format!("signal '{name}': the signal FMU {} has no {} parameter '{var}' (is it the project's Signal.fmu?)", signal_fmu.display(), value_type(value).name())));
                    }
                }
                if let Some(port) = port {
                    renamed.insert((name.clone(), port), (component.clone(), "y".into()));
                }
                components.push(Component { name: component, fmu: signal_fmu.clone(), description, units, parameters, connectors: Vec::new() });
            }
            continue;
        };
        if !terrain_fmu.is_file() {
            return Err(err(format!(
                "signal '{name}' becomes a terrain-FMU component, but {} does not exist (build it with `cargo xtask fmu`, or pass --terrain-fmu)",
                terrain_fmu.display()
            )));
        }
        let (description, dir) = crate::fmu::read_description(terrain_fmu)?;
        let units = unit_definitions(dir.path(), terrain_fmu)?;
        let mut parameters = Vec::new();
        for (var, value) in terrain_parameters(&t.model(name).map_err(&err)?) {
            match description.variable(var) {
                Some(v) if v.causality == Causality::Parameter && v.ty == value_type(&value) => parameters.push((var.to_string(), value)),
                _ => {
                    return Err(err(format!(
                        "signal '{name}': the terrain FMU {} has no {} parameter '{var}' (is it the project's Terrain.fmu?)",
                        terrain_fmu.display(),
                        value_type(&value).name()
                    )));
                }
            }
        }
        components.push(Component { name: name.clone(), fmu: terrain_fmu.to_path_buf(), description, units, parameters, connectors: Vec::new() });
    }
    if let Some(c) = components.iter().find(|c| components.iter().filter(|d| d.name == c.name).count() > 1) {
        return Err(err(format!("two components would be named '{}' (a table column's component is <signal>_<column>): rename one", c.name)));
    }

    // Connections, by component and variable name (component names contain no '.').
    let mut connections = Vec::new();
    for (spec, c) in system.connections.iter().zip(&resolved.connections) {
        let (from_c, from_v) = spec.from.split_once('.').ok_or_else(|| err(format!("'{}' must be '<component>.<variable>'", spec.from)))?;
        let (from_c, from_v) = match renamed.get(&(from_c.to_string(), from_v.to_string())) {
            Some((c, v)) => (c.as_str(), v.as_str()),
            None => (from_c, from_v),
        };
        let (to_c, to_v) = spec.to.split_once('.').ok_or_else(|| err(format!("'{}' must be '<component>.<variable>'", spec.to)))?;
        for (comp, var, kind) in [(from_c, from_v, "output"), (to_c, to_v, "input")] {
            let component = components.iter_mut().find(|x| x.name == comp).ok_or_else(|| err(format!("no component '{comp}'")))?;
            let v = component.description.variable(var).ok_or_else(|| {
                // Only a signal port can be missing here: the FMU instances were resolved above.
                err(format!("connection {}: the FMU {} of '{comp}' has no variable '{var}'", c.label, component.fmu.display()))
            })?;
            if matches!(c.from, Endpoint::Signal { .. }) && kind == "output" && v.causality != Causality::Output {
                return Err(err(format!("connection {}: '{var}' of {} is not an output", c.label, component.fmu.display())));
            }
            let (ty, unit) = (v.ty, v.unit.clone());
            add_connector(component, var, kind, ty, unit);
        }
        if c.gain != 1.0 {
            warnings.push(format!("connection {}: gain {} is written as ssc:LinearTransformation; libcosim applies it, FMPy's simulate_ssp ignores it", c.label, c.gain));
        }
        connections.push((from_c.to_string(), from_v.to_string(), to_c.to_string(), to_v.to_string(), c.gain));
    }
    // The recorded outputs become connectors too: a master that records connectors only (FMPy's
    // simulate_ssp) then has the same results to show.
    for (recorded, _) in &resolved.recorded {
        let Some((comp, var)) = recorded.split_once('.') else { continue };
        let Some(component) = components.iter_mut().find(|x| x.name == comp) else { continue };
        if let Some(v) = component.description.variable(var).filter(|v| v.causality == Causality::Output).cloned() {
            add_connector(component, var, "output", v.ty, v.unit.clone());
        }
    }
    for c in components.iter_mut() {
        for (p, _) in c.parameters.clone() {
            let v = c.description.variable(&p).cloned().ok_or_else(|| err(format!("component '{}': no variable '{p}'", c.name)))?;
            match v.causality {
                Causality::Parameter => add_connector(c, &p, "parameter", v.ty, v.unit.clone()),
                Causality::Input => add_connector(c, &p, "input", v.ty, v.unit.clone()),
                // A settable local start value has no SSP connector kind; the binding by name suffices.
                _ => {}
            }
        }
    }

    // Units: those the connectors use, with the definitions of the FMU that declares them.
    let mut units: BTreeMap<String, BaseUnit> = BTreeMap::new();
    for c in components.iter_mut() {
        for k in c.connectors.iter_mut() {
            let Some(u) = k.unit.clone() else { continue };
            match c.units.get(&u) {
                None => {
                    warnings.push(format!("component '{}': unit '{u}' of '{}' has no UnitDefinition in {}; the connector is written without a unit", c.name, k.name, c.fmu.display()));
                    k.unit = None;
                }
                Some(def) => match units.get(&u) {
                    Some(prev) if prev != def => {
                        return Err(err(format!("unit '{u}' is defined differently by {} ({def:?}) and another FMU ({prev:?})", c.fmu.display())));
                    }
                    _ => {
                        units.insert(u, def.clone());
                    }
                },
            }
        }
    }

    // FMU files: one copy per distinct file; distinct files with the same name get a prefix.
    let mut packaged: Vec<(String, PathBuf)> = Vec::new();
    let mut sources = Vec::new();
    for c in &components {
        let file = c.fmu.file_name().map_or("model.fmu".into(), |f| f.to_string_lossy().into_owned());
        let entry = match packaged.iter().find(|(_, p)| p == &c.fmu) {
            Some((e, _)) => e.clone(),
            None => {
                let mut e = format!("resources/{file}");
                if packaged.iter().any(|(x, _)| x == &e) {
                    e = format!("resources/{}_{file}", c.name);
                }
                packaged.push((e.clone(), c.fmu.clone()));
                e
            }
        };
        sources.push(entry);
    }

    let name = system.name.clone().unwrap_or_else(|| system.file.file_stem().map_or("system".into(), |s| s.to_string_lossy().into_owned()));
    let ssd = write_ssd(&name, system, &components, &sources, &connections, &units, options.annotate_omsimulator).map_err(|e| Error::Other(format!("writing SystemStructure.ssd: {e}")))?;
    let mut ssvs = Vec::new();
    for c in components.iter().filter(|c| !c.parameters.is_empty()) {
        let xml = write_ssv(c).map_err(|e| Error::Other(format!("writing the parameter set of '{}': {e}", c.name)))?;
        ssvs.push((ssv_entry(&c.name), xml));
    }

    let io = |e: std::io::Error| Error::Io { path: out.to_path_buf(), source: e };
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let mut z = zip::ZipWriter::new(std::fs::File::create(out).map_err(io)?);
    let deflated = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    // FMUs are zip files already: store them.
    let stored = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored);
    let zerr = |e: zip::result::ZipError| Error::Other(format!("{}: {e}", out.display()));
    z.start_file("SystemStructure.ssd", deflated).map_err(zerr)?;
    z.write_all(&ssd).map_err(io)?;
    for (entry, xml) in &ssvs {
        z.start_file(entry.as_str(), deflated).map_err(zerr)?;
        z.write_all(xml).map_err(io)?;
    }
    for (entry, path) in &packaged {
        let bytes = std::fs::read(path).map_err(|e| Error::Io { path: path.clone(), source: e })?;
        z.start_file(entry.as_str(), stored).map_err(zerr)?;
        z.write_all(&bytes).map_err(io)?;
    }
    z.finish().map_err(zerr)?;
    for w in &warnings {
        eprintln!("warning: {w}");
    }
    Ok(warnings)
}

fn ssv_entry(component: &str) -> String {
    format!("resources/{component}.ssv")
}

fn add_connector(c: &mut Component, var: &str, kind: &'static str, ty: VarType, unit: Option<String>) {
    if !c.connectors.iter().any(|k| k.name == var) {
        c.connectors.push(Connector { name: var.to_string(), kind, ty, unit });
    }
}

fn value_type(v: &Value) -> VarType {
    match v {
        Value::Real(_) => VarType::Real,
        Value::Integer(_) => VarType::Integer,
        Value::Boolean(_) => VarType::Boolean,
        Value::String(_) => VarType::String,
    }
}

/// The signal-FMU components of a built-in source: (component, the source's port it carries as
/// `y` when renamed, parameters). Every parameter the kind uses is written, so the component does
/// not depend on the FMU's start values.
type SignalComponent = (String, Option<String>, Vec<(String, Value)>);

fn signal_components(name: &str, spec: &SignalSpec) -> std::result::Result<Vec<SignalComponent>, String> {
    let r = |k: &str, v: f64| (k.to_string(), Value::Real(v));
    let kind = |k: i32| ("kind".to_string(), Value::Integer(k));
    let one = |p: Vec<(String, Value)>| Ok(vec![(name.to_string(), None, p)]);
    match spec {
        SignalSpec::Constant { value, .. } => one(vec![kind(fmu_signal::KIND_CONSTANT), r("value", *value)]),
        SignalSpec::Sine { amplitude, frequency, phase, offset, delay, .. } => one(vec![
            kind(fmu_signal::KIND_SINE),
            r("amplitude", *amplitude),
            r("frequency", *frequency),
            r("phase", *phase),
            r("offset", *offset),
            r("delay", *delay),
        ]),
        SignalSpec::Ramp { slope, offset, .. } => one(vec![kind(fmu_signal::KIND_RAMP), r("slope", *slope), r("offset", *offset)]),
        SignalSpec::Table(t) => {
            let data = t.data.as_ref().ok_or_else(|| format!("signal '{name}': the table {} was not read", t.file.display()))?;
            if data.time.len() > fmu_signal::TABLE_CAPACITY {
                return Err(format!(
                    "signal '{name}': {} has {} rows; the signal FMU holds at most {} samples per column (resample the record)",
                    t.file.display(),
                    data.time.len(),
                    fmu_signal::TABLE_CAPACITY
                ));
            }
            Ok(data
                .columns
                .iter()
                .zip(&data.values)
                .map(|(col, ys)| {
                    let mut p = vec![kind(fmu_signal::KIND_TABLE), ("n".to_string(), Value::Integer(ys.len() as i32))];
                    for (i, (t, y)) in data.time.iter().zip(ys).enumerate() {
                        p.push(r(&format!("t{}", i + 1), *t));
                        p.push(r(&format!("y{}", i + 1), *y));
                    }
                    let component: String = format!("{name}_{col}").chars().map(|c| if c.is_alphanumeric() || c == '_' { c } else { '_' }).collect();
                    (component, Some(col.clone()), p)
                })
                .collect())
        }
        SignalSpec::Terrain(_) => Err(format!("signal '{name}' is the terrain (Terrain.fmu)")),
    }
}

/// Every parameter of the terrain model, so the component reproduces the built-in terrain even if
/// the FMU's start values were to change.
fn terrain_parameters(m: &fmu_terrain::TerrainFmu) -> Vec<(&'static str, Value)> {
    let r = Value::Real;
    vec![
        ("profile", Value::Integer(m.profile)),
        ("seed", Value::Integer(m.seed)),
        ("speed", r(m.speed)),
        ("wheelbase", r(m.wheelbase)),
        ("x_start", r(m.x_start)),
        ("psd_scale", r(m.psd_scale)),
        ("n_min", r(m.n_min)),
        ("n_max", r(m.n_max)),
        ("length", r(m.length)),
        ("custom_n0", r(m.custom_n0)),
        ("custom_s0", r(m.custom_s0)),
        ("custom_w1", r(m.custom_w1)),
        ("custom_w2", r(m.custom_w2)),
        ("plank_position", r(m.plank_position)),
        ("plank_height", r(m.plank_height)),
        ("plank_length", r(m.plank_length)),
        ("plank_edge", r(m.plank_edge)),
    ]
}

/// `<UnitDefinitions>` of an unpacked FMU: unit name -> BaseUnit attributes.
fn unit_definitions(dir: &Path, fmu: &Path) -> Result<BTreeMap<String, BaseUnit>> {
    let file = dir.join("modelDescription.xml");
    let text = std::fs::read_to_string(&file).map_err(|e| Error::Io { path: fmu.join("modelDescription.xml"), source: e })?;
    let bad = |p: String| Error::Description { file: format!("{}/modelDescription.xml", fmu.display()), problem: p };
    let mut reader = quick_xml::Reader::from_str(&text);
    let mut units = BTreeMap::new();
    let mut current: Option<String> = None;
    loop {
        let event = reader.read_event().map_err(|e| bad(format!("{e}")))?;
        let (e, empty) = match &event {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(e) if e.name().as_ref() == b"Unit" => {
                current = None;
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let attrs = || -> Result<Vec<(String, String)>> {
            let mut v = Vec::new();
            for a in e.attributes() {
                let a = a.map_err(|x| bad(format!("{x}")))?;
                let value = a.unescape_value().map_err(|x| bad(format!("{x}")))?;
                v.push((String::from_utf8_lossy(a.key.as_ref()).into_owned(), value.into_owned()));
            }
            Ok(v)
        };
        match e.name().as_ref() {
            b"Unit" => {
                let name = attrs()?.into_iter().find(|(k, _)| k == "name").map(|(_, v)| v).ok_or_else(|| bad("a <Unit> without a name".into()))?;
                units.insert(name.clone(), BaseUnit(Vec::new()));
                current = if empty { None } else { Some(name) };
            }
            b"BaseUnit" => {
                if let Some(u) = &current {
                    let mut a = attrs()?;
                    a.sort();
                    units.insert(u.clone(), BaseUnit(a));
                }
            }
            _ => {}
        }
    }
    Ok(units)
}

/// A small XML writer over quick-xml: elements with escaped attributes, indented.
struct Xml(quick_xml::Writer<Vec<u8>>);

impl Xml {
    fn new() -> std::io::Result<Xml> {
        let mut w = quick_xml::Writer::new_with_indent(Vec::new(), b' ', 2);
        w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None)))?;
        Ok(Xml(w))
    }
    fn start(tag: &str, attrs: &[(&str, &str)]) -> BytesStart<'static> {
        let mut e = BytesStart::new(tag.to_string());
        for a in attrs {
            e.push_attribute(*a);
        }
        e
    }
    fn open(&mut self, tag: &str, attrs: &[(&str, &str)]) -> std::io::Result<()> {
        self.0.write_event(Event::Start(Self::start(tag, attrs)))
    }
    fn empty(&mut self, tag: &str, attrs: &[(&str, &str)]) -> std::io::Result<()> {
        self.0.write_event(Event::Empty(Self::start(tag, attrs)))
    }
    fn close(&mut self, tag: &str) -> std::io::Result<()> {
        self.0.write_event(Event::End(BytesEnd::new(tag.to_string())))
    }
    fn finish(self) -> Vec<u8> {
        let mut v = self.0.into_inner();
        v.push(b'\n');
        v
    }
}

/// Shortest text that reads back to the same f64 (valid xs:double).
fn real(x: f64) -> String {
    format!("{x:?}")
}

fn write_units(x: &mut Xml, tag: &str, units: &BTreeMap<String, BaseUnit>) -> std::io::Result<()> {
    if units.is_empty() {
        return Ok(());
    }
    x.open(tag, &[])?;
    for (name, base) in units {
        x.open("ssc:Unit", &[("name", name)])?;
        let attrs: Vec<(&str, &str)> = base.0.iter().map(|(k, v)| (k.as_str(), v.as_str())).collect();
        x.empty("ssc:BaseUnit", &attrs)?;
        x.close("ssc:Unit")?;
    }
    x.close(tag)
}

fn write_ssd(
    name: &str,
    system: &System,
    components: &[Component],
    sources: &[String],
    connections: &[(String, String, String, String, f64)],
    units: &BTreeMap<String, BaseUnit>,
    annotate_omsimulator: bool,
) -> std::io::Result<Vec<u8>> {
    let mut x = Xml::new()?;
    let tool = format!("harness {}", env!("CARGO_PKG_VERSION"));
    x.open("ssd:SystemStructureDescription", &[("xmlns:ssd", NS_SSD), ("xmlns:ssc", NS_SSC), ("xmlns:ssv", NS_SSV), ("version", "1.0"), ("name", name), ("generationTool", &tool)])?;
    let mut sys_attrs = vec![("name", name)];
    if let Some(d) = &system.description {
        sys_attrs.push(("description", d.as_str()));
    }
    x.open("ssd:System", &sys_attrs)?;
    x.open("ssd:Elements", &[])?;
    for (c, source) in components.iter().zip(sources) {
        // Our FMUs and pythonfmu's are co-simulation only: say so, so tools do not try ME.
        x.open("ssd:Component", &[("name", &c.name), ("type", "application/x-fmu-sharedlibrary"), ("source", source), ("implementation", "CoSimulation")])?;
        if !c.connectors.is_empty() {
            x.open("ssd:Connectors", &[])?;
            for k in &c.connectors {
                x.open("ssd:Connector", &[("name", &k.name), ("kind", k.kind)])?;
                let ty = format!("ssc:{}", k.ty.name());
                match (&k.unit, k.ty) {
                    (Some(u), VarType::Real) => x.empty(&ty, &[("unit", u)])?,
                    _ => x.empty(&ty, &[])?,
                }
                x.close("ssd:Connector")?;
            }
            x.close("ssd:Connectors")?;
        }
        if !c.parameters.is_empty() {
            x.open("ssd:ParameterBindings", &[])?;
            x.empty("ssd:ParameterBinding", &[("type", "application/x-ssp-parameter-set"), ("source", &ssv_entry(&c.name))])?;
            x.close("ssd:ParameterBindings")?;
        }
        x.close("ssd:Component")?;
    }
    x.close("ssd:Elements")?;
    if !connections.is_empty() {
        x.open("ssd:Connections", &[])?;
        for (fc, fv, tc, tv, gain) in connections {
            let attrs = [("startElement", fc.as_str()), ("startConnector", fv.as_str()), ("endElement", tc.as_str()), ("endConnector", tv.as_str())];
            if *gain == 1.0 {
                x.empty("ssd:Connection", &attrs)?;
            } else {
                x.open("ssd:Connection", &attrs)?;
                x.empty("ssc:LinearTransformation", &[("factor", &real(*gain)), ("offset", "0.0")])?;
                x.close("ssd:Connection")?;
            }
        }
        x.close("ssd:Connections")?;
    }
    if annotate_omsimulator {
        // OMSimulator's command line takes its master from this annotation (OMSimulator issue
        // 1094: "oms_solver information needed in <oms:Annotations>"); its place is the end of the
        // system, as OMSimulator writes it.
        x.open("ssd:Annotations", &[])?;
        x.open("ssc:Annotation", &[("type", "org.openmodelica")])?;
        x.open("oms:Annotations", &[("xmlns:oms", NS_OMS)])?;
        x.open("oms:SimulationInformation", &[])?;
        let tol = real(system.experiment.tolerance.unwrap_or(1e-4));
        x.empty("oms:FixedStepMaster", &[("description", "oms-ma"), ("stepSize", &real(system.experiment.step)), ("absoluteTolerance", &tol), ("relativeTolerance", &tol)])?;
        x.close("oms:SimulationInformation")?;
        x.close("oms:Annotations")?;
        x.close("ssc:Annotation")?;
        x.close("ssd:Annotations")?;
    }
    x.close("ssd:System")?;
    write_units(&mut x, "ssd:Units", units)?;
    x.empty("ssd:DefaultExperiment", &[("startTime", &real(system.experiment.start)), ("stopTime", &real(system.experiment.stop))])?;
    x.close("ssd:SystemStructureDescription")?;
    Ok(x.finish())
}

fn write_ssv(c: &Component) -> std::io::Result<Vec<u8>> {
    let mut x = Xml::new()?;
    x.open("ssv:ParameterSet", &[("xmlns:ssv", NS_SSV), ("xmlns:ssc", NS_SSC), ("version", "1.0"), ("name", &c.name)])?;
    x.open("ssv:Parameters", &[])?;
    let mut used = BTreeMap::new();
    for (p, v) in &c.parameters {
        x.open("ssv:Parameter", &[("name", p)])?;
        match v {
            Value::Real(r) => {
                // The unit is written only where the FMU defines it, so the set is self-contained.
                let unit = c.description.variable(p).and_then(|v| v.unit.clone()).filter(|u| c.units.contains_key(u));
                match unit {
                    Some(u) => {
                        x.empty("ssv:Real", &[("value", &real(*r)), ("unit", &u)])?;
                        used.insert(u.clone(), c.units[&u].clone());
                    }
                    None => x.empty("ssv:Real", &[("value", &real(*r))])?,
                }
            }
            Value::Integer(i) => x.empty("ssv:Integer", &[("value", &i.to_string())])?,
            Value::Boolean(b) => x.empty("ssv:Boolean", &[("value", if *b { "true" } else { "false" })])?,
            Value::String(s) => x.empty("ssv:String", &[("value", s)])?,
        }
        x.close("ssv:Parameter")?;
    }
    x.close("ssv:Parameters")?;
    write_units(&mut x, "ssv:Units", &used)?;
    x.close("ssv:ParameterSet")?;
    Ok(x.finish())
}
