//! `harness seats SELECTION.toml`: candidate seat FMUs from any exporter ranked on the floor
//! motion of the machine they will sit in (issue 17).
//!
//! - [`selection`]: the selection file (machine, cases with the hours of a shift, candidates).
//! - [`runs`]: the systems run through the engine: the machine with its reference seat, the
//!   machine with a candidate in its place (coupled), a candidate alone on a floor motion
//!   (prescribed, sine sweep, input spectrum).
//! - [`measures`]: a_w, SEAT, VDV, MTVV, crest factor, end stops, travel, transmissibility,
//!   daily A(8) and VDV against Directive 2002/44/EC.
//! - [`report`]: the ranking (Markdown, CSV), the plots and the one-page summary.
//! - [`design`]: the design chart of a parametric seat (f_ns, zeta_s, travel).
//!
//! Every run of a candidate is independent: they run in parallel (rayon), and `--shard k/N`
//! takes a deterministic share of the candidates for a cluster array.

pub mod design;
pub mod measures;
pub mod report;
pub mod runs;
pub mod selection;

use measures::{Daily, Measures, Transmissibility};
use rayon::prelude::*;
use runs::FloorMotion;
use selection::Selection;
use serde::{Deserialize, Serialize};

/// One seat in one case, both ways of driving it.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CaseResult {
    pub case: String,
    pub coupled: Outcome<Measures>,
    pub prescribed: Outcome<Measures>,
}

/// A result or why there is none (a broken candidate is reported, not fatal).
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Outcome<T> {
    Ok(T),
    Failed(String),
}

impl<T> Outcome<T> {
    pub fn ok(&self) -> Option<&T> {
        match self {
            Outcome::Ok(t) => Some(t),
            Outcome::Failed(_) => None,
        }
    }

