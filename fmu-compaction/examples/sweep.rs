use fmu_compaction::sim::SimOptions;
use fmu_compaction::sweep::*;
fn main() {
    let o = SimOptions::default();
    let t = std::time::Instant::now();
    let variants: Vec<(&str, Variant)> = vec![
        ("baseline", Variant::default()),
        ("A m1=6120 md=3280", Variant { m_1: Some(6120.0), m_d: Some(3280.0), ..Default::default() }),
        ("B m1=6160 md=3280", Variant { m_1: Some(6160.0), m_d: Some(3280.0), ..Default::default() }),
        ("C m1=7680 md=3280", Variant { m_1: Some(7680.0), m_d: Some(3280.0), ..Default::default() }),
        ("md -350", Variant { m_1: Some(6100.0-350.0), m_d: Some(3300.0-350.0), ..Default::default() }),
        ("md +650", Variant { m_1: Some(6100.0+650.0), m_d: Some(3300.0+650.0), ..Default::default() }),
        ("me 50%", Variant { moment_scale: 0.5, ..Default::default() }),
        ("me 200%", Variant { moment_scale: 2.0, ..Default::default() }),
        ("27 Hz", Variant { f_v: 27.0, ..Default::default() }),
        ("26 Hz", Variant { f_v: 26.0, ..Default::default() }),
        ("35 Hz", Variant { f_v: 35.0, ..Default::default() }),
    ];
    for (n, v) in variants {
        let b = boundaries(&v, 0.0025, o).unwrap();
        let r: Vec<String> = [0.4, 0.5, 0.6, 0.7].iter().map(|&e| { let s = run(&v, e, o).unwrap(); format!("{e}:{:?} dp {:.2} res {:.2}", s.regime, s.plastic_per_cycle*1e3, s.residual_max*1e3) }).collect();
        println!("{n}: {:?}  {}", b, r.join(" | "));
    }
    println!("{:?}", t.elapsed());
}
