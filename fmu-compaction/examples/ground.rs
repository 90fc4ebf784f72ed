//! drum.z with ground following on the three soils: mean and range over the last 16 cycles.
use fmi2_slave::Model;
use fmu_compaction::CompactionFmu;
fn main() {
    for eps in [0.34, 0.72, 0.87] {
        let mut m = CompactionFmu::default();
        m.eps = eps;
        m.initialize(0.0).unwrap();
        let vars = CompactionFmu::variables();
        let z = vars.iter().find(|v| v.name == "drum.z").unwrap();
        let mut zs = Vec::new();
        for i in 0..21000 {
            m.do_step(i as f64 * 1e-4, 1e-4).unwrap();
            if i >= 21000 - 4848 { zs.push(z.value_f64(&m)); }
        }
        let (lo, hi) = zs.iter().fold((f64::MAX, f64::MIN), |(l, u), &z| (l.min(z), u.max(z)));
        println!("eps {eps}: drum.z mean {:.3} mm, range {:.3} .. {:.3} mm", 1e3 * zs.iter().sum::<f64>() / zs.len() as f64, lo * 1e3, hi * 1e3);
    }
}
