//! The system description (TOML): FMU instances with parameter values, built-in signal sources,
//! connections by variable name, experiment (step, stop time, master algorithm, order) and the
//! recorded outputs. `System::load` parses it; `check` resolves every name against the model
//! descriptions and reports problems naming the file, instance and variable.
//!
//! ```toml
//! name = "example"
//! [experiment]
//! stop = 10.0            # s
//! step = 1e-3            # s, communication step
//! algorithm = "gauss-seidel"   # or "jacobi"
//! order = ["src", "a", "b"]    # Gauss-Seidel order (default: upstream first)
//! [instances.a]
//! fmu = "a.fmu"          # relative to this file, else found by name on the FMU search path (fmu::locate)
//! parameters = { k = 2.0, "seat.f_ns" = 1.5 }
//! [signals.src]          # built-in source: outputs src.y and src.dy
//! kind = "sine"
//! amplitude = 0.01
//! frequency = 2.0        # Hz
//! unit = "m"
//! [[connections]]
//! from = "src.y"
//! to = "a.u"
//! [output]
//! record = ["a.y"]       # default: every connection source
//! csv = "out.csv"        # relative to this file (or --out)
//! summary = "out.toml"
//! statistics_from = 2.0  # s: summary statistics leave out the start transient
//! every = 1              # record every n-th communication point
//! ```

use crate::error::{Error, Result};
use crate::fmu::{Causality, ModelDescription, VarType, Variability};
use crate::source::SignalSpec;
use serde::Deserialize;
use std::collections::{BTreeMap, HashMap};
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Algorithm {
    /// All FMUs step from the outputs of the previous communication point (parallelisable).
    Jacobi,
    /// FMUs step in order; each sees the outputs its upstream FMUs produced in this step.
    GaussSeidel,
}

