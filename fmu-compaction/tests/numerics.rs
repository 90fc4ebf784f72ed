//! Numerics: the result is a property of the model, not of the solver settings or the step.

use fmu_compaction::engine::{Cycle, Engine, Mode};
use fmu_compaction::sim::SimOptions;
use fmu_compaction::*;

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-30)
}

#[test]
fn halving_the_internal_tolerance_changes_peaks_by_less_than_half_a_percent() {
    for eps in [0.34, 0.72, 0.87] {
        let p = baseline(eps).unwrap();
        let mut q = p;
        q.numerics = p.numerics.halved();
        let a = simulate_standalone(&p, 33.0, SimOptions::default()).unwrap();
        let b = simulate_standalone(&q, 33.0, SimOptions::default()).unwrap();
        assert_eq!(a.regime, b.regime);
        for (name, x, y) in [
            ("peak force", a.peak_force, b.peak_force),
            ("max depth", a.max_depth, b.max_depth),
            ("plastic per cycle", a.plastic_per_cycle, b.plastic_per_cycle),
            ("residual", a.residual_max, b.residual_max),
        ] {
            assert!(rel(x, y) < 0.005, "eps {eps} {name}: {x} vs {y}");
        }
    }
}

fn params(eps: f64, law: UnloadingLaw) -> Params {
    let mut p = baseline(eps).unwrap();
    p.unloading = law;
    p.rule = if law == UnloadingLaw::Continuous { PhaseRule::PlasticFlow } else { PhaseRule::DrumVelocity };
    p
}

fn last_cycles_of(p: Params, h: f64) -> Vec<Cycle> {
    let mut e = Engine::new(p, Mode::StandAlone, 33.0, 0.0).unwrap();
    let n = (2.1 / h).round() as usize;
    for _ in 0..n {
        e.advance(h).unwrap();
    }
    e.cycles[e.cycles.len() - 8..].to_vec()
}

fn last_cycles(eps: f64, h: f64) -> Vec<Cycle> {
    last_cycles_of(baseline(eps).unwrap(), h)
}

#[test]
fn results_do_not_depend_on_the_communication_step() {
    // 1 ms (not commensurate with the 30.3 ms period), 0.1 ms and one step per 7 ms: cycle-by-cycle
    // figures agree to 1e-6 relative (the event-time tolerance is 1e-9 periods). The thesis's double
    // jump (eps 0.87, anchored law) is not exactly periodic (deep peaks 1.013..1.029 F_cent from pair
    // to pair), so differences at the rounding level grow along the run: 1e-2 there (2.2e-3 found).
    for eps in [0.34, 0.72, 0.87] {
        let tol = if eps > 0.8 { 1e-2 } else { 1e-6 };
        let a = last_cycles(eps, 1e-3);
        let b = last_cycles(eps, 1e-4);
        let c = last_cycles(eps, 7e-3);
        for ((x, y), z) in a.iter().zip(&b).zip(&c) {
            assert!((x.t_end - y.t_end).abs() < 1e-9 && (x.t_end - z.t_end).abs() < 1e-9);
            for (u, v) in [(x.peak_force, y.peak_force), (x.peak_force, z.peak_force), (x.max_depth, y.max_depth), (x.max_depth, z.max_depth), (x.dp, y.dp), (x.dp, z.dp)] {
                assert!(rel(u, v) < tol, "eps {eps}: {u} vs {v}");
            }
        }
    }
}

#[test]
fn phase_switches_do_not_chatter() {
    // In steady state every switch is a single transversal crossing: exactly 2 switches per cycle in
    // continuous contact (L->U, U->L), 3 with one lift-off (L->U, U->H, H->L).
    let a = last_cycles(0.34, 1e-3);
    assert!(a.iter().all(|c| c.switches == 2 && c.liftoffs == 0), "{a:?}");
    let b = last_cycles(0.72, 1e-3);
    assert!(b.iter().all(|c| c.switches == 3 && c.liftoffs == 1 && c.landings == 1), "{b:?}");
    // Double jump: the pattern repeats every two cycles.
    let d = last_cycles(0.87, 1e-3);
    for k in 2..d.len() {
        assert_eq!(d[k].switches, d[k - 2].switches);
    }
    assert!(d.iter().all(|c| c.switches <= 4));
}

