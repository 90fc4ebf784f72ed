//! Section 4.7 through the Compaction FMU, co-simulated by the harness like any imported FMU
//! (stand-alone mode: the sprung frame on the drum mounts is inside the FMU), and the section 5.3
//! sweeps through fmu_compaction::sweep on all cores.

use super::Options;
use super::figures::{self, Panel, Series};
use super::report::Statement;
use super::tables::Inputs;
use super::thesis::numbers;
use fmu_compaction::Regime;
use fmu_compaction::sim::SimOptions;
use fmu_compaction::sweep::{self, Variant};
use indicatif::{ProgressBar, ProgressStyle};
use cosim::shard::{Entry, Shard, ShardFile};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

pub struct Compaction {
    pub statements: Vec<Statement>,
    pub figures: Vec<PathBuf>,
    pub markdown: String,
}

/// One soil co-simulated through Compaction.fmu.
pub struct SoilRun {
    pub eps: f64,
    pub t: Vec<f64>,
    pub drum_z: Vec<f64>,
    pub drum_a: Vec<f64>,
    pub force: Vec<f64>,
    pub deflection: Vec<f64>,
    pub regime: i32,
    /// Over the last `cycles` vibrator cycles.
    pub peak_force: f64,
    pub max_deflection: f64,
    /// |F(f_v/2)| / |F(f_v)| of the soil force.
    pub subharmonic: f64,
    pub fs: f64,
}

/// The number after `phrase` in `text` ("about 18 mm" after "deflection").
fn number_after(text: &str, phrase: &str) -> Option<f64> {
    text.find(phrase).and_then(|i| numbers(&text[i + phrase.len()..]).into_iter().next())
}

fn dft_amp(x: &[f64], fs: f64, f: f64) -> f64 {
    let (mut re, mut im) = (0.0, 0.0);
    for (k, v) in x.iter().enumerate() {
        let ph = 2.0 * std::f64::consts::PI * f * k as f64 / fs;
        re += v * ph.cos();
        im -= v * ph.sin();
    }
    2.0 * (re * re + im * im).sqrt() / x.len() as f64
}

fn regime_name(r: i32) -> &'static str {
    match r {
        1 => "continuous contact",
        2 => "partial uplift",
        3 => "double jump",
        4 => "chaotic",
        _ => "not yet known",
    }
}

fn regime_of(r: Regime) -> &'static str {
    regime_name(r as i32)
}

/// Runs one soil through the Compaction FMU with the harness master.
pub fn soil_run(fmu: &Path, eps: f64, stop: f64, f_v: f64, scratch: &Path) -> Result<SoilRun, String> {
    let step = 1e-4;
    let text = format!(
        "name = \"reproduce-compaction\"\n[experiment]\nstop = {stop}\nstep = {step}\n[instances.comp]\nfmu = \"{}\"\nparameters = {{ mode = 0, eps = {eps} }}\n\
         [output]\nrecord = [\"comp.drum.z\", \"comp.drum.a\", \"comp.soil.force\", \"comp.soil.deflection\", \"comp.regime\"]\nstatistics_from = 1.0\n",
        fmu.display().to_string().replace('\\', "/")
    );
    let path = scratch.join(format!("compaction-eps{eps}.toml"));
    let sys = harness_system(&text, &path)?;
    let out = cosim::run::run(&sys, None, false, false).map_err(|e| format!("compaction co-simulation (eps = {eps}): {e}"))?;
    let rec = &out.recording;
    let col = |n: &str| rec.column(n).ok_or_else(|| format!("compaction run: no column {n}"));
    let t = rec.time();
    let (drum_z, drum_a, force, deflection) = (col("comp.drum.z")?, col("comp.drum.a")?, col("comp.soil.force")?, col("comp.soil.deflection")?);
    let regime = col("comp.regime")?.last().copied().unwrap_or(0.0) as i32;
    let fs = 1.0 / step;
    // The last 16 vibrator cycles (an even number, so the f_v/2 line is resolved).
    let n = ((16.0 / f_v) * fs).round() as usize;
    let k0 = t.len().saturating_sub(n);
    let w = |x: &[f64]| x[k0..].to_vec();
    let fw = w(&force);
    let mean = fw.iter().sum::<f64>() / fw.len() as f64;
    let fc: Vec<f64> = fw.iter().map(|x| x - mean).collect();
    let subharmonic = dft_amp(&fc, fs, f_v / 2.0) / dft_amp(&fc, fs, f_v);
    Ok(SoilRun {
        eps,
        peak_force: fw.iter().copied().fold(f64::MIN, f64::max),
        max_deflection: w(&deflection).into_iter().fold(f64::MIN, f64::max),
        subharmonic,
        t,
        drum_z,
        drum_a,
        force,
        deflection,
        regime,
        fs,
    })
}

