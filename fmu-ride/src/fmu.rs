//! The chassis ride model as an FMI 2.0 co-simulation model (`Ride.fmu`).
//!
//! State x = {q, q'} of M q'' + C q' + K q = K0 w + C0 w' + B f (see [`crate::assembly`]),
//! about static equilibrium. Between communication points the inputs are held as
//! w(t) = w_k + w'_k (t - t_k) (the elevation moves on with its supplied rate; with
//! `input_hold = 0` it is held constant), w' and f constant, and the step is the exact solution
//! of the linear system for that input: x_{k+1} = Phi x_k + G0 u_k + G1 u1_k, with Phi, G0, G1
//! blocks of the matrix exponential of the augmented matrix [[A, B, 0], [0, 0, I], [0, 0, 0]] h,
//! recomputed only when the step size changes.

use crate::analysis::{SensorLayout, chassis_sensors, thesis_sensors};
use crate::assembly::{LinearModel, Variant};
use crate::params::{Machine, PARAMS, RideParams};
use fmi2_slave::{Model, StepError, Variable};
use nalgebra::DMatrix;
use serde::{Deserialize, Serialize};

/// Number of inputs u = [w (z_0f, z_0r, x_0f, x_0r), w' (4), F_seat, M_0].
pub const NU: usize = 10;
/// Input names in the order of u.
pub const INPUTS: [&str; NU] = ["drum.z", "rear.z", "drum.x", "rear.x", "drum.v", "rear.v", "drum.vx", "rear.vx", "seat.force", "engine.moment"];

/// Reported points (sensor name in [`chassis_sensors`], FMU prefix).
const POINTS: [(&str, &str); 19] = [
    ("ff.z", "ff.z"),
    ("ff.x", "ff.x"),
    ("axle.z", "axle.z"),
    ("body.z", "body.z"),
    ("body.x", "body.x"),
    ("body.phi", "body.phi"),
    ("engine.z", "engine.z"),
    ("engine.x", "engine.x"),
    ("engine.phi", "engine.phi"),
    ("cab.z", "cab.z"),
    ("cab.x", "cab.x"),
    ("cab.phi", "cab.phi"),
    ("floor.z", "floor.z"),
    ("floor.x", "floor.x"),
    ("thesis.z_b", "sensor.body.z"),
    ("thesis.x_b", "sensor.body.x"),
    ("thesis.z_c", "sensor.platform.z"),
    ("thesis.x_c", "sensor.platform.x"),
    ("thesis.x_h", "sensor.pad.x"),
];
/// The FMU output prefix (`<prefix>.d/.v/.a`) of a reported point.
pub fn output_prefix(sensor: &str) -> Option<&'static str> {
    POINTS.iter().find(|p| p.0 == sensor).map(|p| p.1)
}

/// Outputs: d, v, a per point, then drum_mount.force. Index = 3 * point + {0, 1, 2}.
pub const NOUT: usize = 3 * POINTS.len() + 1;
pub const OUT_DRUM_FORCE: usize = 3 * POINTS.len();

/// Everything derived from the parameters at initialisation (rebuilt by `initialize`).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Derived {
    pub n: usize,
    /// Continuous system: A (2n x 2n), B (2n x NU), row-major.
    a: Vec<f64>,
    b: Vec<f64>,
    /// Outputs y = Cy x + Dy u (NOUT x 2n, NOUT x NU).
    cy: Vec<f64>,
    dy: Vec<f64>,
    /// Discrete step for `h`: x_{k+1} = [Phi G0 G1 G2] [x; u; u1; u2], column-major, with only
    /// the columns of inputs that can be non-zero (`STEP_INPUTS` of u1 and u2) and none that
    /// is zero throughout (the longitudinal inputs of the 2- and 7-DOF models).
    h: f64,
    step: Vec<f64>,
    /// Which entries of [x; u; u1; u2] the columns of `step` multiply.
    step_cols: Vec<usize>,
    /// Mass and stiffness (n x n) for the energy check.
    m: Vec<f64>,
    k: Vec<f64>,
    /// Static loads (N): drum mounts and rear tires carry the vehicle's weight.
    pub drum_static: f64,
    pub tire_static: f64,
    pub coords: Vec<String>,
}

