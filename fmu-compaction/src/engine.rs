//! The drum-soil model (thesis section 2.3) as an exact piecewise-linear solver with located phase switches.
//!
//! Each phase is a linear ODE with constant coefficients once the vibrator frequency and the mount-force
//! input are held over a step, so the augmented state (incl. cos/sin of the vibrator phase and a constant 1)
//! is advanced exactly by x(t+h) = exp(A h) x(t). The fast soil pole (-(k_sp+k_se)/c_se, up to 4600 1/s)
//! is therefore integrated exactly: results do not depend on the step. Phase switches are roots of linear
//! functionals of the state; they are detected on a sub-grid of `samples_per_cycle` per vibrator cycle and
//! located by bracketed root finding on the exact solution to `event_tolerance` x period.
//!
//! Coordinates (positive up, relative to static equilibrium, Eq 2.25): y_d drum, y_f frame. Soil
//! compressions are positive when compressed: s = z_se (elastic), p (plastic, from the initial surface),
//! F = F_sTot (Eq 2.26, total soil force, compressive). Drum depth below the initial soil surface
//! u = delta_stat - y_d; in contact u = p + s.
//!
//! Phase rule (the thesis's conditions 'drum moving down' / 'up', section 2.3.1, are replaced by the
//! physically consistent plastic-flow rule, see DOCUMENTATION.md; `PhaseRule::DrumVelocity` keeps the
//! thesis's literal rule for comparison):
//! - Loading L: contact and plastic flow, p' = F'/k_sp >= 0. Ends when p' would turn negative (force peak) -> U.
//! - Unloading U: contact, plastic element locked (k_sp -> inf), F = k_se s + c_se s'. Ends when F reaches 0
//!   (lift-off) -> H, or when F starts to grow again (F' = 0 upward) -> L.
//! - Hop H: no contact, F = 0; the soil recovers elastically (c_se s' + k_se s = 0). Ends when the drum
//!   reaches the soil surface -> L.
//!
//! With this rule F, p, s, y, v are continuous at every switch and each switch variable crosses zero with
//! a nonzero rate, so there is no chattering.

use crate::params::{Params, PhaseRule, Soil, UnloadingLaw};
use crate::strip::{Rolling, Strip};
use nalgebra::{SMatrix, SVector};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

pub const N: usize = 11;
pub type Mat = SMatrix<f64, N, N>;
pub type Vecn = SVector<f64, N>;

// State indices.
pub const YD: usize = 0;
pub const VD: usize = 1;
pub const YF: usize = 2;
pub const VF: usize = 3;
pub const S: usize = 4;
pub const F: usize = 5;
pub const P: usize = 6;
pub const COS: usize = 7;
pub const SIN: usize = 8;
pub const ONE: usize = 9;
/// The mount-force input (coupled mode), a state with zero rate: the matrices do not depend on it, so
/// their exponentials are reused from step to step.
pub const MF: usize = 10;

/// Drum-soil interaction phase (integer output `phase`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Phase {
    Loading = 1,
    Unloading = 2,
    Hop = 3,
}

/// Stand-alone: the sprung frame m_1 - m_d sits on the mounts inside the model. Coupled: the mount force
/// comes from the ride FMU (dynamic part; the static frame weight (m_1 - m_d) g is added here).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Mode {
    StandAlone,
    Coupled,
}

/// What happened during one vibrator cycle (phase of the eccentric from 2 pi k to 2 pi (k+1)).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Cycle {
    /// Time at the end of the cycle, s.
    pub t_end: f64,
    /// max F_sTot, N.
    pub peak_force: f64,
    /// Number of lift-offs (U -> H).
    pub liftoffs: u32,
    /// Number of landings (H -> L).
    pub landings: u32,
    /// Number of phase switches in the cycle (2 in continuous contact, 3 with one lift-off).
    pub switches: u32,
    /// Lowest and highest drum elevation y_d in the cycle (located turning points), m.
    pub y_min: f64,
    pub y_max: f64,
    /// Soil force at the lowest and highest drum position of the cycle, N (for k_b).
    pub f_at_min: f64,
    pub f_at_max: f64,
    /// Time in contact, s.
    pub contact_time: f64,
    /// Plastic deformation added in this cycle, m.
    pub dp: f64,
    /// Max soil deflection, m: depth below the initial soil surface with the plastic set of the earlier
    /// impacts removed, u - (p_L - p_stat), p_L = plastic deformation when the current loading began.
    /// This is the thesis's deflection 'from the soil surface prior to compaction' (section 4.7) for a
    /// drum that meets fresh soil at every impact (the rolling drum of section 1.2.2).
    pub max_depth: f64,
    /// Section 5.3 measure of delta_plast: deflection (as max_depth) at the last end of unloading in the
    /// cycle, less F_sTot/k_se there (None if the cycle had no unloading), m.
    pub residual: Option<f64>,
}

