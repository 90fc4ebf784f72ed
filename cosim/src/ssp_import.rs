//! `harness run X.ssp`: an SSP 1.0 package as the engine's [`System`], the type a TOML system
//! file gives, so the master, recording and evaluation are the same.
//!
//! Read: one `ssd:System` of `ssd:Component`s (FMUs, `application/x-fmu-sharedlibrary`) anywhere
//! in the package (`resources/`, nested folders); their `ssd:Connector`s (an `output` connector is
//! recorded); `ssd:ParameterBinding`s on components and on the system (names `component.variable`),
//! from `.ssv` files or inline `ssd:ParameterValues`, with `prefix`, and an `ssd:ParameterMapping`
//! (`.ssm` file or inline) whose entries rename and may carry an `ssc:LinearTransformation`;
//! `ssd:Connection`s with `ssc:LinearTransformation` (a factor; an offset is refused) and the
//! conversion between connector units of one dimension; the `ssd:Units`/`ssv:Units`
//! definitions, with which a parameter value given in another unit than its FMU variable's is
//! converted; `ssd:DefaultExperiment` (start, stop).
//!
//! SSP 1.0 has no communication step: `--step`, else the step of an OMSimulator annotation
//! (`oms:FixedStepMaster stepSize`, as `export-ssp --annotate omsimulator` writes), else the
//! smallest `DefaultExperiment stepSize` of the FMUs. The master is Gauss-Seidel, upstream first,
//! as for a system file (`--algorithm jacobi` is libcosim's and FMPy's scheme).
//!
//! Refused by name: nested systems, SSP components (`application/x-ssp-package`), signal
//! dictionaries, connections to the system's own connectors, `sourceBase="component"`, other
//! transformations (`ssc:MapTransformation`, boolean/integer mappings), enumeration and binary
//! parameter values, model-exchange-only implementations, SSP versions other than 1.0.
//! Geometry and annotations are ignored (they do not change the result).

use crate::error::{Error, Result};
use crate::fmu::{Causality, ModelDescription};
use crate::system::System;
use quick_xml::events::Event;
use std::collections::BTreeMap;
use std::io::Read;
use std::path::{Path, PathBuf};

/// The imported system and the folder its FMUs were unpacked into (kept while it lives).
pub struct Package {
    pub system: System,
    pub warnings: Vec<String>,
    _dir: tempfile::TempDir,
}

/// A small element tree: local name (prefix dropped), attributes by local name, children.
#[derive(Debug, Clone, Default)]
struct Node {
    name: String,
    attrs: Vec<(String, String)>,
    children: Vec<Node>,
}

impl Node {
    fn attr(&self, k: &str) -> Option<&str> {
        self.attrs.iter().find(|(a, _)| a == k).map(|(_, v)| v.as_str())
    }
    fn child(&self, name: &str) -> Option<&Node> {
        self.children.iter().find(|c| c.name == name)
    }
    fn all<'a>(&'a self, name: &'a str) -> impl Iterator<Item = &'a Node> + 'a {
        self.children.iter().filter(move |c| c.name == name)
    }
}

fn local(q: &[u8]) -> String {
    let s = String::from_utf8_lossy(q);
    s.rsplit(':').next().unwrap_or(&s).to_string()
}

fn parse_xml(text: &str) -> std::result::Result<Node, String> {
    let mut reader = quick_xml::Reader::from_str(text);
    let mut stack: Vec<Node> = vec![Node::default()];
    loop {
        let event = reader.read_event().map_err(|e| format!("malformed XML at byte {}: {e}", reader.buffer_position()))?;
        match event {
            Event::Start(ref e) | Event::Empty(ref e) => {
                let mut n = Node { name: local(e.name().as_ref()), ..Default::default() };
                for a in e.attributes() {
                    let a = a.map_err(|x| format!("malformed attribute: {x}"))?;
                    let key = String::from_utf8_lossy(a.key.as_ref()).into_owned();
                    if key.starts_with("xmlns") {
                        continue;
                    }
                    let value = a.unescape_value().map_err(|x| format!("malformed attribute: {x}"))?.into_owned();
                    n.attrs.push((local(key.as_bytes()), value));
                }
                if matches!(event, Event::Start(_)) {
                    stack.push(n);
                } else {
                    stack.last_mut().expect("root").children.push(n);
                }
            }
            Event::End(_) => {
                let n = stack.pop().expect("balanced by quick-xml");
                stack.last_mut().ok_or("unbalanced XML")?.children.push(n);
            }
            Event::Eof => break,
            _ => {}
        }
    }
    let mut root = stack.pop().ok_or("empty document")?;
    root.children.pop().ok_or_else(|| "no root element".to_string())
}

