//! Recorded results: FMPy-compatible CSV ("time" first, then the variable names, quoted as
//! FMPy writes them) and the run summary (TOML) with per-variable statistics.

use crate::error::{Error, Result};
use serde::Serialize;
use std::io::Write;
use std::path::Path;

pub struct Recording {
    /// (name, unit) per column after time.
    pub columns: Vec<(String, Option<String>)>,
    /// Row-major: time, then one value per column.
    data: Vec<f64>,
}

#[derive(Debug, Clone, Serialize, PartialEq)]
pub struct Stats {
    pub unit: String,
    pub mean: f64,
    /// Root mean square about zero.
    pub rms: f64,
    /// Root mean square about the mean (the vibration part).
    pub rms_ac: f64,
    pub min: f64,
    pub max: f64,
    /// Largest absolute value.
    pub peak: f64,
}

impl Recording {
    /// An empty recording; rows are added as they come (nothing is reserved for the whole run:
    /// see [`check_fits`] for a recording that must be held in memory).
    pub fn new(columns: Vec<(String, Option<String>)>) -> Self {
        Recording { columns, data: Vec::new() }
    }

    pub(crate) fn reserve_rows(&mut self, rows: usize) {
        self.data.reserve_exact(rows.saturating_mul(self.width()));
    }

    pub(crate) fn push_row(&mut self, t: f64, values: &[f64]) {
        self.data.push(t);
        self.data.extend_from_slice(values);
    }

    /// A row of the listed columns of `values` only.
    pub(crate) fn push_selected(&mut self, t: f64, values: &[f64], select: &[usize]) {
        self.data.push(t);
        self.data.extend(select.iter().map(|&j| values[j]));
    }

    fn width(&self) -> usize {
        self.columns.len() + 1
    }

    /// The rows with these indices, as a recording of their own.
    pub(crate) fn subset(&self, rows: &[usize]) -> Recording {
        let w = self.width();
        let mut r = Recording::new(self.columns.clone());
        for &k in rows {
            r.data.extend_from_slice(&self.data[k * w..(k + 1) * w]);
        }
        r
    }

    pub fn rows(&self) -> usize {
        self.data.len() / self.width()
    }

    pub fn time(&self) -> Vec<f64> {
        self.data.iter().step_by(self.width()).copied().collect()
    }

    /// A recorded column by name.
    pub fn column(&self, name: &str) -> Option<Vec<f64>> {
        let j = self.columns.iter().position(|(n, _)| n == name)? + 1;
        Some(self.data.iter().skip(j).step_by(self.width()).copied().collect())
    }

    /// Writes the CSV under a temporary name and renames it (see [`CsvStream`]).
    pub fn write_csv(&self, path: &Path) -> Result<()> {
        let mut w = CsvStream::create(path, &self.columns)?;
        for row in self.data.chunks(self.width()) {
            w.row(row[0], &row[1..])?;
        }
        w.finish()
    }

    /// Statistics of each column over the samples with time >= `from` (NaN figures, not
    /// infinities, when there is no sample; a non-finite sample makes every figure NaN).
    pub fn stats(&self, from: f64) -> Vec<(String, Stats)> {
        let mut s = Statistics::new(&self.columns, from);
        for row in self.data.chunks(self.width()) {
            s.row(row[0], &row[1..]);
        }
        s.finish()
    }
}

/// Refuses a recording of `rows` rows x `columns` values (time included) that would not fit in
/// the memory available now (MemAvailable of /proc/meminfo), with its size in the message.
pub fn check_fits(rows: usize, columns: usize, what: &str) -> Result<()> {
    let bytes = rows as f64 * columns as f64 * 8.0;
    let available = std::fs::read_to_string("/proc/meminfo")
        .ok()
        .and_then(|m| m.lines().find(|l| l.starts_with("MemAvailable:"))?.split_whitespace().nth(1)?.parse::<f64>().ok())
        .map(|kb| kb * 1024.0);
    match available {
        Some(a) if bytes > a => Err(Error::Other(format!(
            "{what} of {rows} rows x {columns} values needs {:.1} GB in memory and {:.1} GB are available: record fewer variables, record every n-th point (output.every) or run a shorter time",
            bytes / 1e9,
            a / 1e9
        ))),
        _ => Ok(()),
    }
}

