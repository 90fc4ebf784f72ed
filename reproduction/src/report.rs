//! REPRODUCTION.md: per row thesis, ours, deviation, tolerance, verdict and the reason for every
//! deviation outside tolerance; per table the rms of ln(ours/thesis) against the 0.08 target.

use super::tables::Table;
use std::fmt::Write as _;

/// The target for the per-table rms of ln(ours/thesis).
pub const RMS_LOG_TARGET: f64 = 0.08;

/// One checked statement (section 6.2 conclusions, compaction findings).
#[derive(Debug, Clone)]
pub struct Statement {
    pub what: String,
    pub thesis: String,
    pub ours: String,
    pub holds: bool,
    pub note: String,
}

pub fn pct(x: f64) -> String {
    format!("{:+.1}%", 100.0 * x)
}

/// The summary table of the nine model tables (and the others, not in the target).
pub fn summary(tables: &[Table]) -> String {
    let mut s = String::from("| table | cells | outside tolerance | rms ln(ours/thesis) | target <= 0.08 | in the fit target |\n|---|---|---|---|---|---|\n");
    for t in tables {
        let r = t.rms_log();
        let _ = writeln!(
            s,
            "| {} | {} | {} | {} | {} | {} |",
            t.id,
            t.rows.len(),
            t.failures(),
            r.map_or("-".into(), |x| format!("{x:.3}")),
            r.map_or("-", |x| if x <= RMS_LOG_TARGET { "met" } else { "**not met**" }),
            if t.target { "yes" } else { "no (reported)" }
        );
    }
    s
}

pub fn table(t: &Table) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "### Table {}: {}\n", t.id, t.title);
    for n in &t.notes {
        let _ = writeln!(s, "{n}\n");
    }
    let _ = writeln!(s, "| row | thesis | ours | deviation | tolerance | verdict | reason (outside tolerance) |\n|---|---|---|---|---|---|---|");
    for r in &t.rows {
        let (ours, dev) = match (r.ours, r.deviation()) {
            (Some(o), Some(d)) => (format!("{o:.3}"), pct(d)),
            _ => ("not modelled".into(), "-".into()),
        };
        let ok = r.within();
        let _ = writeln!(
            s,
            "| {} | {} {} | {} | {} | {:.0}% ({}) | {} | {} |",
            r.label,
            r.thesis,
            r.unit,
            ours,
            dev,
            100.0 * r.axis.tolerance(),
            r.axis.name(),
            if ok { "ok" } else { "**outside**" },
            if ok { String::new() } else { r.reason.clone().unwrap_or_else(|| "(no reason recorded)".into()) }
        );
    }
    let _ = writeln!(s, "\nrms ln(ours/thesis) = {}; {} of {} cells outside tolerance.\n", t.rms_log().map_or("-".into(), |x| format!("{x:.3}")), t.failures(), t.rows.len());
    s
}

pub fn statements(st: &[Statement]) -> String {
    let mut s = String::from("| statement | thesis | ours | holds | note |\n|---|---|---|---|---|\n");
    for x in st {
        let _ = writeln!(s, "| {} | {} | {} | {} | {} |", x.what, x.thesis, x.ours, if x.holds { "yes" } else { "**no**" }, x.note);
    }
    s
}
