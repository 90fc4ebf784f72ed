//! Wall time of 3 s of simulated time through the Model interface at 0.1 ms and 1 ms steps.
use fmi2_slave::Model;
use fmu_compaction::CompactionFmu;
fn main() {
    for (mode, h) in [(0, 1e-4), (1, 1e-4), (0, 1e-3)] {
        let mut m = CompactionFmu::default();
        m.mode = mode;
        m.initialize(0.0).unwrap();
        let t = std::time::Instant::now();
        let n = (3.0 / h) as usize;
        for i in 0..n { m.mount_force_in = 0.0; m.do_step(i as f64 * h, h).unwrap(); }
        println!("mode {mode} h {h}: {:?}", t.elapsed());
    }
}