    fn from(r: Result<T, String>) -> Self {
        match r {
            Ok(t) => Outcome::Ok(t),
            Err(e) => Outcome::Failed(e),
        }
    }
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct SeatResult {
    pub name: String,
    pub operator_mass: f64,
    pub cases: Vec<CaseResult>,
    /// Over the duty cycle, coupled and prescribed.
    pub daily: Outcome<Daily>,
    pub daily_prescribed: Outcome<Daily>,
    pub sweep: Outcome<Transmissibility>,
    /// The input-spectrum test (lab.psd), if asked for.
    pub spectrum: Option<Outcome<Measures>>,
}

impl SeatResult {
    /// The first failure of the candidate, if any (the table names it).
    pub fn failure(&self) -> Option<String> {
        let case = self.cases.iter().find_map(|c| match (&c.coupled, &c.prescribed) {
            (Outcome::Failed(e), _) => Some(format!("{} (coupled): {e}", c.case)),
            (_, Outcome::Failed(e)) => Some(format!("{} (prescribed): {e}", c.case)),
            _ => None,
        });
        case.or_else(|| match &self.sweep {
            Outcome::Failed(e) => Some(format!("sine sweep: {e}")),
            _ => None,
        })
    }
}

/// One run: the machine with its reference seat in a case, or a run of a candidate.
#[derive(Debug, Clone, Copy)]
enum Job {
    Reference(usize),
    Coupled(usize),
    Prescribed(usize),
    Sweep,
    Spectrum,
}

enum Done {
    Floor(cosim::Result<FloorMotion>),
    Measures(Result<Measures, String>),
    Sweep(Result<Transmissibility, String>),
}

/// Sampling rate of the laboratory tests (the time-domain weightings need 1 kHz).
const LAB_FS: f64 = 1000.0;

/// Where the floor acceleration of a run comes from: a recorded column (coupled), or the motion
/// that was played (alone).
pub(crate) enum FloorOf<'a> {
    Column(&'a str),
    Played(&'a FloorMotion),
}

pub(crate) fn measure_run(sel: &Selection, c: &selection::Candidate, sys: &cosim::system::System, floor: FloorOf) -> Result<Measures, String> {
    let rec = runs::execute(sys).map_err(|e| e.to_string())?;
    let from = sys.output.statistics_from.unwrap_or(sys.experiment.start);
    let t = rec.time();
    let first = t.iter().position(|&x| x >= from).unwrap_or(t.len());
    let col = |n: &str| rec.column(n).ok_or_else(|| format!("{n} was not recorded"));
    let seat = col(&runs::seat_column(sel, c))?;
    let floor = match floor {
        FloorOf::Column(n) => col(n)?,
        FloorOf::Played(m) => m.a.get(..seat.len()).ok_or("the run recorded more rows than the floor motion has")?.to_vec(),
    };
    let travel = match (runs::travel_column(sel, c), c.stroke) {
        (Some(n), Some(s)) => Some((col(&n)?, s)),
        _ => None,
    };
    measures::measure(&seat, &floor, first, travel.as_ref().map(|(x, s)| (&x[first.min(x.len())..], *s)), runs::rate(sys))
}

fn run_job(sel: &Selection, c: &selection::Candidate, job: Job, floors: &[FloorMotion], spectrum: Option<&FloorMotion>) -> Done {
    let name = |what: &str| format!("{} {what}", c.name);
    match job {
        Job::Reference(k) => Done::Floor(reference_floor(sel, &sel.cases[k])),
        Job::Coupled(k) => {
            let case = &sel.cases[k];
            Done::Measures(runs::coupled(sel, case, c).map_err(|e| e.to_string()).and_then(|sys| measure_run(sel, c, &sys, FloorOf::Column(&sel.machine.floor.a))))
        }
        Job::Prescribed(k) => {
            Done::Measures(runs::alone(sel, c, &floors[k], &name(&sel.cases[k].name)).map_err(|e| e.to_string()).and_then(|sys| measure_run(sel, c, &sys, FloorOf::Played(&floors[k]))))
        }
        Job::Spectrum => {
            let floor = spectrum.expect("spectrum jobs only with a spectrum");
            Done::Measures(runs::alone(sel, c, floor, &name("input spectrum")).map_err(|e| e.to_string()).and_then(|sys| measure_run(sel, c, &sys, FloorOf::Played(floor))))
        }
        Job::Sweep => {
            let l = &sel.lab;
            let floor = runs::sweep(l.sweep_amplitude, 0.5, 20.0, l.sweep_duration, LAB_FS);
            let r = runs::alone(sel, c, &floor, &name("sine sweep")).map_err(|e| e.to_string()).and_then(|sys| {
                let rec = runs::execute(&sys).map_err(|e| e.to_string())?;
                let seat = rec.column(&runs::seat_column(sel, c)).ok_or("seat-pan acceleration not recorded")?;
                let played = floor.a.get(..seat.len()).ok_or("the run recorded more rows than the sweep has")?;
                measures::transmissibility(&seat, played, LAB_FS)
            });
            Done::Sweep(r)
        }
    }
}

/// The floor motion of a case with the reference seat (the prescribed mode's input: the same
/// for every candidate, so run once per case).
fn reference_floor(sel: &Selection, case: &selection::Case) -> cosim::Result<FloorMotion> {
    let sys = runs::reference(sel, case)?;
    let rec = runs::execute(&sys).map_err(|e| cosim::Error::Other(format!("case '{}' with the reference seat: {e}", case.name)))?;
    FloorMotion::recorded(sel, &rec, sys.output.statistics_from.unwrap_or(sys.experiment.start))
}

/// Runs `jobs` on all cores, longest first (`cost` estimates each), so that no long run starts
/// last while the other cores idle; the results are in the order of `jobs`.
fn run_longest_first<J: Sync, R: Send>(jobs: &[J], cost: impl Fn(&J) -> u64, run: impl Fn(&J) -> R + Sync) -> Vec<R> {
    let mut order: Vec<usize> = (0..jobs.len()).collect();
    order.sort_by_key(|&j| std::cmp::Reverse(cost(&jobs[j])));
    // par_bridge hands the items out one at a time in this order (par_iter would split the list
    // into halves, one per core).
    let mut done: Vec<(usize, R)> = order.into_iter().par_bridge().map(|j| (j, run(&jobs[j]))).collect();
    done.sort_by_key(|(j, _)| *j);
    done.into_iter().map(|(_, r)| r).collect()
}

/// Runs the candidates with the given indices; the order of the results is theirs. The
/// reference runs (one per case) share the cores with the candidates' coupled runs and sweeps;
/// the prescribed runs, which play the reference floors, follow.
pub fn evaluate(sel: &Selection, candidates: &[usize]) -> cosim::Result<Vec<SeatResult>> {
    if candidates.is_empty() {
        return Ok(Vec::new());
    }
    let spectrum = match &sel.lab.psd {
        Some(p) => Some(report::spectrum_floor(sel, &sel.path(p))?),
        None => None,
    };
    let _loaded = cosim::fmu::keep_loaded();
    // The cost of a run ~ steps x FMUs: a case in the machine, steps x 1 for a seat alone on its
    // recorded floor (a case whose system cannot be built fails at once: 0).
    let case_cost: Vec<(u64, u64)> = sel
        .cases
        .iter()
        .map(|case| runs::reference(sel, case).map_or((0, 0), |s| ((s.steps() * s.instances.len()) as u64, (s.steps() / s.output.every.unwrap_or(1).max(1)) as u64)))
        .collect();
    let lab_cost = |seconds: f64| (seconds * LAB_FS) as u64;
    let cost = |&(_, job): &(usize, Job)| match job {
        Job::Reference(k) | Job::Coupled(k) => case_cost[k].0,
        Job::Prescribed(k) => case_cost[k].1,
        Job::Sweep => lab_cost(sel.lab.sweep_duration),
        Job::Spectrum => lab_cost(sel.lab.psd_duration),
    };
    // A reference run has no candidate: its index is unused.
    let mut first: Vec<(usize, Job)> = (0..sel.cases.len()).map(|k| (0, Job::Reference(k))).collect();
    let mut then: Vec<(usize, Job)> = Vec::new();
    for &i in candidates {
        for k in 0..sel.cases.len() {
            first.push((i, Job::Coupled(k)));
            then.push((i, Job::Prescribed(k)));
        }
        first.push((i, Job::Sweep));
        if spectrum.is_some() {
            first.push((i, Job::Spectrum));
        }
    }
    let mut done = run_longest_first(&first, cost, |&(i, job)| run_job(sel, &sel.candidates[i], job, &[], spectrum.as_ref()));
    let floors = done
        .drain(..sel.cases.len())
        .map(|d| match d {
            Done::Floor(f) => f,
            _ => unreachable!("the reference runs come first"),
        })
        .collect::<cosim::Result<Vec<_>>>()?;
    let prescribed = run_longest_first(&then, cost, |&(i, job)| run_job(sel, &sel.candidates[i], job, &floors, None));
    let mut done = first[sel.cases.len()..].iter().zip(done).chain(then.iter().zip(prescribed)).collect::<Vec<_>>();
    done.sort_by_key(|((i, _), _)| candidates.iter().position(|c| c == i));
    let mut done = done.into_iter();
    let mut out = Vec::new();
    for &i in candidates {
        let c = &sel.candidates[i];
        let mut cases = Vec::new();
        let (mut sweep, mut spec) = (Outcome::Failed("not run".into()), None);
        let per = 2 * sel.cases.len() + 1 + usize::from(spectrum.is_some());
        let mut coupled = vec![None; sel.cases.len()];
        let mut prescribed = vec![None; sel.cases.len()];
        for ((_, job), d) in done.by_ref().take(per) {
            match (job, d) {
                (Job::Coupled(k), Done::Measures(m)) => coupled[*k] = Some(m),
                (Job::Prescribed(k), Done::Measures(m)) => prescribed[*k] = Some(m),
                (Job::Spectrum, Done::Measures(m)) => spec = Some(Outcome::from(m)),
                (Job::Sweep, Done::Sweep(t)) => sweep = Outcome::from(t),
                _ => unreachable!("a job's result matches its kind"),
            }
        }
        for (k, case) in sel.cases.iter().enumerate() {
            let take = |m: &mut Option<Result<Measures, String>>| Outcome::from(m.take().unwrap_or_else(|| Err("not run".into())));
            cases.push(CaseResult { case: case.name.clone(), coupled: take(&mut coupled[k]), prescribed: take(&mut prescribed[k]) });
        }
        let daily_of = |pick: fn(&CaseResult) -> &Outcome<Measures>| -> Outcome<Daily> {
            let parts: Option<Vec<(&Measures, f64)>> = cases.iter().zip(&sel.cases).map(|(r, case)| pick(r).ok().map(|m| (m, case.hours))).collect();
            match parts {
                Some(p) => Outcome::from(measures::daily(&p)),
                None => Outcome::Failed("a case failed".into()),
            }
        };
        let daily = daily_of(|r| &r.coupled);
        let daily_prescribed = daily_of(|r| &r.prescribed);
        out.push(SeatResult { name: c.name.clone(), operator_mass: c.operator_mass, cases, daily, daily_prescribed, sweep, spectrum: spec });
    }
    Ok(out)
}

/// What `harness seats` was asked to do.
pub struct Options {
    pub out: std::path::PathBuf,
    pub shard: Option<cosim::shard::Shard>,
    pub merge: Vec<std::path::PathBuf>,
}

/// `harness seats`: runs (or merges) and writes the reports; returns what to print.
pub fn run(selection: &std::path::Path, opts: &Options) -> cosim::Result<String> {
    let sel = Selection::load(selection)?;
    std::fs::create_dir_all(&opts.out).map_err(|e| cosim::Error::Io { path: opts.out.clone(), source: e })?;
    if !opts.merge.is_empty() {
        let files = opts.merge.iter().map(|p| cosim::shard::ShardFile::<SeatResult>::read(p)).collect::<Result<Vec<_>, _>>().map_err(cosim::Error::Other)?;
        let fp = fingerprint(&sel);
        if let Some((p, _)) = opts.merge.iter().zip(&files).find(|(_, f)| f.fingerprint != fp || f.total != sel.candidates.len()) {
            return Err(cosim::Error::Other(format!(
                "{}: a shard of another selection than {} (its machine, cases, candidates or laboratory tests differ): run its shard again with this selection",
                p.display(),
                selection.display()
            )));
        }
        let results = cosim::shard::merge(files).map_err(cosim::Error::Other)?;
        return report::write(&sel, &results, &opts.out, false);
    }
    let shard = opts.shard.unwrap_or(cosim::shard::Shard::ALL);
    let mine = shard.jobs(sel.candidates.len());
    let results = evaluate(&sel, &mine)?;
    if opts.shard.is_some() {
        report::plots(&sel, &results, &opts.out)?;
        let file = opts.out.join(format!("seats-shard-{}-of-{}.toml", shard.k, shard.n));
        let entries = mine.iter().zip(results).map(|(&job, result)| cosim::shard::Entry { job, result }).collect();
        let sf = cosim::shard::ShardFile { study: "seat selection".into(), shard, total: sel.candidates.len(), fingerprint: fingerprint(&sel), results: entries };
        sf.write(&file).map_err(cosim::Error::Other)?;
        return Ok(format!("shard {}/{}: {} candidate(s), results in {}\n", shard.k, shard.n, sf.results.len(), file.display()));
    }
    let mut printed = report::write(&sel, &results, &opts.out, true)?;
    if let Some(d) = &sel.design {
        let points = design::chart(&sel, d)?;
        design::write(&sel, d, &points, &opts.out)?;
        if let Some(b) = design::best(&points) {
            printed += &format!("design chart: best without end-stop impacts f_ns = {} Hz, zeta_s = {}, half travel {} m (design.md)\n", b.f_ns, b.zeta_s, b.half_travel);
        }
    }
    Ok(printed)
}

/// Everything that goes into a candidate's results (machine, cases with their hours, candidates,
/// laboratory tests), in order: shards of one selection share it, a changed value changes it.
fn fingerprint(sel: &Selection) -> String {
    let parts: Vec<String> = std::iter::once(format!("{:?} {:?}", sel.machine, sel.lab))
        .chain(sel.cases.iter().map(|c| format!("{c:?}")))
        .chain(sel.candidates.iter().map(|c| format!("{c:?}")))
        .collect();
    cosim::shard::fingerprint(parts.iter().map(String::as_str))
}
