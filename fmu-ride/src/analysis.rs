//! The whole vehicle as a linear model (chassis + the seat's linear model) and its
//! frequency-domain response, Eqs 4.8-4.17 and 5.1.
//!
//! This is the independent reference the harness checks the co-simulation against: it never
//! integrates in time, it solves (-w^2 M + j w C + K) Z = (j w C0 + K0) Z0 (Eq 4.10) per frequency.
//!
//! Typical use (Tables 4-4/4-5):
//! ```
//! use fmu_ride::analysis::{track_psd, Vehicle};
//! use fmu_ride::{assembly::Variant, params::Machine};
//! let veh = Vehicle::for_machine(Machine::SixCyl, Variant::Dof12).unwrap();
//! let v = 10.0 / 3.6;
//! let psd = track_psd(4.0e-4, 3.0, 4.0, v); // any Fn(f_hz) -> m^2/Hz (one-sided displacement PSD)
//! let a_seat = veh.rms_band("seat.z", 0.5, 20.0, veh.wheelbase, v, &psd, 2000).unwrap();
//! assert!(a_seat > 0.0);
//! ```
//! Sensors: `ff.z`, `ff.x` (front frame at the drum axis), `axle.z`, `body.{z,x,phi}`,
//! `engine.{z,x,phi}`, `cab.{z,x,phi}`, `floor.{z,x}` (seat point), `seat.z` (occupant z_h) and,
//! with a suspension seat, `seat_mass.z` (z_s); the thesis's off-c.g. sensors `thesis.{z_b, x_b,
//! z_c, x_c, x_h}` (see [`Vehicle::with_sensor_layout`]). For a cushion-only seat m_s is bolted to the
//! floor; set `SeatLinear::m_s = 0` to compare with a seat FMU that does not feed m_s back.

use crate::assembly::{Body, Coord, Dir, LinearModel, Variant};
pub use crate::calibration::SensorLayout;
use crate::modal::{self, Mode};
use crate::params::{Machine, RideParams, SeatData};
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;

/// The seat's linear model (Eqs 2.7-2.10 with the linear seat suspension of Eq 2.9).
/// `k_s = None` is the cushion-only seat (k_s infinite, Table 4-1): the seat mass m_s is then
/// bolted to the floor at the seat point (a constraint, its DOF z_s removed) and the cushion
/// k_h, c_h carries the occupant m_h. The attachment point is the chassis's seat point l_s.
#[derive(Debug, Clone, PartialEq)]
pub struct SeatLinear {
    pub m_s: f64,
    pub m_h: f64,
    pub k_s: Option<f64>,
    pub c_s: f64,
    pub k_h: f64,
    pub c_h: f64,
}

impl SeatLinear {
    /// From a data file's `[seat]` table (`k_s = 0` there means no suspension).
    pub fn from_data(d: &SeatData) -> Self {
        SeatLinear { m_s: d.m_s, m_h: d.m_h, k_s: (d.k_s > 0.0).then_some(d.k_s), c_s: d.c_s, k_h: d.k_h, c_h: d.c_h }
    }
    /// The committed seat data of a machine.
    pub fn for_machine(machine: Machine) -> Result<Self, String> {
        Ok(Self::from_data(&crate::params::DataFile::load(machine)?.seat_data()?))
    }
    pub fn validate(&self) -> Result<(), String> {
        let chk = |n: &str, v: f64, lo: f64| if v.is_finite() && v >= lo { Ok(()) } else { Err(format!("seat parameter {n} = {v} must be finite and >= {lo}")) };
        chk("m_s", self.m_s, 0.0)?;
        chk("m_h", self.m_h, 1e-3)?;
        chk("k_h", self.k_h, 1e-3)?;
        chk("c_h", self.c_h, 0.0)?;
        chk("c_s", self.c_s, 0.0)?;
        if let Some(k) = self.k_s {
            chk("k_s", k, 1e-3)?;
            chk("m_s", self.m_s, 1e-3)?;
        }
        Ok(())
    }
}

/// A measurement point (thesis sensor, Section 3.2.3 and Tables 4-4/4-5) as a row on q.
#[derive(Debug, Clone)]
pub struct Sensor {
    pub name: &'static str,
    pub row: DVector<f64>,
}

