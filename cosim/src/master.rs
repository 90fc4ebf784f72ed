//! Fixed-step master algorithms (Jacobi, Gauss-Seidel) over FMI 2.0 co-simulation instances,
//! with optional first-order input extrapolation and a stability guard.
//!
//! Every value the master moves lives in one flat array of "slots"; the stepping loop only
//! copies between slots and FMU buffers that were sized before it started (no allocation, no
//! name look-up per step).
//!
//! Timing: FMU outputs are read after each doStep. Jacobi sets every input from the outputs at
//! t_k. Gauss-Seidel steps the FMUs in order, so an input from an FMU earlier in the order
//! carries its value at t_{k+1}, one from later in the order its value at t_k. Signal sources
//! are evaluated at t_k. With extrapolation on, an FMU that declares canInterpolateInputs also
//! receives the first derivative: the source's exact one for signals; for FMU outputs the
//! difference quotient of the last two values, so that an upstream input is interpolated over
//! [t_k, t_{k+1}] and a not-yet-stepped one is extrapolated from t_k.

use crate::error::{Error, Result};
use crate::fmu::{Fmu, ModelDescription, Slave, StepOutcome, VarType};
use crate::record::Recording;
use crate::source::Signal;
use crate::system::{Algorithm, Endpoint, Resolved, System, Value};
use std::sync::Arc;
use std::sync::atomic::{AtomicI32, AtomicU64, AtomicUsize, Ordering};

/// The guard's window: mean squares are compared over consecutive windows of this many steps.
const GUARD_WINDOW: usize = 10;
/// A window whose mean square exceeds the previous one by this factor counts as growth...
const GUARD_RATIO: f64 = 2.0;
/// ...and this many growing windows in a row is divergence (amplitude x16 in 80 steps).
const GUARD_COUNT: u32 = 8;
/// ...provided the growth is not slowing down: the later half of those windows must grow at
/// least this fraction (in log) of the earlier half (see `Growth::window`)...
const GUARD_STEADY: f64 = 0.9;
/// ...and has taken the signal beyond its level so far: a mean square above this many times the
/// mean over all earlier windows (rms x4). A smooth signal rising out of a near-double zero (a
/// force lingering near 0 for 30 ms, then back to its usual swing) grows geometrically for a
/// few windows too; only a divergence leaves the range the run has seen.
const GUARD_LEVEL: f64 = 16.0;

/// Detects sustained geometric growth from the mean squares of consecutive windows.
#[derive(Debug, Clone, Default)]
struct Growth {
    prev_ms: f64,
    /// Sum and count of the mean squares of all windows so far.
    total_ms: f64,
    windows: f64,
    /// The last GUARD_COUNT window ratios (ring buffer, `next` is the oldest).
    ratios: [f64; GUARD_COUNT as usize],
    next: usize,
    filled: usize,
}

impl Growth {
    /// Feeds one window's mean square; `Some(amplitude growth)` when divergence is detected:
    /// every one of the last GUARD_COUNT windows grew by more than GUARD_RATIO, and the growth
    /// is not slowing down (the later half's mean log-ratio is at least GUARD_STEADY of the
    /// earlier half's). Geometric growth keeps its ratio; a response starting from rest grows
    /// like a power of t, whose window ratios ((j+1)/j)^p fall steadily.
    fn window(&mut self, ms: f64) -> Option<f64> {
        let ratio = if self.prev_ms > f64::MIN_POSITIVE { ms / self.prev_ms } else { 0.0 };
        self.prev_ms = ms;
        let beyond = ms > GUARD_LEVEL * self.total_ms / self.windows.max(1.0);
        self.total_ms += ms;
        self.windows += 1.0;
        if !(ratio > GUARD_RATIO) {
            self.filled = 0;
            return None;
        }
        let n = GUARD_COUNT as usize;
        self.ratios[self.next] = ratio;
        self.next = (self.next + 1) % n;
        self.filled = (self.filled + 1).min(n);
        if self.filled < n {
            return None;
        }
        // Oldest first.
        let log = |i: usize| self.ratios[(self.next + i) % n].ln();
        let early: f64 = (0..n / 2).map(log).sum();
        let late: f64 = (n / 2..n).map(log).sum();
        (late >= GUARD_STEADY * early && beyond).then(|| (0.5 * (early + late)).exp())
    }
}

/// Reads from one instance into slots, by type.
#[derive(Default)]
struct ReadPlan {
    real_vrs: Vec<u32>,
    real_slots: Vec<usize>,
    real_buf: Vec<f64>,
    int_vrs: Vec<u32>,
    int_slots: Vec<usize>,
    bool_vrs: Vec<u32>,
    bool_slots: Vec<usize>,
    int_buf: Vec<i32>,
    bool_buf: Vec<i32>,
}

