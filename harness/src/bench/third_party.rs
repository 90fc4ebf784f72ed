//! `third-party`: libcosim and FMPy on the SSP export of the same vehicle.

use super::*;

pub(super) fn third_party(opts: &Options, harness_fmu_s: Option<f64>, t: &mut Table) -> Result<()> {
    let stop = opts.transit_stop;
    let sys = bench_system("transit12.toml", Some(stop))?;
    // The harness on the same three-FMU system, measured here, best of 5, and again after the
    // third-party runs (the better of the two is used): on a shared machine a single sample
    // of 0.2 s can be twice too slow.
    let three = bench_system("transit12-fmu.toml", Some(stop))?;
    let measure = || best_of(5, || time_master(&three).map(|(tm, _)| (tm.run_s, ()))).map(|(s, _)| s);
    let mut harness_s = harness_fmu_s.unwrap_or(f64::INFINITY).min(measure()?);
    if !opts.python.exists() {
        t.row(
            "third-party masters",
            "not run".into(),
            format!("{} missing: bash scripts/setup.sh", opts.python.display()),
        );
        return Ok(());
    }
    let dir = tempfile::tempdir().map_err(|e| Error::Other(e.to_string()))?;
    let ssp = dir.path().join("transit12.ssp");
    cosim::ssp::export(&sys, &repo_root().join("target/fmu/Terrain.fmu"), &ssp)?;
    let names: Vec<String> = sys.output.record.clone().unwrap_or_default();
    let script = benches_dir().join("thirdparty.py");
    let mut one = |tool: &str, pin: bool| -> Result<f64> {
        let mut cmd = if pin {
            let mut c = std::process::Command::new("taskset");
            c.args(["-c", "0"]).arg(&opts.python);
            c
        } else {
            std::process::Command::new(&opts.python)
        };
        let out = cmd
            .arg(&script)
            .arg(tool)
            .arg(&ssp)
            .arg(format!("{:?}", sys.experiment.step))
            .arg(format!("{stop:?}"))
            .args(&names)
            .output()
            .map_err(|e| Error::Other(format!("{tool}: {e}")))?;
        let text = String::from_utf8_lossy(&out.stdout);
        if !out.status.success() {
            return Err(Error::Other(format!("{tool} failed: {}{}", text, String::from_utf8_lossy(&out.stderr))));
        }
        let field = |k: &str| -> Option<f64> { text.split(&format!("\"{k}\": ")).nth(1)?.split([',', '}']).next()?.trim().parse().ok() };
        let sim = field("simulate_s").ok_or_else(|| Error::Other(format!("{tool}: unreadable output {text}")))?;
        let load = field("load_s").unwrap_or(0.0);
        t.row(
            &format!(
                "{tool}{} on the exported SSP, same step, stop, recording",
                if pin { ", pinned to one core" } else { "" }
            ),
            format!("{:.2} us/step", sim / sys.steps() as f64 * 1e6),
            format!("stepping {} (load {})", secs(sim), secs(load)),
        );
        Ok(sim)
    };
    let lc = one("libcosim", false)?;
    let lc1 = one("libcosim", true)?;
    let fm = one("fmpy", false)?;
    harness_s = harness_s.min(measure()?);
    t.row(
        "**ratios** (third-party stepping / harness run, Terrain + Ride + Seat FMUs)",
        format!("libcosim {:.0}x (pinned {:.0}x), FMPy {:.0}x", lc / harness_s, lc1 / harness_s, fm / harness_s),
        format!("goals libcosim >= 10x, FMPy >= 30x; harness {} for {} steps", secs(harness_s), sys.steps()),
    );
    Ok(())
}
