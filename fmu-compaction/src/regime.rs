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
        for j in 0..3 {
            d = d.max((q[k][j] - q[k - lag][j]).abs());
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
