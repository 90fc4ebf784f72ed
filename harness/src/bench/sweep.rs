//! `sweep`: independent runs on 1 and on all cores.

use super::*;

/// One sweep job: the transit vehicle (12-DOF, suspension seat) for 120 s on its own seed,
/// instantiated per job; the FMUs are unpacked and dlopen'ed once per process (the sweep holds a
/// `fmu::keep_loaded` scope).
fn sweep_job(seed: usize) -> Result<f64> {
    let sys = load_system(
        &benches_dir().join("systems/transit12.toml"),
        Some(SWEEP_STOP),
        &[format!("terrain.seed={}", seed + 1)],
    )?;
    let mut m = Master::new(&sys)?;
    let mut stats = cosim::record::Statistics::new(&m.recorded_columns(), 5.0);
    m.run_into(&RunOptions { progress: false }, &mut stats)?;
    Ok(stats.finish()[0].1.rms)
}

const SWEEP_STOP: f64 = 120.0;

pub(super) fn sweep(t: &mut Table) -> Result<()> {
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    let jobs = 4 * cores;
    let time_on = |threads: usize| -> Result<(f64, Vec<f64>)> {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::Other(e.to_string()))?;
        let t0 = Instant::now();
        let _loaded = cosim::fmu::keep_loaded();
        let r: Result<Vec<f64>> = pool.install(|| {
            use rayon::prelude::*;
            (0..jobs).into_par_iter().map(sweep_job).collect()
        });
        Ok((t0.elapsed().as_secs_f64(), r?))
    };
    // Best of 3 each, alternating (a 0.5-2 s run on this shared machine varies by 30%).
    let (mut t1, mut tn, mut r1, mut rn) = (f64::INFINITY, f64::INFINITY, vec![], vec![]);
    for _ in 0..3 {
        let (a, ra) = time_on(1)?;
        let (b, rb) = time_on(cores)?;
        (t1, tn, r1, rn) = (t1.min(a), tn.min(b), ra, rb);
    }
    if r1 != rn {
        return Err(Error::Other("sweep: results depend on the number of threads".into()));
    }
    let eff = t1 / (tn * cores as f64);
    // Control: the same number of monolithic runs (no FMI, no loading, no files): if these do not
    // scale either, the cores are busy with other work, not serialised by the harness.
    let mono = |threads: usize| -> Result<f64> {
        let sys = load_system(&benches_dir().join("systems/transit12.toml"), Some(SWEEP_STOP), &[])?;
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .map_err(|e| Error::Other(e.to_string()))?;
        let t0 = Instant::now();
        let r: Result<Vec<usize>> = pool.install(|| {
            use rayon::prelude::*;
            (0..jobs).into_par_iter().map(|_| Monolithic::new(&sys)?.run().map(|v| v.len())).collect()
        });
        r?;
        Ok(t0.elapsed().as_secs_f64())
    };
    let (mut c1, mut cn) = (f64::INFINITY, f64::INFINITY);
    for _ in 0..3 {
        (c1, cn) = (c1.min(mono(1)?), cn.min(mono(cores)?));
    }
    t.row(
        &format!("control: {jobs} monolithic runs (no FMI, no files), 1 vs {cores} cores"),
        format!("{} vs {}", secs(c1), secs(cn)),
        format!(
            "speed-up {:.2}x, efficiency {:.0}%: what this machine gives right now",
            c1 / cn,
            100.0 * c1 / (cn * cores as f64)
        ),
    );
    t.row(
        &format!("sweep: {jobs} transit runs ({SWEEP_STOP} s each, own seeds, load included), 1 vs {cores} cores"),
        format!("{} vs {}", secs(t1), secs(tn)),
        format!(
            "speed-up {:.2}x, efficiency {:.0}% (goal >= 90%), {:.0}% of the control's; identical results",
            t1 / tn,
            100.0 * eff,
            100.0 * eff / (c1 / (cn * cores as f64))
        ),
    );
    Ok(())
}
