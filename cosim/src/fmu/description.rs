//! modelDescription.xml (FMI 2.0) parsed into a typed struct and checked.
//!
//! Errors are reserved for what makes the FMU unusable or ambiguous for a co-simulation master
//! (wrong FMI version, Model-Exchange only, malformed XML, variables without name/reference/type,
//! duplicate names, out-of-range indices). What lenient exporters commonly omit (InitialUnknowns,
//! an incomplete Outputs list) becomes a warning so the FMU still loads.

use crate::error::{Error, Result};
use quick_xml::events::attributes::Attributes;
use quick_xml::events::Event;
use std::borrow::Cow;
use std::collections::{HashMap, HashSet};

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
    Independent,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum VarType {
    Real,
    Integer,
    Boolean,
    String,
    Enumeration,
}

impl VarType {
    pub fn name(self) -> &'static str {
        match self {
            VarType::Real => "Real",
            VarType::Integer => "Integer",
            VarType::Boolean => "Boolean",
            VarType::String => "String",
            VarType::Enumeration => "Enumeration",
        }
    }
}

macro_rules! names {
    ($t:ty { $($v:ident = $s:literal),* }) => {
        impl $t {
            pub fn name(self) -> &'static str { match self { $(Self::$v => $s),* } }
            fn parse(s: &str) -> Option<Self> { match s { $($s => Some(Self::$v),)* _ => None } }
        }
    };
}
names!(Causality { Parameter = "parameter", CalculatedParameter = "calculatedParameter", Input = "input", Output = "output", Local = "local", Independent = "independent" });
names!(Variability { Constant = "constant", Fixed = "fixed", Tunable = "tunable", Discrete = "discrete", Continuous = "continuous" });
names!(Initial { Exact = "exact", Approx = "approx", Calculated = "calculated" });

#[derive(Debug, Clone, PartialEq)]
pub struct ScalarVariable {
    pub name: String,
    pub value_reference: u32,
    pub description: Option<String>,
    pub causality: Causality,
    pub variability: Variability,
    pub initial: Option<Initial>,
    pub ty: VarType,
    /// The unit in effect: the variable's own, else its declaredType's.
    pub unit: Option<String>,
    pub declared_type: Option<String>,
    /// The start value as written (typed on use).
    pub start: Option<String>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    /// `derivative` attribute: 1-based index of the state this variable is the derivative of.
    pub derivative: Option<usize>,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct CoSimulation {
    pub model_identifier: String,
    pub needs_execution_tool: bool,
    pub can_handle_variable_communication_step_size: bool,
    pub can_interpolate_inputs: bool,
    pub max_output_derivative_order: u32,
    pub can_run_asynchronuously: bool,
    pub can_be_instantiated_only_once_per_process: bool,
    pub can_not_use_memory_management_functions: bool,
    pub can_get_and_set_fmu_state: bool,
    pub can_serialize_fmu_state: bool,
    pub provides_directional_derivative: bool,
}

#[derive(Debug, Clone, Default, PartialEq)]
pub struct DefaultExperiment {
    pub start_time: Option<f64>,
    pub stop_time: Option<f64>,
    pub tolerance: Option<f64>,
    pub step_size: Option<f64>,
}

/// An entry of ModelStructure: `index` is 1-based into ModelVariables.
#[derive(Debug, Clone, PartialEq)]
pub struct Unknown {
    pub index: usize,
    /// `None`: attribute absent (depends on everything); `Some(vec![])`: on nothing.
    pub dependencies: Option<Vec<usize>>,
}

#[derive(Debug, Clone, PartialEq)]
pub struct ModelDescription {
    pub fmi_version: String,
    pub model_name: String,
    pub guid: String,
    pub description: Option<String>,
    pub generation_tool: Option<String>,
    pub author: Option<String>,
    pub co_simulation: CoSimulation,
    pub has_model_exchange: bool,
    pub default_experiment: DefaultExperiment,
    pub variables: Vec<ScalarVariable>,
    pub outputs: Vec<Unknown>,
    pub derivatives: Vec<Unknown>,
    pub initial_unknowns: Option<Vec<Unknown>>,
    pub log_categories: Vec<String>,
    /// Deviations from the standard that do not prevent use.
    pub warnings: Vec<String>,
}

impl ModelDescription {
    pub fn variable(&self, name: &str) -> Option<&ScalarVariable> {
        self.variables.iter().find(|v| v.name == name)
    }

