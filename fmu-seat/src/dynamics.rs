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
//! The floor's velocity may jump where the master sets a new one: m_s keeps its own (friction is
//! bounded, it cannot pass an impulse), so the friction state is chosen afresh from the relative
//! velocity at the start of every step, and outputs use the state the current inputs imply.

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
    /// `Some((z, v))` when the motion is z + v tau (no acceleration): the smooth motion of the
    /// seat is then stepped exactly instead of integrated.
    fn linear(&self) -> Option<(f64, f64)> {
        None
    }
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
    fn linear(&self) -> Option<(f64, f64)> {
        Some((self.z, self.v))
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
    /// Exact steps of the smooth motion for the last few step lengths: a pure function of `p`
    /// (fixed for a seat's life) and the step length, so a restored state that rebuilds them
    /// continues with the same bits.
    #[serde(skip)]
    exact: ExactSteps,
}

/// Between events, without friction and off the end stops, the seat under a base moving as
/// z_c + v_c tau is linear and time-invariant in Y = [z_s, v_s, z_h, v_h, z_c, v_c] (z_c' = v_c,
/// v_c' = 0): Y(h) = exp(A h) Y(0). The first four rows of exp(A h) are this step; a few
/// products instead of the seven derivative evaluations of a Dormand-Prince step (and exact).
/// Keyed by the step length's bits, with no tolerance: a master stepping t_n = n h passes
/// t_n+1 - t_n, a few values within an ulp of t of h, which these slots hold.
#[derive(Debug, Clone, Default)]
struct ExactSteps {
    slots: [Option<(f64, [[f64; 6]; 4])>; 4],
    /// The slot a new step length replaces.
    next: usize,
}

/// A cache of what the parameters imply: seats that are equal may differ in what they computed.
impl PartialEq for ExactSteps {
    fn eq(&self, _: &Self) -> bool {
        true
    }
}