/// The ride FMU.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct RideFmu {
    /// 4 or 6: which data set gives the start values.
    pub machine: i32,
    /// Mass carried rigidly at the seat point (kg): the seat frame m_s of a cushion-only seat;
    /// 0 when the seat FMU models its own suspension mass.
    pub seat_floor_mass: f64,
    /// 2, 7 or 12: model variant.
    pub dof: i32,
    /// Input hold between communication points: 0 zero-order; 1 the elevations move on with their
    /// rates; 2 in addition the rates move on with their slope from the last two communication points.
    pub input_hold: i32,
    /// Terrain rates at the previous communication point and the step since (for input_hold = 2).
    prev_rates: Option<([f64; 4], f64)>,
    /// Gravity for the static loads (m/s^2).
    pub g: f64,
    /// Current parameter values (the machine's data set with the explicitly set ones applied).
    pub p: RideParams,
    /// Parameters set explicitly (by index in PARAMS): they survive a change of `machine`.
    overrides: Vec<Option<f64>>,
    /// Inputs u as set by the master.
    pub u: [f64; NU],
    /// Inputs in effect now: as set, the elevations moved on with their rates since (input_hold = 1).
    pub uh: [f64; NU],
    /// State {q, q'} about static equilibrium.
    pub x: Vec<f64>,
    pub d: Derived,
    /// Where the thesis's sensors sit (the `sensor.*` outputs): the machine's calibrated layout
    /// with the explicitly set offsets applied.
    pub layout: SensorLayout,
    /// Offsets set explicitly (in [`SensorLayout::offsets`] order): they survive a change of `machine`.
    layout_overrides: [Option<f64>; 5],
    scratch: Vec<f64>,
}

impl Default for RideFmu {
    fn default() -> Self {
        let machine = Machine::SixCyl;
        let p = RideParams::for_machine(machine).expect("the embedded data files are valid (tested)");
        let seat_floor_mass = crate::analysis::SeatLinear::for_machine(machine).expect("the embedded data files are valid (tested)").m_s;
        RideFmu { machine: machine.cylinders(), seat_floor_mass, dof: 12, input_hold: 2, prev_rates: None, g: 9.81, p, overrides: vec![None; PARAMS.len()], u: [0.0; NU], uh: [0.0; NU], x: Vec::new(), d: Derived::default(), layout: SensorLayout::committed(machine).expect("the embedded calibration is valid (tested)"), layout_overrides: [None; 5], scratch: Vec::new() }
    }
}

fn param_get<const I: usize>(m: &RideFmu) -> f64 {
    m.p.get(PARAMS[I].0).unwrap_or(f64::NAN)
}

fn param_set<const I: usize>(m: &mut RideFmu, v: f64) {
    m.overrides[I] = Some(v);
    m.p.set(PARAMS[I].0, v);
}

fn out_get<const K: usize>(m: &RideFmu) -> f64 {
    m.output(K)
}

fn input_get<const I: usize>(m: &RideFmu) -> f64 {
    m.u[I]
}

fn input_set<const I: usize>(m: &mut RideFmu, v: f64) {
    m.u[I] = v;
    m.uh[I] = v;
}

macro_rules! param_vars {
    ($($i:literal)*) => {
        vec![ $( (param_get::<$i> as fn(&RideFmu) -> f64, param_set::<$i> as fn(&mut RideFmu, f64)), )* ]
    };
}
macro_rules! out_fns {
    ($($i:literal)*) => { vec![ $( out_get::<$i> as fn(&RideFmu) -> f64, )* ] };
}

/// Entries of u1 (the terrain rates and their slopes) and u2 (the terrain accelerations) that the
/// input hold can make non-zero.
const U1_USED: usize = 8;
const U2_USED: usize = 4;

/// y = M v with M column-major, N rows: the columns are accumulated into N independent sums
/// (kept in vector registers for the model sizes), where a row-by-row dot product is one serial
/// chain of additions per row.
fn mat_vec_cols<const N: usize>(m: &[f64], cols: &[usize], v: &[f64], y: &mut [f64]) {
    let mut acc = [0.0; N];
    let (chunks, _) = m.as_chunks::<N>();
    for (col, &j) in chunks.iter().zip(cols) {
        let vj = v[j];
        for i in 0..N {
            acc[i] += col[i] * vj;
        }
    }
    y.copy_from_slice(&acc);
}