impl Cycle {
    fn new() -> Self {
        Cycle { t_end: 0.0, peak_force: 0.0, liftoffs: 0, landings: 0, switches: 0, y_min: f64::INFINITY, y_max: f64::NEG_INFINITY, f_at_min: 0.0, f_at_max: 0.0, contact_time: 0.0, dp: 0.0, max_depth: f64::NEG_INFINITY, residual: None }
    }
}

const MAX_CYCLES: usize = 64;
/// Zero-length switch sequences longer than this mean an inconsistent phase rule: refuse rather than hang.
const MAX_ZERO_SWITCHES: u32 = 8;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
enum EvKind {
    /// Phase switch to the given phase when g < 0.
    Switch(Phase),
    /// Drum turning point (v_d = 0), either direction: depth extreme.
    Turn,
}

/// The model state and its solver. Plain data: Clone/Serialize give FMU state handling.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Engine {
    pub params: Params,
    pub mode: Mode,
    pub t: f64,
    pub x: Vecn,
    pub phase: Phase,
    /// Vibrator phase phi, rad, in [0, 2 pi); phi' = 2 pi f_v.
    pub phi: f64,
    /// Frequency and mount force of the current step.
    pub f_v: f64,
    pub mount_force: f64,
    /// Cycle being recorded, and finished cycles (most recent last).
    current: Cycle,
    p_cycle_start: f64,
    /// Plastic deformation at the start of the current (or last) loading phase, m.
    p_load_start: f64,
    /// Ground-following reference elevation (positive up), m, and its rate, m/s: a continuous piecewise-
    /// linear line that, at the end of each cycle, is aimed at where the centre of the drum's oscillation
    /// range will be one cycle later if it keeps sinking at the plastic rate of that cycle. Outputs
    /// relative to it keep a coupled vehicle model from sinking with the stationary 1-D soil (fmu.rs).
    pub ground: f64,
    pub ground_rate: f64,
    /// Depth of the initial static equilibrium below the initial soil surface: the datum of y_d, m.
    pub datum: f64,
    /// Rolling drum: the soil strip (None: the stationary soil column of the thesis), the travel speed held
    /// over the step (m/s, signed), the contact-patch half-length a (m), the plastic set D of the soil
    /// entering the patch (m, held over a cycle), and the patch soil that the next loading takes on.
    pub strip: Option<Strip>,
    pub speed: f64,
    /// Drum acceleration sampled at `samples_per_cycle` fixed vibrator phases over the last two cycles
    /// (the compaction-meter values, crate::ccc), and the values of the last completed cycle.
    pub acc_samples: Vec<f64>,
    pub ccc: crate::ccc::Ccc,
    /// Soil force at the same phases over the last [`crate::regime::WINDOW`] cycles (rolling drum only),
    /// and the regime after the last completed cycle.
    force_samples: Vec<f64>,
    pub regime: crate::regime::Regime,
    /// Grid points sampled in the current cycle.
    sampled: usize,
    /// Rolling: passes begun (a pass ends when the travel direction reverses).
    pub pass: u32,
    /// Sign of the last nonzero travel speed (0 before the first).
    pub direction: f64,
    pub half_patch: f64,
    pub entering: f64,
    next_soil: Option<Soil>,
    cycle_start_t: f64,
    pub cycles: Vec<Cycle>,
    pub n_cycles: u64,
    /// Number of located phase switches (diagnostics).
    pub n_switches: u64,
    /// Matrices and exponentials reused while nothing they depend on changes (`version` counts the
    /// changes); not part of the state: an instance restored without them recomputes the same numbers.
    #[serde(skip)]
    cache: MatCache,
    #[serde(skip)]
    version: u64,
    /// When Some, every switch is appended (tests and diagnostics).
    pub log: Option<Vec<Switch>>,
}

#[derive(Debug, Clone, Default)]
struct MatCache {
    version: u64,
    entries: [Option<Box<CacheEntry>>; 3],
}

