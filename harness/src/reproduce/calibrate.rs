//! Joint calibration (issue item 2): the parameters the natural frequencies cannot determine,
//! fitted within physical bounds to the thesis's published model results together with the
//! frequencies (the nine model tables 4-2, 4-3, 4-4, 4-5, 5-1, 5-2, 5-3, 5-5, 5-6).
//!
//! One parameter set serves both machines where the hardware is the same (the operator station,
//! its mounts and the seat are common to both, Table 4-1); the road and track levels are the
//! inputs the thesis does not print. Objective: sum over the nine tables of the squared rms of
//! ln(ours/thesis) plus the squared excess of every cell over its tolerance. Nelder-Mead in the
//! unit cube of the bounds from the committed point and seeded random starts (reproducible).

use super::linear::GRID_DIVISOR;
use super::tables::{self, Inputs, Table};
use fmu_ride::identify::ZETA_RUBBER;
use fmu_ride::params::Machine;
use rayon::prelude::*;
use std::fmt::Write as _;
use std::sync::atomic::Ordering;

/// A fitted unknown with its physical bounds and why (the same record as the frequency fit's).
pub use fmu_ride::identify::Unknown;

pub const UNKNOWNS: [Unknown; 16] = [
    Unknown { name: "zeta_cab", lo: 0.02, hi: 0.30, why: "cab mount damping ratio (z and x): rubber 0.02-0.1, hydro/viscous mounts up to 0.3" },
    Unknown { name: "zeta_eng", lo: 0.02, hi: 0.30, why: "engine mount damping ratio (z and x), as the cab's" },
    Unknown { name: "f_h", lo: 3.0, hi: 7.0, why: "uncoupled cushion frequency, Hz (section 5.2.3: unsuspended cushions 3-7 Hz)" },
    Unknown { name: "zeta_h", lo: 0.1, hi: 0.5, why: "cushion damping ratio (polyurethane cushions with occupant 0.2-0.35; wider bound)" },
    Unknown { name: "kx_d", lo: 0.1, hi: 1.5, why: "drum mount k_d^x / k_d^z (rubber shear softer than compression)" },
    Unknown { name: "kx_t", lo: 0.1, hi: 3.0, why: "tire k_t^x / k_t^z" },
    Unknown { name: "kx_e", lo: 0.2, hi: 5.0, why: "engine mount k_ej^x / k_ej^z" },
    Unknown { name: "kx_c", lo: 0.2, hi: 5.0, why: "cab mount k_cj^x / k_cj^z" },
    Unknown { name: "zeta_x", lo: 0.3, hi: 5.0, why: "scale of the longitudinal drum and tire damping over the vertical c/k ratio (tire-soil shear adds damping)" },
    Unknown { name: "l_cf", lo: 0.1, hi: 1.0, why: "front cab mount ahead of the cab c.g., m (within the platform length)" },
    Unknown { name: "l_cr", lo: 0.1, hi: 1.0, why: "rear cab mount behind the cab c.g., m" },
    Unknown { name: "h_cm", lo: 0.05, hi: 1.2, why: "cab c.g. above its mounts / floor, m (open platform with ROPS)" },
    Unknown { name: "hm_c", lo: 0.0, hi: 0.8, why: "cab mount plane above the body c.g., m (mounts on top of the rear frame)" },
    Unknown { name: "road", lo: 0.5, hi: 2.0, why: "ISO 8608 class level over its geometric mean (a class spans x0.5..x2), Tables 5-1..5-6" },
    Unknown { name: "track4", lo: 0.5, hi: 2.0, why: "4cyl track level over the identified S_g(Omega_0) (Figure 4-1: the machines' spectra differ below 0.4 cycle/m)" },
    Unknown { name: "track6", lo: 0.5, hi: 2.0, why: "6cyl track level over the identified S_g(Omega_0)" },
];