/// Writes from slots into one instance's inputs, by type.
#[derive(Default)]
struct WritePlan {
    real_vrs: Vec<u32>,
    real_src: Vec<usize>,
    real_gain: Vec<f64>,
    /// Whether the source has already stepped in this macro step when this instance is set
    /// (Gauss-Seidel, upstream in the order): then its slot holds t_{k+1}.
    real_ahead: Vec<bool>,
    real_buf: Vec<f64>,
    int_vrs: Vec<u32>,
    int_src: Vec<usize>,
    bool_vrs: Vec<u32>,
    bool_src: Vec<usize>,
    int_buf: Vec<i32>,
    bool_buf: Vec<i32>,
    /// Input derivatives are passed (canInterpolateInputs and extrapolation on).
    derivatives: bool,
    orders: Vec<i32>,
    der_buf: Vec<f64>,
}

pub struct Master {
    names: Vec<String>,
    instances: Vec<Slave>,
    descriptions: Vec<ModelDescription>,
    signals: Vec<Signal>,
    /// The time the signals were last evaluated at.
    signal_time: f64,
    /// Per signal: value and derivative buffers, one entry per port.
    signal_buf: Vec<(Vec<f64>, Vec<f64>)>,
    /// Slot for each (signal, port) that is used, else usize::MAX.
    signal_slots: Vec<Vec<usize>>,
    values: Vec<f64>,
    previous: Vec<f64>,
    /// Exact derivatives of signal slots; NaN marks FMU slots (difference quotients instead).
    signal_der: Vec<f64>,
    /// Some instance receives input derivatives (else the signals' derivatives are not evaluated).
    derivatives: bool,
    reads: Vec<ReadPlan>,
    writes: Vec<WritePlan>,
    order: Vec<usize>,
    algorithm: Algorithm,
    start: f64,
    step: f64,
    steps: usize,
    stop: f64,
    tolerance: Option<f64>,
    parameters: Vec<Vec<(usize, Value)>>,
    /// (column, slot)
    recorded: Vec<(String, usize, Option<String>)>,
    /// One recorded row, filled from the slots before it goes to the sink (sized once).
    row: Vec<f64>,
    record_every: usize,
    /// Guarded Real slots that feed connections, with the label of a connection each feeds
    /// and the instance whose output it is (None for a signal).
    guarded: Vec<(usize, String, Option<usize>)>,
    /// The slots of `guarded`, for the per-step loop.
    guard_slots: Vec<usize>,
    guard_sum: Vec<f64>,
    guard: Vec<Growth>,
    pub warnings: Vec<String>,
    /// Set (to the signal number) by a SIGINT/SIGTERM handler: stop at the next step.
    interrupt: Option<&'static AtomicI32>,
    /// What is being called, for a watchdog thread (`--timeout`).
    watch: Option<Arc<CallWatch>>,
}

/// How a run that was not stopped by a fault ended.
#[derive(Debug, Clone, PartialEq)]
pub enum End {
    /// At stop.
    Complete,
    /// An instance asked to end the run (fmi2Discard, then fmi2Terminated = true) on the step
    /// from `time`, the last communication point.
    Terminated { instance: String, time: f64 },
}

/// The FMU call in progress, published for a watchdog on another thread: `seq` is odd while a
/// call is in progress and changes with every call, so a watchdog that sees the same odd value
/// for longer than its timeout has found a call that does not return.
#[derive(Debug, Default)]
pub struct CallWatch {
    seq: AtomicU64,
    instance: AtomicUsize,
    call: AtomicUsize,
    time: AtomicU64,
}

/// The calls [`CallWatch`] names.
const CALLS: [&str; 5] = [
    "initialisation (fmi2SetupExperiment .. fmi2ExitInitializationMode)",
    "fmi2DoStep",
    "setting inputs (fmi2SetXXX)",
    "reading outputs (fmi2GetXXX)",
    "fmi2Terminate",
];
const INIT: usize = 0;
const DO_STEP: usize = 1;
const SET: usize = 2;
const GET: usize = 3;
const TERMINATE: usize = 4;

impl CallWatch {
    #[inline]
    fn enter(&self, instance: usize, call: usize, t: f64) {
        self.instance.store(instance, Ordering::Relaxed);
        self.call.store(call, Ordering::Relaxed);
        self.time.store(t.to_bits(), Ordering::Relaxed);
        self.seq.fetch_add(1, Ordering::Release);
    }

    #[inline]
    fn leave(&self) {
        self.seq.fetch_add(1, Ordering::Release);
    }

    /// (sequence number, instance index, call, simulation time) when a call is in progress.
    pub fn current(&self) -> Option<(u64, usize, &'static str, f64)> {
        let seq = self.seq.load(Ordering::Acquire);
        (seq % 2 == 1).then(|| {
            (seq, self.instance.load(Ordering::Relaxed), CALLS[self.call.load(Ordering::Relaxed)], f64::from_bits(self.time.load(Ordering::Relaxed)))
        })
    }
}

