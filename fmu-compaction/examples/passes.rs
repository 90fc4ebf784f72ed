//! Pass-to-pass compaction: N passes forward and back over a 10 m strip at 3 km/h from loose soil.
use fmu_compaction::*;
fn main() {
    let d = Data::load().unwrap();
    let n: u32 = std::env::args().nth(1).map_or(8, |s| s.parse().unwrap());
    let p = baseline(0.34).unwrap();
    let r = sim::passes(&p, d.rolling, sim::PassPlan { eps0: 0.34, f_v: 33.0, speed: d.speed, length: 10.0, margin: 1.0, n }).unwrap();
    println!("| pass | rut, mm | added, mm | strain | eps | regime | continuous / uplift / double jump / chaotic | peak, kN | CMV | RMV | k_b, MN/m |");
    for s in r {
        println!("| {} | {:.2} | {:.2} | {:.4} | {:.3} | {:?} | {:.2} / {:.2} / {:.2} / {:.2} | {:.0} | {:.1} | {:.2} | {:.1} |", s.pass, s.rut * 1e3, s.rut_added * 1e3, s.kappa, s.eps, s.regime(), s.regime_share[1], s.regime_share[2], s.regime_share[3], s.regime_share[4], s.peak_force / 1e3, s.cmv, s.rmv, s.k_b / 1e6);
    }
}
