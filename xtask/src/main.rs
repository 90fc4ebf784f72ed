//! Project tasks. `cargo xtask fmu [--install] [NAME...]` builds the FMUs' shared libraries in
//! release mode and packages each into target/fmu/<Name>.fmu (modelDescription.xml and
//! documentation generated from the model's variable table by fmi2-slave); `--install` also
//! copies them into the data directory an installed `harness` searches
//! ($XDG_DATA_HOME/harness/fmu, default ~/.local/share/harness/fmu).

use fmi2_slave::Model;
use fmi2_slave::package::write_fmu;
use std::path::{Path, PathBuf};
use std::process::{Command, ExitCode};

/// One packaged FMU: the cargo package of its cdylib, the library's file stem, and the writer.
struct Fmu {
    name: &'static str,
    package: &'static str,
    library: &'static str,
    write: fn(&Path, &Path) -> Result<PathBuf, String>,
}

fn fmus() -> Vec<Fmu> {
    vec![
        Fmu { name: fmu_seat::SeatFmu::NAME, package: "fmu-seat-export", library: "seat_fmu", write: write_fmu::<fmu_seat::SeatFmu> },
        Fmu { name: fmu_ride::RideFmu::NAME, package: "fmu-ride-export", library: "ride_fmu", write: write_fmu::<fmu_ride::RideFmu> },
        Fmu { name: fmu_terrain::TerrainFmu::NAME, package: "fmu-terrain-export", library: "terrain_fmu", write: write_fmu::<fmu_terrain::TerrainFmu> },
        Fmu { name: fmu_signal::SignalFmu::NAME, package: "fmu-signal-export", library: "signal_fmu", write: write_fmu::<fmu_signal::SignalFmu> },
        Fmu { name: fmu_compaction::CompactionFmu::NAME, package: "fmu-compaction-export", library: "compaction_fmu", write: write_fmu::<fmu_compaction::CompactionFmu> },
    ]
}

fn target_dir() -> PathBuf {
    std::env::var_os("CARGO_TARGET_DIR").map(PathBuf::from).unwrap_or_else(|| Path::new(env!("CARGO_MANIFEST_DIR")).join("../target"))
}

fn package(args: &[String]) -> Result<(), String> {
    let install = args.iter().any(|a| a == "--install");
    let selected: Vec<String> = args.iter().filter(|a| *a != "--install").cloned().collect();
    let selected = &selected[..];
    let all = fmus();
    let chosen: Vec<&Fmu> = all.iter().filter(|f| selected.is_empty() || selected.iter().any(|s| s == f.name)).collect();
    if chosen.is_empty() {
        let names: Vec<_> = all.iter().map(|f| f.name).collect();
        return Err(format!("no FMU named {selected:?}; known: {}", names.join(", ")));
    }
    let mut cargo = Command::new(std::env::var("CARGO").unwrap_or_else(|_| "cargo".into()));
    cargo.args(["build", "--release", "--quiet"]);
    for f in &chosen {
        cargo.args(["-p", f.package]);
    }
    let status = cargo.status().map_err(|e| format!("cannot run cargo: {e}"))?;
    if !status.success() {
        return Err("cargo build of the FMU libraries failed".into());
    }
    let release = target_dir().join("release");
    let out = target_dir().join("fmu");
    for f in chosen {
        let library = release.join(format!("lib{}.so", f.library));
        let path = (f.write)(&library, &out)?;
        println!("{}", path.canonicalize().unwrap_or(path.clone()).display());
        if install {
            let dir = data_dir().ok_or("--install: neither XDG_DATA_HOME nor HOME is set")?;
            std::fs::create_dir_all(&dir).map_err(|e| format!("{}: {e}", dir.display()))?;
            let to = dir.join(path.file_name().ok_or("packaged FMU without a file name")?);
            std::fs::copy(&path, &to).map_err(|e| format!("{}: {e}", to.display()))?;
            println!("installed {}", to.display());
        }
    }
    Ok(())
}

/// The harness's FMU data directory (cosim::fmu::locate::data_dir; the same rule, restated here
/// so xtask does not build the engine).
fn data_dir() -> Option<PathBuf> {
    let base = std::env::var_os("XDG_DATA_HOME")
        .filter(|v| !v.is_empty())
        .map(PathBuf::from)
        .or_else(|| std::env::var_os("HOME").map(|h| PathBuf::from(h).join(".local").join("share")))?;
    Some(base.join("harness").join("fmu"))
}

fn main() -> ExitCode {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let result = match args.first().map(String::as_str) {
        Some("fmu") => package(&args[1..]),
        _ => Err("usage: cargo xtask fmu [--install] [NAME...]   build and package the FMUs into target/fmu/ (--install: also into ~/.local/share/harness/fmu)".into()),
    };
    match result {
        Ok(()) => ExitCode::SUCCESS,
        Err(message) => {
            eprintln!("xtask: {message}");
            ExitCode::FAILURE
        }
    }
}
