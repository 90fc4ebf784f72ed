//! Regime boundaries over the plasticity parameter eps (sections 5.3.1-5.3.3).

use crate::params::{ParamError, Params, PhaseRule, UnloadingLaw};
use crate::regime::Regime;
use crate::sim::{SimOptions, Summary, simulate_rolling, simulate_standalone};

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
    /// Unloading law and phase rule (default: the model's defaults).
    pub unloading: UnloadingLaw,
    pub rule: PhaseRule,
    /// The rolling drum (`soil.model = 1`) on one pass over untouched soil instead of the stationary soil
    /// column (`unloading` and `rule` then do not apply: the rolling drum has the continuous law).
    pub rolling: bool,
}

impl Default for Variant {
    fn default() -> Self {
        Variant { m_1: None, m_d: None, moment_scale: 1.0, f_v: 33.0, unloading: UnloadingLaw::default(), rule: PhaseRule::default(), rolling: false }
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
        p.unloading = self.unloading;
        p.rule = self.rule;
        p.validate()?;
        Ok(p)
    }

    /// The soils the variant can run on: the rolling drum's untouched soil lies on the compaction path,
    /// between the loose and the dense Table 4-6 soils.
    pub fn eps_range(&self) -> (f64, f64) {
        if self.rolling { (0.34, 0.87) } else { (0.2, 0.95) }
    }
}

/// Regime and summary of `variant` on soil `eps`.
pub fn run(variant: &Variant, eps: f64, opts: SimOptions) -> Result<Summary, String> {
    let data = crate::params::Data::load().map_err(|e| e.to_string())?;
    let p = variant.apply(data.params(eps).map_err(|e| e.to_string())?).map_err(|e| e.to_string())?;
    if variant.rolling { simulate_rolling(&p, data.rolling, data.speed, variant.f_v, opts) } else { simulate_standalone(&p, variant.f_v, opts) }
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
    let (lo, hi) = variant.eps_range();
    Ok(Boundaries {
        uplift: onset(variant, Regime::PartialUplift, lo, hi, 16, tol, opts)?,
        double_jump: onset(variant, Regime::DoubleJump, 0.6, hi, 15, tol, opts)?,
    })
}

/// One machine variant of a section 5.3 study and what it gives.
#[derive(Debug, Clone)]
pub struct StudyPoint {
    pub label: String,
    pub variant: Variant,
    pub boundaries: Boundaries,
    /// (eps, regime, plastic increment per cycle, section 5.3 residual) at the probe soils.
    pub probes: Vec<(f64, Regime, f64, f64)>,
}

/// Soils at which the studies report regime and plastic deformation ("intermediate levels of soil
/// stiffness", sections 5.3.2-5.3.3, plus a soft soil for the drum-load study).
pub const PROBE_EPS: [f64; 4] = [0.4, 0.6, 0.7, 0.8];

/// The variants of sections 5.3.1-5.3.3 (Table 5-7 for the configurations; m_d = 3280 kg there).
pub fn study_variants() -> Vec<(&'static str, Vec<(String, Variant)>)> {
    let cfg = |m_1: f64| Variant { m_1: Some(m_1), m_d: Some(3280.0), ..Variant::default() };
    let md = |dm: f64| Variant { m_1: Some(6100.0 + dm), m_d: Some(3300.0 + dm), ..Variant::default() };
    let me = |s: f64| Variant { moment_scale: s, ..Variant::default() };
    let fv = |f: f64| Variant { f_v: f, ..Variant::default() };
    vec![
        ("5.3.1 drum load / sprung mass (Table 5-7)", vec![
            ("A: m_1 6120 kg, sprung 2840 kg".to_string(), cfg(6120.0)),
            ("B: m_1 6160 kg, sprung 2880 kg".to_string(), cfg(6160.0)),
            ("C: m_1 7680 kg, sprung 4400 kg".to_string(), cfg(7680.0)),
        ]),
        ("5.3.2 unsprung mass (drum shell 15-40 mm)", vec![
            ("m_d -350 kg".to_string(), md(-350.0)),
            ("m_d baseline 3300 kg".to_string(), md(0.0)),
            ("m_d +650 kg".to_string(), md(650.0)),
        ]),
        ("5.3.2 eccentric moment", vec![
            ("50% (2.85 kg m)".to_string(), me(0.5)),
            ("100% (5.7 kg m)".to_string(), me(1.0)),
            ("150%".to_string(), me(1.5)),
            ("200% (11.4 kg m)".to_string(), me(2.0)),
        ]),
        ("5.3.3 vibrator frequency", vec![
            ("26 Hz".to_string(), fv(26.0)),
            ("27 Hz".to_string(), fv(27.0)),
            ("30 Hz".to_string(), fv(30.0)),
            ("33 Hz".to_string(), fv(33.0)),
            ("35 Hz".to_string(), fv(35.0)),
        ]),
    ]
}

/// Runs one study point: both boundaries (to `tol` in eps) and the probe soils.
pub fn study_point(label: &str, variant: Variant, tol: f64, opts: SimOptions) -> Result<StudyPoint, String> {
    let boundaries = boundaries(&variant, tol, opts)?;
    let mut probes = Vec::new();
    for eps in PROBE_EPS {
        let s = run(&variant, eps, opts)?;
        probes.push((eps, s.regime, s.plastic_per_cycle, s.residual_max));
    }
    Ok(StudyPoint { label: label.to_string(), variant, boundaries, probes })
}
