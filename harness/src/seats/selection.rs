//! The selection file (TOML): the machine, its operating cases with the hours of a shift, the
//! candidate seats with their port names, and the laboratory tests (harness/README.md, "Seat
//! selection", documents every key).

use cosim::error::{Error, Result};
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Selection {
    pub name: Option<String>,
    pub description: Option<String>,
    pub machine: Machine,
    pub cases: Vec<Case>,
    pub candidates: Vec<Candidate>,
    #[serde(default)]
    pub lab: Lab,
    pub design: Option<Design>,
    /// The file it was read from (relative paths are relative to it).
    #[serde(skip)]
    pub file: PathBuf,
}

/// Where the seat sits in the machine: every case is a system file whose seat instance is
/// replaced by each candidate, and these are the machine's ports at the seat point.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Machine {
    /// The instance of the case systems that is the seat (the reference seat of the prescribed
    /// mode: the floor motion is recorded with it).
    #[serde(default = "default_seat_instance")]
    pub seat_instance: String,
    /// The floor at the seat point: outputs of the machine for displacement z (m), velocity v
    /// (m/s) and acceleration a (m/s2).
    pub floor: Floor,
    /// The machine's input for the force the seat applies to the floor (N, positive up).
    pub force: String,
    /// Overrides of every case (component.key=value, as `harness run --set`): a user's own
    /// machine parameters.
    #[serde(default)]
    pub set: Vec<String>,
}

fn default_seat_instance() -> String {
    "seat".into()
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Floor {
    pub z: String,
    pub v: String,
    pub a: String,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Case {
    pub name: String,
    /// A system file (relative to the selection file) with the machine and its reference seat.
    pub system: PathBuf,
    /// Overrides of this case (component.key=value): road class, speed, soil.
    #[serde(default)]
    pub set: Vec<String>,
    /// experiment.stop of the case (s; default the system file's).
    pub stop: Option<f64>,
    /// Hours of this case per shift (the duty cycle).
    pub hours: f64,
}

/// A floor quantity a candidate input is driven by.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Quantity {
    Z,
    V,
    A,
}

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Candidate {
    pub name: String,
    /// The seat FMU (any exporter), relative to the selection file or on the FMU search path.
    pub fmu: PathBuf,
    /// FMU parameters (a supplier's parameter set), as in a system file.
    #[serde(default)]
    pub parameters: toml::Table,
    /// The operator mass (kg), set as the FMU parameter `mass_parameter`.
    pub operator_mass: f64,
    pub mass_parameter: String,
    /// The candidate's inputs and the floor quantity each one takes: { "floor.z" = "z", ... }.
    pub inputs: BTreeMap<String, Quantity>,
    /// The output that is the seat-pan acceleration (the operator/seat interface), m/s2.
    pub acceleration: String,
    /// The output that is the force on the floor (N, positive up), fed back to the machine.
    pub force: String,
    /// Multiplies the force (a supplier with the opposite sign convention: -1).
    #[serde(default = "one")]
    pub force_gain: f64,
    /// The output that is the suspension travel (m, relative to the floor), for end-stop
    /// impacts and the travel used.
    pub travel: Option<String>,
    /// The full suspension stroke (m): end stops at +-stroke/2 about mid-ride.
    pub stroke: Option<f64>,
    /// Overrides of the machine with this seat (e.g. the seat frame it carries rigidly).
    #[serde(default)]
    pub machine_set: Vec<String>,
}

fn one() -> f64 {
    1.0
}

/// The laboratory tests of the candidates alone.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Lab {
    /// Sine sweep ("damping test"): constant floor acceleration amplitude (m/s2) over
    /// `sweep_duration` s, logarithmic from 0.5 to 20 Hz.
    #[serde(default = "default_sweep_amplitude")]
    pub sweep_amplitude: f64,
    #[serde(default = "default_sweep_duration")]
    pub sweep_duration: f64,
    /// An input spectrum (CSV: frequency in Hz, floor acceleration PSD in (m/s2)^2/Hz), e.g. an
    /// ISO 7096 class; the candidates alone are driven by a random floor motion of this spectrum.
    pub psd: Option<PathBuf>,
    /// Length of the spectrum test (s) and its seed.
    #[serde(default = "default_psd_duration")]
    pub psd_duration: f64,
    #[serde(default = "default_seed")]
    pub psd_seed: u64,
}

fn default_sweep_amplitude() -> f64 {
    1.0
}
fn default_sweep_duration() -> f64 {
    60.0
}
fn default_psd_duration() -> f64 {
    60.0
}
fn default_seed() -> u64 {
    1
}

impl Default for Lab {
    fn default() -> Self {
        Lab { sweep_amplitude: default_sweep_amplitude(), sweep_duration: default_sweep_duration(), psd: None, psd_duration: default_psd_duration(), psd_seed: 1 }
    }
}

/// The design chart of a parametric seat (Eq 2.8): a candidate template whose parameters
/// `frequency_parameter`, `damping_parameter` and `travel_parameter` are swept.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Design {
    /// The candidate (by name) the chart varies.
    pub candidate: String,
    pub frequency_parameter: String,
    pub damping_parameter: String,
    /// The half travel parameter (m); the stroke is twice it.
    pub travel_parameter: String,
    pub frequencies: Vec<f64>,
    pub damping_ratios: Vec<f64>,
    pub half_travels: Vec<f64>,
}

