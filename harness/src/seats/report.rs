//! The reports of a selection: the ranking (Markdown and CSV, by daily exposure, limits
//! exceeded marked), the per-case measures, the plots (PNG) and a one-page summary saying which
//! seat and why; and the floor motion of an input spectrum for the laboratory test.

use super::measures::Daily;
use super::runs::FloorMotion;
use super::selection::Selection;
use super::{Outcome, SeatResult};
use cosim::error::{Error, Result};
use reproduction::figures::{Line, Panel, Series};
use std::fmt::Write as _;
use std::path::Path;

/// Candidates in ranking order: by coupled daily A(8); failed ones last, in file order.
pub fn ranking(results: &[SeatResult]) -> Vec<usize> {
    let a8 = |r: &SeatResult| if r.failure().is_some() { f64::INFINITY } else { r.daily.ok().map_or(f64::INFINITY, |d| d.a8) };
    let mut order: Vec<usize> = (0..results.len()).collect();
    order.sort_by(|&a, &b| a8(&results[a]).total_cmp(&a8(&results[b])).then(a.cmp(&b)));
    order
}

fn prescribed_ranking(results: &[SeatResult]) -> Vec<usize> {
    let a8 = |r: &SeatResult| if r.failure().is_some() { f64::INFINITY } else { r.daily_prescribed.ok().map_or(f64::INFINITY, |d| d.a8) };
    let mut order: Vec<usize> = (0..results.len()).collect();
    order.sort_by(|&a, &b| a8(&results[a]).total_cmp(&a8(&results[b])).then(a.cmp(&b)));
    order
}

fn hours(h: f64) -> String {
    if h > 24.0 { ">24".into() } else { format!("{h:.1}") }
}

fn impacts(r: &SeatResult) -> (Option<usize>, Option<f64>, Option<f64>) {
    let mut n = None;
    let (mut peak, mut travel) = (None::<f64>, None::<f64>);
    for m in r.cases.iter().filter_map(|c| c.coupled.ok()) {
        if let Some(k) = m.impacts {
            *n.get_or_insert(0) += k;
        }
        if let Some(p) = m.impact_peak {
            peak = Some(peak.map_or(p, |q| q.max(p)));
        }
        if let Some(t) = m.travel_fraction {
            travel = Some(travel.map_or(t, |q| q.max(t)));
        }
    }
    (n, peak, travel)
}

fn opt<T: std::fmt::Display>(v: Option<T>) -> String {
    v.map_or("n/a".into(), |v| v.to_string())
}

/// The columns of the ranking, one row per seat (Markdown and CSV share them).
fn rows(results: &[SeatResult]) -> (Vec<&'static str>, Vec<Vec<String>>) {
    let head = vec![
        "rank", "seat", "operator kg", "A(8) m/s2", "A(8) 2002/44/EC", "VDV m/s1.75", "VDV 2002/44/EC", "h to A(8) action", "h to A(8) limit", "h to VDV action",
        "h to VDV limit", "SEAT worst", "end-stop impacts", "impact peak m/s2", "travel used", "T peak", "T peak Hz", "A(8) prescribed", "prescribed - coupled %",
        "failure",
    ];
    let mut out = Vec::new();
    for (rank, &i) in ranking(results).iter().enumerate() {
        let r = &results[i];
        let mut row = vec![(rank + 1).to_string(), r.name.clone(), format!("{}", r.operator_mass)];
        match (r.failure(), r.daily.ok()) {
            (None, Some(d)) => {
                let Daily { a8, vdv, a8_verdict, vdv_verdict, .. } = d;
                row.extend([format!("{a8:.3}"), a8_verdict.clone(), format!("{vdv:.2}"), vdv_verdict.clone()]);
                row.extend([d.hours_a8_action, d.hours_a8_limit, d.hours_vdv_action, d.hours_vdv_limit].map(hours));
                let worst = r.cases.iter().filter_map(|c| c.coupled.ok()).map(|m| m.seat_factor).fold(0.0, f64::max);
                row.push(format!("{worst:.3}"));
                let (n, peak, travel) = impacts(r);
                row.extend([opt(n), opt(peak.map(|p| format!("{p:.1}"))), opt(travel.map(|t| format!("{t:.2}")))]);
                match r.sweep.ok() {
                    Some(t) => row.extend([format!("{:.2}", t.peak), format!("{:.2}", t.peak_hz)]),
                    None => row.extend(["n/a".into(), "n/a".into()]),
                }
                match r.daily_prescribed.ok() {
                    Some(p) => row.extend([format!("{:.3}", p.a8), format!("{:+.1}", 100.0 * (p.a8 / a8 - 1.0))]),
                    None => row.extend(["n/a".into(), "n/a".into()]),
                }
                row.push(String::new());
            }
            (failure, _) => {
                row.extend((0..16).map(|_| "-".to_string()));
                // One line: an FMU's log quoted in an error has several.
                row.push(failure.unwrap_or_else(|| "the duty cycle could not be evaluated".into()).replace('\n', " "));
            }
        }
        out.push(row);
    }
    (head, out)
}

