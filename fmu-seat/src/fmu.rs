//! The seat as an FMI 2.0 co-simulation model: its variable table and step.

use crate::dynamics::{LinearHold, Seat};
use crate::params::SeatParameters;
use fmi2_slave::{Model, StepError, Variable};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SeatFmu {
    pub params: SeatParameters,
    pub rtol: f64,
    /// floor.z, floor.v: the operator-station floor at the seat point (inputs).
    pub floor_z: f64,
    pub floor_v: f64,
    /// Where the floor is now under the input hold: floor.z as set, moved on by floor.v over
    /// each step until the master sets it again. Outputs use it, so outputs read after a step
    /// belong to the end of that step.
    base_z: f64,
    pub seat: Seat,
    /// Floor acceleration estimated from successive floor.v inputs (cushion only, see docs).
    floor_a: f64,
    floor_v_prev: f64,
}

impl Default for SeatFmu {
    fn default() -> Self {
        let params = SeatParameters::default();
        let resolved = params.resolve().expect("default seat parameters are valid");
        SeatFmu { params, rtol: 1e-9, floor_z: 0.0, floor_v: 0.0, base_z: 0.0, seat: Seat::at_rest(resolved, 0.0, 0.0), floor_a: 0.0, floor_v_prev: 0.0 }
    }
}

impl SeatFmu {
    /// Sets both floor inputs, as a master does through floor.z and floor.v.
    pub fn set_floor(&mut self, z: f64, v: f64) {
        self.floor_z = z;
        self.base_z = z;
        self.floor_v = v;
    }

    /// The floor now. With a suspension its acceleration is the estimate from successive
    /// floor.v: under the hold a stuck m_s takes the floor's velocity changes at the
    /// communication points (in slips too short to see at a step's end), so the force and the
    /// stick/slip state an output reports need it (cushion only: see `seat.a`).
    fn base(&self) -> [f64; 3] {
        let a = if self.seat.p.configuration == crate::params::Configuration::CushionOnly { 0.0 } else { self.floor_a };
        [self.base_z, self.floor_v, a]
    }

    pub fn force(&self) -> f64 {
        self.seat.suspension_force(&self.seat.y, self.base())
    }

    pub fn operator_acceleration(&self) -> f64 {
        self.seat.accelerations(self.base())[1]
    }

    pub fn seat_acceleration(&self) -> f64 {
        if self.seat.p.configuration == crate::params::Configuration::CushionOnly { self.floor_a } else { self.seat.accelerations(self.base())[0] }
    }

    pub fn travel(&self) -> f64 {
        self.seat.y[0] - self.base_z
    }
}

const DOCUMENTATION: &str = include_str!("../DOCUMENTATION.md");

impl Model for SeatFmu {
    const NAME: &'static str = "Seat";
    const DESCRIPTION: &'static str = "Suspension seat and seated operator (Eq 2.8): 2-DOF, Coulomb friction, end stops, cushion; or cushion only";
    const DOCUMENTATION: &'static str = DOCUMENTATION;
    const DEFAULT_STEP: f64 = 1e-3;