    /// Parses and checks a modelDescription.xml; `file` names it in error messages.
    pub fn parse(xml: &str, file: &str) -> Result<Self> {
        let err = |problem: String| Error::Description { file: file.to_string(), problem };
        let raw = read_raw(xml).map_err(err)?;
        build(raw).map_err(err)
    }
}

/// Element attributes, borrowed from the document where it has no escapes: a handful per
/// element, so a list (no hashing, one allocation per element) rather than a map. A 100 000
/// variable description allocated two strings per attribute before, and spent half its parse
/// time in malloc and free.
#[derive(Default)]
struct Attrs<'a>(Vec<(&'a str, Cow<'a, str>)>);

impl Attrs<'_> {
    fn get(&self, key: &str) -> Option<&str> {
        self.0.iter().find(|(k, _)| *k == key).map(|(_, v)| v.as_ref())
    }
    fn owned(&self, key: &str) -> Option<String> {
        self.get(key).map(str::to_string)
    }
}

#[derive(Default)]
struct RawVariable<'a> {
    attrs: Attrs<'a>,
    line: usize,
    ty: Option<(VarType, Attrs<'a>)>,
}

#[derive(Default)]
struct Raw<'a> {
    root: Option<Attrs<'a>>,
    co_simulation: Option<Attrs<'a>>,
    model_exchange: bool,
    default_experiment: Option<Attrs<'a>>,
    /// SimpleType name -> (type, attributes of the type element)
    simple_types: HashMap<String, (VarType, Attrs<'a>)>,
    /// Enumeration SimpleType name -> its item values.
    enumeration_items: HashMap<String, Vec<i64>>,
    variables: Vec<RawVariable<'a>>,
    outputs: Option<Vec<(Attrs<'a>, usize)>>,
    derivatives: Vec<(Attrs<'a>, usize)>,
    initial_unknowns: Option<Vec<(Attrs<'a>, usize)>>,
    log_categories: Vec<String>,
}

/// `part` as a slice of `whole` when it lies inside it (no UTF-8 validation: `whole` is valid,
/// and `get` checks the boundaries). The reader reads from the document without copying, so
/// its events and their attributes lie inside it.
fn inside<'a>(whole: &'a str, part: &[u8]) -> Option<&'a str> {
    let start = (part.as_ptr() as usize).checked_sub(whole.as_ptr() as usize)?;
    whole.get(start..start.checked_add(part.len())?)
}

fn attrs_of<'a>(text: &'a str, name_len: usize, line: usize) -> std::result::Result<Attrs<'a>, String> {
    let mut out = Attrs(Vec::with_capacity(6));
    for a in Attributes::new(text, name_len) {
        let a = a.map_err(|e| format!("malformed attribute near line {line}: {e}"))?;
        let key = inside(text, a.key.as_ref()).ok_or_else(|| format!("malformed attribute name near line {line}"))?;
        let value = match inside(text, &a.value) {
            Some(v) if !v.contains('&') => Cow::Borrowed(v),
            _ => a.unescape_value().map_err(|e| format!("malformed attribute '{key}' near line {line}: {e}"))?,
        };
        out.0.push((key, value));
    }
    Ok(out)
}

fn var_type(tag: &str) -> Option<VarType> {
    match tag {
        "Real" => Some(VarType::Real),
        "Integer" => Some(VarType::Integer),
        "Boolean" => Some(VarType::Boolean),
        "String" => Some(VarType::String),
        "Enumeration" => Some(VarType::Enumeration),
        _ => None,
    }
}

