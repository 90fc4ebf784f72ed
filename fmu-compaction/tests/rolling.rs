//! The rolling drum over a soil strip (issue 16): a steady oscillation about a steady rut, independent of
//! run length and communication step, with the strip in the FMU state.

use fmi2_slave::{Access, Model};
use fmu_compaction::engine::{Engine, Mode, YD};
use fmu_compaction::strip::CompactionPath;
use fmu_compaction::*;

type M = CompactionFmu;

fn set(m: &mut M, name: &str, x: f64) {
    let v = M::variables().into_iter().find(|v| v.name == name).unwrap_or_else(|| panic!("{name}"));
    v.check_range(x).unwrap();
    match v.access {
        Access::Real { set: Some(s), .. } => s(m, x),
        Access::Integer { set: Some(s), .. } => s(m, x as i32),
        Access::Boolean { set: Some(s), .. } => s(m, x != 0.0),
        _ => panic!("{name} is not settable"),
    }
}

fn get(m: &M, name: &str) -> f64 {
    M::variables().iter().find(|x| x.name == name).unwrap_or_else(|| panic!("{name}")).value_f64(m)
}

fn rolling(eps: f64) -> M {
    let mut m = M::default();
    set(&mut m, "eps", eps);
    m.initialize(0.0).unwrap();
    m
}

/// Mean drum.z over successive 1 s windows, and the run's end state.
fn windows(m: &mut M, h: f64, seconds: usize) -> Vec<f64> {
    let n = (1.0 / h).round() as usize;
    let mut out = Vec::new();
    let mut t = 0.0;
    for _ in 0..seconds {
        let mut sum = 0.0;
        for _ in 0..n {
            m.do_step(t, h).unwrap();
            t += h;
            sum += m.engine().x[YD];
        }
        out.push(sum / n as f64);
    }
    out
}

#[test]
fn mean_drum_height_converges_over_successive_seconds() {
    // At 3 km/h a vibrator cycle travels 2.525 cells, so the strip's cell pattern under the drum repeats
    // every 99 cycles (3 s): the 1 s means then repeat every three windows. They differ by < 0.05 mm
    // (3% of the free amplitude m_v e / m_d = 1.7 mm; the stationary continuous law sinks 5.2 mm per
    // cycle), and the means over the 3 s periods agree to 1e-7 m (4e-8 found): no drift.
    for eps in [0.34, 0.72] {
        let mut m = rolling(eps);
        let w = windows(&mut m, 1e-3, 8);
        for k in 3..w.len() {
            assert!((w[k] - w[k - 1]).abs() < 0.05e-3, "eps {eps}: windows {w:?}");
        }
        let (a, b) = (w[2..5].iter().sum::<f64>() / 3.0, w[5..8].iter().sum::<f64>() / 3.0);
        assert!((a - b).abs() < 1e-7, "eps {eps}: 3 s means {a} vs {b}");
    }
}

/// Mean plastic set of the cells in [x0, x1], m.
fn rut(m: &M, x0: f64, x1: f64) -> f64 {
    let st = m.engine().strip.as_ref().unwrap();
    let dx = st.geo.cell;
    let (i0, i1) = ((x0 / dx) as i64, (x1 / dx) as i64);
    (i0..i1).map(|i| st.cell(i).d).sum::<f64>() / (i1 - i0) as f64
}

#[test]
fn rut_depth_does_not_depend_on_the_run_length_after_the_transient() {
    // The rut over the last metre behind the drum after 4 s and after 8 s (3.3 and 6.7 m of travel)
    // agree to 0.1%; the first half metre (the start transient) is deeper or shallower.
    for eps in [0.34, 0.72] {
        let (mut a, mut b) = (rolling(eps), rolling(eps));
        windows(&mut a, 1e-3, 4);
        windows(&mut b, 1e-3, 8);
        let back = |m: &M| {
            let x = m.engine().strip.as_ref().unwrap().x - m.engine().half_patch;
            rut(m, x - 1.0, x - 0.1)
        };
        let (ra, rb) = (back(&a), back(&b));
        assert!(ra > 1e-3, "eps {eps}: rut {ra}");
        assert!((ra - rb).abs() < 1e-3 * rb, "eps {eps}: rut {ra} after 4 s vs {rb} after 8 s");
        assert!((get(&b, "soil.rut_depth") - rb).abs() < 0.05 * rb, "output {} vs {rb}", get(&b, "soil.rut_depth"));
    }
}

