//! `harness bench`: what the master costs on top of the models, measured in one run and printed
//! as a table (BENCHMARKS.md records a run and the goals).
//!
//! Sections (`--only` picks some):
//! - `transit`: the full transit vehicle (terrain + 12-DOF ride + suspension seat, 1 ms, 120 s,
//!   every step recorded) through the master, with the built-in terrain and with Terrain.fmu;
//!   the same FMI calls from a minimal hand-written loop (the time inside the FMUs); the same
//!   linear vehicle stepped in-process without FMI (the monolithic floor). Master cost =
//!   (master - minimal loop) / (FMUs x steps).
//! - `boundary`: per-call cost of fmi2DoStep / fmi2SetReal / fmi2GetReal on a trivial model
//!   through the slave layer (fmi2-slave's generic C bodies, in-process) and through the harness's
//!   import (Seat.fmu, dlopen).
//! - `compaction`: 7-DOF ride + seat + compaction FMU at its 1e-4 s step.
//! - `third-party`: libcosim (libcosimpy) and FMPy's simulate_ssp on the SSP `harness export-ssp`
//!   writes for the same vehicle, same step, same recording (harness/benches/thirdparty.py).
//! - `sweep`: a sweep of independent runs on 1 and on 2 (all) cores.
//! - `memory`: peak RSS (VmHWM) of runs whose recording is reduced on the fly or streamed to
//!   disk, at two durations (a child process per duration, so earlier sections do not count).
//! - `reproduce`: `harness reproduce` and `harness reproduce --quick` end to end (child processes).
//! - `profile` (only on request): the three-FMU vehicle's loop alone, for `perf record`.

use cosim::error::{Error, Result};
use cosim::fmu::{Fmu, Instance};
use cosim::master::{Master, RunOptions, Sink};
use cosim::record::Recording;
use cosim::system::{Endpoint, System, Value};
use fmi2_slave::{Access, Model, StepError, Variable};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The benchmark inputs: system files under harness/benches/systems.
pub fn benches_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("benches")
}

/// The repository root (target/fmu, .venv).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Loads a system file, optionally with another stop time.
pub fn load_system(path: &Path, stop: Option<f64>, sets: &[String]) -> Result<System> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let mut sys = System::parse_with(&text, path, sets)?;
    if let Some(s) = stop {
        sys.experiment.stop = s;
    }
    sys.revalidate()?;
    Ok(sys)
}

/// A benchmark system under harness/benches/systems.
pub fn bench_system(name: &str, stop: Option<f64>) -> Result<System> {
    load_system(&benches_dir().join("systems").join(name), stop, &[])
}

/// This thread's CPU time, s: what a single-threaded run costs even while other processes share
/// the cores (time spent preempted does not count; page faults and cache effects still do).
pub fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec; CLOCK_THREAD_CPUTIME_ID is always available on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Wall-clock and thread CPU seconds of `f`.
fn timed<T>(f: impl FnOnce() -> Result<T>) -> Result<((f64, f64), T)> {
    let (t0, c0) = (Instant::now(), thread_cpu_s());
    let x = f()?;
    Ok(((t0.elapsed().as_secs_f64(), thread_cpu_s() - c0), x))
}

/// One measured master run: load (unpack, dlopen, instantiate) and run (initialise, step, record).
pub struct Timed {
    pub load_s: f64,
    pub run_s: f64,
    /// The run's CPU time (this thread).
    pub run_cpu_s: f64,
    pub steps: usize,
    pub fmus: usize,
}

impl Timed {
    pub fn per_step_us(&self) -> f64 {
        self.run_s / self.steps as f64 * 1e6
    }
}

/// Runs `sys` through the master, every recorded row kept in memory (as `harness run` does).
pub fn time_master(sys: &System) -> Result<(Timed, Recording)> {
    let t0 = Instant::now();
    let mut m = Master::new(sys)?;
    let load_s = t0.elapsed().as_secs_f64();
    let ((run_s, run_cpu_s), rec) = timed(|| m.run(&RunOptions { progress: false }))?;
    Ok((
        Timed {
            load_s,
            run_s,
            run_cpu_s,
            steps: sys.steps(),
            fmus: sys.instances.len(),
        },
        rec,
    ))
}

/// The same FMI calls as the master's Jacobi loop (SetReal, DoStep, GetReal per FMU per step)
/// from the least code that can make them: fixed value-reference arrays, a copy per connection,
/// the recorded values appended to a pre-sized vector. Its time is the time inside the FMUs plus
/// the harness's thin status-checking wrapper (`fmu::Instance`, a few ns a call); the master's
/// own cost is what the master takes beyond it. FMU outputs only (no built-in signals).
pub struct DirectLoop {
    instances: Vec<Instance>,
    /// Per instance: input value references and, per input, (source instance, output index).
    in_vrs: Vec<Vec<u32>>,
    in_src: Vec<Vec<(usize, usize)>>,
    in_buf: Vec<Vec<f64>>,
    out_vrs: Vec<Vec<u32>>,
    out_buf: Vec<Vec<f64>>,
    /// Recorded (instance, output index).
    recorded: Vec<(usize, usize)>,
    start: f64,
    step: f64,
    steps: usize,
    // Keeps the unpacked FMUs (and their libraries) alive as long as the instances.
    _fmus: Vec<Fmu>,
}

impl DirectLoop {
    pub fn new(sys: &System) -> Result<DirectLoop> {
        let fmus: Vec<Fmu> = sys.instances.values().map(|s| Fmu::load(&s.fmu)).collect::<Result<_>>()?;
        let refs: Vec<_> = fmus.iter().map(|f| &f.description).collect();
        let r = sys.resolve(&refs, &[])?;
        let n = fmus.len();
        let mut out_vars: Vec<Vec<usize>> = vec![Vec::new(); n];
        let out_index = |inst: usize, var: usize, out_vars: &mut Vec<Vec<usize>>| -> usize {
            if let Some(k) = out_vars[inst].iter().position(|&v| v == var) {
                return k;
            }
            out_vars[inst].push(var);
            out_vars[inst].len() - 1
        };
        let (mut in_vrs, mut in_src) = (vec![Vec::new(); n], vec![Vec::new(); n]);
        for c in &r.connections {
            let Endpoint::Fmu { instance, variable } = c.from else {
                return Err(Error::Other("the direct loop takes FMU outputs only (no built-in signals)".into()));
            };
            let k = out_index(instance, variable, &mut out_vars);
            in_vrs[c.to_instance].push(refs[c.to_instance].variables[c.to_variable].value_reference);
            in_src[c.to_instance].push((instance, k));
        }
        let mut recorded = Vec::new();
        for (_, e) in &r.recorded {
            let Endpoint::Fmu { instance, variable } = *e else {
                return Err(Error::Other("the direct loop records FMU outputs only".into()));
            };
            recorded.push((instance, out_index(instance, variable, &mut out_vars)));
        }
        let out_vrs: Vec<Vec<u32>> = out_vars
            .iter()
            .enumerate()
            .map(|(i, vs)| vs.iter().map(|&v| refs[i].variables[v].value_reference).collect())
            .collect();
        let mut instances = Vec::new();
        for (name, f) in r.instance_names.iter().zip(&fmus) {
            instances.push(f.instantiate(name, false)?);
        }
        let e = &sys.experiment;
        let stop = e.start + sys.steps() as f64 * e.step;
        for (i, inst) in instances.iter_mut().enumerate() {
            inst.setup_experiment(e.tolerance, e.start, Some(stop))?;
            for (v, value) in &r.parameters[i] {
                let vr = [refs[i].variables[*v].value_reference];
                match value {
                    Value::Real(x) => inst.set_real(&vr, &[*x])?,
                    Value::Integer(x) => inst.set_integer(&vr, &[*x])?,
                    Value::Boolean(b) => inst.set_boolean(&vr, &[*b as i32])?,
                    Value::String(s) => inst.set_string(&vr, &[s.as_str()])?,
                }
            }
        }
        let in_buf = in_vrs.iter().map(|v: &Vec<u32>| vec![0.0; v.len()]).collect();
        let out_buf = out_vrs.iter().map(|v| vec![0.0; v.len()]).collect();
        Ok(DirectLoop {
            instances,
            in_vrs,
            in_src,
            in_buf,
            out_vrs,
            out_buf,
            recorded,
            start: e.start,
            step: e.step,
            steps: sys.steps(),
            _fmus: fmus,
        })
    }