/// The points the FMU and the analysis report, as (name, body, X, Y, direction) on the chassis,
/// X, Y relative to that body's c.g. `None` X means "on the c.g." (pitch rows are handled apart).
pub fn chassis_sensors(p: &RideParams, m: &LinearModel) -> Vec<Sensor> {
    let pt = |b, x, y, d| m.point_row(b, x, y, d);
    let pitch = |c: Coord| {
        let mut r = DVector::zeros(m.n());
        // On the lumped 2-DOF body every pitch is the body pitch.
        let i = m.index(c).or_else(|| m.index(Coord::Pb)).expect("every model has phi_b");
        r[i] = 1.0;
        r
    };
    let (fx, fy) = m.floor_point;
    vec![
        // Front frame at the drum axis, drum propel side (channels 3, 4): z_ff, x_ff.
        Sensor { name: "ff.z", row: pt(Body::Body, p.l_d, -p.h_d, Dir::Z) },
        Sensor { name: "ff.x", row: pt(Body::Body, p.l_d, -p.h_d, Dir::X) },
        // Rear frame over the bolted axle (channel 21): z_a.
        Sensor { name: "axle.z", row: pt(Body::Body, -p.l_t, 0.0, Dir::Z) },
        // Vehicle body at its c.g.: z_b, x_b, phi_b.
        Sensor { name: "body.z", row: pt(Body::Body, 0.0, 0.0, Dir::Z) },
        Sensor { name: "body.x", row: pt(Body::Body, 0.0, 0.0, Dir::X) },
        Sensor { name: "body.phi", row: pitch(Coord::Pb) },
        // Engine group c.g.
        Sensor { name: "engine.z", row: pt(Body::Engine, 0.0, 0.0, Dir::Z) },
        Sensor { name: "engine.x", row: pt(Body::Engine, 0.0, 0.0, Dir::X) },
        Sensor { name: "engine.phi", row: pitch(Coord::Pe) },
        // Operator station at its c.g. (IMU "close to cab c.g.", channels 8-16): z_c, x_c, phi_c.
        Sensor { name: "cab.z", row: pt(Body::Cab, 0.0, 0.0, Dir::Z) },
        Sensor { name: "cab.x", row: pt(Body::Cab, 0.0, 0.0, Dir::X) },
        Sensor { name: "cab.phi", row: pitch(Coord::Pc) },
        // Operator-station floor at the seat point (the seat port).
        Sensor { name: "floor.z", row: pt(Body::Cab, fx, fy, Dir::Z) },
        Sensor { name: "floor.x", row: pt(Body::Cab, fx, fy, Dir::X) },
    ]
}

/// The thesis's measurement points that sit off the c.g. (section 3.2.3, Eq 4.16), as rows on
/// the final coordinates: `thesis.z_b`/`thesis.x_b` (body IMU), `thesis.z_c`/`thesis.x_c`
/// (platform IMU), `thesis.x_h` (seat pad, fore-aft: the seat models are vertical only, so the
/// pad moves fore-aft with the platform at its height).
pub fn thesis_sensors(m: &LinearModel, l: &SensorLayout) -> Vec<Sensor> {
    let (fx, fy) = m.floor_point;
    vec![
        Sensor { name: "thesis.z_b", row: m.point_row(Body::Body, l.body.0, l.body.1, Dir::Z) },
        Sensor { name: "thesis.x_b", row: m.point_row(Body::Body, l.body.0, l.body.1, Dir::X) },
        Sensor { name: "thesis.z_c", row: m.point_row(Body::Cab, l.platform.0, l.platform.1, Dir::Z) },
        Sensor { name: "thesis.x_c", row: m.point_row(Body::Cab, l.platform.0, l.platform.1, Dir::X) },
        Sensor { name: "thesis.x_h", row: m.point_row(Body::Cab, fx, fy + l.pad_height, Dir::X) },
    ]
}

/// Chassis + seat: the thesis's 2-, 7- and 12-DOF vehicles.
#[derive(Debug, Clone)]
pub struct Vehicle {
    pub model: LinearModel,
    pub sensors: Vec<Sensor>,
    /// Drum-to-rear-axle distance l_d + l_t (m), for the delay of Eq 4.8.
    pub wheelbase: f64,
}