fn mat_vec_cols_any(m: &[f64], rows: usize, cols: &[usize], v: &[f64], y: &mut [f64]) {
    y.fill(0.0);
    for (col, &j) in m.chunks_exact(rows).zip(cols) {
        let vj = v[j];
        for (yi, a) in y.iter_mut().zip(col) {
            *yi += a * vj;
        }
    }
}

fn row_major(m: &DMatrix<f64>) -> Vec<f64> {
    let mut v = Vec::with_capacity(m.len());
    for i in 0..m.nrows() {
        for j in 0..m.ncols() {
            v.push(m[(i, j)]);
        }
    }
    v
}

impl RideFmu {
    /// Switches the data set; explicitly set parameters keep their values.
    pub fn set_machine(&mut self, n: i32) {
        self.machine = n;
        if let Ok(mach) = Machine::from_cylinders(n) {
            if let Ok(p) = RideParams::for_machine(mach) {
                self.p = p;
            }
            if let Ok(l) = SensorLayout::committed(mach) {
                self.layout = l;
            }
        }
        for (i, o) in self.overrides.iter().enumerate() {
            if let Some(v) = o {
                self.p.set(PARAMS[i].0, *v);
            }
        }
        for (x, o) in self.layout.offsets_mut().into_iter().zip(self.layout_overrides) {
            if let Some(v) = o {
                *x = v;
            }
        }
    }

    fn set_layout_offset<const I: usize>(&mut self, v: f64) {
        *self.layout.offsets_mut()[I] = v;
        self.layout_overrides[I] = Some(v);
    }

    /// A new instance for a machine and variant (as a master would set the parameters).
    pub fn new(machine: i32, dof: i32) -> Self {
        let mut m = RideFmu::default();
        m.set_machine(machine);
        m.dof = dof;
        m
    }

    /// Sets input `i` (see [`INPUTS`]), as the FMU's setter does.
    pub fn set_input(&mut self, i: usize, v: f64) {
        self.u[i] = v;
        self.uh[i] = v;
    }

    /// Sets a physical parameter by name, as the FMU's setter does.
    pub fn set_param(&mut self, name: &str, v: f64) -> Result<(), String> {
        let i = PARAMS.iter().position(|p| p.0 == name).ok_or_else(|| format!("unknown parameter {name}"))?;
        self.overrides[i] = Some(v);
        self.p.set(name, v);
        Ok(())
    }

    /// The assembled chassis of the current parameters.
    pub fn linear_model(&self) -> Result<LinearModel, String> {
        Machine::from_cylinders(self.machine)?;
        let mut lm = LinearModel::chassis(&self.p, Variant::from_dof(self.dof)?)?;
        if self.seat_floor_mass > 0.0 {
            // The cushion-only seat's frame m_s moves with the floor (k_s infinite): its inertia
            // belongs here, since the seat FMU only sees the floor's displacement and velocity.
            let row = lm.floor_row();
            lm.add_point_mass(&row, self.seat_floor_mass);
        }
        Ok(lm)
    }

    /// Output `k` from the state and the inputs as set (0 before initialisation).
    pub fn output(&self, k: usize) -> f64 {
        let n2 = 2 * self.d.n;
        if self.x.len() != n2 || self.d.cy.len() != NOUT * n2 {
            return 0.0;
        }
        let cy = &self.d.cy[k * n2..(k + 1) * n2];
        let dy = &self.d.dy[k * NU..(k + 1) * NU];
        cy.iter().zip(&self.x).map(|(a, b)| a * b).sum::<f64>() + dy.iter().zip(&self.uh).map(|(a, b)| a * b).sum::<f64>()
    }

    /// Mechanical energy of the chassis about equilibrium with the terrain inputs at zero:
    /// 1/2 q'^T M q' + 1/2 q^T K q.
    pub fn energy(&self) -> f64 {
        let n = self.d.n;
        let (q, v) = self.x.split_at(n);
        let quad = |a: &[f64], z: &[f64]| (0..n).map(|i| z[i] * (0..n).map(|j| a[i * n + j] * z[j]).sum::<f64>()).sum::<f64>();
        0.5 * quad(&self.d.m, v) + 0.5 * quad(&self.d.k, q)
    }

