//! `harness export-ssp`: the system as an SSP 1.0 package (.ssp: SystemStructure.ssd plus the
//! FMUs in resources/) with plain component-to-component connections and the parameter values
//! inline, so that third-party masters run the same vehicle. The built-in terrain becomes a
//! Terrain.fmu component with the same parameters (the same library computes both); analytic
//! signal sources have no FMU and are refused by name.

use crate::error::{Error, Result};
use crate::fmu::{ModelDescription, VarType};
use crate::source::SignalSpec;
use crate::system::{System, Value};
use std::io::Write;
use std::path::Path;

fn xml_escape(s: &str) -> String {
    s.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;").replace('\'', "&apos;")
}

/// A component of the package: name, FMU path, parameter values.
struct Component {
    name: String,
    fmu: std::path::PathBuf,
    parameters: Vec<(String, Value)>,
}

/// The terrain signal's parameters as the terrain FMU's variables.
fn terrain_parameters(name: &str, spec: &crate::source::TerrainSpec) -> Result<Vec<(String, Value)>> {
    let m = spec.model(name).map_err(Error::Other)?;
    Ok(vec![
        ("profile".into(), Value::Integer(m.profile)),
        ("seed".into(), Value::Integer(m.seed)),
        ("speed".into(), Value::Real(m.speed)),
        ("wheelbase".into(), Value::Real(m.wheelbase)),
        ("x_start".into(), Value::Real(m.x_start)),
        ("psd_scale".into(), Value::Real(m.psd_scale)),
        ("n_min".into(), Value::Real(m.n_min)),
        ("n_max".into(), Value::Real(m.n_max)),
        ("length".into(), Value::Real(m.length)),
        ("custom_n0".into(), Value::Real(m.custom_n0)),
        ("custom_s0".into(), Value::Real(m.custom_s0)),
        ("custom_w1".into(), Value::Real(m.custom_w1)),
        ("custom_w2".into(), Value::Real(m.custom_w2)),
        ("plank_position".into(), Value::Real(m.plank_position)),
        ("plank_height".into(), Value::Real(m.plank_height)),
        ("plank_length".into(), Value::Real(m.plank_length)),
        ("plank_edge".into(), Value::Real(m.plank_edge)),
    ])
}

fn value_xml(v: &Value) -> String {
    match v {
        Value::Real(x) => format!("<ssv:Real value=\"{x:?}\"/>"),
        Value::Integer(i) => format!("<ssv:Integer value=\"{i}\"/>"),
        Value::Boolean(b) => format!("<ssv:Boolean value=\"{b}\"/>"),
        Value::String(s) => format!("<ssv:String value=\"{}\"/>", xml_escape(s)),
    }
}