/// A unit: SI exponents (sorted `name=value`, without factor/offset), factor, offset.
#[derive(Debug, Clone, PartialEq)]
struct Unit {
    dims: Vec<(String, String)>,
    factor: f64,
    offset: f64,
}

fn unit_from_attrs(attrs: &[(String, String)]) -> Unit {
    let mut u = Unit { dims: Vec::new(), factor: 1.0, offset: 0.0 };
    for (k, v) in attrs {
        match k.as_str() {
            "factor" => u.factor = v.parse().unwrap_or(f64::NAN),
            "offset" => u.offset = v.parse().unwrap_or(f64::NAN),
            _ if v != "0" => u.dims.push((k.clone(), v.clone())),
            _ => {}
        }
    }
    u.dims.sort();
    u
}

fn units_of(node: Option<&Node>, out: &mut BTreeMap<String, Unit>) {
    for u in node.into_iter().flat_map(|n| n.all("Unit")) {
        if let Some(name) = u.attr("name") {
            let base = u.child("BaseUnit").map_or_else(Vec::new, |b| b.attrs.clone());
            out.insert(name.to_string(), unit_from_attrs(&base));
        }
    }
}

/// A typed parameter value as the SSV gives it.
#[derive(Debug, Clone)]
enum Param {
    Real(f64, Option<String>),
    Integer(i64),
    Boolean(bool),
    String(String),
}

struct Importer {
    ssp: PathBuf,
    root: PathBuf,
    units: BTreeMap<String, Unit>,
    warnings: Vec<String>,
}

impl Importer {
    fn err(&self, p: String) -> Error {
        Error::System { file: self.ssp.clone(), problem: p }
    }

    fn read(&self, entry: &str, from: &str) -> Result<(Node, PathBuf)> {
        if entry.contains("://") || entry.starts_with('/') {
            return Err(self.err(format!("{from}: source '{entry}' is not a path inside the package (URIs and absolute paths are not supported)")));
        }
        let path = self.root.join(entry);
        let text = std::fs::read_to_string(&path).map_err(|e| self.err(format!("{from}: cannot read '{entry}' from the package: {e}")))?;
        let node = parse_xml(&text).map_err(|p| self.err(format!("{entry}: {p}")))?;
        Ok((node, path))
    }

