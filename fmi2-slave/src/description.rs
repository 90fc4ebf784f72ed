//! modelDescription.xml, written with quick-xml from the model's variable table, and the GUID
//! derived from the same table (so XML and binary can only agree if they describe one interface).

use crate::logging::Category;
use crate::model::Model;
use crate::structure::derive;
use crate::units::base_units;
use crate::variable::{Access, Causality, Initial, ScalarType, Variability, Variable};
use quick_xml::Writer;
use quick_xml::events::{BytesDecl, BytesEnd, BytesStart, Event};

/// `{xxxxxxxx-...}`: a name-based (v5) UUID of the model's interface.
pub fn guid<M: Model>() -> String {
    let mut text = format!("{}|state{}|", M::NAME, M::STATE_VERSION);
    for v in M::variables() {
        text.push_str(&format!("{}:{:?}:{:?}:{:?}:{:?}:{:?};", v.name, v.scalar_type(), v.causality, v.variability, v.initial, v.unit));
    }
    let namespace = uuid::Uuid::NAMESPACE_OID;
    format!("{{{}}}", uuid::Uuid::new_v5(&namespace, text.as_bytes()))
}

fn causality_name(c: Causality) -> &'static str {
    match c {
        Causality::Parameter => "parameter",
        Causality::CalculatedParameter => "calculatedParameter",
        Causality::Input => "input",
        Causality::Output => "output",
        Causality::Local => "local",
    }
}

fn variability_name(v: Variability) -> &'static str {
    match v {
        Variability::Constant => "constant",
        Variability::Fixed => "fixed",
        Variability::Tunable => "tunable",
        Variability::Discrete => "discrete",
        Variability::Continuous => "continuous",
    }
}

fn initial_name(i: Initial) -> &'static str {
    match i {
        Initial::Exact => "exact",
        Initial::Approx => "approx",
        Initial::Calculated => "calculated",
    }
}

/// Shortest text that parses back to the same f64.
pub fn real_text(x: f64) -> String {
    format!("{x:?}")
}

/// Checks the table against the standard's rules that the type system cannot express.
pub fn check_table<M: Model>(variables: &[Variable<M>]) -> Result<(), String> {
    let mut seen = std::collections::HashSet::new();
    for v in variables {
        if !seen.insert(v.name) {
            return Err(format!("{}: variable '{}' is declared twice", M::NAME, v.name));
        }
        let valid_name = v.name.split('.').all(|part| {
            let mut chars = part.chars();
            chars.next().is_some_and(|c| c.is_ascii_alphabetic() || c == '_') && chars.all(|c| c.is_ascii_alphanumeric() || c == '_')
        });
        if !valid_name {
            return Err(format!("{}: '{}' is not a structured FMI name (identifiers separated by '.')", M::NAME, v.name));
        }
        if let Some(unit) = v.unit {
            base_units(unit).ok_or_else(|| format!("{}: unit '{unit}' of '{}' is not in the unit table (fmi2-slave/src/units.rs)", M::NAME, v.name))?;
        }
        if v.causality == Causality::Input && v.scalar_type() != ScalarType::Real && v.variability == Variability::Continuous {
            return Err(format!("{}: input '{}' must be discrete: only Real variables are continuous", M::NAME, v.name));
        }
    }
    Ok(())
}

fn join(indices: impl IntoIterator<Item = usize>) -> String {
    indices.into_iter().map(|i| i.to_string()).collect::<Vec<_>>().join(" ")
}

type Xml = Writer<Vec<u8>>;

fn empty(w: &mut Xml, name: &str, attrs: &[(&str, String)]) -> Result<(), String> {
    let mut e = BytesStart::new(name);
    for (k, v) in attrs {
        e.push_attribute((*k, v.as_str()));
    }
    w.write_event(Event::Empty(e)).map_err(|e| e.to_string())
}

fn open(w: &mut Xml, name: &str, attrs: &[(&str, String)]) -> Result<(), String> {
    let mut e = BytesStart::new(name);
    for (k, v) in attrs {
        e.push_attribute((*k, v.as_str()));
    }
    w.write_event(Event::Start(e)).map_err(|e| e.to_string())
}

fn close(w: &mut Xml, name: &str) -> Result<(), String> {
    w.write_event(Event::End(BytesEnd::new(name))).map_err(|e| e.to_string())
}