/// A CSV written row by row under `<path>.partial`, renamed to `path` by [`CsvStream::finish`]:
/// a run killed before that leaves no file under the final name that looks complete.
pub struct CsvStream {
    path: std::path::PathBuf,
    tmp: std::path::PathBuf,
    w: std::io::BufWriter<std::fs::File>,
}

impl CsvStream {
    /// Creates the directory and the temporary file and writes the header: an unwritable
    /// location fails here, before anything is simulated.
    pub fn create(path: &Path, columns: &[(String, Option<String>)]) -> Result<CsvStream> {
        let tmp = partial_name(path);
        let io = |e| Error::Io { path: path.to_path_buf(), source: e };
        if let Some(dir) = path.parent()
            && !dir.as_os_str().is_empty()
        {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let mut w = std::io::BufWriter::new(std::fs::File::create(&tmp).map_err(|e| Error::Io { path: tmp.clone(), source: e })?);
        let mut header = String::from("\"time\"");
        for (n, _) in columns {
            header.push_str(&format!(",\"{}\"", n.replace('"', "\"\"")));
        }
        writeln!(w, "{header}").map_err(io)?;
        Ok(CsvStream { path: path.to_path_buf(), tmp, w })
    }

    pub fn row(&mut self, t: f64, values: &[f64]) -> Result<()> {
        self.row_io(t, values).map_err(|e| Error::Io { path: self.tmp.clone(), source: e })
    }

    fn row_io(&mut self, t: f64, values: &[f64]) -> std::io::Result<()> {
        // Shortest representation that reads back to the same f64.
        write!(self.w, "{t:?}")?;
        for v in values {
            write!(self.w, ",{v:?}")?;
        }
        self.w.write_all(b"\n")
    }

    /// Flushes and renames the file to its final name.
    pub fn finish(mut self) -> Result<()> {
        self.w.flush().map_err(|e| Error::Io { path: self.tmp.clone(), source: e })?;
        std::fs::rename(&self.tmp, &self.path).map_err(|e| Error::Io { path: self.path.clone(), source: e })
    }

    pub fn path(&self) -> &Path {
        &self.path
    }
}

/// `<path>.partial`: where a file is written before it is renamed into place.
pub fn partial_name(path: &Path) -> std::path::PathBuf {
    let mut name = path.file_name().map(|n| n.to_os_string()).unwrap_or_default();
    name.push(".partial");
    path.with_file_name(name)
}

/// Writes `text` to `<path>.partial`, then renames it to `path`.
pub fn write_atomically(path: &Path, text: &[u8]) -> Result<()> {
    let tmp = partial_name(path);
    std::fs::write(&tmp, text).map_err(|e| Error::Io { path: tmp.clone(), source: e })?;
    std::fs::rename(&tmp, path).map_err(|e| Error::Io { path: path.to_path_buf(), source: e })
}

/// Per-column statistics accumulated row by row (Welford's update for the variance), so that
/// a streamed run needs no recording in memory for its summary.
pub struct Statistics {
    columns: Vec<(String, Option<String>)>,
    from: f64,
    /// Samples so far (rows with t >= from).
    pub samples: usize,
    /// Per column: mean, sum of squared deviations, sum of squares, min, max, all finite.
    acc: Vec<(f64, f64, f64, f64, f64, bool)>,
}

impl Statistics {
    pub fn new(columns: &[(String, Option<String>)], from: f64) -> Statistics {
        Statistics { columns: columns.to_vec(), from, samples: 0, acc: vec![(0.0, 0.0, 0.0, f64::INFINITY, f64::NEG_INFINITY, true); columns.len()] }
    }