    fn set_inputs(&mut self, i: usize) -> Result<()> {
        for (k, &(j, o)) in self.in_src[i].iter().enumerate() {
            self.in_buf[i][k] = self.out_buf[j][o];
        }
        self.instances[i].set_real(&self.in_vrs[i], &self.in_buf[i])
    }

    /// Initialises (values passed along the chain once per instance, as the master does), steps
    /// to the end with every step recorded; returns the recording (time first, row-major).
    pub fn run(&mut self) -> Result<Vec<f64>> {
        let n = self.instances.len();
        for inst in self.instances.iter_mut() {
            inst.enter_initialization_mode()?;
        }
        for _ in 0..n {
            for i in 0..n {
                self.set_inputs(i)?;
                self.instances[i].get_real(&self.out_vrs[i], &mut self.out_buf[i])?;
            }
        }
        for i in 0..n {
            self.instances[i].exit_initialization_mode()?;
            self.instances[i].get_real(&self.out_vrs[i], &mut self.out_buf[i])?;
        }
        let width = self.recorded.len() + 1;
        let mut rec = Vec::with_capacity((self.steps + 1) * width);
        let push = |rec: &mut Vec<f64>, t: f64, out: &[Vec<f64>], recorded: &[(usize, usize)]| {
            rec.push(t);
            rec.extend(recorded.iter().map(|&(i, k)| out[i][k]));
        };
        push(&mut rec, self.start, &self.out_buf, &self.recorded);
        for k in 0..self.steps {
            let t = self.start + k as f64 * self.step;
            for i in 0..n {
                self.set_inputs(i)?;
            }
            // The step exactly as the master passes it (t_{k+1} - t_k, see Master::step_instance).
            let h = (self.start + (k + 1) as f64 * self.step) - t;
            for i in 0..n {
                self.instances[i].do_step(t, h)?;
            }
            for i in 0..n {
                self.instances[i].get_real(&self.out_vrs[i], &mut self.out_buf[i])?;
            }
            push(&mut rec, self.start + (k + 1) as f64 * self.step, &self.out_buf, &self.recorded);
        }
        for inst in self.instances.iter_mut() {
            inst.terminate()?;
        }
        Ok(rec)
    }
}

/// A model stepped in-process through its variable table (no C boundary, no FMU state machine):
/// accessors looked up by name once, then plain function calls.
pub struct Direct<M: Model> {
    pub model: M,
    vars: Vec<Variable<M>>,
}

impl<M: Model> Default for Direct<M> {
    fn default() -> Self {
        Direct {
            model: M::default(),
            vars: M::variables(),
        }
    }
}

impl<M: Model> Direct<M> {
    fn find(&self, name: &str) -> Result<&Variable<M>> {
        self.vars
            .iter()
            .find(|v| v.name == name)
            .ok_or_else(|| Error::Other(format!("{} has no variable '{name}'", M::NAME)))
    }

    pub fn getter(&self, name: &str) -> Result<fn(&M) -> f64> {
        match self.find(name)?.access {
            Access::Real { get, .. } => Ok(get),
            _ => Err(Error::Other(format!("{}.{name} is not Real", M::NAME))),
        }
    }

    pub fn setter(&self, name: &str) -> Result<fn(&mut M, f64)> {
        match self.find(name)?.access {
            Access::Real { set: Some(set), .. } => Ok(set),
            _ => Err(Error::Other(format!("{}.{name} is not a settable Real", M::NAME))),
        }
    }

    /// Sets a parameter by name from a system file's value (Real or Integer).
    pub fn set_parameter(&mut self, name: &str, value: &toml::Value) -> Result<()> {
        let bad = || Error::Other(format!("{}.{name}: unsupported value {value}", M::NAME));
        match self.find(name)?.access {
            Access::Real { set: Some(set), .. } => set(&mut self.model, value.as_float().or(value.as_integer().map(|i| i as f64)).ok_or_else(bad)?),
            Access::Integer { set: Some(set), .. } => set(&mut self.model, value.as_integer().ok_or_else(bad)? as i32),
            Access::Boolean { set: Some(set), .. } => set(&mut self.model, value.as_bool().ok_or_else(bad)?),
            _ => return Err(bad()),
        }
        Ok(())
    }

    fn initialize(&mut self, t: f64) -> Result<()> {
        self.model.initialize(t).map_err(|e| Error::Other(format!("{}: {e}", M::NAME)))
    }

    fn step(&mut self, t: f64, h: f64) -> Result<()> {
        self.model.do_step(t, h).map_err(|e| Error::Simulation(format!("{}: {e:?}", M::NAME)))
    }
}

/// The transit vehicle without FMI: the terrain library (the built-in source), the ride model and
/// the seat model stepped directly in one loop with the Jacobi schedule and the connections of
/// harness/benches/systems/transit12.toml; every step's recorded values appended to a pre-sized
/// vector. The floor against which the FMI-coupled vehicle is judged.
pub struct Monolithic {
    terrain: cosim::source::Signal,
    ride: Direct<fmu_ride::RideFmu>,
    seat: Direct<fmu_seat::SeatFmu>,
    start: f64,
    step: f64,
    steps: usize,
}

/// The recorded columns of the monolithic run: transit12.toml's, so that floor and master record
/// the same values every step and their difference is the coupling alone (checked at `new`).
pub const MONOLITHIC_COLUMNS: [&str; 9] = ["terrain.front.z", "terrain.front.v", "terrain.rear.z", "terrain.rear.v", "ride.floor.z", "ride.floor.v", "seat.seat.force", "ride.cab.z.a", "seat.operator.a"];