/// Where recorded rows go: kept in memory ([`Recording`]), or streamed to disk / reduced on
/// the fly by the caller, so that a long run's memory does not grow with its duration.
pub trait Sink {
    /// One recorded row: the time and the values in the order of [`Master::recorded_columns`].
    /// Called from the stepping loop: an implementation should not allocate per row.
    fn row(&mut self, t: f64, values: &[f64]) -> Result<()>;
}

/// Rows streamed to a CSV file (call `finish` to rename it into place).
impl Sink for crate::record::CsvStream {
    fn row(&mut self, t: f64, values: &[f64]) -> Result<()> {
        crate::record::CsvStream::row(self, t, values)
    }
}

/// Only the summary's statistics: memory independent of the duration.
impl Sink for crate::record::Statistics {
    fn row(&mut self, t: f64, values: &[f64]) -> Result<()> {
        crate::record::Statistics::row(self, t, values);
        Ok(())
    }
}

impl Sink for Recording {
    fn row(&mut self, t: f64, values: &[f64]) -> Result<()> {
        self.push_row(t, values);
        Ok(())
    }
}

/// How far a run got, for a useful error.
pub struct RunOptions {
    pub progress: bool,
}

impl Master {
    /// Loads every FMU of the system, resolves and checks all names, instantiates.
    pub fn new(system: &System) -> Result<Master> {
        // An out-of-process FMU's binary is never loaded here: only its description is read.
        let mut fmus = Vec::new();
        let mut descriptions = Vec::new();
        for spec in system.instances.values() {
            if spec.out_of_process {
                descriptions.push(crate::fmu::read_description(&spec.fmu)?.0);
                fmus.push(None);
            } else {
                let f = Fmu::load(&spec.fmu)?;
                descriptions.push(f.description.clone());
                fmus.push(Some(f));
            }
        }
        let mut signals = Vec::new();
        for (name, s) in system.signals.iter() {
            signals.push(Signal::new(s, name, system.experiment.start).map_err(|p| Error::System { file: system.file.clone(), problem: p })?);
        }
        let ports: Vec<_> = signals.iter().map(|s| s.ports()).collect();
        let refs: Vec<&ModelDescription> = descriptions.iter().collect();
        let resolved = system.resolve(&refs, &ports)?;
        let mut warnings = resolved.warnings.clone();
        for (name, md) in resolved.instance_names.iter().zip(&descriptions) {
            for w in &md.warnings {
                warnings.push(format!("{name}: {w}"));
            }
        }
        let logging = system.instance_logging(&descriptions)?;
        let mut instances = Vec::new();
        for (((name, fmu), log), spec) in resolved.instance_names.iter().zip(&fmus).zip(logging).zip(system.instances.values()) {
            instances.push(match fmu {
                Some(f) => Slave::Local(f.instantiate(name, log)?),
                None => Slave::Remote(Box::new(crate::fmu::proxy::Remote::spawn(&spec.fmu, name, log)?)),
            });
        }
        let e = &system.experiment;
        check_step_divides(system)?;
        Self::build(
            resolved,
            instances,
            descriptions,
            signals,
            e.algorithm,
            e.start,
            e.step,
            system.steps(),
            e.tolerance,
            e.extrapolate_inputs,
            system.output.every.unwrap_or(1),
            warnings,
        )
    }