/// Applies an unknown vector to the committed inputs (both machines).
pub fn apply(base: &Inputs, x: &[f64]) -> Inputs {
    let v = |n: &str| x[UNKNOWNS.iter().position(|u| u.name == n).expect("known unknown")];
    let mut inp = base.clone();
    for (p, s) in [(&mut inp.p4, &mut inp.s4), (&mut inp.p6, &mut inp.s6)] {
        let zc = v("zeta_cab") / ZETA_RUBBER;
        let ze = v("zeta_eng") / ZETA_RUBBER;
        // Longitudinal mount stiffness from its ratio; mount damping at constant zeta scales with
        // sqrt(k) (c = 2 zeta sqrt(k m)).
        for (kx, kz, cx, ratio, z) in [("k_ef_x", "k_ef_z", "c_ef_x", v("kx_e"), ze), ("k_er_x", "k_er_z", "c_er_x", v("kx_e"), ze), ("k_cf_x", "k_cf_z", "c_cf_x", v("kx_c"), zc), ("k_cr_x", "k_cr_z", "c_cr_x", v("kx_c"), zc)] {
            let (old, kzv, c) = (p.get(kx).unwrap(), p.get(kz).unwrap(), p.get(cx).unwrap());
            let new = ratio * kzv;
            p.set(kx, new);
            p.set(cx, c * (new / old).sqrt() * z);
        }
        for (n, z) in [("c_ef_z", ze), ("c_er_z", ze), ("c_cf_z", zc), ("c_cr_z", zc)] {
            let c = p.get(n).unwrap();
            p.set(n, c * z);
        }
        p.k_d_x = v("kx_d") * p.k_d_z;
        p.c_d_x = v("zeta_x") * p.c_d_z / p.k_d_z * p.k_d_x;
        p.k_t_x = v("kx_t") * p.k_t_z;
        p.c_t_x = v("zeta_x") * p.c_t_z / p.k_t_z * p.k_t_x;
        p.l_cf = v("l_cf");
        p.l_cr = v("l_cr");
        p.h_cm = v("h_cm");
        p.h_c = v("h_cm") + v("hm_c");
        let w = 2.0 * std::f64::consts::PI * v("f_h");
        s.k_h = w * w * s.m_h;
        s.c_h = 2.0 * v("zeta_h") * (s.k_h * s.m_h).sqrt();
    }
    inp.road_scale = v("road");
    inp.track_scale = [v("track4"), v("track6")];
    inp
}

/// The committed point in the unknowns' coordinates (clamped to the bounds).
pub fn committed(base: &Inputs) -> Vec<f64> {
    let p = &base.p6;
    let s = &base.s6;
    let f_h = (s.k_h / s.m_h).sqrt() / (2.0 * std::f64::consts::PI);
    let zeta_h = s.c_h / (2.0 * (s.k_h * s.m_h).sqrt());
    let vals = [ZETA_RUBBER, ZETA_RUBBER, f_h, zeta_h, p.k_d_x / p.k_d_z, p.k_t_x / p.k_t_z, p.k_ef_x / p.k_ef_z, p.k_cf_x / p.k_cf_z, 1.0, p.l_cf, p.l_cr, p.h_cm, p.h_c - p.h_cm, 1.0, 1.0, 1.0];
    vals.iter().zip(&UNKNOWNS).map(|(v, u)| v.clamp(u.lo, u.hi)).collect()
}

/// The nine model tables.
pub fn target_tables(inp: &Inputs) -> Result<Vec<Table>, String> {
    let mut t = Vec::new();
    for m in Machine::all() {
        t.push(tables::modes(inp, m)?);
    }
    for m in Machine::all() {
        t.push(tables::transit(inp, m)?);
    }
    t.push(tables::operating(inp)?);
    t.extend(tables::sensitivity_tables(inp, false, None)?);
    Ok(t)
}

/// The model table `id` alone.
pub fn single_table(inp: &Inputs, id: &str) -> Result<Table, String> {
    match id {
        "4-2" => tables::modes(inp, Machine::FourCyl),
        "4-3" => tables::modes(inp, Machine::SixCyl),
        "4-4" => tables::transit(inp, Machine::FourCyl),
        "4-5" => tables::transit(inp, Machine::SixCyl),
        "5-1" => tables::operating(inp),
        _ => tables::sensitivity_tables(inp, false, Some(id))?.into_iter().next().ok_or_else(|| format!("no model table {id}")),
    }
}

/// The nine model tables of the target.
pub const TARGET_IDS: [&str; 9] = ["4-2", "4-3", "4-4", "4-5", "5-1", "5-2", "5-3", "5-5", "5-6"];

pub fn objective_of(tables: &[Table]) -> f64 {
    let mut j = 0.0;
    for t in tables {
        j += t.rms_log().map_or(0.0, |r| r * r);
        for r in &t.rows {
            if let Some(o) = r.ours.filter(|o| *o > 0.0) {
                let excess = ((o / r.thesis).ln().abs() - (1.0 + r.axis.tolerance()).ln()).max(0.0);
                j += excess * excess;
            }
        }
    }
    j
}

fn to_x(u: &[f64]) -> Vec<f64> {
    u.iter().zip(&UNKNOWNS).map(|(u, k)| k.lo + u.clamp(0.0, 1.0) * (k.hi - k.lo)).collect()
}

