//! `calibration`: `harness reproduce --calibrate`'s fit as that command runs it (same settings,
//! seeds, starts and evaluation budgets, all cores), written to a temporary file instead of
//! fmu-ride/data/calibration.toml: the joint fit, its full-resolution score, and the "lowest rms
//! alone" global searches, each with wall and CPU time (every thread of the process),
//! evaluations and the objective reached.

use super::*;
use reproduction::calibrate::{self, EVALUATIONS};
use std::sync::atomic::Ordering;

/// CPU seconds of the whole process (all threads), user + system.
fn process_cpu_s() -> f64 {
    // SAFETY: getrusage fills the zeroed struct it is given; RUSAGE_SELF is always valid.
    let mut r: libc::rusage = unsafe { std::mem::zeroed() };
    unsafe { libc::getrusage(libc::RUSAGE_SELF, &mut r) };
    let tv = |t: libc::timeval| t.tv_sec as f64 + t.tv_usec as f64 * 1e-6;
    tv(r.ru_utime) + tv(r.ru_stime)
}

/// Wall and process CPU seconds of `f`, and the objective evaluations it made.
fn measured<T>(f: impl FnOnce() -> std::result::Result<T, String>) -> Result<(f64, f64, usize, T)> {
    let (t0, c0, e0) = (Instant::now(), process_cpu_s(), EVALUATIONS.load(Ordering::Relaxed));
    let x = f().map_err(Error::Other)?;
    Ok((t0.elapsed().as_secs_f64(), process_cpu_s() - c0, EVALUATIONS.load(Ordering::Relaxed) - e0, x))
}

fn cost(wall: f64, cpu: f64, evals: usize) -> String {
    format!("wall {wall:.1} s, CPU {cpu:.1} s, {evals} evaluations, {:.2} ms CPU/evaluation", 1e3 * cpu / evals.max(1) as f64)
}

pub(super) fn calibration(t: &mut Table) -> Result<()> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let base = reproduction::tables::Inputs::identified(reproduction::thesis::Thesis::embedded().map_err(Error::Other)?).map_err(Error::Other)?;
    let (starts, evals, seed, command) = reproduction::calibration_settings(false);
    let load = loadavg();
    let (wall, cpu, n, runs) = measured(|| Ok(calibrate::joint_runs(&base, starts, evals, seed)))?;
    let best = calibrate::best_run(&runs).map_err(Error::Other)?;
    let starts_note = runs
        .iter()
        .map(|r| format!("{}: {:.5} after {} (best every {}: {})", r.start, r.objective, r.evaluations, calibrate::TRACE_EVERY, r.trace.iter().map(|j| format!("{j:.4}")).collect::<Vec<_>>().join(" ")))
        .collect::<Vec<_>>()
        .join("; ");
    t.row(
        &format!("`{command}`: joint fit ({starts} local starts + 1 global on the shared unknowns, then every unknown free from the best two; {evals} evaluations per local search, seed {seed})"),
        secs(wall),
        format!("{}; objective {:.6} on the fit's grid; {cores} cores; load average before {load}; {starts_note}", cost(wall, cpu, n), best.objective),
    );
    let (wall_a, cpu_a, n_a, alone) = measured(|| calibrate::alone_searches(&base, &best.u, evals, seed))?;
    t.row(
        &format!("`--calibrate`: lowest rms of each table alone ({} global searches: modes ignored, and held)", alone.len()),
        secs(wall_a),
        format!("{}; rms {}; load average after {}", cost(wall_a, cpu_a, n_a), alone.iter().map(|a| format!("{}{} {:.4}", a.table, if a.modes_held { " (modes held)" } else { "" }, a.rms)).collect::<Vec<_>>().join(", "), loadavg()),
    );
    let c = fmu_ride::calibration::Calibration { command, seed, starts, evaluations: runs.iter().map(|r| r.evaluations).sum(), x: calibrate::to_x(&best.u), alone };
    let (wall_s, cpu_s, _, fit) = measured(|| calibrate::score(&base, c))?;
    let file = std::env::temp_dir().join(format!("harness-bench-calibration-{}.toml", std::process::id()));
    std::fs::write(&file, fit.calibration.to_toml(&reproduction::calibration_summary(&fit))).map_err(|e| Error::Io { path: file.clone(), source: e })?;
    let committed = calibrate::score(&base, fmu_ride::calibration::Calibration::committed().map_err(Error::Other)?).map_err(Error::Other)?.objective;
    t.row(
        "`--calibrate`: total (joint fit + alone searches + full-resolution score)",
        secs(wall + wall_a + wall_s),
        format!("CPU {:.1} s; objective {:.6} at full resolution (committed calibration.toml: {committed:.6}); written to {}", cpu + cpu_a + cpu_s, fit.objective, file.display()),
    );
    Ok(())
}
