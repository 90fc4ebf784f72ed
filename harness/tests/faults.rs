//! `harness run` as a process: exit codes by how a run ends, a real SIGTERM, the per-call
//! watchdog on a hung FMU (the fault-injection FMU of cosim/tests/data/Fault.c).

#[path = "../../cosim/tests/common/mod.rs"]
mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::{Command, Output};
use std::time::{Duration, Instant};

/// A system of one fault instance (mode, at) and a sine-driven second one, recording both.
fn system(dir: &Path, name: &str, mode: i32, at: f64, stop: f64, step: f64) -> PathBuf {
    system_with(dir, name, mode, at, stop, step, "")
}

/// The same with `f_keys` added to instance f (e.g. `out_of_process = true`).
fn system_with(dir: &Path, name: &str, mode: i32, at: f64, stop: f64, step: f64, f_keys: &str) -> PathBuf {
    let fmu = fault_fmu();
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(
        &path,
        format!(
            "[experiment]\nstop = {stop:?}\nstep = {step:?}\n[instances.f]\nfmu = \"{0}\"\nparameters = {{ mode = {mode}, at = {at:?} }}\n{f_keys}\n\
             [instances.g]\nfmu = \"{0}\"\n[signals.s]\nkind = \"sine\"\namplitude = 1.0\nfrequency = 1.0\n\
             [[connections]]\nfrom = \"s.y\"\nto = \"g.u\"\n[output]\nrecord = [\"f.y\", \"g.y\"]\n",
            fmu.display()
        ),
    )
    .unwrap();
    path
}

/// A fresh directory for results and another used as the child's TMPDIR (where FMUs unpack).
fn dirs(name: &str) -> (PathBuf, PathBuf) {
    let base = scratch().join("faults-cli").join(name);
    let _ = std::fs::remove_dir_all(&base);
    let (out, tmp) = (base.join("out"), base.join("tmp"));
    std::fs::create_dir_all(&out).unwrap();
    std::fs::create_dir_all(&tmp).unwrap();
    (out, tmp)
}

fn harness(tmp: &Path) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_harness"));
    c.env("TMPDIR", tmp);
    c
}

fn run(sys: &Path, out: &Path, tmp: &Path, extra: &[&str]) -> Output {
    harness(tmp).arg("run").arg(sys).arg("--out").arg(out).arg("-q").args(extra).output().unwrap()
}

fn text(o: &Output) -> String {
    format!("{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr))
}

/// Every CSV line after the header: complete rows of three numbers.
fn rows(csv: &Path) -> Vec<Vec<f64>> {
    let text = std::fs::read_to_string(csv).unwrap();
    assert!(text.ends_with('\n'), "{} ends mid-line", csv.display());
    text.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap_or_else(|_| panic!("bad line {l:?}"))).collect()).collect()
}

fn empty(dir: &Path) -> bool {
    std::fs::read_dir(dir).unwrap().next().is_none()
}

