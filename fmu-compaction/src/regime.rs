//! Operating regime of the drum from its contact history (thesis Table 1-1, section 4.7).

use crate::engine::Cycle;
use serde::{Deserialize, Serialize};

/// Integer output `regime`: 0 not yet known (fewer than [`WINDOW`] cycles), 1 continuous contact,
/// 2 partial uplift (loses contact every cycle, period of the excitation), 3 double jump (period
/// doubling: period two excitation cycles, sub-harmonic at f_v/2), 4 chaotic (contact lost, no period
/// of one or two cycles).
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
/// On soil that changes under the drum (the rolling drum), cycles that are not alike are period
/// doubling or chaos only with an f_v/2 line of the soil force of at least this share of its f_v line
/// ([`subharmonic`] over the last [`WINDOW`] cycles). The patch soil changes from cycle to cycle as the
/// drum rolls on and compacts it, which makes neighbouring cycles differ by more than [`PERIOD_TOL`]
/// without period doubling. Measured in the pass study (`sim::passes`, 10 passes from eps 0.34): in
/// pass 3 (eps 0.75) neighbouring cycles differ by up to 1.1% of F_cent and repeat every other cycle to
/// 0.1-1%, at an f_v/2 line of 0.002-0.012 (read as 36% double jump and 15% chaotic by cycle equality
/// alone); pass 9 (eps 0.858) reaches 0.09; the double jump of pass 10 (eps 0.867) has 0.29-0.45, the
/// stationary one at eps 0.87 1.45.
pub const SUBHARMONIC_MIN: f64 = 0.1;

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

/// Regime from the last [`WINDOW`] cycles. `subharmonic`: None on soil that is the same in every
/// cycle (the stationary soil column: its motion settles to an exact period, so cycles that repeat
/// every other cycle and not every cycle are period doubling however small the alternation, as at the
/// thesis's onset); Some(f_v/2 line / f_v line of the soil force over the window) on soil that changes
/// under the drum, where period doubling or chaos also needs [`SUBHARMONIC_MIN`].
pub fn classify(cycles: &[Cycle], f_cent: f64, period: f64, subharmonic: Option<f64>) -> Regime {
    if cycles.len() < WINDOW {
        return Regime::Unknown;
    }
    let w = &cycles[cycles.len() - WINDOW..];
    let lifts = w.iter().any(|c| c.liftoffs > 0 || c.landings > 0);
    if !lifts {
        return Regime::ContinuousContact;
    }
    let q: Vec<[f64; 3]> = w.iter().map(|c| features(c, f_cent, period)).collect();
    if lag_distance(&q, 1) < PERIOD_TOL || subharmonic.is_some_and(|r| r < SUBHARMONIC_MIN) {
        Regime::PartialUplift
    } else if lag_distance(&q, 2) < PERIOD_TOL {
        Regime::DoubleJump
    } else {
        Regime::Chaotic
    }
}