#[derive(Debug, Clone)]
struct CacheEntry {
    a: Mat,
    h_s: f64,
    phi_hs: Mat,
    /// Other sub-step lengths met lately and their propagators, most recent first (a constant
    /// communication step cut by the phase grid repeats a few lengths).
    last: Vec<(f64, Mat)>,
    events: Vec<(EvKind, Vecn, f64)>,
}

/// A located phase switch.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Switch {
    pub t: f64,
    pub from: Phase,
    pub to: Phase,
    /// F_sTot just before and just after the switch, N.
    pub f_before: f64,
    pub f_after: f64,
    pub v_d: f64,
}

impl Engine {
    /// Static equilibrium (Eq 2.25): drum at delta_stat below the initial surface, soil force m_1 g,
    /// elastic part m_1 g / k_se, plastic part m_1 g / k_sp; frame on mounts compressed by its weight.
    /// The statically loaded soil starts in unloading (plastic element locked).
    pub fn new(params: Params, mode: Mode, f_v: f64, t0: f64) -> Result<Engine, String> {
        params.validate().map_err(|e| e.to_string())?;
        check_fv(f_v)?;
        let w = params.machine.m_1 * params.machine.g;
        let mut x = Vecn::zeros();
        x[S] = w / params.soil.k_se;
        x[F] = w;
        x[P] = w / params.soil.k_sp;
        x[COS] = 1.0;
        x[ONE] = 1.0;
        Ok(Engine {
            params,
            mode,
            t: t0,
            x,
            phase: Phase::Unloading,
            phi: 0.0,
            f_v,
            mount_force: 0.0,
            current: Cycle::new(),
            p_cycle_start: x[P],
            p_load_start: x[P],
            ground: 0.0,
            ground_rate: 0.0,
            datum: params.delta_stat(),
            strip: None,
            speed: 0.0,
            pass: 0,
            direction: 0.0,
            acc_samples: Vec::new(),
            ccc: crate::ccc::Ccc::default(),
            force_samples: Vec::new(),
            regime: crate::regime::Regime::Unknown,
            sampled: 0,
            half_patch: 0.0,
            entering: 0.0,
            next_soil: None,
            cycle_start_t: t0,
            cycles: Vec::new(),
            n_cycles: 0,
            n_switches: 0,
            cache: MatCache::default(),
            version: 1,
            log: None,
        })
    }

    /// A rolling drum at `speed` on a strip whose untouched soil is `params.soil` (so it must lie on the
    /// compaction path: `kappa0` is its strain there). The rolling drum uses the continuous unloading law:
    /// the plastic set a cell receives stays in it.
    pub fn rolling(mut self, geo: Rolling, kappa0: f64, speed: f64) -> Result<Engine, String> {
        geo.validate().map_err(|e| e.to_string())?;
        check_speed(speed)?;
        self.params.unloading = UnloadingLaw::Continuous;
        self.params.rule = PhaseRule::PlasticFlow;
        let strip = Strip::new(geo, 0.0, kappa0);
        self.speed = 0.0;
        self.set_speed(speed)?;
        self.strip = Some(strip);
        self.update_patch();
        Ok(self)
    }

    /// Rolling: a = sqrt(2 R delta_stat) for the soil in effect, and D for the next cycle's travel.
    fn update_patch(&mut self) {
        self.version += 1;
        if let Some(st) = &self.strip {
            self.half_patch = (2.0 * st.geo.radius * self.params.delta_stat()).sqrt();
            self.entering = st.entering(self.half_patch, self.speed / self.f_v);
        }
    }

    /// Patch renewal rate r = |v| / (2 a), 1/s (0 for the stationary soil).
    pub fn renewal(&self) -> f64 {
        if self.strip.is_some() { self.speed.abs() / (2.0 * self.half_patch) } else { 0.0 }
    }

    fn omega(&self) -> f64 {
        2.0 * PI * self.f_v
    }

    /// p_stat = m_1 g / k_sp: the plastic share of the static deflection.
    pub fn p_stat(&self) -> f64 {
        self.params.machine.m_1 * self.params.machine.g / self.params.soil.k_sp
    }