    fn build(&mut self) -> Result<(), String> {
        if !(0..=2).contains(&self.input_hold) {
            return Err(format!("input_hold = {} must be 0 (zero-order hold), 1 (elevations move on with their rates) or 2 (and rates with their slope)", self.input_hold));
        }
        if !(self.g.is_finite() && (0.0..=100.0).contains(&self.g)) {
            return Err(format!("g = {} m/s2 is outside the allowed range [0, 100]", self.g));
        }
        let lm = self.linear_model()?;
        let n = lm.n();
        let minv = lm.m.clone().cholesky().ok_or("mass matrix is not positive definite (check the masses and inertias)")?.inverse();
        if lm.k.clone().cholesky().is_none() {
            return Err("stiffness matrix is not positive definite: a motion is unrestrained (check the stiffness parameters)".into());
        }
        let mut a = DMatrix::zeros(2 * n, 2 * n);
        a.view_mut((0, n), (n, n)).fill_with_identity();
        a.view_mut((n, 0), (n, n)).copy_from(&(-&minv * &lm.k));
        a.view_mut((n, n), (n, n)).copy_from(&(-&minv * &lm.c));
        let mut bin = DMatrix::zeros(n, NU);
        bin.view_mut((0, 0), (n, 4)).copy_from(&lm.k0);
        bin.view_mut((0, 4), (n, 4)).copy_from(&lm.c0);
        bin.view_mut((0, 8), (n, 2)).copy_from(&lm.bf);
        let mut b = DMatrix::zeros(2 * n, NU);
        b.view_mut((n, 0), (n, NU)).copy_from(&(&minv * &bin));

        // Outputs: displacement row r on q: d = r q, v = r q', a = r (A x + B u)_lower.
        let mut sensors = chassis_sensors(&self.p, &lm);
        sensors.extend(thesis_sensors(&lm, &self.layout));
        let mut cy = DMatrix::zeros(NOUT, 2 * n);
        let mut dy = DMatrix::zeros(NOUT, NU);
        let acc_x = a.view((n, 0), (n, 2 * n)).into_owned();
        let acc_u = b.view((n, 0), (n, NU)).into_owned();
        for (pi, (sname, _)) in POINTS.iter().enumerate() {
            let r = &sensors.iter().find(|s| s.name == *sname).ok_or_else(|| format!("sensor {sname} missing"))?.row;
            for j in 0..n {
                cy[(3 * pi, j)] = r[j];
                cy[(3 * pi + 1, n + j)] = r[j];
            }
            let ra = r.transpose() * &acc_x;
            let rb = r.transpose() * &acc_u;
            cy.row_mut(3 * pi + 2).copy_from(&ra);
            dy.row_mut(3 * pi + 2).copy_from(&rb);
        }
        // Drum-mount force on the drum, positive up: k_d (z_mount - z_0f) + c_d (rates).
        let drum = lm.springs.iter().find(|s| s.name == "drum mounts z").ok_or("drum mount missing")?;
        for j in 0..n {
            cy[(OUT_DRUM_FORCE, j)] = drum.k * drum.r[j];
            cy[(OUT_DRUM_FORCE, n + j)] = drum.c * drum.r[j];
        }
        dy[(OUT_DRUM_FORCE, 0)] = -drum.k;
        dy[(OUT_DRUM_FORCE, 4)] = -drum.c;

        // Static loads from the vertical model: in the 12-DOF model the longitudinal ground springs
        // would react the gravity pitch, which a rolling vehicle does not.
        let vertical = if lm.variant == Variant::Dof2 {
            lm.clone()
        } else {
            let mut v = LinearModel::chassis(&self.p, Variant::Dof7)?;
            if self.seat_floor_mass > 0.0 {
                let row = v.floor_row();
                v.add_point_mass(&row, self.seat_floor_mass);
            }
            v
        };
        let (_, loads) = vertical.static_state(self.g)?;
        let load = |name: &str| loads.iter().find(|l| l.0 == name).map(|l| l.1).unwrap_or(0.0);
        self.d = Derived {
            n,
            a: row_major(&a),
            b: row_major(&b),
            cy: row_major(&cy),
            dy: row_major(&dy),
            h: f64::NAN,
            step: Vec::new(),
            step_cols: Vec::new(),
            m: row_major(&lm.m),
            k: row_major(&lm.k),
            drum_static: load("drum mounts z"),
            tire_static: load("rear tires z"),
            coords: lm.coords.iter().map(|c| c.name().to_string()).collect(),
        };
        // Static equilibrium for the current inputs: K q = K0 w + B f.
        self.uh = self.u;
        self.prev_rates = None;
        let mut rhs = &lm.k0 * nalgebra::DVector::from_column_slice(&self.u[0..4]);
        rhs += &lm.bf * nalgebra::DVector::from_column_slice(&self.u[8..10]);
        let q = lm.k.clone().lu().solve(&rhs).ok_or("stiffness matrix is singular")?;
        self.x = q.iter().copied().chain(std::iter::repeat_n(0.0, n)).collect();
        self.scratch = vec![0.0; 2 * n + NU + U1_USED + U2_USED];
        Ok(())
    }

