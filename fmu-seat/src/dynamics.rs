//! The seat and seated operator of Eq 2.8 / Eq 2.10 under a prescribed base (floor) motion.
//!
//! States are dynamic deviations from static equilibrium (gravity balanced by the static
//! deflections, as in the thesis). With z_c the floor at the seat point:
//!   F_s = k_s (z_s - z_c) + c_s (v_s - v_c) + f_s sgn(v_s - v_c) + F_stop(z_s - z_c)
//!   F_h = k_h (z_h - z_s) + c_h (v_h - v_s)
//!   m_s a_s = -F_s + F_h,   m_h a_h = -F_h                                   (Eq 2.10)
//! The end stop acts symmetrically beyond the half travel:
//!   F_stop = k_st (|r| - delta_s) sgn(r) for |r| > delta_s, else 0.
//! (Eq 2.8 prints k_st (r - delta_s) S, which would pull the seat *into* the lower stop; the
//! symmetric form is the physical reading.)
//!
//! Coulomb friction is a set-valued law: the suspension sticks (v_s = v_c) while the force it must
//! transmit stays within f_s, and slips against f_s otherwise. Stick/slip switches and stop
//! contacts are located as events (bisection on the step length of an adaptive Dormand-Prince
//! 5(4) integrator), so there is no chattering and no dependence on the communication step.

use crate::params::{Configuration, Resolved};
use serde::{Deserialize, Serialize};

/// Friction state of the suspension.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Friction {
    /// Relative motion in direction +1 or -1 (or no friction at all when f_s = 0).
    Slip(i8),
    Stick,
}

/// The base motion over a step: displacement, velocity and acceleration at time `tau` after the
/// step's start.
pub trait BaseMotion {
    fn at(&self, tau: f64) -> [f64; 3];
}

/// The FMU's input hold: the floor moves with the velocity it was given (first-order hold, which
/// keeps displacement and velocity consistent within the step).
pub struct LinearHold {
    pub z: f64,
    pub v: f64,
}

impl BaseMotion for LinearHold {
    fn at(&self, tau: f64) -> [f64; 3] {
        [self.z + self.v * tau, self.v, 0.0]
    }
}

impl<F: Fn(f64) -> [f64; 3]> BaseMotion for F {
    fn at(&self, tau: f64) -> [f64; 3] {
        self(tau)
    }
}

/// State vector: [z_s, v_s, z_h, v_h].
pub type State = [f64; 4];

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Seat {
    pub p: Resolved,
    pub y: State,
    pub friction: Friction,
    /// Relative tolerance of the integrator (absolute tolerance scales with it).
    pub rtol: f64,
    /// Step-size guess carried between calls.
    h_guess: f64,
}

/// Step counters, for tests and diagnostics.
#[derive(Debug, Default, Clone, Copy)]
pub struct StepStats {
    pub steps: usize,
    pub events: usize,
}

const MAX_SUBSTEPS: usize = 1_000_000;

impl Seat {
    /// At static equilibrium on a floor at `z_c` moving at `v_c`.
    pub fn at_rest(p: Resolved, z_c: f64, v_c: f64) -> Self {
        Seat { p, y: [z_c, v_c, z_c, v_c], friction: Friction::Slip(0), rtol: 1e-9, h_guess: 1e-3 }
    }

    fn cushion_only(&self) -> bool {
        self.p.configuration == Configuration::CushionOnly
    }

    fn stop_force(&self, r: f64) -> f64 {
        let excess = r.abs() - self.p.delta_s;
        if excess > 0.0 { self.p.k_st * excess * r.signum() } else { 0.0 }
    }

    pub fn cushion_force(&self, y: &State) -> f64 {
        self.p.k_h * (y[2] - y[0]) + self.p.c_h * (y[3] - y[1])
    }

    /// The force the suspension must transmit to keep m_s moving with the floor (excluding friction).
    fn stick_demand(&self, y: &State, base: [f64; 3]) -> f64 {
        let r = y[0] - base[0];
        self.cushion_force(y) - self.p.k_s * r - self.stop_force(r) - self.p.m_s * base[2]
    }