    pub fn row(&mut self, t: f64, values: &[f64]) {
        if t < self.from {
            return;
        }
        self.samples += 1;
        let n = self.samples as f64;
        for (a, &v) in self.acc.iter_mut().zip(values) {
            let d = v - a.0;
            a.0 += d / n;
            a.1 += d * (v - a.0);
            a.2 += v * v;
            a.3 = a.3.min(v);
            a.4 = a.4.max(v);
            a.5 &= v.is_finite();
        }
    }

    pub fn finish(&self) -> Vec<(String, Stats)> {
        let n = self.samples as f64;
        self.columns
            .iter()
            .zip(&self.acc)
            .map(|((name, unit), &(mean, m2, ss, min, max, finite))| {
                let unit = unit.clone().unwrap_or_default();
                let stats = if self.samples == 0 || !finite {
                    let nan = f64::NAN;
                    Stats { unit, mean: nan, rms: nan, rms_ac: nan, min: nan, max: nan, peak: nan }
                } else {
                    Stats { unit, mean, rms: (ss / n).sqrt(), rms_ac: (m2 / n).sqrt(), min, max, peak: min.abs().max(max.abs()) }
                };
                (name.clone(), stats)
            })
            .collect()
    }
}

/// How a run ended.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Status {
    /// Ran from start to stop.
    Complete,
    /// An FMU asked to end the run (fmi2Discard with fmi2Terminated = true): a normal end.
    TerminatedByFmu,
    /// Stopped early by a fault (FMU status, non-finite value, hang, failed evaluation); the
    /// results up to `end` are kept.
    Partial,
    /// Stopped by SIGINT/SIGTERM; the results up to `end` are kept.
    Interrupted,
}

/// What stopped a run that did not complete.
#[derive(Debug, Clone, Serialize)]
pub struct Stopped {
    pub reason: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub instance: Option<String>,
    /// Simulation time at which it stopped (s).
    pub time: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub fmi_status: Option<String>,
}

/// Which FMU an instance ran: enough to tell later whether a rerun used the same binary.
#[derive(Debug, Clone, Serialize)]
pub struct FmuUsed {
    pub path: String,
    pub sha256: String,
    pub guid: String,
    pub model_name: String,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub generation_tool: Option<String>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Summary {
    pub system: String,
    /// The program and version that wrote this summary.
    pub tool: String,
    /// The system file (or SSP package, or FMU) that was run.
    pub system_file: String,
    /// Overrides of the system file (`--set`, `--step`, `--stop`, `--algorithm`), in order.
    pub overrides: Vec<String>,
    pub status: Status,
    pub algorithm: String,
    pub step: f64,
    pub start: f64,
    pub stop: f64,
    pub steps: usize,
    /// The last communication point reached (= stop for a complete run).
    pub end: f64,
    /// Statistics are taken over t >= this time (transient excluded).
    pub statistics_from: f64,
    /// Recorded rows with t >= statistics_from.
    pub samples: usize,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub stopped: Option<Stopped>,
    pub warnings: Vec<String>,
    pub variables: std::collections::BTreeMap<String, Stats>,
    /// ISO 2631-1 figures per evaluated variable (output.evaluate).
    pub evaluation: std::collections::BTreeMap<String, crate::evaluate::Figures>,
    /// Per instance, the FMU it ran (in a written summary; empty for a run that writes nothing).
    pub fmus: std::collections::BTreeMap<String, FmuUsed>,
    /// Figures per segment (output.segments).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub segments: Vec<crate::segments::Segment>,
}

impl Summary {
    /// Writes the summary under a temporary name and renames it into place.
    pub fn write(&self, path: &Path) -> Result<()> {
        let text = toml::to_string(self).map_err(|e| Error::Other(format!("cannot write the summary: {e}")))?;
        write_atomically(path, text.as_bytes())
    }
}
