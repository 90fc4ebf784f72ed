//! `transit`: the full transit vehicle through the master, the minimal loop and the monolithic floor.

use super::*;

/// Returns the master's run time of the three-FMU system (for the third-party ratios).
pub(super) fn transit(opts: &Options, t: &mut Table) -> Result<f64> {
    let stop = Some(opts.transit_stop);
    let builtin = bench_system("transit12.toml", stop)?;
    let three = bench_system("transit12-fmu.toml", stop)?;
    let steps = builtin.steps();
    // Wall clock (best of 3) and, as the figure that survives a busy machine, CPU time (best of 3).
    let mut cpu = [f64::INFINITY; 4];
    let (b_s, (b_t, b_rec)) = best_of(3, || time_master(&builtin).map(|(tm, r)| (tm.run_s, (tm, r))))?;
    let (f_s, (f_t, _)) = best_of(3, || time_master(&three).map(|(tm, r)| (tm.run_s, (tm, r))))?;
    let (d_s, d_rec) = best_of(3, || {
        let mut d = DirectLoop::new(&three)?;
        let ((w, c), rec) = timed(|| d.run())?;
        cpu[2] = cpu[2].min(c);
        Ok((w, rec))
    })?;
    let (m_s, m_rec) = best_of(3, || {
        let mut m = Monolithic::new(&builtin)?;
        let ((w, c), rec) = timed(|| m.run())?;
        cpu[3] = cpu[3].min(c);
        Ok((w, rec))
    })?;
    for _ in 0..3 {
        cpu[0] = cpu[0].min(time_master(&builtin)?.0.run_cpu_s);
        cpu[1] = cpu[1].min(time_master(&three)?.0.run_cpu_s);
    }
    let per = |s: f64| s / steps as f64 * 1e6;
    t.row(
        &format!(
            "transit vehicle, master, built-in terrain + Ride (12-DOF) + Seat FMUs, 1 ms, {} s, record every step",
            opts.transit_stop
        ),
        format!("{:.3} us/step", per(b_s)),
        format!("{steps} steps in {}; CPU {:.3} us/step; load {}", secs(b_s), per(cpu[0]), secs(b_t.load_s)),
    );
    t.row(
        "transit vehicle, master, Terrain + Ride + Seat FMUs (the exported SSP's system)",
        format!("{:.3} us/step", per(f_s)),
        format!("{} in {}; CPU {:.3} us/step; load {}", steps, secs(f_s), per(cpu[1]), secs(f_t.load_s)),
    );
    t.row(
        "same FMI calls from a minimal loop (time inside the 3 FMUs)",
        format!("{:.3} us/step", per(d_s)),
        format!("{}; CPU {:.3} us/step", secs(d_s), per(cpu[2])),
    );
    let own = (f_s - d_s) / (3.0 * steps as f64) * 1e6;
    t.row(
        "**master's own cost** (master - minimal loop) / (3 FMUs x steps)",
        format!("{:.3} us per FMU per step", own),
        format!("goal <= 0.3; from CPU times {:.3}", (cpu[1] - cpu[2]) / (3.0 * steps as f64) * 1e6),
    );
    t.row(
        "monolithic in-process (terrain library + ride + seat models, no FMI)",
        format!("{:.3} us/step", per(m_s)),
        format!("{}; CPU {:.3} us/step", secs(m_s), per(cpu[3])),
    );
    t.row(
        "**FMI-coupled / monolithic** (master, built-in terrain)",
        format!("{:.2}x", b_s / m_s),
        format!("goal <= 1.5x; from CPU times {:.2}x; Terrain.fmu variant {:.2}x", cpu[0] / cpu[3], f_s / m_s),
    );
    // Same vehicle, same schedule: the two must agree, else the floor is not the same model.
    let (w, cols) = (MONOLITHIC_COLUMNS.len() + 1, &b_rec.columns);
    let j = cols
        .iter()
        .position(|(n, _)| n == "seat.operator.a")
        .ok_or_else(|| Error::Other("transit12.toml records seat.operator.a".into()))?;
    let a_master = rms(b_rec.column(&cols[j].0).unwrap_or_default().into_iter());
    let a_mono = rms(column(&m_rec, w, 1 + MONOLITHIC_COLUMNS.iter().position(|c| *c == "seat.operator.a").expect("recorded")));
    // The minimal loop must compute the same vehicle as the master (else its time is not the
    // time inside the same FMUs): same Jacobi schedule, so the same numbers.
    let (_, f_rec) = time_master(&three)?;
    let jf = f_rec
        .columns
        .iter()
        .position(|(n, _)| n == "seat.operator.a")
        .ok_or_else(|| Error::Other("transit12-fmu.toml records seat.operator.a".into()))?;
    let a_three = rms(f_rec.column(&f_rec.columns[jf].0).unwrap_or_default().into_iter());
    let a_direct = rms(column(&d_rec, f_rec.columns.len() + 1, jf + 1));
    t.row(
        "cross-check: operator rms, master vs minimal loop (Terrain.fmu)",
        format!("{:.3e}", (a_three - a_direct).abs() / a_three),
        format!("relative difference ({a_three:.5} vs {a_direct:.5} m/s2)"),
    );
    // Every recorded value, every step: the same recording, so the time difference is the coupling's.
    let mut worst: f64 = 0.0;
    for (j, name) in MONOLITHIC_COLUMNS.iter().enumerate() {
        let master = b_rec.column(name).unwrap_or_default();
        let scale = master.iter().fold(0.0_f64, |m, x| m.max(x.abs())).max(f64::MIN_POSITIVE);
        let diff = master.iter().zip(column(&m_rec, w, j + 1)).fold(0.0_f64, |m, (a, b)| m.max((a - b).abs()));
        worst = worst.max(if master.len() * w == m_rec.len() { diff / scale } else { f64::INFINITY });
    }
    t.row(
        "cross-check: operator rms, master vs monolithic",
        format!("{:.3e}", (a_master - a_mono).abs() / a_master),
        format!("relative difference ({a_master:.5} vs {a_mono:.5} m/s2); all {} recorded columns, every step: largest difference {worst:.1e} of the column's peak", MONOLITHIC_COLUMNS.len()),
    );
    Ok(f_s)
}
