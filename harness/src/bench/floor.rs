//! The reference loops the master is measured against: the same FMI calls from the least code
//! that can make them (`DirectLoop`), and the vehicle stepped in-process without FMI (`Monolithic`).

use super::*;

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