    /// System matrix of `phase` for the current frequency and mount-force input.
    pub fn matrix(&self, phase: Phase) -> Mat {
        let m = &self.params.machine;
        let so = &self.params.soil;
        let w = self.omega();
        let fc = m.eccentric_moment * w * w; // F_cent, Eq 2.24
        let mf = m.m_1 - m.m_d;
        let mut a = Mat::zeros();
        // Drum: m_d v' = -m_d g + F_mount + F_sTot - F_cent sin(phi)  (thesis F(t) acts downward, Eq 2.20)
        a[(YD, VD)] = 1.0;
        let mut drum = [0.0; N];
        drum[ONE] = -m.m_d * m.g - mf * m.g;
        match self.mode {
            Mode::StandAlone => {
                drum[YF] += m.k_d;
                drum[YD] -= m.k_d;
                drum[VF] += m.c_d;
                drum[VD] -= m.c_d;
                // Frame: (m_1 - m_d) y_f'' = -k_d (y_f - y_d) - c_d (v_f - v_d); its weight is carried statically.
                a[(YF, VF)] = 1.0;
                if mf > 0.0 {
                    a[(VF, YF)] = -m.k_d / mf;
                    a[(VF, YD)] = m.k_d / mf;
                    a[(VF, VF)] = -m.c_d / mf;
                    a[(VF, VD)] = m.c_d / mf;
                }
            }
            Mode::Coupled => {
                drum[MF] += 1.0;
            }
        }
        if phase != Phase::Hop {
            drum[F] = 1.0;
        }
        drum[SIN] = -fc;
        for j in 0..N {
            a[(VD, j)] = drum[j] / m.m_d;
        }
        // Rolling: fresh soil of plastic set D renews the patch at the rate r, P' gains -r (P - D); the plastic
        // element flows by p_flow' = P' + r (P - D) (0 for the stationary soil).
        let (r, d) = (self.renewal(), self.entering);
        match phase {
            Phase::Loading => {
                // s' = (F - k_se s)/c_se ; P' = -v_d - s' ; F' = k_sp p_flow'   (Eqs 2.21-2.23 in rate form)
                a[(S, F)] = 1.0 / so.c_se;
                a[(S, S)] = -so.k_se / so.c_se;
                a[(P, VD)] = -1.0;
                a[(P, F)] = -1.0 / so.c_se;
                a[(P, S)] = so.k_se / so.c_se;
                for j in 0..N {
                    a[(F, j)] = so.k_sp * a[(P, j)];
                }
                a[(F, P)] += so.k_sp * r;
                a[(F, ONE)] -= so.k_sp * r * d;
            }
            Phase::Unloading => {
                // plastic element locked: P' = -r (P - D); s' = -v_d - P'; F = k_se s + c_se s'
                // => F' = k_se s' + c_se (-v_d' + r P')
                a[(P, P)] = -r;
                a[(P, ONE)] = r * d;
                a[(S, VD)] = -1.0;
                a[(S, P)] = r;
                a[(S, ONE)] = -r * d;
                for j in 0..N {
                    a[(F, j)] = so.k_se * a[(S, j)] - so.c_se * a[(VD, j)] + so.c_se * r * a[(P, j)];
                }
            }
            Phase::Hop => {
                // Free elastic recovery of the soil: c_se s' + k_se s = 0; F = 0.
                a[(S, S)] = -so.k_se / so.c_se;
                a[(P, P)] = -r;
                a[(P, ONE)] = r * d;
            }
        }
        // Vibrator: (cos phi)' = -w sin phi, (sin phi)' = w cos phi.
        a[(COS, SIN)] = -w;
        a[(SIN, COS)] = w;
        a
    }

    /// Event functionals of `phase`: (kind, row, noise floor); a switch fires when row . x < -floor.
    /// The floors are 1e-9 of the function's natural scale (static load m_1 g, its rate m_1 g w, the
    /// static deflections): far below any real crossing, above the rounding of the 60 kN static balance,
    /// which otherwise makes a drum at rest flip between loading and unloading on noise.
    fn events(&self, phase: Phase, a: &Mat) -> Vec<(EvKind, SVector<f64, N>, f64)> {
        let so = &self.params.soil;
        let wgt = self.params.machine.m_1 * self.params.machine.g;
        let rate = wgt * self.omega();
        let mut ev = Vec::with_capacity(3);
        let mut f = Vecn::zeros();
        f[F] = 1.0;
        let mut vd = Vecn::zeros();
        vd[VD] = 1.0;
        let v_floor = 1e-9 * rate / self.params.soil.k_star();
        match (phase, self.params.rule) {
            (Phase::Loading, PhaseRule::PlasticFlow) => {
                // p_flow' = F'/k_sp >= 0
                ev.push((EvKind::Switch(Phase::Unloading), a.row(F).transpose() / so.k_sp, 1e-9 * rate / so.k_sp));
            }
            (Phase::Unloading, PhaseRule::PlasticFlow) => {
                ev.push((EvKind::Switch(Phase::Hop), f, 1e-9 * wgt));
                // -F' >= 0 while unloading
                ev.push((EvKind::Switch(Phase::Loading), -a.row(F).transpose(), 1e-9 * rate));
            }
            (Phase::Loading, PhaseRule::DrumVelocity) => {
                // drum moving down: -v_d >= 0; F may fall to 0 as p recovers
                ev.push((EvKind::Switch(Phase::Unloading), -vd, v_floor));
                ev.push((EvKind::Switch(Phase::Hop), f, 1e-9 * wgt));
            }
            (Phase::Unloading, PhaseRule::DrumVelocity) => {
                ev.push((EvKind::Switch(Phase::Hop), f, 1e-9 * wgt));
                ev.push((EvKind::Switch(Phase::Loading), vd, v_floor));
            }
            (Phase::Hop, _) => {
                // gap = y_d - (delta_stat - p - s) >= 0
                let mut g = Vecn::zeros();
                g[YD] = 1.0;
                g[P] = 1.0;
                g[S] = 1.0;
                g[ONE] = -self.datum;
                ev.push((EvKind::Switch(Phase::Loading), g, 1e-9 * self.datum));
            }
        }
        let mut v = Vecn::zeros();
        v[VD] = 1.0;
        ev.push((EvKind::Turn, v, 0.0));
        ev
    }

