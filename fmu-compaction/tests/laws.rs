//! The unloading law: the thesis's Eq 2.39 anchored at static equilibrium (default) against the continuous
//! law, on the section 4.7 statements the two disagree on.

use fmu_compaction::engine::{Engine, Mode, Phase, Switch};
use fmu_compaction::sim::SimOptions;
use fmu_compaction::sweep::{Variant, onset};
use fmu_compaction::*;

fn params(eps: f64, law: UnloadingLaw) -> Params {
    let mut p = baseline(eps).unwrap();
    p.unloading = law;
    p.rule = if law == UnloadingLaw::Continuous { PhaseRule::PlasticFlow } else { PhaseRule::DrumVelocity };
    p
}

fn switches(p: Params) -> (Engine, Vec<Switch>) {
    let mut e = Engine::new(p, Mode::StandAlone, 33.0, 0.0).unwrap();
    e.log = Some(Vec::new());
    for _ in 0..2000 {
        e.advance(1e-3).unwrap();
    }
    let log = e.log.take().unwrap();
    let n = log.len();
    (e, log[n - 12..].to_vec())
}

#[test]
fn anchored_law_jumps_at_the_lowest_point_the_continuous_law_does_not() {
    // Eq 2.39 restarts the soil force at k_se (depth - m_1 g / k_sp) when the drum turns up: +31% on the
    // soft soil, +17% on the medium one, +10% at the deep impact of the double jump.
    for (eps, jump) in [(0.34, 0.31), (0.72, 0.165), (0.87, 0.10)] {
        let (_, log) = switches(params(eps, UnloadingLaw::Anchored));
        let up: Vec<_> = log.iter().filter(|s| s.from == Phase::Loading && s.to == Phase::Unloading).collect();
        let deep = up.iter().max_by(|a, b| a.f_before.total_cmp(&b.f_before)).unwrap();
        assert!(deep.v_d.abs() < 1e-6, "eps {eps}: switch at v_d = {}", deep.v_d);
        let r = deep.f_after / deep.f_before - 1.0;
        assert!((r - jump).abs() < 0.01, "eps {eps}: jump {r}");
        let (_, log) = switches(params(eps, UnloadingLaw::Continuous));
        assert!(log.iter().all(|s| (s.f_after - s.f_before).abs() < 1.0), "eps {eps}: continuous law jumps");
    }
}

#[test]
fn section_4_7_statements_under_both_laws() {
    let o = SimOptions::default();
    let run = |eps: f64, law| simulate_standalone(&params(eps, law), 33.0, o).unwrap();
    let (a, c) = (UnloadingLaw::Anchored, UnloadingLaw::Continuous);
    // eps 0.34, "peak ... approaches 80 kN": continuous 78.8 kN; anchored 96.6 kN, and its loading
    // peak before the jump is 73.7 kN, so the 80 kN read off Figure 4-12(b) lies inside the jump.
    assert!((run(0.34, c).peak_force - 78.8e3).abs() < 0.1e3);
    assert!((run(0.34, a).peak_force - 96.6e3).abs() < 0.1e3);
    let (_, log) = switches(params(0.34, a));
    let s = log.iter().find(|s| s.from == Phase::Loading).unwrap();
    assert!(s.f_before < 80e3 && 80e3 < s.f_after, "{s:?}");
    // eps 0.87, "approaches the centrifugal force": anchored 103%, continuous 83%.
    let (pa, pc) = (run(0.87, a), run(0.87, c));
    assert!((pa.peak_force / pa.f_cent - 1.03).abs() < 0.01 && (pc.peak_force / pc.f_cent - 0.83).abs() < 0.01);
    // Max deflection (18 mm, 5 mm): anchored 17.0 / 5.00 mm, continuous 20.3 / 6.02 mm.
    for (eps, thesis, da, dc) in [(0.34, 18e-3, 17.02e-3, 20.29e-3), (0.72, 5e-3, 5.00e-3, 6.02e-3)] {
        let (x, y) = (run(eps, a).max_depth, run(eps, c).max_depth);
        assert!((x - da).abs() < 0.02e-3 && (y - dc).abs() < 0.02e-3, "eps {eps}: {x} {y}");
        assert!((x - thesis).abs() < (y - thesis).abs());
    }
    // eps 0.72 plastic deformation "in the order of 2.3 mm": the laws bracket it (1.54 / 2.83 mm).
    assert!(run(0.72, a).residual_max < 2.3e-3 && 2.3e-3 < run(0.72, c).residual_max);
}

#[test]
fn double_jump_onset_within_0_01_of_the_thesis_with_its_law() {
    // Thesis: eps ~ 0.835 (section 5.3.1). Anchored (default) 0.837; the continuous law 0.854.
    let o = SimOptions { duration: 2.0, ..SimOptions::default() };
    let on = |law| {
        let v = Variant { unloading: law, rule: params(0.5, law).rule, ..Variant::default() };
        onset(&v, Regime::DoubleJump, 0.80, 0.90, 6, 0.002, o).unwrap().unwrap()
    };
    let (a, c) = (on(UnloadingLaw::Anchored), on(UnloadingLaw::Continuous));
    assert!((a - 0.835).abs() < 0.01, "anchored onset {a}");
    assert!((c - 0.835).abs() > 0.01, "continuous onset {c}");
}

#[test]
fn the_flat_segment_is_the_deflection_reset_of_the_continuous_law() {
    // The continuous law reports the deflection from the surface the current impact started on: at
    // every unloading-to-loading switch (45.1 kN on the soft soil) it drops by the cycle's plastic
    // increment (5.2 mm): the flat 45 kN segment of the eps 0.34 loop. The anchored law's deflection is
    // the depth itself: continuous, and the loop closes (the same depth one cycle later).
    for law in [UnloadingLaw::Continuous, UnloadingLaw::Anchored] {
        let mut e = Engine::new(params(0.34, law), Mode::StandAlone, 33.0, 0.0).unwrap();
        for _ in 0..20000 {
            e.advance(1e-4).unwrap();
        }
        let (mut prev, mut worst, mut at) = (e.deflection(), 0.0f64, 0.0);
        let d0 = e.deflection();
        let period_steps = (1e4 / 33.0) as usize;
        let mut d_period = 0.0;
        for i in 0..3 * period_steps {
            let f0 = e.x[fmu_compaction::engine::F];
            e.advance(1e-4).unwrap();
            let d = e.deflection();
            if (d - prev).abs() > worst {
                (worst, at) = ((d - prev).abs(), f0);
            }
            prev = d;
            if i + 1 == period_steps {
                d_period = d;
            }
        }
        match law {
            UnloadingLaw::Continuous => {
                assert!((worst - 5.22e-3).abs() < 0.1e-3, "drop {worst}");
                assert!((at - 45.1e3).abs() < 1.5e3, "at {at} N");
            }
            UnloadingLaw::Anchored => {
                // The drum moves < 0.06 mm in 0.1 ms (0.5 m/s).
                assert!(worst < 0.06e-3, "step {worst}");
                // 303 steps are 0.9999 of a period: the depth repeats to the drum's travel in 0.003 ms.
                assert!((d_period - d0).abs() < 0.01e-3, "{d_period} vs {d0}");
            }
        }
    }
}