    /// The parameters of one `ssd:ParameterBinding`, by (mapped) name.
    fn binding(&mut self, b: &Node, owner: &str) -> Result<Vec<(String, Param)>> {
        let what = format!("the parameter binding of {owner}");
        if let Some(t) = b.attr("type").filter(|t| *t != "application/x-ssp-parameter-set") {
            return Err(self.err(format!("{what}: type '{t}' is not supported (only application/x-ssp-parameter-set)")));
        }
        if b.attr("sourceBase") == Some("component") {
            return Err(self.err(format!("{what}: sourceBase=\"component\" (a file inside the FMU) is not supported")));
        }
        let set = match (b.attr("source"), b.child("ParameterValues")) {
            (Some(src), _) => {
                let (n, _) = self.read(src, &what)?;
                n
            }
            (None, Some(pv)) => pv.child("ParameterSet").cloned().ok_or_else(|| self.err(format!("{what}: ssd:ParameterValues without an ssv:ParameterSet")))?,
            (None, None) => return Err(self.err(format!("{what}: neither a source nor inline ssd:ParameterValues"))),
        };
        if set.name != "ParameterSet" {
            return Err(self.err(format!("{what}: expected an ssv:ParameterSet, found <{}>", set.name)));
        }
        if let Some(v) = set.attr("version").filter(|v| *v != "1.0") {
            return Err(self.err(format!("{what}: ssv:ParameterSet version '{v}' is not supported (SSP 1.0)")));
        }
        units_of(set.child("Units"), &mut self.units);
        let mut params = Vec::new();
        for p in set.child("Parameters").into_iter().flat_map(|n| n.all("Parameter")) {
            let name = p.attr("name").ok_or_else(|| self.err(format!("{what}: an ssv:Parameter without a name")))?.to_string();
            let v = p.children.iter().find(|c| c.name != "Annotations").ok_or_else(|| self.err(format!("{what}: parameter '{name}' has no value")))?;
            let text = v.attr("value").ok_or_else(|| self.err(format!("{what}: parameter '{name}': ssv:{} without a value", v.name)))?;
            let bad = |ty: &str| self.err(format!("{what}: parameter '{name}': '{text}' is not a valid {ty}"));
            let value = match v.name.as_str() {
                "Real" => Param::Real(text.trim().parse().map_err(|_| bad("xs:double"))?, v.attr("unit").map(str::to_string)),
                "Integer" => Param::Integer(text.trim().parse().map_err(|_| bad("xs:int"))?),
                "Boolean" => Param::Boolean(match text.trim() {
                    "true" | "1" => true,
                    "false" | "0" => false,
                    _ => return Err(bad("xs:boolean")),
                }),
                "String" => Param::String(text.to_string()),
                other => return Err(self.err(format!("{what}: parameter '{name}' is ssv:{other}, which is not supported (Real, Integer, Boolean, String)"))),
            };
            params.push((name, value));
        }
        if let Some(prefix) = b.attr("prefix").filter(|p| !p.is_empty()) {
            let (kept, dropped): (Vec<_>, Vec<_>) = params.into_iter().partition(|(n, _)| n.starts_with(prefix));
            if !dropped.is_empty() {
                let names: Vec<&str> = dropped.iter().map(|(n, _)| n.as_str()).collect();
                self.warnings.push(format!("{what}: parameters without the prefix '{prefix}' are not applied: {}", names.join(", ")));
            }
            params = kept.into_iter().map(|(n, v)| (n[prefix.len()..].to_string(), v)).collect();
        }
        if let Some(m) = b.child("ParameterMapping") {
            let mapping = match (m.attr("source"), m.child("ParameterMapping")) {
                (Some(src), _) => self.read(src, &what)?.0,
                (None, Some(inline)) => inline.clone(),
                (None, None) => return Err(self.err(format!("{what}: ssd:ParameterMapping with neither a source nor an inline ssm:ParameterMapping"))),
            };
            params = self.map(params, &mapping, &what)?;
        }
        Ok(params)
    }

    /// Applies an ssm:ParameterMapping: each entry renames `source` to `target`, optionally
    /// through a linear transformation; parameters no entry names keep their names.
    fn map(&self, params: Vec<(String, Param)>, mapping: &Node, what: &str) -> Result<Vec<(String, Param)>> {
        let mut out = Vec::new();
        for (name, value) in params {
            let entries: Vec<&Node> = mapping.all("MappingEntry").filter(|e| e.attr("source") == Some(name.as_str())).collect();
            if entries.is_empty() {
                out.push((name, value));
                continue;
            }
            for e in entries {
                let target = e.attr("target").ok_or_else(|| self.err(format!("{what}: ssm:MappingEntry for '{name}' without a target")))?;
                let mut v = value.clone();
                if let Some(t) = e.children.iter().find(|c| c.name != "Annotations") {
                    match (t.name.as_str(), &mut v) {
                        ("LinearTransformation", Param::Real(x, _)) => {
                            let (f, o) = self.linear(t, &format!("{what}: mapping {name} -> {target}"))?;
                            *x = f * *x + o;
                        }
                        (other, _) => return Err(self.err(format!("{what}: mapping {name} -> {target}: ssc:{other} is not supported (ssc:LinearTransformation of Real values only)"))),
                    }
                }
                out.push((target.to_string(), v));
            }
        }
        Ok(out)
    }

