//! `seeds`: the transit vehicle on many realisations of the track, shardable (`--shard k/N`).

use super::*;

/// One run of the seed study: the transit vehicle on the test track realised with one seed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeedResult {
    pub seed: i64,
    /// Unweighted rms over t >= 5 s (m/s2).
    pub operator_rms: f64,
    pub cab_rms: f64,
}

/// The seed study's job list: seeds 1..=n, each `stop` seconds (the fingerprint covers both, so
/// shards of different studies cannot be merged).
fn seed_jobs(n: usize, stop: f64) -> (Vec<i64>, String) {
    let seeds: Vec<i64> = (1..=n as i64).collect();
    let lines: Vec<String> = seeds.iter().map(|s| format!("transit12.toml terrain.seed={s} stop={stop:?}")).collect();
    let fp = cosim::shard::fingerprint(lines.iter().map(|l| l.as_str()));
    (seeds, fp)
}

pub fn seed_job(seed: i64, stop: f64) -> Result<SeedResult> {
    let sys = load_system(&benches_dir().join("systems/transit12.toml"), Some(stop), &[format!("terrain.seed={seed}")])?;
    let mut m = Master::new(&sys)?;
    let cols = m.recorded_columns();
    let col = |name: &str| {
        cols.iter()
            .position(|(n, _)| n == name)
            .ok_or_else(|| Error::Other(format!("transit12.toml records {name}")))
    };
    let (jo, jc) = (col("seat.operator.a")?, col("ride.cab.z.a")?);
    let mut stats = cosim::record::Statistics::new(&cols, 5.0);
    m.run_into(&RunOptions { progress: false }, &mut stats)?;
    let rms = stats.finish();
    Ok(SeedResult {
        seed,
        operator_rms: rms[jo].1.rms,
        cab_rms: rms[jc].1.rms,
    })
}

/// The report of the seed study, from the results in job order (the same text whether they
/// come from one run or from merged shards).
pub fn seed_report(results: &[SeedResult]) -> String {
    use std::fmt::Write as _;
    let mut s = String::from("| seed | operator rms (m/s2) | cab rms (m/s2) |\n| --- | --- | --- |\n");
    for r in results {
        let _ = writeln!(s, "| {} | {:.6} | {:.6} |", r.seed, r.operator_rms, r.cab_rms);
    }
    let n = results.len().max(1) as f64;
    let mean = results.iter().map(|r| r.operator_rms).sum::<f64>() / n;
    let sd = (results.iter().map(|r| (r.operator_rms - mean).powi(2)).sum::<f64>() / (n - 1.0).max(1.0)).sqrt();
    let _ = writeln!(
        s,
        "\n{} seeds: operator rms mean {mean:.6} m/s2, standard deviation {sd:.6} m/s2 (seed to seed)",
        results.len()
    );
    s
}

/// The seed study: all seeds on all cores, or one shard written to a file for a later merge.
pub(super) fn seeds(opts: &Options) -> Result<String> {
    let (seeds, fp) = seed_jobs(opts.seeds, opts.seed_stop);
    let _loaded = cosim::fmu::keep_loaded();
    match opts.shard {
        Some(shard) => {
            let out = opts
                .shard_out
                .clone()
                .unwrap_or_else(|| PathBuf::from(format!("seeds-shard-{}-of-{}.toml", shard.k, shard.n)));
            let file = cosim::shard::run_shard("transit seed study", shard, seeds.len(), fp, |i| seed_job(seeds[i], opts.seed_stop))?;
            file.write(&out).map_err(Error::Other)?;
            let line = format!("shard {shard}: {} of {} runs, results in {}", file.results.len(), seeds.len(), out.display());
            println!("{line}");
            Ok(line)
        }
        None => {
            use rayon::prelude::*;
            let results: Vec<SeedResult> = seeds.par_iter().map(|&s| seed_job(s, opts.seed_stop)).collect::<Result<_>>()?;
            let report = seed_report(&results);
            print!("{report}");
            Ok(report)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Shards of the seed study, written and merged, give the unsharded report exactly.
    #[test]
    fn sharded_seed_study_merges_into_the_same_report() {
        // Past the 5 s the statistics leave out.
        let (n, stop) = (3, 6.0);
        let (seeds, fp) = seed_jobs(n, stop);
        let whole: Vec<SeedResult> = seeds
            .iter()
            .map(|&s| seed_job(s, stop).unwrap_or_else(|e| panic!("{e} (the FMUs: cargo xtask fmu)")))
            .collect();
        let dir = tempfile::tempdir().unwrap();
        let mut files = Vec::new();
        for k in [2, 1] {
            let shard = cosim::shard::Shard::new(k, 2).unwrap();
            let f = cosim::shard::run_shard("transit seed study", shard, n, fp.clone(), |i| seed_job(seeds[i], stop)).unwrap();
            let path = dir.path().join(format!("{k}.toml"));
            f.write(&path).unwrap();
            files.push(cosim::shard::ShardFile::<SeedResult>::read(&path).unwrap());
        }
        let merged = cosim::shard::merge(files).unwrap();
        assert_eq!(seed_report(&merged), seed_report(&whole));
        // Different seeds give different realisations (else the study would prove nothing).
        assert_ne!(whole[0].operator_rms, whole[1].operator_rms);
    }
}
