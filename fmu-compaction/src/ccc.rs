//! Continuous compaction control (CCC) values as roller instruments compute them from the drum's own motion.
//!
//! - CMV (Compaction Meter Value, Geodynamik; Thurner & Sandström 1980, ISSMFE Stockholm; Sandström &
//!   Pettersson 2004): CMV = 300 A_2w / A_w, the amplitude of the first harmonic (2 w) of the drum's
//!   vertical acceleration over that of the fundamental (w, the vibrator frequency). 0 for a sinusoidal
//!   drum (continuous contact on linear soil), growing with the distortion of stiffer soil and uplift.
//! - RMV (Resonance Meter Value, Geodynamik; Adam & Kopf 2004): A_w/2 / A_w, the sub-harmonic at half the
//!   vibrator frequency over the fundamental: 0 while every cycle is alike, large in the double jump.
//! - k_b (drum-soil stiffness, after Anderegg & Kaufmann 2004, Ammann ACE): the secant of the
//!   force-deflection loop of the last two cycles through its turning points,
//!   k_b = (F(z_max) - F(z_min)) / (z_max - z_min) with z the drum depth and F the soil force; at the turning points the drum velocity is 0, so a visco-elastic
//!   soil gives its spring stiffness (k_se on elastic soil) without its damping.
//!
//! The amplitudes are exact DFT bins of the acceleration sampled at SAMPLES = 16 fixed vibrator phases per
//! cycle over the last two cycles (bins 1, 2, 4 of 2N samples are w/2, w, 2 w: no leakage for periodic motion).

use crate::engine::Cycle;

/// Acceleration samples per vibrator cycle: resolves the harmonics to 8 f_v. Each sample ends a solver
/// sub-step, whose propagator is a fresh matrix exponential (most of the step cost), hence not more.
pub const SAMPLES: usize = 16;
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Ccc {
    pub cmv: f64,
    pub rmv: f64,
    /// N/m; 0 before the first cycle, or when the drum did not move.
    pub k_b: f64,
}

/// |X_k| of x (the DFT bin k, unnormalised).
fn bin(x: &[f64], k: usize) -> f64 {
    let n = x.len() as f64;
    let (mut re, mut im) = (0.0, 0.0);
    for (i, v) in x.iter().enumerate() {
        let a = 2.0 * std::f64::consts::PI * (k * i) as f64 / n;
        re += v * a.cos();
        im -= v * a.sin();
    }
    re.hypot(im)
}

impl Ccc {
    /// From the last two cycles of acceleration samples (`spc` per cycle) and the cycle just completed.
    /// k_b spans the last two cycles (`cycle` and `previous`): the double jump's loop takes two.
    pub fn of(samples: &[f64], spc: usize, cycle: &Cycle, previous: Option<&Cycle>) -> Ccc {
        let (cmv, rmv) = harmonics(samples, spc);
        let (mut lo, mut hi) = ((cycle.y_min, cycle.f_at_min), (cycle.y_max, cycle.f_at_max));
        if let Some(p) = previous {
            if p.y_min < lo.0 {
                lo = (p.y_min, p.f_at_min);
            }
            if p.y_max > hi.0 {
                hi = (p.y_max, p.f_at_max);
            }
        }
        let dz = hi.0 - lo.0;
        let k_b = if dz > 0.0 { (lo.1 - hi.1) / dz } else { 0.0 };
        Ccc { cmv, rmv, k_b }
    }
}

/// (CMV, RMV) of two cycles of acceleration sampled `spc` times per cycle; (0, 0) before two cycles.
pub fn harmonics(samples: &[f64], spc: usize) -> (f64, f64) {
    if spc < 5 || samples.len() < 2 * spc {
        return (0.0, 0.0);
    }
    let x = &samples[samples.len() - 2 * spc..];
    let fund = bin(x, 2);
    if fund == 0.0 {
        return (0.0, 0.0);
    }
    (300.0 * bin(x, 4) / fund, bin(x, 1) / fund)
}

#[cfg(test)]
mod tests {
    use super::*;
    use std::f64::consts::PI;

    #[test]
    fn synthetic_signals_with_known_harmonics_give_exact_values() {
        // a(t) = 10 sin(w t + 0.3) + 1.5 sin(2 w t + 1) + 4 cos(w t / 2) + 7 (offset), 64 samples per cycle.
        let spc = 64;
        let sig = |i: usize| {
            let ph = 2.0 * PI * i as f64 / spc as f64;
            10.0 * (ph + 0.3).sin() + 1.5 * (2.0 * ph + 1.0).sin() + 4.0 * (0.5 * ph).cos() + 7.0
        };
        let x: Vec<f64> = (0..3 * spc).map(sig).collect();
        let (cmv, rmv) = harmonics(&x, spc);
        assert!((cmv - 300.0 * 1.5 / 10.0).abs() < 1e-10, "cmv {cmv}");
        assert!((rmv - 0.4).abs() < 1e-12, "rmv {rmv}");
        // A pure sine: CMV = RMV = 0 (to rounding).
        let pure: Vec<f64> = (0..2 * spc).map(|i| (2.0 * PI * i as f64 / spc as f64).sin()).collect();
        let (c0, r0) = harmonics(&pure, spc);
        assert!(c0 < 1e-11 && r0 < 1e-13);
        assert_eq!(harmonics(&pure[..spc], spc), (0.0, 0.0));
    }

    #[test]
    fn k_b_is_the_secant_through_the_turning_points() {
        let mut c = Cycle { t_end: 0.0, peak_force: 0.0, liftoffs: 0, landings: 0, switches: 0, y_min: -0.002, y_max: 0.001, f_at_min: 150e3, f_at_max: 30e3, contact_time: 0.0, dp: 0.0, max_depth: 0.0, residual: None };
        assert!((Ccc::of(&[], 64, &c, None).k_b - 40e6).abs() < 1e-6);
        // The double jump: the deeper of two cycles and the higher of two span the loop.
        let mut shallow = c;
        (shallow.y_min, shallow.f_at_min, shallow.y_max, shallow.f_at_max) = (-0.001, 50e3, 0.003, 0.0);
        assert!((Ccc::of(&[], 64, &c, Some(&shallow)).k_b - 150e3 / 0.005).abs() < 1e-6);
        c.y_max = c.y_min;
        assert_eq!(Ccc::of(&[], 64, &c, None).k_b, 0.0);
    }
}
