//! Per-table rms ln(ours/thesis) and every cell with the committed calibration (or the one in
//! the file given as argument): the before/after figures of a model change.
//! `cargo run --release -p reproduction --example table_rms [-- calibration.toml] [--cells]`
use reproduction::tables::Inputs;

fn main() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let cal = match args.iter().find(|a| a.ends_with(".toml")) {
        Some(f) => fmu_ride::calibration::Calibration::parse(&std::fs::read_to_string(f).map_err(|e| e.to_string())?)?,
        None => fmu_ride::calibration::Calibration::committed()?,
    };
    let base = Inputs::identified(reproduction::thesis::Thesis::embedded()?)?;
    let inp = base.calibrated(&cal.x);
    if args.iter().any(|a| a == "--time") {
        // The calibration's inner loop: the objective on its coarse grid, per table.
        reproduction::linear::GRID_DIVISOR.store(8, std::sync::atomic::Ordering::Relaxed);
        let reps = 10;
        let t0 = std::time::Instant::now();
        let mut j = 0.0;
        for _ in 0..reps {
            j = reproduction::calibrate::objective_of(&reproduction::calibrate::target_tables(&inp)?);
        }
        println!("objective (coarse) {j:.6}: {:.1} ms per evaluation", 1e3 * t0.elapsed().as_secs_f64() / reps as f64);
        for id in reproduction::calibrate::TARGET_IDS.iter().chain(&["5-4"]) {
            let t0 = std::time::Instant::now();
            for _ in 0..reps {
                reproduction::calibrate::single_table(&inp, id)?;
            }
            println!("  {id}: {:.1} ms", 1e3 * t0.elapsed().as_secs_f64() / reps as f64);
        }
        return Ok(());
    }
    let tables = reproduction::linear_tables(&inp)?;
    let fit = reproduction::calibrate::target_tables(&inp)?;
    println!("objective {:.5}", reproduction::calibrate::objective_of(&fit));
    println!("{}", tables.iter().map(|t| format!("{} {:.3}", t.id, t.rms_log().unwrap_or(f64::NAN))).collect::<Vec<_>>().join(", "));
    if args.iter().any(|a| a == "--cells") {
        for t in &tables {
            for r in &t.rows {
                println!("{} | {} | {} | {:.6} | {:+.1}%", t.id, r.label, r.thesis, r.ours.unwrap_or(f64::NAN), 100.0 * r.deviation().unwrap_or(f64::NAN));
            }
        }
    }
    Ok(())
}