    /// Sets the inputs held over the next step.
    pub fn set_inputs(&mut self, f_v: f64, mount_force: f64) -> Result<(), String> {
        check_fv(f_v)?;
        if !mount_force.is_finite() || mount_force.abs() > 1.0e8 {
            return Err(format!("mount.force = {mount_force} N is outside the allowed range [-1e8, 1e8] N"));
        }
        if f_v != self.f_v {
            self.version += 1;
        }
        self.f_v = f_v;
        self.mount_force = mount_force;
        self.x[MF] = if self.mode == Mode::Coupled { mount_force } else { 0.0 };
        Ok(())
    }

    /// Rolling: the travel speed held over the next step, m/s (signed: forward positive).
    pub fn set_speed(&mut self, speed: f64) -> Result<(), String> {
        check_speed(speed)?;
        if speed != 0.0 && speed.signum() != self.direction {
            self.pass += 1;
            self.direction = speed.signum();
        }
        if speed != self.speed {
            self.version += 1;
        }
        self.speed = speed;
        Ok(())
    }

    /// Drum acceleration, m/s^2 (from the current phase's equation, so it includes the soil force).
    pub fn accel(&self) -> f64 {
        self.accel_with(&self.matrix(self.phase))
    }

    fn accel_with(&self, a: &Mat) -> f64 {
        (a.row(VD) * self.x)[0]
    }

    /// Force the drum mounts exert on the drum, N, positive up, total (incl. the static frame weight).
    pub fn mount_force_total(&self) -> f64 {
        let m = &self.params.machine;
        let stat = -(m.m_1 - m.m_d) * m.g;
        match self.mode {
            Mode::StandAlone => stat + m.k_d * (self.x[YF] - self.x[YD]) + m.c_d * (self.x[VF] - self.x[VD]),
            Mode::Coupled => stat + self.mount_force,
        }
    }

    /// Drum depth below the initial soil surface, m.
    pub fn depth(&self) -> f64 {
        self.datum - self.x[YD]
    }

    /// Soil deflection with the plastic set of earlier impacts removed (see [`Cycle::max_depth`]), m.
    /// With the anchored law (Eq 2.39) nothing accumulates: the deflection is the depth itself.
    pub fn deflection_of(&self, x: &Vecn) -> f64 {
        let set = match self.params.unloading {
            UnloadingLaw::Continuous => self.p_load_start - self.p_stat(),
            UnloadingLaw::Anchored => 0.0,
        };
        self.datum - x[YD] - set
    }

    pub fn deflection(&self) -> f64 {
        self.deflection_of(&self.x)
    }

    fn record_point(&mut self, x: &Vecn) {
        let d = self.deflection_of(x);
        if d > self.current.max_depth {
            self.current.max_depth = d;
        }
        if x[F] > self.current.peak_force {
            self.current.peak_force = x[F];
        }
        if x[YD] < self.current.y_min {
            self.current.y_min = x[YD];
            self.current.f_at_min = x[F];
        }
        if x[YD] > self.current.y_max {
            self.current.y_max = x[YD];
            self.current.f_at_max = x[F];
        }
    }