impl Selection {
    pub fn load(path: &Path) -> Result<Selection> {
        let text = std::fs::read_to_string(path).map_err(|e| Error::Io { path: path.to_path_buf(), source: e })?;
        let mut s: Selection = toml::from_str(&text).map_err(|e| Error::System { file: path.to_path_buf(), problem: e.to_string() })?;
        s.file = path.to_path_buf();
        s.check()?;
        Ok(s)
    }

    fn err(&self, problem: String) -> Error {
        Error::System { file: self.file.clone(), problem }
    }

    /// A path of the selection file, relative to it.
    pub fn path(&self, p: &Path) -> PathBuf {
        let p = if p.is_relative() { self.file.parent().unwrap_or(Path::new(".")).join(p) } else { p.to_path_buf() };
        cosim::fmu::locate::resolve(&p).unwrap_or(p)
    }

    fn check(&self) -> Result<()> {
        if self.cases.is_empty() {
            return Err(self.err("no [[cases]]: at least one operating case is needed".into()));
        }
        if self.candidates.is_empty() {
            return Err(self.err("no [[candidates]]: at least one seat is needed".into()));
        }
        let unique = |names: Vec<&str>, what: &str| -> Result<()> {
            for (i, n) in names.iter().enumerate() {
                if n.is_empty() || names[..i].contains(n) {
                    return Err(self.err(format!("{what} name '{n}' is empty or repeated")));
                }
            }
            Ok(())
        };
        unique(self.cases.iter().map(|c| c.name.as_str()).collect(), "case")?;
        unique(self.candidates.iter().map(|c| c.name.as_str()).collect(), "candidate")?;
        for c in &self.cases {
            if !(c.hours.is_finite() && c.hours >= 0.0 && c.hours <= 24.0) {
                return Err(self.err(format!("case '{}': hours = {} must be in [0, 24] h per shift", c.name, c.hours)));
            }
            if let Some(t) = c.stop
                && !(t.is_finite() && t > 0.0)
            {
                return Err(self.err(format!("case '{}': stop = {t} must be a time > 0 s", c.name)));
            }
        }
        let shift: f64 = self.cases.iter().map(|c| c.hours).sum();
        if !(shift > 0.0 && shift <= 24.0) {
            return Err(self.err(format!("the cases' hours add up to {shift} h: a shift must be in (0, 24] h")));
        }
        for c in &self.candidates {
            if !(c.operator_mass.is_finite() && c.operator_mass > 0.0) {
                return Err(self.err(format!("candidate '{}': operator_mass = {} must be > 0 kg", c.name, c.operator_mass)));
            }
            if c.inputs.is_empty() {
                return Err(self.err(format!("candidate '{}': inputs is empty: name the inputs the floor motion drives, e.g. {{ \"floor.z\" = \"z\", \"floor.v\" = \"v\" }}", c.name)));
            }
            if !c.force_gain.is_finite() {
                return Err(self.err(format!("candidate '{}': force_gain = {} must be finite", c.name, c.force_gain)));
            }
            if let Some(s) = c.stroke
                && !(s.is_finite() && s > 0.0)
            {
                return Err(self.err(format!("candidate '{}': stroke = {s} must be > 0 m", c.name)));
            }
            if c.stroke.is_some() != c.travel.is_some() {
                return Err(self.err(format!("candidate '{}': give travel (the output) and stroke (m) together, or neither", c.name)));
            }
        }
        let l = &self.lab;
        if !(l.sweep_amplitude.is_finite() && l.sweep_amplitude > 0.0) {
            return Err(self.err(format!("lab.sweep_amplitude = {} must be > 0 m/s2", l.sweep_amplitude)));
        }
        if !(l.sweep_duration.is_finite() && l.sweep_duration >= 20.0) {
            return Err(self.err(format!("lab.sweep_duration = {} must be >= 20 s (the 0.125 Hz resolution needs 8 s segments)", l.sweep_duration)));
        }
        if !(l.psd_duration.is_finite() && l.psd_duration >= 20.0) {
            return Err(self.err(format!("lab.psd_duration = {} must be >= 20 s", l.psd_duration)));
        }
        if let Some(d) = &self.design {
            if !self.candidates.iter().any(|c| c.name == d.candidate) {
                return Err(self.err(format!("design.candidate = '{}' is not a candidate", d.candidate)));
            }
            for (what, v) in [("frequencies", &d.frequencies), ("damping_ratios", &d.damping_ratios), ("half_travels", &d.half_travels)] {
                if v.is_empty() || v.iter().any(|x| !(x.is_finite() && *x > 0.0)) {
                    return Err(self.err(format!("design.{what} must be a non-empty list of values > 0")));
                }
            }
        }
        Ok(())
    }

    /// Hours of a shift (the duty cycle's total).
    pub fn shift_hours(&self) -> f64 {
        self.cases.iter().map(|c| c.hours).sum()
    }
}