fn default_true() -> bool {
    true
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Experiment {
    #[serde(default)]
    pub start: f64,
    pub stop: f64,
    pub step: f64,
    #[serde(default = "default_algorithm")]
    pub algorithm: Algorithm,
    pub order: Option<Vec<String>>,
    /// Pass first-order input derivatives to FMUs that declare canInterpolateInputs.
    #[serde(default = "default_true")]
    pub extrapolate_inputs: bool,
    pub tolerance: Option<f64>,
}

fn default_algorithm() -> Algorithm {
    Algorithm::GaussSeidel
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct InstanceSpec {
    pub fmu: PathBuf,
    #[serde(default)]
    pub parameters: toml::Table,
    /// A parameter file (TOML, relative to this file): its `[parameters]` table gives start
    /// values, e.g. the machine `harness calibrate` fitted; `parameters` and `--set` override it.
    /// Its `[provenance]` table is for the reader. Read at parse time, merged into `parameters`.
    pub parameter_file: Option<PathBuf>,
    /// Print the FMU's fmi2OK log messages and switch its debug logging on.
    #[serde(default)]
    pub verbose: bool,
    /// Run the FMU in a child process (`harness fmu-proxy`): a crash of its binary becomes an
    /// error of this instance instead of ending the master.
    #[serde(default)]
    pub out_of_process: bool,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ConnectionSpec {
    pub from: String,
    pub to: String,
    /// Multiplies the value (Real only): for a supplier FMU with another sign convention.
    pub gain: Option<f64>,
}

#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSpec {
    pub record: Option<Vec<String>>,
    pub csv: Option<PathBuf>,
    pub summary: Option<PathBuf>,
    /// Record every n-th communication point.
    pub every: Option<usize>,
    /// The summary's statistics use t >= this time (s), to leave out the start transient.
    pub statistics_from: Option<f64>,
    /// ISO 2631-1 evaluation of recorded accelerations.
    #[serde(default)]
    pub evaluate: Vec<crate::evaluate::EvaluateSpec>,
    /// Figures per segment of the run (a stretch over which one recorded output keeps its value).
    pub segments: Option<crate::segments::SegmentSpec>,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct System {
    pub name: Option<String>,
    pub description: Option<String>,
    pub experiment: Experiment,
    #[serde(default)]
    pub instances: BTreeMap<String, InstanceSpec>,
    #[serde(default)]
    pub signals: BTreeMap<String, SignalSpec>,
    #[serde(default)]
    pub connections: Vec<ConnectionSpec>,
    #[serde(default)]
    pub output: OutputSpec,
    /// The file it was read from (for messages and relative paths).
    #[serde(skip)]
    pub file: PathBuf,
    /// The overrides applied to the file (`component.key=value`, `experiment.step=...`), as the
    /// summary records them.
    #[serde(skip)]
    pub overrides: Vec<String>,
    /// The name of this run's outputs (`<variant>.csv`, `<variant>-summary.toml`) in place of the
    /// system file's, so that variants of one system file do not overwrite each other.
    #[serde(skip)]
    pub variant: Option<String>,
    /// The FMU logging of every instance (an instance with `verbose = true` logs at Debug).
    #[serde(skip)]
    pub log: crate::fmu::logger::Logging,
}

/// A parameter value as written in the system file.
#[derive(Debug, Clone, PartialEq)]
pub enum Value {
    Real(f64),
    Integer(i32),
    Boolean(bool),
    String(String),
}

/// Where a connection value comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Endpoint {
    /// Instance index, variable index in its model description.
    Fmu { instance: usize, variable: usize },
    /// Signal-source index, port index.
    Signal { source: usize, port: usize },
}

#[derive(Debug, Clone)]
pub struct Connection {
    pub from: Endpoint,
    pub to_instance: usize,
    pub to_variable: usize,
    pub ty: VarType,
    pub gain: f64,
    /// "a.y -> b.u", for messages.
    pub label: String,
}

/// The system with every name resolved.
#[derive(Debug, Clone)]
pub struct Resolved {
    pub instance_names: Vec<String>,
    pub signal_names: Vec<String>,
    /// Per instance: (variable index, value).
    pub parameters: Vec<Vec<(usize, Value)>>,
    pub connections: Vec<Connection>,
    /// (column name, endpoint)
    pub recorded: Vec<(String, Endpoint)>,
    /// Gauss-Seidel stepping order (instance indices).
    pub order: Vec<usize>,
    pub warnings: Vec<String>,
}

impl System {
    pub fn load(path: &Path) -> Result<System> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io { path: path.to_path_buf(), source: e })?;
        Self::parse(&text, path)
    }

    pub fn parse(text: &str, path: &Path) -> Result<System> {
        Self::parse_with(text, path, &[])
    }

    /// Parses with overrides `component.key=value` (an instance parameter, or a key of a signal
    /// such as `terrain.speed_kmh=6`); the value is read as TOML (`4`, `1.5`, `true`, `"iso-C"`,
    /// or a bare word taken as a string).
    pub fn parse_with(text: &str, path: &Path, sets: &[String]) -> Result<System> {
        let err = |problem: String| Error::System { file: path.to_path_buf(), problem };
        let mut doc: toml::Table = toml::from_str(text).map_err(|e| err(format!("{e}")))?;
        for set in sets {
            let (key, value) = set.split_once('=').ok_or_else(|| err(format!("--set {set}: expected component.key=value")))?;
            let (comp, name) = key.trim().split_once('.').ok_or_else(|| err(format!("--set {set}: expected component.key=value")))?;
            let value: toml::Value = match toml::from_str::<toml::Table>(&format!("v = {value}")) {
                Ok(mut t) => t.remove("v").expect("parsed above"),
                Err(_) => toml::Value::String(value.trim().to_string()),
            };
            let in_table = |doc: &toml::Table, section: &str| doc.get(section).and_then(|t| t.as_table()).is_some_and(|t| t.contains_key(comp));
            let target = if in_table(&doc, "instances") {
                doc.get_mut("instances")
                    .and_then(|t| t.get_mut(comp))
                    .and_then(|t| t.as_table_mut())
                    .map(|t| t.entry("parameters").or_insert_with(|| toml::Value::Table(Default::default())))
            } else if in_table(&doc, "signals") {
                doc.get_mut("signals").and_then(|t| t.get_mut(comp))
            } else {
                None
            };
            let table = target.and_then(|t| t.as_table_mut()).ok_or_else(|| err(format!("--set {set}: no instance or signal named '{comp}'")))?;
            table.insert(name.to_string(), value);
        }
        let mut sys: System = doc.try_into().map_err(|e: toml::de::Error| err(format!("{e}")))?;
        sys.file = path.to_path_buf();
        sys.overrides = sets.iter().map(|s| s.trim().to_string()).collect();
        let base = path.parent().unwrap_or(Path::new("."));
        for (name, spec) in sys.instances.iter_mut() {
            if spec.fmu.is_relative() {
                spec.fmu = base.join(&spec.fmu);
            }
            if let Some(file) = &mut spec.parameter_file {
                if file.is_relative() {
                    *file = base.join(&*file);
                }
                spec.parameters = merge_parameter_file(file, &spec.parameters).map_err(|p| err(format!("instance '{name}': {p}")))?;
            }
            // Not where the file says: the FMU search path (fmu::locate), by file name.
            if let Some(found) = crate::fmu::locate::resolve(&spec.fmu) {
                spec.fmu = found;
            }
        }
        for (name, spec) in sys.signals.iter_mut() {
            if let SignalSpec::Table(t) = spec {
                t.load(base).map_err(|p| err(format!("signal '{name}': {p}")))?;
            }
        }
        sys.check_experiment()?;
        Ok(sys)
    }

    /// Checks the experiment again after command-line overrides.
    pub fn revalidate(&self) -> Result<()> {
        self.check_experiment()
    }

    fn err(&self, problem: String) -> Error {
        Error::System { file: self.file.clone(), problem }
    }

    /// The output file paths, relative to the system file unless absolute.
    /// Each instance's logging, in instance order: [`log`](Self::log) (Debug for `verbose = true`),
    /// with the log categories asked for that its FMU declares. A category no FMU of the system
    /// declares is refused with the ones they do.
    pub fn instance_logging(&self, descriptions: &[crate::fmu::description::ModelDescription]) -> Result<Vec<crate::fmu::logger::Logging>> {
        use crate::fmu::logger::{LogLevel, Logging};
        if let Some(unknown) = self.log.categories.iter().find(|c| !descriptions.iter().any(|d| d.log_categories.contains(c))) {
            let mut all: Vec<&str> = descriptions.iter().flat_map(|d| d.log_categories.iter().map(String::as_str)).collect();
            all.sort_unstable();
            all.dedup();
            return Err(self.err(format!("log category '{unknown}': no FMU of the system declares it (they declare: {})", if all.is_empty() { "none".to_string() } else { all.join(", ") })));
        }
        Ok(self
            .instances
            .values()
            .zip(descriptions)
            .map(|(spec, d)| {
                let categories: Vec<String> = self.log.categories.iter().filter(|c| d.log_categories.contains(c)).cloned().collect();
                // Named categories this FMU lacks: no debug logging (none named would mean all).
                let level = match (spec.verbose, self.log.level) {
                    (true, _) => LogLevel::Debug,
                    (false, LogLevel::Debug) if !self.log.categories.is_empty() && categories.is_empty() => LogLevel::Info,
                    (false, level) => level,
                };
                Logging { level, categories }
            })
            .collect())
    }

    /// The system file's name without its extension.
    pub fn stem(&self) -> String {
        self.file.file_stem().map_or("system".to_string(), |s| s.to_string_lossy().into_owned())
    }

    /// A variant name that tells parameter and signal overrides (`--set`) apart: the stem, then
    /// `+key=value` per override, with characters other than letters, digits and `._=-` replaced
    /// by `_` (e.g. `transit+ride.dof=12`). None without them; experiment overrides (a shorter
    /// stop, another step) keep the system's name.
    pub fn variant_from_overrides(&self) -> Option<String> {
        let sets: Vec<&String> = self.overrides.iter().filter(|o| !o.starts_with("experiment.")).collect();
        if sets.is_empty() {
            return None;
        }
        let clean = |s: &str| s.chars().map(|c| if c.is_ascii_alphanumeric() || "._=-".contains(c) { c } else { '_' }).collect::<String>();
        Some(sets.iter().fold(self.stem(), |name, o| format!("{name}+{}", clean(o))))
    }

    pub fn output_path(&self, p: &Path) -> PathBuf {
        if p.is_relative() { self.file.parent().unwrap_or(Path::new(".")).join(p) } else { p.to_path_buf() }
    }

    /// Where a run writes its CSV and summary: in `out_dir` under the names the system file gives
    /// (or `<stem>.csv`, `<stem>-summary.toml`), else where the system file says (relative to
    /// it), else those default names in the current directory. Refuses outputs that are one file,
    /// or that would replace the system file or an FMU of the system (compared as files: through
    /// links, `..` and hard links).
    /// With a [`variant`](Self::variant), both files take its name in the same places.
    pub fn output_files(&self, out_dir: Option<&Path>) -> Result<(PathBuf, PathBuf)> {
        let stem = self.variant.clone().unwrap_or_else(|| self.stem());
        let renamed = |given: &Option<PathBuf>, name: String| given.as_ref().map(|g| if self.variant.is_some() { g.with_file_name(&name) } else { g.clone() });
        let (csv_given, summary_given) = (renamed(&self.output.csv, format!("{stem}.csv")), renamed(&self.output.summary, format!("{stem}-summary.toml")));
        let place = |given: &Option<PathBuf>, default: String| -> PathBuf {
            match (out_dir, given) {
                (Some(d), Some(g)) => d.join(g.file_name().unwrap_or(g.as_os_str())),
                (Some(d), None) => d.join(default),
                (None, Some(g)) => self.output_path(g),
                (None, None) => PathBuf::from(default),
            }
        };
        let csv = place(&csv_given, format!("{stem}.csv"));
        let summary = place(&summary_given, format!("{stem}-summary.toml"));
        if same_file(&csv, &summary) {
            return Err(self.err(format!("the results CSV and the summary are the same file {}: give output.csv and output.summary different names", csv.display())));
        }
        let inputs = std::iter::once(("the system file".to_string(), &self.file))
            .chain(self.instances.iter().map(|(n, spec)| (format!("the FMU of instance '{n}'"), &spec.fmu)));
        for (what, input) in inputs {
            for (key, out) in [("output.csv", &csv), ("output.summary", &summary)] {
                if same_file(out, input) {
                    return Err(self.err(format!("{key}: {} is {what} ({}); the run would overwrite it", out.display(), input.display())));
                }
            }
        }
        Ok((csv, summary))
    }

    fn check_experiment(&self) -> Result<()> {
        let e = &self.experiment;
        let finite_pos = |v: f64| v.is_finite() && v > 0.0;
        if !e.start.is_finite() {
            return Err(self.err(format!("experiment.start = {} must be a finite time in s", e.start)));
        }
        if !finite_pos(e.step) {
            return Err(self.err(format!("experiment.step = {} must be a finite communication step > 0 s", e.step)));
        }
        if !(e.stop.is_finite() && e.stop > e.start) {
            return Err(self.err(format!("experiment.stop = {} must be finite and greater than experiment.start = {}", e.stop, e.start)));
        }
        let n = ((e.stop - e.start) / e.step).round();
        if n > 1e9 {
            return Err(self.err(format!("(stop - start) / step = {n:e} communication steps is more than the 1e9 allowed")));
        }
        if let Some(t) = e.tolerance
            && !finite_pos(t)
        {
            return Err(self.err(format!("experiment.tolerance = {t} must be > 0")));
        }
        if self.output.every == Some(0) {
            return Err(self.err("output.every = 0: must be at least 1 (record every n-th communication point)".into()));
        }
        for name in self.instances.keys().chain(self.signals.keys()) {
            if name.is_empty() || name.contains('.') || name.contains(char::is_whitespace) {
                return Err(self.err(format!("component name '{name}' must be non-empty without '.' or spaces (connections write it as '<name>.<variable>')")));
            }
        }
        if let Some(n) = self.instances.keys().find(|n| self.signals.contains_key(*n)) {
            return Err(self.err(format!("'{n}' is both an FMU instance and a signal source")));
        }
        Ok(())
    }

    /// Number of communication steps from start to stop.
    pub fn steps(&self) -> usize {
        ((self.experiment.stop - self.experiment.start) / self.experiment.step).round() as usize
    }

    /// Resolves names against the model descriptions (in the order of `instances`) and the
    /// signal sources' ports.
    pub fn resolve(&self, descriptions: &[&ModelDescription], signal_ports: &[Vec<(String, Option<String>)>]) -> Result<Resolved> {
        let instance_names: Vec<String> = self.instances.keys().cloned().collect();
        let signal_names: Vec<String> = self.signals.keys().cloned().collect();
        let mut warnings = Vec::new();

        // Parameters, typed against the description.
        let mut parameters = Vec::new();
        for (i, (name, spec)) in self.instances.iter().enumerate() {
            let md = descriptions[i];
            let mut flat = Vec::new();
            flatten("", &spec.parameters, &mut flat);
            let mut list = Vec::new();
            for (var, value) in flat {
                let (idx, v) = md
                    .variables
                    .iter()
                    .enumerate()
                    .find(|(_, v)| v.name == var)
                    .ok_or_else(|| {
                        let from = spec.parameter_file.as_ref().map_or(String::new(), |f| format!(" (set by parameters or by parameter_file {})", f.display()));
                        self.err(format!("instance '{name}' ({}): no variable '{var}'{from}{}", spec.fmu.display(), suggest(&var, md)))
                    })?;
                let settable = match v.causality {
                    Causality::Parameter => v.variability != Variability::Constant,
                    Causality::Input => true,
                    _ => {
                        v.variability != Variability::Constant
                            && v.initial.is_some_and(|i| i != crate::fmu::description::Initial::Calculated)
                            && v.start.is_some()
                    }
                };
                if !settable {
                    return Err(self.err(format!(
                        "instance '{name}': '{var}' is a {} {} variable and cannot be set",
                        v.variability.name(),
                        v.causality.name()
                    )));
                }
                let typed = typed_value(&value, v.ty).map_err(|why| self.err(format!("instance '{name}': parameter '{var}' ({}): {why}", v.ty.name())))?;
                // Booleans and Strings have no range in FMI 2.0.
                let number = match typed {
                    Value::Real(x) => Some(x),
                    Value::Integer(i) => Some(f64::from(i)),
                    Value::Boolean(_) | Value::String(_) => None,
                };
                if let Some(x) = number
                    && (v.min.is_some_and(|m| x < m) || v.max.is_some_and(|m| x > m))
                {
                    return Err(self.err(format!(
                        "instance '{name}': parameter '{var}' ({}) = {x} is outside its declared range [{}, {}]{}",
                        v.ty.name(),
                        v.min.map_or("-inf".into(), |m| m.to_string()),
                        v.max.map_or("+inf".into(), |m| m.to_string()),
                        v.unit.as_deref().map_or(String::new(), |u| format!(" {u}"))
                    )));
                }
                list.push((idx, typed));
            }
            parameters.push(list);
        }

        // Endpoints.
        let find = |text: &str, role: &str| -> Result<Endpoint> {
            let (comp, var) = text.split_once('.').ok_or_else(|| self.err(format!("{role} '{text}' must be written '<instance>.<variable>'")))?;
            if let Some(i) = instance_names.iter().position(|n| n == comp) {
                let md = descriptions[i];
                let v = md
                    .variables
                    .iter()
                    .position(|v| v.name == var)
                    .ok_or_else(|| self.err(format!("{role} '{text}': instance '{comp}' has no variable '{var}'{}", suggest(var, md))))?;
                Ok(Endpoint::Fmu { instance: i, variable: v })
            } else if let Some(s) = signal_names.iter().position(|n| n == comp) {
                let port = signal_ports[s].iter().position(|(p, _)| p == var).ok_or_else(|| {
                    let ports: Vec<&str> = signal_ports[s].iter().map(|(p, _)| p.as_str()).collect();
                    self.err(format!("{role} '{text}': signal '{comp}' has no output '{var}' (it has {})", ports.join(", ")))
                })?;
                Ok(Endpoint::Signal { source: s, port })
            } else {
                let mut known: Vec<&str> = instance_names.iter().chain(&signal_names).map(String::as_str).collect();
                known.sort();
                Err(self.err(format!("{role} '{text}': no instance or signal named '{comp}' (known: {})", known.join(", "))))
            }
        };
        let describe = |e: Endpoint| -> (VarType, Option<String>, Causality) {
            match e {
                Endpoint::Fmu { instance, variable } => {
                    let v = &descriptions[instance].variables[variable];
                    (v.ty, v.unit.clone(), v.causality)
                }
                Endpoint::Signal { source, port } => (VarType::Real, signal_ports[source][port].1.clone(), Causality::Output),
            }
        };

        let mut connections = Vec::new();
        let mut driven: BTreeMap<(usize, usize), String> = BTreeMap::new();
        let mut driven_vr: HashMap<(usize, VarType, u32), (String, String)> = HashMap::new();
        for c in &self.connections {
            let label = format!("{} -> {}", c.from, c.to);
            let from = find(&c.from, "connection source")?;
            let to = find(&c.to, "connection target")?;
            let Endpoint::Fmu { instance: ti, variable: tv } = to else {
                return Err(self.err(format!("connection {label}: a signal source cannot be a connection target")));
            };
            let (fty, funit, fcaus) = describe(from);
            let (tty, tunit, tcaus) = describe(to);
            if fcaus != Causality::Output {
                return Err(self.err(format!("connection {label}: '{}' has causality {}, a connection must start at an output", c.from, fcaus.name())));
            }
            if tcaus != Causality::Input {
                return Err(self.err(format!("connection {label}: '{}' has causality {}, a connection must end at an input", c.to, tcaus.name())));
            }
            if fty != tty {
                return Err(self.err(format!("connection {label}: type mismatch, '{}' is {} but '{}' is {}", c.from, fty.name(), c.to, tty.name())));
            }
            if matches!(fty, VarType::String) {
                return Err(self.err(format!("connection {label}: String connections are not supported")));
            }
            match (&funit, &tunit) {
                (Some(a), Some(b)) if a != b => {
                    return Err(self.err(format!(
                        "connection {label}: unit mismatch, '{}' is in {a} but '{}' is in {b} (convert inside the FMU; no unit conversion is done)",
                        c.from, c.to
                    )));
                }
                (Some(_), None) | (None, Some(_)) => {
                    warnings.push(format!("connection {label}: only one side declares a unit ({})", funit.as_deref().or(tunit.as_deref()).unwrap_or("")))
                }
                _ => {}
            }
            if c.gain.is_some() && fty != VarType::Real {
                return Err(self.err(format!("connection {label}: gain applies to Real connections only")));
            }
            if let Some(g) = c.gain
                && !g.is_finite()
            {
                return Err(self.err(format!("connection {label}: gain = {g} must be finite")));
            }
            if let Some(prev) = driven.insert((ti, tv), label.clone()) {
                return Err(self.err(format!("input '{}' is driven by two connections: {prev} and {label}", c.to)));
            }
            // Two inputs with one value reference are one variable: the second set would
            // overwrite the first connection's value.
            let vr = descriptions[ti].variables[tv].value_reference;
            if let Some((other, prev)) = driven_vr.insert((ti, tty, vr), (c.to.clone(), label.clone())) {
                return Err(self.err(format!(
                    "inputs '{other}' and '{}' share value reference {vr} (they are aliases of one {} variable) and are driven by two connections: {prev} and {label}",
                    c.to,
                    tty.name()
                )));
            }
            if parameters[ti].iter().any(|(v, _)| *v == tv) {
                warnings.push(format!("'{}' is both set as a parameter and connected; the connection wins after initialisation", c.to));
            }
            connections.push(Connection { from, to_instance: ti, to_variable: tv, ty: fty, gain: c.gain.unwrap_or(1.0), label });
        }

        // Recorded values: as listed, else every connection source (once).
        let mut recorded = Vec::new();
        match &self.output.record {
            Some(list) => {
                for r in list {
                    let e = find(r, "recorded variable")?;
                    if let Endpoint::Fmu { instance, variable } = e {
                        let v = &descriptions[instance].variables[variable];
                        if v.ty == VarType::String {
                            return Err(self.err(format!("recorded variable '{r}' is a String; only numbers can be recorded")));
                        }
                    }
                    recorded.push((r.clone(), e));
                }
            }
            None => {
                for c in &self.connections {
                    if !recorded.iter().any(|(n, _)| n == &c.from) {
                        recorded.push((c.from.clone(), find(&c.from, "connection source")?));
                    }
                }
            }
        }

        let names: Vec<String> = recorded.iter().map(|(n, _)| n.clone()).collect();
        for e in &self.output.evaluate {
            crate::evaluate::check(e, &names).map_err(|p| self.err(p))?;
        }
        if let Some(seg) = &self.output.segments {
            crate::segments::check(seg, &names).map_err(|p| self.err(p))?;
        }
        let order = match &self.experiment.order {
            Some(list) => {
                let mut order = Vec::new();
                for n in list {
                    if signal_names.contains(n) {
                        continue; // sources are evaluated when read; their place in the order is irrelevant
                    }
                    let i = instance_names
                        .iter()
                        .position(|x| x == n)
                        .ok_or_else(|| self.err(format!("experiment.order names '{n}', which is not an instance")))?;
                    if order.contains(&i) {
                        return Err(self.err(format!("experiment.order names '{n}' twice")));
                    }
                    order.push(i);
                }
                if order.len() != instance_names.len() {
                    let missing: Vec<&str> = (0..instance_names.len()).filter(|i| !order.contains(i)).map(|i| instance_names[i].as_str()).collect();
                    return Err(self.err(format!("experiment.order must list every instance; missing: {}", missing.join(", "))));
                }
                order
            }
            None => {
                let has_inputs: Vec<bool> = descriptions.iter().map(|d| d.variables.iter().any(|v| v.causality == Causality::Input)).collect();
                upstream_first(&has_inputs, &connections)
            }
        };
        Ok(Resolved { instance_names, signal_names, parameters, connections, recorded, order, warnings })
    }
}

