//! A rolling drum from loose soil: mean drum height and rut depth per second, patch soil.
//! Arguments: speed (m/s), compaction.kappa_medium, compaction.kappa_dense.
use fmu_compaction::engine::{Engine, Mode, P, YD};
fn main() {
    let args: Vec<f64> = std::env::args().skip(1).map(|s| s.parse().unwrap()).collect();
    let speed = *args.first().unwrap_or(&0.83);
    let (km, kd) = (*args.get(1).unwrap_or(&0.10), *args.get(2).unwrap_or(&0.20));
    let p = fmu_compaction::baseline(0.34).unwrap();
    let mut geo = fmu_compaction::Data::load().unwrap().rolling;
    (geo.path.points[1].0, geo.path.points[2].0) = (km, kd);
    let mut e = Engine::new(p, Mode::StandAlone, 33.0, 0.0).unwrap().rolling(geo, 0.0, speed).unwrap();
    let h = 1e-3;
    for sec in 0..12 {
        let (mut sum, mut n) = (0.0, 0);
        for _ in 0..1000 {
            e.advance(h).unwrap();
            sum += e.x[YD];
            n += 1;
        }
        let st = e.strip.as_ref().unwrap();
        let r = e.regime;
        println!("t {:2} s: mean y_d {:8.3} mm, P {:.3} mm, rut {:.3} mm, a {:.0} mm, eps {:.3}, x {:.2} m, regime {r:?}, peak {:.0} kN", sec + 1, 1e3 * sum / n as f64, 1e3 * e.x[P], 1e3 * st.rut_behind(e.half_patch, speed), 1e3 * e.half_patch, e.params.soil.eps(), st.x, e.cycles.last().unwrap().peak_force / 1e3);
    }
}