    #[allow(clippy::too_many_arguments)]
    fn build(
        r: Resolved,
        instances: Vec<Slave>,
        descriptions: Vec<ModelDescription>,
        signals: Vec<Signal>,
        algorithm: Algorithm,
        start: f64,
        step: f64,
        steps: usize,
        tolerance: Option<f64>,
        extrapolate: bool,
        record_every: usize,
        warnings: Vec<String>,
    ) -> Result<Master> {
        let n = instances.len();
        let mut slots_of: std::collections::HashMap<Endpoint, usize> = Default::default();
        let mut reads: Vec<ReadPlan> = (0..n).map(|_| ReadPlan::default()).collect();
        let mut signal_slots: Vec<Vec<usize>> = signals.iter().map(|s| vec![usize::MAX; s.ports().len()]).collect();
        let mut count = 0usize;
        let mut slot = |e: Endpoint, reads: &mut Vec<ReadPlan>, signal_slots: &mut Vec<Vec<usize>>| -> usize {
            if let Some(&s) = slots_of.get(&e) {
                return s;
            }
            let s = count;
            count += 1;
            slots_of.insert(e, s);
            match e {
                Endpoint::Fmu { instance, variable } => {
                    let v = &descriptions[instance].variables[variable];
                    let p = &mut reads[instance];
                    match v.ty {
                        VarType::Real => {
                            p.real_vrs.push(v.value_reference);
                            p.real_slots.push(s);
                        }
                        VarType::Integer | VarType::Enumeration => {
                            p.int_vrs.push(v.value_reference);
                            p.int_slots.push(s);
                        }
                        VarType::Boolean => {
                            p.bool_vrs.push(v.value_reference);
                            p.bool_slots.push(s);
                        }
                        VarType::String => unreachable!("String endpoints are refused by System::resolve"),
                    }
                }
                Endpoint::Signal { source, port } => signal_slots[source][port] = s,
            }
            s
        };
        let position: Vec<usize> = (0..n).map(|i| r.order.iter().position(|&o| o == i).expect("order lists every instance")).collect();
        let mut writes: Vec<WritePlan> = (0..n).map(|_| WritePlan::default()).collect();
        let mut guarded = Vec::new();
        for c in &r.connections {
            let s = slot(c.from, &mut reads, &mut signal_slots);
            let vr = descriptions[c.to_instance].variables[c.to_variable].value_reference;
            let w = &mut writes[c.to_instance];
            match c.ty {
                VarType::Real => {
                    w.real_vrs.push(vr);
                    w.real_src.push(s);
                    w.real_gain.push(c.gain);
                    let ahead = match c.from {
                        Endpoint::Fmu { instance, .. } => algorithm == Algorithm::GaussSeidel && position[instance] < position[c.to_instance],
                        Endpoint::Signal { .. } => false,
                    };
                    w.real_ahead.push(ahead);
                    if !guarded.iter().any(|(g, _, _)| *g == s) {
                        let source = match c.from {
                            Endpoint::Fmu { instance, .. } => Some(instance),
                            Endpoint::Signal { .. } => None,
                        };
                        guarded.push((s, c.label.clone(), source));
                    }
                }
                VarType::Integer | VarType::Enumeration => {
                    w.int_vrs.push(vr);
                    w.int_src.push(s);
                }
                VarType::Boolean => {
                    w.bool_vrs.push(vr);
                    w.bool_src.push(s);
                }
                VarType::String => unreachable!("String connections are refused by System::resolve"),
            }
        }
        let mut recorded = Vec::new();
        for (name, e) in &r.recorded {
            let s = slot(*e, &mut reads, &mut signal_slots);
            let unit = match *e {
                Endpoint::Fmu { instance, variable } => descriptions[instance].variables[variable].unit.clone(),
                Endpoint::Signal { source, port } => signals[source].ports()[port].1.clone(),
            };
            recorded.push((name.clone(), s, unit));
        }
        for (i, w) in writes.iter_mut().enumerate() {
            w.real_buf = vec![0.0; w.real_vrs.len()];
            w.int_buf = vec![0; w.int_vrs.len()];
            w.bool_buf = vec![0; w.bool_vrs.len()];
            w.derivatives = extrapolate && descriptions[i].co_simulation.can_interpolate_inputs && !w.real_vrs.is_empty();
            w.orders = vec![1; w.real_vrs.len()];
            w.der_buf = vec![0.0; w.real_vrs.len()];
        }
        for p in reads.iter_mut() {
            p.real_buf = vec![0.0; p.real_vrs.len()];
            p.int_buf = vec![0; p.int_vrs.len()];
            p.bool_buf = vec![0; p.bool_vrs.len()];
        }
        let ng = guarded.len();
        let derivatives = writes.iter().any(|w| w.derivatives);
        let signal_buf = signals.iter().map(|s| (vec![0.0; s.ports().len()], vec![0.0; s.ports().len()])).collect();
        Ok(Master {
            names: r.instance_names,
            instances,
            descriptions,
            signals,
            signal_buf,
            signal_time: f64::NAN,
            signal_slots,
            values: vec![0.0; count],
            previous: vec![0.0; count],
            signal_der: vec![0.0; count],
            derivatives,
            reads,
            writes,
            order: r.order,
            algorithm,
            start,
            step,
            steps,
            stop: start + steps as f64 * step,
            tolerance,
            parameters: r.parameters,
            row: vec![0.0; recorded.len()],
            recorded,
            record_every,
            guard_slots: guarded.iter().map(|(s, _, _)| *s).collect(),
            guarded,
            guard_sum: vec![0.0; ng],
            guard: vec![Growth::default(); ng],
            warnings,
            interrupt: None,
            watch: None,
        })
    }

    /// Stop at the next communication point once `flag` is non-zero (the signal number, set by
    /// a SIGINT/SIGTERM handler); the run then ends with [`Error::Interrupted`].
    pub fn set_interrupt(&mut self, flag: &'static AtomicI32) {
        self.interrupt = Some(flag);
    }

    /// Publish every FMU call on `watch` (for a watchdog thread).
    pub fn set_watch(&mut self, watch: Arc<CallWatch>) {
        self.watch = Some(watch);
    }

    /// The directories the FMUs were unpacked into (for a watchdog that exits the process).
    pub fn unpacked_dirs(&self) -> Vec<std::path::PathBuf> {
        let mut dirs: Vec<_> = self.instances.iter().map(|i| i.unpacked_dir().to_path_buf()).collect();
        dirs.dedup();
        dirs
    }

    #[inline(always)]
    fn enter(&self, instance: usize, call: usize, t: f64) {
        if let Some(w) = &self.watch {
            w.enter(instance, call, t);
        }
    }

