//! Where the force peak (end of loading) falls relative to the drum's lowest point, in degrees of the
//! vibrator cycle (positive: the peak comes first).
use fmu_compaction::engine::{Engine, Mode, Phase, VD};
use fmu_compaction::*;
fn main() {
    for eps in [0.34, 0.72, 0.87] {
        let mut e = Engine::new(baseline(eps).unwrap(), Mode::StandAlone, 33.0, 0.0).unwrap();
        for _ in 0..2000 { e.advance(1e-3).unwrap(); }
        e.log = Some(Vec::new());
        let mut lows = Vec::new();
        let mut v_prev = e.x[VD];
        for _ in 0..60000 {
            e.advance(1e-6).unwrap();
            if v_prev < 0.0 && e.x[VD] >= 0.0 { lows.push(e.t); }
            v_prev = e.x[VD];
        }
        let peaks: Vec<f64> = e.log.as_ref().unwrap().iter().filter(|s| s.from == Phase::Loading && s.to == Phase::Unloading).map(|s| s.t).collect();
        let d: Vec<String> = peaks.iter().map(|tp| {
            let tl = lows.iter().min_by(|a, b| (*a - tp).abs().partial_cmp(&(*b - tp).abs()).unwrap()).unwrap();
            format!("{:.1}", (tl - tp) * 33.0 * 360.0)
        }).collect();
        println!("eps {eps}: force peak before the nearest lowest point by {} deg", d.join(", "));
    }
}
