//! One run of a system file: master, recording, CSV and summary.
//!
//! What is kept when a run fails: the CSV is written as the run goes (under `<csv>.partial`,
//! renamed when the run ends, however it ends short of a crash), and the summary is written on
//! every exit path with `status` (complete, terminated-by-fmu, partial, interrupted), `end` (the
//! last recorded row) and, unless complete, what stopped the run: reason, instance, time and
//! FMI status. Both locations are created before the first step, so an unwritable output fails
//! before anything is simulated.

use crate::error::{Error, Result};
use crate::master::{CallWatch, End, Master, RunOptions, Sink};
use crate::record::{CsvStream, FmuUsed, Recording, Statistics, Status, Stopped, Summary};
use crate::system::{Algorithm, System};
use std::path::{Path, PathBuf};
use std::sync::atomic::AtomicI32;
use std::sync::{Arc, Mutex, PoisonError};
use std::time::{Duration, Instant};

pub struct Outcome {
    /// In memory: every recorded column with [`Config::keep`], else only the evaluated ones.
    pub recording: Recording,
    pub summary: Summary,
    pub csv: Option<PathBuf>,
    pub summary_file: Option<PathBuf>,
    /// What stopped a partial or interrupted run.
    pub error: Option<Error>,
}

/// How to run: where results go and what may stop the run.
pub struct Config<'a> {
    /// Directory for the CSV and summary (else as the system file says).
    pub out_dir: Option<&'a Path>,
    pub progress: bool,
    /// Write the CSV (streamed) and the summary.
    pub write: bool,
    /// Keep every recorded row in memory (refused with its size when it cannot fit).
    pub keep: bool,
    /// Set to a signal number by a SIGINT/SIGTERM handler: stop at the next step.
    pub interrupt: Option<&'static AtomicI32>,
    /// Per-call watchdog: a call into an FMU that has not returned after this long is reported
    /// (instance, call, simulation time), the results so far are written as partial, the
    /// unpacked FMUs removed and the process exits with `timeout_exit` (a hung call cannot be
    /// cancelled inside the process).
    pub timeout: Option<Duration>,
    pub timeout_exit: i32,
}

/// Runs `system` with every row in memory; writes the CSV and summary where the system file (or
/// `out_dir`) says. A run that does not complete (a fault, an interrupt) still writes both, marked
/// partial, and then returns the error that stopped it.
pub fn run(system: &System, out_dir: Option<&Path>, progress: bool, write: bool) -> Result<Outcome> {
    let mut o = execute(system, &Config { out_dir, progress, write, keep: true, interrupt: None, timeout: None, timeout_exit: 1 })?;
    match o.error.take() {
        Some(e) => Err(e),
        None => Ok(o),
    }
}

/// Everything recorded so far, shared with the watchdog thread.
struct Results {
    csv: Option<CsvStream>,
    stats: Statistics,
    memory: Recording,
    /// The columns kept in memory (None: all).
    select: Option<Vec<usize>>,
    /// Time of the last recorded row.
    last: f64,
}

struct Shared(Arc<Mutex<Results>>);

impl Sink for Shared {
    fn row(&mut self, t: f64, values: &[f64]) -> Result<()> {
        let mut r = self.0.lock().unwrap_or_else(PoisonError::into_inner);
        if let Some(c) = r.csv.as_mut() {
            c.row(t, values)?;
        }
        r.stats.row(t, values);
        match r.select.take() {
            None => r.memory.push_row(t, values),
            Some(sel) => {
                r.memory.push_selected(t, values, &sel);
                r.select = Some(sel);
            }
        }
        r.last = t;
        Ok(())
    }
}