    #[inline(always)]
    fn leave(&self) {
        if let Some(w) = &self.watch {
            w.leave();
        }
    }

    /// Each instance's model description, in the order of [`instance_names`](Self::instance_names).
    pub fn descriptions(&self) -> &[ModelDescription] {
        &self.descriptions
    }

    pub fn instance_names(&self) -> &[String] {
        &self.names
    }

    #[inline]
    fn read(&mut self, i: usize) -> Result<()> {
        self.enter(i, GET, self.signal_time);
        let r = self.read_values(i);
        self.leave();
        r
    }

    #[inline]
    fn write(&mut self, i: usize) -> Result<()> {
        self.enter(i, SET, self.signal_time);
        let r = self.write_values(i);
        self.leave();
        r
    }

    fn read_values(&mut self, i: usize) -> Result<()> {
        let p = &mut self.reads[i];
        let inst = &mut self.instances[i];
        if !p.real_vrs.is_empty() {
            inst.get_real(&p.real_vrs, &mut p.real_buf)?;
            if self.derivatives {
                for (&s, &v) in p.real_slots.iter().zip(&p.real_buf) {
                    self.previous[s] = self.values[s];
                    self.values[s] = v;
                }
            } else {
                for (&s, &v) in p.real_slots.iter().zip(&p.real_buf) {
                    self.values[s] = v;
                }
            }
        }
        if !p.int_vrs.is_empty() {
            inst.get_integer(&p.int_vrs, &mut p.int_buf)?;
            for (k, &s) in p.int_slots.iter().enumerate() {
                self.previous[s] = self.values[s];
                self.values[s] = p.int_buf[k] as f64;
            }
        }
        if !p.bool_vrs.is_empty() {
            inst.get_boolean(&p.bool_vrs, &mut p.bool_buf)?;
            for (k, &s) in p.bool_slots.iter().enumerate() {
                self.previous[s] = self.values[s];
                self.values[s] = p.bool_buf[k] as f64;
            }
        }
        Ok(())
    }

    fn write_values(&mut self, i: usize) -> Result<()> {
        let w = &mut self.writes[i];
        let inst = &mut self.instances[i];
        if !w.real_vrs.is_empty() {
            if w.derivatives {
                for k in 0..w.real_vrs.len() {
                    let s = w.real_src[k];
                    let g = w.real_gain[k];
                    let (value, der) = if !self.signal_der[s].is_nan() {
                        (self.values[s], self.signal_der[s])
                    } else {
                        let d = (self.values[s] - self.previous[s]) / self.step;
                        // Upstream (already at t_{k+1}): interpolate from t_k; else extrapolate.
                        (if w.real_ahead[k] { self.previous[s] } else { self.values[s] }, d)
                    };
                    w.real_buf[k] = g * value;
                    w.der_buf[k] = g * der;
                }
            } else {
                for ((b, &s), &g) in w.real_buf.iter_mut().zip(&w.real_src).zip(&w.real_gain) {
                    *b = g * self.values[s];
                }
            }
            inst.set_real(&w.real_vrs, &w.real_buf)?;
            if w.derivatives {
                inst.set_real_input_derivatives(&w.real_vrs, &w.orders, &w.der_buf)?;
            }
        }
        if !w.int_vrs.is_empty() {
            for (k, &s) in w.int_src.iter().enumerate() {
                w.int_buf[k] = self.values[s] as i32;
            }
            inst.set_integer(&w.int_vrs, &w.int_buf)?;
        }
        if !w.bool_vrs.is_empty() {
            for (k, &s) in w.bool_src.iter().enumerate() {
                w.bool_buf[k] = (self.values[s] != 0.0) as i32;
            }
            inst.set_boolean(&w.bool_vrs, &w.bool_buf)?;
        }
        Ok(())
    }

    fn evaluate_signals(&mut self, t: f64) {
        // Evaluated once per time (recording and the next step share t_{k+1}), so that
        // `previous` keeps the value of the previous communication point.
        if t == self.signal_time {
            return;
        }
        self.signal_time = t;
        for (j, sig) in self.signals.iter().enumerate() {
            let (v, d) = &mut self.signal_buf[j];
            if self.derivatives {
                sig.evaluate(t, v, d);
            } else {
                sig.evaluate_values(t, v);
            }
            // `previous` and the derivatives only matter to an instance that receives derivatives.
            if self.derivatives {
                for (p, &s) in self.signal_slots[j].iter().enumerate() {
                    if s != usize::MAX {
                        self.previous[s] = self.values[s];
                        self.values[s] = v[p];
                        // NaN (derivative not known exactly): difference quotient, as for FMU outputs.
                        self.signal_der[s] = d[p];
                    }
                }
            } else {
                for (&x, &s) in v.iter().zip(&self.signal_slots[j]) {
                    if s != usize::MAX {
                        self.values[s] = x;
                    }
                }
            }
        }
    }