/// The complete modelDescription.xml.
pub fn model_description<M: Model>() -> Result<String, String> {
    let variables = M::variables();
    check_table(&variables)?;
    let start_model = M::default();
    let mut w = Writer::new_with_indent(Vec::new(), b' ', 2);
    w.write_event(Event::Decl(BytesDecl::new("1.0", Some("UTF-8"), None))).map_err(|e| e.to_string())?;
    open(
        &mut w,
        "fmiModelDescription",
        &[
            ("fmiVersion", "2.0".into()),
            ("modelName", M::NAME.into()),
            ("guid", guid::<M>()),
            ("description", M::DESCRIPTION.into()),
            ("generationTool", format!("fmi2-slave {}", env!("CARGO_PKG_VERSION"))),
            ("variableNamingConvention", "structured".into()),
            ("numberOfEventIndicators", "0".into()),
        ],
    )?;
    empty(
        &mut w,
        "CoSimulation",
        &[
            ("modelIdentifier", M::NAME.into()),
            ("needsExecutionTool", "false".into()),
            ("canHandleVariableCommunicationStepSize", "true".into()),
            ("canInterpolateInputs", "false".into()),
            ("maxOutputDerivativeOrder", "0".into()),
            ("canRunAsynchronuously", "false".into()),
            ("canBeInstantiatedOnlyOncePerProcess", "false".into()),
            ("canNotUseMemoryManagementFunctions", "true".into()),
            ("canGetAndSetFMUstate", "true".into()),
            ("canSerializeFMUstate", "true".into()),
            ("providesDirectionalDerivative", "false".into()),
        ],
    )?;

    let mut units: Vec<&str> = variables.iter().filter_map(|v| v.unit).collect();
    units.sort();
    units.dedup();
    if !units.is_empty() {
        open(&mut w, "UnitDefinitions", &[])?;
        for unit in units {
            open(&mut w, "Unit", &[("name", unit.into())])?;
            let exponents = base_units(unit).unwrap_or_default();
            let attrs: Vec<(&str, String)> = exponents.iter().filter(|(_, e)| *e != 0).map(|(k, e)| (*k, e.to_string())).collect();
            empty(&mut w, "BaseUnit", &attrs)?;
            close(&mut w, "Unit")?;
        }
        close(&mut w, "UnitDefinitions")?;
    }

    open(&mut w, "LogCategories", &[])?;
    for c in Category::ALL {
        empty(&mut w, "Category", &[("name", c.name().into()), ("description", c.description().into())])?;
    }
    close(&mut w, "LogCategories")?;

    empty(&mut w, "DefaultExperiment", &[("startTime", "0.0".into()), ("stopTime", real_text(M::DEFAULT_STOP)), ("stepSize", real_text(M::DEFAULT_STEP))])?;

    open(&mut w, "ModelVariables", &[])?;
    for (vr, v) in variables.iter().enumerate() {
        let mut attrs = vec![("name", v.name.to_string()), ("valueReference", vr.to_string()), ("description", v.description.to_string()), ("causality", causality_name(v.causality).into()), ("variability", variability_name(v.variability).into())];
        if let Some(i) = v.initial {
            attrs.push(("initial", initial_name(i).into()));
        }
        open(&mut w, "ScalarVariable", &attrs)?;
        let mut type_attrs: Vec<(&str, String)> = Vec::new();
        if let Some(u) = v.unit {
            type_attrs.push(("unit", u.into()));
        }
        let bound = |x: f64| if v.scalar_type() == ScalarType::Integer { format!("{}", x as i64) } else { real_text(x) };
        if v.scalar_type() != ScalarType::Boolean {
            if let Some(lo) = v.min {
                type_attrs.push(("min", bound(lo)));
            }
            if let Some(hi) = v.max {
                type_attrs.push(("max", bound(hi)));
            }
        }
        if v.has_start() {
            let start = match v.access {
                Access::Real { get, .. } => real_text(get(&start_model)),
                Access::Integer { get, .. } => get(&start_model).to_string(),
                Access::Boolean { get, .. } => get(&start_model).to_string(),
            };
            type_attrs.push(("start", start));
        }
        empty(&mut w, v.scalar_type().xml_name(), &type_attrs)?;
        close(&mut w, "ScalarVariable")?;
    }
    close(&mut w, "ModelVariables")?;

    open(&mut w, "ModelStructure", &[])?;
    // Indices are 1-based; `dependencies` is always written, "" included: without the attribute
    // an unknown would depend on every known.
    let structure = derive(&variables)?;
    let outputs: Vec<usize> = (0..variables.len()).filter(|&i| variables[i].causality == Causality::Output).collect();
    if !outputs.is_empty() {
        open(&mut w, "Outputs", &[])?;
        for &i in &outputs {
            empty(&mut w, "Unknown", &[("index", (i + 1).to_string()), ("dependencies", join(structure.direct[i].iter().map(|j| j + 1)))])?;
        }
        close(&mut w, "Outputs")?;
    }
    // Initial unknowns: outputs and calculated parameters computed at initialisation; they depend
    // on the inputs that move them then and on every parameter (the initial state is computed
    // from them).
    let parameters: Vec<usize> = (0..variables.len()).filter(|&i| variables[i].causality == Causality::Parameter && variables[i].variability != Variability::Constant).collect();
    let initial_unknowns: Vec<usize> = (0..variables.len())
        .filter(|&i| {
            let v = &variables[i];
            (v.causality == Causality::Output && v.effective_initial() != Some(Initial::Exact)) || v.causality == Causality::CalculatedParameter
        })
        .collect();
    if !initial_unknowns.is_empty() {
        open(&mut w, "InitialUnknowns", &[])?;
        for &i in &initial_unknowns {
            let mut d: Vec<usize> = structure.initial[i].iter().chain(&parameters).map(|j| j + 1).collect();
            d.sort_unstable();
            d.dedup();
            empty(&mut w, "Unknown", &[("index", (i + 1).to_string()), ("dependencies", join(d))])?;
        }
        close(&mut w, "InitialUnknowns")?;
    }
    close(&mut w, "ModelStructure")?;
    close(&mut w, "fmiModelDescription")?;
    String::from_utf8(w.into_inner()).map_err(|e| e.to_string())
}
