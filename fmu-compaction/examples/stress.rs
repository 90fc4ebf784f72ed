//! Runs the engine over a grid of soils, moments and frequencies and reports any step error.
use fmu_compaction::*;
use fmu_compaction::engine::{Engine, Mode};
fn main() {
    let mut fails = 0; let mut n = 0;
    let t = std::time::Instant::now();
    for eps in [0.05, 0.2, 0.4, 0.6, 0.75, 0.85, 0.9, 0.95, 0.97] {
        for scale in [0.0, 0.1, 0.5, 1.0, 2.0, 4.0, 10.0] {
            for f in [5.0, 15.0, 26.0, 33.0, 50.0, 100.0] {
                let mut p = baseline(eps).unwrap();
                p.machine.eccentric_moment *= scale;
                let mut e = Engine::new(p, Mode::StandAlone, f, 0.0).unwrap();
                n += 1;
                for i in 0..1000 {
                    if let Err(m) = e.advance(1e-3) { println!("{eps} {scale} {f}: step {i}: {m}"); fails += 1; break; }
                }
            }
        }
    }
    println!("{fails} of {n} failed, {:?}", t.elapsed());
}
