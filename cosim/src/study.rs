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

/// What the study shows, as the line the CLI prints. A recommendation needs a step coarser than
/// the finest that agrees with it: the finest step agrees with itself by definition, so when it
/// is the only one within `tolerance` convergence is not shown and the line says so.
pub fn verdict(rows: &[Row], tolerance: f64) -> String {
    let finest = rows.iter().rev().find(|r| r.failure.is_none()).map(|r| r.step);
    match (choose(rows, tolerance), finest) {
        (Some(h), Some(f)) if h == f => format!(
            "warning: convergence not shown: no step coarser than the finest ({f:e} s) is within {tolerance} of it; the finest is the only candidate, not a recommendation (add finer steps with --steps)"
        ),
        (Some(h), _) => format!("largest step within {tolerance} of the finest: {h:e} s"),
        (None, _) => "no recommendation: the finest step failed, so there is no reference (see the table)".into(),
    }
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

#[cfg(test)]
mod tests {
    use super::*;

    fn row(step: f64, dev: f64) -> Row {
        Row { step, figures: vec![], max_rms_deviation: dev, max_peak_deviation: dev, failure: None }
    }

    #[test]
    fn the_finest_step_alone_is_no_recommendation() {
        let unconverged = [row(4e-3, 0.2), row(2e-3, 0.05), row(1e-3, 0.0)];
        assert_eq!(choose(&unconverged, 0.01), Some(1e-3));
        assert!(verdict(&unconverged, 0.01).starts_with("warning: convergence not shown"), "{}", verdict(&unconverged, 0.01));
        let converged = [row(4e-3, 0.2), row(2e-3, 0.005), row(1e-3, 0.0)];
        assert_eq!(verdict(&converged, 0.01), "largest step within 0.01 of the finest: 2e-3 s");
    }
}
