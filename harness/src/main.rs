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
    /// Look for FMUs in this folder when a system file's path does not exist (by file name), and
    /// for the FMUs `reproduce` runs. Searched before HARNESS_FMU_PATH, <binary>/../fmu and
    /// ~/.local/share/harness/fmu. Repeatable.
    #[arg(long, global = true, value_name = "DIR")]
    fmu_path: Vec<PathBuf>,
    /// Which FMU log messages are printed (and harness warnings: none at `error`): `error`,
    /// `warning` (default), `info` (every message; FMUs are instantiated with loggingOn), `debug`
    /// (as info, and fmi2SetDebugLogging switches the FMUs' log categories on). `--quiet` is
    /// `error`.
    #[arg(long, global = true, value_enum, value_name = "LEVEL")]
    log_level: Option<LogLevelArg>,
    /// More FMU logging: -v is `--log-level info`, -vv `debug`
    #[arg(short, long, global = true, action = clap::ArgAction::Count, conflicts_with = "log_level")]
    verbose: u8,
    /// At `debug`, switch on only these log categories (comma separated; each FMU gets the ones
    /// its model description declares); default: all of every FMU's
    #[arg(long, global = true, value_delimiter = ',', value_name = "CATEGORY")]
    log_categories: Vec<String>,
    #[command(subcommand)]
    command: Command,
}

#[derive(Clone, Copy, ValueEnum)]
enum LogLevelArg {
    Error,
    Warning,
    Info,
    Debug,
}

