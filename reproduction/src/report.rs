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

/// What a table is to the reproduction: one of the nine tables with the rms target, fitted by the
/// calibration without being in that target (Table 5-4, the seat rows), or reported only.
pub fn role(t: &Table, fitted: &[&str]) -> &'static str {
    match (t.target, fitted.contains(&t.id)) {
        (true, _) => "target (fitted)",
        (false, true) => "fitted, not in the target",
        (false, false) => "reported only",
    }
}

/// The summary table of the model tables: cells, rms against the 0.08 target, role. `fitted`
/// are the ids the calibration's objective contains.
pub fn summary(tables: &[Table], fitted: &[&str]) -> String {
    let mut s = String::from("| table | cells | outside tolerance | rms ln(ours/thesis) | rms <= 0.08 | role |\n|---|---|---|---|---|---|\n");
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
            role(t, fitted)
        );
    }
    s
}

/// `text` cut to at most `max` characters at a word boundary ("..." marks a cut).
pub fn clip(text: &str, max: usize) -> String {
    if text.chars().count() <= max {
        return text.to_string();
    }
    let head: String = text.chars().take(max).collect();
    let cut = head.rfind(' ').filter(|&i| i > 0).unwrap_or(head.len());
    format!("{}...", head[..cut].trim_end_matches([',', ';', ':', ' ']))
}

/// The first sentence of `text` (up to a ". " before a capital letter, so "c.g. of" does not end
/// it), at most `max` characters, without its full stop.
pub fn first_sentence(text: &str, max: usize) -> String {
    let b = text.as_bytes();
    let end = (0..b.len().saturating_sub(2)).find(|&i| b[i] == b'.' && b[i + 1] == b' ' && b[i + 2].is_ascii_uppercase()).unwrap_or(text.len());
    clip(text[..end].trim_end_matches('.'), max)
}

/// What the objective of the calibration is, in words (it is quoted as a single number).
pub const OBJECTIVE: &str = "the objective is the calibration's figure of merit, lower is better: the sum over the fitted tables of (rms ln(ours/thesis))^2, plus the squared excess of every cell beyond its tolerance, plus a weighted penalty on every natural frequency more than 2.5% off (0 would be a perfect match)";

/// The one-page summary that opens REPRODUCTION.md: the tables, the statements, what is and is
/// not reproduced and why (a line each), the calibration and the compaction results; the detail
/// is in the appendix.
pub fn front_page(tables: &[Table], fitted: &[&str], statements: &[Statement], calibration: &str, compaction: &str, quick: bool) -> String {
    let mut s = String::from("## Summary\n\n");
    if quick {
        let _ = writeln!(s, "**Generated with `--quick`**: shorter compaction runs (1.5 s instead of 3 s), a coarser section 5.3 grid (0.1 instead of 0.05 in eps, boundaries to 0.02 instead of 0.005) and a 60 s instead of 120 s co-simulated transit record. Statements marked *(--quick)* rest on those computations and may read differently in the full run.\n");
    }
    let target: Vec<&Table> = tables.iter().filter(|t| t.target).collect();
    let met = target.iter().filter(|t| t.rms_log().is_some_and(|r| r <= RMS_LOG_TARGET)).count();
    let cells: usize = target.iter().map(|t| t.rows.len()).sum();
    let out: usize = target.iter().map(|t| t.failures()).sum();
    let _ = writeln!(s, "**Tables.** {met} of the {} target tables reach rms ln(ours/thesis) <= {RMS_LOG_TARGET}; {out} of their {cells} cells are outside tolerance (vertical and pitch cells 15%, fore-aft 30%). Per table (rms: root mean square over the table's cells of ln(ours/thesis); 0.08 is about 8% typical deviation):\n", target.len());
    s += &summary(tables, fitted);
    let holds = statements.iter().filter(|x| x.holds).count();
    let _ = writeln!(s, "\n**Statements.** {holds} of {} checked statements (the thesis's section 6.2 conclusions and its compaction findings) hold. Those that do not:\n", statements.len());
    for x in statements.iter().filter(|x| !x.holds) {
        let _ = writeln!(s, "- {}: thesis {}, ours {}.", x.what, x.thesis, x.ours);
    }
    if holds == statements.len() {
        let _ = writeln!(s, "- none.");
    }
    let _ = writeln!(s, "\n**Reproduced.** Tables within the target: {}. Statements that hold: {} of {}.\n", {
        let ok: Vec<&str> = target.iter().filter(|t| t.rms_log().is_some_and(|r| r <= RMS_LOG_TARGET) && t.failures() == 0).map(|t| t.id).collect();
        if ok.is_empty() { "none".to_string() } else { ok.join(", ") }
    }, holds, statements.len());
    let _ = writeln!(s, "**Not reproduced, and why** (largest deviations; the reason of the largest; every cell's reason is in the appendix):\n");
    let mut any = false;
    for t in tables.iter().filter(|t| t.rms_log().is_some_and(|r| r > RMS_LOG_TARGET) || (t.target && t.failures() > 0)) {
        any = true;
        let mut dev: Vec<(f64, &super::tables::Row)> = t.rows.iter().filter_map(|r| r.deviation().map(|d| (d, r))).collect();
        dev.sort_by(|a, b| b.0.abs().total_cmp(&a.0.abs()));
        let worst: Vec<String> = dev.iter().take(3).map(|(d, r)| format!("{} {}", r.label, pct(*d))).collect();
        let why = match dev.iter().find_map(|(_, r)| r.reason.as_deref()) {
            Some(r) => first_sentence(r, 240),
            None => "every cell is within its tolerance: the rms comes from many moderate deviations of one sign".into(),
        };
        let why = if why.ends_with("...") { why } else { why + "." };
        let _ = writeln!(s, "- Table {} (rms {}, {} of {} cells outside): {}. {why}", t.id, t.rms_log().map_or("-".into(), |x| format!("{x:.3}")), t.failures(), t.rows.len(), worst.join(", "));
    }
    if !any {
        let _ = writeln!(s, "- every table is within the target.");
    }
    let _ = writeln!(s, "\n**Calibration.** {calibration} Here {OBJECTIVE}.\n");
    if !compaction.is_empty() {
        let _ = writeln!(s, "**Compaction.** {compaction}\n");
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
