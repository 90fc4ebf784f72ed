//! Deterministic shards of a sweep's job list (`--shard k/N`) and the merge of their results, so
//! that an existing batch system (a Slurm job array, any scheduler that starts N copies with an
//! index) spreads a large study over machines without a distribution layer of our own.
//!
//! - A job list is whatever the sweep enumerates, in its own fixed order; shard k of N owns the
//!   jobs whose index i has i mod N = k - 1 (interleaved rather than in blocks: sweeps list their
//!   grid in order, and neighbouring grid points cost about the same, so every shard gets a
//!   similar mix of cheap and expensive jobs).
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

    /// Whether job `i` (0-based index in the job list) belongs to this shard.
    pub fn owns(&self, i: usize) -> bool {
        i % self.n == self.k - 1
    }

    /// The indices of this shard's jobs among `total`.
    pub fn jobs(&self, total: usize) -> Vec<usize> {
        (self.k - 1..total).step_by(self.n).collect()
    }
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

/// Runs this shard's jobs: `job(i)` for every i the shard owns, in order.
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
    for f in files {
        let shard = f.shard;
        for e in f.results {
            if e.job >= total || !shard.owns(e.job) {
                return Err(format!("shard {shard} holds job {} which is not one of its jobs", e.job));
            }
            if slots[e.job].replace(e.result).is_some() {
                return Err(format!("job {} is in two shard files (shard {shard} given twice?)", e.job));
            }
        }
    }
    let missing: Vec<usize> = slots.iter().enumerate().filter(|(_, s)| s.is_none()).map(|(i, _)| i).collect();
    if !missing.is_empty() {
        let shards: std::collections::BTreeSet<usize> = missing.iter().map(|i| i % n + 1).collect();
        let list: Vec<String> = shards.iter().map(|k| format!("{k}/{n}")).collect();
        return Err(format!(
            "{} of {total} jobs missing (first: job {}): shard(s) {} not merged or incomplete",
            missing.len(),
            missing[0],
            list.join(", ")
        ));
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
        // Interleaved: shard sizes differ by at most one.
        let sizes: Vec<usize> = (1..=5).map(|k| Shard::new(k, 5).unwrap().jobs(23).len()).collect();
        assert_eq!(sizes, vec![5, 5, 5, 4, 4]);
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
