//! Joint calibration: the unknowns of `fmu_ride::calibration` (damping, cushion, longitudinal
//! ratios, cab and engine geometry, sensor positions, excitation levels and track slope) fitted
//! within physical bounds to the thesis's nine published model tables together (4-2, 4-3, 4-4,
//! 4-5, 5-1, 5-2, 5-3, 5-5, 5-6) and Table 5-4 (the only one that isolates the cushion damping),
//! on top of fmu-ride's
//! frequency identification. The result is written to
//! `fmu-ride/data/calibration.toml`, which makes it the adopted parameter set of the FMUs and
//! of every table.
//!
//! Objective: sum over the nine tables of the squared rms of ln(ours/thesis), plus the squared
//! excess of every cell over its tolerance, plus the modes' excess over issue 3's 3% band.
//! Searched in the unit cube of the bounds, in two stages ([`joint_runs`]): the shared fit (one
//! value for both machines) by Nelder-Mead from the identified point and seeded random starts
//! and one differential-evolution (global) start polished by Nelder-Mead, then every unknown
//! free by Nelder-Mead from its two best points; all seeded, so the fit is reproducible.

use super::linear::GRID_DIVISOR;
use super::tables::{self, Inputs, Table};
use fmu_ride::calibration::{Alone, Calibration, UNKNOWNS, at_bound};
use fmu_ride::params::Machine;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Issue 3's acceptance band for a natural frequency: the calibration may not trade a mode
/// beyond it for a better rms. The penalty starts half a percent inside it, so that the optimum,
/// which always leans on a penalty, still lands inside.
pub const MODE_BAND: f64 = 0.03;
const MODE_PENALTY_FROM: f64 = 0.025;
/// Weight of a mode's excess over [`MODE_PENALTY_FROM`] (against the tables' unit weight).
const MODE_WEIGHT: f64 = 1000.0;

/// The identified point in the unknowns' coordinates (clamped to the bounds): sensors at the
/// c.g., levels nominal, mount damping the identification's assumption; a shared unknown takes
/// the 6cyl machine's value. NaN for an unknown this does not know (a test keeps it complete).
pub fn identified_point(base: &Inputs) -> Vec<f64> {
    let l = fmu_ride::calibration::SensorLayout::default();
    UNKNOWNS
        .iter()
        .map(|u| {
            let (name, machine) = fmu_ride::calibration::split_machine(u.name);
            let (p, s) = base.machine(machine.unwrap_or(Machine::SixCyl));
            let v = match name {
                "zeta_cab" | "zeta_eng" => fmu_ride::identify::ZETA_RUBBER,
                "f_h" => (s.k_h / s.m_h).sqrt() / (2.0 * std::f64::consts::PI),
                "zeta_h" => s.c_h / (2.0 * (s.k_h * s.m_h).sqrt()),
                "kx_d" => p.k_d_x / p.k_d_z,
                "kx_t" => p.k_t_x / p.k_t_z,
                "kx_e" => p.k_ef_x / p.k_ef_z,
                "kx_c" => p.k_cf_x / p.k_cf_z,
                "l_ef" => p.l_ef,
                "l_er" => p.l_er,
                "h_em" => p.h_em,
                "hm_e" => p.h_e - p.h_em,
                "l_cf" => p.l_cf,
                "l_cr" => p.l_cr,
                "h_cm" => p.h_cm,
                "hm_c" => p.h_c - p.h_cm,
                "body_x" => l.body.0,
                "body_z" => l.body.1,
                "platform_x" => l.platform.0,
                "pad_height" => l.pad_height,
                "zeta_x" | "road" | "track" => 1.0,
                "track_n2" => base.excitation.track_n2,
                _ => f64::NAN,
            };
            v.clamp(u.lo, u.hi)
        })
        .collect()
}

/// The tables the calibration fits, in its objective's order: the nine of the target, and
/// Table 5-4, the only one that isolates the cushion (the seat rows on the same floor).
pub const FITTED_IDS: [&str; 10] = ["4-2", "4-3", "4-4", "4-5", "5-1", "5-2", "5-3", "5-5", "5-6", "5-4"];

/// The tables of [`FITTED_IDS`].
pub fn target_tables(inp: &Inputs) -> Result<Vec<Table>, String> {
    FITTED_IDS.iter().map(|id| single_table(inp, id)).collect()
}