impl Vehicle {
    /// Assembles chassis and seat. The 2-DOF model has no seat (`seat` ignored, Section 2.2.1).
    pub fn assemble(p: &RideParams, variant: Variant, seat: Option<&SeatLinear>) -> Result<Self, String> {
        let mut m = LinearModel::chassis(p, variant)?;
        let mut sensors = chassis_sensors(p, &m);
        if let (Some(s), true) = (seat, variant != Variant::Dof2) {
            s.validate()?;
            let floor = m.floor_row();
            let none = DVector::zeros(crate::assembly::TERRAIN.len());
            let support = match s.k_s {
                None => {
                    m.add_point_mass(&floor, s.m_s);
                    floor
                }
                Some(ks) => {
                    let is = m.add_coord(Coord::Zs, s.m_s);
                    let n = m.n();
                    let mut e = DVector::zeros(n);
                    e[is] = 1.0;
                    let floor = m.floor_row();
                    m.add_spring("seat suspension", ks, s.c_s, e.clone() - floor, none.clone());
                    e
                }
            };
            let ih = m.add_coord(Coord::Zh, s.m_h);
            let n = m.n();
            let mut e = DVector::zeros(n);
            e[ih] = 1.0;
            let support = support.clone().resize_vertically(n, 0.0);
            m.add_spring("seat cushion", s.k_h, s.c_h, e.clone() - support, none);
            for sn in &mut sensors {
                sn.row = sn.row.clone().resize_vertically(n, 0.0);
            }
            sensors.push(Sensor { name: "seat.z", row: e });
            if let Some(is) = m.index(Coord::Zs) {
                let mut e = DVector::zeros(n);
                e[is] = 1.0;
                sensors.push(Sensor { name: "seat_mass.z", row: e });
            }
        }
        sensors.extend(thesis_sensors(&m, &SensorLayout::default()));
        Ok(Vehicle { model: m, sensors, wheelbase: p.l_d + p.l_t })
    }

    /// Places the thesis's body, platform and seat-pad sensors (`thesis.*`) at `layout`.
    pub fn with_sensor_layout(mut self, layout: &SensorLayout) -> Self {
        self.sensors.retain(|s| !s.name.starts_with("thesis."));
        self.sensors.extend(thesis_sensors(&self.model, layout));
        self
    }

    /// The adopted data set of a machine with its seat (cushion-only unless the data says
    /// otherwise), the thesis's sensors where the calibration placed them.
    pub fn for_machine(machine: Machine, variant: Variant) -> Result<Self, String> {
        let p = RideParams::for_machine(machine)?;
        let s = SeatLinear::for_machine(machine)?;
        Ok(Self::assemble(&p, variant, Some(&s))?.with_sensor_layout(&SensorLayout::committed(machine)?))
    }

    pub fn modes(&self) -> Result<Vec<Mode>, String> {
        modal::modes(&self.model)
    }

    pub fn sensor(&self, name: &str) -> Result<&Sensor, String> {
        self.sensors.iter().find(|s| s.name == name).ok_or_else(|| {
            let names: Vec<_> = self.sensors.iter().map(|s| s.name).collect();
            format!("unknown sensor `{name}` (known: {})", names.join(", "))
        })
    }

    /// Displacement FRF of every coordinate to every terrain input, Eq 4.14: n x 4 complex
    /// (columns z_0f, z_0r, x_0f, x_0r), at angular frequency `w` (rad/s).
    pub fn frf_terrain(&self, w: f64) -> Result<DMatrix<Complex<f64>>, String> {
        let (lhs, _) = self.dynamic_stiffness(w);
        let rhs = self.model.k0.map(|x| Complex::new(x, 0.0)) + self.model.c0.map(|x| Complex::new(0.0, w * x));
        lhs.lu().solve(&rhs).ok_or_else(|| format!("dynamic stiffness singular at {w} rad/s"))
    }

    /// Displacement FRF to the force inputs (columns F_seat, M_0).
    pub fn frf_forces(&self, w: f64) -> Result<DMatrix<Complex<f64>>, String> {
        let (lhs, _) = self.dynamic_stiffness(w);
        lhs.lu().solve(&self.model.bf.map(|x| Complex::new(x, 0.0))).ok_or_else(|| format!("dynamic stiffness singular at {w} rad/s"))
    }

    fn dynamic_stiffness(&self, w: f64) -> (DMatrix<Complex<f64>>, ()) {
        let m = &self.model;
        let z = DMatrix::from_fn(m.n(), m.n(), |i, j| Complex::new(m.k[(i, j)] - w * w * m.m[(i, j)], w * m.c[(i, j)]));
        (z, ())
    }

