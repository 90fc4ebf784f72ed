//! `harness bench`: what the master costs on top of the models, measured in one run and printed
//! as a table (BENCHMARKS.md records a run and the goals).
//!
//! Sections (`--only` picks some):
//! - `transit`: the full transit vehicle (terrain + 12-DOF ride + suspension seat, 1 ms, 120 s,
//!   every step recorded) through the master, with the built-in terrain and with Terrain.fmu;
//!   the same FMI calls from a minimal hand-written loop (the time inside the FMUs); the same
//!   linear vehicle stepped in-process without FMI (the monolithic floor). Master cost =
//!   (master - minimal loop) / (FMUs x steps).
//! - `boundary`: per-call cost of fmi2DoStep / fmi2SetReal / fmi2GetReal on a trivial model
//!   through the slave layer (fmi2-slave's generic C bodies, in-process) and through the harness's
//!   import (Seat.fmu, dlopen).
//! - `compaction`: 7-DOF ride + seat + compaction FMU at its 1e-4 s step, rolling drum and
//!   stationary soil, against the transit vehicle's cost per step in the same run (goal <= 5x).
//! - `third-party`: libcosim (libcosimpy) and FMPy's simulate_ssp on the SSP `harness export-ssp`
//!   writes for the same vehicle, same step, same recording (harness/benches/thirdparty.py).
//! - `sweep`: a sweep of independent runs on 1 and on 2 (all) cores.
//! - `seats`: `harness seats` on 10 candidates x 6 cases x 120 s (the issue 17 goal: 60 s on 2 cores).
//! - `memory`: peak RSS (VmHWM) of runs whose recording is reduced on the fly or streamed to
//!   disk, at two durations (a child process per duration, so earlier sections do not count).
//! - `reproduce`: `harness reproduce` and `harness reproduce --quick` end to end (child processes).
//! - `user-calibration`: `harness calibrate`'s fit of the synthetic machine of its recovery test
//!   (6 unknowns, 16 measured values), all cores.
//! - `calibration` (only on request: about 10 minutes on 2 cores): `harness reproduce
//!   --calibrate`'s joint fit and "alone" searches as that command runs them, written to a
//!   temporary file; wall and CPU time, evaluations, objective.
//! - `profile` (only on request): the three-FMU vehicle's loop alone, for `perf record`.

mod boundary;
mod calibration;
mod compaction;
mod floor;
mod memory;
mod seats;
mod seeds;
mod sweep;
mod third_party;
mod transit;

pub use boundary::{Trivial, TrivialSlave, ns_per_call};
pub use floor::{Direct, DirectLoop, MONOLITHIC_COLUMNS, Monolithic};
pub use memory::peak_rss_kb;
use boundary::boundary;
use calibration::calibration;
use compaction::compaction;
use memory::{memory, memory_child};
use seats::seats;
use seeds::seeds;
use sweep::sweep;
use third_party::third_party;
use transit::transit;
pub use seeds::{SeedResult, seed_job, seed_report};


use cosim::error::{Error, Result};
use cosim::fmu::{Fmu, Instance};
use cosim::master::{Master, RunOptions};
use cosim::record::Recording;
use cosim::system::{Endpoint, System, Value};
use fmi2_slave::{Access, Model, StepError, Variable};
use serde::{Deserialize, Serialize};
use std::io::Write;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The benchmark inputs: system files under harness/benches/systems.
pub fn benches_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("benches")
}

/// The repository root (target/fmu, .venv).
pub fn repo_root() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("..")
}

/// Loads a system file, optionally with another stop time.
pub fn load_system(path: &Path, stop: Option<f64>, sets: &[String]) -> Result<System> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io {
        path: path.to_path_buf(),
        source: e,
    })?;
    let mut sys = System::parse_with(&text, path, sets)?;
    if let Some(s) = stop {
        sys.experiment.stop = s;
    }
    sys.revalidate()?;
    Ok(sys)
}

/// A benchmark system under harness/benches/systems.
pub fn bench_system(name: &str, stop: Option<f64>) -> Result<System> {
    load_system(&benches_dir().join("systems").join(name), stop, &[])
}

/// This thread's CPU time, s: what a single-threaded run costs even while other processes share
/// the cores (time spent preempted does not count; page faults and cache effects still do).
pub fn thread_cpu_s() -> f64 {
    let mut ts = libc::timespec { tv_sec: 0, tv_nsec: 0 };
    // SAFETY: clock_gettime writes one timespec; CLOCK_THREAD_CPUTIME_ID is always available on Linux.
    unsafe { libc::clock_gettime(libc::CLOCK_THREAD_CPUTIME_ID, &mut ts) };
    ts.tv_sec as f64 + ts.tv_nsec as f64 * 1e-9
}