/// The fitted table `id` alone.
pub fn single_table(inp: &Inputs, id: &str) -> Result<Table, String> {
    match id {
        "4-2" => tables::modes(inp, Machine::FourCyl),
        "4-3" => tables::modes(inp, Machine::SixCyl),
        "4-4" => tables::transit(inp, Machine::FourCyl),
        "4-5" => tables::transit(inp, Machine::SixCyl),
        "5-1" => tables::operating(inp, false),
        _ => tables::sensitivity_tables(inp, true, Some(id))?.into_iter().next().ok_or_else(|| format!("no model table {id}")),
    }
}

/// The nine model tables of the target.
pub const TARGET_IDS: [&str; 9] = ["4-2", "4-3", "4-4", "4-5", "5-1", "5-2", "5-3", "5-5", "5-6"];

/// Sum over the tables of the squared rms ln(ours/thesis), plus the squared excess of every
/// cell over its tolerance, plus (weighted) every mode's excess over [`MODE_PENALTY_FROM`].
pub fn objective_of(tables: &[Table]) -> f64 {
    let mut j = 0.0;
    for t in tables {
        add_terms(&mut j, t);
    }
    j
}

/// Adds table `t`'s terms of the objective to `j` (each is non-negative).
fn add_terms(j: &mut f64, t: &Table) {
    *j += t.rms_log().map_or(0.0, |r| r * r);
    for r in &t.rows {
        if let Some(o) = r.ours.filter(|o| *o > 0.0) {
            let excess = ((o / r.thesis).ln().abs() - (1.0 + r.axis.tolerance()).ln()).max(0.0);
            *j += excess * excess;
        }
    }
    *j += mode_penalty(t, &|_| MODE_PENALTY_FROM);
}

/// The weighted squared excess of every natural frequency in `t` (none in a table of rms cells)
/// over its allowed deviation `from(row)`. Every mode, z_h included: Table 5-4 has its own
/// (softer) cushion, so the vehicle cushion answers to the z_h mode like any other.
fn mode_penalty(t: &Table, from: &dyn Fn(usize) -> f64) -> f64 {
    if !t.rows.iter().all(|r| r.unit == "Hz") {
        return 0.0;
    }
    t.rows
        .iter()
        .enumerate()
        .filter_map(|(i, r)| r.ours.filter(|o| *o > 0.0).map(|o| ((o / r.thesis).ln().abs() - (1.0 + from(i)).ln()).max(0.0)))
        .map(|e| MODE_WEIGHT * e * e)
        .sum()
}

/// |f/f_thesis - 1| of every mode of Tables 4-2/4-3 at `inp`, in row order.
fn mode_deviations(inp: &Inputs) -> Result<Vec<Vec<f64>>, String> {
    MODE_IDS.iter().map(|id| Ok(single_table(inp, id)?.rows.iter().map(|r| r.ours.map_or(0.0, |o| (o / r.thesis - 1.0).abs())).collect())).collect()
}

/// The objective at `inp` ([`objective_of`] its [`target_tables`], the same sum in the same
/// order), or, as soon as the tables computed so far add up to more than `cutoff`, that partial
/// sum: the remaining terms are non-negative, so the objective is above the cutoff too.
pub fn objective_below(inp: &Inputs, cutoff: f64) -> f64 {
    let mut j = 0.0;
    for id in FITTED_IDS {
        match single_table(inp, id) {
            Ok(t) => add_terms(&mut j, &t),
            Err(_) => return f64::INFINITY,
        }
        if j > cutoff {
            break;
        }
    }
    j
}

/// The unit-cube point `u` in the unknowns' coordinates.
pub fn to_x(u: &[f64]) -> Vec<f64> {
    u.iter().zip(&UNKNOWNS).map(|(u, k)| k.lo + u.clamp(0.0, 1.0) * (k.hi - k.lo)).collect()
}

fn objective(base: &Inputs, u: &[f64], cutoff: f64) -> f64 {
    EVALUATIONS.fetch_add(1, Ordering::Relaxed);
    objective_below(&base.calibrated(&to_x(u)), cutoff)
}

/// Members of the differential evolution (3 per unknown).
const DE_POPULATION: usize = 3 * UNKNOWNS.len();
/// A table's search alone gets this many times the joint start's budget: it is the evidence
/// that a table cannot reach the target, so it must search harder than the fit.
const ALONE_DE_FACTOR: usize = 2;

/// Nelder-Mead on the unit cube (points clamped), `evals` objective evaluations at most.
pub fn nelder_mead(f: &dyn Fn(&[f64]) -> f64, start: &[f64], step: f64, evals: usize) -> (Vec<f64>, f64, usize) {
    nelder_mead_below(&|u, _| f(u), start, step, evals)
}

