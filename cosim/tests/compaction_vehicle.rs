//! The compaction scenario (Compaction.fmu coupled to Ride.fmu's 7-DOF chassis and Seat.fmu, the
//! drum-mount force fed back) against the compaction model's stand-alone mode, where the sprung
//! frame is the single mass m_1 - m_d on the drum mounts (the classic 1-D compactor model).
//!
//! The coupling effect: at 33 Hz the chassis behind the drum mounts is far above its own modes
//! (1.6-13 Hz) and acts almost as the inertial mass of the stand-alone frame, so the regime must be
//! the same and the peak soil force close; what differs is the frame's pitch and the mount force
//! held over each 1e-4 s step (first order, 0.04% in tests/compaction.rs). Measured: +0.18%,
//! -0.03%, +0.43% on the three soils; asserted within 2%.

mod common;
use common::*;
use cosim::system::System;

#[test]
fn compaction_under_the_vehicle_keeps_the_stand_alone_regime_and_peak_force() {
    let _ = (project_fmu("Compaction"), project_fmu("Ride"), project_fmu("Seat"));
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../harness/scenarios/compaction.toml");
    // 3 s as the stand-alone summary (its transients decay in < 1 s).
    // The ISO evaluation (which needs longer records) is cut off: only the drum is compared here.
    let full = std::fs::read_to_string(&path).unwrap();
    let text = full.split("[[output.evaluate]]").next().unwrap().replace("stop = 14.0", "stop = 3.0").replace("statistics_from = 5.0", "statistics_from = 1.0");
    assert!(text.contains("stop = 3.0"), "compaction.toml's stop time line changed: update this test");
    for (eps, regime) in [(0.34, 1.0), (0.72, 2.0), (0.87, 3.0)] {
        // The stand-alone model holds one soil column: compare with the stationary soil.
        let sets = [format!("compaction.eps={eps}"), "compaction.soil.model=0".to_string()];
        let system = System::parse_with(&text, &path, &sets).unwrap_or_else(|e| panic!("{e}"));
        let out = cosim::run::run(&system, None, false, false).unwrap_or_else(|e| panic!("{e}"));
        let time = out.recording.time();
        let force = out.recording.column("compaction.soil.force").unwrap();
        let regimes = out.recording.column("compaction.regime").unwrap();
        // The last half second (16 cycles), as the stand-alone summary's window.
        let peak = time.iter().zip(&force).filter(|(t, _)| **t >= 2.5).map(|(_, f)| *f).fold(0.0, f64::max);
        let alone = fmu_compaction::simulate_standalone(&fmu_compaction::baseline(eps).unwrap(), 33.0, Default::default()).unwrap();
        let ratio = peak / alone.peak_force;
        eprintln!("eps {eps}: regime {} (stand-alone {:?}), peak soil force {:.1} kN vs stand-alone {:.1} kN ({:+.2}%)", regimes.last().unwrap(), alone.regime, peak / 1e3, alone.peak_force / 1e3, 100.0 * (ratio - 1.0));
        assert_eq!(*regimes.last().unwrap(), regime, "eps {eps}: regime under the vehicle");
        assert!((ratio - 1.0).abs() < 0.02, "eps {eps}: peak soil force {peak} N under the vehicle vs {} N stand-alone", alone.peak_force);
    }
}

/// harness/scenarios/compaction-passes.toml: ten passes of the coupled vehicle with the rolling
/// drum over one lane, its per-pass figures from `[output.segments]`, against fmu-compaction's
/// stand-alone pass study on the same lane (`sim::passes`: the frame m_1 - m_d on the mounts
/// instead of the 7-DOF chassis, the same strip, speed, soil and summarised middle).
#[test]
fn passes_of_the_coupled_vehicle_follow_the_stand_alone_pass_study() {
    let _ = (project_fmu("Compaction"), project_fmu("Ride"), project_fmu("Seat"));
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../harness/scenarios/compaction-passes.toml");
    let system = System::load(&path).unwrap_or_else(|e| panic!("{e}"));
    let out = cosim::run::run(&system, None, false, false).unwrap_or_else(|e| panic!("{e}"));
    let seg = &out.summary.segments;
    assert_eq!(seg.len(), 10, "ten passes of 12 s in 120 s");
    let data = fmu_compaction::Data::load().unwrap();
    let plan = fmu_compaction::sim::PassPlan { eps0: 0.34, f_v: 33.0, speed: data.speed, length: 10.0, margin: 1.0, n: 10 };
    let alone = fmu_compaction::sim::passes(&fmu_compaction::baseline(0.34).unwrap(), data.rolling, plan).unwrap();
    let mean = |g: &cosim::segments::Segment, n: &str| g.mean[&format!("compaction.{n}")];
    let regime = |g: &cosim::segments::Segment| g.mode["compaction.regime"];
    for (g, a) in seg.iter().zip(&alone) {
        let e = &g.evaluation["seat.operator.a"];
        eprintln!(
            "pass {}: rut {:.2} mm (stand-alone {:.2}), eps {:.3}, regime {} ({:?}), CMV {:.1} ({:.1}), RMV {:.2} ({:.2}), k_b {:.1} MN/m ({:.1}); operator a_w {:.3} m/s2, A(8) {:.3}",
            g.value,
            1e3 * mean(g, "soil.rut_depth"),
            1e3 * a.rut,
            mean(g, "soil.eps"),
            regime(g),
            a.regime(),
            mean(g, "ccc.cmv"),
            a.cmv,
            mean(g, "ccc.rmv"),
            a.rmv,
            1e-6 * mean(g, "ccc.k_b"),
            1e-6 * a.k_b,
            e.a_w,
            e.a8.unwrap()
        );
    }
    // Every pass deepens the rut by less than the one before (the soil stiffens along its path).
    let ruts: Vec<f64> = seg.iter().map(|g| mean(g, "soil.rut_depth")).collect();
    let added: Vec<f64> = std::iter::once(ruts[0]).chain(ruts.windows(2).map(|w| w[1] - w[0])).collect();
    assert!(added.iter().all(|d| *d > 0.0) && added.windows(2).all(|w| w[1] < w[0]), "rut added per pass {added:?}");
    // The rut agrees with the stand-alone study's within 1% (measured: 0.1% at most; the rut
    // the drum leaves behind it, averaged over the middle, against the middle cells after the pass).
    for (r, a) in ruts.iter().zip(&alone) {
        assert!((r / a.rut - 1.0).abs() < 0.01, "pass {}: rut {r} vs stand-alone {}", a.pass, a.rut);
    }
    // The double jump shakes the operator more than the partial uplift before it (measured: a_w
    // 0.009 at pass 9, 0.026 at pass 10).
    let a_w = |k: usize| seg[k].evaluation["seat.operator.a"].a_w;
    assert!(a_w(9) > 2.0 * a_w(8), "operator a_w {} at pass 10 vs {} at pass 9", a_w(9), a_w(8));
    // The pass from which the drum double-jumps agrees with the stand-alone study's within one pass.
    let first_dj = |codes: Vec<f64>| codes.iter().position(|c| *c == 3.0).map(|i| i + 1);
    let ours = first_dj(seg.iter().map(regime).collect());
    let theirs = first_dj(alone.iter().map(|a| a.regime() as i32 as f64).collect());
    assert!(theirs.is_some() && ours.is_some_and(|o| o.abs_diff(theirs.unwrap()) <= 1), "double jump from pass {ours:?} vs stand-alone {theirs:?}");
}
