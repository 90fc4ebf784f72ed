//! Compaction.fmu's own cost per step through the Model interface (what the FMU's doStep runs), at the
//! compaction scenario's 1e-4 s step: stationary and rolling, stand-alone and coupled. Best of 3 runs.
use fmi2_slave::Model;
use fmu_compaction::CompactionFmu;
/// `speed MODEL MODE SECONDS` runs one configuration once (for callgrind: instructions per step are the
/// difference of two run lengths over the difference of their steps).
fn main() {
    let args: Vec<f64> = std::env::args().skip(1).map(|a| a.parse().expect("numbers")).collect();
    let (configs, runs, secs) = if args.len() == 3 { (vec![(args[0] as i32, args[1] as i32, 1e-4)], 1, args[2]) } else { (vec![(0, 0, 1e-4), (0, 1, 1e-4), (1, 0, 1e-4), (1, 1, 1e-4), (1, 1, 1e-3)], 3, 3.0) };
    for (model, mode, h) in configs {
        let mut best = f64::INFINITY;
        for _ in 0..runs {
            let mut m = CompactionFmu::default();
            m.mode = mode;
            m.soil_model = model;
            m.initialize(0.0).unwrap();
            let n = (secs / h) as usize;
            let t = std::time::Instant::now();
            for i in 0..n {
                // Coupled: a mount force that changes every step, as Ride.fmu's does.
                m.mount_force_in = if mode == 1 { 1e3 * (i as f64 * 0.37).sin() } else { 0.0 };
                m.do_step(i as f64 * h, h).unwrap();
            }
            best = best.min(t.elapsed().as_secs_f64() / n as f64);
        }
        println!("soil.model {model} mode {mode} h {h}: {:.2} us/step", best * 1e6);
    }
}
