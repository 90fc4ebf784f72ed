//! The `harness` command line.

use clap::{Parser, Subcommand, ValueEnum};
use std::path::PathBuf;
use std::process::ExitCode;

/// Co-simulation master for FMI 2.0 co-simulation FMUs (any exporter).
///
/// Typical use:
///   harness inspect target/fmu/Seat.fmu          # what can I connect?
///   harness check harness/scenarios/transit.toml # are the connections right?
///   harness run harness/scenarios/transit.toml --out results/
///
/// A system file (TOML) names the FMU instances and their parameters, the connections
/// ("from = 'ride.floor.z'", "to = 'seat.floor.z'"), the communication step, stop time and
/// master algorithm, and what to record; see harness/README.md for every key.
#[derive(Parser)]
#[command(name = "harness", version, verbatim_doc_comment)]
struct Cli {
    /// Load this shared library into the process first (RTLD_GLOBAL), for FMUs that need
    /// symbols from the importing tool, e.g. pythonfmu FMUs need libpython3.X.so. Repeatable.
    #[arg(long, global = true, value_name = "LIB")]
    preload: Vec<PathBuf>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum AlgorithmArg {
    Jacobi,
    GaussSeidel,
}

#[derive(Subcommand)]
enum Command {
    /// Show an FMU's model description: capabilities, parameters, inputs and outputs with units.
    Inspect {
        /// The .fmu file
        fmu: PathBuf,
    },
    /// Load every FMU of a system file and check its parameters and connections (no run).
    Check {
        /// The system description (TOML)
        system: PathBuf,
    },
    /// Run a system: writes the results CSV (FMPy-compatible) and a summary (TOML).
    Run {
        /// The system description (TOML)
        system: PathBuf,
        /// Directory for the CSV and summary (default: as the system file says, else the
        /// current directory, named after the system file)
        #[arg(long, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Override experiment.step (communication step, s)
        #[arg(long, value_name = "S")]
        step: Option<f64>,
        /// Override experiment.stop (s)
        #[arg(long, value_name = "S")]
        stop: Option<f64>,
        /// Override experiment.algorithm
        #[arg(long, value_enum)]
        algorithm: Option<AlgorithmArg>,
        /// No progress bar
        #[arg(long, short)]
        quiet: bool,
    },
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::FAILURE
        }
    }
}

fn run(cli: Cli) -> harness::Result<()> {
    for lib in &cli.preload {
        harness::fmu::preload(lib)?;
    }
    match cli.command {
        Command::Inspect { fmu } => {
            let fmu = harness::fmu::Fmu::load(&fmu)?;
            print!("{}", harness::inspect::report(&fmu));
        }
        Command::Check { system } => {
            let sys = harness::system::System::load(&system)?;
            let master = harness::master::Master::new(&sys)?;
            for w in &master.warnings {
                println!("warning: {w}");
            }
            println!(
                "{}: {} instance(s), {} signal(s), {} connection(s), {} steps of {} s: OK",
                system.display(),
                sys.instances.len(),
                sys.signals.len(),
                sys.connections.len(),
                sys.steps(),
                sys.experiment.step
            );
        }
        Command::Run { system, out, step, stop, algorithm, quiet } => {
            let text = std::fs::read_to_string(&system).map_err(|e| harness::Error::Io { path: system.clone(), source: e })?;
            let mut sys = harness::system::System::parse(&text, &system)?;
            if let Some(h) = step {
                sys.experiment.step = h;
            }
            if let Some(t) = stop {
                sys.experiment.stop = t;
            }
            if let Some(a) = algorithm {
                sys.experiment.algorithm = match a {
                    AlgorithmArg::Jacobi => harness::system::Algorithm::Jacobi,
                    AlgorithmArg::GaussSeidel => harness::system::Algorithm::GaussSeidel,
                };
            }
            sys.revalidate()?;
            let outcome = harness::run::run(&sys, out.as_deref(), !quiet, true)?;
            if let (Some(c), Some(s)) = (&outcome.csv, &outcome.summary_file) {
                println!("results: {}\nsummary: {}", c.display(), s.display());
            }
            for (name, st) in &outcome.summary.variables {
                println!("  {name:<32} rms {:>12.5e}  peak {:>12.5e} {}", st.rms, st.peak, st.unit);
            }
        }
    }
    Ok(())
}