    /// Exact discretisation for step h (Phi, G0, G1).
    fn discretise(&mut self, h: f64) {
        let n2 = 2 * self.d.n;
        let na = n2 + 3 * NU;
        let mut big = DMatrix::zeros(na, na);
        for i in 0..n2 {
            for j in 0..n2 {
                big[(i, j)] = self.d.a[i * n2 + j] * h;
            }
            for j in 0..NU {
                big[(i, n2 + j)] = self.d.b[i * NU + j] * h;
            }
        }
        for j in 0..2 * NU {
            big[(n2 + j, n2 + NU + j)] = h;
        }
        let e = big.exp();
        // Augmented state {x, u(t), u1(t), u2}: x' = A x + B u, u' = u1, u1' = u2, u2' = 0, so
        // u(t) = u0 + u1 t + u2 t^2 / 2 and x(h) = Phi x0 + G0 u0 + G1 u1 + G2 u2 (blocks of the
        // exponential of the augmented matrix times h).
        // Columns of [x; u; u1; u2] in the order of the scratch vector in `do_step`.
        let blocks = [(0, 0, n2), (n2, n2, NU), (n2 + NU, n2 + NU, U1_USED), (n2 + 2 * NU, n2 + NU + U1_USED, U2_USED)];
        self.d.step.clear();
        self.d.step_cols.clear();
        for (at, v_at, len) in blocks {
            for c in 0..len {
                let col = e.view((0, at + c), (n2, 1));
                if at >= n2 && col.iter().all(|&g| g == 0.0) {
                    continue;
                }
                self.d.step.extend(col.iter());
                self.d.step_cols.push(v_at + c);
            }
        }
        self.d.h = h;
    }
}

impl Model for RideFmu {
    const NAME: &'static str = "Ride";
    const DESCRIPTION: &'static str = "Soil-compactor chassis ride model (pitch plane, 2/7/12-DOF), thesis Eqs 2.1-2.19, exact linear integration";
    const DOCUMENTATION: &'static str = include_str!("../DOCUMENTATION.md");
    const DEFAULT_STEP: f64 = 1e-3;
    const DEFAULT_STOP: f64 = 10.0;
    // 2: the discretisation is one column-major step matrix; 3: the sensor layout; 4: the
    // explicitly set sensor offsets.
    const STATE_VERSION: u32 = 4;