    /// Advances by `h` with the inputs held. Errors name the cause; after an error inside the step the
    /// state is where it occurred (the FMU then reports fmi2Error: the instance cannot continue).
    pub fn advance(&mut self, h: f64) -> Result<(), String> {
        if !(h.is_finite() && h > 0.0) {
            return Err(format!("step size {h} s must be a positive finite number"));
        }
        self.advance_inner(h)
    }

    /// As [`Engine::advance`] but leaves the state where an error occurred (diagnostics).
    #[doc(hidden)]
    pub fn advance_debug(&mut self, h: f64) -> Result<(), String> {
        self.advance_inner(h)
    }

    fn advance_inner(&mut self, h: f64) -> Result<(), String> {
        let t_end = self.t + h;
        let w = self.omega();
        let period = 1.0 / self.f_v;
        let h_s = period / self.params.numerics.samples_per_cycle;
        let tol = self.params.numerics.event_tolerance * period;
        let mut zero_switches = 0u32;
        while t_end - self.t > 1e-12 * period {
            // Vibrator states from the integrated phase (no drift).
            self.x[COS] = self.phi.cos();
            self.x[SIN] = self.phi.sin();
            self.x[ONE] = 1.0;
            self.x[MF] = if self.mode == Mode::Coupled { self.mount_force } else { 0.0 };
            // Sub-steps end on a fixed grid of vibrator phases, where the drum acceleration is sampled for
            // the compaction-meter values: independent of the communication step. The grid points are
            // counted, so a step or an event that ends a rounding error short of one cannot skip it.
            let next_phi = (self.sampled + 1) as f64 * 2.0 * PI / crate::ccc::SAMPLES as f64;
            let to_boundary = (next_phi - self.phi) / w;
            if to_boundary <= 1e-12 * period {
                self.phi = next_phi;
                self.sample();
                continue;
            }
            let mut dt = h_s.min(t_end - self.t);
            let mut at_boundary = false;
            if to_boundary <= dt * (1.0 + 1e-12) {
                dt = to_boundary;
                at_boundary = true;
            }
            if self.cache.version != self.version {
                self.cache = MatCache { version: self.version, entries: Default::default() };
            }
            let k = self.phase as usize - 1;
            if self.cache.entries[k].as_ref().is_none_or(|e| e.h_s != h_s) {
                let a = self.matrix(self.phase);
                let events = self.events(self.phase, &a);
                self.cache.entries[k] = Some(Box::new(CacheEntry { a, h_s, phi_hs: (a * h_s).exp(), last: Vec::with_capacity(4), events }));
            }
            // The entry leaves the cache for the sub-step (a pointer move) and goes back at its end.
            let mut ent = self.cache.entries[k].take().expect("filled above");
            let phi_dt = if (dt - h_s).abs() <= 1e-15 * h_s {
                ent.phi_hs
            } else if let Some(i) = ent.last.iter().position(|(l, _)| *l == dt) {
                let hit = ent.last.remove(i);
                ent.last.insert(0, hit);
                hit.1
            } else {
                let m = (ent.a * dt).exp();
                ent.last.truncate(3);
                ent.last.insert(0, (dt, m));
                m
            };
            let (a, phi_hs) = (&ent.a, &ent.phi_hs);
            let prop = |tau: f64| -> Mat { if (tau - h_s).abs() <= 1e-15 * h_s { *phi_hs } else { (a * tau).exp() } };
            let events = &ent.events;
            let x0 = self.x;
            let x1 = phi_dt * x0;
            // Earliest switch in (0, dt].
            let mut first: Option<(f64, Phase)> = None;
            for (kind, c, floor) in events.iter() {
                if let EvKind::Switch(to) = kind {
                    let g = |tau: f64| (c.transpose() * (prop(tau) * x0))[0];
                    let g1 = c.dot(&x1);
                    if g1 >= -floor {
                        continue;
                    }
                    let g0 = c.dot(&x0);
                    // Tangential entry (g0 ~ 0 right after a switch): bracket from a probe just inside.
                    let (lo, glo) = if g0 > 0.0 {
                        (0.0, g0)
                    } else {
                        let tp = (1e-4 * dt).max(tol * 1e-3).min(dt * 0.5);
                        let gp = g(tp);
                        if gp > 0.0 { (tp, gp) } else { (0.0, f64::NAN) }
                    };
                    let tau = if glo.is_nan() { 0.0 } else { locate(&g, lo, glo, dt, g1, tol) };
                    if first.is_none_or(|(tf, _)| tau < tf) {
                        first = Some((tau, *to));
                    }
                }
            }
            let (tau, next) = match first {
                Some((tau, to)) => (tau, Some(to)),
                None => (dt, None),
            };
            // Turning points of the drum in (0, tau]: exact depth extremes.
            let xt = if next.is_some() { prop(tau) * x0 } else { x1 };
            if tau > 0.0 && x0[VD] * xt[VD] < 0.0 {
                let c = events.iter().find(|(k, _, _)| *k == EvKind::Turn).unwrap().1;
                let sgn = x0[VD].signum();
                let g = |s: f64| sgn * (c.transpose() * (prop(s) * x0))[0];
                let tt = locate(&g, 0.0, sgn * x0[VD], tau, sgn * xt[VD], tol);
                let xe = prop(tt) * x0;
                self.record_point(&xe);
            }
            self.cache.entries[k] = Some(ent);
            // Accept the sub-step up to tau.
            if self.phase != Phase::Hop {
                self.current.contact_time += tau;
            }
            self.x = xt;
            self.t += tau;
            self.ground += self.ground_rate * tau;
            if let Some(st) = self.strip.as_mut() {
                st.x += self.speed * tau;
            }
            self.phi += w * tau;
            self.record_point(&xt);
            if let Some(to) = next {
                zero_switches = if tau == 0.0 { zero_switches + 1 } else { 0 };
                if zero_switches > MAX_ZERO_SWITCHES {
                    return Err(format!(
                        "phase switching does not settle at t = {} s (phase {:?}); the soil parameters give an inconsistent state",
                        self.t, self.phase
                    ));
                }
                self.switch(to);
                // A switch may move F (the anchored law jumps at loading-to-unloading): record the new value.
                let x = self.x;
                self.record_point(&x);
            } else if at_boundary {
                self.phi = next_phi;
                self.sample();
            }
        }
        Ok(())
    }

