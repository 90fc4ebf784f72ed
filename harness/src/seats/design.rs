//! The design chart of a parametric seat (Eq 2.8): its nominal frequency f_ns, damping ratio
//! zeta_s and half travel swept over a grid, each point run coupled in every case; the chart is
//! daily A(8) against f_ns per damping ratio, per travel, and the best point is the lowest A(8)
//! without an end-stop impact in any case. Table 5-4's suspension seats (f_ns 2, 1.5, 1 Hz with
//! zeta_s 0.4, 0.3, 0.2, read from reference/thesis-tables.toml) are run at every travel too,
//! whether the grid holds them or not, and marked: the chart shows where they sit.

use super::measures::{self, Measures};
use super::selection::{Candidate, Design, Selection};
use super::{FloorOf, measure_run, runs};
use cosim::error::{Error, Result};
use rayon::prelude::*;
use reproduction::figures::{Line, Marker, Panel, Series};
use std::fmt::Write as _;
use std::path::Path;

#[derive(Debug, Clone)]
pub struct Point {
    pub f_ns: f64,
    pub zeta_s: f64,
    pub half_travel: f64,
    /// Daily A(8) (m/s2) and end-stop impacts over all cases, or why it failed.
    pub result: std::result::Result<(f64, usize), String>,
    /// The Table 5-4 row this point is (its label there), if it is one.
    pub thesis: Option<String>,
}

/// Table 5-4's suspension seats: (label, f_ns Hz, zeta_s), from the thesis's published values.
pub fn thesis_seats() -> Result<Vec<(String, f64, f64)>> {
    let th = reproduction::thesis::Thesis::embedded().map_err(Error::Other)?;
    let rows = th.table(&["sensitivity", "seat"]).map_err(Error::Other)?;
    Ok(rows
        .keys()
        .filter_map(|k| match reproduction::thesis::numbers(k)[..] {
            [f, z] => Some((k.clone(), f, z)),
            _ => None, // the nominal cushion has no f_ns
        })
        .collect())
}

fn variant(template: &Candidate, d: &Design, f: f64, z: f64, t: f64) -> Candidate {
    let mut c = template.clone();
    c.name = format!("{} f_ns {f} zeta_s {z} travel {t}", template.name);
    for (k, v) in [(&d.frequency_parameter, f), (&d.damping_parameter, z), (&d.travel_parameter, t)] {
        c.parameters.insert(k.clone(), toml::Value::Float(v));
    }
    c.stroke = Some(2.0 * t);
    c
}

/// Runs the grid (every point in every case, coupled, in parallel).
pub fn chart(sel: &Selection, d: &Design) -> Result<Vec<Point>> {
    let template = sel.candidates.iter().find(|c| c.name == d.candidate).ok_or_else(|| Error::Other(format!("design.candidate '{}' is not a candidate", d.candidate)))?;
    if template.travel.is_none() {
        return Err(Error::System { file: sel.file.clone(), problem: format!("design: candidate '{}' has no travel output: end-stop impacts cannot be counted", d.candidate) });
    }
    let mut grid = Vec::new();
    for &t in &d.half_travels {
        for &z in &d.damping_ratios {
            for &f in &d.frequencies {
                grid.push((f, z, t));
            }
        }
    }
    let thesis = thesis_seats()?;
    for &t in &d.half_travels {
        for (_, f, z) in &thesis {
            if !grid.contains(&(*f, *z, t)) {
                grid.push((*f, *z, t));
            }
        }
    }
    let _loaded = cosim::fmu::keep_loaded();
    let jobs: Vec<(usize, usize)> = (0..grid.len()).flat_map(|g| (0..sel.cases.len()).map(move |k| (g, k))).collect();
    let done: Vec<std::result::Result<Measures, String>> = jobs
        .par_iter()
        .map(|&(g, k)| {
            let (f, z, t) = grid[g];
            let c = variant(template, d, f, z, t);
            runs::coupled(sel, &sel.cases[k], &c).map_err(|e| e.to_string()).and_then(|sys| measure_run(sel, &c, &sys, FloorOf::Column(&sel.machine.floor.a)))
        })
        .collect();
    let mut points = Vec::new();
    for (g, &(f, z, t)) in grid.iter().enumerate() {
        let ms: std::result::Result<Vec<&Measures>, String> = (0..sel.cases.len()).map(|k| done[g * sel.cases.len() + k].as_ref().map_err(|e| e.clone())).collect();
        let result = ms.and_then(|ms| {
            let parts: Vec<(&Measures, f64)> = ms.iter().zip(&sel.cases).map(|(m, c)| (*m, c.hours)).collect();
            let daily = measures::daily(&parts)?;
            Ok((daily.a8, ms.iter().map(|m| m.impacts.unwrap_or(0)).sum()))
        });
        let thesis = thesis.iter().find(|(_, tf, tz)| (*tf, *tz) == (f, z)).map(|(label, ..)| label.clone());
        points.push(Point { f_ns: f, zeta_s: z, half_travel: t, result, thesis });
    }
    Ok(points)
}

/// The best point: lowest A(8) with no end-stop impact.
pub fn best(points: &[Point]) -> Option<&Point> {
    points.iter().filter(|p| matches!(p.result, Ok((_, 0)))).min_by(|a, b| a.result.as_ref().unwrap().0.total_cmp(&b.result.as_ref().unwrap().0))
}