/// |X(f_v/2)| / |X(f_v)| of a signal sampled `spc` times per vibrator cycle over an even number M >= 4
/// of cycles (the DFT bins of the whole record; 0 for a shorter record). A linear drift (plastic
/// sinkage, compaction under a rolling drum) is removed first: at each phase i of the cycle a
/// least-squares fit x_k = a_i + b_i k + c_i (-1)^k over the cycles k gives the period-2 part c_i, and the
/// drift beta = mean b_i per cycle is taken off the periodic part a_i as beta i / spc. Exact for a
/// periodic signal plus a period-2 part plus a linear drift, and 0 without a period-2 part (no leakage:
/// a linear detrend of the whole record reads 0.014 for the periodic continuous contact at eps 0.34
/// over 8 cycles, measured).
pub fn subharmonic(x: &[f64], spc: usize) -> f64 {
    let m = x.len() / spc.max(1);
    if spc == 0 || m < 4 || !m.is_multiple_of(2) || x.len() != m * spc {
        return 0.0;
    }
    let mf = m as f64;
    let k_mean = (mf - 1.0) / 2.0;
    let sxx: f64 = (0..m).map(|k| (k as f64 - k_mean).powi(2)).sum();
    // Normal equations of (b, c) with k centred: the constant is orthogonal to both (even M), and
    // sum (k - k_mean) (-1)^k = -M/2.
    let det = mf * sxx - mf * mf / 4.0;
    let fits: Vec<(f64, f64, f64)> = (0..spc)
        .map(|i| {
            let (mut alt, mut ramp, mut sum) = (0.0, 0.0, 0.0);
            for k in 0..m {
                let v = x[k * spc + i];
                alt += if k % 2 == 0 { v } else { -v };
                ramp += (k as f64 - k_mean) * v;
                sum += v;
            }
            (sum / mf, (mf * ramp + 0.5 * mf * alt) / det, (sxx * alt + 0.5 * mf * ramp) / det)
        })
        .collect();
    let beta = fits.iter().map(|f| f.1).sum::<f64>() / spc as f64;
    let (mut half, mut fund) = ((0.0, 0.0), (0.0, 0.0));
    for (i, (a, _, c)) in fits.iter().enumerate() {
        let ph = std::f64::consts::PI * i as f64 / spc as f64;
        let a = a - beta * i as f64 / spc as f64;
        half = (half.0 + c * ph.cos(), half.1 - c * ph.sin());
        fund = (fund.0 + a * (2.0 * ph).cos(), fund.1 - a * (2.0 * ph).sin());
    }
    let f = fund.0.hypot(fund.1);
    if f == 0.0 { 0.0 } else { half.0.hypot(half.1) / f }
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
        assert_eq!(classify(&vec![cycle(1e5, t, 0); 7], fc, t, None), Regime::Unknown);
        assert_eq!(classify(&vec![cycle(1e5, t, 0); 8], fc, t, None), Regime::ContinuousContact);
        assert_eq!(classify(&vec![cycle(1.2e5, 0.9 * t, 1); 8], fc, t, None), Regime::PartialUplift);
        // Peaks varying by 0.5% of F_cent still count as period 1; 2% does not.
        let jitter: Vec<_> = (0..8).map(|k| cycle(1.2e5 + (k % 2) as f64 * 0.005 * fc, 0.9 * t, 1)).collect();
        assert_eq!(classify(&jitter, fc, t, None), Regime::PartialUplift);
        let alt: Vec<_> = (0..8).map(|k| if k % 2 == 0 { cycle(2.0e5, 0.4 * t, 1) } else { cycle(0.8e5, 0.3 * t, 0) }).collect();
        assert_eq!(classify(&alt, fc, t, None), Regime::DoubleJump);
        let p3: Vec<_> = (0..8).map(|k| cycle(1e5 + 4e4 * (k % 3) as f64, 0.5 * t, 1)).collect();
        assert_eq!(classify(&p3, fc, t, None), Regime::Chaotic);
        // Only the last WINDOW cycles count.
        let mut h = vec![cycle(2.0e5, 0.4 * t, 1); 20];
        h.extend(vec![cycle(1e5, t, 0); 8]);
        assert_eq!(classify(&h, fc, t, None), Regime::ContinuousContact);
        // On changing soil, unequal cycles without an f_v/2 line are partial uplift; with it they keep
        // their reading; contact is contact.
        assert_eq!(classify(&alt, fc, t, Some(0.099)), Regime::PartialUplift);
        assert_eq!(classify(&alt, fc, t, Some(0.1)), Regime::DoubleJump);
        assert_eq!(classify(&p3, fc, t, Some(0.02)), Regime::PartialUplift);
        assert_eq!(classify(&p3, fc, t, Some(0.3)), Regime::Chaotic);
        assert_eq!(classify(&vec![cycle(1e5, t, 0); 8], fc, t, Some(0.0)), Regime::ContinuousContact);
    }

    #[test]
    fn subharmonic_of_synthetic_signals_with_drift() {
        use std::f64::consts::PI;
        // x = 7 + 10 sin(w t + 0.3) + 1.5 sin(2 w t) + 4 cos(w t / 2 + 1) + 0.8 t / T (drift), 8 cycles of 16.
        let spc = 16;
        let sig = |amp_half: f64, i: usize| {
            let ph = 2.0 * PI * i as f64 / spc as f64;
            7.0 + 10.0 * (ph + 0.3).sin() + 1.5 * (2.0 * ph).sin() + amp_half * (0.5 * ph + 1.0).cos() + 0.8 * ph / (2.0 * PI)
        };
        let x: Vec<f64> = (0..8 * spc).map(|i| sig(4.0, i)).collect();
        assert!((subharmonic(&x, spc) - 0.4).abs() < 1e-12, "{}", subharmonic(&x, spc));
        // Period one cycle with the drift: no f_v/2 line.
        let y: Vec<f64> = (0..8 * spc).map(|i| sig(0.0, i)).collect();
        assert!(subharmonic(&y, spc) < 1e-13, "{}", subharmonic(&y, spc));
        // Too short, or an odd number of cycles: 0.
        assert_eq!(subharmonic(&x[..2 * spc], spc), 0.0);
        assert_eq!(subharmonic(&x[..5 * spc], spc), 0.0);
    }
}