impl Monolithic {
    /// From transit12.toml (or a variant with the same instances and signal).
    pub fn new(sys: &System) -> Result<Monolithic> {
        let spec = sys
            .signals
            .get("terrain")
            .ok_or_else(|| Error::Other("the monolithic vehicle needs the signal 'terrain'".into()))?;
        let recorded: Vec<&str> = sys.output.record.iter().flatten().map(String::as_str).collect();
        if recorded != MONOLITHIC_COLUMNS {
            return Err(Error::Other(format!("the monolithic vehicle records {MONOLITHIC_COLUMNS:?}; the system records {recorded:?}")));
        }
        let terrain = cosim::source::Signal::new(spec, "terrain", sys.experiment.start).map_err(Error::Other)?;
        let mut ride = Direct::<fmu_ride::RideFmu>::default();
        let mut seat = Direct::<fmu_seat::SeatFmu>::default();
        for (inst, params) in [("ride", &sys.instances["ride"].parameters), ("seat", &sys.instances["seat"].parameters)] {
            for (k, v) in params.iter() {
                if inst == "ride" {
                    ride.set_parameter(k, v)?
                } else {
                    seat.set_parameter(k, v)?
                }
            }
        }
        Ok(Monolithic {
            terrain,
            ride,
            seat,
            start: sys.experiment.start,
            step: sys.experiment.step,
            steps: sys.steps(),
        })
    }

    pub fn run(&mut self) -> Result<Vec<f64>> {
        let (r, s) = (&self.ride, &self.seat);
        let ride_in = [r.setter("drum.z")?, r.setter("drum.v")?, r.setter("rear.z")?, r.setter("rear.v")?];
        let ride_force = r.setter("seat.force")?;
        let (floor_z, floor_v, cab_a) = (r.getter("floor.z")?, r.getter("floor.v")?, r.getter("cab.z.a")?);
        let (seat_z, seat_v) = (s.setter("floor.z")?, s.setter("floor.v")?);
        let (force, op_a) = (s.getter("seat.force")?, s.getter("operator.a")?);
        let (mut tv, mut td) = ([0.0; 4], [0.0; 4]);
        // Initialisation as the master does it: terrain at the start into the ride, its floor
        // into the seat, the seat's static force back into the ride (models initialise idempotently).
        self.terrain.evaluate(self.start, &mut tv, &mut td);
        for (set, v) in ride_in.iter().zip(tv) {
            set(&mut self.ride.model, v);
        }
        self.ride.initialize(self.start)?;
        seat_z(&mut self.seat.model, floor_z(&self.ride.model));
        seat_v(&mut self.seat.model, floor_v(&self.ride.model));
        self.seat.initialize(self.start)?;
        ride_force(&mut self.ride.model, force(&self.seat.model));
        self.ride.initialize(self.start)?;
        let width = MONOLITHIC_COLUMNS.len() + 1;
        let mut rec = Vec::with_capacity((self.steps + 1) * width);
        let row = |rec: &mut Vec<f64>, t: f64, tv: &[f64; 4], ride: &fmu_ride::RideFmu, seat: &fmu_seat::SeatFmu| {
            rec.extend_from_slice(&[t, tv[0], tv[1], tv[2], tv[3], floor_z(ride), floor_v(ride), force(seat), cab_a(ride), op_a(seat)]);
        };
        row(&mut rec, self.start, &tv, &self.ride.model, &self.seat.model);
        for k in 0..self.steps {
            let t = self.start + k as f64 * self.step;
            // Jacobi: every input from the values at t_k (the terrain's evaluated for the row at
            // t_k), then both models step.
            let (z, v, f) = (floor_z(&self.ride.model), floor_v(&self.ride.model), force(&self.seat.model));
            for (set, x) in ride_in.iter().zip(tv) {
                set(&mut self.ride.model, x);
            }
            ride_force(&mut self.ride.model, f);
            seat_z(&mut self.seat.model, z);
            seat_v(&mut self.seat.model, v);
            self.ride.step(t, self.step)?;
            self.seat.step(t, self.step)?;
            let t1 = self.start + (k + 1) as f64 * self.step;
            self.terrain.evaluate_values(t1, &mut tv);
            row(&mut rec, t1, &tv, &self.ride.model, &self.seat.model);
        }
        Ok(rec)
    }
}

/// A model whose step does nothing: the cost of the FMI boundary alone.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Trivial {
    pub u: f64,
    pub y: f64,
}

impl Model for Trivial {
    const NAME: &'static str = "Trivial";
    const DESCRIPTION: &'static str = "y = u, nothing to integrate: the FMI boundary's own cost";
    const DOCUMENTATION: &'static str = "";
    fn variables() -> Vec<Variable<Self>> {
        vec![
            Variable::input("u", "input", |m: &Trivial| m.u, |m: &mut Trivial, v| m.u = v),
            Variable::output("y", "output", |m: &Trivial| m.y),
        ]
    }
    fn initialize(&mut self, _start_time: f64) -> std::result::Result<(), String> {
        self.y = self.u;
        Ok(())
    }
    fn do_step(&mut self, _time: f64, _step: f64) -> std::result::Result<(), StepError> {
        self.y = self.u;
        Ok(())
    }
}

/// A Trivial instance behind fmi2-slave's C bodies (the code every one of our FMUs exports),
/// called in-process through the same `unsafe extern "C"`-compatible functions a master calls
/// after dlopen (minus the indirect call).
pub struct TrivialSlave {
    c: fmi2_slave::fmi2::fmi2Component,
    _callbacks: Box<fmi2_slave::fmi2::fmi2CallbackFunctions>,
    pub time: f64,
}

impl TrivialSlave {
    pub fn new() -> Result<TrivialSlave> {
        use fmi2_slave::fmi2 as f;
        let callbacks = Box::new(f::fmi2CallbackFunctions {
            logger: None,
            allocateMemory: Some(libc::calloc),
            freeMemory: Some(libc::free),
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        });
        let guid = std::ffi::CString::new(fmi2_slave::description::guid::<Trivial>()).map_err(|e| Error::Other(e.to_string()))?;
        // SAFETY: NUL-terminated strings and callbacks that outlive the call (and the instance).
        let c =
            unsafe { fmi2_slave::ffi::instantiate::<Trivial>(c"bench".as_ptr(), f::fmi2Type_fmi2CoSimulation, guid.as_ptr(), c"".as_ptr(), &*callbacks, 0, 0) };
        if c.is_null() {
            return Err(Error::Other("Trivial: fmi2Instantiate failed".into()));
        }
        let s = TrivialSlave {
            c,
            _callbacks: callbacks,
            time: 0.0,
        };
        // SAFETY: a valid component.
        let ok = unsafe {
            fmi2_slave::ffi::setup_experiment::<Trivial>(c, 0, 0.0, 0.0, 0, 0.0) == f::fmi2Status_fmi2OK
                && fmi2_slave::ffi::enter_initialization_mode::<Trivial>(c) == f::fmi2Status_fmi2OK
                && fmi2_slave::ffi::exit_initialization_mode::<Trivial>(c) == f::fmi2Status_fmi2OK
        };
        if !ok {
            return Err(Error::Other("Trivial: initialisation failed".into()));
        }
        Ok(s)
    }