fn harness_system(text: &str, path: &Path) -> Result<cosim::system::System, String> {
    std::fs::write(path, text).map_err(|e| format!("{}: {e}", path.display()))?;
    cosim::system::System::load(path).map_err(|e| e.to_string())
}

/// A study of section 5.3 for Figures 5-2..5-6.
#[derive(Debug)]
struct Study {
    fig: &'static str,
    title: &'static str,
    thesis: String,
    variants: Vec<(String, Variant)>,
}

pub fn run(inp: &Inputs, scratch: &Path, opts: &Options) -> Result<Compaction, String> {
    let th = &inp.thesis;
    let fmu = cosim::fmu::locate::find(Path::new("Compaction.fmu"))?;
    let f_v = th.f64(&["compaction", "parameters", "f_v"])?;
    let f_cent = th.f64(&["compaction", "parameters", "F_cent"])?;
    let soils: Vec<f64> = th
        .get(&["compaction", "parameters", "soils"])?
        .as_array()
        .ok_or("compaction.parameters.soils is not an array")?
        .iter()
        .map(|s| s.get("eps").and_then(|e| e.as_float()).ok_or("soil without eps".to_string()))
        .collect::<Result<_, _>>()?;
    let stop = if opts.quick { 1.5 } else { 3.0 };
    // One Compaction.fmu for the soils (runs that start together may each load it once).
    let _loaded = cosim::fmu::keep_loaded();
    let runs: Vec<SoilRun> = soils.par_iter().map(|&e| soil_run(&fmu, e, stop, f_v, scratch)).collect::<Result<_, _>>()?;

    let mut md = String::from("## Compaction (section 4.7): the Table 4-6 soils through Compaction.fmu\n\n");
    let _ = writeln!(md, "Co-simulated by the harness (FMU import, fixed step 1e-4 s, {stop} s from static equilibrium, stand-alone mode: the frame m_1 - m_d on the drum mounts inside the FMU); figures over the last 16 vibrator cycles. The thesis gives these results as text read from its Figures 4-12..4-14, hence the wide tolerances (stated per row).\n");
    let _ = writeln!(md, "| eps | quantity | thesis (text) | ours | deviation | tolerance | verdict |\n|---|---|---|---|---|---|---|");
    let mut statements = Vec::new();
    let mut figs = Vec::new();
    for r in &runs {
        let key = format!("{:.2}", r.eps);
        let text = th.text(&["compaction", "results", &key]).unwrap_or_default();
        let mut row = |what: &str, thesis: f64, ours: f64, unit: &str, tol: f64| {
            let d = ours / thesis - 1.0;
            let _ = writeln!(md, "| {key} | {what} | {thesis} {unit} | {ours:.2} {unit} | {:+.0}% | {:.0}% | {} |", 100.0 * d, 100.0 * tol, if d.abs() <= tol { "ok" } else { "**outside**: our soil model keeps the plastic set of the current loading (fmu-compaction RESULTS.md), which deepens the drum; the thesis's values are read off figures" });
        };
        if let Some(x) = number_after(&text, "deflection about") {
            row("max soil deflection", x, 1e3 * r.max_deflection, "mm", 0.25);
        }
        if let Some(x) = number_after(&text, "approaching") {
            row("peak compaction force", x, 1e-3 * r.peak_force, "kN", 0.25);
        }
        if let Some(x) = number_after(&text, "peak force about") {
            row("peak force / F_cent", x, 100.0 * r.peak_force / f_cent, "%", 0.25);
        }
        if text.contains("approaches F_cent") {
            row("peak force / F_cent", 100.0, 100.0 * r.peak_force / f_cent, "%", 0.25);
        }
        let want = if text.starts_with("continuous") { 1 } else if text.contains("double jump") { 3 } else { 2 };
        let _ = writeln!(md, "| {key} | regime | {} | {} | | | {} |", regime_name(want), regime_name(r.regime), if want == r.regime { "ok" } else { "**differs**" });
        let _ = writeln!(md, "| {key} | f_v/2 line / f_v line of the soil force | {} | {:.2} | | | |", if want == 3 { "present (16.5 Hz)" } else { "absent" }, r.subharmonic);
        statements.push(Statement {
            what: format!("eps = {key}: {} (Figures 4-12..4-14), co-simulated through Compaction.fmu", regime_name(want)),
            thesis: regime_name(want).into(),
            ours: format!("{} (f_v/2 / f_v = {:.2})", regime_name(r.regime), r.subharmonic),
            holds: want == r.regime && (want != 3 || r.subharmonic > 0.1),
            note: if want == 3 { format!("sub-harmonic at {} Hz", f_v / 2.0) } else { String::new() },
        });
        // Figures 4-12..4-14: drum displacement, total force, force-deflection loop (last 8 cycles).
        let n = ((8.0 / f_v) * r.fs).round() as usize;
        let k0 = r.t.len().saturating_sub(n);
        let fig = match key.as_str() {
            "0.34" => "fig4-12",
            "0.72" => "fig4-13",
            _ => "fig4-14",
        };
        let series = |y: &[f64], s: f64| vec![Series { name: format!("eps = {key}"), points: r.t[k0..].iter().copied().zip(y[k0..].iter().map(|v| v * s)).collect(), markers: false }];
        figs.push(figures::write(
            &opts.out.join(format!("{fig}-compaction-eps{key}.png")),
            &[
                Panel { title: format!("drum displacement, eps = {key} (Compaction.fmu via the harness)"), x: "time, s".into(), y: "drum.z, mm".into(), log_x: false, log_y: false, series: series(&r.drum_z, 1e3) },
                Panel { title: format!("total compaction force F_sTot, eps = {key}"), x: "time, s".into(), y: "force, kN".into(), log_x: false, log_y: false, series: series(&r.force, 1e-3) },
                Panel {
                    title: format!("force-deflection of the soil, eps = {key}"),
                    x: "soil deflection, mm".into(),
                    y: "force, kN".into(),
                    log_x: false,
                    log_y: false,
                    series: vec![Series { name: format!("eps = {key}"), points: r.deflection[k0..].iter().zip(&r.force[k0..]).map(|(d, f)| (d * 1e3, f * 1e-3)).collect(), markers: false }],
                },
            ],
        )?);
    }
    // Figure 4-16: drum acceleration PSD on the dense soil (the thesis also shows body and
    // operator station, which need Ride.fmu coupled to the drum: harness/scenarios/compaction.toml).
    if let Some(r) = runs.last() {
        let k0 = r.t.iter().position(|&t| t >= 1.0).unwrap_or(0);
        let nper = evaluation::psd::nperseg_for_resolution(r.fs, 0.5).map_err(|e| e.to_string())?.min(r.t.len() - k0);
        let p = evaluation::psd::welch_psd(&r.drum_a[k0..], r.fs, nper, 0.75).map_err(|e| e.to_string())?;
        let pts: Vec<(f64, f64)> = p.frequencies().into_iter().zip(p.s.iter().copied()).filter(|(f, _)| *f >= 1.0 && *f <= 100.0).collect();
        figs.push(figures::write(
            &opts.out.join("fig4-16-drum-acceleration-psd-eps0.87.png"),
            &[Panel { title: format!("drum acceleration PSD, eps = {:.2}: lines at {} and {} Hz", r.eps, f_v / 2.0, f_v), x: "frequency, Hz".into(), y: "PSD, (m/s2)^2/Hz".into(), log_x: false, log_y: true, series: vec![Series { name: "drum.a (Compaction.fmu)".into(), points: pts, markers: false }] }],
        )?);
    }

    // Section 5.3 sweeps: computed here on all cores, or merged from shard files.
    let plan = Sweeps::plan(inp, opts.quick)?;
    let values = if opts.merge.is_empty() { plan.compute_all(opts.progress)? } else { plan.merge(&opts.merge)? };
    let (studies, sim, tol, grid) = (&plan.studies, plan.sim, plan.tol, &plan.grid);
    enum Res<'a> {
        Bounds(usize, usize, sweep::Boundaries),
        Point(usize, usize, f64, &'a fmu_compaction::Summary),
    }
    let results: Vec<Res> = plan
        .tasks
        .iter()
        .zip(&values)
        .map(|(t, v)| match (*t, v) {
            (Task::Bounds(si, vi), SweepResult::Bounds { uplift, double_jump }) => Ok(Res::Bounds(si, vi, sweep::Boundaries { uplift: *uplift, double_jump: *double_jump })),
            (Task::Point(si, vi, e), SweepResult::Point(sm)) => Ok(Res::Point(si, vi, e, sm)),
            _ => Err("section 5.3 sweeps: a result does not match its job (corrupt shard file?)".to_string()),
        })
        .collect::<Result<_, _>>()?;

    let _ = writeln!(md, "\n## Section 5.3 sweeps: regime regions\n\nfmu_compaction::sweep on all cores ({} simulations of {} s each, plus the boundary searches to {tol} in eps). Regions in eps: continuous contact below the uplift onset, partial uplift up to the double-jump onset, double jump above. Plastic deformation: the section 5.3 measure (deflection at the end of unloading less F_sTot/k_se), in Figures 5-2..5-6.\n", grid.len() * studies.iter().map(|s| s.variants.len()).sum::<usize>(), sim.duration);
    let f3 = |x: Option<f64>| x.map_or("none below 0.95".to_string(), |v| format!("{v:.3}"));
    let mut onsets: Vec<(usize, usize, sweep::Boundaries)> = Vec::new();
    for r in &results {
        if let Res::Bounds(si, vi, b) = r {
            onsets.push((*si, *vi, *b));
        }
    }
    for (si, s) in studies.iter().enumerate() {
        let _ = writeln!(md, "### {} ({})\n\nThesis: {}\n\n| variant | continuous contact | partial uplift | double jump | regimes on the grid |\n|---|---|---|---|---|", s.title, s.fig, s.thesis);
        let mut series = Vec::new();
        for (vi, (label, _)) in s.variants.iter().enumerate() {
            let b = onsets.iter().find(|o| o.0 == si && o.1 == vi).map(|o| o.2).ok_or("missing boundary result")?;
            let mut pts: Vec<(f64, &fmu_compaction::Summary)> = results.iter().filter_map(|r| if let Res::Point(a, c, e, sm) = r { (*a == si && *c == vi).then_some((*e, *sm)) } else { None }).collect();
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let regimes: Vec<String> = pts.iter().map(|(e, sm)| format!("{e:.2}: {}", regime_of(sm.regime).split(' ').next().unwrap_or(""))).collect();
            let up = b.uplift.unwrap_or(0.95);
            let dj = b.double_jump;
            let _ = writeln!(md, "| {label} | eps < {} | {} | {} | {} |", f3(b.uplift), if b.uplift.is_some() { format!("{:.3} .. {}", up, f3(dj)) } else { "-".into() }, dj.map_or("none below 0.95".into(), |d| format!("eps > {d:.3}")), regimes.join(", "));
            series.push(Series { name: label.clone(), points: pts.iter().map(|(e, sm)| (*e, 1e3 * if sm.residual_max.is_finite() { sm.residual_max } else { sm.plastic_per_cycle })).collect(), markers: false });
        }
        let _ = writeln!(md);
        figs.push(figures::write(&opts.out.join(format!("{}-plastic-deformation-{}.png", s.fig, s.title.split(' ').take(2).collect::<Vec<_>>().join("-"))), &[Panel { title: format!("plastic deformation vs eps: {}", s.title), x: "soil plasticity parameter eps".into(), y: "plastic deformation, mm".into(), log_x: false, log_y: false, series }])?);
    }

    // Checked statements of section 5.3.
    let dj_of = |si: usize, pred: &dyn Fn(&Variant) -> bool| onsets.iter().find(|o| o.0 == si && pred(&studies[si].variants[o.1].1)).and_then(|o| o.2.double_jump);
    let want = th.f64(&["compaction", "results", "double_jump_onset_eps"])?;
    if let Some(base) = dj_of(4, &|v| v.f_v == f_v) {
        let d = base / want - 1.0;
        statements.push(Statement { what: "double-jump onset of the baseline machine (section 5.3.1)".into(), thesis: format!("eps ~ {want}"), ours: format!("eps = {base:.3} ({:+.1}%)", 100.0 * d), holds: d.abs() <= 0.05, note: "within 5%".into() });
        if let Some(low) = dj_of(4, &|v| v.f_v < f_v - 5.0) {
            statements.push(Statement { what: "a lower vibrator frequency (27 Hz) enters double jump at lower eps (section 5.3.3)".into(), thesis: "yes".into(), ours: format!("27 Hz: {low:.3} vs {f_v} Hz: {base:.3}"), holds: low < base, note: String::new() });
        }
    }
    let light = dj_of(2, &|v| v.m_d.is_some_and(|m| m < 3300.0 - 1.0));
    let heavy = dj_of(2, &|v| v.m_d.is_some_and(|m| m > 3300.0 + 1.0));
    statements.push(Statement { what: "a lower unsprung (drum) mass enters double jump earlier (section 5.3.2)".into(), thesis: "yes".into(), ours: format!("-350 kg: {}, +650 kg: {}", f3(light), f3(heavy)), holds: match (light, heavy) { (Some(l), Some(h)) => l < h, (Some(_), None) => true, _ => false }, note: String::new() });
    let probe = |si: usize, vi: usize| results.iter().filter_map(|r| if let Res::Point(a, c, e, sm) = r { (*a == si && *c == vi && (0.4..=0.8 + 1e-9).contains(e)).then_some(sm.regime) } else { None }).collect::<Vec<_>>();
    let half = studies[3].variants.iter().position(|v| v.1.moment_scale < 0.75);
    if let Some(vi) = half {
        let rs = probe(3, vi);
        statements.push(Statement { what: "50% eccentric moment keeps continuous contact at intermediate soils (eps 0.4-0.8, section 5.3.2)".into(), thesis: "continuous contact".into(), ours: rs.iter().map(|r| regime_of(*r)).collect::<Vec<_>>().join(", "), holds: rs.iter().all(|r| *r == Regime::ContinuousContact), note: String::new() });
    }
    // Both the grid points and the first onset found by the boundary search (the regimes need not
    // be monotonic in eps, so the search can find a double-jump window the grid steps over).
    let larger: Vec<usize> = studies[3].variants.iter().enumerate().filter(|v| v.1.1.moment_scale > 1.0).map(|v| v.0).collect();
    let on_grid = larger.iter().all(|vi| probe(3, *vi).iter().all(|r| *r != Regime::DoubleJump && *r != Regime::Chaotic));
    let first: Vec<String> = larger.iter().map(|vi| format!("{}: {}", studies[3].variants[*vi].0, f3(onsets.iter().find(|o| o.0 == 3 && o.1 == *vi).and_then(|o| o.2.double_jump)))).collect();
    let by_search = larger.iter().all(|vi| onsets.iter().find(|o| o.0 == 3 && o.1 == *vi).and_then(|o| o.2.double_jump).is_none_or(|d| d > 0.8));
    statements.push(Statement {
        what: "larger eccentric moments (up to 200%) never double-jump at intermediate soils (eps 0.4-0.8, section 5.3.2)".into(),
        thesis: "never double jump".into(),
        ours: format!("grid eps 0.4-0.8: {}; first double-jump onset: {}", if on_grid { "none" } else { "found" }, first.join(", ")),
        holds: on_grid && by_search,
        note: "onset = first eps at which double jump (or chaos) is found scanning upward".into(),
    });
    Ok(Compaction { statements, figures: figs, markdown: md })
}

