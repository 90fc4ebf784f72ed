//! The systems a selection runs, all through the engine like any system file: the machine with
//! its reference seat (the floor motion of the prescribed mode), the machine with a candidate in
//! the seat's place (coupled), and a candidate alone on a recorded or synthetic floor motion
//! (prescribed, the sine sweep, the input spectrum).

use super::selection::{Candidate, Case, Quantity, Selection};
use cosim::error::{Error, Result};
use cosim::record::Recording;
use cosim::source::{SignalSpec, Table, TableSpec};
use cosim::system::{ConnectionSpec, Experiment, InstanceSpec, OutputSpec, System};
use std::sync::Arc;

/// The column of the candidate's seat-pan acceleration (the candidate is always the instance
/// `machine.seat_instance`).
pub fn seat_column(sel: &Selection, c: &Candidate) -> String {
    format!("{}.{}", sel.machine.seat_instance, c.acceleration)
}

pub fn travel_column(sel: &Selection, c: &Candidate) -> Option<String> {
    c.travel.as_ref().map(|t| format!("{}.{t}", sel.machine.seat_instance))
}

/// The case's system file with the machine's, the case's and `extra` overrides.
fn case_system(sel: &Selection, case: &Case, extra: &[String]) -> Result<System> {
    let path = sel.path(&case.system);
    let text = std::fs::read_to_string(&path).map_err(|e| Error::Io { path: path.clone(), source: e })?;
    let sets: Vec<String> = sel.machine.set.iter().chain(&case.set).chain(extra).cloned().collect();
    let mut sys = System::parse_with(&text, &path, &sets).map_err(|e| Error::Other(format!("case '{}': {e}", case.name)))?;
    if let Some(t) = case.stop {
        sys.experiment.stop = sys.experiment.start + t;
    }
    sys.revalidate()?;
    if !sys.instances.contains_key(&sel.machine.seat_instance) {
        return Err(sel_err(sel, format!("case '{}': {} has no instance '{}' (machine.seat_instance)", case.name, path.display(), sel.machine.seat_instance)));
    }
    sys.output.evaluate.clear();
    sys.output.csv = None;
    sys.output.summary = None;
    Ok(sys)
}

fn sel_err(sel: &Selection, problem: String) -> Error {
    Error::System { file: sel.file.clone(), problem }
}

/// The machine with its reference seat, recording the floor at the seat point.
pub fn reference(sel: &Selection, case: &Case) -> Result<System> {
    let mut sys = case_system(sel, case, &[])?;
    let f = &sel.machine.floor;
    sys.output.record = Some(vec![f.z.clone(), f.v.clone(), f.a.clone()]);
    Ok(sys)
}

fn instance(sel: &Selection, c: &Candidate) -> InstanceSpec {
    let mut parameters = c.parameters.clone();
    parameters.insert(c.mass_parameter.clone(), toml::Value::Float(c.operator_mass));
    InstanceSpec { fmu: sel.path(&c.fmu), parameters, verbose: false, out_of_process: false, parameter_file: None }
}

fn recorded(sel: &Selection, c: &Candidate, floor_a: Option<&str>) -> Vec<String> {
    let mut r: Vec<String> = floor_a.into_iter().map(String::from).collect();
    r.push(seat_column(sel, c));
    r.extend(travel_column(sel, c));
    r
}

/// The machine with `c` in the seat's place: the floor drives its inputs, its force is fed back.
pub fn coupled(sel: &Selection, case: &Case, c: &Candidate) -> Result<System> {
    let mut sys = case_system(sel, case, &c.machine_set)?;
    let seat = sel.machine.seat_instance.as_str();
    let prefix = format!("{seat}.");
    sys.instances.insert(seat.to_string(), instance(sel, c));
    sys.connections.retain(|k| !k.from.starts_with(&prefix) && !k.to.starts_with(&prefix));
    let f = &sel.machine.floor;
    for (input, q) in &c.inputs {
        let from = match q {
            Quantity::Z => &f.z,
            Quantity::V => &f.v,
            Quantity::A => &f.a,
        };
        sys.connections.push(ConnectionSpec { from: from.clone(), to: format!("{seat}.{input}"), gain: None });
    }
    sys.connections.push(ConnectionSpec { from: format!("{seat}.{}", c.force), to: sel.machine.force.clone(), gain: (c.force_gain != 1.0).then_some(c.force_gain) });
    sys.output.record = Some(recorded(sel, c, Some(&f.a)));
    Ok(sys)
}

/// A floor motion sampled at a fixed step: displacement, velocity, acceleration.
pub struct FloorMotion {
    pub time: Vec<f64>,
    pub z: Vec<f64>,
    pub v: Vec<f64>,
    pub a: Vec<f64>,
    /// Statistics start here (the start transient of the machine is left out).
    pub from: f64,
}

impl FloorMotion {
    /// From a reference run's recording.
    pub fn recorded(sel: &Selection, rec: &Recording, from: f64) -> Result<FloorMotion> {
        let f = &sel.machine.floor;
        let col = |n: &str| rec.column(n).ok_or_else(|| Error::Other(format!("the reference run did not record {n}")));
        Ok(FloorMotion { time: rec.time(), z: col(&f.z)?, v: col(&f.v)?, a: col(&f.a)?, from })
    }