    fn variables() -> Vec<Variable<Self>> {
        type V = Variable<RideFmu>;
        let mut v = vec![
            V::integer_parameter("machine", "Data set of the start values: 4 or 6 (the 4- and 6-cylinder compactors of Table 4-1)", |m| m.machine, |m, n| m.set_machine(n)).range(4.0, 6.0),
            V::integer_parameter("dof", "Model variant: 2 (Eqs 2.1-2.4), 7 (Eqs 2.5-2.7) or 12 (Eqs 2.10-2.18); the seat DOFs are the seat FMU's", |m| m.dof, |m, n| m.dof = n).range(2.0, 12.0),
            V::integer_parameter("input_hold", "Input hold between communication points: 0 zero-order; 1 the elevations move on with the supplied rates; 2 (default) in addition the rates move on with their slope from the last two communication points", |m| m.input_hold, |m, n| m.input_hold = n).range(0.0, 2.0),
            V::parameter("g", "Gravity, for the static loads", |m| m.g, |m, x| m.g = x).unit("m/s2").range(0.0, 100.0),
            V::parameter("sensor.body.x_offset", "Body IMU ahead of the body c.g. (section 3.2.3, calibrated per machine; the sensor.body.* outputs)", |m| m.layout.body.0, |m, x| m.set_layout_offset::<0>(x)).unit("m").range(-5.0, 5.0),
            V::parameter("sensor.body.z_offset", "Body IMU above the body c.g. (calibrated per machine)", |m| m.layout.body.1, |m, x| m.set_layout_offset::<1>(x)).unit("m").range(-5.0, 5.0),
            V::parameter("sensor.platform.x_offset", "Platform IMU ahead of the operator-station c.g. (calibrated; the sensor.platform.* outputs)", |m| m.layout.platform.0, |m, x| m.set_layout_offset::<2>(x)).unit("m").range(-5.0, 5.0),
            V::parameter("sensor.platform.z_offset", "Platform IMU above the operator-station c.g. (calibrated)", |m| m.layout.platform.1, |m, x| m.set_layout_offset::<3>(x)).unit("m").range(-5.0, 5.0),
            V::parameter("sensor.pad_height", "Seat-pad accelerometer above the floor at the seat point (calibrated; the sensor.pad.x outputs)", |m| m.layout.pad_height, |m, x| m.set_layout_offset::<4>(x)).unit("m").range(0.0, 2.0),
            V::parameter("seat.floor_mass", "Mass carried rigidly at the seat point: the seat frame m_s of a cushion-only seat (start: Table 4-1 m_s, the test vehicles); set 0 when the seat FMU has a suspension and models m_s itself", |m| m.seat_floor_mass, |m, x| m.seat_floor_mass = x).unit("kg").range(0.0, 1000.0),
        ];
        let acc = param_vars!(0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48);
        assert_eq!(acc.len(), PARAMS.len(), "one accessor per parameter");
        for (i, (name, unit, lo, hi, desc)) in PARAMS.iter().enumerate() {
            let mut var = V::parameter(name, desc, acc[i].0, acc[i].1).range(*lo, *hi);
            if *unit != "1" {
                var = var.unit(unit);
            }
            v.push(var);
        }
        let descs = [
            ("drum.z", "Drum-contact elevation z_0f: the terrain in transit, the drum's vertical motion in compaction", "m"),
            ("rear.z", "Rear-tire terrain elevation z_0r", "m"),
            ("drum.x", "Longitudinal input x_0f at the drum (x_d of Eq 2.15; 12-DOF), forward positive", "m"),
            ("rear.x", "Longitudinal input x_0r at the rear tire contact (Eq 2.15; 12-DOF)", "m"),
            ("drum.v", "Rate of drum.z", "m/s"),
            ("rear.v", "Rate of rear.z", "m/s"),
            ("drum.vx", "Rate of drum.x", "m/s"),
            ("rear.vx", "Rate of rear.x", "m/s"),
            ("seat.force", "Vertical force the seat applies to the operator-station floor at the seat point, positive up (dynamic part)", "N"),
            ("engine.moment", "Engine excitation moment M_0(t) on the engine group pitch (Eq 2.12)", "N.m"),
        ];
        let inputs: [(fn(&RideFmu) -> f64, fn(&mut RideFmu, f64)); NU] = [
            (input_get::<0>, input_set::<0>),
            (input_get::<1>, input_set::<1>),
            (input_get::<2>, input_set::<2>),
            (input_get::<3>, input_set::<3>),
            (input_get::<4>, input_set::<4>),
            (input_get::<5>, input_set::<5>),
            (input_get::<6>, input_set::<6>),
            (input_get::<7>, input_set::<7>),
            (input_get::<8>, input_set::<8>),
            (input_get::<9>, input_set::<9>),
        ];
        for (i, (name, desc, unit)) in descs.iter().enumerate() {
            debug_assert_eq!(*name, INPUTS[i]);
            v.push(V::input(name, desc, inputs[i].0, inputs[i].1).unit(unit));
        }
        let outs = out_fns!(0 1 2 3 4 5 6 7 8 9 10 11 12 13 14 15 16 17 18 19 20 21 22 23 24 25 26 27 28 29 30 31 32 33 34 35 36 37 38 39 40 41 42 43 44 45 46 47 48 49 50 51 52 53 54 55 56 57);
        assert_eq!(outs.len(), NOUT, "one getter per output");
        for (pi, (_, prefix)) in POINTS.iter().enumerate() {
            let (names, descs) = output_names(pi);
            let rot = prefix.ends_with("phi");
            let units = if rot { ["rad", "rad/s", "rad/s2"] } else { ["m", "m/s", "m/s2"] };
            for k in 0..3 {
                v.push(V::output(names[k], descs[k], outs[3 * pi + k]).unit(units[k]));
            }
        }
        v.push(V::output("drum_mount.force", "Vertical force the drum mounts exert on the drum, positive up (dynamic part): k_d^z (z_b - l_d phi_b - z_0f) + c_d^z (rates), Eq 2.16", outs[OUT_DRUM_FORCE]).unit("N"));
        v.push(V::calculated_parameter("static.drum_mount_load", "Static load the drum mounts carry (weight of the chassis share on the drum), N", |m| m.d.drum_static).unit("N"));
        v.push(V::calculated_parameter("static.rear_tire_load", "Static load on the rear tires, N", |m| m.d.tire_static).unit("N"));
        v
    }

