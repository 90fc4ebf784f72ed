//! Section 4.7 through the Compaction FMU, co-simulated by the harness like any imported FMU
//! (stand-alone mode: the sprung frame on the drum mounts is inside the FMU), and the section 5.3
//! sweeps through fmu_compaction::sweep on all cores.

use super::Options;
use super::figures::{self, Figure, Legend, Line, Marker, Panel, Rect, Series};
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
    /// Embedded in `markdown` next to their tables.
    pub figures: Vec<figures::Figure>,
    pub markdown: String,
    /// A few lines for the report's summary.
    pub headline: String,
}

/// Compaction.fmu's two soil models (its parameter `soil.model`): the thesis's stationary soil
/// column, kept for the comparison with the thesis, and the rolling drum over a soil strip (the
/// default for co-simulation).
pub const MODELS: [(i32, &str); 2] = [(0, "stationary"), (1, "rolling")];

/// One soil co-simulated through Compaction.fmu.
pub struct SoilRun {
    pub eps: f64,
    /// `soil.model`: 0 stationary, 1 rolling.
    pub model: i32,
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
    /// eps of the soil in effect under the drum and the rut behind it at the end (rolling; the
    /// stationary soil keeps its eps and leaves no rut).
    pub eps_end: f64,
    pub rut: f64,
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
pub fn soil_run(fmu: &Path, eps: f64, model: i32, stop: f64, f_v: f64, scratch: &Path) -> Result<SoilRun, String> {
    let step = 1e-4;
    let text = format!(
        "name = \"reproduce-compaction\"\n[experiment]\nstop = {stop}\nstep = {step}\n[instances.comp]\nfmu = \"{}\"\nparameters = {{ mode = 0, eps = {eps}, \"soil.model\" = {model} }}\n\
         [output]\nrecord = [\"comp.drum.z\", \"comp.drum.a\", \"comp.soil.force\", \"comp.soil.deflection\", \"comp.regime\", \"comp.soil.eps\", \"comp.soil.rut_depth\"]\nstatistics_from = 1.0\n",
        fmu.display().to_string().replace('\\', "/")
    );
    let path = scratch.join(format!("compaction-eps{eps}-model{model}.toml"));
    let sys = harness_system(&text, &path)?;
    let out = cosim::run::run(&sys, None, false, false).map_err(|e| format!("compaction co-simulation (eps = {eps}, soil.model = {model}): {e}"))?;
    let rec = &out.recording;
    let col = |n: &str| rec.column(n).ok_or_else(|| format!("compaction run: no column {n}"));
    let t = rec.time();
    let (drum_z, drum_a, force, deflection) = (col("comp.drum.z")?, col("comp.drum.a")?, col("comp.soil.force")?, col("comp.soil.deflection")?);
    let regime = col("comp.regime")?.last().copied().unwrap_or(0.0) as i32;
    let last = |n: &str| col(n).map(|c| c.last().copied().unwrap_or(f64::NAN));
    let (eps_end, rut) = (last("comp.soil.eps")?, last("comp.soil.rut_depth")?);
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
        model,
        eps_end,
        rut,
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
    let jobs: Vec<(f64, i32)> = soils.iter().flat_map(|&e| MODELS.iter().map(move |m| (e, m.0))).collect();
    let all: Vec<SoilRun> = jobs.par_iter().map(|&(e, m)| soil_run(&fmu, e, m, stop, f_v, scratch)).collect::<Result<_, _>>()?;
    // (stationary, rolling) per soil.
    let (stat, roll): (Vec<SoilRun>, Vec<SoilRun>) = all.into_iter().partition(|r| r.model == 0);
    let speed = fmu_compaction::Data::load().map_err(|e| e.to_string())?.speed;

    let mut md = String::from("## Compaction (section 4.7): the Table 4-6 soils through Compaction.fmu\n\n");
    let _ = writeln!(md, "Co-simulated by the harness (FMU import, fixed step 1e-4 s, {stop} s from static equilibrium, stand-alone mode: the frame m_1 - m_d on the drum mounts inside the FMU); figures over the last 16 vibrator cycles. The thesis gives these results as text read from its Figures 4-12..4-14, hence the wide tolerances (stated per row). The comparison with the thesis is on the **stationary** soil column the thesis computed (`soil.model = 0`, Eq 2.39 as printed). The **rolling** drum (`soil.model = 1`, the default for co-simulation) travels at {:.1} km/h over untouched soil of that eps, which it compacts as it goes (continuous unloading law, compaction path of fmu-compaction DOCUMENTATION.md); its columns are what changes when the drum moves, not a comparison with the thesis.\n", 3.6 * speed);
    let _ = writeln!(md, "| eps | quantity | thesis (text) | stationary | deviation | tolerance | verdict | rolling | rolling vs stationary |\n|---|---|---|---|---|---|---|---|---|");
    let mut statements = Vec::new();
    let mut figs = Vec::new();
    for (r, q) in stat.iter().zip(&roll) {
        let key = format!("{:.2}", r.eps);
        let text = th.text(&["compaction", "results", &key]).unwrap_or_default();
        let mut row = |what: &str, thesis: f64, ours: f64, rolling: f64, unit: &str, tol: f64| {
            let d = ours / thesis - 1.0;
            let _ = writeln!(
                md,
                "| {key} | {what} | {thesis} {unit} | {ours:.2} {unit} | {:+.0}% | {:.0}% | {} | {rolling:.2} {unit} | {:+.0}% |",
                100.0 * d,
                100.0 * tol,
                if d.abs() <= tol { "ok" } else { "**outside**: the thesis's values are read off its figures; fmu-compaction RESULTS.md discusses each" },
                100.0 * (rolling / ours - 1.0)
            );
        };
        if let Some(x) = number_after(&text, "deflection about") {
            row("max soil deflection", x, 1e3 * r.max_deflection, 1e3 * q.max_deflection, "mm", 0.25);
        }
        if let Some(x) = number_after(&text, "approaching") {
            row("peak compaction force", x, 1e-3 * r.peak_force, 1e-3 * q.peak_force, "kN", 0.25);
        }
        if let Some(x) = number_after(&text, "peak force about") {
            row("peak force / F_cent", x, 100.0 * r.peak_force / f_cent, 100.0 * q.peak_force / f_cent, "%", 0.25);
        }
        if text.contains("approaches F_cent") {
            row("peak force / F_cent", 100.0, 100.0 * r.peak_force / f_cent, 100.0 * q.peak_force / f_cent, "%", 0.25);
        }
        let want = if text.starts_with("continuous") { 1 } else if text.contains("double jump") { 3 } else { 2 };
        let _ = writeln!(md, "| {key} | regime | {} | {} | | | {} | {} | {} |", regime_name(want), regime_name(r.regime), if want == r.regime { "ok" } else { "**differs**" }, regime_name(q.regime), if q.regime == r.regime { "same" } else { "differs" });
        let _ = writeln!(md, "| {key} | f_v/2 line / f_v line of the soil force | {} | {:.2} | | | | {:.2} | |", if want == 3 { "present (16.5 Hz)" } else { "absent" }, r.subharmonic, q.subharmonic);
        let _ = writeln!(md, "| {key} | eps under the drum at the end; rut behind it | | {:.3}; none | | | | {:.3}; {:.1} mm | |", r.eps_end, q.eps_end, 1e3 * q.rut);
        statements.push(Statement {
            what: format!("eps = {key}: {} (Figures 4-12..4-14), co-simulated through Compaction.fmu", regime_name(want)),
            thesis: regime_name(want).into(),
            ours: format!("{} (f_v/2 / f_v = {:.2})", regime_name(r.regime), r.subharmonic),
            holds: want == r.regime && (want != 3 || r.subharmonic > 0.1),
            note: match (want == 3, opts.quick) {
                (true, true) => format!("sub-harmonic at {} Hz; *(--quick)*: the 1.5 s run can read this soil as chaotic, the full run's 3 s read double jump (measured)", f_v / 2.0),
                (true, false) => format!("sub-harmonic at {} Hz", f_v / 2.0),
                _ => String::new(),
            },
        });
        // Figures 4-12..4-14: drum displacement, total force, force-deflection loop (last 8 cycles),
        // both soil models (the rolling drum's drum.z sits lower by its rut).
        let fig = match key.as_str() {
            "0.34" => "fig4-12",
            "0.72" => "fig4-13",
            _ => "fig4-14",
        };
        let both = |f: &dyn Fn(&SoilRun, usize) -> (f64, f64)| -> Vec<Series> {
            [r, q]
                .iter()
                .enumerate()
                .map(|(i, run)| {
                    let n = ((8.0 / f_v) * run.fs).round() as usize;
                    let k0 = run.t.len().saturating_sub(n);
                    let s = Series::line(MODELS[i].1, (k0..run.t.len()).map(|k| f(run, k)).collect(), i);
                    if i == 0 { s.width(3) } else { s.drawn(Line::Dashed, None) }
                })
                .collect()
        };
        let caption = format!("{} (after the thesis's Figure {}): eps = {key}, the last 8 vibrator cycles of drum displacement, soil force and force-deflection loop, stationary soil (solid, the thesis's model) and rolling drum (dashed; its drum.z sits lower by the rut it leaves).", fig.replace("fig", "Figure "), &fig[3..]);
        figs.push(Figure { caption, path: figures::write(
            &opts.out.join(format!("{fig}-compaction-eps{key}.png")),
            &[
                Panel::new(format!("drum displacement, eps = {key} (Compaction.fmu via the harness)"), "time, s", "drum.z, mm", both(&|x, k| (x.t[k], 1e3 * x.drum_z[k]))).legend(Legend::LowerLeft),
                Panel::new(format!("total compaction force F_sTot, eps = {key}"), "time, s", "force, kN", both(&|x, k| (x.t[k], 1e-3 * x.force[k]))).legend(Legend::UpperLeft),
                Panel::new(format!("force-deflection of the soil, eps = {key}"), "soil deflection, mm", "force, kN", both(&|x, k| (1e3 * x.deflection[k], 1e-3 * x.force[k]))).legend(Legend::UpperLeft),
            ],
        )? });
    }
    let _ = writeln!(md, "\nRolling against stationary, measured: {}. The rolling drum presses each soil point for a few cycles only and compacts it as it passes, so it stands on soil stiffer than the untouched eps (the eps column above) and leaves a rut; the stationary column keeps its eps and, with Eq 2.39 as printed, sets no rut.\n",
        stat.iter().zip(&roll).map(|(a, b)| format!("eps {:.2}: peak force {:+.0}%, max deflection {:+.0}%, eps under the drum {:.3} -> {:.3}, regime {}", a.eps, 100.0 * (b.peak_force / a.peak_force - 1.0), 100.0 * (b.max_deflection / a.max_deflection - 1.0), a.eps_end, b.eps_end, if a.regime == b.regime { "the same".to_string() } else { format!("{} -> {}", regime_name(a.regime), regime_name(b.regime)) })).collect::<Vec<_>>().join("; "));
    for f in &figs {
        md += &f.embed();
    }
    // Figure 4-16: drum acceleration PSD on the dense soil (the thesis also shows body and
    // operator station, which need Ride.fmu coupled to the drum: harness/scenarios/compaction.toml).
    if let (Some(r), Some(q)) = (stat.last(), roll.last()) {
        let mut series = Vec::new();
        let mut top: f64 = 0.0;
        for (i, run) in [r, q].into_iter().enumerate() {
            let k0 = run.t.iter().position(|&t| t >= 1.0).unwrap_or(0);
            let nper = evaluation::psd::nperseg_for_resolution(run.fs, 0.5).map_err(|e| e.to_string())?.min(run.t.len() - k0);
            let p = evaluation::psd::welch_psd(&run.drum_a[k0..], run.fs, nper, 0.75).map_err(|e| e.to_string())?;
            let pts: Vec<(f64, f64)> = p.frequencies().into_iter().zip(p.s.iter().copied()).filter(|(f, _)| *f >= 1.0 && *f <= 100.0).collect();
            top = pts.iter().fold(top, |m, p| m.max(p.1));
            let s = Series::line(format!("drum.a, {} soil (Compaction.fmu)", MODELS[i].1), pts, i);
            series.push(if i == 0 { s.width(3) } else { s.drawn(Line::Dashed, None) });
        }
        let lo = series.iter().flat_map(|s| s.points.iter().map(|p| p.1)).filter(|v| *v > 0.0).fold(f64::INFINITY, f64::min);
        let mut panel = Panel::new(format!("drum acceleration PSD, eps = {:.2}: lines at multiples of f_v/2 = {} Hz", r.eps, f_v / 2.0), "frequency, Hz", "PSD, (m/s2)^2/Hz", series).log_y();
        // Headroom above the peaks for the legend, so it hides none of the lines (82.5 Hz included).
        panel.y_range = Some((lo.max(top * 1e-9), top * 1e3));
        panel.legend = Legend::UpperLeft;
        figs.push(Figure { path: figures::write(&opts.out.join("fig4-16-drum-acceleration-psd-eps0.87.png"), &[panel])?, caption: format!("Figure 4-16 (drum panel of the thesis's figure): drum acceleration PSD on the dense soil (eps = {:.2}), stationary (solid) and rolling (dashed): the double jump's lines at the multiples of f_v/2 = {} Hz (16.5, 33, 49.5, 66, 82.5 Hz). The body and cab panels need Ride.fmu coupled to the drum (harness/scenarios/compaction.toml).", r.eps, f_v / 2.0) });
        md += &figs.last().map_or(String::new(), Figure::embed);
    }

    // Section 5.3 sweeps: computed here on all cores, or merged from shard files.
    let plan = Sweeps::plan(inp, opts.quick)?;
    let values = if opts.merge.is_empty() { plan.compute_all(opts.progress)? } else { plan.merge(&opts.merge)? };
    let (studies, sim, tol) = (&plan.studies, plan.sim, plan.tol);
    // Per (study, variant, rolling): the boundaries and the grid points in eps order.
    let mut onsets: Vec<(usize, usize, bool, sweep::Boundaries)> = Vec::new();
    let mut points: Vec<(usize, usize, bool, f64, &fmu_compaction::Summary)> = Vec::new();
    for (t, v) in plan.tasks.iter().zip(&values) {
        match (*t, v) {
            (Task::Bounds(si, vi, rolling), SweepResult::Bounds { uplift, double_jump }) => onsets.push((si, vi, rolling, sweep::Boundaries { uplift: *uplift, double_jump: *double_jump })),
            (Task::Point(si, vi, rolling, e), SweepResult::Point(sm)) => points.push((si, vi, rolling, e, sm)),
            _ => return Err("section 5.3 sweeps: a result does not match its job (corrupt shard file?)".to_string()),
        }
    }
    points.sort_by(|a, b| a.3.total_cmp(&b.3));
    let bounds = |si: usize, vi: usize, rolling: bool| onsets.iter().find(|o| o.0 == si && o.1 == vi && o.2 == rolling).map(|o| o.3).ok_or("missing boundary result");
    let grid_of = |si: usize, vi: usize, rolling: bool| points.iter().filter(|p| p.0 == si && p.1 == vi && p.2 == rolling).map(|p| (p.3, p.4)).collect::<Vec<_>>();

    let _ = writeln!(md, "\n## Section 5.3 sweeps: regime regions\n\nfmu_compaction::sweep on all cores ({} simulations of {} s each, plus the boundary searches to {tol} in eps), each variant on both soil models: the **stationary** soil column (the thesis's model, compared with its statements below) and the **rolling** drum on one pass at {:.1} km/h over untouched soil of that eps (only eps {:.2}..{:.2}, the compaction path between the loose and the dense Table 4-6 soils). Regions in eps: continuous contact below the uplift onset, partial uplift up to the double-jump onset, double jump above. Plastic deformation: the section 5.3 measure (deflection at the end of unloading less F_sTot/k_se), in Figures 5-2..5-6, whose lower panel shows the regions of every variant on both models.\n", points.len(), sim.duration, 3.6 * speed, ROLLING.0, ROLLING.1);
    let f3 = |x: Option<f64>, hi: f64| x.map_or(format!("none below {hi}"), |v| format!("{v:.3}"));
    let mut diffs = String::from("| study | variant | uplift onset, stationary | rolling | difference | double-jump onset, stationary | rolling | difference |\n|---|---|---|---|---|---|---|---|\n");
    let mut shifts: Vec<f64> = Vec::new();
    for (si, s) in studies.iter().enumerate() {
        let _ = writeln!(md, "### {} ({})\n\nThesis: {}\n\n| variant | soil model | continuous contact | partial uplift | double jump | regimes on the grid |\n|---|---|---|---|---|---|", s.title, s.fig, s.thesis);
        let mut panels: Vec<Panel> = Vec::new();
        let mut rects = Vec::new();
        let mut texts = Vec::new();
        let rows = 2 * s.variants.len();
        for rolling in [false, true] {
            let mut series = Vec::new();
            for (vi, (label, v)) in s.variants.iter().enumerate() {
                let hi = plan.variant(si, vi, rolling).eps_range().1;
                let b = bounds(si, vi, rolling)?;
                let pts = grid_of(si, vi, rolling);
                let regimes: Vec<String> = pts.iter().map(|(e, sm)| format!("{e:.2}: {}", regime_of(sm.regime).split(' ').next().unwrap_or(""))).collect();
                let up = b.uplift.unwrap_or(hi);
                let dj = b.double_jump;
                let _ = writeln!(md, "| {label} | {} | eps < {} | {} | {} | {} |", MODELS[rolling as usize].1, f3(b.uplift, hi), if b.uplift.is_some() { format!("{:.3} .. {}", up, f3(dj, hi)) } else { "-".into() }, dj.map_or(format!("none below {hi}"), |d| format!("eps > {d:.3}")), regimes.join(", "));
                let (line, marker) = variant_style(vi);
                series.push(Series::line(label.clone(), pts.iter().map(|(e, sm)| (*e, 1e3 * if sm.residual_max.is_finite() { sm.residual_max } else { sm.plastic_per_cycle })).collect(), vi).drawn(line, Some(marker)).width(if vi == 0 { 4 } else { 2 }));
                // The regime strip: one row per variant and model, top to bottom in table order.
                let (lo, _) = v.eps_range();
                let y = (rows - 1 - (2 * vi + rolling as usize)) as f64;
                let (x0, x3) = (lo.max(GRID.0), hi.min(GRID.1));
                let x1 = b.uplift.unwrap_or(x3).clamp(x0, x3);
                let x2 = dj.unwrap_or(x3).clamp(x1, x3);
                for (k, (a, z)) in [(x0, x1), (x1, x2), (x2, x3)].into_iter().enumerate() {
                    if z > a {
                        rects.push(Rect { x: (a, z), y: (y + 0.1, y + 0.9), color: figures::REGIME_COLORS[k], label: ["continuous contact", "partial uplift", "double jump"][k].into() });
                    }
                }
                texts.push((GRID.0 + 0.005, y + 0.75, format!("{label}, {}", MODELS[rolling as usize].1)));
            }
            let mut p = Panel::new(format!("plastic deformation vs eps, {} soil: {}", MODELS[rolling as usize].1, s.title), "soil plasticity parameter eps (untouched soil)", "plastic deformation, mm", series).legend(Legend::UpperRight);
            p.x_range = Some(GRID);
            panels.push(p);
        }
        for (vi, (label, _)) in s.variants.iter().enumerate() {
            let (a, b) = (bounds(si, vi, false)?, bounds(si, vi, true)?);
            let d = |x: Option<f64>, y: Option<f64>| match (x, y) {
                (Some(x), Some(y)) => format!("{:+.3}", y - x),
                _ => "-".into(),
            };
            if let (Some(x), Some(y)) = (a.double_jump, b.double_jump) {
                shifts.push(y - x);
            }
            let (hs, hr) = (plan.variant(si, vi, false).eps_range().1, plan.variant(si, vi, true).eps_range().1);
            let _ = writeln!(diffs, "| {} | {label} | {} | {} | {} | {} | {} | {} |", s.fig, f3(a.uplift, hs), f3(b.uplift, hr), d(a.uplift, b.uplift), f3(a.double_jump, hs), f3(b.double_jump, hr), d(a.double_jump, b.double_jump));
        }
        let mut strip = Panel::new(format!("regime regions in eps (from the boundary searches): {}", s.title), "soil plasticity parameter eps (untouched soil)", "", Vec::new()).legend(Legend::UpperRight);
        strip.rects = rects;
        strip.texts = texts;
        strip.hide_y_labels = true;
        strip.x_range = Some(GRID);
        // Room above the rows for the legend.
        strip.y_range = Some((0.0, rows as f64 + 3.4));
        strip.height = 130 + 26 * rows as u32;
        panels.push(strip);
        let _ = writeln!(md);
        let fig = Figure {
            path: figures::write(&opts.out.join(format!("{}-plastic-deformation-{}.png", s.fig, s.title.split(' ').take(2).collect::<Vec<_>>().join("-"))), &panels)?,
            caption: format!("{} (after the thesis's Figure {}): plastic deformation (section 5.3 measure) against the untouched soil's eps for each variant of the {} study, stationary soil (top) and rolling drum (middle; eps {:.2}..{:.2}); bottom: the regime regions of every variant on both models (green continuous contact, orange partial uplift, red double jump), from the boundary searches in the table above.", s.fig.replace("fig", "Figure "), &s.fig[3..], s.title, ROLLING.0, ROLLING.1),
        };
        md += &fig.embed();
        figs.push(fig);
    }
    let mean_shift = shifts.iter().sum::<f64>() / shifts.len().max(1) as f64;
    let _ = writeln!(md, "### Rolling against stationary: the regime boundaries\n\nMeasured on the same variants (eps of the untouched soil). The double-jump onset moves by {:+.3} in the mean ({} variants with an onset on both models; range {:+.3} .. {:+.3}). The models differ in two ways at once: the rolling drum has the continuous unloading law (Eq 2.39's anchoring at one static equilibrium has no meaning for a moving drum) and it compacts the soil it stands on during the pass. A rolling drum's cycles differ by a few percent as its patch soil changes, so its double jump also needs the f_v/2 line (|F(f_v/2)| / |F(f_v)| >= {}, fmu_compaction::regime::classify, the FMU's `regime` output).\n\n{diffs}", mean_shift, shifts.len(), shifts.iter().copied().fold(f64::INFINITY, f64::min), shifts.iter().copied().fold(f64::NEG_INFINITY, f64::max), fmu_compaction::regime::SUBHARMONIC_MIN);

    // Checked statements of section 5.3 (on the stationary model, which the thesis computed).
    let dj_of = |si: usize, pred: &dyn Fn(&Variant) -> bool| onsets.iter().find(|o| o.0 == si && !o.2 && pred(&studies[si].variants[o.1].1)).and_then(|o| o.3.double_jump);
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
    statements.push(Statement { what: "a lower unsprung (drum) mass enters double jump earlier (section 5.3.2)".into(), thesis: "yes".into(), ours: format!("-350 kg: {}, +650 kg: {}", f3(light, 0.95), f3(heavy, 0.95)), holds: match (light, heavy) { (Some(l), Some(h)) => l < h, (Some(_), None) => true, _ => false }, note: String::new() });
    let probe = |si: usize, vi: usize| grid_of(si, vi, false).into_iter().filter(|(e, _)| (0.4..=0.8 + 1e-9).contains(e)).map(|(_, sm)| sm.regime).collect::<Vec<_>>();
    let half = studies[3].variants.iter().position(|v| v.1.moment_scale < 0.75);
    if let Some(vi) = half {
        let rs = probe(3, vi);
        statements.push(Statement { what: "50% eccentric moment keeps continuous contact at intermediate soils (eps 0.4-0.8, section 5.3.2)".into(), thesis: "continuous contact".into(), ours: rs.iter().map(|r| regime_of(*r)).collect::<Vec<_>>().join(", "), holds: rs.iter().all(|r| *r == Regime::ContinuousContact), note: String::new() });
    }
    // Both the grid points and the first onset found by the boundary search (the regimes need not
    // be monotonic in eps, so the search can find a double-jump window the grid steps over).
    let larger: Vec<usize> = studies[3].variants.iter().enumerate().filter(|v| v.1.1.moment_scale > 1.0).map(|v| v.0).collect();
    let on_grid = larger.iter().all(|vi| probe(3, *vi).iter().all(|r| *r != Regime::DoubleJump && *r != Regime::Chaotic));
    let first: Vec<String> = larger.iter().map(|vi| format!("{}: {}", studies[3].variants[*vi].0, f3(onsets.iter().find(|o| o.0 == 3 && o.1 == *vi && !o.2).and_then(|o| o.3.double_jump), 0.95))).collect();
    let by_search = larger.iter().all(|vi| onsets.iter().find(|o| o.0 == 3 && o.1 == *vi && !o.2).and_then(|o| o.3.double_jump).is_none_or(|d| d > 0.8));
    statements.push(Statement {
        what: "larger eccentric moments (up to 200%) never double-jump at intermediate soils (eps 0.4-0.8, section 5.3.2)".into(),
        thesis: "never double jump".into(),
        ours: format!("grid eps 0.4-0.8: {}; first double-jump onset: {}", if on_grid { "none" } else { "found" }, first.join(", ")),
        holds: on_grid && by_search,
        note: format!("onset = first eps at which double jump (or chaos) is found scanning upward{}", if opts.quick { "; *(--quick)*: the coarse search can find a spurious early onset (200%: 0.62 with --quick, 0.873 in the full run, measured)" } else { "" }),
    });
    let regimes_ok = stat.iter().zip(&statements).all(|(_, s)| s.holds);
    let headline = format!(
        "Section 4.7 on the thesis's stationary soil: the regimes of the three Table 4-6 soils {} the thesis's (continuous contact, partial uplift, double jump); peak forces and deflections are compared in the appendix. Section 5.3 (stationary): double-jump onset of the baseline machine {} against the thesis's {want}. The rolling drum (the co-simulation default, not a thesis model) moves the double-jump onsets by {mean_shift:+.3} in eps on average over {} variants, and its section 4.7 runs differ from the stationary ones by: {}.",
        if regimes_ok { "are" } else { "are not all" },
        dj_of(4, &|v| v.f_v == f_v).map_or("not found".into(), |b| format!("{b:.3}")),
        shifts.len(),
        stat.iter().zip(&roll).map(|(a, b)| format!("eps {:.2} peak force {:+.0}%", a.eps, 100.0 * (b.peak_force / a.peak_force - 1.0))).collect::<Vec<_>>().join(", ")
    );
    Ok(Compaction { statements, figures: figs, markdown: md, headline })
}

/// One job of the section 5.3 sweeps: a variant's regime boundaries, or one grid point.
/// (study, variant, rolling drum[, eps]).
#[derive(Debug, Clone, Copy)]
enum Task {
    Bounds(usize, usize, bool),
    Point(usize, usize, bool, f64),
}

/// The eps range of Figures 5-2..5-6 (the stationary grid).
const GRID: (f64, f64) = (0.3, 0.9);
/// The rolling drum's untouched soils (the compaction path, fmu_compaction::sweep::Variant::eps_range).
const ROLLING: (f64, f64) = (0.34, 0.87);

/// Line and marker of a study's variant `i`, so that coinciding curves stay distinguishable
/// (configurations A and B of Figure 5-2 lie on top of each other).
fn variant_style(i: usize) -> (Line, Marker) {
    [(Line::Solid, Marker::Circle), (Line::Dashed, Marker::Triangle), (Line::Dotted, Marker::Square), (Line::Solid, Marker::Cross), (Line::Dashed, Marker::Square)][i % 5]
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
}

impl Sweeps {
    fn plan(inp: &Inputs, quick: bool) -> Result<Sweeps, String> {
        let th = &inp.thesis;
        let sens = th.table(&["compaction", "sensitivity"])?;
        let txt = |k: &str| sens.get(k).and_then(|v| v.as_str()).unwrap_or("").to_string();
        let groups = sweep::study_variants();
        let group = |prefix: &str| groups.iter().find(|g| g.0.contains(prefix)).map(|g| g.1.clone()).unwrap_or_default();
        let moment = fmu_compaction::Data::load().map_err(|e| e.to_string())?.machine.eccentric_moment;
        let m_d_cfg = group("drum load").first().and_then(|v| v.1.m_d).unwrap_or(3280.0);
        let mut sprung: Vec<f64> = numbers(&txt("sprung_mass")).into_iter().filter(|x| (1000.0..5000.0).contains(x)).collect();
        sprung.sort_by(f64::total_cmp);
        sprung.dedup();
        let studies = vec![
            Study { fig: "fig5-2", title: "drum static load (configurations A/B/C)", thesis: txt("drum_load"), variants: group("drum load") },
            Study { fig: "fig5-3", title: "front-axle sprung mass (drum mass fixed)", thesis: txt("sprung_mass"), variants: sprung.iter().map(|s| (format!("sprung {s:.0} kg (m_1 {:.0} kg)", s + m_d_cfg), Variant { m_1: Some(s + m_d_cfg), m_d: Some(m_d_cfg), ..Variant::default() })).collect() },
            Study { fig: "fig5-4", title: "drum unsprung mass", thesis: txt("unsprung_mass"), variants: group("unsprung") },
            // Every entry names its moment in kg m (the library's labels give it for some only).
            Study { fig: "fig5-5", title: "eccentric moment", thesis: txt("eccentric_moment"), variants: group("eccentric").into_iter().map(|(_, v)| (format!("{:.0}% ({:.2} kg m)", 100.0 * v.moment_scale, moment * v.moment_scale), v)).collect() },
            Study { fig: "fig5-6", title: "vibrator frequency", thesis: txt("frequency"), variants: group("frequency") },
        ];
        let sim = SimOptions { duration: if quick { 1.5 } else { 3.0 }, ..SimOptions::default() };
        let grid: Vec<f64> = if quick { (0..7).map(|i| 0.3 + 0.1 * i as f64).collect() } else { (0..13).map(|i| 0.3 + 0.05 * i as f64).collect() };
        let tol = if quick { 0.02 } else { 0.005 };
        let mut tasks = Vec::new();
        for (si, s) in studies.iter().enumerate() {
            for rolling in [false, true] {
                for vi in 0..s.variants.len() {
                    tasks.push(Task::Bounds(si, vi, rolling));
                    for &e in grid.iter().filter(|e| !rolling || (ROLLING.0..=ROLLING.1).contains(*e)) {
                        tasks.push(Task::Point(si, vi, rolling, e));
                    }
                }
            }
        }
        Ok(Sweeps { studies, tasks, sim, tol })
    }