    pub fn do_step(&mut self, h: f64) -> fmi2_slave::fmi2::fmi2Status {
        // SAFETY: a valid component in step mode.
        let s = unsafe { fmi2_slave::ffi::do_step::<Trivial>(self.c, self.time, h, 1) };
        self.time += h;
        s
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> fmi2_slave::fmi2::fmi2Status {
        // SAFETY: both slices hold vrs.len() elements.
        unsafe { fmi2_slave::ffi::set_real::<Trivial>(self.c, vrs.as_ptr(), vrs.len().min(values.len()), values.as_ptr()) }
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> fmi2_slave::fmi2::fmi2Status {
        let n = vrs.len().min(out.len());
        // SAFETY: both slices hold at least n elements.
        unsafe { fmi2_slave::ffi::get_real::<Trivial>(self.c, vrs.as_ptr(), n, out.as_mut_ptr()) }
    }
}

impl Drop for TrivialSlave {
    fn drop(&mut self) {
        // SAFETY: freed exactly once; the callbacks are dropped after.
        unsafe { fmi2_slave::ffi::free_instance::<Trivial>(self.c) }
    }
}

/// Nanoseconds per call of `f`, the best of `repeats` batches of `n` calls (the best batch is
/// the one least disturbed by other processes on a shared machine).
pub fn ns_per_call(n: usize, repeats: usize, mut f: impl FnMut() -> u32) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..repeats {
        let t = Instant::now();
        let mut bad = 0;
        for _ in 0..n {
            // fmi2OK is 0: any other status leaves a bit set.
            bad |= f();
        }
        let dt = t.elapsed().as_secs_f64();
        assert_eq!(bad, 0, "a benchmarked FMI call did not return fmi2OK");
        best = best.min(dt / n as f64 * 1e9);
    }
    best
}

/// Running statistics of each recorded column (the summary's mean, rms, min, max, peak) over
/// t >= `from`, without keeping the samples: memory independent of the duration.
pub struct Reduce {
    pub from: f64,
    pub n: u64,
    pub sum: Vec<f64>,
    pub sum_sq: Vec<f64>,
    pub min: Vec<f64>,
    pub max: Vec<f64>,
}

impl Reduce {
    pub fn new(columns: usize, from: f64) -> Reduce {
        Reduce {
            from,
            n: 0,
            sum: vec![0.0; columns],
            sum_sq: vec![0.0; columns],
            min: vec![f64::INFINITY; columns],
            max: vec![f64::NEG_INFINITY; columns],
        }
    }

    pub fn rms(&self, j: usize) -> f64 {
        (self.sum_sq[j] / self.n.max(1) as f64).sqrt()
    }
}

impl Sink for Reduce {
    fn row(&mut self, t: f64, values: &[f64]) -> Result<()> {
        if t >= self.from {
            self.n += 1;
            for (j, &v) in values.iter().enumerate() {
                self.sum[j] += v;
                self.sum_sq[j] += v * v;
                self.min[j] = self.min[j].min(v);
                self.max[j] = self.max[j].max(v);
            }
        }
        Ok(())
    }
}

/// Rows written to a CSV file as they come (the same format as `Recording::write_csv`).
pub struct StreamCsv {
    w: std::io::BufWriter<std::fs::File>,
    path: PathBuf,
}

impl StreamCsv {
    pub fn create(path: &Path, columns: &[(String, Option<String>)]) -> Result<StreamCsv> {
        let io = |e| Error::Io {
            path: path.to_path_buf(),
            source: e,
        };
        let mut w = std::io::BufWriter::with_capacity(1 << 16, std::fs::File::create(path).map_err(io)?);
        let mut header = String::from("\"time\"");
        for (n, _) in columns {
            header.push_str(&format!(",\"{}\"", n.replace('"', "\"\"")));
        }
        writeln!(w, "{header}").map_err(io)?;
        Ok(StreamCsv { w, path: path.to_path_buf() })
    }

    pub fn finish(mut self) -> Result<()> {
        self.w.flush().map_err(|e| Error::Io {
            path: self.path.clone(),
            source: e,
        })
    }
}

impl Sink for StreamCsv {
    fn row(&mut self, t: f64, values: &[f64]) -> Result<()> {
        let r = (|| -> std::io::Result<()> {
            write!(self.w, "{t:?}")?;
            for v in values {
                write!(self.w, ",{v:?}")?;
            }
            self.w.write_all(b"\n")
        })();
        r.map_err(|e| Error::Io {
            path: self.path.clone(),
            source: e,
        })
    }
}

/// Peak resident set size of this process (VmHWM), kB.
pub fn peak_rss_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    s.lines().find(|l| l.starts_with("VmHWM:"))?.split_whitespace().nth(1)?.parse().ok()
}

#[derive(Clone, Debug)]
pub struct Options {
    /// Sections to run (empty: all).
    pub only: Vec<String>,
    /// Simulated seconds of the transit vehicle (default 120, as the issue asks).
    pub transit_stop: f64,
    /// Hours for the long memory run (the short one is 1/16 of it).
    pub memory_hours: f64,
    /// Memory child mode: (hours, "reduce" | "stream").
    pub memory_child: Option<(f64, String)>,
    /// Python with libcosimpy and FMPy (default: the project's .venv).
    pub python: PathBuf,
    /// The seed study (`seeds` section): number of seeds, simulated seconds per run.
    pub seeds: usize,
    pub seed_stop: f64,
    /// Run only this shard of the seed study and write its results to `shard_out`.
    pub shard: Option<cosim::shard::Shard>,
    pub shard_out: Option<PathBuf>,
    /// Merge these shard files into the seed study's report instead of running anything.
    pub merge: Vec<PathBuf>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            only: vec![],
            transit_stop: 120.0,
            memory_hours: 8.0,
            memory_child: None,
            python: repo_root().join(".venv/bin/python"),
            seeds: 32,
            seed_stop: 120.0,
            shard: None,
            shard_out: None,
            merge: vec![],
        }
    }
}

/// The table being built, printed as it grows (long sections report progress that way).
struct Table {
    lines: Vec<String>,
}

impl Table {
    fn line(&mut self, s: String) {
        println!("{s}");
        let _ = std::io::stdout().flush();
        self.lines.push(s);
    }
    fn row(&mut self, what: &str, value: String, note: String) {
        self.line(format!("| {what} | {value} | {note} |"));
    }
}

fn secs(x: f64) -> String {
    format!("{x:.3} s")
}