#[test]
fn results_do_not_depend_on_the_communication_step() {
    // Strip updates happen at located events (end of plastic flow, end of vibrator cycle), not at
    // communication points: 1 ms, 0.1 ms, 7 ms and 1/8 period (the pass study's step) give the same
    // cycles, the same strip, compaction-meter values and regime to 1e-6. The 1/8 period step ends
    // on the acceleration sampling grid, where a step ending a rounding error short of a grid point
    // once skipped it (CMV up to 146 instead of 3.5 in the pass study's third pass, measured).
    let run = |h: f64| {
        let mut m = rolling(0.34);
        let n = (2.1 / h).floor() as usize;
        for i in 0..n {
            m.do_step(i as f64 * h, h).unwrap();
        }
        // The last step ends at 2.1 s too (the 1/8 period step does not divide it).
        let rest = 2.1 - n as f64 * h;
        if rest > 1e-9 {
            m.do_step(n as f64 * h, rest).unwrap();
        }
        m
    };
    let (a, b, c, d) = (run(1e-3), run(1e-4), run(7e-3), run(1.0 / (8.0 * 33.0)));
    for o in [&b, &c, &d] {
        let (ea, eo) = (a.engine(), o.engine());
        let close = |x: f64, y: f64| (x - y).abs() <= 1e-6 * x.abs();
        assert!(close(ea.ccc.cmv, eo.ccc.cmv) && close(ea.ccc.rmv, eo.ccc.rmv) && close(ea.ccc.k_b, eo.ccc.k_b), "{:?} vs {:?}", ea.ccc, eo.ccc);
        assert_eq!(ea.regime, eo.regime);
        for (x, y) in ea.cycles.iter().rev().take(8).zip(eo.cycles.iter().rev().take(8)) {
            assert!((x.peak_force - y.peak_force).abs() < 1e-6 * x.peak_force, "{} vs {}", x.peak_force, y.peak_force);
            assert!((x.t_end - y.t_end).abs() < 1e-9);
        }
        let (sa, so) = (ea.strip.as_ref().unwrap(), eo.strip.as_ref().unwrap());
        assert!((sa.x - so.x).abs() < 1e-9);
        let worst = (0..170).map(|i| (sa.cell(i).d - so.cell(i).d).abs()).fold(0.0, f64::max);
        assert!(worst < 1e-6 * 0.02, "cells differ by {worst} m");
    }
}

#[test]
fn state_save_and_restore_is_bit_exact_with_the_strip() {
    let mut m = rolling(0.34);
    windows(&mut m, 1e-3, 1);
    let bytes = postcard::to_allocvec(&m).unwrap();
    let mut copy: M = postcard::from_bytes(&bytes).unwrap();
    assert_eq!(copy.engine().strip, m.engine().strip);
    for i in 0..500 {
        m.do_step(1.0 + i as f64 * 1e-3, 1e-3).unwrap();
        copy.do_step(1.0 + i as f64 * 1e-3, 1e-3).unwrap();
    }
    for name in ["drum.z", "soil.force", "soil.rut_depth", "soil.compaction", "drum.x"] {
        assert_eq!(get(&m, name).to_bits(), get(&copy, name).to_bits(), "{name}");
    }
    assert_eq!(copy.engine().strip, m.engine().strip);
}

#[test]
fn a_long_pass_keeps_only_the_window_in_memory() {
    // 5 m/s for 12 s (60 m) with a 5 m window: never more than 2 x 5 m / 1 cm + 1 cells.
    let mut m = M::default();
    set(&mut m, "strip.window", 5.0);
    set(&mut m, "travel.speed", 5.0);
    m.initialize(0.0).unwrap();
    let mut most = 0;
    for i in 0..12000 {
        m.do_step(i as f64 * 1e-3, 1e-3).unwrap();
        most = most.max(m.engine().strip.as_ref().unwrap().cells.len());
    }
    assert!((get(&m, "drum.x") - 60.0).abs() < 1e-9);
    assert_eq!(most, 1001);
}

#[test]
fn standing_on_a_uniform_strip_is_the_stationary_continuous_model() {
    // Speed 0 and a compaction path that does not stiffen: the rolling model must reduce exactly to the
    // stationary soil column with the continuous unloading law (to 1e-6: the path gives the stiffnesses
    // back through exp(ln k), a rounding apart).
    let mut p = baseline(0.34).unwrap();
    p.unloading = UnloadingLaw::Continuous;
    p.rule = PhaseRule::PlasticFlow;
    let (ksp, kse) = (p.soil.k_sp, p.soil.k_se);
    let mut geo = Data::load().unwrap().rolling;
    geo.path = CompactionPath { points: [(0.0, ksp, kse), (0.1, ksp, kse), (0.2, ksp, kse)] };
    let mut a = Engine::new(p, Mode::StandAlone, 33.0, 0.0).unwrap();
    let mut b = Engine::new(p, Mode::StandAlone, 33.0, 0.0).unwrap().rolling(geo, 0.0, 0.0).unwrap();
    for _ in 0..1000 {
        a.advance(1e-3).unwrap();
        b.advance(1e-3).unwrap();
    }
    for (x, y) in a.cycles.iter().zip(&b.cycles) {
        assert!((x.peak_force - y.peak_force).abs() < 1e-6 * x.peak_force, "{} vs {}", x.peak_force, y.peak_force);
        assert!((x.dp - y.dp).abs() < 1e-6 * x.dp.abs(), "{} vs {}", x.dp, y.dp);
    }
    // Travelling on the same strip stops the sinking: the plastic set per cycle falls to the renewal's.
    let mut c = Engine::new(p, Mode::StandAlone, 33.0, 0.0).unwrap().rolling(geo, 0.0, 0.8333).unwrap();
    for _ in 0..3000 {
        c.advance(1e-3).unwrap();
    }
    assert!(c.cycles.last().unwrap().dp.abs() < 1e-3 * a.cycles.last().unwrap().dp, "{}", c.cycles.last().unwrap().dp);
}
