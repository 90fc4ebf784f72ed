//! `[output.segments]`: figures per segment of a run, a segment being a stretch of recorded rows
//! over which one recorded output keeps its value (a pass counter, a gear, a test phase). Per
//! segment: the mean of some recorded outputs, the most frequent value of others (an integer
//! regime code), and every `[[output.evaluate]]` entry over the segment's rows (a_w, A(8)).
//! An optional `where` / `within` keeps only the rows whose recorded value lies in a range (for
//! a roller: the drum over the middle of its lane, away from where it reverses).

use crate::error::{Error, Result};
use crate::evaluate::{EvaluateSpec, Figures, evaluate};
use crate::record::Recording;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;

#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SegmentSpec {
    /// The recorded output that numbers the segments.
    pub by: String,
    /// Rows count only while this recorded output lies within `within` = [lo, hi].
    #[serde(rename = "where")]
    pub where_: Option<String>,
    pub within: Option<[f64; 2]>,
    /// Recorded outputs averaged over each segment.
    #[serde(default)]
    pub mean: Vec<String>,
    /// Recorded outputs whose most frequent value in each segment is reported (integer codes).
    #[serde(default)]
    pub mode: Vec<String>,
}

/// The figures of one segment.
#[derive(Debug, Clone, Serialize)]
pub struct Segment {
    /// The value of `by` over the segment.
    pub value: f64,
    /// Time of its first and last counted row, s, and the number of counted rows.
    pub start: f64,
    pub end: f64,
    pub rows: usize,
    pub mean: BTreeMap<String, f64>,
    pub mode: BTreeMap<String, f64>,
    /// The `[[output.evaluate]]` entries over the segment's counted rows.
    pub evaluation: BTreeMap<String, Figures>,
}

/// Checks the entry before the run (names what is wrong and what is allowed).
pub fn check(spec: &SegmentSpec, recorded: &[String]) -> std::result::Result<(), String> {
    let named = std::iter::once(("by", &spec.by)).chain(spec.where_.iter().map(|w| ("where", w))).chain(spec.mean.iter().map(|m| ("mean", m))).chain(spec.mode.iter().map(|m| ("mode", m)));
    for (key, name) in named {
        if !recorded.iter().any(|r| r == name) {
            return Err(format!("output.segments.{key}: '{name}' is not in output.record"));
        }
    }
    match (&spec.where_, spec.within) {
        (Some(_), Some([lo, hi])) if lo.is_finite() && hi.is_finite() && lo < hi => Ok(()),
        (Some(_), Some([lo, hi])) => Err(format!("output.segments.within = [{lo}, {hi}] must be two finite numbers, the first smaller")),
        (None, None) => Ok(()),
        _ => Err("output.segments: give `where` (a recorded output) and `within` = [lo, hi] together".into()),
    }
}

/// The columns a run must keep in memory for `spec`.
pub fn columns(spec: &SegmentSpec) -> Vec<&str> {
    std::iter::once(spec.by.as_str()).chain(spec.where_.as_deref()).chain(spec.mean.iter().map(|s| s.as_str())).chain(spec.mode.iter().map(|s| s.as_str())).collect()
}

/// The segments of `rec`, in time order; `fs` is the recording rate (for the evaluation).
pub fn segments(spec: &SegmentSpec, rec: &Recording, evaluate_specs: &[EvaluateSpec], fs: f64) -> Result<Vec<Segment>> {
    let col = |n: &str| rec.column(n).ok_or_else(|| Error::Other(format!("output.segments: '{n}' was not kept in the recording")));
    let t = rec.time();
    let by = col(&spec.by)?;
    let keep: Vec<bool> = match (&spec.where_, spec.within) {
        (Some(w), Some([lo, hi])) => col(w)?.iter().map(|x| (lo..=hi).contains(x)).collect(),
        _ => vec![true; t.len()],
    };
    let means: Vec<Vec<f64>> = spec.mean.iter().map(|n| col(n)).collect::<Result<_>>()?;
    let modes: Vec<Vec<f64>> = spec.mode.iter().map(|n| col(n)).collect::<Result<_>>()?;
    let mut out = Vec::new();
    let mut i = 0;
    while i < t.len() {
        let mut j = i;
        while j < t.len() && by[j] == by[i] {
            j += 1;
        }
        let rows: Vec<usize> = (i..j).filter(|&k| keep[k]).collect();
        if let (Some(&first), Some(&last)) = (rows.first(), rows.last()) {
            let mean = spec.mean.iter().zip(&means).map(|(n, c)| (n.clone(), rows.iter().map(|&k| c[k]).sum::<f64>() / rows.len() as f64)).collect();
            let mode = spec.mode.iter().zip(&modes).map(|(n, c)| (n.clone(), most_frequent(rows.iter().map(|&k| c[k])))).collect();
            // The counted rows as a recording of their own (contiguous unless `where` leaves gaps).
            let part = rec.subset(&rows);
            let mut evaluation = BTreeMap::new();
            for e in evaluate_specs {
                let figures = evaluate(e, &part, t[first], fs).map_err(|x| Error::Other(format!("output.segments, {} = {}: {x}", spec.by, by[i])))?;
                evaluation.insert(e.variable.clone(), figures);
            }
            out.push(Segment { value: by[i], start: t[first], end: t[last], rows: rows.len(), mean, mode, evaluation });
        }
        i = j;
    }
    Ok(out)
}