/// Runs the selected sections and prints the table (Markdown); returns it.
pub fn run(opts: &Options) -> Result<String> {
    if let Some((hours, mode)) = &opts.memory_child {
        return memory_child(*hours, mode);
    }
    if !opts.merge.is_empty() {
        let files = opts
            .merge
            .iter()
            .map(|p| cosim::shard::ShardFile::<SeedResult>::read(p))
            .collect::<std::result::Result<Vec<_>, _>>()
            .map_err(Error::Other)?;
        let report = seed_report(&cosim::shard::merge(files).map_err(Error::Other)?);
        print!("{report}");
        return Ok(report);
    }
    if opts.only.iter().any(|o| o == "seeds") {
        return seeds(opts);
    }
    let on = |s: &str| opts.only.is_empty() || opts.only.iter().any(|o| o == s);
    if opts.only.iter().any(|o| o == "profile") {
        // For a profiler (perf record, valgrind --tool=callgrind): nothing but the master's loop
        // over the three-FMU vehicle for --transit-stop seconds, so it dominates the profile.
        let (tm, _) = time_master(&bench_system("transit12-fmu.toml", Some(opts.transit_stop))?)?;
        let line = format!("profile run: {} steps, {:.3} us/step", tm.steps, tm.per_step_us());
        println!("{line}");
        return Ok(line);
    }
    let mut t = Table { lines: vec![] };
    t.line(format!(
        "harness bench, {} ({} cores available; load average {})",
        now_utc(),
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        loadavg()
    ));
    t.line(String::new());
    t.line("| benchmark | result | note |".into());
    t.line("| --- | --- | --- |".into());
    let mut harness_fmu_s = None;
    if on("transit") {
        harness_fmu_s = Some(transit(opts, &mut t)?);
    }
    if on("boundary") {
        boundary(&mut t)?;
    }
    if on("compaction") {
        let sys = load_system(&repo_root().join("harness/scenarios/compaction.toml"), None, &[])?;
        let (tm, _) = time_master(&sys)?;
        t.row(
            &format!(
                "compaction vehicle (7-DOF ride + seat + compaction FMU), {:e} s, {} s, record every {}",
                sys.experiment.step,
                sys.experiment.stop,
                sys.output.every.unwrap_or(1)
            ),
            format!("{:.2} us/step", tm.per_step_us()),
            format!("{} steps in {}, load {}", tm.steps, secs(tm.run_s), secs(tm.load_s)),
        );
    }
    if on("third-party") {
        third_party(opts, harness_fmu_s, &mut t)?;
    }
    if on("sweep") {
        sweep(&mut t)?;
    }
    if on("memory") {
        memory(opts, &mut t)?;
    }
    if on("reproduce") {
        // Both the full reproduction (what scripts/reproduce.sh runs) and --quick, each in a
        // child process (its own FMU loads, all cores through rayon), wall clock.
        let exe = std::env::current_exe().map_err(|e| Error::Other(e.to_string()))?;
        for quick in [false, true] {
            let out = std::env::temp_dir().join(format!("harness-bench-reproduce-{}", std::process::id()));
            let mut cmd = std::process::Command::new(&exe);
            cmd.args(["reproduce", "--quiet", "--out"]).arg(&out);
            if quick {
                cmd.arg("--quick");
            }
            let t0 = Instant::now();
            let status = cmd.stdout(std::process::Stdio::null()).status().map_err(|e| Error::Other(format!("cannot start harness reproduce: {e}")))?;
            let dt = t0.elapsed().as_secs_f64();
            let _ = std::fs::remove_dir_all(&out);
            t.row(&format!("`harness reproduce{}` end to end", if quick { " --quick" } else { "" }), secs(dt), format!("{status}; all cores (rayon)"));
        }
    }
    Ok(t.lines.join("\n") + "\n")
}

fn now_utc() -> String {
    std::process::Command::new("date")
        .args(["-u", "+%Y-%m-%d %H:%M UTC"])
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default()
}

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_default()
}

/// Column of a row-major recording.
fn column(data: &[f64], width: usize, j: usize) -> impl Iterator<Item = f64> + '_ {
    data.iter().skip(j).step_by(width).copied()
}

fn rms(x: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for v in x {
        s += v * v;
        n += 1;
    }
    (s / n.max(1) as f64).sqrt()
}

/// Best of `n` runs of `f` (seconds): on a shared machine the best run is the least disturbed.
fn best_of<T>(n: usize, mut f: impl FnMut() -> Result<(f64, T)>) -> Result<(f64, T)> {
    let mut best: Option<(f64, T)> = None;
    for _ in 0..n {
        let (dt, x) = f()?;
        if best.as_ref().is_none_or(|(b, _)| dt < *b) {
            best = Some((dt, x));
        }
    }
    Ok(best.expect("n >= 1"))
}