/// One job of the section 5.3 sweeps: a variant's regime boundaries, or one grid point.
#[derive(Debug, Clone, Copy)]
enum Task {
    Bounds(usize, usize),
    Point(usize, usize, f64),
}

/// What a job of the section 5.3 sweeps gives (the content of shard files).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub enum SweepResult {
    Bounds { uplift: Option<f64>, double_jump: Option<f64> },
    Point(fmu_compaction::Summary),
}

/// The name shard files carry (merge refuses files of another study).
pub const SWEEP_STUDY: &str = "section 5.3 compaction sweeps";

/// The section 5.3 sweeps as a fixed job list (the same for every run with the same thesis
/// file and `--quick`), so that shards of it can be run anywhere and merged.
#[derive(Debug)]
pub struct Sweeps {
    studies: Vec<Study>,
    tasks: Vec<Task>,
    sim: SimOptions,
    tol: f64,
    grid: Vec<f64>,
}

impl Sweeps {
    fn plan(inp: &Inputs, quick: bool) -> Result<Sweeps, String> {
        let th = &inp.thesis;
        let sens = th.table(&["compaction", "sensitivity"])?;
        let txt = |k: &str| sens.get(k).and_then(|v| v.as_str()).unwrap_or("").to_string();
        let groups = sweep::study_variants();
        let group = |prefix: &str| groups.iter().find(|g| g.0.contains(prefix)).map(|g| g.1.clone()).unwrap_or_default();
        let m_d_cfg = group("drum load").first().and_then(|v| v.1.m_d).unwrap_or(3280.0);
        let mut sprung: Vec<f64> = numbers(&txt("sprung_mass")).into_iter().filter(|x| (1000.0..5000.0).contains(x)).collect();
        sprung.sort_by(f64::total_cmp);
        sprung.dedup();
        let studies = vec![
            Study { fig: "fig5-2", title: "drum static load (configurations A/B/C)", thesis: txt("drum_load"), variants: group("drum load") },
            Study { fig: "fig5-3", title: "front-axle sprung mass (drum mass fixed)", thesis: txt("sprung_mass"), variants: sprung.iter().map(|s| (format!("sprung {s:.0} kg (m_1 {:.0} kg)", s + m_d_cfg), Variant { m_1: Some(s + m_d_cfg), m_d: Some(m_d_cfg), ..Variant::default() })).collect() },
            Study { fig: "fig5-4", title: "drum unsprung mass", thesis: txt("unsprung_mass"), variants: group("unsprung") },
            Study { fig: "fig5-5", title: "eccentric moment", thesis: txt("eccentric_moment"), variants: group("eccentric") },
            Study { fig: "fig5-6", title: "vibrator frequency", thesis: txt("frequency"), variants: group("frequency") },
        ];
        let sim = SimOptions { duration: if quick { 1.5 } else { 3.0 }, ..SimOptions::default() };
        let grid: Vec<f64> = if quick { (0..7).map(|i| 0.3 + 0.1 * i as f64).collect() } else { (0..13).map(|i| 0.3 + 0.05 * i as f64).collect() };
        let tol = if quick { 0.02 } else { 0.005 };
        let mut tasks = Vec::new();
        for (si, s) in studies.iter().enumerate() {
            for vi in 0..s.variants.len() {
                tasks.push(Task::Bounds(si, vi));
                for &e in &grid {
                    tasks.push(Task::Point(si, vi, e));
                }
            }
        }
        Ok(Sweeps { studies, tasks, sim, tol, grid })
    }

