//! Identifies the ride parameters the thesis omits and writes them into the data files and the
//! modal report: `cargo run --release -p fmu-ride --bin identify-ride [-- --starts N --seed S]`.
//! Deterministic for given arguments (seeded multi-start Nelder-Mead, see `fmu_ride::identify`).

use fmu_ride::identify;
use fmu_ride::params::{DataFile, Machine};
use std::path::PathBuf;

fn main() {
    if let Err(e) = run() {
        eprintln!("identify-ride: {e}");
        std::process::exit(1);
    }
}

fn run() -> Result<(), String> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let arg = |name: &str, default: u64| -> Result<u64, String> {
        match args.iter().position(|a| a == name) {
            Some(i) => args.get(i + 1).ok_or(format!("{name} needs a value"))?.parse().map_err(|e| format!("{name}: {e}")),
            None => Ok(default),
        }
    };
    let starts = arg("--starts", 24)? as usize;
    let seed = arg("--seed", 2631)?;
    let samples = arg("--samples", 2000)? as usize;
    // --report-only: keep the data files, recompute the group bounds and MODAL.md.
    let report_only = args.iter().any(|a| a == "--report-only");
    let cmd = format!("`cargo run --release -p fmu-ride --bin identify-ride -- --starts {starts} --seed {seed}`");
    let dir = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut fits = Vec::new();
    for machine in Machine::all() {
        let path = dir.join("data").join(format!("{}.toml", machine.key()));
        let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut data = DataFile::parse(&text)?;
        if !report_only {
            let (x, obj) = identify::fit(&data, machine, starts, seed)?;
            eprintln!("{}: objective {obj:.6}", machine.key());
            for (u, v) in identify::UNKNOWNS.iter().zip(&x) {
                eprintln!("  {} = {v:.4}", u.name);
            }
            identify::update_data(&mut data, &x, &cmd)?;
            let header = format!("Ride-model data of the {} compactor (fmu-ride). Every value carries its source.\nValues marked 'identified' are rewritten by {cmd}; edit the others by hand only with a source.", machine.key());
            std::fs::write(&path, data.to_toml(&header)).map_err(|e| format!("{}: {e}", path.display()))?;
        }
        let groups = identify::group_bounds(&data, machine, (starts / 3).max(2), seed)?;
        fits.push((machine, data, groups));
    }
    let md = identify::report(&cmd, &fits, samples)?;
    let path = dir.join("MODAL.md");
    std::fs::write(&path, md).map_err(|e| format!("{}: {e}", path.display()))?;
    eprintln!("wrote data/*.toml and {}", path.display());
    Ok(())
}