    fn linear(&self, t: &Node, what: &str) -> Result<(f64, f64)> {
        let num = |k: &str, d: f64| -> Result<f64> {
            match t.attr(k) {
                None => Ok(d),
                Some(s) => s.trim().parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| self.err(format!("{what}: ssc:LinearTransformation {k}='{s}' is not a finite number"))),
            }
        };
        Ok((num("factor", 1.0)?, num("offset", 0.0)?))
    }

    /// `value` in `unit` expressed in the FMU variable's `target` unit.
    fn convert(&self, value: f64, unit: &str, target: Option<&str>, what: &str) -> Result<f64> {
        let Some(target) = target.filter(|t| *t != unit) else { return Ok(value) };
        let (Some(a), Some(b)) = (self.units.get(unit), self.units.get(target)) else {
            return Err(self.err(format!("{what}: the value is in '{unit}' but the FMU's variable is in '{target}', and the package defines no ssc:Unit for both")));
        };
        if a.dims != b.dims {
            return Err(self.err(format!("{what}: '{unit}' and '{target}' are units of different quantities")));
        }
        Ok((a.factor * value + a.offset - b.offset) / b.factor)
    }
}

/// Reads `ssp` into a System: overrides `--set component.variable=value` as for a system file,
/// `step` the communication step (SSP 1.0 has none).
pub fn load(ssp: &Path, sets: &[String], step: Option<f64>) -> Result<Package> {
    let dir = tempfile::Builder::new().prefix("harness-ssp-").tempdir().map_err(|e| Error::Io { path: std::env::temp_dir(), source: e })?;
    unpack(ssp, dir.path())?;
    let mut im = Importer { ssp: ssp.to_path_buf(), root: dir.path().to_path_buf(), units: BTreeMap::new(), warnings: Vec::new() };
    let (ssd, _) = im.read("SystemStructure.ssd", "the package")?;
    if ssd.name != "SystemStructureDescription" {
        return Err(im.err(format!("SystemStructure.ssd: the root element is <{}>, not ssd:SystemStructureDescription", ssd.name)));
    }
    match ssd.attr("version") {
        Some("1.0") => {}
        v => return Err(im.err(format!("SystemStructure.ssd: version {v:?} is not supported (SSP 1.0)"))),
    }
    units_of(ssd.child("Units"), &mut im.units);
    for c in &ssd.children {
        if !matches!(c.name.as_str(), "System" | "Units" | "DefaultExperiment" | "Annotations" | "Enumerations" | "MetaData") {
            return Err(im.err(format!("SystemStructure.ssd: <{}> is not supported", c.name)));
        }
    }
    let system = ssd.child("System").ok_or_else(|| im.err("SystemStructure.ssd has no ssd:System".into()))?;
    let sys_name = system.attr("name").unwrap_or("system").to_string();
    for c in &system.children {
        match c.name.as_str() {
            "Elements" | "Connections" | "ParameterBindings" | "Connectors" | "Annotations" | "ElementGeometry" | "SystemGeometry" | "GraphicalElements" => {}
            "SignalDictionaries" => return Err(im.err(format!("system '{sys_name}': ssd:SignalDictionaries are not supported"))),
            other => return Err(im.err(format!("system '{sys_name}': <{other}> is not supported"))),
        }
    }

    // Components.
    let mut doc = toml::Table::new();
    let mut instances = toml::Table::new();
    let mut descriptions: BTreeMap<String, ModelDescription> = BTreeMap::new();
    let mut connector_units: BTreeMap<(String, String), Option<String>> = BTreeMap::new();
    let mut record = Vec::new();
    let mut bound: BTreeMap<String, Vec<(String, Param)>> = BTreeMap::new();
    for e in system.child("Elements").map_or(&[][..], |n| &n.children[..]) {
        let name = e.attr("name").unwrap_or("").to_string();
        match e.name.as_str() {
            "Component" => {}
            "System" => return Err(im.err(format!("system '{sys_name}': the nested ssd:System '{name}' is not supported (flatten it into one system)"))),
            "SignalDictionaryReference" => return Err(im.err(format!("system '{sys_name}': ssd:SignalDictionaryReference '{name}' is not supported"))),
            other => return Err(im.err(format!("system '{sys_name}': element <{other}> is not supported"))),
        }
        if let Some(t) = e.attr("type").filter(|t| *t != "application/x-fmu-sharedlibrary") {
            return Err(im.err(format!("component '{name}': type '{t}' is not supported (FMUs, application/x-fmu-sharedlibrary, only; an SSP in an SSP must be flattened)")));
        }
        if e.attr("implementation") == Some("ModelExchange") {
            return Err(im.err(format!("component '{name}': implementation=\"ModelExchange\" is not supported (co-simulation FMUs only)")));
        }
        let source = e.attr("source").ok_or_else(|| im.err(format!("component '{name}' has no source")))?;
        if source.contains("://") || source.starts_with('/') || source.split('/').any(|s| s == "..") {
            return Err(im.err(format!("component '{name}': source '{source}' is not a path inside the package")));
        }
        let fmu = dir.path().join(source);
        if !fmu.is_file() {
            return Err(im.err(format!("component '{name}': source '{source}' is not in the package")));
        }
        let (md, _) = crate::fmu::read_description(&fmu)?;
        for k in e.child("Connectors").into_iter().flat_map(|n| n.all("Connector")) {
            let cname = k.attr("name").unwrap_or("").to_string();
            let unit = k.children.iter().find_map(|t| t.attr("unit")).map(str::to_string);
            if k.attr("kind") == Some("output") && md.variable(&cname).is_some_and(|v| v.causality == Causality::Output) {
                record.push(toml::Value::String(format!("{name}.{cname}")));
            }
            connector_units.insert((name.clone(), cname), unit);
        }
        for b in e.child("ParameterBindings").into_iter().flat_map(|n| n.all("ParameterBinding")) {
            let params = im.binding(b, &format!("component '{name}'"))?;
            bound.entry(name.clone()).or_default().extend(params);
        }
        let mut inst = toml::Table::new();
        inst.insert("fmu".into(), toml::Value::String(fmu.to_string_lossy().into_owned()));
        instances.insert(name.clone(), toml::Value::Table(inst));
        descriptions.insert(name, md);
    }
    // System-level bindings name `component.variable` (SSP's dot notation into the elements).
    for b in system.child("ParameterBindings").into_iter().flat_map(|n| n.all("ParameterBinding")) {
        for (full, v) in im.binding(b, &format!("system '{sys_name}'"))? {
            let path = full.strip_prefix(&format!("{sys_name}.")).unwrap_or(&full);
            let Some((comp, var)) = path.split_once('.').filter(|(c, _)| descriptions.contains_key(*c)) else {
                return Err(im.err(format!(
                    "system '{sys_name}': parameter '{full}' names no component's variable (system-level parameters must be written <component>.<variable>; parameters of the system's own connectors are not supported)"
                )));
            };
            bound.entry(comp.to_string()).or_default().push((var.to_string(), v));
        }
    }
    for (comp, params) in bound {
        let md = &descriptions[&comp];
        let mut table = toml::Table::new();
        for (var, p) in params {
            let what = format!("component '{comp}': parameter '{var}'");
            let v = md.variable(&var).ok_or_else(|| im.err(format!("{what}: the FMU has no such variable")))?;
            let value = match p {
                Param::Real(x, unit) => {
                    let x = match unit {
                        Some(u) => im.convert(x, &u, v.unit.as_deref(), &what)?,
                        None => x,
                    };
                    match v.ty {
                        crate::fmu::VarType::Real => toml::Value::Float(x),
                        _ => return Err(im.err(format!("{what} is {} in the FMU but ssv:Real in the package", v.ty.name()))),
                    }
                }
                Param::Integer(i) => toml::Value::Integer(i),
                Param::Boolean(b) => toml::Value::Boolean(b),
                Param::String(s) => toml::Value::String(s),
            };
            table.insert(var, value);
        }
        if let Some(toml::Value::Table(inst)) = instances.get_mut(&comp) {
            inst.insert("parameters".into(), toml::Value::Table(table));
        }
    }

    // Connections.
    let mut connections = Vec::new();
    for c in system.child("Connections").into_iter().flat_map(|n| n.all("Connection")) {
        let get = |k: &str| c.attr(k).unwrap_or("");
        let label = format!("{}.{} -> {}.{}", get("startElement"), get("startConnector"), get("endElement"), get("endConnector"));
        for end in ["startElement", "endElement"] {
            if c.attr(end).is_none_or(|e| !descriptions.contains_key(e)) {
                return Err(im.err(format!(
                    "connection {label}: {end} {} is not a component (connections to the system's own connectors are not supported)",
                    c.attr(end).map_or("is missing, i.e. the system itself,".to_string(), |e| format!("'{e}'"))
                )));
            }
        }
        let mut gain = 1.0;
        if let Some(t) = c.children.iter().find(|t| !matches!(t.name.as_str(), "Annotations" | "ConnectionGeometry")) {
            if t.name != "LinearTransformation" {
                return Err(im.err(format!("connection {label}: ssc:{} is not supported (ssc:LinearTransformation only)", t.name)));
            }
            let (f, o) = im.linear(t, &format!("connection {label}"))?;
            if o != 0.0 {
                return Err(im.err(format!("connection {label}: ssc:LinearTransformation offset = {o} is not supported (the engine's connections have a factor only)")));
            }
            gain = f;
        }
        // Connector units of one dimension: the factor between them (the FMUs' own units are
        // checked by the engine as for a system file).
        let unit = |e: &str, k: &str| connector_units.get(&(e.to_string(), k.to_string())).cloned().flatten();
        if let (Some(a), Some(b)) = (unit(get("startElement"), get("startConnector")), unit(get("endElement"), get("endConnector")))
            && a != b
        {
            let (Some(ua), Some(ub)) = (im.units.get(&a), im.units.get(&b)) else {
                return Err(im.err(format!("connection {label}: connectors in '{a}' and '{b}' without ssc:Unit definitions for both")));
            };
            if ua.dims != ub.dims || ua.offset != ub.offset {
                return Err(im.err(format!("connection {label}: '{a}' and '{b}' differ in dimension or offset: no conversion by a factor")));
            }
            gain *= ua.factor / ub.factor;
        }
        let mut t = toml::Table::new();
        t.insert("from".into(), toml::Value::String(format!("{}.{}", get("startElement"), get("startConnector"))));
        t.insert("to".into(), toml::Value::String(format!("{}.{}", get("endElement"), get("endConnector"))));
        if gain != 1.0 {
            t.insert("gain".into(), toml::Value::Float(gain));
        }
        connections.push(toml::Value::Table(t));
    }

    // Experiment.
    let de = ssd.child("DefaultExperiment");
    let time = |k: &str| -> Result<Option<f64>> {
        match de.and_then(|d| d.attr(k)) {
            None => Ok(None),
            Some(s) => s.trim().parse().map(Some).map_err(|_| im.err(format!("ssd:DefaultExperiment {k}='{s}' is not a number"))),
        }
    };
    let start = time("startTime")?.unwrap_or(0.0);
    let fmu_stop = descriptions.values().filter_map(|d| d.default_experiment.stop_time).reduce(f64::min);
    let stop = time("stopTime")?.or(fmu_stop).unwrap_or(start + 1.0);
    let oms_step = find_all(&ssd, "FixedStepMaster").into_iter().find_map(|n| n.attr("stepSize").and_then(|s| s.trim().parse::<f64>().ok()));
    let fmu_step = descriptions.values().filter_map(|d| d.default_experiment.step_size).reduce(f64::min);
    let step = step.or(oms_step).or(fmu_step).ok_or_else(|| {
        im.err("SSP 1.0 has no communication step and no FMU of the package suggests one (DefaultExperiment stepSize): give --step".into())
    })?;
    let mut experiment = toml::Table::new();
    experiment.insert("start".into(), toml::Value::Float(start));
    experiment.insert("stop".into(), toml::Value::Float(stop));
    experiment.insert("step".into(), toml::Value::Float(step));

    doc.insert("name".into(), toml::Value::String(ssd.attr("name").unwrap_or(&sys_name).to_string()));
    doc.insert("experiment".into(), toml::Value::Table(experiment));
    doc.insert("instances".into(), toml::Value::Table(instances));
    doc.insert("connections".into(), toml::Value::Array(connections));
    if !record.is_empty() {
        let mut out = toml::Table::new();
        out.insert("record".into(), toml::Value::Array(record));
        doc.insert("output".into(), toml::Value::Table(out));
    }
    let text = toml::to_string(&doc).map_err(|e| Error::Other(format!("{}: {e}", ssp.display())))?;
    let system = System::parse_with(&text, ssp, sets)?;
    Ok(Package { system, warnings: im.warnings, _dir: dir })
}