    fn variables() -> Vec<Variable<Self>> {
        type V = Variable<SeatFmu>;
        vec![
            V::integer_parameter("configuration", "0 = cushion only (m_s moves with the floor), 1 = suspension by k_s, c_s, 2 = suspension by f_ns, zeta_s (Eqs 5.4-5.5)", |m| m.params.configuration, |m, v| m.params.configuration = v).range(0.0, 2.0),
            V::parameter("m_s", "Seat suspension mass m_s", |m| m.params.m_s, |m, v| m.params.m_s = v).unit("kg").range(0.1, 1000.0),
            V::parameter("m_h", "Seated operator mass m_h (the part supported by the seat)", |m| m.params.m_h, |m, v| m.params.m_h = v).unit("kg").range(1.0, 500.0),
            V::parameter("k_h", "Cushion stiffness k_h", |m| m.params.k_h, |m, v| m.params.k_h = v).unit("N/m").range(1.0, 1e8),
            V::parameter("c_h", "Cushion damping c_h", |m| m.params.c_h, |m, v| m.params.c_h = v).unit("N.s/m").range(0.0, 1e6),
            V::parameter("k_s", "Suspension stiffness k_s (configuration 1)", |m| m.params.k_s, |m, v| m.params.k_s = v).unit("N/m").range(1.0, 1e8),
            V::parameter("c_s", "Suspension damping c_s (configuration 1)", |m| m.params.c_s, |m, v| m.params.c_s = v).unit("N.s/m").range(0.0, 1e6),
            V::parameter("f_ns", "Nominal suspension frequency f_ns on m_h + m_s, Eq 5.4 (configuration 2)", |m| m.params.f_ns, |m, v| m.params.f_ns = v).unit("Hz").range(0.1, 50.0),
            V::parameter("zeta_s", "Nominal suspension damping ratio zeta_s, Eq 5.5 (configuration 2)", |m| m.params.zeta_s, |m, v| m.params.zeta_s = v).range(0.0, 10.0),
            V::parameter("f_s", "Coulomb friction force f_s of the suspension", |m| m.params.f_s, |m, v| m.params.f_s = v).unit("N").range(0.0, 1e4),
            V::parameter("delta_s", "Suspension half travel delta_s (end stops beyond)", |m| m.params.delta_s, |m, v| m.params.delta_s = v).unit("m").range(1e-4, 1.0),
            V::parameter("k_st", "End-stop stiffness k_st", |m| m.params.k_st, |m, v| m.params.k_st = v).unit("N/m").range(0.0, 1e9),
            V::parameter("solver.rtol", "Relative tolerance of the internal event-locating integrator", |m| m.rtol, |m, v| m.rtol = v).range(1e-14, 1e-3),
            V::input("floor.z", "Vertical displacement of the operator-station floor at the seat point (seat base)", |m| m.floor_z, |m, v| {
                m.floor_z = v;
                m.base_z = v;
            }).unit("m"),
            V::input("floor.v", "Vertical velocity of the seat base", |m| m.floor_v, |m, v| m.floor_v = v).unit("m/s"),
            V::output("seat.force", "Vertical force the seat applies to the floor, positive up (dynamic part about static equilibrium)", |m| m.force()).unit("N"),
            V::output("operator.a", "Vertical acceleration of the seated operator z_h (the operator/seat interface)", |m| m.operator_acceleration()).unit("m/s2"),
            V::output("operator.z", "Vertical displacement of the seated operator z_h", |m| m.seat.y[2]).unit("m"),
            V::output("seat.a", "Vertical acceleration of the seat pan (suspension mass m_s); cushion only: the floor's, estimated from successive floor.v inputs", |m| m.seat_acceleration()).unit("m/s2"),
            V::output("seat.z", "Vertical displacement of the seat pan z_s", |m| m.seat.y[0]).unit("m"),
            V::output("suspension.travel", "Suspension deflection z_s - z_floor", |m| m.travel()).unit("m"),
            V::boolean_output("endstop.contact", "True while the suspension is beyond its half travel", |m| m.travel().abs() > m.seat.p.delta_s),
            V::calculated_parameter("suspension.f_n", "Resolved nominal suspension frequency, Eq 5.4 (0 for cushion only)", |m| {
                let f = m.seat.p.nominal_frequency();
                if f.is_finite() { f } else { 0.0 }
            })
            .unit("Hz"),
        ]
    }

    fn initialize(&mut self, _start_time: f64) -> Result<(), String> {
        let resolved = self.params.resolve()?;
        self.base_z = self.floor_z;
        self.seat = Seat::at_rest(resolved, self.floor_z, self.floor_v);
        self.seat.rtol = self.rtol;
        self.seat.settle_friction(self.base());
        self.floor_v_prev = self.floor_v;
        self.floor_a = 0.0;
        Ok(())
    }

    fn do_step(&mut self, _time: f64, step: f64) -> Result<(), StepError> {
        self.floor_a = (self.floor_v - self.floor_v_prev) / step;
        self.floor_v_prev = self.floor_v;
        self.seat.advance(step, &LinearHold { z: self.base_z, v: self.floor_v }).map_err(StepError::Discard)?;
        self.base_z += self.floor_v * step;
        Ok(())
    }
}