/// First pass: XML events into raw attribute maps, with the element path as context.
fn read_raw(xml: &str) -> std::result::Result<Raw<'_>, String> {
    let mut reader = quick_xml::Reader::from_str(xml);
    reader.config_mut().check_end_names = true;
    let mut raw = Raw::default();
    let mut stack: Vec<&str> = Vec::new();
    let mut simple_type_name: Option<String> = None;
    // Line numbers for messages, counted from the previous position on (positions only grow), so
    // the whole file is scanned once: counting from the start per element was quadratic.
    let (mut counted_to, mut counted_line) = (0usize, 1usize);
    let mut line_at = |pos: u64| {
        let pos = (pos as usize).min(xml.len());
        if pos < counted_to {
            (counted_to, counted_line) = (0, 1);
        }
        counted_line += xml.as_bytes()[counted_to..pos].iter().filter(|&&b| b == b'\n').count();
        counted_to = pos;
        counted_line
    };
    loop {
        let pos = reader.buffer_position();
        let event = match reader.read_event() {
            Ok(e) => e,
            Err(e) => return Err(format!("malformed XML near line {}: {e}", line_at(reader.error_position()))),
        };
        let (e, empty) = match &event {
            Event::Start(e) => (e, false),
            Event::Empty(e) => (e, true),
            Event::End(_) => {
                let tag = stack.pop();
                if tag == Some("SimpleType") {
                    simple_type_name = None;
                }
                continue;
            }
            Event::Eof => break,
            _ => continue,
        };
        let line = line_at(pos);
        let text = inside(xml, e).ok_or_else(|| format!("line {line}: internal: an element outside the document"))?;
        let name_len = e.name().as_ref().len();
        let tag = text.get(..name_len).ok_or_else(|| format!("line {line}: malformed element name"))?;
        let parent = stack.last().copied();
        let attrs = attrs_of(text, name_len, line)?;
        match (parent, tag) {
            (None, "fmiModelDescription") => raw.root = Some(attrs),
            (None, other) => return Err(format!("the root element is <{other}>, not <fmiModelDescription>")),
            (Some("fmiModelDescription"), "CoSimulation") => raw.co_simulation = Some(attrs),
            (Some("fmiModelDescription"), "ModelExchange") => raw.model_exchange = true,
            (Some("fmiModelDescription"), "DefaultExperiment") => raw.default_experiment = Some(attrs),
            (Some("LogCategories"), "Category") => raw.log_categories.extend(attrs.owned("name")),
            (Some("TypeDefinitions"), "SimpleType") => simple_type_name = attrs.owned("name"),
            (Some("Enumeration"), "Item") => {
                if let (Some(name), Some(v)) = (&simple_type_name, attrs.get("value")) {
                    let v = v.trim().parse::<i64>().map_err(|_| format!("line {line}: enumeration '{name}': item value=\"{v}\" is not an integer"))?;
                    raw.enumeration_items.entry(name.clone()).or_default().push(v);
                }
            }
            (Some("SimpleType"), t) => {
                if let (Some(name), Some(ty)) = (&simple_type_name, var_type(t)) {
                    raw.simple_types.insert(name.clone(), (ty, attrs));
                }
            }
            (Some("ModelVariables"), "ScalarVariable") => raw.variables.push(RawVariable { attrs, line, ty: None }),
            (Some("ScalarVariable"), t) => {
                if let Some(ty) = var_type(t) {
                    let v = raw.variables.last_mut().expect("ScalarVariable is open");
                    if v.ty.is_some() {
                        return Err(format!("line {line}: variable '{}' has more than one type element", v.attrs.get("name").map_or("?", |s| s)));
                    }
                    v.ty = Some((ty, attrs));
                }
            }
            (Some("ModelStructure"), "Outputs") => raw.outputs = Some(Vec::new()),
            (Some("ModelStructure"), "InitialUnknowns") => raw.initial_unknowns = Some(Vec::new()),
            (Some("Outputs"), "Unknown") => raw.outputs.get_or_insert_with(Vec::new).push((attrs, line)),
            (Some("Derivatives"), "Unknown") => raw.derivatives.push((attrs, line)),
            (Some("InitialUnknowns"), "Unknown") => raw.initial_unknowns.get_or_insert_with(Vec::new).push((attrs, line)),
            _ => {}
        }
        if !empty {
            stack.push(tag);
        }
    }
    if !stack.is_empty() {
        return Err(format!("malformed XML: the document ends inside <{}>", stack.last().unwrap()));
    }
    if raw.root.is_none() {
        return Err("no <fmiModelDescription> element (empty or not a model description)".into());
    }
    Ok(raw)
}

fn parse_bool(attrs: &Attrs<'_>, key: &str, what: &str) -> std::result::Result<bool, String> {
    match attrs.get(key) {
        None => Ok(false),
        Some("true") | Some("1") => Ok(true),
        Some("false") | Some("0") => Ok(false),
        Some(other) => Err(format!("{what}: {key}=\"{other}\" is not a boolean")),
    }
}

fn parse_f64(attrs: &Attrs<'_>, key: &str, what: &str) -> std::result::Result<Option<f64>, String> {
    attrs.get(key).map(|s| s.trim().parse::<f64>().map_err(|_| format!("{what}: {key}=\"{s}\" is not a number"))).transpose()
}

