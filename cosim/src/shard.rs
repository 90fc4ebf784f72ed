//! Deterministic shards of a sweep's job list (`--shard k/N`) and the merge of their results, so
//! that an existing batch system (a Slurm job array, any scheduler that starts N copies with an
//! index) spreads a large study over machines without a distribution layer of our own.
//!
//! - A job list is whatever the sweep enumerates, in its own fixed order, with an estimated cost
//!   per job. Shard k of N owns the jobs a deterministic greedy balance gives it: jobs in
//!   decreasing cost (ties by index) each go to the least loaded shard (ties to the lowest k), so
//!   every copy of the command computes the same split. With equal costs this is i mod N = k - 1.
//!   (Interleaving alone put every boundary search of the section 5.3 sweeps, a job of about 35
//!   runs listed every 8th, in shard 1 of 2: 8.9 s against 1.0 s.)
//! - Each shard writes a [`ShardFile`]: the shard, the length of the job list, a fingerprint of
//!   the job list and its results by job index.
//! - [`merge`] checks that the files belong to one job list (same length, same fingerprint, same
//!   N), that no job is there twice and none is missing (naming them), and returns the results in
//!   job order: exactly what the unsharded run computes, so the same report follows from it.

use serde::de::DeserializeOwned;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Shard k of N (1-based k, as Slurm's SLURM_ARRAY_TASK_ID with `--array=1-N`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub struct Shard {
    pub k: usize,
    pub n: usize,
}

impl Shard {
    /// The whole job list (no sharding).
    pub const ALL: Shard = Shard { k: 1, n: 1 };

    pub fn new(k: usize, n: usize) -> Result<Shard, String> {
        if n == 0 || k == 0 || k > n {
            return Err(format!("shard {k}/{n}: need 1 <= k <= N"));
        }
        Ok(Shard { k, n })
    }

    /// The indices of this shard's jobs among `total` jobs of equal cost.
    pub fn jobs(&self, total: usize) -> Vec<usize> {
        self.jobs_by_cost(&vec![1.0; total])
    }

    /// The indices (ascending) of this shard's jobs, given each job's estimated cost.
    pub fn jobs_by_cost(&self, costs: &[f64]) -> Vec<usize> {
        let owner = assign(self.n, costs);
        (0..costs.len()).filter(|&i| owner[i] == self.k - 1).collect()
    }
}

/// The 0-based shard of each job: longest-processing-time-first greedy on the estimated costs.
fn assign(n: usize, costs: &[f64]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..costs.len()).collect();
    order.sort_by(|&a, &b| costs[b].total_cmp(&costs[a]).then(a.cmp(&b)));
    let mut load = vec![0.0f64; n];
    let mut owner = vec![0; costs.len()];
    for i in order {
        let k = (0..n).min_by(|&a, &b| load[a].total_cmp(&load[b]).then(a.cmp(&b))).unwrap_or(0);
        load[k] += costs[i];
        owner[i] = k;
    }
    owner
}

/// Each shard's estimated cost, k = 1..N, for the split [`Shard::jobs_by_cost`] makes.
pub fn loads(n: usize, costs: &[f64]) -> Vec<f64> {
    let mut load = vec![0.0f64; n];
    for (i, k) in assign(n, costs).into_iter().enumerate() {
        load[k] += costs[i];
    }
    load
}

impl std::str::FromStr for Shard {
    type Err = String;
    fn from_str(s: &str) -> Result<Shard, String> {
        let (k, n) = s.split_once('/').ok_or_else(|| format!("shard '{s}': expected k/N, e.g. 3/16"))?;
        let parse = |x: &str| x.trim().parse::<usize>().map_err(|_| format!("shard '{s}': '{x}' is not a whole number"));
        Shard::new(parse(k)?, parse(n)?)
    }
}

impl std::fmt::Display for Shard {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(f, "{}/{}", self.k, self.n)
    }
}