fn find_all<'a>(n: &'a Node, name: &str) -> Vec<&'a Node> {
    let mut out = Vec::new();
    if n.name == name {
        out.push(n);
    }
    for c in &n.children {
        out.extend(find_all(c, name));
    }
    out
}

/// Unpacks the package, refusing entries that would leave the folder.
fn unpack(ssp: &Path, dir: &Path) -> Result<()> {
    let bad = |p: String| Error::Archive { fmu: ssp.to_path_buf(), problem: p };
    let file = std::fs::File::open(ssp).map_err(|e| Error::Io { path: ssp.to_path_buf(), source: e })?;
    let mut z = zip::ZipArchive::new(file).map_err(|e| bad(format!("not an SSP package (a zip file): {e}")))?;
    for i in 0..z.len() {
        let mut entry = z.by_index(i).map_err(|e| bad(format!("{e}")))?;
        let rel = entry.enclosed_name().ok_or_else(|| bad(format!("entry '{}' leaves the package folder", entry.name())))?;
        let path = dir.join(&rel);
        if entry.is_dir() {
            std::fs::create_dir_all(&path).map_err(|e| Error::Io { path: path.clone(), source: e })?;
            continue;
        }
        if entry.is_symlink() {
            return Err(bad(format!("entry '{}' is a link", entry.name())));
        }
        if let Some(p) = path.parent() {
            std::fs::create_dir_all(p).map_err(|e| Error::Io { path: p.to_path_buf(), source: e })?;
        }
        let mut bytes = Vec::new();
        entry.by_ref().take(4 << 30).read_to_end(&mut bytes).map_err(|e| bad(format!("{}: {e}", rel.display())))?;
        std::fs::write(&path, bytes).map_err(|e| Error::Io { path: path.clone(), source: e })?;
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn units_convert_by_factor_and_offset_of_one_dimension() {
        let mut im = Importer { ssp: "x.ssp".into(), root: ".".into(), units: BTreeMap::new(), warnings: vec![] };
        let node = parse_xml(
            r#"<ssd:Units xmlns:ssd="x" xmlns:ssc="y"><ssc:Unit name="km/h"><ssc:BaseUnit m="1" s="-1" factor="0.2777777777777778"/></ssc:Unit>
            <ssc:Unit name="m/s"><ssc:BaseUnit m="1" s="-1"/></ssc:Unit><ssc:Unit name="degC"><ssc:BaseUnit K="1" offset="273.15"/></ssc:Unit>
            <ssc:Unit name="K"><ssc:BaseUnit K="1"/></ssc:Unit></ssd:Units>"#,
        )
        .unwrap();
        units_of(Some(&node), &mut im.units);
        assert_eq!(im.convert(36.0, "km/h", Some("m/s"), "v").unwrap(), 36.0 * 0.2777777777777778);
        assert_eq!(im.convert(20.0, "degC", Some("K"), "T").unwrap(), 293.15);
        assert_eq!(im.convert(2.0, "m/s", None, "v").unwrap(), 2.0);
        assert!(im.convert(1.0, "K", Some("m/s"), "v").unwrap_err().to_string().contains("different quantities"));
        assert!(im.convert(1.0, "ft", Some("m/s"), "v").unwrap_err().to_string().contains("no ssc:Unit for both"));
    }
}
