//! `memory`: peak RSS of runs whose recording is reduced on the fly or streamed to disk.

use super::*;

/// Peak resident set size of this process (VmHWM), kB.
pub fn peak_rss_kb() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    s.lines().find(|l| l.starts_with("VmHWM:"))?.split_whitespace().nth(1)?.parse().ok()
}

/// Child: one long run of transit12.toml with the recording reduced (or streamed to a file that
/// is deleted after); prints "VmHWM <kB> steps <n> seconds <s>".
pub(super) fn memory_child(hours: f64, mode: &str) -> Result<String> {
    // The system as it is (Jacobi): the divergence guard no longer mistakes a force rising out
    // of a near-zero stretch for divergence (it stopped this run at t = 664-684 s before).
    let sys = bench_system("transit12.toml", Some(hours * 3600.0))?;
    let mut m = Master::new(&sys)?;
    let cols = m.recorded_columns();
    let t0 = Instant::now();
    match mode {
        "reduce" => {
            let mut stats = cosim::record::Statistics::new(&cols, 5.0);
            m.run_into(&RunOptions { progress: false }, &mut stats)?;
        }
        "stream" => {
            let path = std::env::temp_dir().join(format!("harness-bench-stream-{}.csv", std::process::id()));
            let mut s = cosim::record::CsvStream::create(&path, &cols)?;
            let r = m.run_into(&RunOptions { progress: false }, &mut s).and_then(|_| s.finish());
            let _ = std::fs::remove_file(&path);
            let _ = std::fs::remove_file(cosim::record::partial_name(&path));
            r?;
        }
        other => {
            return Err(Error::Other(format!("memory mode {other}: reduce or stream")));
        }
    }
    let line = format!(
        "VmHWM {} steps {} seconds {:.3}",
        peak_rss_kb().unwrap_or(0),
        sys.steps(),
        t0.elapsed().as_secs_f64()
    );
    println!("{line}");
    Ok(line)
}

pub(super) fn memory(opts: &Options, t: &mut Table) -> Result<()> {
    let exe = std::env::current_exe().map_err(|e| Error::Other(e.to_string()))?;
    let child = |hours: f64, mode: &str| -> Result<(u64, f64)> {
        let out = std::process::Command::new(&exe)
            .args(["bench", "--memory-child", &format!("{hours}"), "--memory-mode", mode])
            .output()
            .map_err(|e| Error::Other(e.to_string()))?;
        let text = String::from_utf8_lossy(&out.stdout);
        if !out.status.success() {
            return Err(Error::Other(format!("memory child failed: {text}{}", String::from_utf8_lossy(&out.stderr))));
        }
        let w: Vec<&str> = text.split_whitespace().collect();
        let kb = w.get(1).and_then(|s| s.parse().ok()).unwrap_or(0);
        let s = w.get(5).and_then(|s| s.parse().ok()).unwrap_or(0.0);
        Ok((kb, s))
    };
    let long = opts.memory_hours;
    let short = long / 16.0;
    let (a, sa) = child(short, "reduce")?;
    let (b, sb) = child(long, "reduce")?;
    t.row(
        &format!("memory, transit vehicle, recording reduced on the fly: peak RSS at {short} h vs {long} h simulated (1 ms)"),
        format!("{a} kB vs {b} kB"),
        format!(
            "{:+.1}% for 16x the duration; {} and {}",
            100.0 * (b as f64 / a as f64 - 1.0),
            secs(sa),
            secs(sb)
        ),
    );
    let (c, sc) = child(short / 8.0, "stream")?;
    let (d, sd) = child(short, "stream")?;
    t.row(
        &format!("memory, recording streamed to CSV: peak RSS at {} h vs {short} h", short / 8.0),
        format!("{c} kB vs {d} kB"),
        format!(
            "{:+.1}% for 8x the duration; {} and {}",
            100.0 * (d as f64 / c as f64 - 1.0),
            secs(sc),
            secs(sd)
        ),
    );
    Ok(())
}