    /// Every input of every job, one line each: shards of different job lists (another thesis
    /// file, `--quick` or not, changed variants) cannot be merged.
    fn fingerprint(&self) -> String {
        let lines: Vec<String> = self
            .tasks
            .iter()
            .map(|t| {
                let (si, vi, what) = match *t {
                    Task::Bounds(si, vi) => (si, vi, format!("boundaries to {:?}", self.tol)),
                    Task::Point(si, vi, e) => (si, vi, format!("eps {e:?}")),
                };
                let (label, v) = &self.studies[si].variants[vi];
                format!("{} {label} {v:?} {what} {:?}", self.studies[si].fig, self.sim)
            })
            .collect();
        cosim::shard::fingerprint(lines.iter().map(|l| l.as_str()))
    }

    fn job(&self, i: usize) -> Result<SweepResult, String> {
        Ok(match self.tasks[i] {
            Task::Bounds(si, vi) => {
                let b = sweep::boundaries(&self.studies[si].variants[vi].1, self.tol, self.sim)?;
                SweepResult::Bounds { uplift: b.uplift, double_jump: b.double_jump }
            }
            Task::Point(si, vi, e) => SweepResult::Point(sweep::run(&self.studies[si].variants[vi].1, e, self.sim)?),
        })
    }

    /// The jobs `jobs` on all cores, in that order.
    fn compute(&self, jobs: &[usize], progress: bool) -> Result<Vec<SweepResult>, String> {
        let pb = if progress { ProgressBar::new(jobs.len() as u64) } else { ProgressBar::hidden() };
        pb.set_style(ProgressStyle::with_template("section 5.3 sweeps [{bar:40}] {pos}/{len} {elapsed}").map_err(|e| e.to_string())?);
        let r = jobs
            .par_iter()
            .map(|&i| {
                let r = self.job(i);
                pb.inc(1);
                r
            })
            .collect();
        pb.finish_and_clear();
        r
    }

