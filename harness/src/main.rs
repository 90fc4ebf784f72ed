//! The `harness` command line.

use clap::{Parser, Subcommand};
use std::path::PathBuf;
use std::process::ExitCode;

#[derive(Parser)]
#[command(name = "harness", version, about = "Co-simulation master for FMI 2.0 co-simulation FMUs", long_about = None)]
struct Cli {
    /// Load this shared library into the process first (RTLD_GLOBAL), for FMUs that need
    /// symbols from the importing tool, e.g. pythonfmu FMUs need libpython3.X.so. Repeatable.
    #[arg(long, global = true, value_name = "LIB")]
    preload: Vec<PathBuf>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Show an FMU's model description: capabilities, parameters, inputs and outputs with units.
    Inspect {
        /// The .fmu file
        fmu: PathBuf,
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
    }
    Ok(())
}