/// The most frequent value (the smallest among equally frequent ones).
fn most_frequent(x: impl Iterator<Item = f64>) -> f64 {
    let mut counts: Vec<(f64, usize)> = Vec::new();
    for v in x {
        match counts.iter_mut().find(|c| c.0 == v) {
            Some(c) => c.1 += 1,
            None => counts.push((v, 1)),
        }
    }
    counts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.total_cmp(&b.0)));
    counts.first().map_or(f64::NAN, |c| c.0)
}

/// The segments as CSV: `by`, start, end, rows, the means, the modes, then a, a_w (and A(8) when
/// an exposure time is given) of every evaluated variable.
pub fn csv(spec: &SegmentSpec, segments: &[Segment]) -> String {
    let evaluated: Vec<(&String, bool)> = segments.first().map(|s| s.evaluation.iter().map(|(n, f)| (n, f.a8.is_some())).collect()).unwrap_or_default();
    let mut head = vec![spec.by.clone(), "start".into(), "end".into(), "rows".into()];
    head.extend(spec.mean.iter().map(|n| format!("mean {n}")));
    head.extend(spec.mode.iter().map(|n| format!("mode {n}")));
    for (n, a8) in &evaluated {
        head.push(format!("{n} a"));
        head.push(format!("{n} a_w"));
        if *a8 {
            head.push(format!("{n} A(8)"));
        }
    }
    let mut s = head.join(",") + "\n";
    for g in segments {
        let mut row = vec![format!("{}", g.value), format!("{}", g.start), format!("{}", g.end), g.rows.to_string()];
        row.extend(spec.mean.iter().map(|n| format!("{:e}", g.mean[n])));
        row.extend(spec.mode.iter().map(|n| format!("{}", g.mode[n])));
        for (n, a8) in &evaluated {
            let f = &g.evaluation[*n];
            row.push(format!("{:e}", f.a));
            row.push(format!("{:e}", f.a_w));
            if *a8 {
                row.push(f.a8.map_or(String::new(), |x| format!("{x:e}")));
            }
        }
        let _ = writeln!(s, "{}", row.join(","));
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    fn spec(text: &str) -> SegmentSpec {
        toml::from_str(text).unwrap()
    }

    /// Two passes of a counter, the rows outside `within` left out: means and modes by hand.
    #[test]
    fn segments_split_by_the_counter_and_count_only_rows_within() {
        let cols = ["pass", "x", "rut", "regime"].iter().map(|n| (n.to_string(), None)).collect();
        let mut rec = Recording::new(cols);
        let rows = [(1.0, 0.5, 9.0, 1.0), (1.0, 1.5, 2.0, 1.0), (1.0, 2.5, 4.0, 2.0), (1.0, 3.5, 6.0, 2.0), (2.0, 2.5, 8.0, 3.0), (2.0, 1.5, 10.0, 3.0), (2.0, 0.5, 99.0, 1.0)];
        for (k, r) in rows.iter().enumerate() {
            rec.push_row(k as f64, &[r.0, r.1, r.2, r.3]);
        }
        let s = spec("by = \"pass\"\nwhere = \"x\"\nwithin = [1.0, 3.0]\nmean = [\"rut\"]\nmode = [\"regime\"]\n");
        let g = segments(&s, &rec, &[], 1.0).unwrap();
        assert_eq!(g.len(), 2);
        assert_eq!((g[0].value, g[0].start, g[0].end, g[0].rows), (1.0, 1.0, 2.0, 2));
        assert_eq!(g[0].mean["rut"], 3.0);
        assert_eq!(g[0].mode["regime"], 1.0); // 1 and 2 once each: the smaller
        assert_eq!((g[1].value, g[1].rows, g[1].mean["rut"], g[1].mode["regime"]), (2.0, 2, 9.0, 3.0));
        let table = csv(&s, &g);
        assert_eq!(table.lines().next().unwrap(), "pass,start,end,rows,mean rut,mode regime");
        assert_eq!(table.lines().nth(2).unwrap(), "2,4,5,2,9e0,3");
    }

    #[test]
    fn check_names_what_is_wrong() {
        let rec = ["pass".to_string(), "x".to_string()];
        assert!(check(&spec("by = \"pass\""), &rec).is_ok());
        let e = check(&spec("by = \"pass\"\nmean = [\"rut\"]"), &rec).unwrap_err();
        assert_eq!(e, "output.segments.mean: 'rut' is not in output.record");
        let e = check(&spec("by = \"pass\"\nwhere = \"x\""), &rec).unwrap_err();
        assert!(e.contains("`where`") && e.contains("`within`"), "{e}");
        let e = check(&spec("by = \"pass\"\nwhere = \"x\"\nwithin = [2.0, 1.0]"), &rec).unwrap_err();
        assert!(e.contains("within = [2, 1]"), "{e}");
    }
}
