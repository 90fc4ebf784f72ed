//! Regime boundaries over the plasticity parameter eps (sections 5.3.1-5.3.3).

use crate::params::{ParamError, Params};
use crate::regime::Regime;
use crate::sim::{SimOptions, Summary, simulate_standalone};

/// A machine variant of section 5.3: how it changes the baseline parameters.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Variant {
    /// Drum static load m_1, kg (None: baseline).
    pub m_1: Option<f64>,
    /// Drum mass m_d, kg.
    pub m_d: Option<f64>,
    /// Eccentric moment scale (1 = 5.7 kg m).
    pub moment_scale: f64,
    /// Vibrator frequency, Hz.
    pub f_v: f64,
}

impl Default for Variant {
    fn default() -> Self {
        Variant { m_1: None, m_d: None, moment_scale: 1.0, f_v: 33.0 }
    }
}

impl Variant {
    pub fn apply(&self, mut p: Params) -> Result<Params, ParamError> {
        if let Some(m) = self.m_1 {
            p.machine.m_1 = m;
        }
        if let Some(m) = self.m_d {
            p.machine.m_d = m;
        }
        p.machine.eccentric_moment *= self.moment_scale;
        p.validate()?;
        Ok(p)
    }
}

/// Regime and summary of `variant` on soil `eps`.
pub fn run(variant: &Variant, eps: f64, opts: SimOptions) -> Result<Summary, String> {
    let p = variant.apply(crate::params::baseline(eps).map_err(|e| e.to_string())?).map_err(|e| e.to_string())?;
    simulate_standalone(&p, variant.f_v, opts)
}

/// Severity order of the regimes (continuous < uplift < double jump < chaotic).
fn at_least(r: Regime, target: Regime) -> bool {
    (r as i32) >= (target as i32)
}

/// Smallest eps in [lo, hi] at which the regime is `target` or beyond: scan `grid` points, then bisect
/// the first bracket to `tol`. None if the regime is not reached up to `hi`.
pub fn onset(variant: &Variant, target: Regime, lo: f64, hi: f64, grid: usize, tol: f64, opts: SimOptions) -> Result<Option<f64>, String> {
    let is = |eps: f64| -> Result<bool, String> { Ok(at_least(run(variant, eps, opts)?.regime, target)) };
    let n = grid.max(2);
    let mut prev = lo;
    if is(lo)? {
        return Ok(Some(lo));
    }
    for i in 1..n {
        let e = lo + (hi - lo) * i as f64 / (n - 1) as f64;
        if is(e)? {
            let (mut a, mut b) = (prev, e);
            while b - a > tol {
                let m = 0.5 * (a + b);
                if is(m)? { b = m } else { a = m }
            }
            return Ok(Some(0.5 * (a + b)));
        }
        prev = e;
    }
    Ok(None)
}

/// The two boundaries of a variant: loss of continuous contact, and the double-jump onset.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Boundaries {
    pub uplift: Option<f64>,
    pub double_jump: Option<f64>,
}

pub fn boundaries(variant: &Variant, tol: f64, opts: SimOptions) -> Result<Boundaries, String> {
    Ok(Boundaries {
        uplift: onset(variant, Regime::PartialUplift, 0.2, 0.95, 16, tol, opts)?,
        double_jump: onset(variant, Regime::DoubleJump, 0.6, 0.95, 15, tol, opts)?,
    })
}