/// A fingerprint of a job list from a text that describes every job (e.g. one line per job with
/// its parameters): FNV-1a 64, stable across machines, builds and Rust versions (the standard
/// library's hasher is not promised to be), so shards from different machines can be compared.
pub fn fingerprint<'a>(jobs: impl IntoIterator<Item = &'a str>) -> String {
    let mut h: u64 = 0xcbf2_9ce4_8422_2325;
    for job in jobs {
        for b in job.bytes().chain([b'\n']) {
            h ^= b as u64;
            h = h.wrapping_mul(0x0000_0100_0000_01b3);
        }
    }
    format!("{h:016x}")
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Entry<T> {
    pub job: usize,
    pub result: T,
}

/// What one shard writes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardFile<T> {
    /// What was swept (for the error messages), e.g. "section 5.3 seat sweep".
    pub study: String,
    pub shard: Shard,
    /// Length of the whole job list.
    pub total: usize,
    pub fingerprint: String,
    pub results: Vec<Entry<T>>,
}

/// Runs this shard's jobs (of `total` jobs of equal cost): `job(i)` for every i it owns, in order.
pub fn run_shard<T, E>(study: &str, shard: Shard, total: usize, fingerprint: String, mut job: impl FnMut(usize) -> Result<T, E>) -> Result<ShardFile<T>, E> {
    let mut results = Vec::new();
    for i in shard.jobs(total) {
        results.push(Entry { job: i, result: job(i)? });
    }
    Ok(ShardFile {
        study: study.to_string(),
        shard,
        total,
        fingerprint,
        results,
    })
}

impl<T: Serialize + DeserializeOwned> ShardFile<T> {
    pub fn write(&self, path: &Path) -> Result<(), String> {
        let text = toml::to_string(self).map_err(|e| format!("shard {}: cannot serialise the results: {e}", self.shard))?;
        std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))
    }

    pub fn read(path: &Path) -> Result<ShardFile<T>, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        toml::from_str(&text).map_err(|e| format!("{}: not a shard result file: {e}", path.display()))
    }
}