/// [`nelder_mead`] of an `f(u, cutoff)` that may return any value above `cutoff` instead of
/// its own (it then need not finish computing it): a point above the cutoff is rejected
/// whatever its value, so the search takes the same steps to the same result.
pub fn nelder_mead_below(f: &dyn Fn(&[f64], f64) -> f64, start: &[f64], step: f64, evals: usize) -> (Vec<f64>, f64, usize) {
    let n = start.len();
    let clamp = |v: Vec<f64>| v.into_iter().map(|x| x.clamp(0.0, 1.0)).collect::<Vec<f64>>();
    let mut pts: Vec<Vec<f64>> = vec![clamp(start.to_vec())];
    for i in 0..n {
        let mut p = start.to_vec();
        p[i] = if p[i] + step <= 1.0 { p[i] + step } else { p[i] - step };
        pts.push(clamp(p));
    }
    let exact = f64::INFINITY;
    let mut vals: Vec<f64> = pts.iter().map(|p| f(p, exact)).collect();
    let mut used = n + 1;
    while used < evals {
        let mut idx: Vec<usize> = (0..=n).collect();
        idx.sort_by(|a, b| vals[*a].total_cmp(&vals[*b]));
        pts = idx.iter().map(|i| pts[*i].clone()).collect();
        vals = idx.iter().map(|i| vals[*i]).collect();
        if (vals[n] - vals[0]).abs() < 1e-9 * (1.0 + vals[0].abs()) {
            break;
        }
        let c: Vec<f64> = (0..n).map(|j| pts[..n].iter().map(|p| p[j]).sum::<f64>() / n as f64).collect();
        let along = |t: f64| clamp((0..n).map(|j| c[j] + t * (pts[n][j] - c[j])).collect());
        let r = along(-1.0);
        // Above the worst vertex, the reflection's value decides nothing (it is contracted).
        let fr = f(&r, vals[n]);
        used += 1;
        if fr < vals[0] {
            let e = along(-2.0);
            let fe = f(&e, fr);
            used += 1;
            if fe < fr { (pts[n], vals[n]) = (e, fe) } else { (pts[n], vals[n]) = (r, fr) }
        } else if fr < vals[n - 1] {
            (pts[n], vals[n]) = (r, fr);
        } else {
            let k = if fr < vals[n] { along(-0.5) } else { along(0.5) };
            let fk = f(&k, vals[n].min(fr));
            used += 1;
            if fk < vals[n].min(fr) {
                (pts[n], vals[n]) = (k, fk);
            } else {
                for i in 1..=n {
                    pts[i] = clamp((0..n).map(|j| pts[0][j] + 0.5 * (pts[i][j] - pts[0][j])).collect());
                    vals[i] = f(&pts[i], exact);
                    used += 1;
                }
            }
        }
    }
    let best = (0..=n).min_by(|a, b| vals[*a].total_cmp(&vals[*b])).unwrap_or(0);
    (pts[best].clone(), vals[best], used)
}

/// A small deterministic generator for the starts (xorshift64*), so a seed reproduces the fit.
fn uniform(state: &mut u64) -> f64 {
    *state ^= *state >> 12;
    *state ^= *state << 25;
    *state ^= *state >> 27;
    (state.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 11) as f64 / (1u64 << 53) as f64
}

/// Differential evolution (DE/rand/1/bin, F = 0.6, CR = 0.9) on the unit cube: a global search,
/// `pop` members from `seeds` (kept as given) and seeded uniform points, until `evals`
/// evaluations. Each generation's trials are drawn before any is evaluated and evaluated in
/// parallel, so the result does not depend on the number of threads.
pub fn differential_evolution(f: &(dyn Fn(&[f64]) -> f64 + Sync), n: usize, pop: usize, seeds: &[Vec<f64>], evals: usize, seed: u64) -> (Vec<f64>, f64, usize) {
    differential_evolution_below(&|u, _| f(u), n, pop, seeds, evals, seed)
}