/// Kahn's algorithm on the FMU-to-FMU connections; a cycle is broken at the lowest index left
/// (a Gauss-Seidel loop has to start somewhere; `experiment.order` chooses explicitly). FMUs
/// without inputs (time sources such as a terrain or signal FMU) step last: their consumers see
/// their outputs at the step's start, as they see a built-in source, rather than one step ahead.
/// So a system and its SSP export (built-in sources as FMUs) couple alike.
fn upstream_first(has_inputs: &[bool], connections: &[Connection]) -> Vec<usize> {
    let n = has_inputs.len();
    let mut deps: Vec<Vec<usize>> = vec![Vec::new(); n];
    for c in connections {
        if let Endpoint::Fmu { instance, .. } = c.from
            && instance != c.to_instance
            && !deps[c.to_instance].contains(&instance)
        {
            deps[c.to_instance].push(instance);
        }
    }
    let sources: Vec<usize> = (0..n).filter(|&i| !has_inputs[i]).collect();
    let mut order = Vec::with_capacity(n);
    let placed = |order: &Vec<usize>, d: &usize| order.contains(d) || sources.contains(d);
    while order.len() + sources.len() < n {
        let left = |i: &usize| !order.contains(i) && !sources.contains(i);
        let ready = (0..n).find(|i| left(i) && deps[*i].iter().all(|d| placed(&order, d)));
        let next = ready.unwrap_or_else(|| (0..n).find(left).expect("some instance left"));
        order.push(next);
    }
    order.extend(sources);
    order
}