fn objective(base: &Inputs, u: &[f64], only: Option<&str>) -> f64 {
    let inp = apply(base, &to_x(u));
    let t = match only {
        None => target_tables(&inp),
        Some(id) => single_table(&inp, id).map(|t| vec![t]),
    };
    t.map_or(f64::INFINITY, |t| objective_of(&t))
}

/// Nelder-Mead on the unit cube (points clamped), `evals` objective evaluations at most.
fn nelder_mead(f: &dyn Fn(&[f64]) -> f64, start: &[f64], step: f64, evals: usize) -> (Vec<f64>, f64, usize) {
    let n = start.len();
    let clamp = |v: Vec<f64>| v.into_iter().map(|x| x.clamp(0.0, 1.0)).collect::<Vec<f64>>();
    let mut pts: Vec<Vec<f64>> = vec![clamp(start.to_vec())];
    for i in 0..n {
        let mut p = start.to_vec();
        p[i] = if p[i] + step <= 1.0 { p[i] + step } else { p[i] - step };
        pts.push(clamp(p));
    }
    let mut vals: Vec<f64> = pts.iter().map(|p| f(p)).collect();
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
        let fr = f(&r);
        used += 1;
        if fr < vals[0] {
            let e = along(-2.0);
            let fe = f(&e);
            used += 1;
            if fe < fr { (pts[n], vals[n]) = (e, fe) } else { (pts[n], vals[n]) = (r, fr) }
        } else if fr < vals[n - 1] {
            (pts[n], vals[n]) = (r, fr);
        } else {
            let k = if fr < vals[n] { along(-0.5) } else { along(0.5) };
            let fk = f(&k);
            used += 1;
            if fk < vals[n].min(fr) {
                (pts[n], vals[n]) = (k, fk);
            } else {
                for i in 1..=n {
                    pts[i] = clamp((0..n).map(|j| pts[0][j] + 0.5 * (pts[i][j] - pts[0][j])).collect());
                    vals[i] = f(&pts[i]);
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

pub struct Calibration {
    pub command: String,
    pub x: Vec<f64>,
    pub objective: f64,
    pub committed_objective: f64,
    pub evals: usize,
    pub starts: usize,
    pub seed: u64,
    pub inputs: Inputs,
    /// Best rms ln of each model table fitted alone (coarse grid), from the joint optimum.
    pub alone: Vec<(String, f64)>,
}

/// Fits the unknowns; `starts` includes the committed point.
pub fn calibrate(base: &Inputs, starts: usize, evals: usize, seed: u64) -> Result<Calibration, String> {
    let u0: Vec<f64> = committed(base).iter().zip(&UNKNOWNS).map(|(v, k)| (v - k.lo) / (k.hi - k.lo)).collect();
    let mut st = seed.max(1);
    let mut inits = vec![u0.clone()];
    for _ in 1..starts {
        inits.push((0..UNKNOWNS.len()).map(|_| uniform(&mut st)).collect());
    }
    let previous = GRID_DIVISOR.swap(8, Ordering::Relaxed);
    let runs: Vec<(Vec<f64>, f64, usize)> = inits.par_iter().map(|u| {
        let f = |v: &[f64]| objective(base, v, None);
        // A restart from the best point found tightens the simplex after the first descent.
        let (u1, _, e1) = nelder_mead(&f, u, 0.2, evals / 2);
        let (u2, j2, e2) = nelder_mead(&f, &u1, 0.05, evals / 2);
        (u2, j2, e1 + e2)
    }).collect();
    let best = runs.iter().min_by(|a, b| a.1.total_cmp(&b.1)).ok_or("no calibration start")?;
    // Each table fitted alone from the joint optimum: if a table cannot reach the target even
    // when the others are ignored, the joint target is out of reach in these bounds (as far as
    // a local search from the joint optimum finds).
    let alone: Vec<(String, f64)> = TARGET_IDS
        .par_iter()
        .map(|id| {
            let f = |v: &[f64]| objective(base, v, Some(id));
            let (u1, _, _) = nelder_mead(&f, &best.0, 0.2, evals / 4);
            let (u2, _, _) = nelder_mead(&f, &u1, 0.05, evals / 4);
            let rms = single_table(&apply(base, &to_x(&u2)), id).ok().and_then(|t| t.rms_log()).unwrap_or(f64::NAN);
            (id.to_string(), rms)
        })
        .collect();
    GRID_DIVISOR.store(previous, Ordering::Relaxed);
    let x: Vec<f64> = best.0.iter().zip(&UNKNOWNS).map(|(u, k)| k.lo + u * (k.hi - k.lo)).collect();
    let inputs = apply(base, &x);
    Ok(Calibration {
        command: "harness reproduce --calibrate".into(),
        alone,
        objective: objective_of(&target_tables(&inputs)?),
        committed_objective: objective_of(&target_tables(base)?),
        evals: runs.iter().map(|r| r.2).sum(),
        starts,
        seed,
        x,
        inputs,
    })
}

/// calibration.toml: the fitted values with bounds and provenance.
pub fn to_toml(c: &Calibration, cmd: &str) -> String {
    let mut s = format!("# Joint calibration written by `{cmd}`; do not edit by hand. Objective {:.5} (committed fmu-ride parameters: {:.5}).\n# Fitted to Tables 4-2, 4-3, 4-4, 4-5, 5-1, 5-2, 5-3, 5-5, 5-6 of the thesis together; same values for both machines.\n[calibration]\ncommand = \"{cmd}\"\nseed = {}\nstarts = {}\nevaluations = {}\n\n[values]\n", c.objective, c.committed_objective, c.seed, c.starts, c.evals);
    for (u, x) in UNKNOWNS.iter().zip(&c.x) {
        let _ = writeln!(s, "{} = {{ value = {x:.6}, lo = {}, hi = {}, at_bound = {}, why = \"{}\" }}", u.name, u.lo, u.hi, at_bound(u, *x), u.why);
    }
    let _ = writeln!(s, "\n# Best rms ln(ours/thesis) of each table fitted alone from the joint optimum (coarse grid).\n[alone]");
    for (id, r) in &c.alone {
        let _ = writeln!(s, "\"{id}\" = {r:.5}");
    }
    s
}

/// The committed calibration, if the file exists (a file that does not match the unknowns is an error).
pub fn load(base: &Inputs, path: &std::path::Path) -> Result<Option<Calibration>, String> {
    let Ok(text) = std::fs::read_to_string(path) else { return Ok(None) };
    let t: toml::Table = toml::from_str(&text).map_err(|e| format!("{}: {e}", path.display()))?;
    let vals = t.get("values").and_then(|v| v.as_table()).ok_or_else(|| format!("{}: no [values]", path.display()))?;
    let meta = t.get("calibration").and_then(|v| v.as_table()).ok_or_else(|| format!("{}: no [calibration]", path.display()))?;
    let int = |k: &str| meta.get(k).and_then(|v| v.as_integer()).unwrap_or(0);
    let mut x = Vec::new();
    for u in &UNKNOWNS {
        let v = vals.get(u.name).and_then(|e| e.get("value")).and_then(|v| v.as_float()).ok_or_else(|| format!("{}: unknown `{}` missing; rerun `harness reproduce --calibrate`", path.display(), u.name))?;
        if !(u.lo..=u.hi).contains(&v) {
            return Err(format!("{}: {} = {v} is outside its bounds [{}, {}]", path.display(), u.name, u.lo, u.hi));
        }
        x.push(v);
    }
    let inputs = apply(base, &x);
    Ok(Some(Calibration {
        command: meta.get("command").and_then(|v| v.as_str()).unwrap_or("harness reproduce --calibrate").to_string(),
        objective: objective_of(&target_tables(&inputs)?),
        committed_objective: objective_of(&target_tables(base)?),
        evals: int("evaluations") as usize,
        starts: int("starts") as usize,
        seed: int("seed") as u64,
        x,
        inputs,
        alone: t.get("alone").and_then(|v| v.as_table()).map(|a| TARGET_IDS.iter().filter_map(|id| a.get(*id).and_then(|v| v.as_float()).map(|r| (id.to_string(), r))).collect()).unwrap_or_default(),
    }))
}

pub fn at_bound(u: &Unknown, x: f64) -> bool {
    let d = 0.01 * (u.hi - u.lo);
    x <= u.lo + d || x >= u.hi - d
}

pub fn markdown(c: &Calibration, committed: &[f64]) -> String {
    let mut s = String::from("| unknown | committed | calibrated | bounds | at a bound | why these bounds |\n|---|---|---|---|---|---|\n");
    for ((u, x), x0) in UNKNOWNS.iter().zip(&c.x).zip(committed) {
        let _ = writeln!(s, "| {} | {x0:.4} | {x:.4} | [{}, {}] | {} | {} |", u.name, u.lo, u.hi, if at_bound(u, *x) { "**yes**: the tables pull it to the physical limit" } else { "no" }, u.why);
    }
    s
}
