//! `compaction`: the coupled compaction vehicle (Compaction + 7-DOF Ride + Seat FMUs at its 1e-4 s
//! step, harness/scenarios/compaction.toml) on both soil models, against the transit vehicle
//! (Terrain + 12-DOF Ride + Seat FMUs, 1 ms) measured in the same run: issue 16's target is at most
//! 5x the transit vehicle's cost per step with the rolling drum.

use super::*;

/// The compaction vehicle's cost per step may be at most this multiple of the transit vehicle's.
pub const TARGET_RATIO: f64 = 5.0;

/// Best-of-3 CPU and wall time per step of `sys` through the master, us.
fn per_step(sys: &System) -> Result<(f64, f64, Timed)> {
    let mut cpu = f64::INFINITY;
    let (wall, tm) = best_of(3, || {
        let (tm, _) = time_master(sys)?;
        cpu = cpu.min(tm.run_cpu_s);
        Ok((tm.run_s, tm))
    })?;
    let n = sys.steps() as f64;
    Ok((cpu / n * 1e6, wall / n * 1e6, tm))
}

pub(super) fn compaction(opts: &Options, t: &mut Table) -> Result<()> {
    let transit = bench_system("transit12-fmu.toml", Some(opts.transit_stop))?;
    let (tr_cpu, tr_wall, _) = per_step(&transit)?;
    t.row(
        &format!("transit vehicle for the ratio below (Terrain + Ride 12-DOF + Seat FMUs), 1 ms, {} s, record every step", opts.transit_stop),
        format!("{tr_cpu:.3} us/step (CPU)"),
        format!("wall {tr_wall:.3} us/step; best of 3"),
    );
    let mut ratios = Vec::new();
    for (model, name) in [(1, "rolling drum (`soil.model = 1`, default)"), (0, "stationary soil (`soil.model = 0`)")] {
        let sys = load_system(&repo_root().join("harness/scenarios/compaction.toml"), None, &[format!("compaction.soil.model={model}")])?;
        let (cpu, wall, tm) = per_step(&sys)?;
        t.row(
            &format!("compaction vehicle (Compaction + Ride 7-DOF + Seat FMUs), {name}, {:e} s, {} s, record every {}", sys.experiment.step, sys.experiment.stop, sys.output.every.unwrap_or(1)),
            format!("{cpu:.2} us/step (CPU)"),
            format!("wall {wall:.2} us/step; {} steps in {}, load {}; best of 3", tm.steps, secs(tm.run_s), secs(tm.load_s)),
        );
        ratios.push(cpu / tr_cpu);
    }
    t.row(
        "**compaction / transit vehicle, cost per step** (CPU, same run)",
        format!("{:.2}x rolling, {:.2}x stationary", ratios[0], ratios[1]),
        format!("goal <= {TARGET_RATIO}x (issue 16) with the rolling drum: {}", if ratios[0] <= TARGET_RATIO { "met" } else { "**not met**" }),
    );
    Ok(())
}