/// Whether two paths name one file: the same existing file (device and inode, so links and
/// hard links count), or, if either does not exist yet, the same canonical path.
fn same_file(a: &Path, b: &Path) -> bool {
    use std::os::unix::fs::MetadataExt;
    if let (Ok(x), Ok(y)) = (std::fs::metadata(a), std::fs::metadata(b)) {
        return x.dev() == y.dev() && x.ino() == y.ino();
    }
    // A file not yet written: its directory canonical, then its name.
    let canonical = |p: &Path| {
        std::fs::canonicalize(p).ok().or_else(|| {
            let dir = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
            Some(std::fs::canonicalize(dir).ok()?.join(p.file_name()?))
        })
    };
    match (canonical(a), canonical(b)) {
        (Some(x), Some(y)) => x == y,
        _ => std::path::absolute(a).ok() == std::path::absolute(b).ok(),
    }
}

/// `a = { b = 1 }` and `"a.b" = 1` both name the variable `a.b`.
/// The parameters of `file`'s `[parameters]` table with `explicit` over them, flat (dotted
/// names), so that a nested and a dotted spelling of one variable count as one.
fn merge_parameter_file(file: &Path, explicit: &toml::Table) -> std::result::Result<toml::Table, String> {
    #[derive(Deserialize)]
    #[serde(deny_unknown_fields)]
    struct ParameterFile {
        parameters: toml::Table,
        #[serde(rename = "provenance")]
        _provenance: Option<toml::Table>,
    }
    let text = std::fs::read_to_string(file).map_err(|e| format!("parameter_file {}: {e}", file.display()))?;
    let pf: ParameterFile = toml::from_str(&text).map_err(|e| format!("parameter_file {}: {e}", file.display()))?;
    let mut flat = Vec::new();
    flatten("", &pf.parameters, &mut flat);
    flatten("", explicit, &mut flat);
    Ok(flat.into_iter().collect())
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

fn typed_value(v: &toml::Value, ty: VarType) -> std::result::Result<Value, String> {
    match (ty, v) {
        (VarType::Real, toml::Value::Float(x)) if x.is_finite() => Ok(Value::Real(*x)),
        (VarType::Real, toml::Value::Float(x)) => Err(format!("{x} is not a finite number")),
        (VarType::Real, toml::Value::Integer(i)) => Ok(Value::Real(*i as f64)),
        (VarType::Integer | VarType::Enumeration, toml::Value::Integer(i)) => {
            i32::try_from(*i).map(Value::Integer).map_err(|_| format!("{i} does not fit a 32-bit integer"))
        }
        (VarType::Boolean, toml::Value::Boolean(b)) => Ok(Value::Boolean(*b)),
        (VarType::String, toml::Value::String(s)) => Ok(Value::String(s.clone())),
        (_, other) => Err(format!("the value {other} does not have this type")),
    }
}

/// " (did you mean ...?)" from the variables sharing the last name segment or a prefix.
fn suggest(var: &str, md: &ModelDescription) -> String {
    let tail = var.rsplit('.').next().unwrap_or(var);
    let close: Vec<&str> = md
        .variables
        .iter()
        .filter(|v| v.name.ends_with(tail) || v.name.starts_with(var.split('.').next().unwrap_or(var)))
        .map(|v| v.name.as_str())
        .take(5)
        .collect();
    if close.is_empty() { String::new() } else { format!(" (did you mean {}?)", close.join(", ")) }
}