    fn set_parameters(&mut self) -> Result<()> {
        for i in 0..self.instances.len() {
            let params = std::mem::take(&mut self.parameters[i]);
            for (v, value) in &params {
                let vr = [self.descriptions[i].variables[*v].value_reference];
                let inst = &mut self.instances[i];
                match value {
                    Value::Real(x) => inst.set_real(&vr, &[*x])?,
                    Value::Integer(x) => inst.set_integer(&vr, &[*x])?,
                    Value::Boolean(b) => inst.set_boolean(&vr, &[*b as i32])?,
                    Value::String(s) => inst.set_string(&vr, &[s.as_str()])?,
                }
            }
            self.parameters[i] = params;
        }
        Ok(())
    }

    /// Initialisation per FMI 2.0: setup, parameters, initialisation mode with the connection
    /// values propagated (once per instance, so values pass along any chain), exit.
    fn initialize(&mut self) -> Result<()> {
        let stop = Some(self.stop);
        // The watchdog names the first instance for the calls it cannot tell apart here.
        self.enter(0, INIT, self.start);
        for inst in self.instances.iter_mut() {
            inst.setup_experiment(self.tolerance, self.start, stop)?;
        }
        self.set_parameters()?;
        for inst in self.instances.iter_mut() {
            inst.enter_initialization_mode()?;
        }
        self.leave();
        self.signal_der.iter_mut().for_each(|d| *d = f64::NAN);
        self.evaluate_signals(self.start);
        for _ in 0..self.instances.len().max(1) {
            for k in 0..self.order.len() {
                let i = self.order[k];
                self.write(i)?;
                self.read(i)?;
            }
        }
        for i in 0..self.instances.len() {
            self.enter(i, INIT, self.start);
            self.instances[i].exit_initialization_mode()?;
            self.leave();
        }
        for i in 0..self.instances.len() {
            self.read(i)?;
        }
        // No history before the start: derivatives start at zero.
        self.previous.copy_from_slice(&self.values);
        Ok(())
    }

    /// Steps instance i from t to t_next; the step is their difference, so that every FMU's
    /// own time lands exactly on the next communication point (as FMPy's simulate_fmu does;
    /// tests/tests/fmpy_vs_harness.rs compares to 1e-9). The difference varies in the last bits
    /// from step to step: an FMU that caches a discretisation by exact step equality would
    /// recompute it every step (Ride.fmu did, BENCHMARKS.md "Regression"; it now compares the step
    /// to 1e-12 relative).
    #[inline]
    fn step_instance(&mut self, i: usize, t: f64, t_next: f64) -> Result<Option<End>> {
        self.enter(i, DO_STEP, t);
        let r = self.instances[i].do_step(t, t_next - t);
        self.leave();
        match r? {
            StepOutcome::Completed => Ok(None),
            StepOutcome::Discarded => self.discarded(i, t),
        }
    }

    /// fmi2Discard: the end the FMU asked for if fmi2GetBooleanStatus(fmi2Terminated) says
    /// so (as FMPy does), else the run stops.
    #[cold]
    #[inline(never)]
    fn discarded(&mut self, i: usize, t: f64) -> Result<Option<End>> {
        if self.instances[i].terminated() {
            return Ok(Some(End::Terminated { instance: self.names[i].clone(), time: t }));
        }
        let log = self.instances[i].recent_log();
        Err(Error::Stopped {
            time: t,
            instance: Some(self.names[i].clone()),
            status: Some("fmi2Discard".into()),
            source: Box::new(Error::Simulation(format!(
                "instance '{}' discarded the step from t = {t} s (fmi2Discard, not terminated){}; try a smaller communication step than {} s",
                self.names[i],
                if log.is_empty() { String::new() } else { format!(": {}", log.join("; ")) },
                self.step
            ))),
        })
    }

    /// Non-finite values and geometric growth on any connection stop the run.
    /// `window_end`: step k + 1 closes a window of GUARD_WINDOW steps.
    fn guard(&mut self, window_end: bool, t: f64) -> Result<()> {
        let mut finite = true;
        for (sum, &s) in self.guard_sum.iter_mut().zip(&self.guard_slots) {
            let v = self.values[s];
            finite &= v.is_finite();
            *sum += v * v;
        }
        if !finite {
            let (s, label, source) = self.guarded.iter().find(|(s, _, _)| !self.values[*s].is_finite()).expect("a guarded value is not finite");
            return Err(Error::Stopped {
                time: t,
                instance: source.map(|i| self.names[i].clone()),
                status: None,
                source: Box::new(Error::Simulation(format!(
                    "the coupling diverged at t = {t} s: connection {label} carries {}; try a smaller communication step (e.g. {:e} s instead of {:e} s) or another algorithm/order",
                    self.values[*s],
                    self.step / 4.0,
                    self.step
                ))),
            });
        }
        if window_end {
            for g in 0..self.guarded.len() {
                let ms = self.guard_sum[g] / GUARD_WINDOW as f64;
                self.guard_sum[g] = 0.0;
                if let Some(growth) = self.guard[g].window(ms) {
                    return Err(Error::Simulation(format!(
                        "the coupling diverges at t = {t} s: the rms of connection {} grew {growth:.0}-fold over the last {} steps; try a smaller communication step (e.g. {:e} s instead of {:e} s) or another algorithm/order",
                        self.guarded[g].1,
                        GUARD_WINDOW * GUARD_COUNT as usize,
                        self.step / 4.0,
                        self.step
                    )));
                }
            }
        }
        Ok(())
    }