/// [`differential_evolution`] of an `f(u, cutoff)` as [`nelder_mead_below`]'s: a trial above
/// its member's value is rejected whatever its own.
pub fn differential_evolution_below(f: &(dyn Fn(&[f64], f64) -> f64 + Sync), n: usize, pop: usize, seeds: &[Vec<f64>], evals: usize, seed: u64) -> (Vec<f64>, f64, usize) {
    let mut st = seed.max(1);
    let pop = pop.max(4);
    let mut xs: Vec<Vec<f64>> = seeds.iter().take(pop).cloned().collect();
    while xs.len() < pop {
        xs.push((0..n).map(|_| uniform(&mut st)).collect());
    }
    let mut fs: Vec<f64> = xs.par_iter().map(|x| f(x, f64::INFINITY)).collect();
    let mut used = pop;
    while used + pop <= evals {
        let trials: Vec<Vec<f64>> = (0..pop)
            .map(|i| {
                let mut pick = |not: &[usize]| loop {
                    let k = (uniform(&mut st) * pop as f64) as usize % pop;
                    if !not.contains(&k) {
                        break k;
                    }
                };
                let a = pick(&[i]);
                let b = pick(&[i, a]);
                let c = pick(&[i, a, b]);
                let forced = (uniform(&mut st) * n as f64) as usize % n;
                (0..n)
                    .map(|j| {
                        if j == forced || uniform(&mut st) < 0.9 {
                            // Reflect a mutant that leaves the cube back inside it.
                            let v = xs[a][j] + 0.6 * (xs[b][j] - xs[c][j]);
                            if v < 0.0 { -v.max(-1.0) } else if v > 1.0 { 2.0 - v.min(2.0) } else { v }
                        } else {
                            xs[i][j]
                        }
                    })
                    .collect()
            })
            .collect();
        let ft: Vec<f64> = trials.par_iter().zip(&fs).map(|(x, cutoff)| f(x, *cutoff)).collect();
        used += pop;
        for (i, (t, v)) in trials.into_iter().zip(ft).enumerate() {
            if v <= fs[i] {
                (xs[i], fs[i]) = (t, v);
            }
        }
    }
    let best = (0..pop).min_by(|a, b| fs[*a].total_cmp(&fs[*b])).unwrap_or(0);
    (xs[best].clone(), fs[best], used)
}

/// A fitted calibration and how it scores.
pub struct Fit {
    pub calibration: Calibration,
    /// The fitted tables with the calibration and with the frequency identification alone.
    pub tables: Vec<Table>,
    pub identified_tables: Vec<Table>,
    /// Their objectives.
    pub objective: f64,
    pub identified_objective: f64,
    pub inputs: Inputs,
}

/// Scores a calibration on the identified `base`.
pub fn score(base: &Inputs, calibration: Calibration) -> Result<Fit, String> {
    let inputs = base.calibrated(&calibration.x);
    let (tables, identified_tables) = (target_tables(&inputs)?, target_tables(base)?);
    Ok(Fit { objective: objective_of(&tables), identified_objective: objective_of(&identified_tables), tables, identified_tables, inputs, calibration })
}

/// Objective evaluations so far (joint and alone), for `harness bench`.
pub static EVALUATIONS: AtomicUsize = AtomicUsize::new(0);

/// One search of the joint fit: where it started, the objective it reached and its cost.
pub struct Run {
    pub start: String,
    pub u: Vec<f64>,
    pub objective: f64,
    pub evaluations: usize,
    /// The best objective after every [`TRACE_EVERY`] evaluations (how fast it converged).
    pub trace: Vec<f64>,
}

pub const TRACE_EVERY: usize = 500;

/// `f`, recording every value it returns.
struct Traced<'a> {
    f: &'a (dyn Fn(&[f64], f64) -> f64 + Sync),
    values: std::sync::Mutex<Vec<f64>>,
}

impl Traced<'_> {
    fn eval(&self, u: &[f64], cutoff: f64) -> f64 {
        let j = (self.f)(u, cutoff);
        self.values.lock().expect("trace lock").push(j);
        j
    }
    fn trace(self) -> Vec<f64> {
        let v = self.values.into_inner().expect("trace lock");
        let mut best = f64::INFINITY;
        v.chunks(TRACE_EVERY).map(|c| {
            best = c.iter().copied().fold(best, f64::min);
            best
        }).collect()
    }
}

/// Unknowns the first stage of the joint fit holds at the identification: the engine's mount
/// geometry, which identify-ride fitted to each machine's frequencies.
const HELD_IN_STAGE_1: [&str; 4] = ["l_ef", "l_er", "hm_e", "h_em"];
/// Per-machine unknowns the first stage keeps per machine: each machine drove its own track.
const PER_MACHINE_IN_STAGE_1: [&str; 1] = ["track"];

