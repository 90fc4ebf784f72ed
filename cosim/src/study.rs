//! Convergence study: the same system at a series of communication steps; rms and peak of every
//! recorded variable against the finest step. The default step of a scenario is the largest one
//! whose figures stay within a tolerance of the finest.

use crate::error::Result;
use crate::system::System;
use serde::Serialize;

#[derive(Debug, Clone, Serialize)]
pub struct Row {
    pub step: f64,
    /// Per variable: (rms, peak) over t >= statistics_from.
    pub figures: Vec<(String, f64, f64)>,
    /// Largest relative deviation of any rms / peak from the finest step's.
    pub max_rms_deviation: f64,
    pub max_peak_deviation: f64,
    /// Set when the run failed (e.g. the stability guard stopped it).
    pub failure: Option<String>,
}

/// Runs `system` at each step (sorted coarse to fine); deviations are relative to the finest.
pub fn run(system: &System, steps: &[f64]) -> Result<Vec<Row>> {
    let mut steps = steps.to_vec();
    steps.sort_by(|a, b| b.total_cmp(a));
    let from = system.output.statistics_from.unwrap_or(system.experiment.start);
    let mut rows = Vec::new();
    let _loaded = crate::fmu::keep_loaded();
    for &h in &steps {
        let mut s = system.clone();
        s.experiment.step = h;
        // The study compares the recorded time series; the ISO 2631 evaluation needs a
        // recording rate the coarse steps may not have.
        s.output.evaluate.clear();
        s.revalidate()?;
        match crate::run::run(&s, None, false, false) {
            Ok(out) => {
                let figures = out.recording.stats(from).into_iter().map(|(n, st)| (n, st.rms_ac, st.peak)).collect();
                rows.push(Row { step: h, figures, max_rms_deviation: f64::NAN, max_peak_deviation: f64::NAN, failure: None });
            }
            Err(e) => rows.push(Row { step: h, figures: vec![], max_rms_deviation: f64::NAN, max_peak_deviation: f64::NAN, failure: Some(e.to_string()) }),
        }
    }
    if let Some(finest) = rows.iter().rev().find(|r| r.failure.is_none()).map(|r| r.figures.clone()) {
        for r in rows.iter_mut().filter(|r| r.failure.is_none()) {
            let dev = |a: f64, b: f64| if b.abs() > 0.0 { ((a - b) / b).abs() } else { a.abs() };
            r.max_rms_deviation = r.figures.iter().zip(&finest).map(|(x, f)| dev(x.1, f.1)).fold(0.0, f64::max);
            r.max_peak_deviation = r.figures.iter().zip(&finest).map(|(x, f)| dev(x.2, f.2)).fold(0.0, f64::max);
        }
    }
    Ok(rows)
}

/// The largest step whose rms and peak deviations are within `tolerance` of the finest, with
/// every finer step also within it (so the choice sits on the converged branch).
pub fn choose(rows: &[Row], tolerance: f64) -> Option<f64> {
    let mut choice = None;
    for r in rows.iter().rev() {
        if r.failure.is_none() && r.max_rms_deviation <= tolerance && r.max_peak_deviation <= tolerance {
            choice = Some(r.step);
        } else {
            break;
        }
    }
    choice
}

pub fn table(rows: &[Row]) -> String {
    let mut s = String::new();
    let names: Vec<String> = rows.iter().find(|r| r.failure.is_none()).map(|r| r.figures.iter().map(|f| f.0.clone()).collect()).unwrap_or_default();
    s.push_str(&format!("{:>10} {:>10} {:>10}", "step [s]", "max d_rms", "max d_peak"));
    for n in &names {
        s.push_str(&format!(" {:>24}", format!("{n} rms/peak")));
    }
    s.push('\n');
    for r in rows {
        if let Some(f) = &r.failure {
            s.push_str(&format!("{:>10.3e} failed: {f}\n", r.step));
            continue;
        }
        s.push_str(&format!("{:>10.3e} {:>10.2e} {:>10.2e}", r.step, r.max_rms_deviation, r.max_peak_deviation));
        for f in &r.figures {
            s.push_str(&format!(" {:>11.4e}/{:<12.4e}", f.1, f.2));
        }
        s.push('\n');
    }
    s
}