    fn compute_all(&self, progress: bool) -> Result<Vec<SweepResult>, String> {
        self.compute(&(0..self.tasks.len()).collect::<Vec<_>>(), progress)
    }

    /// This shard's jobs (on all cores), as a shard file.
    /// Each job's estimated cost in simulation runs: a point is one run; a boundary search scans
    /// 16 + 15 grid points (sweep::boundaries) and bisects each onset to `tol`.
    fn costs(&self) -> Vec<f64> {
        let bisection = (0.05 / self.tol).log2().max(0.0).ceil();
        self.tasks.iter().map(|t| match t {
            Task::Bounds(..) => 31.0 + 2.0 * bisection,
            Task::Point(..) => 1.0,
        }).collect()
    }

    fn shard(&self, shard: Shard, progress: bool) -> Result<ShardFile<SweepResult>, String> {
        let jobs = shard.jobs_by_cost(&self.costs());
        let results = self.compute(&jobs, progress)?;
        Ok(ShardFile {
            study: SWEEP_STUDY.into(),
            shard,
            total: self.tasks.len(),
            fingerprint: self.fingerprint(),
            results: jobs.into_iter().zip(results).map(|(job, result)| Entry { job, result }).collect(),
        })
    }

    /// The results of all jobs from shard files (checked to be this job list's, complete, once).
    fn merge(&self, files: &[PathBuf]) -> Result<Vec<SweepResult>, String> {
        let files: Vec<ShardFile<SweepResult>> = files.iter().map(|p| ShardFile::read(p)).collect::<Result<_, _>>()?;
        let fp = self.fingerprint();
        if let Some(f) = files.iter().find(|f| f.study != SWEEP_STUDY || f.total != self.tasks.len() || f.fingerprint != fp) {
            return Err(format!(
                "shard {} is of another job list ('{}', {} jobs, fingerprint {}) than this reproduction's section 5.3 sweeps ({} jobs, fingerprint {fp}): run the shards and the merge with the same thesis file and the same --quick",
                f.shard, f.study, f.total, f.fingerprint, self.tasks.len()
            ));
        }
        cosim::shard::merge(files)
    }
}