    /// A row with a non-finite value is not recorded: the run stops, naming the variable.
    fn record_row<S: Sink + ?Sized>(&mut self, sink: &mut S, t: f64) -> Result<()> {
        let mut finite = true;
        for (j, (_, s, _)) in self.recorded.iter().enumerate() {
            let v = self.values[*s];
            finite &= v.is_finite();
            self.row[j] = v;
        }
        if !finite {
            return Err(self.not_finite(t));
        }
        sink.row(t, &self.row)
    }

    #[cold]
    #[inline(never)]
    fn not_finite(&self, t: f64) -> Error {
        let j = self.row.iter().position(|v| !v.is_finite()).expect("a recorded value is not finite");
        let name = &self.recorded[j].0;
        let instance = self.names.iter().find(|n| name.strip_prefix(n.as_str()).is_some_and(|r| r.starts_with('.'))).cloned();
        Error::Stopped {
            time: t,
            instance,
            status: None,
            source: Box::new(Error::Simulation(format!("recorded variable {name} is {} (the row is not recorded)", self.row[j]))),
        }
    }

    /// The recorded columns (name, unit), in the order of the values a [`Sink`] receives.
    pub fn recorded_columns(&self) -> Vec<(String, Option<String>)> {
        self.recorded.iter().map(|(n, _, u)| (n.clone(), u.clone())).collect()
    }

    /// Runs from start to stop and returns the recorded values (held in memory: refused with
    /// its size when it cannot fit).
    pub fn run(&mut self, options: &RunOptions) -> Result<Recording> {
        let rows = self.steps / self.record_every + 2;
        let mut rec = Recording::new(self.recorded_columns());
        crate::record::check_fits(rows, self.recorded.len() + 1, "the recording")?;
        rec.reserve_rows(rows);
        self.run_into(options, &mut rec)?;
        Ok(rec)
    }

    /// Runs from start to stop, handing every recorded row to `sink` as it is produced: with a
    /// sink that streams to disk or reduces on the fly, memory does not grow with the duration.
    ///
    /// A run that stops early returns [`Error::Stopped`] (with the simulation time and the
    /// instance) or [`Error::Interrupted`]; the sink has every row up to then. The instances are
    /// terminated on every path where they still can be.
    pub fn run_into<S: Sink + ?Sized>(&mut self, options: &RunOptions, sink: &mut S) -> Result<End> {
        let mut now = self.start;
        let r = self.steps_into(options, sink, &mut now);
        let r = r.map_err(|e| match e {
            Error::Fmi { ref instance, ref status, .. } => {
                Error::Stopped { time: now, instance: Some(instance.clone()), status: Some(status.clone()), source: Box::new(e) }
            }
            e @ (Error::Stopped { .. } | Error::Interrupted { .. }) => e,
            e => Error::Stopped { time: now, instance: None, status: None, source: Box::new(e) },
        });
        // fmi2Terminate where allowed: not after an error (the instance may be in an error state;
        // it is freed on drop).
        if r.is_ok() || matches!(r, Err(Error::Interrupted { .. })) {
            for i in 0..self.instances.len() {
                self.enter(i, TERMINATE, now);
                let t = self.instances[i].terminate();
                self.leave();
                if let Err(e) = t
                    && r.is_ok()
                {
                    return Err(Error::Stopped { time: now, instance: Some(self.names[i].clone()), status: None, source: Box::new(e) });
                }
            }
        }
        r
    }