/// Writes `out` (.ssp). `terrain_fmu` is the Terrain.fmu that replaces built-in terrain signals.
pub fn export(system: &System, terrain_fmu: &Path, out: &Path) -> Result<()> {
    let err = |p: String| Error::System { file: system.file.clone(), problem: p };
    // Check the system first, exactly as a run would (names, causality, types, units).
    let master = crate::master::Master::new(system)?;
    drop(master);

    let mut components = Vec::new();
    for (name, inst) in &system.instances {
        let (md, _dir) = crate::fmu::read_description(&inst.fmu)?;
        let mut flat = Vec::new();
        flatten("", &inst.parameters, &mut flat);
        let mut params = Vec::new();
        for (var, value) in flat {
            let ty = md.variable(&var).map(|v| v.ty).ok_or_else(|| err(format!("instance '{name}': no variable '{var}'")))?;
            let typed = typed(&value, ty).ok_or_else(|| err(format!("instance '{name}': '{var}' has the wrong type")))?;
            params.push((var, typed));
        }
        components.push(Component { name: name.clone(), fmu: inst.fmu.clone(), parameters: params });
    }
    for (name, sig) in &system.signals {
        match sig {
            SignalSpec::Terrain(t) => {
                if !terrain_fmu.is_file() {
                    return Err(err(format!("signal '{name}' becomes a Terrain.fmu component, but {} does not exist (build it with `cargo xtask fmu`, or pass --terrain-fmu)", terrain_fmu.display())));
                }
                components.push(Component { name: name.clone(), fmu: terrain_fmu.to_path_buf(), parameters: terrain_parameters(name, t)? });
            }
            _ => return Err(err(format!("signal '{name}' is a built-in analytic source with no FMU; SSP export supports FMU instances and the terrain"))),
        }
    }

    // Connectors per component: the connected variables, with their causality and type.
    let mut descriptions: Vec<(String, ModelDescription)> = Vec::new();
    for c in &components {
        let (md, _dir) = crate::fmu::read_description(&c.fmu)?;
        descriptions.push((c.name.clone(), md));
    }
    let split = |s: &str| -> Result<(String, String)> {
        let (a, b) = s.split_once('.').ok_or_else(|| err(format!("'{s}' must be '<component>.<variable>'")))?;
        Ok((a.to_string(), b.to_string()))
    };
    let mut connections = Vec::new();
    let mut connectors: std::collections::BTreeMap<String, Vec<(String, &'static str, VarType)>> = Default::default();
    for c in &system.connections {
        let (fe, fv) = split(&c.from)?;
        let (te, tv) = split(&c.to)?;
        for (e, v, kind) in [(&fe, &fv, "output"), (&te, &tv, "input")] {
            let md = &descriptions.iter().find(|(n, _)| n == e).ok_or_else(|| err(format!("no component '{e}'")))?.1;
            let ty = md.variable(v).map(|x| x.ty).ok_or_else(|| err(format!("component '{e}' has no variable '{v}'")))?;
            let list = connectors.entry(e.clone()).or_default();
            if !list.iter().any(|(n, _, _)| n == v) {
                list.push((v.clone(), kind, ty));
            }
        }
        connections.push((fe, fv, te, tv, c.gain));
    }

    let name = system.name.clone().unwrap_or_else(|| system.file.file_stem().map_or("system".into(), |s| s.to_string_lossy().into_owned()));
    let mut ssd = String::new();
    ssd.push_str("<?xml version=\"1.0\" encoding=\"UTF-8\"?>\n");
    ssd.push_str(&format!(
        "<ssd:SystemStructureDescription xmlns:ssc=\"http://ssp-standard.org/SSP1/SystemStructureCommon\" xmlns:ssd=\"http://ssp-standard.org/SSP1/SystemStructureDescription\" xmlns:ssv=\"http://ssp-standard.org/SSP1/SystemStructureParameterValues\" version=\"1.0\" name=\"{0}\" generationTool=\"harness {1}\">\n  <ssd:System name=\"{0}\">\n    <ssd:Elements>\n",
        xml_escape(&name),
        env!("CARGO_PKG_VERSION")
    ));
    let mut packaged: Vec<(String, std::path::PathBuf)> = Vec::new();
    for c in &components {
        let file = c.fmu.file_name().map_or("model.fmu".into(), |f| f.to_string_lossy().into_owned());
        // One copy per distinct FMU file; distinct files with the same name get a prefix.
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
        ssd.push_str(&format!("      <ssd:Component name=\"{}\" type=\"application/x-fmu-sharedlibrary\" source=\"{}\">\n", xml_escape(&c.name), xml_escape(&entry)));
        if let Some(list) = connectors.get(&c.name) {
            ssd.push_str("        <ssd:Connectors>\n");
            for (v, kind, ty) in list {
                ssd.push_str(&format!("          <ssd:Connector name=\"{}\" kind=\"{kind}\"><ssc:{}/></ssd:Connector>\n", xml_escape(v), ty.name()));
            }
            ssd.push_str("        </ssd:Connectors>\n");
        }
        if !c.parameters.is_empty() {
            ssd.push_str(&format!(
                "        <ssd:ParameterBindings>\n          <ssd:ParameterBinding>\n            <ssd:ParameterValues>\n              <ssv:ParameterSet version=\"1.0\" name=\"{}\">\n                <ssv:Parameters>\n",
                xml_escape(&c.name)
            ));
            for (p, v) in &c.parameters {
                ssd.push_str(&format!("                  <ssv:Parameter name=\"{}\">{}</ssv:Parameter>\n", xml_escape(p), value_xml(v)));
            }
            ssd.push_str("                </ssv:Parameters>\n              </ssv:ParameterSet>\n            </ssd:ParameterValues>\n          </ssd:ParameterBinding>\n        </ssd:ParameterBindings>\n");
        }
        ssd.push_str("      </ssd:Component>\n");
    }
    ssd.push_str("    </ssd:Elements>\n    <ssd:Connections>\n");
    for (fe, fv, te, tv, gain) in &connections {
        let open = format!(
            "      <ssd:Connection startElement=\"{}\" startConnector=\"{}\" endElement=\"{}\" endConnector=\"{}\"",
            xml_escape(fe),
            xml_escape(fv),
            xml_escape(te),
            xml_escape(tv)
        );
        match gain {
            Some(g) if *g != 1.0 => ssd.push_str(&format!("{open}>\n        <ssc:LinearTransformation factor=\"{g:?}\" offset=\"0.0\"/>\n      </ssd:Connection>\n")),
            _ => ssd.push_str(&format!("{open}/>\n")),
        }
    }
    ssd.push_str("    </ssd:Connections>\n  </ssd:System>\n");
    ssd.push_str(&format!("  <ssd:DefaultExperiment startTime=\"{:?}\" stopTime=\"{:?}\"/>\n", system.experiment.start, system.experiment.stop));
    ssd.push_str("</ssd:SystemStructureDescription>\n");

    let io = |e: std::io::Error| Error::Io { path: out.to_path_buf(), source: e };
    if let Some(dir) = out.parent().filter(|d| !d.as_os_str().is_empty()) {
        std::fs::create_dir_all(dir).map_err(io)?;
    }
    let mut z = zip::ZipWriter::new(std::fs::File::create(out).map_err(io)?);
    let opts = zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Deflated);
    let zerr = |e: zip::result::ZipError| Error::Other(format!("{}: {e}", out.display()));
    z.start_file("SystemStructure.ssd", opts).map_err(zerr)?;
    z.write_all(ssd.as_bytes()).map_err(io)?;
    for (entry, path) in &packaged {
        let bytes = std::fs::read(path).map_err(|e| Error::Io { path: path.clone(), source: e })?;
        // FMUs are zip files already: store them.
        z.start_file(entry.as_str(), zip::write::SimpleFileOptions::default().compression_method(zip::CompressionMethod::Stored)).map_err(zerr)?;
        z.write_all(&bytes).map_err(io)?;
    }
    z.finish().map_err(zerr)?;
    Ok(())
}

fn flatten(prefix: &str, table: &toml::Table, out: &mut Vec<(String, toml::Value)>) {
    for (k, v) in table {
        let name = if prefix.is_empty() { k.clone() } else { format!("{prefix}.{k}") };
        match v {
            toml::Value::Table(t) => flatten(&name, t, out),
            other => out.push((name, other.clone())),
        }
    }
}

fn typed(v: &toml::Value, ty: VarType) -> Option<Value> {
    match (ty, v) {
        (VarType::Real, toml::Value::Float(x)) => Some(Value::Real(*x)),
        (VarType::Real, toml::Value::Integer(i)) => Some(Value::Real(*i as f64)),
        (VarType::Integer | VarType::Enumeration, toml::Value::Integer(i)) => i32::try_from(*i).ok().map(Value::Integer),
        (VarType::Boolean, toml::Value::Boolean(b)) => Some(Value::Boolean(*b)),
        (VarType::String, toml::Value::String(s)) => Some(Value::String(s.clone())),
        _ => None,
    }
}
