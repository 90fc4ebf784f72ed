//! CCC values on the three Table 4-6 soils, stationary (both laws).
use fmu_compaction::engine::{Engine, Mode};
use fmu_compaction::*;
fn main() {
    for law in [UnloadingLaw::Anchored, UnloadingLaw::Continuous] {
        for eps in [0.34, 0.5, 0.72, 0.8, 0.87] {
            let mut p = baseline(eps).unwrap();
            p.unloading = law;
            p.rule = if law == UnloadingLaw::Continuous { PhaseRule::PlasticFlow } else { PhaseRule::DrumVelocity };
            let mut e = Engine::new(p, Mode::StandAlone, 33.0, 0.0).unwrap();
            for _ in 0..3000 { e.advance(1e-3).unwrap(); }
            println!("{law:?} eps {eps}: CMV {:.2} RMV {:.3} k_b {:.1} MN/m (k_se {:.1})", e.ccc.cmv, e.ccc.rmv, e.ccc.k_b / 1e6, p.soil.k_se / 1e6);
        }
    }
}