    fn steps_into<S: Sink + ?Sized>(&mut self, options: &RunOptions, sink: &mut S, now: &mut f64) -> Result<End> {
        self.initialize()?;
        self.record_row(sink, self.start)?;
        let bar = if options.progress && self.steps >= 10_000 {
            let b = indicatif::ProgressBar::new(self.steps as u64);
            b.set_style(
                indicatif::ProgressStyle::with_template("{bar:40} {pos}/{len} steps, {elapsed} elapsed, {eta} left")
                    .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar()),
            );
            Some(b)
        } else {
            None
        };
        // Countdowns to the next guard window's end and the next recorded row (no division per step).
        let (mut to_window, mut to_row) = (GUARD_WINDOW, self.record_every);
        let mut end = End::Complete;
        'steps: for k in 0..self.steps {
            // Times from the step count, not by accumulation, so that t_N = stop exactly.
            let t = self.start + k as f64 * self.step;
            let t_next = self.start + (k + 1) as f64 * self.step;
            *now = t;
            if let Some(flag) = self.interrupt {
                let signal = flag.load(Ordering::Relaxed);
                if signal != 0 {
                    return Err(Error::Interrupted { signal: signal_name(signal), time: t });
                }
            }
            self.evaluate_signals(t);
            match self.algorithm {
                Algorithm::Jacobi => {
                    for i in 0..self.instances.len() {
                        self.write(i)?;
                    }
                    for i in 0..self.instances.len() {
                        if let Some(e) = self.step_instance(i, t, t_next)? {
                            end = e;
                            break 'steps;
                        }
                    }
                    for i in 0..self.instances.len() {
                        self.read(i)?;
                    }
                }
                Algorithm::GaussSeidel => {
                    for o in 0..self.order.len() {
                        let i = self.order[o];
                        self.write(i)?;
                        if let Some(e) = self.step_instance(i, t, t_next)? {
                            end = e;
                            break 'steps;
                        }
                        self.read(i)?;
                    }
                }
            }
            *now = t_next;
            to_window -= 1;
            let window_end = to_window == 0;
            if window_end {
                to_window = GUARD_WINDOW;
            }
            self.guard(window_end, t_next)?;
            to_row -= 1;
            if to_row == 0 || k + 1 == self.steps {
                to_row = self.record_every;
                // Signals recorded at t_{k+1} too, like the FMU outputs.
                self.evaluate_signals(t_next);
                self.record_row(sink, t_next)?;
            }
            if let Some(b) = &bar
                && k % 1000 == 0
            {
                b.set_position(k as u64);
            }
        }
        if let Some(b) = bar {
            b.finish_and_clear();
        }
        Ok(end)
    }
}

fn signal_name(signal: i32) -> &'static str {
    match signal {
        libc::SIGINT => "SIGINT",
        libc::SIGTERM => "SIGTERM",
        _ => "a signal",
    }
}

/// A fixed-step master takes (stop - start) / step steps: refused unless that is an integer
/// count >= 1 within rounding (a last shorter step would change the FMUs' step for one step
/// only; running past stop, or not at all, would be silent).
fn check_step_divides(system: &System) -> Result<()> {
    let e = &system.experiment;
    let n = (e.stop - e.start) / e.step;
    let whole = n.round();
    if whole >= 1.0 && (n - whole).abs() <= 1e-9 + 1e-12 * n {
        return Ok(());
    }
    let suggest = (e.stop - e.start) / n.ceil().max(1.0);
    Err(Error::System {
        file: system.file.clone(),
        problem: format!(
            "experiment.step = {} s does not divide the run from start = {} s to stop = {} s ({n} steps); a fixed-step master needs a whole number of steps: e.g. step = {suggest} s",
            e.step, e.start, e.stop
        ),
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Feeds a sampled signal through the window logic; the window index where it trips.
    fn trips(signal: impl Fn(usize) -> f64, steps: usize) -> Option<usize> {
        let mut g = Growth::default();
        let mut sum = 0.0;
        for k in 0..steps {
            sum += signal(k).powi(2);
            if (k + 1) % GUARD_WINDOW == 0 {
                if g.window(sum / GUARD_WINDOW as f64).is_some() {
                    return Some(k);
                }
                sum = 0.0;
            }
        }
        None
    }

    #[test]
    fn geometric_growth_trips_and_power_laws_do_not() {
        // An unstable coupling: x 1.1 per step with sign alternation (a typical Jacobi mode).
        let k = trips(|k| (-1.1f64).powi(k as i32), 2000).expect("geometric growth must trip");
        assert!(k < 200, "tripped late, at step {k}");
        // Responses from rest: powers of t up to 12, and a resonance building up linearly.
        for p in [1, 2, 6, 12] {
            assert_eq!(trips(|k| (k as f64).powi(p), 2000), None, "t^{p} must not trip");
        }
        assert_eq!(trips(|k| k as f64 * (0.3 * k as f64).sin(), 5000), None);
        // Steady and decaying signals.
        assert_eq!(trips(|k| (0.05 * k as f64).sin(), 5000), None);
        assert_eq!(trips(|k| 0.99f64.powi(k as i32), 5000), None);
    }

    /// The Jacobi transit vehicle at t = 664 s: the seat force (rms ~20 N) lingers near zero for
    /// 30 ms and swings back, its window mean squares rising geometrically for 8 windows. Within
    /// the level the run has seen this is not divergence; growth that carries on beyond it is.
    #[test]
    fn growth_back_to_the_usual_level_does_not_trip() {
        let mut g = Growth::default();
        for _ in 0..5000 {
            assert!(g.window(400.0).is_none());
        }
        let mut ms = 0.01;
        for _ in 0..12 {
            ms *= 3.0;
            assert!(g.window(ms).is_none(), "tripped at ms {ms}, below the run's level");
        }
        // 0.01 x 3^13 = 15943 > 16 x the mean square so far: the growth has left the range.
        assert!(g.window(ms * 3.0).is_some());
    }
}
