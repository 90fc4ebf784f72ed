//! The four combinations of unloading law and phase rule against section 4.7 and the double-jump onset.
use fmu_compaction::sim::SimOptions;
use fmu_compaction::sweep::{self, Variant};
use fmu_compaction::{PhaseRule, Regime, UnloadingLaw};
fn main() {
    for unloading in [UnloadingLaw::Continuous, UnloadingLaw::Anchored] {
        for rule in [PhaseRule::PlasticFlow, PhaseRule::DrumVelocity] {
            if unloading == UnloadingLaw::Anchored && rule == PhaseRule::PlasticFlow { continue; }
            let v = Variant { unloading, rule, ..Variant::default() };
            print!("{unloading:?} {rule:?}:");
            for eps in [0.34, 0.72, 0.87] {
                let s = sweep::run(&v, eps, SimOptions::default()).unwrap();
                print!(" | eps {eps}: {:?} peak {:.1} kN ({:.0}%), min peak {:.0}%, depth {:.2} mm, resid {:.2} mm, dp {:.3} mm sub {:.2}", s.regime, s.peak_force / 1e3, 100.0 * s.peak_force / s.f_cent, 100.0 * s.peak_force_min / s.f_cent, s.max_depth * 1e3, s.residual_max * 1e3, s.plastic_per_cycle * 1e3, s.subharmonic_force);
            }
            let on = sweep::onset(&v, Regime::DoubleJump, 0.6, 0.95, 15, 0.002, SimOptions::default()).unwrap();
            let up = sweep::onset(&v, Regime::PartialUplift, 0.2, 0.95, 16, 0.002, SimOptions::default()).unwrap();
            println!(" | uplift {up:?} double jump {on:?}");
        }
    }
}
