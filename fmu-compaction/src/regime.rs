//! Operating regime of the drum from its contact history (thesis Table 1-1, section 4.7).

use crate::engine::Cycle;
use serde::{Deserialize, Serialize};

/// Integer output `regime`: 0 not yet known (fewer than [`WINDOW`] cycles), 1 continuous contact,
/// 2 partial uplift (loses contact every cycle, period of the excitation), 3 double jump (period two
/// excitation cycles: sub-harmonic at f_v/2), 4 chaotic (contact lost, no period of one or two cycles).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Regime {
    Unknown = 0,
    ContinuousContact = 1,
    PartialUplift = 2,
    DoubleJump = 3,
    Chaotic = 4,
}

/// Cycles examined.
pub const WINDOW: usize = 8;
/// Two cycles count as equal when peak force (/F_cent), contact time (/period) and number of lift-offs
/// agree to this. 1% is far above the solver's resolution (< 1e-6) and far below the alternation of a
/// double jump (tens of % of F_cent).
pub const PERIOD_TOL: f64 = 0.01;

fn features(c: &Cycle, f_cent: f64, period: f64) -> [f64; 3] {
    [c.peak_force / f_cent, c.contact_time / period, c.liftoffs as f64]
}

fn lag_distance(q: &[[f64; 3]], lag: usize) -> f64 {
    let mut d: f64 = 0.0;
    for k in lag..q.len() {
        for (a, b) in q[k].iter().zip(&q[k - lag]) {
            d = d.max((a - b).abs());
        }
    }
    d
}

/// Regime from the last [`WINDOW`] cycles.
pub fn classify(cycles: &[Cycle], f_cent: f64, period: f64) -> Regime {
    if cycles.len() < WINDOW {
        return Regime::Unknown;
    }
    let w = &cycles[cycles.len() - WINDOW..];
    if w.iter().all(|c| c.liftoffs == 0 && c.landings == 0) {
        return Regime::ContinuousContact;
    }
    let q: Vec<[f64; 3]> = w.iter().map(|c| features(c, f_cent, period)).collect();
    if lag_distance(&q, 1) < PERIOD_TOL {
        Regime::PartialUplift
    } else if lag_distance(&q, 2) < PERIOD_TOL {
        Regime::DoubleJump
    } else {
        Regime::Chaotic
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn cycle(peak: f64, contact: f64, liftoffs: u32) -> Cycle {
        Cycle { t_end: 0.0, peak_force: peak, liftoffs, landings: liftoffs, switches: 0, y_min: 0.0, y_max: 0.0, f_at_min: 0.0, f_at_max: 0.0, contact_time: contact, dp: 0.0, max_depth: 0.0, residual: None }
    }

    #[test]
    fn codes_from_synthetic_histories() {
        let (fc, t) = (245e3, 1.0 / 33.0);
        assert_eq!(classify(&vec![cycle(1e5, t, 0); 7], fc, t), Regime::Unknown);
        assert_eq!(classify(&vec![cycle(1e5, t, 0); 8], fc, t), Regime::ContinuousContact);
        assert_eq!(classify(&vec![cycle(1.2e5, 0.9 * t, 1); 8], fc, t), Regime::PartialUplift);
        // Peaks varying by 0.5% of F_cent still count as period 1; 2% does not.
        let jitter: Vec<_> = (0..8).map(|k| cycle(1.2e5 + (k % 2) as f64 * 0.005 * fc, 0.9 * t, 1)).collect();
        assert_eq!(classify(&jitter, fc, t), Regime::PartialUplift);
        let alt: Vec<_> = (0..8).map(|k| if k % 2 == 0 { cycle(2.0e5, 0.4 * t, 1) } else { cycle(0.8e5, 0.3 * t, 0) }).collect();
        assert_eq!(classify(&alt, fc, t), Regime::DoubleJump);
        let p3: Vec<_> = (0..8).map(|k| cycle(1e5 + 4e4 * (k % 3) as f64, 0.5 * t, 1)).collect();
        assert_eq!(classify(&p3, fc, t), Regime::Chaotic);
        // Only the last WINDOW cycles count.
        let mut h = vec![cycle(2.0e5, 0.4 * t, 1); 20];
        h.extend(vec![cycle(1e5, t, 0); 8]);
        assert_eq!(classify(&h, fc, t), Regime::ContinuousContact);
    }
}