/// Wall-clock and thread CPU seconds of `f`.
fn timed<T>(f: impl FnOnce() -> Result<T>) -> Result<((f64, f64), T)> {
    let (t0, c0) = (Instant::now(), thread_cpu_s());
    let x = f()?;
    Ok(((t0.elapsed().as_secs_f64(), thread_cpu_s() - c0), x))
}

/// One measured master run: load (unpack, dlopen, instantiate) and run (initialise, step, record).
pub struct Timed {
    pub load_s: f64,
    pub run_s: f64,
    /// The run's CPU time (this thread).
    pub run_cpu_s: f64,
    pub steps: usize,
    pub fmus: usize,
}

impl Timed {
    pub fn per_step_us(&self) -> f64 {
        self.run_s / self.steps as f64 * 1e6
    }
}

/// Runs `sys` through the master, every recorded row kept in memory (as `harness run` does).
pub fn time_master(sys: &System) -> Result<(Timed, Recording)> {
    let t0 = Instant::now();
    let mut m = Master::new(sys)?;
    let load_s = t0.elapsed().as_secs_f64();
    let ((run_s, run_cpu_s), rec) = timed(|| m.run(&RunOptions { progress: false }))?;
    Ok((
        Timed {
            load_s,
            run_s,
            run_cpu_s,
            steps: sys.steps(),
            fmus: sys.instances.len(),
        },
        rec,
    ))
}


#[derive(Clone, Debug)]
pub struct Options {
    /// Sections to run (empty: all).
    pub only: Vec<String>,
    /// Simulated seconds of the transit vehicle (default 120, as the issue asks).
    pub transit_stop: f64,
    /// Hours for the long memory run (the short one is 1/16 of it).
    pub memory_hours: f64,
    /// Memory child mode: (hours, "reduce" | "stream").
    pub memory_child: Option<(f64, String)>,
    /// Python with libcosimpy and FMPy (default: the project's .venv).
    pub python: PathBuf,
    /// The seed study (`seeds` section): number of seeds, simulated seconds per run.
    pub seeds: usize,
    pub seed_stop: f64,
    /// Run only this shard of the seed study and write its results to `shard_out`.
    pub shard: Option<cosim::shard::Shard>,
    pub shard_out: Option<PathBuf>,
    /// Merge these shard files into the seed study's report instead of running anything.
    pub merge: Vec<PathBuf>,
}

impl Default for Options {
    fn default() -> Self {
        Options {
            only: vec![],
            transit_stop: 120.0,
            memory_hours: 8.0,
            memory_child: None,
            python: repo_root().join(".venv/bin/python"),
            seeds: 32,
            seed_stop: 120.0,
            shard: None,
            shard_out: None,
            merge: vec![],
        }
    }
}

/// The table being built, printed as it grows (long sections report progress that way).
struct Table {
    lines: Vec<String>,
}

impl Table {
    fn line(&mut self, s: String) {
        println!("{s}");
        let _ = std::io::stdout().flush();
        self.lines.push(s);
    }
    fn row(&mut self, what: &str, value: String, note: String) {
        self.line(format!("| {what} | {value} | {note} |"));
    }
}

fn secs(x: f64) -> String {
    format!("{x:.3} s")
}

/// Every section `--only` can name.
pub const SECTIONS: [&str; 12] = ["transit", "boundary", "compaction", "third-party", "sweep", "seats", "memory", "reproduce", "user-calibration", "calibration", "seeds", "profile"];