    /// Samples the grid point the phase is at; the last one (2 pi) ends the cycle.
    fn sample(&mut self) {
        let a = self.accel_with(&self.matrix(self.phase));
        self.acc_samples.push(a);
        if self.strip.is_some() {
            self.force_samples.push(self.x[F]);
        }
        self.sampled += 1;
        if self.sampled == crate::ccc::SAMPLES {
            self.sampled = 0;
            self.phi = 0.0;
            self.close_cycle();
        }
    }

    /// Applies a phase switch, projecting the state onto the new phase's constraint.
    fn switch(&mut self, to_requested: Phase) {
        // Velocity rule: a landing while the drum still moves up (the recovering soil catches it) is an
        // unloading contact, not a loading one.
        let to = if self.params.rule == PhaseRule::DrumVelocity && self.phase == Phase::Hop && self.x[VD] > 0.0 {
            Phase::Unloading
        } else {
            to_requested
        };
        let so = self.params.soil;
        let from = self.phase;
        let f_before = self.x[F];
        if from == Phase::Unloading && to != Phase::Unloading {
            // End of an unloading: the section 5.3 residual-depth measure.
            self.current.residual = Some(self.deflection_of(&self.x) - self.x[F] / so.k_se);
        }
        let anchored = self.params.unloading == UnloadingLaw::Anchored;
        match to {
            Phase::Unloading => {
                if from == Phase::Hop {
                    self.x[P] = self.datum - self.x[YD] - self.x[S];
                    self.current.landings += 1;
                }
                if anchored && from == Phase::Loading {
                    // Eq 2.39: the elastic spring from the static equilibrium, p back at its static share.
                    self.x[P] = self.p_stat();
                    self.x[S] = self.depth() - self.x[P];
                }
                // F = k_se s + c_se s' with s' = -v_d + r (P - D) (continuous: at p_flow' = 0 this equals the
                // loading force)
                self.x[F] = so.k_se * self.x[S] - so.c_se * self.x[VD] + so.c_se * self.renewal() * (self.x[P] - self.entering);
                if from == Phase::Loading
                    && let Some(st) = self.strip.as_mut()
                {
                    // End of the plastic flow: the cells under the patch keep the drum's plastic surface.
                    st.press(self.half_patch, self.x[P], self.regime as u8);
                }
            }
            Phase::Hop => {
                self.x[F] = 0.0;
                self.current.liftoffs += 1;
            }
            Phase::Loading => {
                if from == Phase::Hop {
                    // Landing: the soil surface is where the drum is (removes the located-root offset).
                    self.x[F] = 0.0;
                    self.x[P] = self.datum - self.x[YD] - self.x[S];
                    self.current.landings += 1;
                }
                if anchored {
                    // Eq 2.32 carries z_d, z_d', z_d'' (so F) on continuously; Eq 2.21 anchors the plastic
                    // spring at the initial surface: F_sTot = k_sp p, the rest of the depth is elastic.
                    self.x[P] = self.x[F] / so.k_sp;
                    self.x[S] = self.depth() - self.x[P];
                }
                self.p_load_start = self.x[P];
                if let Some(soil) = self.next_soil.take() {
                    // In loading F, s and P are independent states: the soil of the patch changes without a jump.
                    self.params.soil = soil;
                    self.update_patch();
                }
            }
        }
        self.phase = to;
        self.n_switches += 1;
        self.current.switches += 1;
        if let Some(log) = self.log.as_mut() {
            log.push(Switch { t: self.t, from, to, f_before, f_after: self.x[F], v_d: self.x[VD] });
        }
    }