/// `harness reproduce --shard k/N`: runs shard k of N of the section 5.3 sweeps and writes its
/// results to `out` (merged by `harness reproduce --merge`); returns a line saying what it did.
pub fn run_shard(opts: &Options, shard: Shard, out: &Path) -> Result<String, String> {
    let inp = Inputs::load(super::thesis::Thesis::embedded()?)?;
    let plan = Sweeps::plan(&inp, opts.quick)?;
    let file = plan.shard(shard, opts.progress)?;
    file.write(out)?;
    let loads = cosim::shard::loads(shard.n, &plan.costs());
    let (lo, hi) = loads.iter().fold((f64::INFINITY, 0.0f64), |(lo, hi), &l| (lo.min(l), hi.max(l)));
    Ok(format!(
        "shard {shard} of the {SWEEP_STUDY}{}: {} of {} jobs, {:.0} of {:.0} estimated runs (shards {:.0}..{:.0}), results in {}",
        if opts.quick { " (--quick)" } else { "" },
        file.results.len(),
        file.total,
        loads[shard.k - 1],
        loads.iter().sum::<f64>(),
        lo,
        hi,
        out.display()
    ))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Shards of the section 5.3 job list, written to files and merged, give the unsharded
    /// results bit for bit (the report is a function of them); merge names what is wrong.
    #[test]
    fn sharded_sweeps_merge_into_the_unsharded_results() {
        let inp = Inputs::load(crate::thesis::Thesis::embedded().unwrap()).unwrap();
        let mut plan = Sweeps::plan(&inp, true).unwrap();
        assert!(plan.tasks.len() > 40, "{} jobs", plan.tasks.len());
        let full_fp = plan.fingerprint();
        // A cheap slice of the real job list: the grid points of the first variant, plus one of
        // the boundary searches, with shorter runs.
        plan.tasks.retain(|t| matches!(t, Task::Point(0, 0, _)) || matches!(t, Task::Bounds(4, 0)));
        plan.sim.duration = 1.0;
        plan.tol = 0.1;
        assert_ne!(plan.fingerprint(), full_fp);
        let whole = plan.compute_all(false).unwrap();
        let dir = tempfile::tempdir().unwrap();
        let n = 3;
        let path = |k: usize| dir.path().join(format!("sweeps-{k}.toml"));
        for k in [2, 3, 1] {
            plan.shard(Shard::new(k, n).unwrap(), false).unwrap().write(&path(k)).unwrap();
        }
        let merged = plan.merge(&[path(1), path(2), path(3)]).unwrap();
        // Debug prints every f64 to the last bit (shortest round trip), NaN as NaN.
        assert_eq!(format!("{merged:?}"), format!("{whole:?}"));
        assert!(whole.iter().any(|r| matches!(r, SweepResult::Bounds { .. })));

        let e = plan.merge(&[path(1), path(3)]).unwrap_err();
        assert!(e.contains("missing") && e.contains("2/3"), "{e}");
        let e = plan.merge(&[path(1), path(2), path(2), path(3)]).unwrap_err();
        assert!(e.contains("two shard files"), "{e}");
        // Shards of another job list (here: other run length) are refused.
        let mut other = Sweeps::plan(&inp, true).unwrap();
        other.tasks = plan.tasks.clone();
        other.sim.duration = 1.1;
        other.tol = plan.tol;
        other.shard(Shard::new(2, n).unwrap(), false).unwrap().write(&path(2)).unwrap();
        let e = plan.merge(&[path(1), path(2), path(3)]).unwrap_err();
        assert!(e.contains("another job list") && e.contains("--quick"), "{e}");
        let e = plan.merge(&[dir.path().join("none.toml")]).unwrap_err();
        assert!(e.contains("none.toml"), "{e}");
    }
}
