//! Prints how much the steady-state figures change when the internal tolerance is halved.
use fmu_compaction::sim::SimOptions;
use fmu_compaction::*;
fn main() {
    for eps in [0.34, 0.72, 0.87] {
        let p = baseline(eps).unwrap();
        let mut q = p;
        q.numerics = p.numerics.halved();
        let a = simulate_standalone(&p, 33.0, SimOptions::default()).unwrap();
        let b = simulate_standalone(&q, 33.0, SimOptions::default()).unwrap();
        println!("eps {eps}: peak {:.2e} depth {:.2e} dp {:.2e} residual {:.2e}", (a.peak_force - b.peak_force).abs() / a.peak_force, (a.max_depth - b.max_depth).abs() / a.max_depth, (a.plastic_per_cycle - b.plastic_per_cycle).abs() / a.plastic_per_cycle, (a.residual_max - b.residual_max).abs() / a.residual_max);
    }
}