#[test]
fn exit_codes_say_how_the_run_ended() {
    let (out, tmp) = dirs("codes");
    // 0: complete.
    let o = run(&system(&out, "complete", 0, 1e300, 1.0, 0.1), &out, &tmp, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    // 0: the FMU asked to terminate at 0.5 s.
    let o = run(&system(&out, "terminated", 7, 0.5, 1.0, 0.1), &out, &tmp, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    assert!(text(&o).contains("ended at t = 0.5 s: instance 'f' asked to end the run"), "{}", text(&o));
    assert_eq!(rows(&out.join("terminated.csv")).len(), 6);
    // 3: partial (fmi2Error at 0.5 s), results kept.
    let o = run(&system(&out, "error", 2, 0.5, 1.0, 0.1), &out, &tmp, &[]);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    assert!(text(&o).contains("error: at t = 0.5 s: f: fmi2DoStep returned fmi2Error") && text(&o).contains("marked partial"), "{}", text(&o));
    assert_eq!(rows(&out.join("error.csv")).len(), 6);
    assert!(std::fs::read_to_string(out.join("error-summary.toml")).unwrap().contains("status = \"partial\""));
    // 1: invalid input (a step that does not divide the run), nothing written.
    let o = run(&system(&out, "invalid", 0, 1e300, 1.0, 0.6), &out, &tmp, &[]);
    assert_eq!(o.status.code(), Some(1), "{}", text(&o));
    assert!(text(&o).contains("experiment.step = 0.6 s does not divide"), "{}", text(&o));
    assert!(!out.join("invalid.csv").exists());
    // 2: a malformed command line (clap).
    let o = harness(&tmp).args(["run", "--no-such-flag"]).output().unwrap();
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(empty(&tmp), "unpacked FMUs left in TMPDIR");
}

/// A real SIGTERM on a 1e9-step run: it stops at the next step, exits 143, keeps a complete CSV
/// (every line whole) with a summary marked interrupted, and removes the unpacked FMUs. The
/// run's memory stays bounded while it streams (it reserved 24 GB up front before).
#[test]
fn sigterm_keeps_the_results_and_cleans_up() {
    let (out, tmp) = dirs("sigterm");
    let sys = system(&out, "long", 0, 1e300, 1e6, 1e-3);
    let mut child = harness(&tmp).arg("run").arg(&sys).arg("--out").arg(&out).arg("-q").spawn().unwrap();
    let partial = out.join("long.csv.partial");
    let t0 = Instant::now();
    while std::fs::metadata(&partial).map_or(0, |m| m.len()) < 1 << 20 {
        assert!(t0.elapsed() < Duration::from_secs(60), "no results streamed after 60 s");
        std::thread::sleep(Duration::from_millis(50));
    }
    let status = std::fs::read_to_string(format!("/proc/{}/status", child.id())).unwrap();
    let rss_kb: f64 = status.lines().find(|l| l.starts_with("VmRSS:")).unwrap().split_whitespace().nth(1).unwrap().parse().unwrap();
    assert!(rss_kb < 100e3, "resident memory {rss_kb} kB while streaming");
    assert!(!empty(&tmp), "the FMUs are unpacked in TMPDIR during the run");
    // SAFETY: signalling our own child.
    assert_eq!(unsafe { libc::kill(child.id() as i32, libc::SIGTERM) }, 0);
    let code = child.wait().unwrap();
    assert_eq!(code.code(), Some(143), "{code:?}");
    let rows = rows(&out.join("long.csv"));
    assert!(rows.len() > 1000, "{} rows", rows.len());
    let summary = std::fs::read_to_string(out.join("long-summary.toml")).unwrap();
    let end = rows.last().unwrap()[0];
    assert!(summary.contains("status = \"interrupted\"") && summary.contains("interrupted by SIGTERM") && summary.contains(&format!("end = {end}")), "{summary}");
    assert!(summary.contains(&format!("samples = {}", rows.len())), "{summary}");
    assert!(!partial.exists());
    assert!(empty(&tmp), "unpacked FMUs left in TMPDIR: {:?}", std::fs::read_dir(&tmp).unwrap().collect::<Vec<_>>());
}

/// An FMU that hangs in doStep at 0.5 s: with --timeout 1 the harness names the instance, the
/// call and the time, writes the results so far marked partial, removes the unpacked FMUs and
/// exits 3 (without the watchdog it would hang for ever).
#[test]
fn the_watchdog_ends_a_hung_call() {
    let (out, tmp) = dirs("hang");
    let sys = system(&out, "hang", 5, 0.5, 1.0, 0.1);
    let t0 = Instant::now();
    let o = run(&sys, &out, &tmp, &["--timeout", "1"]);
    let took = t0.elapsed().as_secs_f64();
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    assert!((1.0..10.0).contains(&took), "took {took} s");
    assert!(text(&o).contains("instance 'f' did not return from fmi2DoStep within --timeout 1 s (called at t = 0.5 s)"), "{}", text(&o));
    let rows = rows(&out.join("hang.csv"));
    assert_eq!((rows.len(), rows.last().unwrap()[0]), (6, 0.5));
    let summary = std::fs::read_to_string(out.join("hang-summary.toml")).unwrap();
    assert!(summary.contains("status = \"partial\"") && summary.contains("instance = \"f\"") && summary.contains("time = 0.5"), "{summary}");
    assert!(empty(&tmp), "unpacked FMUs left in TMPDIR");
    let o = run(&sys, &out, &tmp, &["--timeout", "0"]);
    assert!(o.status.code() == Some(1) && text(&o).contains("--timeout 0: must be a positive number of seconds"), "{}", text(&o));
}

/// `out_of_process = true`: the FMU runs in a `harness fmu-proxy` child. Its results equal the
/// in-process run's byte for byte; its fmi2Error arrives with the FMU's message; a SIGSEGV in its
/// doStep at 0.5 s becomes an error naming the instance, the call, the signal and the time, with
/// the results so far kept (exit 3) and nothing left in TMPDIR. In process the same crash kills
/// the harness.
#[test]
fn an_out_of_process_fmu_that_crashes_is_an_error_of_its_instance() {
    let (out, tmp) = dirs("proxy");
    let o = run(&system(&out, "inproc", 0, 1e300, 1.0, 0.1), &out, &tmp, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let o = run(&system_with(&out, "outproc", 0, 1e300, 1.0, 0.1, "out_of_process = true"), &out, &tmp, &[]);
    assert_eq!(o.status.code(), Some(0), "{}", text(&o));
    let (a, b) = (std::fs::read_to_string(out.join("inproc.csv")).unwrap(), std::fs::read_to_string(out.join("outproc.csv")).unwrap());
    assert!(a == b && a.lines().count() == 12, "{a}\n---\n{b}");

    let o = run(&system_with(&out, "proxy-error", 2, 0.5, 1.0, 0.1, "out_of_process = true"), &out, &tmp, &[]);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    assert!(text(&o).contains("at t = 0.5 s: f: fmi2DoStep returned fmi2Error; the FMU logged:\n  [f] Error logStatusError: injected error at t = 0.5"), "{}", text(&o));

    let o = run(&system_with(&out, "crash", 6, 0.5, 1.0, 0.1, "out_of_process = true"), &out, &tmp, &[]);
    assert_eq!(o.status.code(), Some(3), "{}", text(&o));
    assert!(text(&o).contains("at t = 0.5 s: f: fmi2DoStep returned no answer: the FMU's process was killed by signal 11 (SIGSEGV)"), "{}", text(&o));
    assert_eq!(rows(&out.join("crash.csv")).len(), 6);
    let summary = std::fs::read_to_string(out.join("crash-summary.toml")).unwrap();
    assert!(summary.contains("status = \"partial\"") && summary.contains("instance = \"f\"") && summary.contains("time = 0.5"), "{summary}");
    assert!(empty(&tmp), "unpacked FMUs left in TMPDIR: {:?}", std::fs::read_dir(&tmp).unwrap().collect::<Vec<_>>());

    let o = run(&system(&out, "crash-in-process", 6, 0.5, 1.0, 0.1), &out, &tmp, &[]);
    use std::os::unix::process::ExitStatusExt;
    assert_eq!(o.status.signal(), Some(libc::SIGSEGV), "{}", text(&o));
}
