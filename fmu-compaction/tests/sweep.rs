//! Regime boundaries over eps: the double-jump onset (section 5.3.1) and its independence of the drum load.

use fmu_compaction::Regime;
use fmu_compaction::sim::SimOptions;
use fmu_compaction::sweep::{Variant, onset, run};

fn opts() -> SimOptions {
    // 2 s: transients (frame mode time constant 0.26 s) are down to 5e-4 before the 16-cycle window.
    SimOptions { duration: 2.0, ..SimOptions::default() }
}

#[test]
fn regimes_follow_eps_in_order_on_a_coarse_grid() {
    let mut last = 0;
    for eps in [0.3, 0.5, 0.7, 0.75, 0.8, 0.86, 0.88] {
        let r = run(&Variant::default(), eps, opts()).unwrap().regime as i32;
        assert!(r >= last, "regime {r} at eps {eps} after {last}");
        last = r;
    }
    assert_eq!(run(&Variant::default(), 0.5, opts()).unwrap().regime, Regime::ContinuousContact);
    assert_eq!(run(&Variant::default(), 0.8, opts()).unwrap().regime, Regime::PartialUplift);
    assert_eq!(run(&Variant::default(), 0.86, opts()).unwrap().regime, Regime::DoubleJump);
}

#[test]
fn double_jump_onset_near_0835_irrespective_of_drum_load() {
    // Thesis: eps ~ 0.835 for configurations A, B, C (Table 5-7: m_1 = 6120, 6160, 7680 kg, m_d = 3280 kg).
    // Ours: 0.834 / 0.834 / 0.845 (baseline 0.837; tests/laws.rs holds it to 0.01). Bound: |onset - 0.835| < 0.04 (the eps grid of
    // Figure 5-2 is read to about 0.01 and our soil relation between the Table 4-6 soils is an
    // interpolation), and a spread over the drum loads < 0.02 (0.3 of the 0.75-0.95 double-jump band).
    let tol = 0.004;
    let mut found = Vec::new();
    for m_1 in [6120.0, 6160.0, 7680.0] {
        let v = Variant { m_1: Some(m_1), m_d: Some(3280.0), ..Variant::default() };
        let e = onset(&v, Regime::DoubleJump, 0.80, 0.90, 6, tol, opts()).unwrap().expect("double jump below eps 0.90");
        assert!((e - 0.835).abs() < 0.04, "m_1 = {m_1}: onset {e}");
        found.push(e);
    }
    let spread = found.iter().cloned().fold(f64::MIN, f64::max) - found.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread < 0.02, "onsets {found:?}");
}

/// The rolling variant (one pass over untouched soil, `Variant::rolling`) on the compaction path:
/// continuous contact on the loose soil, a double jump with its f_v/2 line on the dense one, and
/// near the uplift onset the drum's slightly unequal cycles, which cycle equality alone read as
/// "double jump" (measured at eps 0.64, |F(f_v/2)| / |F(f_v)| = 0.01), are partial uplift.
#[test]
fn rolling_variant_needs_the_subharmonic_for_a_double_jump() {
    let v = Variant { rolling: true, ..Variant::default() };
    let opts = SimOptions::default();
    let at = |eps: f64| run(&v, eps, opts).unwrap();
    let (loose, mid, dense) = (at(0.34), at(0.64), at(0.87));
    eprintln!("rolling: 0.34 {:?} {:.2}, 0.64 {:?} {:.2}, 0.87 {:?} {:.2}", loose.regime, loose.subharmonic_force, mid.regime, mid.subharmonic_force, dense.regime, dense.subharmonic_force);
    assert_eq!(loose.regime, Regime::ContinuousContact);
    assert_eq!(mid.regime, Regime::PartialUplift);
    assert!(mid.subharmonic_force < fmu_compaction::regime::SUBHARMONIC_MIN && mid.liftoffs_per_cycle > 0.5);
    assert_eq!(dense.regime, Regime::DoubleJump);
    assert!(dense.subharmonic_force >= fmu_compaction::regime::SUBHARMONIC_MIN);
    // Untouched soil off the compaction path is refused, naming the range.
    let e = run(&v, 0.3, opts).unwrap_err();
    assert!(e.contains("eps") && e.contains("0.34"), "{e}");
    assert_eq!(v.eps_range(), (0.34, 0.87));
}