/// Returns the master's run time of the three-FMU system (for the third-party ratios).
fn transit(opts: &Options, t: &mut Table) -> Result<f64> {
    let stop = Some(opts.transit_stop);
    let builtin = bench_system("transit12.toml", stop)?;
    let three = bench_system("transit12-fmu.toml", stop)?;
    let steps = builtin.steps();
    // Wall clock (best of 3) and, as the figure that survives a busy machine, CPU time (best of 3).
    let mut cpu = [f64::INFINITY; 4];
    let (b_s, (b_t, b_rec)) = best_of(3, || time_master(&builtin).map(|(tm, r)| (tm.run_s, (tm, r))))?;
    let (f_s, (f_t, _)) = best_of(3, || time_master(&three).map(|(tm, r)| (tm.run_s, (tm, r))))?;
    let (d_s, d_rec) = best_of(3, || {
        let mut d = DirectLoop::new(&three)?;
        let ((w, c), rec) = timed(|| d.run())?;
        cpu[2] = cpu[2].min(c);
        Ok((w, rec))
    })?;
    let (m_s, m_rec) = best_of(3, || {
        let mut m = Monolithic::new(&builtin)?;
        let ((w, c), rec) = timed(|| m.run())?;
        cpu[3] = cpu[3].min(c);
        Ok((w, rec))
    })?;
    for _ in 0..3 {
        cpu[0] = cpu[0].min(time_master(&builtin)?.0.run_cpu_s);
        cpu[1] = cpu[1].min(time_master(&three)?.0.run_cpu_s);
    }
    let per = |s: f64| s / steps as f64 * 1e6;
    t.row(
        &format!(
            "transit vehicle, master, built-in terrain + Ride (12-DOF) + Seat FMUs, 1 ms, {} s, record every step",
            opts.transit_stop
        ),
        format!("{:.3} us/step", per(b_s)),
        format!("{steps} steps in {}; CPU {:.3} us/step; load {}", secs(b_s), per(cpu[0]), secs(b_t.load_s)),
    );
    t.row(
        "transit vehicle, master, Terrain + Ride + Seat FMUs (the exported SSP's system)",
        format!("{:.3} us/step", per(f_s)),
        format!("{} in {}; CPU {:.3} us/step; load {}", steps, secs(f_s), per(cpu[1]), secs(f_t.load_s)),
    );
    t.row(
        "same FMI calls from a minimal loop (time inside the 3 FMUs)",
        format!("{:.3} us/step", per(d_s)),
        format!("{}; CPU {:.3} us/step", secs(d_s), per(cpu[2])),
    );
    let own = (f_s - d_s) / (3.0 * steps as f64) * 1e6;
    t.row(
        "**master's own cost** (master - minimal loop) / (3 FMUs x steps)",
        format!("{:.3} us per FMU per step", own),
        format!("goal <= 0.3; from CPU times {:.3}", (cpu[1] - cpu[2]) / (3.0 * steps as f64) * 1e6),
    );
    t.row(
        "monolithic in-process (terrain library + ride + seat models, no FMI)",
        format!("{:.3} us/step", per(m_s)),
        format!("{}; CPU {:.3} us/step", secs(m_s), per(cpu[3])),
    );
    t.row(
        "**FMI-coupled / monolithic** (master, built-in terrain)",
        format!("{:.2}x", b_s / m_s),
        format!("goal <= 1.5x; from CPU times {:.2}x; Terrain.fmu variant {:.2}x", cpu[0] / cpu[3], f_s / m_s),
    );
    // Same vehicle, same schedule: the two must agree, else the floor is not the same model.
    let (w, cols) = (MONOLITHIC_COLUMNS.len() + 1, &b_rec.columns);
    let j = cols
        .iter()
        .position(|(n, _)| n == "seat.operator.a")
        .ok_or_else(|| Error::Other("transit12.toml records seat.operator.a".into()))?;
    let a_master = rms(b_rec.column(&cols[j].0).unwrap_or_default().into_iter());
    let a_mono = rms(column(&m_rec, w, 1 + MONOLITHIC_COLUMNS.iter().position(|c| *c == "seat.operator.a").expect("recorded")));
    // The minimal loop must compute the same vehicle as the master (else its time is not the
    // time inside the same FMUs): same Jacobi schedule, so the same numbers.
    let (_, f_rec) = time_master(&three)?;
    let jf = f_rec
        .columns
        .iter()
        .position(|(n, _)| n == "seat.operator.a")
        .ok_or_else(|| Error::Other("transit12-fmu.toml records seat.operator.a".into()))?;
    let a_three = rms(f_rec.column(&f_rec.columns[jf].0).unwrap_or_default().into_iter());
    let a_direct = rms(column(&d_rec, f_rec.columns.len() + 1, jf + 1));
    t.row(
        "cross-check: operator rms, master vs minimal loop (Terrain.fmu)",
        format!("{:.3e}", (a_three - a_direct).abs() / a_three),
        format!("relative difference ({a_three:.5} vs {a_direct:.5} m/s2)"),
    );
    // Every recorded value, every step: the same recording, so the time difference is the coupling's.
    let mut worst: f64 = 0.0;
    for (j, name) in MONOLITHIC_COLUMNS.iter().enumerate() {
        let master = b_rec.column(name).unwrap_or_default();
        let scale = master.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(f64::MIN_POSITIVE);
        let diff = master.iter().zip(column(&m_rec, w, j + 1)).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        worst = worst.max(if master.len() * w == m_rec.len() { diff / scale } else { f64::INFINITY });
    }
    t.row(
        "cross-check: operator rms, master vs monolithic",
        format!("{:.3e}", (a_master - a_mono).abs() / a_master),
        format!("relative difference ({a_master:.5} vs {a_mono:.5} m/s2); all {} recorded columns, every step: largest difference {worst:.1e} of the column's peak", MONOLITHIC_COLUMNS.len()),
    );
    Ok(f_s)
}

fn boundary(t: &mut Table) -> Result<()> {
    let mut s = TrivialSlave::new()?;
    let (vr, mut out) = ([0u32], [0.0f64]);
    let n = 2_000_000;
    let step = ns_per_call(n, 5, || s.do_step(1e-3));
    let set = ns_per_call(n, 5, || s.set_real(&vr, &[1.0]));
    let get = ns_per_call(n, 5, || s.get_real(&vr, &mut out));
    t.row(
        "FMI boundary, fmi2-slave, trivial model: fmi2DoStep / fmi2SetReal(1) / fmi2GetReal(1)",
        format!("{step:.1} / {set:.1} / {get:.1} ns"),
        "in-process calls of the exported C bodies".into(),
    );
    // Through the harness's import: dlopen'ed Seat.fmu, one value per call (accessor-only calls).
    let fmu = Fmu::load(&repo_root().join("target/fmu/Seat.fmu"))?;
    let mut inst = fmu.instantiate("seat", false)?;
    let vr_of = |name: &str| {
        fmu.description
            .variables
            .iter()
            .find(|v| v.name == name)
            .map(|v| v.value_reference)
            .ok_or_else(|| Error::Other(format!("Seat.fmu has no {name}")))
    };
    let (vin, vout) = ([vr_of("floor.z")?], [vr_of("seat.force")?]);
    inst.setup_experiment(None, 0.0, None)?;
    inst.enter_initialization_mode()?;
    inst.exit_initialization_mode()?;
    let ok = |r: Result<()>| if r.is_ok() { 0 } else { 1 };
    let set = ns_per_call(n, 5, || ok(inst.set_real(&vin, &[0.0])));
    let get = ns_per_call(n, 5, || ok(inst.get_real(&vout, &mut out)));
    let mut time = 0.0;
    let step = ns_per_call(200_000, 5, || {
        let r = inst.do_step(time, 1e-3);
        time += 1e-3;
        ok(r.map(|_| ()))
    });
    t.row(
        "harness import (dlopen, status checks), Seat.fmu: fmi2SetReal(1) / fmi2GetReal(1) / fmi2DoStep (suspension-free seat)",
        format!("{set:.1} / {get:.1} / {step:.1} ns"),
        "DoStep includes the seat model".into(),
    );
    Ok(())
}

