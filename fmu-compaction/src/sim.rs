//! In-process simulations for tests, RESULTS.md and the section 5.3 studies.

use crate::engine::{Engine, Mode};
use crate::params::Params;
use crate::regime::{Regime, WINDOW, subharmonic};
use serde::{Deserialize, Serialize};

/// How long to run and what to keep.
#[derive(Debug, Clone, Copy)]
pub struct SimOptions {
    /// Simulated time, s. Transients decay with the frame mode on the mounts (about 5 Hz, zeta 0.12,
    /// time constant 0.26 s), so 3 s leaves < 1e-4 of them.
    pub duration: f64,
    /// Communication steps per vibrator cycle (the step the engine is advanced by, and the sampling of
    /// the trace and spectra). Results do not depend on it (tests/numerics.rs).
    pub steps_per_cycle: usize,
    /// Cycles at the end over which the summary is taken (even, for the f_v/2 component).
    pub window: usize,
    pub record: bool,
}

impl Default for SimOptions {
    fn default() -> Self {
        SimOptions { duration: 3.0, steps_per_cycle: 32, window: 16, record: false }
    }
}

/// Sampled history (only with `record`).
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Trace {
    pub t: Vec<f64>,
    /// Drum depth below the initial soil surface, m.
    pub depth: Vec<f64>,
    /// F_sTot, N.
    pub force: Vec<f64>,
    pub phase: Vec<i32>,
}

/// Steady-state figures over the last `window` cycles.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Summary {
    pub regime: Regime,
    pub f_cent: f64,
    pub delta_stat: f64,
    /// max F_sTot, N.
    pub peak_force: f64,
    /// Peak force of the smaller of alternating cycles (double jump), N.
    pub peak_force_min: f64,
    /// max depth below the (cycle's) soil surface, m (see `Cycle::max_depth`).
    pub max_depth: f64,
    /// Plastic deformation per cycle: mean, min, max over the window, m.
    pub plastic_per_cycle: f64,
    pub plastic_min: f64,
    pub plastic_max: f64,
    /// Section 5.3 delta_plast measure (deflection at end of unloading less F_sTot/k_se): min and max
    /// over the cycles that contain an end of unloading (NaN if none), m.
    pub residual_min: f64,
    pub residual_max: f64,
    pub contact_fraction: f64,
    pub liftoffs_per_cycle: f64,
    /// |F(f_v/2)| / |F(f_v)| of the force over the window (0 without a sub-harmonic).
    pub subharmonic_force: f64,
    /// Same for the drum displacement.
    pub subharmonic_depth: f64,
    pub trace: Option<Trace>,
}

/// Runs the stand-alone (1-D compactor) model at constant frequency from static equilibrium.
pub fn simulate_standalone(params: &Params, f_v: f64, opts: SimOptions) -> Result<Summary, String> {
    simulate(params, Mode::StandAlone, f_v, opts)
}

pub fn simulate(params: &Params, mode: Mode, f_v: f64, opts: SimOptions) -> Result<Summary, String> {
    summarise(Engine::new(*params, mode, f_v, 0.0)?, f_v, opts)
}

/// The stand-alone machine of `params` as a rolling drum (`soil.model = 1`) on one pass at `speed` over
/// untouched soil of plasticity `params.soil.eps()`, which must lie on the compaction path of `geo`
/// (continuous unloading law: `Engine::rolling`).
pub fn simulate_rolling(params: &Params, geo: crate::strip::Rolling, speed: f64, f_v: f64, opts: SimOptions) -> Result<Summary, String> {
    let kappa0 = geo.path.kappa_of_eps(params.soil.eps(), params.soil.c_se).map_err(|e| e.to_string())?;
    let mut p = *params;
    p.soil = geo.path.soil(kappa0, p.soil.c_se);
    summarise(Engine::new(p, Mode::StandAlone, f_v, 0.0)?.rolling(geo, kappa0, speed)?, f_v, opts)
}

fn summarise(mut e: Engine, f_v: f64, opts: SimOptions) -> Result<Summary, String> {
    if opts.window < WINDOW || !opts.window.is_multiple_of(2) {
        return Err(format!("window = {} cycles must be even and >= {WINDOW}", opts.window));
    }
    let params = e.params;
    let period = 1.0 / f_v;
    // Sample the last window on an exact grid of 32 points per cycle for the spectra.
    let n_total = (opts.duration * f_v).ceil() as u64;
    if n_total < opts.window as u64 + 8 {
        return Err(format!("duration = {} s is too short for a {}-cycle window", opts.duration, opts.window));
    }
    let spc = opts.steps_per_cycle.max(4);
    let mut force = Vec::new();
    let mut depth = Vec::new();
    let mut trace = Trace::default();
    let h = period / spc as f64;
    let steps = n_total as usize * spc;
    let first_window = (n_total as usize - opts.window) * spc;
    for i in 0..steps {
        e.advance(h)?;
        if i + 1 > first_window {
            force.push(e.x[crate::engine::F]);
            depth.push(e.depth());
        }
        if opts.record {
            trace.t.push(e.t);
            trace.depth.push(e.depth());
            trace.force.push(e.x[crate::engine::F]);
            trace.phase.push(e.phase as i32);
        }
    }
    let f_cent = params.f_cent(f_v);
    let w = &e.cycles[e.cycles.len() - opts.window..];
    let n = w.len() as f64;
    let fold = |f: fn(&crate::engine::Cycle) -> f64, init: f64, op: fn(f64, f64) -> f64| w.iter().map(f).fold(init, op);
    Ok(Summary {
        regime: e.regime,
        f_cent,
        delta_stat: params.delta_stat(),
        peak_force: fold(|c| c.peak_force, f64::NEG_INFINITY, f64::max),
        peak_force_min: fold(|c| c.peak_force, f64::INFINITY, f64::min),
        max_depth: fold(|c| c.max_depth, f64::NEG_INFINITY, f64::max),
        plastic_per_cycle: w.iter().map(|c| c.dp).sum::<f64>() / n,
        plastic_min: fold(|c| c.dp, f64::INFINITY, f64::min),
        plastic_max: fold(|c| c.dp, f64::NEG_INFINITY, f64::max),
        residual_min: w.iter().filter_map(|c| c.residual).fold(f64::NAN, f64::min),
        residual_max: w.iter().filter_map(|c| c.residual).fold(f64::NAN, f64::max),
        contact_fraction: w.iter().map(|c| c.contact_time).sum::<f64>() / (n * period),
        liftoffs_per_cycle: w.iter().map(|c| c.liftoffs as f64).sum::<f64>() / n,
        subharmonic_force: subharmonic(&force, spc),
        subharmonic_depth: subharmonic(&depth, spc),
        trace: opts.record.then_some(trace),
    })
}