/// The first stage's coordinates: for every unknown, the index of the stage-1 coordinate it
/// takes (a pair of machine values tied to one), or None where it is held at the identification.
fn stage_1_coordinates() -> Vec<Option<usize>> {
    let mut names: Vec<String> = Vec::new();
    UNKNOWNS
        .iter()
        .map(|u| {
            let (base, machine) = fmu_ride::calibration::split_machine(u.name);
            if machine.is_some() && HELD_IN_STAGE_1.contains(&base) {
                return None;
            }
            let key = if machine.is_some() && !PER_MACHINE_IN_STAGE_1.contains(&base) { base } else { u.name };
            Some(names.iter().position(|n| n == key).unwrap_or_else(|| {
                names.push(key.to_string());
                names.len() - 1
            }))
        })
        .collect()
}

/// The joint fit's searches on the identified `base`, on the coarse grid, in two stages.
/// 1. The shared fit: the per-machine unknowns tied to one value for both machines (but the
///    track levels) and the engine geometry held at the identification; `starts` local searches,
///    the identified point first, and the global one.
/// 2. Every unknown free: the local search from the two best points of stage 1 (in parallel,
///    half a local start's budget each). Stage 2 can only
///    improve on stage 1, so a machine's own value is used only where it fits better.
pub fn joint_runs(base: &Inputs, starts: usize, evals: usize, seed: u64) -> Vec<Run> {
    let full0: Vec<f64> = identified_point(base).iter().zip(&UNKNOWNS).map(|(v, k)| (v - k.lo) / (k.hi - k.lo)).collect();
    let coords = stage_1_coordinates();
    let n1 = coords.iter().flatten().max().map_or(0, |m| m + 1);
    // A tied coordinate starts at its last member's identified value (the 6cyl machine's).
    let mut u0 = vec![0.0; n1];
    for (c, v) in coords.iter().zip(&full0) {
        if let Some(c) = c {
            u0[*c] = *v;
        }
    }
    let untie = |v: &[f64]| -> Vec<f64> { coords.iter().zip(&full0).map(|(c, x0)| c.map_or(*x0, |c| v[c])).collect() };
    let mut st = seed.max(1);
    let mut inits = vec![u0.clone()];
    for _ in 1..starts {
        inits.push((0..n1).map(|_| uniform(&mut st)).collect());
    }
    let previous = GRID_DIVISOR.swap(8, Ordering::Relaxed);
    let f = |v: &[f64], cutoff: f64| objective(base, &untie(v), cutoff);
    // The global start (differential evolution over the whole cube with the identified point
    // among its members, polished by the local search) runs first, beside the local ones.
    let global = || {
        let t = Traced { f: &f, values: Default::default() };
        let (ug, _, eg) = differential_evolution_below(&|v, c| t.eval(v, c), n1, 3 * n1, std::slice::from_ref(&u0), evals, seed ^ 0xDE);
        let (ug, jg, ep) = nelder_mead_below(&|v, c| t.eval(v, c), &ug, 0.05, evals / 2);
        Run { start: "differential evolution".into(), u: ug, objective: jg, evaluations: eg + ep, trace: t.trace() }
    };
    let local = |i: usize, u: &[f64]| {
        // A restart from the best point found tightens the simplex after the first descent.
        let t = Traced { f: &f, values: Default::default() };
        let (u1, _, e1) = nelder_mead_below(&|v, c| t.eval(v, c), u, 0.2, evals / 2);
        let (u2, j2, e2) = nelder_mead_below(&|v, c| t.eval(v, c), &u1, 0.05, evals / 2);
        Run { start: if i == 0 { "identified point".into() } else { format!("random start {i}") }, u: u2, objective: j2, evaluations: e1 + e2, trace: t.trace() }
    };
    let mut runs: Vec<Run> = (0..=inits.len()).into_par_iter().map(|k| if k == 0 { global() } else { local(k - 1, &inits[k - 1]) }).collect();
    // The local starts first, as reported.
    runs.rotate_left(1);
    for r in &mut runs {
        r.u = untie(&r.u);
    }
    let mut order: Vec<usize> = (0..runs.len()).collect();
    order.sort_by(|a, b| runs[*a].objective.total_cmp(&runs[*b].objective));
    let full = |v: &[f64], cutoff: f64| objective(base, v, cutoff);
    let polished: Vec<Run> = order
        .iter()
        .take(2)
        .collect::<Vec<_>>()
        .into_par_iter()
        .map(|&k| {
            let t = Traced { f: &full, values: Default::default() };
            // Half a local start's budget: the first half brings 96% of its gain (measured: 5.7775
            // -> 5.5596 after 3000 evaluations, 5.5514 after 6000), and the joint fit stays under
            // 5 minutes on 2 cores.
            let (u, j, e) = nelder_mead_below(&|v, c| t.eval(v, c), &runs[k].u, 0.05, evals / 2);
            Run { start: format!("every unknown free, from {}", runs[k].start), u, objective: j, evaluations: e, trace: t.trace() }
        })
        .collect();
    runs.extend(polished);
    GRID_DIVISOR.store(previous, Ordering::Relaxed);
    runs
}