/// Runs `system`. Errors before the first step (the system, the FMUs, the output location) are
/// returned as errors; a run that started always returns an [`Outcome`] with its status, files
/// written (with `write`), and the error that stopped it, if one did.
pub fn execute(system: &System, config: &Config) -> Result<Outcome> {
    let e = &system.experiment;
    let from = system.output.statistics_from.unwrap_or(e.start);
    if from > e.stop {
        return Err(Error::System {
            file: system.file.clone(),
            problem: format!("output.statistics_from = {from} s is after experiment.stop = {} s: the statistics would have no samples", e.stop),
        });
    }
    let mut master = Master::new(system)?;
    if system.log.level >= crate::fmu::logger::LogLevel::Warning {
        for w in &master.warnings {
            eprintln!("warning: {w}");
        }
    }
    let stem = system.stem();
    let columns = master.recorded_columns();
    let segment_columns = system.output.segments.as_ref().map(crate::segments::columns).unwrap_or_default();
    let evaluated: Vec<usize> = system
        .output
        .evaluate
        .iter()
        .map(|s| s.variable.as_str())
        .chain(segment_columns)
        .filter_map(|v| columns.iter().position(|(n, _)| *n == v))
        .collect::<std::collections::BTreeSet<_>>()
        .into_iter()
        .collect();
    let rows = system.steps() / system.output.every.unwrap_or(1) + 2;
    let (memory, select) = if config.keep {
        (Recording::new(columns.clone()), None)
    } else {
        (Recording::new(evaluated.iter().map(|&j| columns[j].clone()).collect()), Some(evaluated))
    };
    let kept = memory.columns.len();
    if config.keep || kept > 0 {
        crate::record::check_fits(rows, kept + 1, "the recording held in memory")?;
    }
    let (mut csv, mut summary_file) = (None, None);
    if config.write {
        // Outputs that would replace an input (the system file, an FMU, each other) are refused.
        let (c, s) = system.output_files(config.out_dir)?;
        csv = Some(CsvStream::create(&c, &columns)?);
        // The summary's location is checked now too; an old summary is removed only when the new
        // results are renamed into place (a run killed outright leaves the old pair intact).
        let probe = crate::record::partial_name(&s);
        if let Some(dir) = s.parent().filter(|d| !d.as_os_str().is_empty()) {
            std::fs::create_dir_all(dir).map_err(|e| Error::Io { path: dir.to_path_buf(), source: e })?;
        }
        std::fs::write(&probe, b"").map_err(|e| Error::Io { path: probe.clone(), source: e })?;
        summary_file = Some(s);
    }
    let results = Arc::new(Mutex::new(Results { csv, stats: Statistics::new(&columns, from), memory, select, last: f64::NAN }));
    let base = Summary {
        system: system.name.clone().unwrap_or_else(|| stem.clone()),
        tool: tool(),
        system_file: system.file.display().to_string(),
        overrides: system.overrides.clone(),
        status: Status::Complete,
        algorithm: match e.algorithm {
            Algorithm::Jacobi => "jacobi".into(),
            Algorithm::GaussSeidel => "gauss-seidel".into(),
        },
        step: e.step,
        start: e.start,
        stop: e.start + system.steps() as f64 * e.step,
        steps: system.steps(),
        end: e.start,
        statistics_from: from,
        samples: 0,
        stopped: None,
        warnings: master.warnings.clone(),
        variables: Default::default(),
        evaluation: Default::default(),
        // Hashing every FMU is for the summary file only: runs that write nothing (studies,
        // sweeps, seat selections) skip it.
        fmus: if config.write { fmus_used(system, &master)? } else { Default::default() },
        segments: Vec::new(),
    };
    if let Some(flag) = config.interrupt {
        master.set_interrupt(flag);
    }
    let watchdog = config.timeout.map(|limit| {
        let watch = Arc::new(CallWatch::default());
        master.set_watch(watch.clone());
        Watchdog::start(watch, limit, master.instance_names().to_vec(), master.unpacked_dirs(), results.clone(), base.clone(), summary_file.clone(), config.timeout_exit)
    });

    let end = master.run_into(&RunOptions { progress: config.progress }, &mut Shared(results.clone()));
    drop(watchdog);
    // The FMUs' libraries are closed and their unpacked directories removed before any file is
    // renamed: an interrupted run leaves nothing in TMPDIR.
    drop(master);
    let (status, stopped, error) = match end {
        Ok(End::Complete) => (Status::Complete, None, None),
        Ok(End::Terminated { instance, time }) => (
            Status::TerminatedByFmu,
            Some(Stopped { reason: format!("instance '{instance}' asked to end the run (fmi2Discard with fmi2Terminated = true)"), instance: Some(instance), time, fmi_status: Some("fmi2Discard".into()) }),
            None,
        ),
        Err(err) => {
            let (status, stopped) = describe(&err);
            (status, Some(stopped), Some(err))
        }
    };
    let mut r = Arc::try_unwrap(results).map_err(|_| Error::Other("internal: the results are still shared".into()))?.into_inner().unwrap_or_else(PoisonError::into_inner);
    let mut summary = fill(base, &r, status, stopped);
    let mut error = error;
    let fs = 1.0 / (e.step * system.output.every.unwrap_or(1) as f64);
    for spec in &system.output.evaluate {
        match crate::evaluate::evaluate(spec, &r.memory, from, fs) {
            Ok(figures) => {
                summary.evaluation.insert(spec.variable.clone(), figures);
            }
            // A run stopped early may be too short to evaluate: its own reason stands.
            Err(_) if error.is_some() => {}
            Err(err) => {
                summary.status = Status::Partial;
                summary.stopped = Some(Stopped { reason: format!("evaluation failed: {err}"), instance: None, time: summary.end, fmi_status: None });
                error = Some(err);
            }
        }
    }
    if let Some(spec) = &system.output.segments
        && error.is_none()
    {
        match crate::segments::segments(spec, &r.memory, &system.output.evaluate, fs) {
            Ok(s) => summary.segments = s,
            Err(err) => {
                summary.status = Status::Partial;
                summary.stopped = Some(Stopped { reason: format!("segments failed: {err}"), instance: None, time: summary.end, fmi_status: None });
                error = Some(err);
            }
        }
    }
    let csv_path = r.csv.as_ref().map(|c| c.path().to_path_buf());
    if let (Some(c), Some(s)) = (r.csv.take(), &summary_file) {
        publish(c, &summary, s)?;
        if let (Some(spec), Some(p)) = (&system.output.segments, &csv_path) {
            crate::record::write_atomically(&segments_file(p), crate::segments::csv(spec, &summary.segments).as_bytes())?;
        }
    }
    Ok(Outcome { recording: r.memory, summary, csv: csv_path, summary_file, error })
}