/// exp(m) by scaling and squaring of the Taylor series (|m| / 2^s <= 1/2, 20 terms: below the
/// rounding of f64).
fn expm6(m: &[[f64; 6]; 6]) -> [[f64; 6]; 6] {
    let norm = m.iter().map(|r| r.iter().map(|x| x.abs()).sum::<f64>()).fold(0.0, f64::max);
    let mut s = 0;
    while norm / f64::powi(2.0, s) > 0.5 {
        s += 1;
    }
    let scale = f64::powi(2.0, -s);
    let a = m.map(|r| r.map(|x| x * scale));
    let mul = |x: &[[f64; 6]; 6], y: &[[f64; 6]; 6]| {
        let mut z = [[0.0; 6]; 6];
        for i in 0..6 {
            for j in 0..6 {
                z[i][j] = (0..6).map(|k| x[i][k] * y[k][j]).sum();
            }
        }
        z
    };
    let mut e = [[0.0; 6]; 6];
    let mut term = [[0.0; 6]; 6];
    for i in 0..6 {
        e[i][i] = 1.0;
        term[i][i] = 1.0;
    }
    for k in 1..=20 {
        term = mul(&term, &a).map(|r| r.map(|x| x / k as f64));
        for i in 0..6 {
            for j in 0..6 {
                e[i][j] += term[i][j];
            }
        }
    }
    for _ in 0..s {
        e = mul(&e, &e);
    }
    e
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
        Seat { p, y: [z_c, v_c, z_c, v_c], friction: Friction::Slip(0), rtol: 1e-9, h_guess: 1e-3, exact: ExactSteps::default() }
    }

    /// Whether the motion is smooth and linear now: no friction (or cushion only) and, with a
    /// suspension, inside the end stops.
    fn smooth_linear(&self, y: &State, z_c: f64) -> bool {
        self.cushion_only() || (self.p.f_s == 0.0 && (y[0] - z_c).abs() - self.p.delta_s <= 0.0)
    }

    /// The first four rows of exp(A h), from the cache or computed (a few microseconds).
    fn exact_rows(&mut self, h: f64) -> &[[f64; 6]; 4] {
        let hit = self.exact.slots.iter().position(|s| s.as_ref().is_some_and(|(k, _)| k.to_bits() == h.to_bits()));
        let slot = match hit {
            Some(i) => i,
            None => {
                let i = self.exact.next;
                self.exact.next = (i + 1) % self.exact.slots.len();
                let e = expm6(&self.smooth_matrix().map(|r| r.map(|x| x * h)));
                self.exact.slots[i] = Some((h, [e[0], e[1], e[2], e[3]]));
                i
            }
        };
        &self.exact.slots[slot].as_ref().expect("filled above").1
    }

    /// A of the smooth motion in Y = [z_s, v_s, z_h, v_h, z_c, v_c].
    fn smooth_matrix(&self) -> [[f64; 6]; 6] {
        let p = &self.p;
        let mut a = [[0.0; 6]; 6];
        // z_s' = v_s, z_h' = v_h, z_c' = v_c.
        a[0][1] = 1.0;
        a[2][3] = 1.0;
        a[4][5] = 1.0;
        // m_h v_h' = -(k_h (z_h - z_s) + c_h (v_h - v_s)).
        a[3] = [p.k_h / p.m_h, p.c_h / p.m_h, -p.k_h / p.m_h, -p.c_h / p.m_h, 0.0, 0.0];
        if self.cushion_only() {
            // m_s moves with the floor: z_s' = v_c, v_s' = 0.
            a[0] = [0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
        } else {
            // m_s v_s' = F_h - k_s (z_s - z_c) - c_s (v_s - v_c).
            a[1] = [(-p.k_h - p.k_s) / p.m_s, (-p.c_h - p.c_s) / p.m_s, p.k_h / p.m_s, p.c_h / p.m_s, p.k_s / p.m_s, p.c_s / p.m_s];
        }
        a
    }

    fn cushion_only(&self) -> bool {
        self.p.configuration == Configuration::CushionOnly
    }

    /// F_stop(r): pushes back towards the middle only beyond the half travel.
    pub fn stop_force(&self, r: f64) -> f64 {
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

    /// The friction force on m_s (downwards when positive) in friction state `friction`.
    fn friction_force_in(&self, friction: Friction, y: &State, base: [f64; 3]) -> f64 {
        match friction {
            Friction::Stick => self.stick_demand(y, base),
            Friction::Slip(dir) => self.p.f_s * dir as f64,
        }
    }

    /// The friction force on m_s (downwards when positive) in the current friction state: in
    /// slip it opposes the relative velocity, so its power on the relative motion is >= 0.
    pub fn friction_force(&self, y: &State, base: [f64; 3]) -> f64 {
        self.friction_force_in(self.friction, y, base)
    }

    fn suspension_force_in(&self, friction: Friction, y: &State, base: [f64; 3]) -> f64 {
        if self.cushion_only() {
            return self.cushion_force(y) - self.p.m_s * base[2];
        }
        let r = y[0] - base[0];
        self.p.k_s * r + self.p.c_s * (y[1] - base[1]) + self.stop_force(r) + self.friction_force_in(friction, y, base)
    }

    /// F_s: the force of the suspension on m_s (downwards when positive) and on the floor
    /// (upwards), with the friction state this floor motion implies (see [`Seat::settled`]).
    pub fn suspension_force(&self, y: &State, base: [f64; 3]) -> f64 {
        self.suspension_force_in(self.settled(y, base), y, base)
    }

    fn derivative_in(&self, friction: Friction, y: &State, base: [f64; 3]) -> State {
        let f_h = self.cushion_force(y);
        let a_h = -f_h / self.p.m_h;
        if self.cushion_only() || friction == Friction::Stick {
            return [base[1], base[2], y[3], a_h];
        }
        let a_s = (f_h - self.suspension_force_in(friction, y, base)) / self.p.m_s;
        [y[1], a_s, y[3], a_h]
    }

    fn derivative(&self, y: &State, base: [f64; 3]) -> State {
        self.derivative_in(self.friction, y, base)
    }

    /// Accelerations [a_s, a_h] at the current state, on a floor moving as `base` now.
    pub fn accelerations(&self, base: [f64; 3]) -> [f64; 2] {
        let d = self.derivative_in(self.settled(&self.y, base), &self.y, base);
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

    /// The friction state that state `y` on a floor moving as `base` implies: slip against the
    /// relative velocity while there is one; at none, stick if the force needed to keep m_s on
    /// the floor is within f_s, else slip in the direction that force would move it.
    pub fn settled(&self, y: &State, base: [f64; 3]) -> Friction {
        if self.cushion_only() || self.p.f_s == 0.0 {
            return Friction::Slip(0);
        }
        let rel_v = y[1] - base[1];
        if rel_v != 0.0 {
            return Friction::Slip(rel_v.signum() as i8);
        }
        let demand = self.stick_demand(y, base);
        if demand.abs() <= self.p.f_s { Friction::Stick } else { Friction::Slip(demand.signum() as i8) }
    }

    /// Takes on the friction state the current state and floor motion imply.
    pub fn settle_friction(&mut self, base: [f64; 3]) {
        self.friction = self.settled(&self.y, base);
    }

    /// Advances by `h` under the base motion; event-located, error-controlled.
    pub fn advance(&mut self, h: f64, base: &impl BaseMotion) -> Result<StepStats, String> {
        self.advance_observed(h, base, |_, _, _| ())
    }

    /// [`Seat::advance`], calling `observe(tau, seat, base)` at the start (after the friction
    /// state is chosen), after every internal step and after every event's switch.
    pub fn advance_observed(&mut self, h: f64, base: &impl BaseMotion, mut observe: impl FnMut(f64, &Seat, [f64; 3])) -> Result<StepStats, String> {
        let mut stats = StepStats::default();
        let mut tau = 0.0;
        let start = base.at(0.0);
        if self.cushion_only() {
            // m_s rides the floor: it takes on the velocity the floor has now.
            self.y[1] = start[1];
        } else {
            // The floor's velocity may have changed at the communication point, and with it the
            // relative velocity's sign: friction opposes the relative motion there is now.
            self.settle_friction(start);
        }
        observe(0.0, self, start);
        if let Some((z, v)) = base.linear().filter(|&(z, _)| self.smooth_linear(&self.y, z)) {
            let y0 = [self.y[0], self.y[1], self.y[2], self.y[3], z, v];
            let rows = self.exact_rows(h);
            let y1: State = std::array::from_fn(|i| rows[i].iter().zip(&y0).map(|(a, b)| a * b).sum());
            // Off the stops at the end too (else the DP path below locates the contact).
            if y1.iter().all(|v| v.is_finite()) && self.smooth_linear(&y1, z + v * h) {
                self.y = y1;
                stats.steps = 1;
                tau = h;
                observe(tau, self, base.at(tau));
            }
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
            observe(tau, self, base.at(tau));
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