fn parse_unknowns(list: &[(Attrs<'_>, usize)], section: &str, n: usize) -> std::result::Result<Vec<Unknown>, String> {
    let index_ok = |i: usize, line: usize| {
        if i == 0 || i > n {
            Err(format!("line {line}: ModelStructure/{section}: index {i} is outside 1..={n} (the number of ScalarVariables)"))
        } else {
            Ok(i)
        }
    };
    list.iter()
        .map(|(a, line)| {
            let index = a
                .get("index")
                .ok_or_else(|| format!("line {line}: ModelStructure/{section}: <Unknown> without index"))?
                .trim()
                .parse::<usize>()
                .map_err(|_| format!("line {line}: ModelStructure/{section}: index is not a positive integer"))?;
            let index = index_ok(index, *line)?;
            let dependencies = match a.get("dependencies") {
                None => None,
                Some(d) => Some(
                    d.split_whitespace()
                        .map(|t| {
                            t.parse::<usize>()
                                .map_err(|_| format!("line {line}: ModelStructure/{section}: dependency '{t}' is not an index"))
                                .and_then(|i| index_ok(i, *line))
                        })
                        .collect::<std::result::Result<Vec<_>, _>>()?,
                ),
            };
            Ok(Unknown { index, dependencies })
        })
        .collect()
}

/// Second pass: typed values and the checks of the standard that a master relies on.
fn build(raw: Raw<'_>) -> std::result::Result<ModelDescription, String> {
    let root = raw.root.expect("checked in read_raw");
    let fmi_version = root.owned("fmiVersion").ok_or("<fmiModelDescription> has no fmiVersion attribute")?;
    match fmi_version.trim() {
        "2.0" => {}
        v if v.starts_with('1') => return Err(format!("fmiVersion=\"{v}\": FMI 1.0 is not supported; this harness imports FMI 2.0 co-simulation FMUs")),
        v if v.starts_with('3') => return Err(format!("fmiVersion=\"{v}\": FMI 3.0 is not supported; this harness imports FMI 2.0 co-simulation FMUs")),
        v => return Err(format!("fmiVersion=\"{v}\" is not FMI 2.0")),
    }
    let model_name = root.owned("modelName").ok_or("<fmiModelDescription> has no modelName attribute")?;
    let guid = root.owned("guid").ok_or("<fmiModelDescription> has no guid attribute")?;
    let cs = match raw.co_simulation {
        Some(a) => a,
        None if raw.model_exchange => {
            return Err(format!("'{model_name}' is a Model Exchange FMU only (no <CoSimulation> element); this harness runs co-simulation FMUs"));
        }
        None => return Err(format!("'{model_name}' declares neither <CoSimulation> nor <ModelExchange>")),
    };
    let what = "<CoSimulation>";
    let model_identifier = cs.owned("modelIdentifier").ok_or("<CoSimulation> has no modelIdentifier attribute")?;
    if model_identifier.is_empty() || model_identifier.contains(['/', '\\']) || model_identifier.contains("..") {
        return Err(format!("<CoSimulation> modelIdentifier=\"{model_identifier}\" is not a valid library name"));
    }
    let co_simulation = CoSimulation {
        model_identifier,
        needs_execution_tool: parse_bool(&cs, "needsExecutionTool", what)?,
        can_handle_variable_communication_step_size: parse_bool(&cs, "canHandleVariableCommunicationStepSize", what)?,
        can_interpolate_inputs: parse_bool(&cs, "canInterpolateInputs", what)?,
        max_output_derivative_order: match cs.get("maxOutputDerivativeOrder") {
            None => 0,
            Some(s) => s.trim().parse().map_err(|_| format!("{what}: maxOutputDerivativeOrder=\"{s}\" is not a non-negative integer"))?,
        },
        can_run_asynchronuously: parse_bool(&cs, "canRunAsynchronuously", what)?,
        can_be_instantiated_only_once_per_process: parse_bool(&cs, "canBeInstantiatedOnlyOncePerProcess", what)?,
        can_not_use_memory_management_functions: parse_bool(&cs, "canNotUseMemoryManagementFunctions", what)?,
        can_get_and_set_fmu_state: parse_bool(&cs, "canGetAndSetFMUstate", what)?,
        can_serialize_fmu_state: parse_bool(&cs, "canSerializeFMUstate", what)?,
        provides_directional_derivative: parse_bool(&cs, "providesDirectionalDerivative", what)?,
    };
    let default_experiment = match &raw.default_experiment {
        None => DefaultExperiment::default(),
        Some(a) => {
            let w = "<DefaultExperiment>";
            DefaultExperiment {
                start_time: parse_f64(a, "startTime", w)?,
                stop_time: parse_f64(a, "stopTime", w)?,
                tolerance: parse_f64(a, "tolerance", w)?,
                step_size: parse_f64(a, "stepSize", w)?,
            }
        }
    };

    let mut warnings = Vec::new();
    let mut variables = Vec::with_capacity(raw.variables.len());
    let mut names: HashSet<&str> = HashSet::with_capacity(raw.variables.len());
    for (i, rv) in raw.variables.iter().enumerate() {
        let line = rv.line;
        let name = rv.attrs.get("name").ok_or_else(|| format!("line {line}: ScalarVariable #{} has no name", i + 1))?;
        // Formatted only for a message: one format per variable was a tenth of the parse.
        let what = || format!("line {line}: variable '{name}'");
        if !names.insert(name) {
            return Err(format!("{}: the name is used by more than one ScalarVariable", what()));
        }
        let vr_text = rv.attrs.get("valueReference").ok_or_else(|| format!("{} has no valueReference", what()))?;
        let value_reference = vr_text.trim().parse::<u32>().map_err(|_| format!("{}: valueReference=\"{vr_text}\" is not an unsigned integer", what()))?;
        let causality = match rv.attrs.get("causality") {
            None => Causality::Local,
            Some(s) => Causality::parse(s).ok_or_else(|| format!("{}: causality=\"{s}\" is not an FMI 2.0 causality", what()))?,
        };
        let variability = match rv.attrs.get("variability") {
            None => Variability::Continuous,
            Some(s) => Variability::parse(s).ok_or_else(|| format!("{}: variability=\"{s}\" is not an FMI 2.0 variability", what()))?,
        };
        let initial = match rv.attrs.get("initial") {
            None => None,
            Some(s) => Some(Initial::parse(s).ok_or_else(|| format!("{}: initial=\"{s}\" is not exact, approx or calculated", what()))?),
        };
        let (ty, tattrs) = rv.ty.as_ref().map(|(t, a)| (*t, a)).ok_or_else(|| format!("{} has no type element (Real, Integer, Boolean, String or Enumeration)", what()))?;
        let declared_type = tattrs.owned("declaredType");
        let declared = declared_type.as_ref().and_then(|d| raw.simple_types.get(d));
        if let Some(d) = &declared_type
            && declared.is_none()
        {
            return Err(format!("{}: declaredType=\"{d}\" is not defined in <TypeDefinitions>", what()));
        }
        let inherited = |key: &str| tattrs.get(key).or_else(|| declared.and_then(|(_, a)| a.get(key)));
        let unit = if ty == VarType::Real { inherited("unit").map(str::to_string) } else { None };
        let num = |key: &str| -> std::result::Result<Option<f64>, String> {
            inherited(key).map(|s| s.trim().parse::<f64>().map_err(|_| format!("{}: {key}=\"{s}\" is not a number", what()))).transpose()
        };
        // An enumeration's range defaults to its type's items (FMI 2.0 section 2.2.3).
        let items = declared_type.as_ref().and_then(|d| raw.enumeration_items.get(d)).filter(|_| ty == VarType::Enumeration);
        let min = num("min")?.or_else(|| items.and_then(|i| i.iter().min()).map(|&v| v as f64));
        let max = num("max")?.or_else(|| items.and_then(|i| i.iter().max()).map(|&v| v as f64));
        let start = tattrs.owned("start");
        if ty == VarType::Real && variability == Variability::Discrete && causality != Causality::Parameter {
            // Allowed by FMI 2.0; nothing to check.
        }
        if ty != VarType::Real && variability == Variability::Continuous {
            return Err(format!("{}: a {} variable cannot be continuous (FMI 2.0 allows that for Real only)", what(), ty.name()));
        }
        if causality == Causality::Parameter && !matches!(variability, Variability::Fixed | Variability::Tunable) {
            return Err(format!("{}: a parameter must be fixed or tunable, not {}", what(), variability.name()));
        }
        if matches!(causality, Causality::Input | Causality::Parameter) && start.is_none() {
            return Err(format!("{}: a {} must have a start value", what(), causality.name()));
        }
        let derivative = match tattrs.get("derivative") {
            None => None,
            Some(s) => Some(s.trim().parse::<usize>().map_err(|_| format!("{}: derivative=\"{s}\" is not an index", what()))?),
        };
        variables.push(ScalarVariable {
            name: name.to_string(),
            value_reference,
            description: rv.attrs.owned("description"),
            causality,
            variability,
            initial,
            ty,
            unit,
            declared_type,
            start,
            min,
            max,
            derivative,
        });
    }
    let n = variables.len();
    let outputs = match &raw.outputs {
        Some(list) => parse_unknowns(list, "Outputs", n)?,
        None => Vec::new(),
    };
    let derivatives = parse_unknowns(&raw.derivatives, "Derivatives", n)?;
    let initial_unknowns = raw.initial_unknowns.as_ref().map(|l| parse_unknowns(l, "InitialUnknowns", n)).transpose()?;

    for u in &outputs {
        let v = &variables[u.index - 1];
        if v.causality != Causality::Output {
            return Err(format!("ModelStructure/Outputs lists '{}' (index {}), whose causality is {}, not output", v.name, u.index, v.causality.name()));
        }
    }
    let listed: HashSet<usize> = outputs.iter().map(|u| u.index).collect();
    let unlisted: Vec<&str> =
        variables.iter().enumerate().filter(|(i, v)| v.causality == Causality::Output && !listed.contains(&(i + 1))).map(|(_, v)| v.name.as_str()).collect();
    if !unlisted.is_empty() {
        warnings.push(format!("ModelStructure/Outputs does not list the output(s) {}; assuming they may depend on every input", unlisted.join(", ")));
    }
    // Outputs with initial calculated/approx must be InitialUnknowns (FMI 2.0 section 2.2.8).
    let needs_initial: Vec<&str> = variables
        .iter()
        .filter(|v| v.causality == Causality::Output && v.initial != Some(Initial::Exact) && v.variability != Variability::Constant)
        .map(|v| v.name.as_str())
        .collect();
    match &initial_unknowns {
        None if !needs_initial.is_empty() => warnings.push(format!(
            "ModelStructure has no <InitialUnknowns> although {} must be listed there (lenient exporter); loading anyway",
            needs_initial.join(", ")
        )),
        _ => {}
    }
    Ok(ModelDescription {
        fmi_version,
        model_name,
        guid,
        description: root.owned("description"),
        generation_tool: root.owned("generationTool"),
        author: root.owned("author"),
        co_simulation,
        has_model_exchange: raw.model_exchange,
        default_experiment,
        variables,
        outputs,
        derivatives,
        initial_unknowns,
        log_categories: raw.log_categories,
        warnings,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    fn one_variable(attributes: &str) -> String {
        format!(
            "<?xml version=\"1.0\"?>\n<fmiModelDescription fmiVersion=\"2.0\" modelName=\"M\" guid=\"{{g}}\">\n<CoSimulation modelIdentifier=\"M\"/>\n<ModelVariables>\n<ScalarVariable {attributes} valueReference=\"1\" causality=\"parameter\" variability=\"fixed\"><Real start=\"1.5\" unit=\"N&#183;m\"/></ScalarVariable>\n</ModelVariables>\n<ModelStructure/>\n</fmiModelDescription>\n"
        )
    }

    /// Attribute values are borrowed from the document unless they hold escapes: both kinds must
    /// come out as the text they stand for.
    #[test]
    fn escaped_and_plain_attribute_values_read_as_their_text() {
        let md = ModelDescription::parse(&one_variable("name=\"a&amp;b.&quot;x&quot;\" description=\"k &lt; 2, plain\""), "t").unwrap();
        let v = &md.variables[0];
        assert_eq!(v.name, "a&b.\"x\"");
        assert_eq!(v.description.as_deref(), Some("k < 2, plain"));
        assert_eq!(v.unit.as_deref(), Some("N\u{b7}m"));
        assert_eq!((v.start.as_deref(), v.value_reference), (Some("1.5"), 1));
        assert_eq!(md.guid, "{g}");
        let e = ModelDescription::parse(&one_variable("name=\"p&bogus;\""), "t").unwrap_err().to_string();
        assert!(e.contains("malformed attribute 'name' near line 5"), "{e}");
    }
}
