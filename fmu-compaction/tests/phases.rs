//! The continuous unloading law's phase rule: plastic deformation only grows, unloading is elastic only, the force is continuous at
//! every switch, the loading ends at the force peak; and a closed-form check in the elastic limit.

use fmu_compaction::engine::{Engine, Mode, P, Phase};
use fmu_compaction::sim::SimOptions;
use fmu_compaction::*;

/// These tests are about the continuous unloading law and its plastic-flow rule (the default is the
/// thesis's anchored law, tests/laws.rs).
fn continuous(eps: f64) -> Result<Params, ParamError> {
    let mut p = baseline(eps)?;
    p.unloading = UnloadingLaw::Continuous;
    p.rule = PhaseRule::PlasticFlow;
    Ok(p)
}

#[test]
fn plastic_deformation_never_decreases_and_is_locked_outside_loading() {
    for eps in [0.34, 0.72, 0.87] {
        let mut e = Engine::new(continuous(eps).unwrap(), Mode::StandAlone, 33.0, 0.0).unwrap();
        let h = 1e-4;
        let mut prev_p = e.x[P];
        for _ in 0..10000 {
            let (phase0, n0) = (e.phase, e.n_switches);
            e.advance(h).unwrap();
            let dp = e.x[P] - prev_p;
            assert!(dp >= -1e-15, "eps {eps}: p decreased by {dp}");
            // A whole step in unloading or hop keeps p exactly (elastic recovery only).
            if e.n_switches == n0 && phase0 != Phase::Loading {
                assert_eq!(dp, 0.0, "eps {eps}: p changed in {phase0:?}");
            }
            prev_p = e.x[P];
        }
    }
}

#[test]
fn switches_are_continuous_and_loading_ends_at_the_force_peak() {
    for eps in [0.34, 0.72, 0.87] {
        let mut e = Engine::new(continuous(eps).unwrap(), Mode::StandAlone, 33.0, 0.0).unwrap();
        e.log = Some(Vec::new());
        for _ in 0..2000 {
            e.advance(1e-3).unwrap();
        }
        let log = e.log.as_ref().unwrap();
        assert!(log.len() > 60, "eps {eps}: {} switches", log.len());
        for s in log.iter().filter(|s| s.t > 0.01) {
            // Continuity of F_sTot to the event tolerance: 1e-9 periods x |F'| (< 1e10 N/s) < 1 N.
            assert!((s.f_after - s.f_before).abs() < 1.0, "eps {eps}: {s:?}");
            match (s.from, s.to) {
                (Phase::Unloading, Phase::Hop) => assert!(s.f_before.abs() < 1.0 && s.v_d > 0.0, "{s:?}"),
                (Phase::Hop, Phase::Loading) => assert_eq!(s.f_before, 0.0),
                (Phase::Loading, Phase::Unloading) | (Phase::Unloading, Phase::Loading) => {}
                other => panic!("eps {eps}: unexpected switch {other:?}"),
            }
        }
        // The peak force of each cycle is the force at one of its L -> U switches.
        for c in e.cycles.iter().filter(|c| c.t_end > 0.5) {
            let t0 = c.t_end - 1.0 / 33.0;
            let best = log.iter().filter(|s| s.from == Phase::Loading && s.t > t0 - 1e-9 && s.t <= c.t_end + 1e-9).map(|s| s.f_before).fold(0.0, f64::max);
            assert!((best - c.peak_force).abs() < 1e-6 * c.peak_force, "eps {eps}: {best} vs {}", c.peak_force);
        }
    }
}

#[test]
fn elastic_limit_matches_the_closed_form_frequency_response() {
    // k_sp -> large: the soil is the Kelvin-Voigt element k_se, c_se in series with a 1e10 N/m plastic
    // spring (0.13% extra compliance); with 1 kg m the drum never lifts off and the motion is the linear
    // 2-DOF (drum + frame on the mounts) response: F_sTot = m_1 g + |k_se + i w c_se| |Y_d| sin(...).
    let mut p = continuous(0.34).unwrap();
    p.soil.k_sp = 1e10;
    p.machine.eccentric_moment = 1.0;
    let s = simulate_standalone(&p, 33.0, SimOptions::default()).unwrap();
    assert_eq!(s.regime, Regime::ContinuousContact);
    let (m, so) = (p.machine, p.soil);
    let w = 2.0 * std::f64::consts::PI * 33.0;
    let fc = m.eccentric_moment * w * w;
    let mf = m.m_1 - m.m_d;
    // Complex 2x2 solve: [a b; b d] [Yd; Yf] = [-fc; 0]
    type C = (f64, f64);
    let mul = |a: C, b: C| (a.0 * b.0 - a.1 * b.1, a.0 * b.1 + a.1 * b.0);
    let sub = |a: C, b: C| (a.0 - b.0, a.1 - b.1);
    let div = |a: C, b: C| {
        let d = b.0 * b.0 + b.1 * b.1;
        ((a.0 * b.0 + a.1 * b.1) / d, (a.1 * b.0 - a.0 * b.1) / d)
    };
    let a = (-w * w * m.m_d + so.k_se + m.k_d, w * (so.c_se + m.c_d));
    let b = (-m.k_d, -w * m.c_d);
    let d = (-w * w * mf + m.k_d, w * m.c_d);
    let det = sub(mul(a, d), mul(b, b));
    let yd = div(mul((-fc, 0.0), d), det);
    let z = (so.k_se, w * so.c_se);
    let fz = mul(z, yd);
    let f_amp = (fz.0 * fz.0 + fz.1 * fz.1).sqrt();
    let expected = m.m_1 * m.g + f_amp;
    assert!((s.peak_force - expected).abs() < 0.003 * f_amp, "peak {} vs closed form {expected}", s.peak_force);
}

#[test]
fn thesis_velocity_rule_gives_close_peaks_but_recovers_plastic_deformation() {
    // The literal rule of section 2.3.1 (loading while the drum moves down) changes peak force by < 2%
    // and keeps the regimes at the soft and dense soils, but lets p decrease between the force peak and
    // the lowest point, which is why it is not the default.
    for eps in [0.34, 0.87] {
        let a = simulate_standalone(&continuous(eps).unwrap(), 33.0, SimOptions::default()).unwrap();
        let mut p = continuous(eps).unwrap();
        p.rule = PhaseRule::DrumVelocity;
        let b = simulate_standalone(&p, 33.0, SimOptions::default()).unwrap();
        assert_eq!(a.regime, b.regime, "eps {eps}");
        assert!((a.peak_force - b.peak_force).abs() < 0.02 * a.peak_force, "eps {eps}: {} vs {}", a.peak_force, b.peak_force);
    }
    let mut p = continuous(0.34).unwrap();
    p.rule = PhaseRule::DrumVelocity;
    let mut e = Engine::new(p, Mode::StandAlone, 33.0, 0.0).unwrap();
    let mut prev = e.x[P];
    let mut most_negative: f64 = 0.0;
    for _ in 0..5000 {
        e.advance(1e-4).unwrap();
        most_negative = most_negative.min(e.x[P] - prev);
        prev = e.x[P];
    }
    assert!(most_negative < -1e-6, "plastic recovery per 0.1 ms: {most_negative}");
}