impl Cli {
    /// The FMU logging the flags ask for; `quiet` is the subcommand's --quiet.
    fn logging(&self, quiet: bool) -> cosim::fmu::logger::Logging {
        use cosim::fmu::logger::LogLevel;
        let level = match (self.log_level, self.verbose, quiet) {
            (Some(LogLevelArg::Error), ..) => LogLevel::Error,
            (Some(LogLevelArg::Warning), ..) => LogLevel::Warning,
            (Some(LogLevelArg::Info), ..) => LogLevel::Info,
            (Some(LogLevelArg::Debug), ..) => LogLevel::Debug,
            (None, 0, true) => LogLevel::Error,
            (None, 0, false) => LogLevel::Warning,
            (None, 1, _) => LogLevel::Info,
            (None, _, _) => LogLevel::Debug,
        };
        cosim::fmu::logger::Logging { level, categories: self.log_categories.clone() }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum AlgorithmArg {
    Jacobi,
    GaussSeidel,
}

/// Options of a single-FMU run (`harness run X.fmu`), named as `fmpy simulate`'s.
#[derive(clap::Args)]
struct FmuRunArgs {
    /// Start time (s; default the FMU's DefaultExperiment, else 0)
    #[arg(long, value_name = "S")]
    start: Option<f64>,
    /// CSV input (`time`, then columns named as the FMU's inputs), interpolated as FMPy does:
    /// linear, held outside the record, a repeated time a step
    #[arg(long, value_name = "CSV")]
    input_file: Option<PathBuf>,
    /// The results CSV (default <fmu stem>.csv in --out or the current directory)
    #[arg(long, value_name = "CSV")]
    output_file: Option<PathBuf>,
    /// Variables to record (default: every output)
    #[arg(long, num_args = 1.., value_name = "NAME")]
    output_variables: Vec<String>,
    /// Start values and parameters: NAME VALUE NAME VALUE ...
    #[arg(long, num_args = 2.., value_names = ["NAME", "VALUE"])]
    start_values: Vec<String>,
    /// Start values from a parameter file's [parameters] (e.g. `harness calibrate`'s); --start-values override it
    #[arg(long, value_name = "TOML")]
    parameter_file: Option<PathBuf>,
}

impl FmuRunArgs {
    fn given(&self) -> Option<&'static str> {
        if self.start.is_some() {
            Some("--start")
        } else if self.input_file.is_some() {
            Some("--input-file")
        } else if self.output_file.is_some() {
            Some("--output-file")
        } else if !self.output_variables.is_empty() {
            Some("--output-variables")
        } else if !self.start_values.is_empty() {
            Some("--start-values")
        } else if self.parameter_file.is_some() {
            Some("--parameter-file (in a system file: parameter_file)")
        } else {
            None
        }
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum AnnotateArg {
    /// OMSimulator's fixed-step master annotation (org.openmodelica), which its command line needs
    Omsimulator,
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
    /// Convergence study: run the system at several communication steps and compare the rms
    /// (about the mean) and peak of every recorded variable with the finest step's.
    Study {
        /// The system description (TOML)
        system: PathBuf,
        /// Communication steps to try (s), comma separated
        #[arg(long, value_delimiter = ',', default_value = "4e-3,2e-3,1e-3,5e-4,2.5e-4")]
        steps: Vec<f64>,
        /// Relative deviation from the finest step accepted for the recommended step
        #[arg(long, default_value_t = 0.01)]
        tolerance: f64,
        /// Override an instance parameter or a signal key (as for `run`). Repeatable.
        #[arg(long = "set", value_name = "COMPONENT.KEY=VALUE")]
        sets: Vec<String>,
    },
    /// Write the system as an SSP 1.0 package (SystemStructure.ssd + the FMUs) for other masters;
    /// the built-in terrain becomes a Terrain.fmu component with the same parameters.
    ExportSsp {
        /// The system description (TOML)
        system: PathBuf,
        /// The .ssp file to write (default: <system file stem>.ssp in the current directory)
        #[arg(long, short, value_name = "FILE")]
        out: Option<PathBuf>,
        /// The terrain FMU that replaces the built-in terrain (default: Terrain.fmu on the FMU
        /// search path, see --fmu-path)
        #[arg(long, value_name = "FMU")]
        terrain_fmu: Option<PathBuf>,
        /// The signal FMU that replaces constant, sine, ramp and table sources (default:
        /// Signal.fmu on the FMU search path)
        #[arg(long, value_name = "FMU")]
        signal_fmu: Option<PathBuf>,
        /// Also write a tool's own annotation (not SSP 1.0; the default is the standard only):
        /// `omsimulator` adds the fixed-step master OMSimulator's command line requires
        #[arg(long, value_enum)]
        annotate: Vec<AnnotateArg>,
        /// Override an instance parameter or a signal key (as for `run`). Repeatable.
        #[arg(long = "set", value_name = "COMPONENT.KEY=VALUE")]
        sets: Vec<String>,
    },
    /// Run a system: writes the results CSV (FMPy-compatible) and a summary (TOML).
    ///
    /// SYSTEM is a system file (TOML), an SSP 1.0 package (.ssp: its components, connections,
    /// parameter bindings and default experiment; --set and --step as for a system file) or one
    /// FMU (.fmu: run alone as `fmpy simulate` does, with --start, --stop, --step, --input-file,
    /// --output-file, --output-variables, --start-values).
    Run {
        /// The system description (TOML), an SSP package (.ssp) or an FMU (.fmu)
        system: PathBuf,
        /// Directory for the CSV and summary (default: as the system file says, else the
        /// current directory, named after the system file)
        #[arg(long, short, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Override experiment.step (communication step, s; for an FMU FMPy's --output-interval)
        #[arg(long, value_name = "S")]
        step: Option<f64>,
        /// Override experiment.stop (s)
        #[arg(long, value_name = "S")]
        stop: Option<f64>,
        /// Override experiment.algorithm
        #[arg(long, value_enum)]
        algorithm: Option<AlgorithmArg>,
        /// Override an instance parameter or a signal key: --set ride.dof=12,
        /// --set seat.configuration=2, --set terrain.profile=iso-C. Repeatable.
        #[arg(long = "set", value_name = "COMPONENT.KEY=VALUE")]
        sets: Vec<String>,
        /// Name of this run's outputs: <NAME>.csv and <NAME>-summary.toml (default: the system
        /// file's stem, followed by `+key=value` for each override, so variants do not overwrite
        /// each other)
        #[arg(long, value_name = "NAME")]
        name: Option<String>,
        /// No progress bar, and only errors logged (--log-level error)
        #[arg(long, short)]
        quiet: bool,
        /// Per-call watchdog: an FMU call that has not returned after this many seconds ends
        /// the run (partial results kept, exit code 3), naming the instance, call and time
        #[arg(long, value_name = "SECONDS")]
        timeout: Option<f64>,
        #[command(flatten)]
        fmu: FmuRunArgs,
    },
    /// Internal: serve one out-of-process FMU instance on stdin/stdout (`out_of_process = true`)
    #[command(hide = true)]
    FmuProxy,
    /// Reproduce the thesis: Tables 4-2..4-5 and 5-1..5-8, the compaction results of section 4.7
    /// and the section 5.3 sweeps, the section 6.2 conclusions as checked statements; writes
    /// REPRODUCTION.md and PNG figures into the results folder and prints a short summary.
    Reproduce {
        /// Results folder (default: results/ in the current directory)
        #[arg(long, short, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Shorter compaction runs and coarser sweeps (under a minute)
        #[arg(long)]
        quick: bool,
        /// Instead of reproducing, fit the joint calibration of the omitted parameters (seeded,
        /// reproducible, about 11 min on 2 idle cores) and write fmu-ride/data/calibration.toml, the adopted
        /// parameter set; rerun scripts/reproduce.sh afterwards (it rebuilds the FMUs)
        #[arg(long)]
        calibrate: bool,
        /// With --calibrate: write the calibration to FILE instead, leaving
        /// fmu-ride/data/calibration.toml and the scenarios' cushion as they are
        #[arg(long, value_name = "FILE", requires = "calibrate")]
        calibration_out: Option<PathBuf>,
        /// No progress bar
        #[arg(long, short)]
        quiet: bool,
        /// Exit with status 4 when a target is missed (a model table above the rms target or
        /// with cells outside tolerance, a section 6.2 statement that does not hold); the
        /// results are written either way
        #[arg(long)]
        strict: bool,
        /// Run only shard k of N of the section 5.3 sweeps (e.g.
        /// $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT) and write its results; no report
        #[arg(long, value_name = "K/N", conflicts_with_all = ["merge", "calibrate"])]
        shard: Option<cosim::shard::Shard>,
        /// The shard's result file (default sweeps-shard-K-of-N.toml)
        #[arg(long, value_name = "FILE", requires = "shard")]
        shard_out: Option<PathBuf>,
        /// Take the section 5.3 sweep results from these shard files (all N, run with the same
        /// --quick) instead of computing them; the report is the unsharded run's
        #[arg(long, value_name = "FILE", num_args = 1.., conflicts_with = "calibrate")]
        merge: Vec<PathBuf>,
    },
    /// Fit chosen ride parameters of your own machine to your measured modes (natural frequency,
    /// damping ratio) and acceleration rms cells (an output's rms under a stated road and speed);
    /// writes a parameter file of Ride.fmu start values with the fit's provenance, for a system
    /// file's `parameter_file`. Formats: harness/README.md, "Calibrating your own machine".
    Calibrate {
        /// Your machine: a ride data file in the schema of fmu-ride/data/6cyl.toml
        #[arg(long, value_name = "TOML")]
        machine: PathBuf,
        /// Your measurements and the unknowns to fit, with their intervals
        #[arg(long, value_name = "TOML")]
        targets: PathBuf,
        /// The parameter file to write (default: <machine stem>-fitted.toml in the current directory)
        #[arg(long, short, value_name = "FILE")]
        out: Option<PathBuf>,
    },
    /// Seat selection: rank candidate seat FMUs (any exporter) on the machine's own floor motion
    /// over its operating cases and duty cycle, coupled (the seat in the machine) and prescribed
    /// (the seat alone on the recorded floor motion, the laboratory way): a_w, SEAT, VDV, MTVV,
    /// crest factor, end stops, travel, transmissibility, daily A(8) and VDV against Directive
    /// 2002/44/EC. Writes seats.md, seats.csv, seats-cases.csv, summary.md and PNG plots.
    Seats {
        /// The selection file (TOML; harness/README.md, "Seat selection")
        selection: PathBuf,
        /// Results folder (default: seats/ in the current directory)
        #[arg(long, short, value_name = "DIR")]
        out: Option<PathBuf>,
        /// Run only shard k of N of the candidates (e.g. $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT)
        /// and write its results (seats-shard-K-of-N.toml in --out) and plots; no ranking
        #[arg(long, value_name = "K/N", conflicts_with = "merge")]
        shard: Option<cosim::shard::Shard>,
        /// Rank from these shard files (all N) instead of running
        #[arg(long, value_name = "FILE", num_args = 1..)]
        merge: Vec<PathBuf>,
    },
    /// Benchmarks: the transit vehicle through the master vs a minimal FMI loop and vs the
    /// monolithic in-process model, the FMI boundary per call, the compaction vehicle, libcosim
    /// and FMPy on the exported SSP, a sweep on 1 vs all cores, memory of long runs, `reproduce`
    /// end to end, `calibrate` on a synthetic machine. Prints a Markdown table (BENCHMARKS.md records one).
    Bench {
        /// Only these sections (comma separated); without it, every section but `calibration`
        /// (the joint fit of `reproduce --calibrate`), `seeds` and `profile`, which run on request
        #[arg(long, value_delimiter = ',', value_parser = clap::builder::PossibleValuesParser::new(harness::bench::SECTIONS))]
        only: Vec<String>,
        /// Simulated seconds of the transit vehicle
        #[arg(long, default_value_t = 120.0)]
        transit_stop: f64,
        /// Simulated hours of the long memory run (the short one is 1/16 of it)
        #[arg(long, default_value_t = 8.0)]
        memory_hours: f64,
        /// Python with libcosimpy and FMPy (default: the project's .venv)
        #[arg(long)]
        python: Option<PathBuf>,
        /// Internal: one memory measurement of this many hours in this process
        #[arg(long, hide = true)]
        memory_child: Option<f64>,
        /// Internal: reduce or stream
        #[arg(long, hide = true, default_value = "reduce")]
        memory_mode: String,
        /// Seed study (`--only seeds`): number of seeds of the test track (1..=N)
        #[arg(long, default_value_t = 32)]
        seeds: usize,
        /// Seed study: simulated seconds per run
        #[arg(long, default_value_t = 120.0)]
        seed_stop: f64,
        /// Seed study: run only shard k of N (e.g. $SLURM_ARRAY_TASK_ID/$SLURM_ARRAY_TASK_COUNT)
        #[arg(long, value_name = "K/N")]
        shard: Option<cosim::shard::Shard>,
        /// Seed study: the shard's result file (default seeds-shard-K-of-N.toml)
        #[arg(long, value_name = "FILE")]
        shard_out: Option<PathBuf>,
        /// Merge shard result files into the seed study's report (runs nothing)
        #[arg(long, value_name = "FILE", num_args = 1..)]
        merge: Vec<PathBuf>,
    },
}

/// Exit codes (harness/README.md, "What is kept when a run fails, and exit codes"). 2 is clap's
/// for a malformed command line; interrupted runs exit with 128 + the signal number.
const EXIT_INVALID: u8 = 1;
const EXIT_PARTIAL: u8 = 3;
/// `reproduce --strict` when a target is missed (results written).
const EXIT_MISSED_TARGET: u8 = 4;

fn main() -> ExitCode {
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {e}");
            ExitCode::from(EXIT_INVALID)
        }
    }
}

/// `harness run X.fmu`: the FMU alone, FMPy's CSV.
fn run_fmu(fmu: &std::path::Path, out: Option<PathBuf>, step: Option<f64>, stop: Option<f64>, args: FmuRunArgs, log: cosim::fmu::logger::Logging, progress: bool) -> cosim::Result<()> {
    if !args.start_values.len().is_multiple_of(2) {
        return Err(cosim::Error::Other("--start-values takes pairs: NAME VALUE NAME VALUE ...".into()));
    }
    let start_values = args.start_values.chunks(2).map(|p| (p[0].clone(), p[1].clone())).collect();
    let options = cosim::single::Options {
        start: args.start,
        stop,
        step,
        input_file: args.input_file,
        outputs: args.output_variables,
        start_values,
        parameter_file: args.parameter_file,
        log,
    };
    let stem = fmu.file_stem().map_or("model".into(), |s| s.to_string_lossy().into_owned());
    let csv = args.output_file.unwrap_or_else(|| out.unwrap_or_default().join(format!("{stem}.csv")));
    let recording = cosim::single::run(fmu, &options, &csv, progress)?;
    println!("results: {} ({} rows)", csv.display(), recording.rows());
    Ok(())
}

fn run(cli: Cli) -> cosim::Result<ExitCode> {
    for lib in &cli.preload {
        cosim::fmu::preload(lib)?;
    }
    cosim::fmu::locate::set_search_dirs(cli.fmu_path.clone());
    let quiet = matches!(cli.command, Command::Run { quiet: true, .. } | Command::Reproduce { quiet: true, .. });
    let logging = cli.logging(quiet);
    match cli.command {
        Command::Inspect { fmu } => {
            let fmu = cosim::fmu::Fmu::load(&fmu)?;
            print!("{}", cosim::inspect::report(&fmu));
        }
        Command::Check { system } => {
            let mut sys = cosim::system::System::load(&system)?;
            sys.log = logging;
            let master = cosim::master::Master::new(&sys)?;
            if sys.log.level >= cosim::fmu::logger::LogLevel::Warning {
                for w in &master.warnings {
                    println!("warning: {w}");
                }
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
        Command::Study { system, steps, tolerance, sets } => {
            let text = std::fs::read_to_string(&system).map_err(|e| cosim::Error::Io { path: system.clone(), source: e })?;
            let mut sys = cosim::system::System::parse_with(&text, &system, &sets)?;
            sys.log = logging;
            let rows = cosim::study::run(&sys, &steps)?;
            print!("{}", cosim::study::table(&rows));
            println!("{}", cosim::study::verdict(&rows, tolerance));
        }
        Command::ExportSsp { system, out: output, terrain_fmu, signal_fmu, annotate, sets } => {
            let text = std::fs::read_to_string(&system).map_err(|e| cosim::Error::Io { path: system.clone(), source: e })?;
            let sys = cosim::system::System::parse_with(&text, &system, &sets)?;
            let out =
                output.unwrap_or_else(|| PathBuf::from(format!("{}.ssp", system.file_stem().map_or("system".into(), |s| s.to_string_lossy().into_owned()))));
            let terrain_fmu = match terrain_fmu {
                Some(p) => p,
                None => cosim::fmu::locate::find(std::path::Path::new("Terrain.fmu")).map_err(cosim::Error::Other)?,
            };
            let signal_fmu = signal_fmu.or_else(|| cosim::fmu::locate::find(std::path::Path::new("Signal.fmu")).ok());
            let options = cosim::ssp::Options { terrain_fmu, signal_fmu, annotate_omsimulator: annotate.iter().any(|a| matches!(a, AnnotateArg::Omsimulator)) };
            cosim::ssp::export_with(&sys, &options, &out)?;
            println!("{}", out.display());
        }
        Command::Run { system, out, step, stop, algorithm, sets, name, quiet, timeout, fmu } => {
            let is = |ext: &str| system.extension().is_some_and(|e| e.eq_ignore_ascii_case(ext));
            if is("fmu") {
                run_fmu(&system, out, step, stop, fmu, logging.clone(), !quiet)?;
                return Ok(ExitCode::SUCCESS);
            }
            if let Some(flag) = fmu.given() {
                return Err(cosim::Error::Other(format!("{flag} applies to a single FMU (harness run X.fmu), not to {}", system.display())));
            }
            // An SSP package: its FMUs stay unpacked while `_package` lives.
            let (mut sys, _package) = if is("ssp") {
                let package = cosim::ssp_import::load(&system, &sets, step)?;
                for w in &package.warnings {
                    eprintln!("warning: {w}");
                }
                (package.system.clone(), Some(package))
            } else {
                let text = std::fs::read_to_string(&system).map_err(|e| cosim::Error::Io { path: system.clone(), source: e })?;
                (cosim::system::System::parse_with(&text, &system, &sets)?, None)
            };
            if let Some(h) = step {
                sys.experiment.step = h;
                sys.overrides.push(format!("experiment.step={h}"));
            }
            if let Some(t) = stop {
                sys.experiment.stop = t;
                sys.overrides.push(format!("experiment.stop={t}"));
            }
            if let Some(a) = algorithm {
                let (algorithm, text) = match a {
                    AlgorithmArg::Jacobi => (cosim::system::Algorithm::Jacobi, "jacobi"),
                    AlgorithmArg::GaussSeidel => (cosim::system::Algorithm::GaussSeidel, "gauss-seidel"),
                };
                sys.experiment.algorithm = algorithm;
                sys.overrides.push(format!("experiment.algorithm={text}"));
            }
            sys.revalidate()?;
            sys.variant = match name {
                Some(n) if n.is_empty() || n.contains(['/', '\\']) => {
                    return Err(cosim::Error::Other(format!("--name '{n}': give a file name without a folder (the folder is --out)")));
                }
                Some(n) => Some(n),
                None => sys.variant_from_overrides(),
            };
            sys.log = logging;
            return run_system(&sys, out.as_deref(), quiet, timeout);
        }
        Command::FmuProxy => cosim::fmu::proxy::serve()?,
        Command::Calibrate { machine, targets, out } => {
            let out = out.unwrap_or_else(|| PathBuf::from(format!("{}-fitted.toml", machine.file_stem().map_or("machine".into(), |s| s.to_string_lossy().into_owned()))));
            println!("{}", reproduction::user_calibration::run(&machine, &targets, &out).map_err(cosim::Error::Other)?);
        }
        Command::Seats { selection, out, shard, merge } => {
            let opts = harness::seats::Options { out: out.unwrap_or_else(|| PathBuf::from("seats")), shard, merge };
            print!("{}", harness::seats::run(&selection, &opts)?);
        }
        Command::Bench { only, transit_stop, memory_hours, python, memory_child, memory_mode, seeds, seed_stop, shard, shard_out, merge } => {
            let mut opts = harness::bench::Options { only, transit_stop, memory_hours, seeds, seed_stop, shard, shard_out, merge, ..Default::default() };
            if let Some(p) = python {
                opts.python = p;
            }
            opts.memory_child = memory_child.map(|h| (h, memory_mode));
            harness::bench::run(&opts)?;
        }
        Command::Reproduce { out, quick, calibrate, calibration_out, quiet, strict, shard, shard_out, merge } => {
            if calibrate {
                println!("{}", reproduction::calibrate(quick, calibration_out.as_deref()).map_err(cosim::Error::Other)?);
                return Ok(ExitCode::SUCCESS);
            }
            let out = out.unwrap_or_else(|| PathBuf::from("results"));
            let opts = reproduction::Options { out, quick, progress: !quiet, linear_only: false, merge };
            if let Some(shard) = shard {
                let file = shard_out.unwrap_or_else(|| PathBuf::from(format!("sweeps-shard-{}-of-{}.toml", shard.k, shard.n)));
                println!("{}", reproduction::compaction::run_shard(&opts, shard, &file).map_err(cosim::Error::Other)?);
                return Ok(ExitCode::SUCCESS);
            }
            let outcome = reproduction::run(&opts).map_err(cosim::Error::Other)?;
            print!("{}", outcome.summary);
            let missed = outcome.missed();
            if strict && !missed.is_empty() {
                eprintln!("--strict: {} target(s) missed:\n  {}", missed.len(), missed.join("\n  "));
                return Ok(ExitCode::from(EXIT_MISSED_TARGET));
            }
        }
    }
    Ok(ExitCode::SUCCESS)
}

/// One console line of a variable's ISO 2631-1 figures, in the variable's own unit, naming the
/// a_w that A(8) was computed from.
fn evaluation_line(name: &str, f: &cosim::evaluate::Figures) -> String {
    let u = f.unit;
    let mut line = format!("{name:<32} a {:.3} {u}  a_w({}) {:.3} {u} over {}-{} Hz (band factors)", f.a, f.weighting, f.a_w, f.range_hz[0], f.range_hz[1]);
    if let Some(td) = f.a_w_time_domain {
        line += &format!(", {td:.3} {u} (time domain)");
    }
    if let Some(a8) = f.a8 {
        let from = if f.a8_from == Some("a_w") { "band" } else { "time-domain" };
        line += &format!("  A(8) {a8:.3} {u} from the {from} a_w: {}", f.eu_verdict.as_deref().unwrap_or(""));
    }
    line
}

/// Set by SIGINT/SIGTERM to the signal's number; the master stops at the next step.
static INTERRUPT: std::sync::atomic::AtomicI32 = std::sync::atomic::AtomicI32::new(0);

extern "C" fn on_signal(signal: libc::c_int) {
    // A second signal (e.g. while an FMU call does not return) ends the process at once.
    if INTERRUPT.swap(signal, std::sync::atomic::Ordering::SeqCst) != 0 {
        // SAFETY: _exit is async-signal-safe.
        unsafe { libc::_exit(128 + signal) };
    }
}

fn catch_interrupts() {
    for signal in [libc::SIGINT, libc::SIGTERM] {
        // SAFETY: a zeroed sigaction with a handler that only touches an atomic (and _exit).
        unsafe {
            let mut action: libc::sigaction = std::mem::zeroed();
            action.sa_sigaction = on_signal as extern "C" fn(libc::c_int) as libc::sighandler_t;
            action.sa_flags = libc::SA_RESTART;
            libc::sigemptyset(&mut action.sa_mask);
            libc::sigaction(signal, &action, std::ptr::null_mut());
        }
    }
}

/// The per-segment figures against the segment's value: one panel per averaged output, one for
/// the most frequent values (integer codes), one per evaluated acceleration (a_w, and A(8) when
/// an exposure time is given).
fn segments_plot(spec: &cosim::segments::SegmentSpec, segs: &[cosim::segments::Segment], units: &[(String, Option<String>)], path: &std::path::Path) -> Result<(), String> {
    use reproduction::figures::{Line, Marker, Panel, Series};
    let unit = |n: &str| units.iter().find(|c| c.0 == n).and_then(|c| c.1.clone()).map_or(String::new(), |u| format!(", {u}"));
    let x = format!("{} (segment)", spec.by);
    let curve = |name: String, f: &dyn Fn(&cosim::segments::Segment) -> Option<f64>, color: usize| Series::line(name, segs.iter().filter_map(|g| f(g).map(|y| (g.value, y))).collect(), color).drawn(Line::Solid, Some(Marker::Circle));
    let mut panels: Vec<Panel> = spec.mean.iter().map(|n| Panel::new(format!("mean of {n} per segment"), x.clone(), format!("{n}{}", unit(n)), vec![curve(n.clone(), &|g| g.mean.get(n).copied(), 0)])).collect();
    if !spec.mode.is_empty() {
        panels.push(Panel::new("most frequent value per segment", x.clone(), "value", spec.mode.iter().enumerate().map(|(i, n)| curve(n.clone(), &|g| g.mode.get(n).copied(), i).drawn(Line::Dotted, Some(Marker::Square))).collect()));
    }
    for n in segs.first().map(|g| g.evaluation.keys().cloned().collect::<Vec<_>>()).unwrap_or_default() {
        let w = segs[0].evaluation[&n].weighting.clone();
        let mut series = vec![curve(format!("a_w ({w})"), &|g| g.evaluation.get(&n).map(|f| f.a_w), 0), curve("a (unweighted)".into(), &|g| g.evaluation.get(&n).map(|f| f.a), 1).drawn(Line::Dashed, Some(Marker::Triangle))];
        if segs[0].evaluation[&n].a8.is_some() {
            series.push(curve("A(8)".into(), &|g| g.evaluation.get(&n).and_then(|f| f.a8), 2).drawn(Line::Dotted, Some(Marker::Square)));
        }
        panels.push(Panel::new(format!("{n}: ISO 2631-1 per segment"), x.clone(), "m/s2", series));
    }
    // The legend in a corner the curves leave free: below them where they rise to the right.
    for p in &mut panels {
        let rises = p.series.first().and_then(|s| Some(s.points.last()?.1 > s.points.first()?.1)).unwrap_or(false);
        p.legend = if rises { reproduction::figures::Legend::LowerRight } else { reproduction::figures::Legend::UpperRight };
    }
    reproduction::figures::write(path, &panels).map(|_| ())
}

/// `harness run`: results streamed to disk, the summary on every exit path, the exit code by
/// how the run ended.
fn run_system(sys: &cosim::system::System, out: Option<&std::path::Path>, quiet: bool, timeout: Option<f64>) -> cosim::Result<ExitCode> {
    let timeout = match timeout {
        Some(s) if !(s.is_finite() && s > 0.0) => return Err(cosim::Error::Other(format!("--timeout {s}: must be a positive number of seconds"))),
        t => t.map(std::time::Duration::from_secs_f64),
    };
    catch_interrupts();
    let config = cosim::run::Config {
        out_dir: out,
        progress: !quiet,
        write: true,
        keep: false,
        interrupt: Some(&INTERRUPT),
        timeout,
        timeout_exit: EXIT_PARTIAL as i32,
    };
    let outcome = cosim::run::execute(sys, &config)?;
    if let (Some(c), Some(s)) = (&outcome.csv, &outcome.summary_file) {
        println!("results: {}\nsummary: {}", c.display(), s.display());
    }
    for (name, st) in &outcome.summary.variables {
        println!("  {name:<32} rms {:>12.5e}  peak {:>12.5e} {}", st.rms, st.peak, st.unit);
    }
    for (name, f) in &outcome.summary.evaluation {
        println!("  {}", evaluation_line(name, f));
    }
    if let (Some(spec), Some(csv)) = (&sys.output.segments, &outcome.csv)
        && !outcome.summary.segments.is_empty()
    {
        let table = cosim::run::segments_file(csv);
        let plot = table.with_extension("png");
        segments_plot(spec, &outcome.summary.segments, &outcome.recording.columns, &plot).map_err(cosim::Error::Other)?;
        println!("segments ({} by {}): {}\nplot: {}", outcome.summary.segments.len(), spec.by, table.display(), plot.display());
    }
    use cosim::record::Status;
    let s = &outcome.summary;
    Ok(match (s.status, &outcome.error) {
        (Status::Complete, _) => ExitCode::SUCCESS,
        (Status::TerminatedByFmu, _) => {
            println!("ended at t = {} s: {}", s.end, s.stopped.as_ref().map_or("", |x| x.reason.as_str()));
            ExitCode::SUCCESS
        }
        (Status::Interrupted, e) => {
            eprintln!("error: {}; results up to t = {} s kept, marked interrupted", e.as_ref().map_or(String::new(), |e| e.to_string()), s.end);
            ExitCode::from((128 + INTERRUPT.load(std::sync::atomic::Ordering::SeqCst)).clamp(129, 255) as u8)
        }
        (Status::Partial, e) => {
            eprintln!("error: {}; results up to t = {} s kept, marked partial", e.as_ref().map_or(String::new(), |e| e.to_string()), s.end);
            ExitCode::from(EXIT_PARTIAL)
        }
    })
}