    /// F_s: the force of the suspension on m_s (downwards when positive) and on the floor (upwards).
    pub fn suspension_force(&self, y: &State, base: [f64; 3]) -> f64 {
        if self.cushion_only() {
            return self.cushion_force(y) - self.p.m_s * base[2];
        }
        let r = y[0] - base[0];
        let elastic = self.p.k_s * r + self.p.c_s * (y[1] - base[1]) + self.stop_force(r);
        match self.friction {
            Friction::Stick => elastic + self.stick_demand(y, base),
            Friction::Slip(dir) => elastic + self.p.f_s * dir as f64,
        }
    }

    fn derivative(&self, y: &State, base: [f64; 3]) -> State {
        let f_h = self.cushion_force(y);
        let a_h = -f_h / self.p.m_h;
        if self.cushion_only() || self.friction == Friction::Stick {
            return [base[1], base[2], y[3], a_h];
        }
        let a_s = (f_h - self.suspension_force(y, base)) / self.p.m_s;
        [y[1], a_s, y[3], a_h]
    }

    /// Accelerations [a_s, a_h] at the current state.
    pub fn accelerations(&self, base: [f64; 3]) -> [f64; 2] {
        let d = self.derivative(&self.y, base);
        [d[1], d[3]]
    }

    /// Event functions whose sign change ends a smooth piece of the motion.
    fn events(&self, y: &State, base: [f64; 3]) -> [f64; 2] {
        if self.cushion_only() {
            return [1.0, 1.0];
        }
        let r = y[0] - base[0];
        let friction = match self.friction {
            Friction::Slip(0) => 1.0,
            Friction::Slip(_) => y[1] - base[1],
            Friction::Stick => self.p.f_s - self.stick_demand(y, base).abs(),
        };
        [friction, r.abs() - self.p.delta_s]
    }

    /// One Dormand-Prince 5(4) step from (tau, y); returns the 5th-order solution and the error norm.
    fn dp_step(&self, base: &impl BaseMotion, tau: f64, y: &State, h: f64) -> (State, f64) {
        const C: [f64; 6] = [1.0 / 5.0, 3.0 / 10.0, 4.0 / 5.0, 8.0 / 9.0, 1.0, 1.0];
        const A: [[f64; 6]; 6] = [
            [1.0 / 5.0, 0.0, 0.0, 0.0, 0.0, 0.0],
            [3.0 / 40.0, 9.0 / 40.0, 0.0, 0.0, 0.0, 0.0],
            [44.0 / 45.0, -56.0 / 15.0, 32.0 / 9.0, 0.0, 0.0, 0.0],
            [19372.0 / 6561.0, -25360.0 / 2187.0, 64448.0 / 6561.0, -212.0 / 729.0, 0.0, 0.0],
            [9017.0 / 3168.0, -355.0 / 33.0, 46732.0 / 5247.0, 49.0 / 176.0, -5103.0 / 18656.0, 0.0],
            [35.0 / 384.0, 0.0, 500.0 / 1113.0, 125.0 / 192.0, -2187.0 / 6784.0, 11.0 / 84.0],
        ];
        const E: [f64; 7] = [71.0 / 57600.0, 0.0, -71.0 / 16695.0, 71.0 / 1920.0, -17253.0 / 339200.0, 22.0 / 525.0, -1.0 / 40.0];
        let mut k = [[0.0; 4]; 7];
        k[0] = self.derivative(y, base.at(tau));
        for s in 0..6 {
            let mut ys = *y;
            for (i, yi) in ys.iter_mut().enumerate() {
                *yi += h * (0..=s).map(|j| A[s][j] * k[j][i]).sum::<f64>();
            }
            k[s + 1] = self.derivative(&ys, base.at(tau + C[s] * h));
        }
        let mut y5 = *y;
        for (i, yi) in y5.iter_mut().enumerate() {
            *yi += h * (0..6).map(|j| A[5][j] * k[j][i]).sum::<f64>();
        }
        let mut err: f64 = 0.0;
        for i in 0..4 {
            let e = h * (0..7).map(|j| E[j] * k[j][i]).sum::<f64>();
            // Scale: displacements ~ travel, velocities ~ travel x 2 pi x 10 Hz.
            let scale = if i % 2 == 0 { 1e-3 } else { 6e-2 };
            let tol = self.rtol * (scale + y[i].abs().max(y5[i].abs()));
            err = err.max((e / tol).abs());
        }
        (y5, err)
    }