    fn initialize(&mut self, _start_time: f64) -> Result<(), String> {
        self.build()
    }

    fn do_step(&mut self, time: f64, step: f64) -> Result<(), StepError> {
        if !(step.is_finite() && step > 0.0) {
            return Err(StepError::Error(format!("communication step {step} s must be finite and positive")));
        }
        let n2 = 2 * self.d.n;
        if self.x.len() != n2 || n2 == 0 {
            return Err(StepError::Error("do_step before initialisation".into()));
        }
        // Masters that step between communication points t_n = n h pass t_n+1 - t_n, which differs
        // from h by the rounding of t_n (a few ulp of the time: 1e-11 relative at 60 s, 4e-9 at
        // 8 h with h = 1 ms). Reuse the discretisation for such steps (their deviations telescope
        // to the rounding of the final time), recompute only for a genuinely new step.
        let rounding = 8.0 * f64::EPSILON * (time.abs() + step);
        if !((self.d.h - step).abs() <= 1e-12 * step + rounding) {
            self.discretise(step);
        }
        // Hold polynomial of the terrain inputs: z(t) = z + v t + a t^2 / 2, z'(t) = v + a t.
        let mut u1 = [0.0; NU];
        let mut u2 = [0.0; NU];
        if self.input_hold >= 1 {
            u1[..4].copy_from_slice(&self.uh[4..8]);
        }
        if self.input_hold == 2 {
            if let Some((prev, hp)) = self.prev_rates {
                for i in 0..4 {
                    let a = (self.uh[4 + i] - prev[i]) / hp;
                    u1[4 + i] = a;
                    u2[i] = a;
                }
            }
            let mut now = [0.0; 4];
            now.copy_from_slice(&self.uh[4..8]);
            self.prev_rates = Some((now, step));
        }
        // v = [x; u; u1[..8]; u2[..4]] (the rest of u1, u2 is zero by construction).
        let v = &mut self.scratch;
        v[..n2].copy_from_slice(&self.x);
        v[n2..n2 + NU].copy_from_slice(&self.uh);
        v[n2 + NU..n2 + NU + U1_USED].copy_from_slice(&u1[..U1_USED]);
        v[n2 + NU + U1_USED..].copy_from_slice(&u2[..U2_USED]);
        let (d, x) = (&self.d, &mut self.x);
        // The state sizes of the 2-, 7- and 12-DOF variants.
        match n2 {
            4 => mat_vec_cols::<4>(&d.step, &d.step_cols, v, x),
            12 => mat_vec_cols::<12>(&d.step, &d.step_cols, v, x),
            18 => mat_vec_cols::<18>(&d.step, &d.step_cols, v, x),
            _ => mat_vec_cols_any(&d.step, n2, &d.step_cols, v, x),
        }
        if self.x.iter().any(|v| !v.is_finite()) {
            let prev = &self.scratch[..n2];
            self.x.copy_from_slice(prev);
            return Err(StepError::Error("state is not finite (check the inputs)".into()));
        }
        // The held inputs have moved on along the hold polynomial: outputs at the end of the step
        // (accelerations, drum-mount force) see them there, as a master that does not set the
        // inputs again would expect.
        for i in 0..4 {
            self.uh[i] += u1[i] * step + 0.5 * u2[i] * step * step;
            self.uh[4 + i] += u1[4 + i] * step;
        }
        Ok(())
    }
}

