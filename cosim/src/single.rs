//! `harness run X.fmu`: one FMU alone, as `fmpy simulate` runs it, through the same master.
//!
//! The FMU becomes a [`System`] of one instance `model`; an input file becomes a table source
//! `input` whose columns drive the inputs of the same names (interpolated as FMPy does, see
//! [`crate::source`]); no input derivatives are passed (FMPy's default). The defaults are FMPy's:
//! start and stop from the FMU's DefaultExperiment (else 0 and start + 1 s), the step from its
//! stepSize doubled until at most 1000 steps (FMPy's output interval). The CSV has FMPy's columns:
//! `time`, then the recorded variables by name in model-description order (default: every
//! output).

use crate::error::{Error, Result};
use crate::fmu::{Causality, VarType};
use crate::source::{SignalSpec, TableSpec};
use crate::system::System;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Default)]
pub struct Options {
    pub start: Option<f64>,
    pub stop: Option<f64>,
    /// Communication step (FMPy's --output-interval).
    pub step: Option<f64>,
    /// CSV: `time`, then one column per input.
    pub input_file: Option<PathBuf>,
    /// Recorded variables (default: every output).
    pub outputs: Vec<String>,
    /// (name, value) start values and parameters, typed by the model description.
    pub start_values: Vec<(String, String)>,
    /// The FMU's logging.
    pub log: crate::fmu::logger::Logging,
    /// A parameter file (as a system file's `parameter_file`); `start_values` override it.
    pub parameter_file: Option<PathBuf>,
}

/// The instance's name in messages.
pub const INSTANCE: &str = "model";

/// The system that runs `fmu` as FMPy would.
pub fn system(fmu: &Path, o: &Options) -> Result<System> {
    let fmu = &fmu.canonicalize().map_err(|e| Error::Io { path: fmu.to_path_buf(), source: e })?;
    let (md, _) = crate::fmu::read_description(fmu)?;
    let bad = |p: String| Error::System { file: fmu.to_path_buf(), problem: p };
    let de = &md.default_experiment;
    let start = o.start.or(de.start_time).unwrap_or(0.0);
    let stop = o.stop.or(de.stop_time).unwrap_or(start + 1.0);
    let step = match (o.step, de.step_size) {
        (Some(h), _) => h,
        (None, Some(mut h)) => {
            while (stop - start) / h > 1000.0 {
                h *= 2.0;
            }
            h
        }
        (None, None) => return Err(bad("the FMU's DefaultExperiment has no stepSize: give --step".into())),
    };
    let mut parameters = toml::Table::new();
    for (name, text) in &o.start_values {
        let v = md.variable(name).ok_or_else(|| bad(format!("--start-values: the FMU has no variable '{name}'")))?;
        let typed = |ok: Option<toml::Value>| ok.ok_or_else(|| bad(format!("--start-values {name} {text}: not a valid {} value", v.ty.name())));
        let value = match v.ty {
            VarType::Real => typed(text.trim().parse::<f64>().ok().map(toml::Value::Float))?,
            VarType::Integer | VarType::Enumeration => typed(text.trim().parse::<i64>().ok().map(toml::Value::Integer))?,
            VarType::Boolean => typed(match text.trim() {
                "true" | "1" => Some(toml::Value::Boolean(true)),
                "false" | "0" => Some(toml::Value::Boolean(false)),
                _ => None,
            })?,
            VarType::String => toml::Value::String(text.clone()),
        };
        parameters.insert(name.clone(), value);
    }
    let mut instance = toml::Table::new();
    instance.insert("fmu".into(), toml::Value::String(fmu.to_string_lossy().into_owned()));
    instance.insert("parameters".into(), toml::Value::Table(parameters));
    if let Some(file) = &o.parameter_file {
        // The system is read relative to the FMU's folder; the file is the caller's.
        let file = std::path::absolute(file).map_err(|e| Error::Io { path: file.clone(), source: e })?;
        instance.insert("parameter_file".into(), toml::Value::String(file.to_string_lossy().into_owned()));
    }
    let mut experiment = toml::Table::new();
    experiment.insert("start".into(), toml::Value::Float(start));
    experiment.insert("stop".into(), toml::Value::Float(stop));
    experiment.insert("step".into(), toml::Value::Float(step));
    experiment.insert("extrapolate_inputs".into(), toml::Value::Boolean(false));
    if let Some(t) = de.tolerance {
        experiment.insert("tolerance".into(), toml::Value::Float(t));
    }
    let recorded: Vec<String> = if o.outputs.is_empty() {
        md.variables.iter().filter(|v| v.causality == Causality::Output && v.ty != VarType::String).map(|v| v.name.clone()).collect()
    } else {
        if let Some(n) = o.outputs.iter().find(|n| md.variable(n).is_none()) {
            return Err(bad(format!("--output-variables: the FMU has no variable '{n}'")));
        }
        md.variables.iter().filter(|v| o.outputs.contains(&v.name)).map(|v| v.name.clone()).collect()
    };
    let mut doc = toml::Table::new();
    doc.insert("name".into(), toml::Value::String(md.model_name.clone()));
    doc.insert("experiment".into(), toml::Value::Table(experiment));
    let mut instances = toml::Table::new();
    instances.insert(INSTANCE.into(), toml::Value::Table(instance));
    doc.insert("instances".into(), toml::Value::Table(instances));
    let mut output = toml::Table::new();
    output.insert("record".into(), toml::Value::Array(recorded.iter().map(|n| toml::Value::String(format!("{INSTANCE}.{n}"))).collect()));
    doc.insert("output".into(), toml::Value::Table(output));
    let text = toml::to_string(&doc).map_err(|e| Error::Other(format!("{}: {e}", fmu.display())))?;
    let mut sys = System::parse(&text, fmu)?;
    sys.log = o.log.clone();
    if let Some(file) = &o.input_file {
        let table = TableSpec::from_file(file).map_err(|p| bad(format!("--input-file: {p}")))?;
        for col in &table.data.as_ref().expect("read by from_file").columns {
            match md.variable(col) {
                Some(v) if v.causality == Causality::Input => {}
                _ => return Err(bad(format!("--input-file {}: column '{col}' is not an input of the FMU", file.display()))),
            }
            sys.connections.push(crate::system::ConnectionSpec { from: format!("input.{col}"), to: format!("{INSTANCE}.{col}"), gain: None });
        }
        sys.signals.insert("input".into(), SignalSpec::Table(table));
    }
    Ok(sys)
}

/// Runs `fmu` and writes FMPy's CSV to `csv`; returns the recording (columns named as in the CSV).
pub fn run(fmu: &Path, o: &Options, csv: &Path, progress: bool) -> Result<crate::record::Recording> {
    let sys = system(fmu, o)?;
    let mut outcome = crate::run::run(&sys, None, progress, false)?;
    for (name, _) in outcome.recording.columns.iter_mut() {
        if let Some(var) = name.strip_prefix(&format!("{INSTANCE}.")) {
            *name = var.to_string();
        }
    }
    outcome.recording.write_csv(csv)?;
    Ok(outcome.recording)
}