/// The best of the joint fit's runs.
pub fn best_run(runs: &[Run]) -> Result<&Run, String> {
    runs.iter().min_by(|a, b| a.objective.total_cmp(&b.objective)).ok_or_else(|| "no calibration start".into())
}

/// The modal tables, whose frequencies the joint fit holds in their band.
const MODE_IDS: [&str; 2] = ["4-2", "4-3"];

/// Table `id`'s squared rms at `u`, plus, with `held` (per mode table and row, the deviation
/// each natural frequency is allowed), the joint objective's penalty on every mode beyond it.
/// The penalty starts at the allowance, not inside it as in the joint fit, so that every point
/// that keeps the modes costs nothing and the search's minimum bounds the table's rms over them.
fn alone_objective(base: &Inputs, u: &[f64], id: &str, held: Option<&[Vec<f64>]>) -> f64 {
    EVALUATIONS.fetch_add(1, Ordering::Relaxed);
    let inp = base.calibrated(&to_x(u));
    let Some(rms) = single_table(&inp, id).ok().and_then(|t| t.rms_log()) else { return f64::INFINITY };
    let mut j = rms * rms;
    for (m, allowed) in MODE_IDS.iter().zip(held.into_iter().flatten()) {
        match single_table(&inp, m) {
            Ok(t) => j += mode_penalty(&t, &|i| allowed[i]),
            Err(_) => return f64::INFINITY,
        }
    }
    j
}

/// Each table's lowest rms alone, two relaxations of the joint problem searched globally
/// (differential evolution with the joint optimum `best` among its members, then the local
/// search from its best): the other tables and the cell tolerances ignored, and either the modes
/// ignored too (only the bounds kept) or, for the rms tables, the modes held: each within issue
/// 3's band, or within its deviation at `best` where that is wider (the 4cyl engine's, which no
/// parameter set places), so `best` itself keeps them. A table whose lowest rms alone is above
/// a target cannot meet it jointly, as far as this search finds; with the modes held, not
/// without moving a natural frequency beyond what the joint fit allows it.
pub fn alone_searches(base: &Inputs, best: &[f64], evals: usize, seed: u64) -> Result<Vec<Alone>, String> {
    let allowed: Vec<Vec<f64>> = mode_deviations(&base.calibrated(&to_x(best)))?.into_iter().map(|t| t.into_iter().map(|d| d.max(MODE_BAND)).collect()).collect();
    let previous = GRID_DIVISOR.swap(8, Ordering::Relaxed);
    let searches: Vec<(&str, bool)> = TARGET_IDS.iter().map(|id| (*id, false)).chain(TARGET_IDS.iter().filter(|id| !MODE_IDS.contains(id)).map(|id| (*id, true))).collect();
    let alone = searches
        .par_iter()
        .map(|&(id, modes_held)| {
            let f = |v: &[f64]| alone_objective(base, v, id, modes_held.then_some(allowed.as_slice()));
            let (u1, _, _) = differential_evolution(&f, UNKNOWNS.len(), DE_POPULATION, &[best.to_vec()], ALONE_DE_FACTOR * evals, seed ^ 0xA1);
            let (u2, j2, _) = nelder_mead(&f, &u1, 0.05, evals / 2);
            Alone { table: id.to_string(), rms: j2.sqrt(), x: to_x(&u2), modes_held }
        })
        .collect::<Vec<_>>();
    GRID_DIVISOR.store(previous, Ordering::Relaxed);
    // Reported at full resolution, as the joint fit's tables are.
    alone.into_iter().map(|a| Ok(Alone { rms: single_table(&base.calibrated(&a.x), &a.table)?.rms_log().unwrap_or(f64::INFINITY), ..a })).collect()
}

/// Fits the unknowns on the identified `base`; `starts` includes the identified point.
pub fn calibrate(base: &Inputs, starts: usize, evals: usize, seed: u64, command: &str) -> Result<Fit, String> {
    let runs = joint_runs(base, starts, evals, seed);
    let best = best_run(&runs)?;
    let alone = alone_searches(base, &best.u, evals, seed)?;
    let calibration = Calibration { command: command.into(), seed, starts, evaluations: runs.iter().map(|r| r.evaluations).sum(), x: to_x(&best.u), alone };
    score(base, calibration)
}