/// Merges the shards' results into job order; refuses files of different job lists, duplicate
/// jobs and missing jobs.
pub fn merge<T>(files: Vec<ShardFile<T>>) -> Result<Vec<T>, String> {
    let Some(first) = files.first() else {
        return Err("no shard result files to merge".into());
    };
    let (study, total, fp, n) = (first.study.clone(), first.total, first.fingerprint.clone(), first.shard.n);
    for f in &files {
        if f.total != total || f.fingerprint != fp || f.study != study {
            return Err(format!(
                "shard {} is of another job list ({} '{}', {} jobs, fingerprint {}) than shard {} ({} '{}', {} jobs, fingerprint {}): re-run it with the same inputs",
                f.shard, "study", f.study, f.total, f.fingerprint, first.shard, "study", study, total, fp
            ));
        }
        if f.shard.n != n {
            return Err(format!(
                "shard {} and shard {} split the job list differently (N = {} vs {n})",
                f.shard, first.shard, f.shard.n
            ));
        }
    }
    let mut slots: Vec<Option<T>> = (0..total).map(|_| None).collect();
    let present: std::collections::BTreeSet<usize> = files.iter().map(|f| f.shard.k).collect();
    for f in files {
        let shard = f.shard;
        for e in f.results {
            if e.job >= total {
                return Err(format!("shard {shard} holds job {} of a list of {total}", e.job));
            }
            if slots[e.job].replace(e.result).is_some() {
                return Err(format!("job {} is in two shard files (shard {shard} given twice?)", e.job));
            }
        }
    }
    let missing: Vec<usize> = slots.iter().enumerate().filter(|(_, s)| s.is_none()).map(|(i, _)| i).collect();
    if !missing.is_empty() {
        let list: Vec<String> = (1..=n).filter(|k| !present.contains(k)).map(|k| format!("{k}/{n}")).collect();
        let which = if list.is_empty() { "a shard file is incomplete".to_string() } else { format!("shard(s) {} not merged", list.join(", ")) };
        return Err(format!("{} of {total} jobs missing (first: job {}): {which}", missing.len(), missing[0]));
    }
    Ok(slots.into_iter().map(|s| s.expect("checked above")).collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    fn job(i: usize) -> Result<f64, String> {
        Ok((i as f64 * 0.37).sin() * 1e3 + i as f64)
    }

    #[test]
    fn parse_and_refuse() {
        assert_eq!("3/16".parse::<Shard>().unwrap(), Shard { k: 3, n: 16 });
        for bad in ["0/4", "5/4", "1/0", "1-4", "a/4", "2/"] {
            assert!(bad.parse::<Shard>().is_err(), "{bad} must be refused");
        }
    }

    #[test]
    fn shards_partition_the_job_list() {
        for n in 1..=7 {
            let mut seen = vec![0; 23];
            for k in 1..=n {
                for i in Shard::new(k, n).unwrap().jobs(23) {
                    seen[i] += 1;
                }
            }
            assert!(seen.iter().all(|&c| c == 1), "N = {n}: {seen:?}");
        }
        // Equal costs: interleaved, shard sizes differ by at most one.
        let sizes: Vec<usize> = (1..=5).map(|k| Shard::new(k, 5).unwrap().jobs(23).len()).collect();
        assert_eq!(sizes, vec![5, 5, 5, 4, 4]);
        assert_eq!(Shard::new(2, 3).unwrap().jobs(10), vec![1, 4, 7]);
    }

    /// The section 5.3 pattern: an expensive job (35) then 7 cheap ones (1), repeated. Interleaving
    /// gave shard 1 of 2 every expensive job (4 x 35 + 12 = 152 against 16); the balance is even.
    #[test]
    fn costly_jobs_are_spread_over_the_shards() {
        let costs: Vec<f64> = (0..32).map(|i| if i % 8 == 0 { 35.0 } else { 1.0 }).collect();
        assert_eq!(loads(2, &costs), vec![84.0, 84.0]);
        let mut seen = vec![0; costs.len()];
        for k in 1..=3 {
            for i in Shard::new(k, 3).unwrap().jobs_by_cost(&costs) {
                seen[i] += 1;
            }
        }
        assert!(seen.iter().all(|&c| c == 1), "{seen:?}");
        let l = loads(3, &costs);
        let (lo, hi) = (l.iter().cloned().fold(f64::INFINITY, f64::min), l.iter().cloned().fold(0.0, f64::max));
        assert!(hi - lo <= 35.0, "{l:?}");
    }

    #[test]
    fn merged_shards_equal_the_unsharded_run_through_files() {
        let total = 29;
        let fp = fingerprint((0..total).map(|i| format!("job {i}")).collect::<Vec<_>>().iter().map(|s| s.as_str()));
        let whole: Vec<f64> = (0..total).map(|i| job(i).unwrap()).collect();
        let dir = tempfile::tempdir().unwrap();
        let n = 4;
        // Shards written in any order, read back from files, merged.
        for k in [3, 1, 4, 2] {
            let f = run_shard("test", Shard::new(k, n).unwrap(), total, fp.clone(), job).unwrap();
            f.write(&dir.path().join(format!("shard-{k}.toml"))).unwrap();
        }
        let files: Vec<ShardFile<f64>> = (1..=n).map(|k| ShardFile::read(&dir.path().join(format!("shard-{k}.toml"))).unwrap()).collect();
        let merged = merge(files).unwrap();
        // Bit for bit: f64 through TOML keeps every digit.
        assert_eq!(merged, whole);
    }

    #[test]
    fn merge_refuses_missing_duplicate_and_foreign_shards() {
        let total = 10;
        let fp = fingerprint(["a", "b"]);
        let shard = |k: usize, n: usize, fp: &str| run_shard("test", Shard::new(k, n).unwrap(), total, fp.to_string(), job).unwrap();
        let e = merge(vec![shard(1, 3, &fp), shard(3, 3, &fp)]).unwrap_err();
        assert!(e.contains("shard(s) 2/3"), "{e}");
        let e = merge(vec![shard(1, 2, &fp), shard(1, 2, &fp), shard(2, 2, &fp)]).unwrap_err();
        assert!(e.contains("two shard files"), "{e}");
        let e = merge(vec![shard(1, 2, &fp), shard(2, 2, &fingerprint(["a", "c"]))]).unwrap_err();
        assert!(e.contains("another job list"), "{e}");
        let e = merge(vec![shard(1, 2, &fp), shard(2, 3, &fp)]).unwrap_err();
        assert!(e.contains("differently"), "{e}");
        assert_eq!(fingerprint(["a", "b"]), fingerprint(["a", "b"]));
        assert_ne!(fingerprint(["ab"]), fingerprint(["a", "b"]));
    }
}
