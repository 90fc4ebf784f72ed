//! The three Table 4-6 soils under both phase rules.
use fmu_compaction::sim::SimOptions;
use fmu_compaction::*;
fn main() {
    for rule in [PhaseRule::PlasticFlow, PhaseRule::DrumVelocity] {
        for eps in [0.34, 0.5, 0.6, 0.72, 0.8, 0.85, 0.87] {
            let mut p = baseline(eps).unwrap();
            p.rule = rule;
            let s = simulate_standalone(&p, 33.0, SimOptions::default()).unwrap();
            println!("{rule:?} eps {eps}: {:?} peak {:.1} kN ({:.2} Fc) depth {:.2} mm dp {:.2} resid {:.2}/{:.2} mm sub {:.2}", s.regime, s.peak_force / 1e3, s.peak_force / s.f_cent, s.max_depth * 1e3, s.plastic_per_cycle * 1e3, s.residual_min * 1e3, s.residual_max * 1e3, s.subharmonic_force);
        }
    }
}