    /// Applies the switch at an event: a friction transition or a stop contact (smooth restart).
    fn switch(&mut self, base: [f64; 3]) {
        if self.cushion_only() || self.p.f_s == 0.0 {
            return;
        }
        match self.friction {
            Friction::Slip(_) => {
                let demand = self.stick_demand(&self.y, base);
                if demand.abs() <= self.p.f_s {
                    self.friction = Friction::Stick;
                    self.y[1] = base[1];
                } else {
                    self.friction = Friction::Slip(demand.signum() as i8);
                }
            }
            Friction::Stick => {
                let demand = self.stick_demand(&self.y, base);
                if demand.abs() > self.p.f_s {
                    self.friction = Friction::Slip(demand.signum() as i8);
                }
            }
        }
    }

    /// Chooses the friction state consistent with the current state (used at initialisation).
    pub fn settle_friction(&mut self, base: [f64; 3]) {
        if self.cushion_only() || self.p.f_s == 0.0 {
            self.friction = Friction::Slip(0);
            return;
        }
        let rel_v = self.y[1] - base[1];
        if rel_v != 0.0 {
            self.friction = Friction::Slip(rel_v.signum() as i8);
        } else {
            self.friction = Friction::Stick;
            self.switch(base);
        }
    }

    /// Advances by `h` under the base motion; event-located, error-controlled.
    pub fn advance(&mut self, h: f64, base: &impl BaseMotion) -> Result<StepStats, String> {
        let mut stats = StepStats::default();
        let mut tau = 0.0;
        let start = base.at(0.0);
        if self.cushion_only() || self.friction == Friction::Stick {
            // Carried by the floor: take on the velocity the floor has now (it may have changed
            // at the communication point), then see whether the suspension still sticks.
            self.y[1] = start[1];
            self.switch(start);
        } else if self.friction == Friction::Slip(0) && self.p.f_s > 0.0 {
            self.settle_friction(start);
        }
        while tau < h {
            stats.steps += 1;
            if stats.steps > MAX_SUBSTEPS {
                return Err(format!("more than {MAX_SUBSTEPS} internal steps in one communication step of {h} s (stick-slip chatter or diverging input)"));
            }
            let dt = self.h_guess.min(h - tau);
            let (y_new, err) = self.dp_step(base, tau, &self.y, dt);
            if !err.is_finite() {
                return Err(format!("non-finite state at t + {tau} s: check the inputs and parameters"));
            }
            if err > 1.0 {
                self.h_guess = dt * (0.9 * err.powf(-0.2)).max(0.1);
                continue;
            }
            let g0 = self.events(&self.y, base.at(tau));
            let g1 = self.events(&y_new, base.at(tau + dt));
            let crossed = g0.iter().zip(&g1).any(|(a, b)| (*a > 0.0) != (*b > 0.0));
            if crossed {
                // Bisect the step length to the first crossing; land just after it.
                let (mut lo, mut hi) = (0.0, dt);
                let mut y_hi = y_new;
                while hi - lo > 1e-14 * (1.0 + h) {
                    let mid = 0.5 * (lo + hi);
                    let (y_mid, _) = self.dp_step(base, tau, &self.y, mid);
                    let g_mid = self.events(&y_mid, base.at(tau + mid));
                    if g0.iter().zip(&g_mid).any(|(a, b)| (*a > 0.0) != (*b > 0.0)) {
                        hi = mid;
                        y_hi = y_mid;
                    } else {
                        lo = mid;
                    }
                }
                self.y = y_hi;
                tau += hi;
                stats.events += 1;
                self.switch(base.at(tau));
            } else {
                self.y = y_new;
                tau += dt;
                self.h_guess = dt * (0.9 * err.max(1e-10).powf(-0.2)).min(5.0);
            }
        }
        if self.cushion_only() || self.friction == Friction::Stick {
            // The suspension mass is carried by the floor: keep it exactly on it.
            let b = base.at(h);
            if self.cushion_only() {
                self.y[0] = b[0];
            }
            self.y[1] = b[1];
        }
        Ok(stats)
    }
}