/// An independent path: the thesis's phase equations written out as scalar ODEs, integrated by
/// classical RK4 with a fixed 2 us step and switches at the first step that violates a phase
/// condition (no root finding, no matrix exponential).
/// `anchored`: the thesis's law (Eq 2.39 from static equilibrium, Eq 2.21 from the initial surface,
/// switches by the drum velocity); otherwise the continuous law with the plastic-flow rule.
fn rk4_reference(eps: f64, duration: f64, anchored: bool) -> (f64, f64, u32) {
    let p = baseline(eps).unwrap();
    let (m, so) = (p.machine, p.soil);
    let mf = m.m_1 - m.m_d;
    let w = 2.0 * std::f64::consts::PI * 33.0;
    let fc = m.eccentric_moment * w * w;
    let wgt = m.m_1 * m.g;
    let dstat = p.delta_stat();
    // y = [y_d, v_d, y_f, v_f, s, F, p]
    let mut y = [0.0, 0.0, 0.0, 0.0, wgt / so.k_se, wgt, wgt / so.k_sp];
    let mut phase = 2; // 1 loading, 2 unloading, 3 hop
    let rhs = |t: f64, y: &[f64; 7], phase: i32| -> [f64; 7] {
        let fm = k_mount(&m, y);
        let f_soil = if phase == 3 { 0.0 } else { y[5] };
        let ad = (-m.m_1 * m.g + fm + f_soil - fc * (w * t).sin()) / m.m_d;
        let af = -(m.k_d * (y[2] - y[0]) + m.c_d * (y[3] - y[1])) / mf;
        let (ds, df, dp) = match phase {
            1 => {
                let ds = (y[5] - so.k_se * y[4]) / so.c_se;
                let dp = -y[1] - ds;
                (ds, so.k_sp * dp, dp)
            }
            2 => (-y[1], -so.k_se * y[1] - so.c_se * ad, 0.0),
            _ => (-so.k_se * y[4] / so.c_se, 0.0, 0.0),
        };
        [y[1], ad, y[3], af, ds, df, dp]
    };
    fn k_mount(m: &Machine, y: &[f64; 7]) -> f64 {
        // dynamic part; the static frame weight is in the -m_1 g of the drum equation
        m.k_d * (y[2] - y[0]) + m.c_d * (y[3] - y[1])
    }
    let dt = 2e-6;
    let n = (duration / dt) as usize;
    let start_window = n - (8.0 / 33.0 / dt) as usize;
    let (mut peak, mut maxdepth, mut liftoffs) = (0.0f64, 0.0f64, 0u32);
    let mut p_load = y[6];
    for i in 0..n {
        let t = i as f64 * dt;
        let k1 = rhs(t, &y, phase);
        let add = |a: &[f64; 7], k: &[f64; 7], h: f64| -> [f64; 7] { std::array::from_fn(|j| a[j] + h * k[j]) };
        let k2 = rhs(t + dt / 2.0, &add(&y, &k1, dt / 2.0), phase);
        let k3 = rhs(t + dt / 2.0, &add(&y, &k2, dt / 2.0), phase);
        let k4 = rhs(t + dt, &add(&y, &k3, dt), phase);
        y = std::array::from_fn(|j| y[j] + dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]));
        let tn = t + dt;
        let p_stat = wgt / so.k_sp;
        let depth = dstat - y[0];
        if anchored {
            match phase {
                1 if y[5] < 0.0 => {
                    phase = 3;
                    y[5] = 0.0;
                    if i >= start_window {
                        liftoffs += 1;
                    }
                }
                1 if y[1] > 0.0 => {
                    phase = 2;
                    (y[6], y[4]) = (p_stat, depth - p_stat);
                    y[5] = so.k_se * y[4] - so.c_se * y[1];
                }
                2 if y[5] < 0.0 => {
                    phase = 3;
                    y[5] = 0.0;
                    if i >= start_window {
                        liftoffs += 1;
                    }
                }
                2 if y[1] < 0.0 => {
                    phase = 1;
                    (y[6], y[4]) = (y[5] / so.k_sp, depth - y[5] / so.k_sp);
                }
                3 if y[0] - dstat + y[6] + y[4] < -1e-10 => {
                    phase = 1;
                    (y[5], y[6], y[4]) = (0.0, 0.0, depth);
                }
                _ => {}
            }
            if i >= start_window {
                peak = peak.max(y[5]);
                maxdepth = maxdepth.max(depth);
            }
            continue;
        }
        match phase {
            1 => {
                let dp = rhs(tn, &y, 1)[6];
                if dp < 0.0 {
                    phase = 2;
                    y[5] = so.k_se * y[4] - so.c_se * y[1];
                }
            }
            2 => {
                if y[5] < 0.0 {
                    phase = 3;
                    y[5] = 0.0;
                    if i >= start_window {
                        liftoffs += 1;
                    }
                } else if rhs(tn, &y, 2)[5] > 0.0 {
                    phase = 1;
                    p_load = y[6];
                }
            }
            _ => {
                // Lift-off is tangential (gap and its rate start at 0): a 0.1 nm threshold keeps this
                // naive path from re-landing on rounding noise.
                if y[0] - dstat + y[6] + y[4] < -1e-10 {
                    phase = 1;
                    // The soil surface is where the drum landed (removes the late-detection overlap).
                    y[6] = dstat - y[0] - y[4];
                    p_load = y[6];
                }
            }
        }
        if i >= start_window {
            peak = peak.max(y[5]);
            maxdepth = maxdepth.max(dstat - y[0] - (p_load - wgt / so.k_sp));
        }
    }
    (peak, maxdepth, liftoffs)
}

#[test]
fn exact_solver_agrees_with_an_independent_rk4_integration() {
    // Peak force and max deflection over the last 8 cycles after 2.1 s agree within 0.5% (the RK4 path
    // switches up to 2 us late); lift-offs are counted identically.
    for (eps, law) in [0.34, 0.72, 0.87].into_iter().flat_map(|e| [(e, UnloadingLaw::Continuous), (e, UnloadingLaw::Anchored)]) {
        let (peak, depth, lo) = rk4_reference(eps, 2.1, law == UnloadingLaw::Anchored);
        let a = last_cycles_of(params(eps, law), 1e-3);
        let peak_e = a.iter().map(|c| c.peak_force).fold(0.0, f64::max);
        let depth_e = a.iter().map(|c| c.max_depth).fold(0.0, f64::max);
        let lo_e: u32 = a.iter().map(|c| c.liftoffs).sum();
        assert!(rel(peak, peak_e) < 0.005, "eps {eps} {law:?}: peak rk4 {peak} vs exact {peak_e}");
        assert!(rel(depth, depth_e) < 0.005, "eps {eps} {law:?}: depth rk4 {depth} vs exact {depth_e}");
        assert_eq!(lo, lo_e, "eps {eps} {law:?}");
    }
}