/// Output names and descriptions of point `pi` (d, v, a).
fn output_names(pi: usize) -> ([&'static str; 3], [&'static str; 3]) {
    const N: [[&str; 3]; 19] = [
        ["ff.z.d", "ff.z.v", "ff.z.a"],
        ["ff.x.d", "ff.x.v", "ff.x.a"],
        ["axle.z.d", "axle.z.v", "axle.z.a"],
        ["body.z.d", "body.z.v", "body.z.a"],
        ["body.x.d", "body.x.v", "body.x.a"],
        ["body.phi.d", "body.phi.v", "body.phi.a"],
        ["engine.z.d", "engine.z.v", "engine.z.a"],
        ["engine.x.d", "engine.x.v", "engine.x.a"],
        ["engine.phi.d", "engine.phi.v", "engine.phi.a"],
        ["cab.z.d", "cab.z.v", "cab.z.a"],
        ["cab.x.d", "cab.x.v", "cab.x.a"],
        ["cab.phi.d", "cab.phi.v", "cab.phi.a"],
        ["floor.z", "floor.v", "floor.z.a"],
        ["floor.x.d", "floor.x.v", "floor.x.a"],
        ["sensor.body.z.d", "sensor.body.z.v", "sensor.body.z.a"],
        ["sensor.body.x.d", "sensor.body.x.v", "sensor.body.x.a"],
        ["sensor.platform.z.d", "sensor.platform.z.v", "sensor.platform.z.a"],
        ["sensor.platform.x.d", "sensor.platform.x.v", "sensor.platform.x.a"],
        ["sensor.pad.x.d", "sensor.pad.x.v", "sensor.pad.x.a"],
    ];
    const D: [[&str; 3]; 19] = [
        ["Front frame at the drum axis, vertical (z_ff)", "Front frame vertical velocity", "Front frame vertical acceleration"],
        ["Front frame at the drum axis, fore-aft (x_ff, forward positive)", "Front frame fore-aft velocity", "Front frame fore-aft acceleration"],
        ["Rear frame over the axle, vertical (z_a)", "Frame over the axle vertical velocity", "Frame over the axle vertical acceleration"],
        ["Body c.g. vertical (z_b)", "Body vertical velocity", "Body vertical acceleration"],
        ["Body c.g. fore-aft (x_b)", "Body fore-aft velocity", "Body fore-aft acceleration"],
        ["Body pitch (phi_b, nose down positive)", "Body pitch rate", "Body pitch acceleration"],
        ["Engine group c.g. vertical (z_e)", "Engine vertical velocity", "Engine vertical acceleration"],
        ["Engine group c.g. fore-aft (x_e)", "Engine fore-aft velocity", "Engine fore-aft acceleration"],
        ["Engine group pitch (phi_e)", "Engine pitch rate", "Engine pitch acceleration"],
        ["Operator station c.g. vertical (z_c)", "Operator station vertical velocity", "Operator station vertical acceleration"],
        ["Operator station c.g. fore-aft (x_c)", "Operator station fore-aft velocity", "Operator station fore-aft acceleration"],
        ["Operator station pitch (phi_c)", "Operator station pitch rate", "Operator station pitch acceleration"],
        ["Operator-station floor at the seat point, vertical: the seat port (seat FMU floor.z)", "Floor vertical velocity at the seat point (seat FMU floor.v)", "Floor vertical acceleration at the seat point"],
        ["Operator-station floor at the seat point, fore-aft", "Floor fore-aft velocity", "Floor fore-aft acceleration"],
        ["Thesis body IMU, vertical (z_b of Tables 4-4/4-5; at sensor.body.*_offset)", "Body IMU vertical velocity", "Body IMU vertical acceleration"],
        ["Thesis body IMU, fore-aft (x_b of Tables 4-4/4-5)", "Body IMU fore-aft velocity", "Body IMU fore-aft acceleration"],
        ["Thesis platform IMU, vertical (z_c of Tables 4-4/4-5; at sensor.platform.*_offset)", "Platform IMU vertical velocity", "Platform IMU vertical acceleration"],
        ["Thesis platform IMU, fore-aft (x_c of Tables 4-4/4-5)", "Platform IMU fore-aft velocity", "Platform IMU fore-aft acceleration"],
        ["Thesis seat-pad accelerometer, fore-aft (x_h of Tables 4-4/4-5: the seat models are vertical only, so the pad moves with the platform at sensor.pad_height)", "Seat pad fore-aft velocity", "Seat pad fore-aft acceleration"],
    ];
    (N[pi], D[pi])
}