/// What one pass of the rolling drum left on the middle of the strip.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct PassSummary {
    /// 1, 2, ...: odd forward, even back.
    pub pass: u32,
    /// Mean rut depth (plastic set) of the middle cells after the pass, and what this pass added, m.
    pub rut: f64,
    pub rut_added: f64,
    /// Mean accumulated plastic strain and the eps of that soil on the compaction path.
    pub kappa: f64,
    pub eps: f64,
    /// Share of the middle cells last pressed in each regime (index = Regime code 0..4).
    pub regime_share: [f64; 5],
    /// Max soil force over the pass, N.
    pub peak_force: f64,
    /// Mean CMV and RMV over the cycles of the pass with the drum over the middle of the strip.
    pub cmv: f64,
    pub rmv: f64,
    /// Mean k_b over the same cycles, N/m.
    pub k_b: f64,
}

impl PassSummary {
    /// The regime most of the middle cells were pressed in.
    pub fn regime(&self) -> Regime {
        let k = (0..5).max_by(|&a, &b| self.regime_share[a].total_cmp(&self.regime_share[b])).unwrap_or(0);
        [Regime::Unknown, Regime::ContinuousContact, Regime::PartialUplift, Regime::DoubleJump, Regime::Chaotic][k]
    }
}

/// A pass-to-pass run: `n` passes forward and back over a strip of `length` m (the drum reverses at its
/// ends; the cells `margin` m away from the ends are summarised) of untouched soil `eps0`, at constant
/// vibrator frequency `f_v` and |`speed`| (m/s).
#[derive(Debug, Clone, Copy)]
pub struct PassPlan {
    pub eps0: f64,
    pub f_v: f64,
    pub speed: f64,
    pub length: f64,
    pub margin: f64,
    pub n: u32,
}

/// Runs `plan` with the stand-alone machine of `params` on the strip `geo`.
pub fn passes(params: &Params, geo: crate::strip::Rolling, plan: PassPlan) -> Result<Vec<PassSummary>, String> {
    let PassPlan { eps0, f_v, speed, length, margin, n } = plan;
    if !(speed > 0.0 && length > 2.0 * margin && margin >= 0.0) {
        return Err(format!("passes: speed = {speed} m/s must be > 0 and length = {length} m > 2 margin = {} m", 2.0 * margin));
    }
    if length + 1.0 > geo.window {
        return Err(format!("passes: the strip ({length} m) must lie within strip.window = {} m of the drum", geo.window));
    }
    let kappa0 = geo.path.kappa_of_eps(eps0, params.soil.c_se).map_err(|e| e.to_string())?;
    let mut p = *params;
    p.soil = geo.path.soil(kappa0, p.soil.c_se);
    let mut e = Engine::new(p, Mode::StandAlone, f_v, 0.0)?.rolling(geo, kappa0, speed)?;
    let h = 1.0 / (8.0 * f_v);
    let cells = |e: &Engine| -> Vec<crate::strip::Cell> {
        let st = e.strip.as_ref().expect("rolling");
        st.range(margin, length - margin).map(|i| st.cell(i)).collect()
    };
    let mut out = Vec::new();
    let mut rut_before = 0.0;
    for k in 1..=n {
        let v = if k % 2 == 1 { speed } else { -speed };
        e.set_speed(v)?;
        let mut peak: f64 = 0.0;
        let (mut cmv, mut rmv, mut kb, mut nc, mut seen) = (0.0, 0.0, 0.0, 0.0, e.n_cycles);
        loop {
            e.advance(h)?;
            peak = peak.max(e.x[crate::engine::F]);
            let x = e.strip.as_ref().expect("rolling").x;
            if e.n_cycles > seen && x > margin && x < length - margin {
                (cmv, rmv, kb, nc) = (cmv + e.ccc.cmv, rmv + e.ccc.rmv, kb + e.ccc.k_b, nc + 1.0);
            }
            seen = e.n_cycles;
            if (v > 0.0 && x >= length) || (v < 0.0 && x <= 0.0) {
                break;
            }
        }
        let c = cells(&e);
        let m = c.len() as f64;
        let rut = c.iter().map(|c| c.d).sum::<f64>() / m;
        let kappa = c.iter().map(|c| c.kappa).sum::<f64>() / m;
        let mut share = [0.0; 5];
        for cell in &c {
            share[cell.regime.min(4) as usize] += 1.0 / m;
        }
        out.push(PassSummary { pass: k, rut, rut_added: rut - rut_before, kappa, eps: geo.path.soil(kappa, p.soil.c_se).eps(), regime_share: share, peak_force: peak, cmv: cmv / nc, rmv: rmv / nc, k_b: kb / nc });
        rut_before = rut;
    }
    Ok(out)
}