fn third_party(opts: &Options, harness_fmu_s: Option<f64>, t: &mut Table) -> Result<()> {
    let stop = opts.transit_stop;
    let sys = bench_system("transit12.toml", Some(stop))?;
    // The harness on the same three-FMU system, measured here, best of 5, and again after the
    // third-party runs (the better of the two is used): on a shared machine a single sample
    // of 0.2 s can be twice too slow.
    let three = bench_system("transit12-fmu.toml", Some(stop))?;
    let measure = || best_of(5, || time_master(&three).map(|(tm, _)| (tm.run_s, ()))).map(|(s, _)| s);
    let mut harness_s = harness_fmu_s.unwrap_or(f64::INFINITY).min(measure()?);
    if !opts.python.exists() {
        t.row(
            "third-party masters",
            "not run".into(),
            format!("{} missing: bash scripts/setup.sh", opts.python.display()),
        );
        return Ok(());
    }
    let dir = tempfile::tempdir().map_err(|e| Error::Other(e.to_string()))?;
    let ssp = dir.path().join("transit12.ssp");
    cosim::ssp::export(&sys, &repo_root().join("target/fmu/Terrain.fmu"), &ssp)?;
    let names: Vec<String> = sys.output.record.clone().unwrap_or_default();
    let script = benches_dir().join("thirdparty.py");
    let mut one = |tool: &str, pin: bool| -> Result<f64> {
        let mut cmd = if pin {
            let mut c = std::process::Command::new("taskset");
            c.args(["-c", "0"]).arg(&opts.python);
            c
        } else {
            std::process::Command::new(&opts.python)
        };
        let out = cmd
            .arg(&script)
            .arg(tool)
            .arg(&ssp)
            .arg(format!("{:?}", sys.experiment.step))
            .arg(format!("{stop:?}"))
            .args(&names)
            .output()
            .map_err(|e| Error::Other(format!("{tool}: {e}")))?;
        let text = String::from_utf8_lossy(&out.stdout);
        if !out.status.success() {
            return Err(Error::Other(format!("{tool} failed: {}{}", text, String::from_utf8_lossy(&out.stderr))));
        }
        let field = |k: &str| -> Option<f64> { text.split(&format!("\"{k}\": ")).nth(1)?.split([',', '}']).next()?.trim().parse().ok() };
        let sim = field("simulate_s").ok_or_else(|| Error::Other(format!("{tool}: unreadable output {text}")))?;
        let load = field("load_s").unwrap_or(0.0);
        t.row(
            &format!(
                "{tool}{} on the exported SSP, same step, stop, recording",
                if pin { ", pinned to one core" } else { "" }
            ),
            format!("{:.2} us/step", sim / sys.steps() as f64 * 1e6),
            format!("stepping {} (load {})", secs(sim), secs(load)),
        );
        Ok(sim)
    };
    let lc = one("libcosim", false)?;
    let lc1 = one("libcosim", true)?;
    let fm = one("fmpy", false)?;
    harness_s = harness_s.min(measure()?);
    t.row(
        "**ratios** (third-party stepping / harness run, Terrain + Ride + Seat FMUs)",
        format!("libcosim {:.0}x (pinned {:.0}x), FMPy {:.0}x", lc / harness_s, lc1 / harness_s, fm / harness_s),
        format!("goals libcosim >= 10x, FMPy >= 30x; harness {} for {} steps", secs(harness_s), sys.steps()),
    );
    Ok(())
}

/// One sweep job: the transit vehicle (12-DOF, suspension seat) for 120 s on its own seed,
/// instantiated per job; the FMUs are unpacked and dlopen'ed once per process (the sweep holds a
/// `fmu::keep_loaded` scope).
fn sweep_job(seed: usize) -> Result<f64> {
    let sys = load_system(
        &benches_dir().join("systems/transit12.toml"),
        Some(SWEEP_STOP),
        &[format!("terrain.seed={}", seed + 1)],
    )?;
    let mut m = Master::new(&sys)?;
    let mut red = Reduce::new(m.recorded_columns().len(), 5.0);
    m.run_into(&RunOptions { progress: false }, &mut red)?;
    Ok(red.rms(0))
}

const SWEEP_STOP: f64 = 120.0;

fn sweep(t: &mut Table) -> Result<()> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = 4 * cores;
    let time_on = |threads: usize| -> Result<(f64, Vec<f64>)> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::Other(e.to_string()))?;
        let t0 = Instant::now();
        let _loaded = cosim::fmu::keep_loaded();
        let r: Result<Vec<f64>> = pool.install(|| {
            use rayon::prelude::*;
            (0..jobs).into_par_iter().map(sweep_job).collect()
        });
        Ok((t0.elapsed().as_secs_f64(), r?))
    };
    // Best of 3 each, alternating (a 0.5-2 s run on this shared machine varies by 30%).
    let (mut t1, mut tn, mut r1, mut rn) = (f64::INFINITY, f64::INFINITY, vec![], vec![]);
    for _ in 0..3 {
        let (a, ra) = time_on(1)?;
        let (b, rb) = time_on(cores)?;
        (t1, tn, r1, rn) = (t1.min(a), tn.min(b), ra, rb);
    }
    if r1 != rn {
        return Err(Error::Other("sweep: results depend on the number of threads".into()));
    }
    let eff = t1 / (tn * cores as f64);
    // Control: the same number of monolithic runs (no FMI, no loading, no files): if these do not
    // scale either, the cores are busy with other work, not serialised by the harness.
    let mono = |threads: usize| -> Result<f64> {
        let sys = load_system(&benches_dir().join("systems/transit12.toml"), Some(SWEEP_STOP), &[])?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::Other(e.to_string()))?;
        let t0 = Instant::now();
        let r: Result<Vec<usize>> = pool.install(|| {
            use rayon::prelude::*;
            (0..jobs).into_par_iter().map(|_| Monolithic::new(&sys)?.run().map(|v| v.len())).collect()
        });
        r?;
        Ok(t0.elapsed().as_secs_f64())
    };
    let (mut c1, mut cn) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..3 {
        (c1, cn) = (c1.min(mono(1)?), cn.min(mono(cores)?));
    }
    t.row(
        &format!("control: {jobs} monolithic runs (no FMI, no files), 1 vs {cores} cores"),
        format!("{} vs {}", secs(c1), secs(cn)),
        format!(
            "speed-up {:.2}x, efficiency {:.0}%: what this machine gives right now",
            c1 / cn,
            100.0 * c1 / (cn * cores as f64)
        ),
    );
    t.row(
        &format!("sweep: {jobs} transit runs ({SWEEP_STOP} s each, own seeds, load included), 1 vs {cores} cores"),
        format!("{} vs {}", secs(t1), secs(tn)),
        format!(
            "speed-up {:.2}x, efficiency {:.0}% (goal >= 90%), {:.0}% of the control's; identical results",
            t1 / tn,
            100.0 * eff,
            100.0 * eff / (c1 / (cn * cores as f64))
        ),
    );
    Ok(())
}

/// Child: one long run of transit12.toml with the recording reduced (or streamed to a file that
/// is deleted after); prints "VmHWM <kB> steps <n> seconds <s>".
fn memory_child(hours: f64, mode: &str) -> Result<String> {
    // The system as it is (Jacobi): the divergence guard no longer mistakes a force rising out
    // of a near-zero stretch for divergence (it stopped this run at t = 664-684 s before).
    let sys = bench_system("transit12.toml", Some(hours * 3600.0))?;
    let mut m = Master::new(&sys)?;
    let cols = m.recorded_columns();
    let t0 = Instant::now();
    match mode {
        "reduce" => {
            let mut red = Reduce::new(cols.len(), 5.0);
            m.run_into(&RunOptions { progress: false }, &mut red)?;
        }
        "stream" => {
            let path = std::env::temp_dir().join(format!("harness-bench-stream-{}.csv", std::process::id()));
            let mut s = StreamCsv::create(&path, &cols)?;
            let r = m.run_into(&RunOptions { progress: false }, &mut s).and_then(|_| s.finish());
            let _ = std::fs::remove_file(&path);
            r?;
        }
        other => {
            return Err(Error::Other(format!("memory mode {other}: reduce or stream")));
        }
    }
    let line = format!(
        "VmHWM {} steps {} seconds {:.3}",
        peak_rss_kb().unwrap_or(0),
        sys.steps(),
        t0.elapsed().as_secs_f64()
    );
    println!("{line}");
    Ok(line)
}