/// What the summary's `tool` says: the program that ran and this engine's version.
fn tool() -> String {
    let program = std::env::current_exe().ok().and_then(|p| p.file_stem().map(|s| s.to_string_lossy().into_owned())).unwrap_or_else(|| "?".into());
    format!("{program} (cosim {})", env!("CARGO_PKG_VERSION"))
}

/// Path, checksum and identity of each instance's FMU.
fn fmus_used(system: &System, master: &Master) -> Result<std::collections::BTreeMap<String, FmuUsed>> {
    use sha2::{Digest, Sha256};
    let mut out = std::collections::BTreeMap::new();
    for ((name, spec), md) in system.instances.iter().zip(master.descriptions()) {
        let path = std::path::absolute(&spec.fmu).unwrap_or_else(|_| spec.fmu.clone());
        let mut file = std::fs::File::open(&path).map_err(|e| Error::Io { path: path.clone(), source: e })?;
        let mut hash = Sha256::new();
        std::io::copy(&mut file, &mut hash).map_err(|e| Error::Io { path: path.clone(), source: e })?;
        let sha256 = hash.finalize().iter().map(|b| format!("{b:02x}")).collect();
        out.insert(
            name.clone(),
            FmuUsed { path: path.display().to_string(), sha256, guid: md.guid.clone(), model_name: md.model_name.clone(), generation_tool: md.generation_tool.clone() },
        );
    }
    Ok(out)
}

/// Where the per-segment table of the results CSV `csv` goes: `<stem>-segments.csv` beside it.
pub fn segments_file(csv: &Path) -> PathBuf {
    let stem = csv.file_stem().map_or("results".to_string(), |s| s.to_string_lossy().into_owned());
    csv.with_file_name(format!("{stem}-segments.csv"))
}

