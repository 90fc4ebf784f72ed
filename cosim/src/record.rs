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
    pub fn with_capacity(columns: Vec<(String, Option<String>)>, rows: usize) -> Self {
        let w = columns.len() + 1;
        Recording { columns, data: Vec::with_capacity(rows * w) }
    }

    pub(crate) fn push_row(&mut self, t: f64, values: &[f64]) {
        self.data.push(t);
        self.data.extend_from_slice(values);
    }

    fn width(&self) -> usize {
        self.columns.len() + 1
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

    pub fn write_csv(&self, path: &Path) -> Result<()> {
        let io = |e| Error::Io { path: path.to_path_buf(), source: e };
        if let Some(dir) = path.parent()
            && !dir.as_os_str().is_empty()
        {
            std::fs::create_dir_all(dir).map_err(io)?;
        }
        let mut w = std::io::BufWriter::new(std::fs::File::create(path).map_err(io)?);
        let mut header = String::from("\"time\"");
        for (n, _) in &self.columns {
            header.push_str(&format!(",\"{}\"", n.replace('"', "\"\"")));
        }
        writeln!(w, "{header}").map_err(io)?;
        for row in self.data.chunks(self.width()) {
            let mut first = true;
            for v in row {
                if !first {
                    w.write_all(b",").map_err(io)?;
                }
                first = false;
                // Shortest representation that reads back to the same f64.
                write!(w, "{v:?}").map_err(io)?;
            }
            w.write_all(b"\n").map_err(io)?;
        }
        w.flush().map_err(io)
    }

    /// Statistics of each column over the samples with time >= `from`.
    pub fn stats(&self, from: f64) -> Vec<(String, Stats)> {
        let t = self.time();
        let first = t.iter().position(|&x| x >= from).unwrap_or(t.len());
        self.columns
            .iter()
            .map(|(name, unit)| {
                let col = self.column(name).unwrap_or_default();
                let x = &col[first.min(col.len())..];
                let n = x.len().max(1) as f64;
                let mean = x.iter().sum::<f64>() / n;
                let ms = x.iter().map(|v| v * v).sum::<f64>() / n;
                let var = x.iter().map(|v| (v - mean) * (v - mean)).sum::<f64>() / n;
                let min = x.iter().copied().fold(f64::INFINITY, f64::min);
                let max = x.iter().copied().fold(f64::NEG_INFINITY, f64::max);
                (
                    name.clone(),
                    Stats { unit: unit.clone().unwrap_or_default(), mean, rms: ms.sqrt(), rms_ac: var.sqrt(), min, max, peak: min.abs().max(max.abs()) },
                )
            })
            .collect()
    }
}

#[derive(Debug, Serialize)]
pub struct Summary {
    pub system: String,
    pub algorithm: String,
    pub step: f64,
    pub start: f64,
    pub stop: f64,
    pub steps: usize,
    /// Statistics are taken over t >= this time (transient excluded).
    pub statistics_from: f64,
    pub warnings: Vec<String>,
    pub variables: std::collections::BTreeMap<String, Stats>,
    /// ISO 2631-1 figures per evaluated variable (output.evaluate).
    pub evaluation: std::collections::BTreeMap<String, crate::evaluate::Figures>,
}

impl Summary {
    pub fn write(&self, path: &Path) -> Result<()> {
        let text = toml::to_string(self).map_err(|e| Error::Other(format!("cannot write the summary: {e}")))?;
        std::fs::write(path, text).map_err(|e| Error::Io { path: path.to_path_buf(), source: e })
    }
}