fn memory(opts: &Options, t: &mut Table) -> Result<()> {
    let exe = std::env::current_exe().map_err(|e| Error::Other(e.to_string()))?;
    let child = |hours: f64, mode: &str| -> Result<(u64, f64)> {
        let out = std::process::Command::new(&exe)
            .args(["bench", "--memory-child", &format!("{hours}"), "--memory-mode", mode])
            .output()
            .map_err(|e| Error::Other(e.to_string()))?;
        let text = String::from_utf8_lossy(&out.stdout);
        if !out.status.success() {
            return Err(Error::Other(format!("memory child failed: {text}{}", String::from_utf8_lossy(&out.stderr))));
        }
        let w: Vec<&str> = text.split_whitespace().collect();
        let kb = w.get(1).and_then(|s| s.parse().ok()).unwrap_or(0);
        let s = w.get(5).and_then(|s| s.parse().ok()).unwrap_or(0.0);
        Ok((kb, s))
    };
    let long = opts.memory_hours;
    let short = long / 16.0;
    let (a, sa) = child(short, "reduce")?;
    let (b, sb) = child(long, "reduce")?;
    t.row(
        &format!("memory, transit vehicle, recording reduced on the fly: peak RSS at {short} h vs {long} h simulated (1 ms)"),
        format!("{a} kB vs {b} kB"),
        format!(
            "{:+.1}% for 16x the duration; {} and {}",
            100.0 * (b as f64 / a as f64 - 1.0),
            secs(sa),
            secs(sb)
        ),
    );
    let (c, sc) = child(short / 8.0, "stream")?;
    let (d, sd) = child(short, "stream")?;
    t.row(
        &format!("memory, recording streamed to CSV: peak RSS at {} h vs {short} h", short / 8.0),
        format!("{c} kB vs {d} kB"),
        format!(
            "{:+.1}% for 8x the duration; {} and {}",
            100.0 * (d as f64 / c as f64 - 1.0),
            secs(sc),
            secs(sd)
        ),
    );
    Ok(())
}

/// One run of the seed study: the transit vehicle on the test track realised with one seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedResult {
    pub seed: i64,
    /// Unweighted rms over t >= 5 s (m/s2).
    pub operator_rms: f64,
    pub cab_rms: f64,
}

/// The seed study's job list: seeds 1..=n, each `stop` seconds (the fingerprint covers both, so
/// shards of different studies cannot be merged).
fn seed_jobs(n: usize, stop: f64) -> (Vec<i64>, String) {
    let seeds: Vec<i64> = (1..=n as i64).collect();
    let lines: Vec<String> = seeds.iter().map(|s| format!("transit12.toml terrain.seed={s} stop={stop:?}")).collect();
    let fp = cosim::shard::fingerprint(lines.iter().map(|l| l.as_str()));
    (seeds, fp)
}

pub fn seed_job(seed: i64, stop: f64) -> Result<SeedResult> {
    let sys = load_system(&benches_dir().join("systems/transit12.toml"), Some(stop), &[format!("terrain.seed={seed}")])?;
    let mut m = Master::new(&sys)?;
    let cols = m.recorded_columns();
    let col = |name: &str| {
        cols.iter()
            .position(|(n, _)| n == name)
            .ok_or_else(|| Error::Other(format!("transit12.toml records {name}")))
    };
    let (jo, jc) = (col("seat.operator.a")?, col("ride.cab.z.a")?);
    let mut red = Reduce::new(cols.len(), 5.0);
    m.run_into(&RunOptions { progress: false }, &mut red)?;
    Ok(SeedResult {
        seed,
        operator_rms: red.rms(jo),
        cab_rms: red.rms(jc),
    })
}

/// The report of the seed study, from the results in job order (the same text whether they
/// come from one run or from merged shards).
pub fn seed_report(results: &[SeedResult]) -> String {
    use std::fmt::Write as _;
    let mut s = String::from("| seed | operator rms (m/s2) | cab rms (m/s2) |\n| --- | --- | --- |\n");
    for r in results {
        let _ = writeln!(s, "| {} | {:.6} | {:.6} |", r.seed, r.operator_rms, r.cab_rms);
    }
    let n = results.len().max(1) as f64;
    let mean = results.iter().map(|r| r.operator_rms).sum::<f64>() / n;
    let sd = (results.iter().map(|r| (r.operator_rms - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
    let _ = writeln!(
        s,
        "\n{} seeds: operator rms mean {mean:.6} m/s2, standard deviation {sd:.6} m/s2 (seed to seed)",
        results.len()
    );
    s
}

/// The seed study: all seeds on all cores, or one shard written to a file for a later merge.
fn seeds(opts: &Options) -> Result<String> {
    let (seeds, fp) = seed_jobs(opts.seeds, opts.seed_stop);
    let _loaded = cosim::fmu::keep_loaded();
    match opts.shard {
        Some(shard) => {
            let out = opts
                .shard_out
                .clone()
                .unwrap_or_else(|| PathBuf::from(format!("seeds-shard-{}-of-{}.toml", shard.k, shard.n)));
            let file = cosim::shard::run_shard("transit seed study", shard, seeds.len(), fp, |i| seed_job(seeds[i], opts.seed_stop))?;
            file.write(&out).map_err(Error::Other)?;
            let line = format!("shard {shard}: {} of {} runs, results in {}", file.results.len(), seeds.len(), out.display());
            println!("{line}");
            Ok(line)
        }
        None => {
            use rayon::prelude::*;
            let results: Vec<SeedResult> = seeds.par_iter().map(|&s| seed_job(s, opts.seed_stop)).collect::<Result<_>>()?;
            let report = seed_report(&results);
            print!("{report}");
            Ok(report)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Shards of the seed study, written and merged, give the unsharded report exactly.
    #[test]
    fn sharded_seed_study_merges_into_the_same_report() {
        // Past the 5 s the statistics leave out.
        let (n, stop) = (3, 6.0);
        let (seeds, fp) = seed_jobs(n, stop);
        let whole: Vec<SeedResult> = seeds
            .iter()
            .map(|&s| seed_job(s, stop).unwrap_or_else(|e| panic!("{e} (the FMUs: cargo xtask fmu)")))
            .collect();
        let dir = tempfile::tempdir().unwrap();
        let mut files = Vec::new();
        for k in [2, 1] {
            let shard = cosim::shard::Shard::new(k, 2).unwrap();
            let f = cosim::shard::run_shard("transit seed study", shard, n, fp.clone(), |i| seed_job(seeds[i], stop)).unwrap();
            let path = dir.path().join(format!("{k}.toml"));
            f.write(&path).unwrap();
            files.push(cosim::shard::ShardFile::<SeedResult>::read(&path).unwrap());
        }
        let merged = cosim::shard::merge(files).unwrap();
        assert_eq!(seed_report(&merged), seed_report(&whole));
        // Different seeds give different realisations (else the study would prove nothing).
        assert_ne!(whole[0].operator_rms, whole[1].operator_rms);
    }
}