    /// Variant `vi` of study `si` on the stationary soil or as the rolling drum.
    fn variant(&self, si: usize, vi: usize, rolling: bool) -> Variant {
        Variant { rolling, ..self.studies[si].variants[vi].1 }
    }

    /// Every input of every job, one line each: shards of different job lists (another thesis
    /// file, `--quick` or not, changed variants) cannot be merged.
    fn fingerprint(&self) -> String {
        let lines: Vec<String> = self
            .tasks
            .iter()
            .map(|t| {
                let (si, vi, rolling, what) = match *t {
                    Task::Bounds(si, vi, r) => (si, vi, r, format!("boundaries to {:?}", self.tol)),
                    Task::Point(si, vi, r, e) => (si, vi, r, format!("eps {e:?}")),
                };
                let (label, v) = (&self.studies[si].variants[vi].0, self.variant(si, vi, rolling));
                format!("{} {label} {v:?} {what} {:?}", self.studies[si].fig, self.sim)
            })
            .collect();
        cosim::shard::fingerprint(lines.iter().map(|l| l.as_str()))
    }

    fn job(&self, i: usize) -> Result<SweepResult, String> {
        Ok(match self.tasks[i] {
            Task::Bounds(si, vi, rolling) => {
                let b = sweep::boundaries(&self.variant(si, vi, rolling), self.tol, self.sim)?;
                SweepResult::Bounds { uplift: b.uplift, double_jump: b.double_jump }
            }
            Task::Point(si, vi, rolling, e) => SweepResult::Point(sweep::run(&self.variant(si, vi, rolling), e, self.sim)?),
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
        plan.tasks.retain(|t| matches!(t, Task::Point(0, 0, _, _)) || matches!(t, Task::Bounds(4, 0, true)));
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
