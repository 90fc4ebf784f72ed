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

// The default is the thesis's unloading law (Eq 2.39 anchored at static equilibrium, tests/laws.rs
// for the comparison with the continuous law).

#[test]
fn soft_soil_eps_034_continuous_contact() {
    let s = run(0.34);
    assert_eq!(s.regime, Regime::ContinuousContact);
    assert_eq!(s.liftoffs_per_cycle, 0.0);
    // "max soil deflection in the order of 18 mm": ours 17.0 mm (-5%); 10% bound (reading of Figure 4-12(a)).
    assert!((s.max_depth - 18e-3).abs() < 0.10 * 18e-3, "max depth {}", s.max_depth);
    // "peak compaction force approaches 80 kN ... approximately 30% of the centrifugal force": the
    // loading ends at 73.7 kN and Eq 2.39 starts the unloading at 96.6 kN (39% F_cent, +21%), the peak
    // of the printed law; tests/laws.rs checks that 80 kN lies between the two.
    assert!((s.peak_force / s.f_cent - 0.39).abs() < 0.01, "peak {}", s.peak_force / s.f_cent);
    // 33 Hz oscillation only: no f_v/2 component.
    assert!(s.subharmonic_force < 0.02 && s.subharmonic_depth < 0.02);
}

#[test]
fn medium_soil_eps_072_partial_uplift() {
    let s = run(0.72);
    assert_eq!(s.regime, Regime::PartialUplift);
    assert_eq!(s.liftoffs_per_cycle, 1.0);
    // "peak compaction force approaches approximately 50% of the centrifugal force": ours 55.5%; the
    // figure is read to about 10% of its value: bound 0.45..0.56.
    assert!((0.45..0.56).contains(&(s.peak_force / s.f_cent)), "peak {}", s.peak_force / s.f_cent);
    // "max soil deflection in the order of 5 mm": ours 5.00 mm; 5% bound.
    assert!((s.max_depth - 5e-3).abs() < 0.05 * 5e-3, "max depth {}", s.max_depth);
    // "plastic deformation in the order of 2.3 mm" (section 5.3 measure): ours 1.54 mm (-33%); the
    // continuous law gives 2.83 mm (+23%): the two laws bracket it (tests/laws.rs).
    assert!((s.residual_max - 1.54e-3).abs() < 0.05e-3, "residual {}", s.residual_max);
    assert!(s.subharmonic_force < 0.02);
}

#[test]
fn dense_soil_eps_087_double_jump() {
    let s = run(0.87);
    assert_eq!(s.regime, Regime::DoubleJump);
    // Sub-harmonic at f_v/2 in force and displacement: the f_v/2 line is of the order of the f_v line
    // (a periodic 1-cycle motion gives < 0.01).
    assert!(s.subharmonic_force > 0.3, "force f/2 ratio {}", s.subharmonic_force);
    assert!(s.subharmonic_depth > 0.3, "depth f/2 ratio {}", s.subharmonic_depth);
    // Deep and shallow impact alternate: two peak forces (103% and 11% of F_cent).
    assert!(s.peak_force_min < 0.2 * s.peak_force);
    // "The peak compaction force approaches the centrifugal force": ours 1.03 F_cent; 5% bound.
    let r = s.peak_force / s.f_cent;
    assert!((r - 1.0).abs() < 0.05, "peak / F_cent = {r}");
}