    fn close_cycle(&mut self) {
        let mut c = self.current;
        c.t_end = self.t;
        c.dp = self.x[P] - self.p_cycle_start;
        let dur = self.t - self.cycle_start_t;
        if dur > 0.0 && c.y_max >= c.y_min {
            // Centre of this cycle's range (at mid-cycle), carried 1.5 cycles on at the sinking rate.
            let target = 0.5 * (c.y_min + c.y_max) - c.dp / dur * 1.5 * dur;
            self.ground_rate = (target - self.ground) / dur;
        }
        self.cycle_start_t = self.t;
        let spc = crate::ccc::SAMPLES;
        if self.acc_samples.len() > 2 * spc {
            self.acc_samples.drain(..self.acc_samples.len() - 2 * spc);
        }
        self.ccc = crate::ccc::Ccc::of(&self.acc_samples, spc, &c, self.cycles.last());
        if self.cycles.len() == MAX_CYCLES {
            self.cycles.remove(0);
        }
        self.cycles.push(c);
        self.n_cycles += 1;
        // The rolling drum's patch soil changes from cycle to cycle: its regime also weighs the f_v/2 line.
        let keep = crate::regime::WINDOW * spc;
        if self.force_samples.len() > keep {
            self.force_samples.drain(..self.force_samples.len() - keep);
        }
        let sub = self.strip.is_some().then(|| crate::regime::subharmonic(&self.force_samples, spc));
        self.regime = crate::regime::classify(&self.cycles, self.params.f_cent(self.f_v), 1.0 / self.f_v, sub);
        self.p_cycle_start = self.x[P];
        self.current = Cycle::new();
        if let Some(st) = self.strip.as_mut() {
            st.keep_window();
            let patch = st.patch(self.half_patch);
            self.next_soil = Some(st.geo.path.soil(patch.kappa, self.params.soil.c_se));
            self.entering = st.entering(self.half_patch, self.speed / self.f_v);
            self.version += 1;
        }
        let x = self.x;
        self.record_point(&x);
    }
}

fn check_speed(v: f64) -> Result<(), String> {
    if !(v.is_finite() && v.abs() <= 5.0) {
        return Err(format!("travel.speed = {v} m/s is outside the allowed range [-5, 5] m/s"));
    }
    Ok(())
}

fn check_fv(f_v: f64) -> Result<(), String> {
    if !(f_v.is_finite() && (1.0..=200.0).contains(&f_v)) {
        return Err(format!("vibrator.frequency = {f_v} Hz is outside the allowed range [1, 200] Hz"));
    }
    Ok(())
}

/// Root of g on [lo, hi] with g(lo) > 0 > g(hi) (Illinois regula falsi); returns a point on the
/// violating side within `tol` of the root.
fn locate(g: &dyn Fn(f64) -> f64, mut lo: f64, mut glo: f64, mut hi: f64, mut ghi: f64, tol: f64) -> f64 {
    let mut side = 0i32;
    for _ in 0..200 {
        if hi - lo <= tol {
            break;
        }
        let mut t = (lo * ghi - hi * glo) / (ghi - glo);
        if !(t > lo && t < hi) {
            t = 0.5 * (lo + hi);
        }
        // Keep the bracket shrinking geometrically even when regula falsi stalls.
        let gt = g(t);
        if gt >= 0.0 {
            lo = t;
            glo = gt;
            if side == 1 {
                ghi *= 0.5;
            }
            side = 1;
        } else {
            hi = t;
            ghi = gt;
            if side == -1 {
                glo *= 0.5;
            }
            side = -1;
        }
    }
    hi
}