/// Runs the selected sections and prints the table (Markdown); returns it.
pub fn run(opts: &Options) -> Result<String> {
    if let Some((hours, mode)) = &opts.memory_child {
        return memory_child(*hours, mode);
    }
    if !opts.merge.is_empty() {
        let files = opts
            .merge
            .iter()
            .map(|p| cosim::shard::ShardFile::<SeedResult>::read(p))
            .collect::<std::result::Result<Vec<_>, _>>()
            .map_err(Error::Other)?;
        let report = seed_report(&cosim::shard::merge(files).map_err(Error::Other)?);
        print!("{report}");
        return Ok(report);
    }
    if let Some(bad) = opts.only.iter().find(|o| !SECTIONS.contains(&o.as_str())) {
        return Err(Error::Other(format!("bench --only {bad}: no such section; the sections are {}", SECTIONS.join(", "))));
    }
    if opts.only.iter().any(|o| o == "seeds") {
        return seeds(opts);
    }
    let on = |s: &str| opts.only.is_empty() || opts.only.iter().any(|o| o == s);
    if opts.only.iter().any(|o| o == "profile") {
        // For a profiler (perf record, valgrind --tool=callgrind): nothing but the master's loop
        // over the three-FMU vehicle for --transit-stop seconds, so it dominates the profile.
        let (tm, _) = time_master(&bench_system("transit12-fmu.toml", Some(opts.transit_stop))?)?;
        let line = format!("profile run: {} steps, {:.3} us/step", tm.steps, tm.per_step_us());
        println!("{line}");
        return Ok(line);
    }
    let mut t = Table { lines: vec![] };
    t.line(format!(
        "harness bench, {} ({} cores available; load average {})",
        now_utc(),
        std::thread::available_parallelism().map_or(1, |n| n.get()),
        loadavg()
    ));
    t.line(String::new());
    t.line("| benchmark | result | note |".into());
    t.line("| --- | --- | --- |".into());
    let mut harness_fmu_s = None;
    if on("transit") {
        harness_fmu_s = Some(transit(opts, &mut t)?);
    }
    if on("boundary") {
        boundary(&mut t)?;
    }
    if on("compaction") {
        compaction(opts, &mut t)?;
    }
    if on("third-party") {
        third_party(opts, harness_fmu_s, &mut t)?;
    }
    if on("sweep") {
        sweep(&mut t)?;
    }
    if on("seats") {
        seats(&mut t)?;
    }
    if on("memory") {
        memory(opts, &mut t)?;
    }
    if on("reproduce") {
        // Both the full reproduction (what scripts/reproduce.sh runs) and --quick, each in a
        // child process (its own FMU loads, all cores through rayon), wall clock.
        let exe = std::env::current_exe().map_err(|e| Error::Other(e.to_string()))?;
        for quick in [false, true] {
            let out = std::env::temp_dir().join(format!("harness-bench-reproduce-{}", std::process::id()));
            let mut cmd = std::process::Command::new(&exe);
            cmd.args(["reproduce", "--quiet", "--out"]).arg(&out);
            if quick {
                cmd.arg("--quick");
            }
            let t0 = Instant::now();
            let status = cmd.stdout(std::process::Stdio::null()).status().map_err(|e| Error::Other(format!("cannot start harness reproduce: {e}")))?;
            let dt = t0.elapsed().as_secs_f64();
            let _ = std::fs::remove_dir_all(&out);
            t.row(&format!("`harness reproduce{}` end to end", if quick { " --quick" } else { "" }), secs(dt), format!("{status}; all cores (rayon)"));
        }
    }
    // Only on request: it is longer than every other section together.
    if opts.only.iter().any(|o| o == "calibration") {
        calibration(&mut t)?;
    }
    if on("user-calibration") {
        let (problem, hidden) = reproduction::user_calibration::synthetic().map_err(Error::Other)?;
        let ((dt, _), fit) = timed(|| problem.fit().map_err(Error::Other))?;
        let worst = problem.unknowns.iter().zip(&fit.x).map(|(u, x)| (x / hidden.get(&u.name).unwrap_or(f64::NAN) - 1.0).abs()).fold(0.0, f64::max);
        t.row(
            &format!("`harness calibrate`: {} unknowns of a synthetic machine from {} measured values", problem.unknowns.len(), fit.residuals.len()),
            secs(dt),
            format!("{} model evaluations; all cores (rayon); unknowns recovered within {:.1e} relative", fit.evaluations, worst),
        );
    }
    Ok(t.lines.join("\n") + "\n")
}

fn now_utc() -> String {
    std::process::Command::new("date")
        .args(["-u", "+%Y-%m-%d %H:%M UTC"])
        .output()
        .map(|o| String::from_utf8_lossy(&o.stdout).trim().to_string())
        .unwrap_or_default()
}

fn loadavg() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_default()
}

/// Column of a row-major recording.
fn column(data: &[f64], width: usize, j: usize) -> impl Iterator<Item = f64> + '_ {
    data.iter().skip(j).step_by(width).copied()
}

fn rms(x: impl Iterator<Item = f64>) -> f64 {
    let (mut s, mut n) = (0.0, 0usize);
    for v in x {
        s += v * v;
        n += 1;
    }
    (s / n.max(1) as f64).sqrt()
}

/// Best of `n` runs of `f` (seconds): on a shared machine the best run is the least disturbed.
fn best_of<T>(n: usize, mut f: impl FnMut() -> Result<(f64, T)>) -> Result<(f64, T)> {
    let mut best: Option<(f64, T)> = None;
    for _ in 0..n {
        let (dt, x) = f()?;
        if best.as_ref().is_none_or(|(b, _)| dt < *b) {
            best = Some((dt, x));
        }
    }
    Ok(best.expect("n >= 1"))
}
