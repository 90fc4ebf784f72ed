use fmu_compaction::*;
use fmu_compaction::sim::SimOptions;

fn main() {
    for eps in [0.34, 0.5, 0.6, 0.72, 0.8, 0.83, 0.84, 0.87, 0.9] {
        let p = baseline(eps).unwrap();
        let s = simulate_standalone(&p, 33.0, SimOptions::default()).unwrap();
        println!("eps {eps}: {:?} peak {:.1} kN ({:.2} Fc) min {:.1} depth {:.2} mm dstat {:.2} dp {:.3}/{:.3}/{:.3} mm resid {:.3}/{:.3} contact {:.2} lo {:.2} sub {:.3} {:.3}",
          s.regime, s.peak_force/1e3, s.peak_force/s.f_cent, s.peak_force_min/1e3, s.max_depth*1e3, s.delta_stat*1e3, s.plastic_per_cycle*1e3, s.plastic_min*1e3, s.plastic_max*1e3, s.residual_min*1e3, s.residual_max*1e3, s.contact_fraction, s.liftoffs_per_cycle, s.subharmonic_force, s.subharmonic_depth);
    }
}
