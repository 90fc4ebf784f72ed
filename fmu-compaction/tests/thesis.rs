//! The three Table 4-6 soils against section 4.7 of the thesis, and the static equilibrium of Eq 2.25.
//! Thesis figures are read from its text ("about", "in the order of"); tolerances are stated per test.

use fmu_compaction::engine::{Engine, F, Mode, P, S, YD};
use fmu_compaction::sim::SimOptions;
use fmu_compaction::*;

fn run(eps: f64) -> Summary {
    simulate_standalone(&baseline(eps).unwrap(), 33.0, SimOptions::default()).unwrap()
}

#[test]
fn static_deflection_eq_2_25_matches_table_4_6_column() {
    // Table 4-6 prints delta_stat = 14.4 / 2.7 / 1.7 mm. With g = 9.81 Eq 2.25 gives 14.08 / 2.60 / 1.63 mm:
    // 2-4% below, as if the thesis used g = 10 m/s^2 (14.35 / 2.66 / 1.66 mm) and rounded up. 5% bound.
    let data = Data::load().unwrap();
    for pt in &data.soils.points {
        let p = data.params(pt.eps).unwrap();
        let d = p.delta_stat() * 1e3;
        assert!((d - pt.delta_stat_mm).abs() / pt.delta_stat_mm < 0.05, "eps {}: {d} mm vs {}", pt.eps, pt.delta_stat_mm);
        // eps of the tabulated stiffnesses (Eq 2.27) equals the printed eps to its rounding.
        assert!((p.soil.eps() - pt.eps).abs() < 5e-4);
    }
}

#[test]
fn without_excitation_the_drum_stays_at_static_equilibrium() {
    let mut p = baseline(0.72).unwrap();
    p.machine.eccentric_moment = 0.0;
    let mut e = Engine::new(p, Mode::StandAlone, 33.0, 0.0).unwrap();
    for _ in 0..100 {
        e.advance(0.01).unwrap();
    }
    let w = p.machine.m_1 * p.machine.g;
    // Balance of 60 kN terms: rounding leaves ~1e-10 m.
    assert!(e.x[YD].abs() < 1e-9, "y_d = {}", e.x[YD]);
    assert!((e.x[F] - w).abs() < 1e-6 * w);
    assert!((e.x[S] - w / p.soil.k_se).abs() < 1e-9);
    assert!((e.x[P] - w / p.soil.k_sp).abs() < 1e-9);
    assert!((e.depth() - p.delta_stat()).abs() < 1e-9);
}

#[test]
fn soft_soil_eps_034_continuous_contact() {
    let s = run(0.34);
    assert_eq!(s.regime, Regime::ContinuousContact);
    assert_eq!(s.liftoffs_per_cycle, 0.0);
    // "peak compaction force approaches 80 kN": 10% (reading of Figure 4-12(b)).
    assert!((s.peak_force - 80e3).abs() < 0.10 * 80e3, "peak {}", s.peak_force);
    // "max soil deflection in the order of 18 mm": ours is 20.3 mm (+13%). The thesis's soil springs
    // are re-anchored at static equilibrium every cycle (closed loop); ours keep the plastic flow of the
    // current loading (5.2 mm per cycle on this soft soil) in the deflection. 20% bound.
    assert!((s.max_depth - 18e-3).abs() < 0.20 * 18e-3, "max depth {}", s.max_depth);
    // 33 Hz oscillation only: no f_v/2 component.
    assert!(s.subharmonic_force < 0.02 && s.subharmonic_depth < 0.02);
}

#[test]
fn medium_soil_eps_072_partial_uplift() {
    let s = run(0.72);
    assert_eq!(s.regime, Regime::PartialUplift);
    assert_eq!(s.liftoffs_per_cycle, 1.0);
    // "peak compaction force approaches approximately 50% of the centrifugal force": +-5% of F_cent.
    assert!((s.peak_force / s.f_cent - 0.50).abs() < 0.05, "peak {}", s.peak_force / s.f_cent);
    // "max soil deflection in the order of 5 mm": ours 6.0 mm (+20%), same reason as eps = 0.34; 25% bound.
    assert!((s.max_depth - 5e-3).abs() < 0.25 * 5e-3, "max depth {}", s.max_depth);
    // "plastic deformation in the order of 2.3 mm", measured as in section 5.3 (deflection at the end
    // of unloading): ours 2.83 mm (+23%); 30% bound. The plastic increment of our soil state per cycle
    // (1.54 mm) is smaller: it excludes the static plastic set and the unrecovered elastic part.
    assert!((s.residual_max - 2.3e-3).abs() < 0.30 * 2.3e-3, "residual {}", s.residual_max);
    assert!((s.residual_max - s.residual_min).abs() < 1e-6);
    assert!(s.subharmonic_force < 0.02);
}

#[test]
fn dense_soil_eps_087_double_jump() {
    let s = run(0.87);
    assert_eq!(s.regime, Regime::DoubleJump);
    // Sub-harmonic at f_v/2 in force and displacement: the f_v/2 line is of the order of the f_v line
    // (0.80 and 0.79 here; a periodic 1-cycle motion gives < 0.01).
    assert!(s.subharmonic_force > 0.3, "force f/2 ratio {}", s.subharmonic_force);
    assert!(s.subharmonic_depth > 0.3, "depth f/2 ratio {}", s.subharmonic_depth);
    // Deep and shallow impact alternate: two peak forces and two plastic deformations.
    assert!(s.peak_force_min < 0.6 * s.peak_force);
    assert!(s.plastic_min < 0.6 * s.plastic_max);
    // "The peak compaction force approaches the centrifugal force": ours 0.83 F_cent; bound 0.75..1.1.
    let r = s.peak_force / s.f_cent;
    assert!((0.75..1.1).contains(&r), "peak / F_cent = {r}");
}
