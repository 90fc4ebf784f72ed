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