    pub fn step(&self) -> f64 {
        (self.time[self.time.len() - 1] - self.time[0]) / (self.time.len() - 1) as f64
    }
}

/// `c` alone, its inputs played from `floor` (the laboratory way: no feedback). The floor leads
/// by one step, as the Gauss-Seidel master feeds the seat in the machine (the floor of the
/// step's end): the seat's output recorded at t_n answers floor sample n, so the seat is
/// measured against `floor` itself (a rigid seat gives SEAT = 1 exactly).
pub fn alone(sel: &Selection, c: &Candidate, floor: &FloorMotion, name: &str) -> Result<System> {
    if floor.time.len() < 2 {
        return Err(Error::Other(format!("{name}: the floor motion has fewer than 2 samples")));
    }
    // On the master's own grid (t = start + k h), so each communication point reads a sample
    // exactly.
    let (start, h) = (floor.time[0], floor.step());
    let time = (0..floor.time.len()).map(|i| start + (i as f64 - 1.0) * h).collect();
    let table = Table { columns: vec!["z".into(), "v".into(), "a".into()], time, values: vec![floor.z.clone(), floor.v.clone(), floor.a.clone()] };
    let spec = TableSpec { file: format!("<{name} floor motion>").into(), units: Default::default(), data: Some(Arc::new(table)) };
    let mut instances = std::collections::BTreeMap::new();
    let seat = sel.machine.seat_instance.as_str();
    instances.insert(seat.to_string(), instance(sel, c));
    let mut signals = std::collections::BTreeMap::new();
    // A seat instance named "floor" would clash with the source: the engine refuses it by name.
    signals.insert("floor".to_string(), SignalSpec::Table(spec));
    let mut connections = Vec::new();
    for (input, q) in &c.inputs {
        let port = match q {
            Quantity::Z => "z",
            Quantity::V => "v",
            Quantity::A => "a",
        };
        connections.push(ConnectionSpec { from: format!("floor.{port}"), to: format!("{seat}.{input}"), gain: None });
    }
    let stop = start + h * (floor.time.len() - 1) as f64;
    let experiment = Experiment { start, stop, step: h, algorithm: cosim::system::Algorithm::GaussSeidel, order: None, extrapolate_inputs: true, tolerance: None };
    let output = OutputSpec { record: Some(recorded(sel, c, None)), statistics_from: Some(floor.from), ..Default::default() };
    let sys = System { name: Some(name.to_string()), description: None, experiment, instances, signals, connections, output, file: sel.file.clone(), overrides: Vec::new(), variant: None, log: Default::default() };
    sys.revalidate()?;
    Ok(sys)
}

/// Runs a system in memory (nothing written). The engine's load warnings (a lenient exporter,
/// a unit on one side only) are the same for every run of a candidate: each is printed once.
pub fn execute(sys: &System) -> Result<Recording> {
    static SEEN: std::sync::Mutex<std::collections::BTreeSet<String>> = std::sync::Mutex::new(std::collections::BTreeSet::new());
    let mut master = cosim::master::Master::new(sys)?;
    {
        let mut seen = SEEN.lock().unwrap_or_else(std::sync::PoisonError::into_inner);
        for w in &master.warnings {
            if seen.insert(w.clone()) {
                eprintln!("warning: {w}");
            }
        }
    }
    master.run(&cosim::master::RunOptions { progress: false })
}

/// The sampling rate of a recording made every `every` steps of `step`.
pub fn rate(sys: &System) -> f64 {
    1.0 / (sys.experiment.step * sys.output.every.unwrap_or(1) as f64)
}

/// The logarithmic sine sweep from `f0` to `f1` Hz over `duration` s at constant acceleration
/// amplitude `amplitude`, sampled at `fs`: z = Z(t) sin(phi(t)), Z = amplitude / (2 pi f(t))^2,
/// f(t) = f0 e^(k t); v and a are z's exact derivatives.
pub fn sweep(amplitude: f64, f0: f64, f1: f64, duration: f64, fs: f64) -> FloorMotion {
    let k = (f1 / f0).ln() / duration;
    let tau = std::f64::consts::TAU;
    let n = (duration * fs).round() as usize + 1;
    let mut m = FloorMotion { time: Vec::with_capacity(n), z: Vec::with_capacity(n), v: Vec::with_capacity(n), a: Vec::with_capacity(n), from: 0.0 };
    for i in 0..n {
        let t = i as f64 / fs;
        let f = f0 * (k * t).exp();
        let phi = tau * f0 * ((k * t).exp() - 1.0) / k;
        let (dphi, ddphi) = (tau * f, tau * f * k);
        let amp = amplitude / (tau * f).powi(2);
        let (d_amp, dd_amp) = (-2.0 * k * amp, 4.0 * k * k * amp);
        let (s, c) = phi.sin_cos();
        m.time.push(t);
        m.z.push(amp * s);
        m.v.push(d_amp * s + amp * dphi * c);
        m.a.push(dd_amp * s + 2.0 * d_amp * dphi * c + amp * ddphi * c - amp * dphi * dphi * s);
    }
    m
}