/// The unknowns table: identified point, calibrated value, bounds, reason.
pub fn markdown(c: &Calibration, identified: &[f64]) -> String {
    let mut s = String::from("| unknown | frequency identification | calibrated | bounds | at a bound | why these bounds |\n|---|---|---|---|---|---|\n");
    for ((u, x), x0) in UNKNOWNS.iter().zip(&c.x).zip(identified) {
        let _ = writeln!(s, "| {} | {x0:.4} | {x:.4} | [{}, {}] | {} | {} |", u.name, u.lo, u.hi, if at_bound(u, *x) { "**yes**: the tables pull it to the physical limit" } else { "no" }, u.why);
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Two basins in 6 dimensions: a local minimum of 0.05 at 0.8 in every coordinate, where a
    /// seed member starts, and the global minimum 0 at 0.2. The global search must leave the seed's
    /// basin for the other, the same on any number of threads.
    #[test]
    fn differential_evolution_finds_the_global_basin_reproducibly() {
        let d = |u: &[f64], c: f64| u.iter().map(|x| (x - c).powi(2)).sum::<f64>();
        let f = |u: &[f64]| d(u, 0.2).min(0.05 + d(u, 0.8));
        let (u, v, used) = differential_evolution(&f, 6, 36, &[vec![0.8; 6]], 36 * 200, 7);
        assert!(v < 1e-8, "minimum {v} at {u:?}");
        assert!(u.iter().all(|x| (x - 0.2).abs() < 1e-4), "{u:?}");
        assert!(used <= 36 * 200);
        let one = rayon::ThreadPoolBuilder::new().num_threads(1).build().unwrap();
        let (u1, v1, _) = one.install(|| differential_evolution(&f, 6, 36, &[vec![0.8; 6]], 36 * 200, 7));
        assert_eq!((u1, v1), (u, v));
        // A seed member is kept: a budget of one generation returns the better of it and the rest.
        let g = |u: &[f64]| u.iter().map(|x| (x - 0.9).powi(2)).sum::<f64>();
        assert_eq!(differential_evolution(&g, 6, 36, &[vec![0.9; 6]], 36, 7).1, 0.0);
    }

    /// Stage 1 is the shared fit of the earlier calibrations: 21 coordinates, each machine pair
    /// tied but the track levels, the engine geometry held at the identification.
    #[test]
    fn the_first_stage_is_the_shared_fit() {
        let c = stage_1_coordinates();
        let at = |n: &str| c[UNKNOWNS.iter().position(|u| u.name == n).unwrap()];
        assert_eq!(c.iter().filter(|c| c.is_none()).count(), 8);
        assert_eq!(c.iter().flatten().max().map(|m| m + 1), Some(21));
        assert_eq!(at("kx_e4"), at("kx_e6"));
        assert_ne!(at("track4"), at("track6"));
        assert_ne!(at("kx_e4"), at("kx_c"));
        assert!(at("l_ef4").is_none() && at("h_em6").is_none());
    }

    fn committed_inputs() -> Inputs {
        Inputs::identified(crate::thesis::Thesis::embedded().unwrap()).unwrap().calibrated(&Calibration::committed().unwrap().x)
    }

    /// Every cell's label and value, bit for bit.
    fn cells(t: &Table) -> Vec<(String, Option<u64>)> {
        t.rows.iter().map(|r| (r.label.clone(), r.ours.map(f64::to_bits))).collect()
    }

    /// Held by the tests that read or set the grid and FRF switches (process-wide).
    static GRID_STATE: std::sync::Mutex<()> = std::sync::Mutex::new(());

    /// A search told that values above a cutoff decide nothing takes the same steps: Nelder-Mead
    /// and differential evolution of an `f` that answers "far above" for every point above the
    /// cutoff return the plain searches' result bit for bit.
    #[test]
    fn searches_with_a_cutoff_are_the_plain_searches() {
        let f = |u: &[f64]| u.iter().enumerate().map(|(i, x)| (i + 1) as f64 * (x - 0.3).powi(2)).sum::<f64>() + (7.0 * u[0]).sin().powi(2);
        let below = |u: &[f64], cutoff: f64| if f(u) > cutoff { 1e3 + cutoff } else { f(u) };
        let start = [0.9, 0.1, 0.7, 0.5, 0.2];
        let plain = nelder_mead(&f, &start, 0.2, 600);
        assert_eq!(nelder_mead_below(&below, &start, 0.2, 600), plain);
        assert!(plain.1 < 0.5 * f(&start), "{plain:?}");
        let plain = differential_evolution(&f, 5, 20, &[start.to_vec()], 2000, 3);
        assert_eq!(differential_evolution_below(&below, 5, 20, &[start.to_vec()], 2000, 3), plain);
    }

    /// At the committed point the objective with a cutoff is, without one, the report's
    /// objective of the target tables bit for bit, and with one below it a value above the
    /// cutoff (a partial sum, so not above the objective).
    #[test]
    fn the_objective_below_a_cutoff_is_the_objective_or_above_the_cutoff() {
        let _grid = GRID_STATE.lock().unwrap_or_else(|e| e.into_inner());
        let inp = committed_inputs();
        let j = objective_of(&target_tables(&inp).unwrap());
        assert_eq!(objective_below(&inp, f64::INFINITY).to_bits(), j.to_bits());
        assert_eq!(objective_below(&inp, j).to_bits(), j.to_bits());
        for cutoff in [0.0, 0.1 * j, 0.9 * j] {
            let partial = objective_below(&inp, cutoff);
            assert!(partial > cutoff && partial <= j, "cutoff {cutoff}: {partial} (objective {j})");
        }
    }

    /// The calibration computes each sensitivity table alone and Table 5-4 without its
    /// cross-check note: every cell is the report's, bit for bit.
    #[test]
    fn the_fitted_tables_are_the_report_s() {
        let _grid = GRID_STATE.lock().unwrap_or_else(|e| e.into_inner());
        let inp = committed_inputs();
        let report = tables::sensitivity(&inp).unwrap();
        for id in ["5-2", "5-3", "5-4", "5-5", "5-6"] {
            let t = report.iter().find(|t| t.id == id).unwrap();
            assert_eq!(cells(&single_table(&inp, id).unwrap()), cells(t), "{id}");
        }
        assert!(report.iter().find(|t| t.id == "5-4").unwrap().notes.iter().any(|n| n.starts_with("Cross-check")));
    }

    /// Tables 5-2, 5-3, 5-5 and 5-6 take their nominal row from the floor case Table 5-1
    /// computed on the same thread: each is bit for bit the table computed on a fresh thread,
    /// where nothing is cached.
    #[test]
    fn cached_floor_cases_are_the_freshly_computed_ones() {
        let _grid = GRID_STATE.lock().unwrap_or_else(|e| e.into_inner());
        let inp = committed_inputs();
        for (id, nominal_row) in [("5-2", "1.00 "), ("5-3", "1.00 "), ("5-5", "unsuspended "), ("5-6", "1.00 X_a ")] {
            let fresh = std::thread::scope(|s| s.spawn(|| cells(&single_table(&inp, id).unwrap())).join().unwrap());
            let cached = std::thread::scope(|s| {
                s.spawn(|| {
                    let nominal = single_table(&inp, "5-1").unwrap();
                    (cells(&nominal), cells(&single_table(&inp, id).unwrap()))
                })
                .join()
                .unwrap()
            });
            assert_eq!(cached.1, fresh, "{id}");
            // The nominal row is Table 5-1's 10 km/h class C case.
            let of = |c: &[(String, Option<u64>)], pat: &dyn Fn(&str) -> bool| c.iter().filter(|(l, _)| pat(l)).map(|x| x.1).collect::<Vec<_>>();
            let nominal = of(&fresh, &|l| l.starts_with(nominal_row));
            assert_eq!(nominal.len(), 6, "{id}");
            assert_eq!(of(&cached.0, &|l| l.starts_with("10 km/h class C ")), nominal, "{id}");
        }
    }

    /// The calibration's objective at the committed point, on its coarse grid and at full
    /// resolution, is the same through the modal expansion as through the direct solve of every
    /// frequency (the objective before the modal FRFs): within 1e-9.
    #[test]
    fn the_objective_is_the_direct_solve_s() {
        let _grid = GRID_STATE.lock().unwrap_or_else(|e| e.into_inner());
        use crate::linear::{DIRECT_FRF, GRID_DIVISOR};
        let inp = committed_inputs();
        let previous = GRID_DIVISOR.load(Ordering::Relaxed);
        for divisor in [8, 1] {
            GRID_DIVISOR.store(divisor, Ordering::Relaxed);
            let modal = objective_of(&target_tables(&inp).unwrap());
            DIRECT_FRF.store(true, Ordering::Relaxed);
            let direct = objective_of(&target_tables(&inp).unwrap());
            DIRECT_FRF.store(false, Ordering::Relaxed);
            assert!((modal / direct - 1.0).abs() < 1e-9, "grid / {divisor}: {modal} vs {direct}");
        }
        GRID_DIVISOR.store(previous, Ordering::Relaxed);
    }
}