/// The status and the stop record of an error that ended a run.
fn describe(err: &Error) -> (Status, Stopped) {
    match err {
        Error::Interrupted { time, .. } => (Status::Interrupted, Stopped { reason: err.to_string(), instance: None, time: *time, fmi_status: None }),
        Error::Stopped { time, instance, status, .. } => {
            (Status::Partial, Stopped { reason: err.to_string(), instance: instance.clone(), time: *time, fmi_status: status.clone() })
        }
        other => (Status::Partial, Stopped { reason: other.to_string(), instance: None, time: f64::NAN, fmi_status: None }),
    }
}

/// The summary of what was recorded so far (statistics only when there are samples).
fn fill(mut s: Summary, r: &Results, status: Status, stopped: Option<Stopped>) -> Summary {
    s.status = status;
    s.stopped = stopped;
    s.samples = r.stats.samples;
    if !r.last.is_nan() {
        s.end = r.last;
    }
    if r.stats.samples > 0 {
        s.variables = r.stats.finish().into_iter().collect();
    }
    s
}

/// Renames the CSV into place and writes the summary; the old summary goes first, so a crash in
/// between leaves a CSV without a summary, never one beside a summary of another run.
fn publish(csv: CsvStream, summary: &Summary, path: &Path) -> Result<()> {
    match std::fs::remove_file(path) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => return Err(Error::Io { path: path.to_path_buf(), source: e }),
        _ => {}
    }
    csv.finish()?;
    summary.write(path)
}

/// The per-call watchdog thread (stopped when dropped).
struct Watchdog {
    done: Arc<std::sync::atomic::AtomicBool>,
    thread: Option<std::thread::JoinHandle<()>>,
}

impl Watchdog {
    #[allow(clippy::too_many_arguments)]
    fn start(
        watch: Arc<CallWatch>,
        limit: Duration,
        names: Vec<String>,
        dirs: Vec<PathBuf>,
        results: Arc<Mutex<Results>>,
        base: Summary,
        summary_file: Option<PathBuf>,
        exit: i32,
    ) -> Watchdog {
        let done = Arc::new(std::sync::atomic::AtomicBool::new(false));
        let stop = done.clone();
        let poll = (limit / 10).clamp(Duration::from_millis(1), Duration::from_millis(100));
        let thread = std::thread::spawn(move || {
            let mut seen = (u64::MAX, Instant::now());
            while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                std::thread::sleep(poll);
                let Some((seq, i, call, t)) = watch.current() else { continue };
                if seq != seen.0 {
                    seen = (seq, Instant::now());
                    continue;
                }
                if seen.1.elapsed() < limit {
                    continue;
                }
                let instance = names.get(i).cloned().unwrap_or_default();
                let reason = format!("instance '{instance}' did not return from {call} within --timeout {} s (called at t = {t} s)", limit.as_secs_f64());
                eprintln!("error: {reason}; the results so far are kept, marked partial");
                // The main thread is inside the FMU: it holds no lock on the results.
                let mut r = results.lock().unwrap_or_else(PoisonError::into_inner);
                let stopped = Stopped { reason, instance: Some(instance), time: t, fmi_status: None };
                let summary = fill(base.clone(), &r, Status::Partial, Some(stopped));
                if let (Some(c), Some(s)) = (r.csv.take(), &summary_file)
                    && let Err(e) = publish(c, &summary, s)
                {
                    eprintln!("error: {e}");
                }
                for d in &dirs {
                    let _ = std::fs::remove_dir_all(d);
                }
                // SAFETY: ends the process without running destructors (the hung thread still
                // runs the FMU's code; nothing may unload its library under it).
                unsafe { libc::_exit(exit) };
            }
        });
        Watchdog { done, thread: Some(thread) }
    }
}

impl Drop for Watchdog {
    fn drop(&mut self) {
        self.done.store(true, std::sync::atomic::Ordering::Relaxed);
        if let Some(t) = self.thread.take() {
            let _ = t.join();
        }
    }
}