/// Writes design.csv, design.md and design.png; returns the Markdown.
pub fn write(sel: &Selection, d: &Design, points: &[Point], out: &Path) -> Result<String> {
    let io = |p: &Path, text: &str| std::fs::write(p, text).map_err(|e| Error::Io { path: p.to_path_buf(), source: e });
    let mut csv = String::from("f_ns,zeta_s,half_travel,a8,impacts,failure\n");
    let mut md = format!("# Seat design chart: {}\n\nDaily A(8) over the duty cycle ({} h) of the parametric seat '{}', coupled in every case.\n\n", sel.name.as_deref().unwrap_or("seats"), sel.shift_hours(), d.candidate);
    md.push_str("| f_ns Hz | zeta_s | half travel m | A(8) m/s2 | end-stop impacts |\n|---|---|---|---|---|\n");
    for p in points {
        match &p.result {
            Ok((a8, n)) => {
                let _ = writeln!(csv, "{},{},{},{a8:.5},{n},", p.f_ns, p.zeta_s, p.half_travel);
                let _ = writeln!(md, "| {} | {} | {} | {a8:.3} | {n} |", p.f_ns, p.zeta_s, p.half_travel);
            }
            Err(e) => {
                let _ = writeln!(csv, "{},{},{},,,\"{}\"", p.f_ns, p.zeta_s, p.half_travel, e.replace('"', "'"));
                let _ = writeln!(md, "| {} | {} | {} | failed: {} | - |", p.f_ns, p.zeta_s, p.half_travel, e.replace('|', "\\|"));
            }
        }
    }
    let best = best(points);
    match best {
        Some(b) => {
            let _ = writeln!(md, "\nBest without end-stop impacts: f_ns = {} Hz, zeta_s = {}, half travel {} m: A(8) {:.3} m/s2.", b.f_ns, b.zeta_s, b.half_travel, b.result.as_ref().unwrap().0);
        }
        None => md.push_str("\nEvery point hits its end stops (or failed): widen the travel or stiffen the suspension.\n"),
    }
    let clean: Vec<f64> = points.iter().filter_map(|p| p.result.as_ref().ok().filter(|r| r.1 == 0).map(|r| r.0)).collect();
    md.push_str("\nWhere Table 5-4's suspension seats sit on this chart (marked o in design.png):\n\n| Table 5-4 | half travel m | A(8) m/s2 | end-stop impacts | rank among the points without impacts | A(8) over the best |\n|---|---|---|---|---|---|\n");
    for p in points.iter().filter(|p| p.thesis.is_some()) {
        let label = p.thesis.as_deref().unwrap_or_default();
        match &p.result {
            Ok((a8, n)) => {
                let rank = if *n == 0 { format!("{} of {}", 1 + clean.iter().filter(|&&c| c < *a8).count(), clean.len()) } else { "-".into() };
                let over = best.and_then(|b| b.result.as_ref().ok()).map_or("-".into(), |b| format!("{:+.0} %", 100.0 * (a8 / b.0 - 1.0)));
                let _ = writeln!(md, "| {label} | {} | {a8:.3} | {n} | {rank} | {over} |", p.half_travel);
            }
            Err(e) => {
                let _ = writeln!(md, "| {label} | {} | failed: {} | - | - | - |", p.half_travel, e.replace('|', "\\|"));
            }
        }
    }
    io(&out.join("design.csv"), &csv)?;
    io(&out.join("design.md"), &md)?;
    reproduction::figures::write(&out.join("design.png"), &panels(d, points)).map_err(Error::Other)?;
    Ok(md)
}

/// The chart: per half travel, A(8) against f_ns, a line per damping ratio of the grid (points
/// with end-stop impacts crossed), Table 5-4's seats as labelled circles.
pub fn panels(d: &Design, points: &[Point]) -> Vec<Panel> {
    let on_grid = |p: &Point| d.frequencies.contains(&p.f_ns) && d.damping_ratios.contains(&p.zeta_s);
    d.half_travels
        .iter()
        .map(|&t| {
            let mut series = Vec::new();
            for (color, &z) in d.damping_ratios.iter().enumerate() {
                let pts = |impacts: bool| -> Vec<(f64, f64)> {
                    points
                        .iter()
                        .filter(|p| p.half_travel == t && p.zeta_s == z && on_grid(p))
                        .filter_map(|p| p.result.as_ref().ok().filter(|r| (r.1 > 0) == impacts).map(|r| (p.f_ns, r.0)))
                        .collect()
                };
                series.push(Series::line(format!("zeta_s {z}"), pts(false), color));
                let hit = pts(true);
                if !hit.is_empty() {
                    series.push(Series::line(format!("zeta_s {z}: end-stop impacts"), hit, color).drawn(Line::None, Some(Marker::Cross)));
                }
            }
            let thesis: Vec<&Point> = points.iter().filter(|p| p.half_travel == t && p.thesis.is_some() && p.result.is_ok()).collect();
            let xy = |p: &Point| (p.f_ns, p.result.as_ref().map_or(f64::NAN, |r| r.0));
            series.push(Series::line("Table 5-4 seats", thesis.iter().map(|p| xy(p)).collect(), d.damping_ratios.len()).drawn(Line::None, Some(Marker::Circle)));
            let mut panel = Panel::new(format!("{}: half travel {t} m", d.candidate), "f_ns, Hz", "daily A(8), m/s2", series);
            panel.texts = thesis.iter().map(|p| (xy(p).0, xy(p).1, p.thesis.clone().unwrap_or_default())).collect();
            panel
        })
        .collect()
}