fn csv_cell(s: &str) -> String {
    if s.contains([',', '"', '\n']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

fn md_cell(s: &str) -> String {
    s.replace('|', "\\|").replace('\n', " ")
}

fn table(head: &[&str], rows: &[Vec<String>]) -> String {
    let mut s = format!("| {} |\n|{}\n", head.join(" | "), "---|".repeat(head.len()));
    for r in rows {
        let _ = writeln!(s, "| {} |", r.iter().map(|c| md_cell(c)).collect::<Vec<_>>().join(" | "));
    }
    s
}

fn case_rows(results: &[SeatResult]) -> (Vec<&'static str>, Vec<Vec<String>>) {
    let head = vec![
        "seat", "case", "a_w floor", "a_w seat", "SEAT", "VDV", "MTVV", "crest", "impacts", "travel used", "a_w seat prescribed", "SEAT prescribed", "prescribed - coupled %",
    ];
    let mut out = Vec::new();
    for &i in &ranking(results) {
        let r = &results[i];
        for c in &r.cases {
            let mut row = vec![r.name.clone(), c.case.clone()];
            match &c.coupled {
                Outcome::Ok(m) => {
                    row.extend([m.a_w_floor, m.a_w_seat, m.seat_factor, m.vdv, m.mtvv, m.crest].map(|v| format!("{v:.3}")));
                    row.push(opt(m.impacts));
                    row.push(opt(m.travel_fraction.map(|t| format!("{t:.2}"))));
                }
                Outcome::Failed(e) => {
                    row.push(format!("coupled failed: {e}"));
                    row.extend((0..7).map(|_| "-".to_string()));
                }
            }
            match (&c.prescribed, c.coupled.ok()) {
                (Outcome::Ok(p), coupled) => {
                    row.extend([format!("{:.3}", p.a_w_seat), format!("{:.3}", p.seat_factor)]);
                    row.push(coupled.map_or("n/a".into(), |m| format!("{:+.1}", 100.0 * (p.a_w_seat / m.a_w_seat - 1.0))));
                }
                (Outcome::Failed(e), _) => {
                    row.push(format!("prescribed failed: {e}"));
                    row.extend(["-".to_string(), "-".to_string()]);
                }
            }
            out.push(row);
        }
    }
    (head, out)
}

/// File-name form of a seat's name.
pub fn slug(name: &str) -> String {
    let s: String = name.chars().map(|c| if c.is_ascii_alphanumeric() { c.to_ascii_lowercase() } else { '-' }).collect();
    s.split('-').filter(|p| !p.is_empty()).collect::<Vec<_>>().join("-")
}

/// Per seat: the sweep's transmissibility and the seat-pan and floor PSDs of every case.
pub fn plots(sel: &Selection, results: &[SeatResult], out: &Path) -> Result<Vec<std::path::PathBuf>> {
    let mut files = Vec::new();
    for r in results {
        if let Some(t) = r.sweep.ok() {
            let mut p = Panel::new(
                format!("{}: transmissibility (sine sweep {} m/s2)", r.name, sel.lab.sweep_amplitude),
                "frequency, Hz",
                "|a seat / a floor|",
                vec![Series::line(r.name.clone(), t.curve.clone(), 0)],
            );
            p.log_x = true;
            files.push(reproduction::figures::write(&out.join(format!("{}-transmissibility.png", slug(&r.name))), &[p]).map_err(Error::Other)?);
        }
        let panels: Vec<Panel> = r
            .cases
            .iter()
            .filter_map(|c| {
                let (seat, floor) = c.coupled.ok()?.psd.as_ref()?;
                let pts = |p: &evaluation::Psd| (0..p.s.len()).map(|k| (p.frequency(k), p.s[k])).filter(|(f, _)| (0.5..=80.0).contains(f)).collect::<Vec<_>>();
                let mut p = Panel::new(
                    format!("{}: {} (coupled)", r.name, c.case),
                    "frequency, Hz",
                    "PSD, (m/s2)2/Hz",
                    vec![Series::line("seat pan", pts(seat), 0), Series::line("floor", pts(floor), 1).drawn(Line::Dashed, None)],
                )
                .log_y();
                p.log_x = true;
                Some(p)
            })
            .collect();
        if !panels.is_empty() {
            files.push(reproduction::figures::write(&out.join(format!("{}-psd.png", slug(&r.name))), &panels).map_err(Error::Other)?);
        }
    }
    Ok(files)
}

/// The seat to buy and why, in a few sentences.
fn verdict(sel: &Selection, results: &[SeatResult]) -> String {
    let order = ranking(results);
    let ok: Vec<usize> = order.iter().copied().filter(|&i| results[i].failure().is_none() && results[i].daily.ok().is_some()).collect();
    let Some(&best_any) = ok.first() else {
        return "No candidate could be evaluated: see the failures in the ranking.\n".into();
    };
    // The lowest A(8) that never hits its end stops, unless only a seat that does keeps below
    // the limit value: impacts are harsh, but exceeding the limit is unlawful.
    let limit = evaluation::data::iso2631().evaluation.eu_2002_44.limit_a8;
    let a8 = |i: usize| results[i].daily.ok().map_or(f64::INFINITY, |d| d.a8);
    let hits = |i: usize| impacts(&results[i]).0.unwrap_or(0);
    let clean = ok.iter().copied().find(|&i| hits(i) == 0 && a8(i) <= limit);
    let lawful = ok.iter().copied().find(|&i| a8(i) <= limit);
    let best = clean.or(lawful).unwrap_or(best_any);
    let r = &results[best];
    let d = r.daily.ok().expect("filtered");
    let mut s = format!(
        "**{}** (operator {} kg): daily A(8) {:.3} m/s2 ({}), daily VDV {:.2} m/s1.75 ({}) over a {} h shift; ",
        r.name,
        r.operator_mass,
        d.a8,
        d.a8_verdict,
        d.vdv,
        d.vdv_verdict,
        sel.shift_hours()
    );
    let _ = write!(s, "the A(8) action value would be reached after {} h of this duty cycle. ", hours(d.hours_a8_action));
    let factors: Vec<String> = r.cases.iter().filter_map(|c| c.coupled.ok().map(|m| format!("{} {:.2}", c.case, m.seat_factor))).collect();
    let _ = write!(s, "SEAT factors: {}. ", factors.join(", "));
    match hits(best) {
        0 => {
            s.push_str("No end-stop impact in any case");
            if let Some(&b) = ok.first().filter(|&&b| b != best) {
                let _ = write!(s, " ({} has a lower A(8), {:.3} m/s2, but hits its end stops {} times)", results[b].name, a8(b), hits(b));
            }
            s.push_str(". ");
        }
        n => {
            let peak = impacts(r).1.unwrap_or(f64::NAN);
            let why = if lawful == Some(best) { "every seat that does not exceeds the A(8) limit value" } else { "no seat keeps below the A(8) limit value" };
            let _ = write!(s, "It hits its end stops {n} times (peak {peak:.1} m/s2): {why}. ");
        }
    }
    if let Some(&worst) = ok.last()
        && worst != best
    {
        let w = results[worst].daily.ok().expect("filtered");
        let _ = write!(s, "Against the worst, {} ({:.3} m/s2), it cuts the daily exposure by {:.0} %. ", results[worst].name, w.a8, 100.0 * (1.0 - d.a8 / w.a8));
    }
    let lab: Vec<usize> = prescribed_ranking(results).into_iter().filter(|i| ok.contains(i)).collect();
    if lab == ok {
        s.push_str("The laboratory (prescribed) ranking is the same.");
    } else {
        let names = |o: &[usize]| o.iter().map(|&i| results[i].name.as_str()).collect::<Vec<_>>().join(" < ");
        let _ = write!(s, "The laboratory (prescribed) ranking differs: {} (coupled: {}); the seat's feedback on the floor matters here.", names(&lab), names(&ok));
    }
    s.push('\n');
    let failed: Vec<String> = results.iter().filter_map(|r| r.failure().map(|f| format!("- {}: {f}", r.name))).collect();
    if !failed.is_empty() {
        let _ = write!(s, "\nNot evaluated:\n{}\n", failed.join("\n"));
    }
    s
}

/// Writes seats.md, seats.csv, seats-cases.csv, summary.md (and the plots with `plot`);
/// returns the ranking table and the verdict.
pub fn write(sel: &Selection, results: &[SeatResult], out: &Path, plot: bool) -> Result<String> {
    let io = |p: &Path, text: &str| std::fs::write(p, text).map_err(|e| Error::Io { path: p.to_path_buf(), source: e });
    let (head, rows) = rows(results);
    let (chead, crows) = case_rows(results);
    let csv = |head: &[&str], rows: &[Vec<String>]| {
        let mut s = head.iter().map(|h| csv_cell(h)).collect::<Vec<_>>().join(",") + "\n";
        for r in rows {
            s += &(r.iter().map(|c| csv_cell(c)).collect::<Vec<_>>().join(",") + "\n");
        }
        s
    };
    io(&out.join("seats.csv"), &csv(&head, &rows))?;
    io(&out.join("seats-cases.csv"), &csv(&chead, &crows))?;
    let title = sel.name.clone().unwrap_or_else(|| sel.file.file_stem().map_or("seats".into(), |s| s.to_string_lossy().into_owned()));
    let eu = &evaluation::data::iso2631().evaluation.eu_2002_44;
    let duty: Vec<String> = sel.cases.iter().map(|c| format!("{} {} h", c.name, c.hours)).collect();
    let verdict = verdict(sel, results);
    let mut md = format!("# Seat selection: {title}\n\n");
    if let Some(d) = &sel.description {
        let _ = writeln!(md, "{d}\n");
    }
    let _ = writeln!(
        md,
        "Duty cycle ({} h per shift): {}. Directive 2002/44/EC: A(8) action {} / limit {} m/s2, VDV action {} / limit {} m/s1.75 (vertical axis, k = 1). \
         Coupled: the seat in the machine, its force fed back; prescribed: the floor motion recorded with the machine's own seat played into the seat alone.\n",
        sel.shift_hours(),
        duty.join(", "),
        eu.action_a8,
        eu.limit_a8,
        eu.action_vdv,
        eu.limit_vdv
    );
    let _ = writeln!(md, "## Which seat\n\n{verdict}\n## Ranking (coupled, by daily A(8))\n\n{}", table(&head, &rows));
    let _ = writeln!(md, "## Per case\n\n{}", table(&chead, &crows));
    if results.iter().any(|r| r.spectrum.is_some()) {
        let spec: Vec<Vec<String>> = ranking(results)
            .iter()
            .filter_map(|&i| {
                let r = &results[i];
                Some(match r.spectrum.as_ref()? {
                    Outcome::Ok(m) => vec![r.name.clone(), format!("{:.3}", m.a_w_seat), format!("{:.3}", m.seat_factor), format!("{:.2}", m.vdv), opt(m.impacts)],
                    Outcome::Failed(e) => vec![r.name.clone(), format!("failed: {e}"), "-".into(), "-".into(), "-".into()],
                })
            })
            .collect();
        let _ = writeln!(md, "## Input spectrum test ({})\n\n{}", sel.lab.psd.as_ref().map_or(String::new(), |p| p.display().to_string()), table(&["seat", "a_w seat", "SEAT", "VDV", "impacts"], &spec));
    }
    io(&out.join("seats.md"), &md)?;
    let mut summary = format!("# {title}: which seat\n\n{verdict}\n");
    for (k, &i) in ranking(results).iter().enumerate() {
        let r = &results[i];
        let line = match (r.failure(), r.daily.ok()) {
            (None, Some(d)) => format!("{}. {}: A(8) {:.3} m/s2 ({}), VDV {:.2} m/s1.75 ({})", k + 1, r.name, d.a8, d.a8_verdict, d.vdv, d.vdv_verdict),
            (f, _) => format!("{}. {}: not evaluated ({})", k + 1, r.name, f.unwrap_or_default()),
        };
        let _ = writeln!(summary, "{line}");
    }
    io(&out.join("summary.md"), &summary)?;
    let mut printed = format!("{}\n{}", table(&head[..7], &rows.iter().map(|r| r[..7].to_vec()).collect::<Vec<_>>()), verdict);
    if plot {
        let files = plots(sel, results, out)?;
        let _ = writeln!(printed, "\n{} plot(s); reports: {}", files.len(), out.join("seats.md").display());
    }
    Ok(printed)
}

/// A floor motion with the input spectrum of `path` (CSV: frequency in Hz, acceleration PSD in
/// (m/s2)^2/Hz; a header line allowed), as a sum of sines with seeded random phases on a
/// 0.05 Hz grid, PSD interpolated linearly between the file's points and zero outside them.
pub fn spectrum_floor(sel: &Selection, path: &Path) -> Result<FloorMotion> {
    use rand::{Rng, SeedableRng};
    let err = |p: String| Error::Other(format!("{} (lab.psd): {p}", path.display()));
    let text = std::fs::read_to_string(path).map_err(|e| Error::Io { path: path.to_path_buf(), source: e })?;
    let mut points: Vec<(f64, f64)> = Vec::new();
    for (i, line) in text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#')) {
        let cells: Vec<&str> = line.split(',').map(str::trim).collect();
        match (cells.first().and_then(|c| c.parse::<f64>().ok()), cells.get(1).and_then(|c| c.parse::<f64>().ok())) {
            (Some(f), Some(s)) if cells.len() == 2 => {
                if !(f.is_finite() && f >= 0.0 && s.is_finite() && s >= 0.0) {
                    return Err(err(format!("line {}: frequency {f} Hz and PSD {s} must be finite and >= 0", i + 1)));
                }
                if points.last().is_some_and(|p| p.0 >= f) {
                    return Err(err(format!("line {}: frequencies must increase", i + 1)));
                }
                points.push((f, s));
            }
            _ if points.is_empty() && i == 0 => {} // the header
            _ => return Err(err(format!("line {}: expected `frequency,psd` (two numbers)", i + 1))),
        }
    }
    if points.len() < 2 {
        return Err(err("fewer than two (frequency, PSD) points".into()));
    }
    let psd_at = |f: f64| {
        let j = points.partition_point(|p| p.0 <= f);
        if j == 0 || j == points.len() {
            return 0.0;
        }
        let (a, b) = (points[j - 1], points[j]);
        a.1 + (b.1 - a.1) * (f - a.0) / (b.0 - a.0)
    };
    let df = 0.05;
    let mut rng = rand_chacha::ChaCha8Rng::seed_from_u64(sel.lab.psd_seed);
    let tau = std::f64::consts::TAU;
    let components: Vec<(f64, f64, f64)> = (1..)
        .map(|k| k as f64 * df)
        .take_while(|&f| f <= points[points.len() - 1].0.min(LAB_NYQUIST))
        .map(|f| (tau * f, (2.0 * psd_at(f) * df).sqrt(), tau * rng.random::<f64>()))
        .filter(|c| c.1 > 0.0)
        .collect();
    let fs = 1000.0;
    let n = (sel.lab.psd_duration * fs).round() as usize + 1;
    let mut m = FloorMotion { time: Vec::with_capacity(n), z: vec![0.0; n], v: vec![0.0; n], a: vec![0.0; n], from: 0.0 };
    for i in 0..n {
        let t = i as f64 / fs;
        m.time.push(t);
        for &(w, amp, phase) in &components {
            let (s, c) = (w * t + phase).sin_cos();
            m.a[i] += amp * c;
            m.v[i] += amp / w * s;
            m.z[i] -= amp / (w * w) * c;
        }
    }
    Ok(m)
}

/// The spectrum test's highest frequency: well below the 500 Hz Nyquist rate of its 1 kHz record.
const LAB_NYQUIST: f64 = 100.0;
