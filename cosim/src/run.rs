//! One run of a system file: master, recording, CSV and summary.

use crate::error::Result;
use crate::master::{Master, RunOptions};
use crate::record::{Recording, Summary};
use crate::system::{Algorithm, System};
use std::path::{Path, PathBuf};

pub struct Outcome {
    pub recording: Recording,
    pub summary: Summary,
    pub csv: Option<PathBuf>,
    pub summary_file: Option<PathBuf>,
}

/// Runs `system`; writes the CSV and summary where the system file (or `out_dir`) says.
pub fn run(system: &System, out_dir: Option<&Path>, progress: bool, write: bool) -> Result<Outcome> {
    // Before the run: outputs that would replace an input are refused.
    let files = if write { Some(system.output_files(out_dir)?) } else { None };
    let mut master = Master::new(system)?;
    for w in &master.warnings {
        eprintln!("warning: {w}");
    }
    let recording = master.run(&RunOptions { progress })?;
    let stem = system.file.file_stem().map_or("system".to_string(), |s| s.to_string_lossy().into_owned());
    let from = system.output.statistics_from.unwrap_or(system.experiment.start);
    let e = &system.experiment;
    let summary = Summary {
        system: system.name.clone().unwrap_or_else(|| stem.clone()),
        algorithm: match e.algorithm {
            Algorithm::Jacobi => "jacobi".into(),
            Algorithm::GaussSeidel => "gauss-seidel".into(),
        },
        step: e.step,
        start: e.start,
        stop: e.stop,
        steps: system.steps(),
        statistics_from: from,
        warnings: master.warnings.clone(),
        variables: recording.stats(from).into_iter().collect(),
        evaluation: Default::default(),
    };
    let mut summary = summary;
    let fs = 1.0 / (e.step * system.output.every.unwrap_or(1) as f64);
    for spec in &system.output.evaluate {
        let figures = crate::evaluate::evaluate(spec, &recording, from, fs)?;
        summary.evaluation.insert(spec.variable.clone(), figures);
    }
    let (mut csv, mut summary_file) = (None, None);
    if let Some((c, s)) = files {
        recording.write_csv(&c)?;
        summary.write(&s)?;
        csv = Some(c);
        summary_file = Some(s);
    }
    Ok(Outcome { recording, summary, csv, summary_file })
}