    /// Sensor displacement FRF (Eq 4.16 with R_sens = the sensor row) to a vertical terrain profile
    /// traversed at `speed` m/s: the rear tires see the drum's input delayed by
    /// tau = (l_d + l_t) / v (Eqs 4.8, 4.9). Multiply by (j w)^2 for acceleration.
    pub fn sensor_frf_travel(&self, sensor: &str, w: f64, wheelbase: f64, speed: f64) -> Result<Complex<f64>, String> {
        let h = self.frf_terrain(w)?;
        let r = &self.sensor(sensor)?.row;
        let hf: Complex<f64> = (0..self.model.n()).map(|i| h[(i, 0)] * r[i]).sum();
        let hr: Complex<f64> = (0..self.model.n()).map(|i| h[(i, 1)] * r[i]).sum();
        let tau = wheelbase / speed;
        Ok(hf + hr * Complex::from_polar(1.0, -w * tau))
    }

    /// Sensor FRF to one input channel: terrain (0..4: z_0f, z_0r, x_0f, x_0r) or force (4: F_seat, 5: M_0).
    pub fn sensor_frf(&self, sensor: &str, input: usize, w: f64) -> Result<Complex<f64>, String> {
        let h = if input < 4 { self.frf_terrain(w)?.column(input).into_owned() } else { self.frf_forces(w)?.column(input - 4).into_owned() };
        let r = &self.sensor(sensor)?.row;
        Ok((0..self.model.n()).map(|i| h[i] * r[i]).sum())
    }

    /// Acceleration PSD at a sensor (Eq 4.17) for a vertical terrain of temporal displacement PSD
    /// `s_terrain(f)` (one-sided, m^2/Hz, f in Hz) seen by both contacts with the wheelbase delay
    /// (Eq 4.12: S0 = S_g [[1, e^-jwt], [e^jwt, 1]]). Result in (m/s^2)^2/Hz or (rad/s^2)^2/Hz.
    pub fn accel_psd(&self, sensor: &str, f: f64, wheelbase: f64, speed: f64, s_terrain: &dyn Fn(f64) -> f64) -> Result<f64, String> {
        let w = 2.0 * PI * f;
        let h = self.sensor_frf_travel(sensor, w, wheelbase, speed)?;
        Ok(w.powi(4) * h.norm_sqr() * s_terrain(f))
    }

    /// Overall rms acceleration in the band [f_lo, f_hi] Hz (Eq 5.1), by Simpson integration on a
    /// logarithmic grid of `n` intervals (even; 2000 resolves the lightly damped peaks).
    pub fn rms_band(&self, sensor: &str, f_lo: f64, f_hi: f64, wheelbase: f64, speed: f64, s_terrain: &dyn Fn(f64) -> f64, n: usize) -> Result<f64, String> {
        if !(f_lo > 0.0 && f_hi > f_lo && f_lo.is_finite() && f_hi.is_finite()) {
            return Err(format!("band [{f_lo}, {f_hi}] Hz must satisfy 0 < f_lo < f_hi"));
        }
        let n = n.max(2) + n % 2;
        let (a, b) = (f_lo.ln(), f_hi.ln());
        let hstep = (b - a) / n as f64;
        let mut sum = 0.0;
        for i in 0..=n {
            let u = a + i as f64 * hstep;
            let f = u.exp();
            // d f = f d u on the log grid.
            let g = self.accel_psd(sensor, f, wheelbase, speed, s_terrain)? * f;
            let wgt = if i == 0 || i == n { 1.0 } else if i % 2 == 1 { 4.0 } else { 2.0 };
            sum += wgt * g;
        }
        Ok((sum * hstep / 3.0).sqrt())
    }
}

/// The thesis's test-track profile (Section 4.2.2, Eq 4.2 form with N1 = 3, N2 = 4) as a temporal
/// one-sided displacement PSD in m^2/Hz at `speed` m/s: S(f) = S_g(Omega = f / v) / v (Eq 4.1),
/// Omega in cycle/m, Omega_0 = 1/(2 pi) cycle/m. `s0` is S_g(Omega_0) in m^3/cycle.
pub fn track_psd(s0: f64, n1: f64, n2: f64, speed: f64) -> impl Fn(f64) -> f64 {
    let om0 = 1.0 / (2.0 * PI);
    move |f: f64| {
        let om = f / speed;
        let e = if om <= om0 { n1 } else { n2 };
        s0 * (om / om0).powf(-e) / speed
    }
}
