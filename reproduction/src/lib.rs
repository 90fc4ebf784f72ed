//! `harness reproduce`: the thesis's tables, studies and conclusions from our models, side by
//! side with the published values (reference/thesis-tables.toml, embedded),
//! written to `results/REPRODUCTION.md` with PNG figures.
//!
//! - [`thesis`], the reference file
//! - [`linear`], frequency-domain figures (a, a_w) of the ride library
//! - [`tables`], Tables 4-2..4-5 and 5-1..5-8
//! - [`explain`], the measured reason of each deviation outside tolerance
//! - [`compaction`], section 4.7 through the Compaction FMU, section 5.3 sweeps
//! - [`cross_check`], the transit tables co-simulated through Ride.fmu and Seat.fmu
//! - [`figures`], PNGs
//! - [`report`], REPRODUCTION.md
//! - [`scenarios`], the tables' set-ups as harness scenarios
//! - [`calibrate`], the joint calibration of the omitted parameters (`--calibrate`)
//! - [`user_calibration`], a user's own machine fitted to their measurements (`harness calibrate`)

pub mod calibrate;
pub mod compaction;
pub mod cross_check;
pub mod explain;
pub mod figures;
pub mod linear;
pub mod report;
pub mod scenarios;
pub mod tables;
pub mod thesis;
pub mod user_calibration;

use report::Statement;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use tables::{Inputs, Table};

/// What `harness reproduce` is asked to do.
#[derive(Debug, Clone)]
pub struct Options {
    /// Results folder (created).
    pub out: PathBuf,
    /// Shorter compaction runs and coarser sweeps (under a minute).
    pub quick: bool,
    pub progress: bool,
    /// Skip the compaction co-simulations and sweeps (tests of the linear tables).
    pub linear_only: bool,
    /// Take the section 5.3 sweep results from these shard files (`--merge`, written by
    /// `--shard k/N`) instead of computing them: the same report as the unsharded run.
    pub merge: Vec<PathBuf>,
}

/// What was computed and where it went.
pub struct Outcome {
    pub tables: Vec<Table>,
    pub statements: Vec<Statement>,
    pub report: PathBuf,
    pub figures: Vec<PathBuf>,
    pub summary: String,
}

impl Outcome {
    /// Every target the reproduction misses, one line each: a model table above the rms target
    /// or with cells outside tolerance, a checked statement that does not hold (`--strict`).
    pub fn missed(&self) -> Vec<String> {
        let mut out = Vec::new();
        for t in self.tables.iter().filter(|t| t.target) {
            let rms = t.rms_log().unwrap_or(f64::NAN);
            if !(rms <= report::RMS_LOG_TARGET) || t.failures() > 0 {
                out.push(format!("Table {}: rms ln(ours/thesis) {rms:.3} (target {}), {} cells outside tolerance", t.id, report::RMS_LOG_TARGET, t.failures()));
            }
        }
        for s in self.statements.iter().filter(|s| !s.holds) {
            out.push(format!("statement does not hold: {} (thesis {}, ours {})", s.what, s.thesis, s.ours));
        }
        out
    }
}

/// The checkout this binary was built from: only `--calibrate`, which rewrites the committed
/// data (fmu-ride/data/calibration.toml, harness/scenarios), needs it.
pub fn checkout() -> Result<PathBuf, String> {
    let here = Path::new(env!("CARGO_MANIFEST_DIR"));
    let root = here.parent().map_or_else(|| here.to_path_buf(), Path::to_path_buf);
    if root.join("fmu-ride").join("data").join("calibration.toml").is_file() {
        Ok(root)
    } else {
        Err(format!("--calibrate rewrites the committed parameter data of the checkout this harness was built from ({}), which is not there: run it from a build of the repository", root.display()))
    }
}

/// Every linear table with the reasons for its deviations filled in.
pub fn linear_tables(inp: &Inputs) -> Result<Vec<Table>, String> {
    use fmu_ride::params::Machine;
    let mut t = Vec::new();
    for m in Machine::all() {
        t.push(tables::modes(inp, m)?);
    }
    for m in Machine::all() {
        t.push(tables::transit(inp, m)?);
    }
    t.push(tables::operating(inp, true)?);
    t.extend(tables::sensitivity(inp)?);
    explain::reasons(inp, &mut t)?;
    Ok(t)
}

fn cell(tables: &[Table], id: &str, label: &str) -> Result<(f64, f64), String> {
    let t = tables.iter().find(|t| t.id == id).ok_or_else(|| format!("no Table {id}"))?;
    let r = t.rows.iter().find(|r| r.label == label).ok_or_else(|| format!("Table {id} has no row `{label}`"))?;
    Ok((r.thesis, r.ours.ok_or_else(|| format!("Table {id} row `{label}` not computed"))?))
}

/// Section 6.2 as checked statements, from the Table 5-2 and 5-4 cells ("nearly" read as within
/// 10 percentage points of the stated reduction).
pub fn conclusions(inp: &Inputs, tables: &[Table]) -> Result<Vec<Statement>, String> {
    let th = &inp.thesis;
    let mut out = Vec::new();
    let band = 0.10;
    let pneu = th.text(&["conclusions", "pneumatic_drum_suspension"])?;
    let stated = thesis::numbers(&pneu);
    let keys: Vec<String> = th.table(&["sensitivity", "drum_mounts"])?.keys().cloned().collect();
    let soft = keys.iter().find(|k| k.contains("k_d = k_t")).ok_or("Table 5-2 has no pneumatic-suspension column")?;
    let nominal = keys.iter().find(|k| thesis::first_number(k) == Some(1.0)).ok_or("Table 5-2 has no nominal column")?;
    for (k, axis) in [(0, "vertical"), (1, "pitch")] {
        let (t_soft, o_soft) = cell(tables, "5-2", &format!("{soft} k_d/c_d {axis} a_w"))?;
        let (t_nom, o_nom) = cell(tables, "5-2", &format!("{nominal} k_d/c_d {axis} a_w"))?;
        let want = -stated[k] / 100.0;
        let ours = o_soft / o_nom - 1.0;
        out.push(Statement {
            what: format!("pneumatic drum suspension (k_d = k_t, c_d = c_t) reduces the weighted {axis} acceleration at the operator platform by about {}%", stated[k]),
            thesis: format!("{} (its Table 5-2: {})", report::pct(want), report::pct(t_soft / t_nom - 1.0)),
            ours: report::pct(ours),
            holds: (ours - want).abs() <= band,
            note: format!("a_w {o_soft:.2} vs {o_nom:.2}"),
        });
    }
    let seat = th.text(&["conclusions", "suspension_seat"])?;
    let n = thesis::numbers(&seat); // [f1, reduction1, f2, reduction2]
    let skeys: Vec<String> = th.table(&["sensitivity", "seat"])?.keys().cloned().collect();
    let nom = skeys.iter().find(|k| thesis::numbers(k).len() < 2).ok_or("Table 5-4 has no nominal seat")?;
    for pair in n.chunks(2) {
        let [f, red] = pair else { continue };
        let key = skeys.iter().find(|k| thesis::first_number(k) == Some(*f)).ok_or_else(|| format!("Table 5-4 has no {f} Hz seat"))?;
        let (t_s, o_s) = cell(tables, "5-4", &format!("{key} vertical a_w"))?;
        let (t_n, o_n) = cell(tables, "5-4", &format!("{nom} vertical a_w"))?;
        let want = -red / 100.0;
        let ours = o_s / o_n - 1.0;
        out.push(Statement {
            what: format!("a {f} Hz suspension seat cuts the weighted vertical acceleration at the seat by nearly {red}%"),
            thesis: format!("{} (its Table 5-4: {})", report::pct(want), report::pct(t_s / t_n - 1.0)),
            ours: report::pct(ours),
            holds: (ours - want).abs() <= band,
            note: format!("a_w {o_s:.2} vs {o_n:.2} (linear seat model with the seat FMU's Eqs 5.4-5.5)"),
        });
    }
    Ok(out)
}

/// Where the committed calibration lives (rewritten by `harness reproduce --calibrate`).
pub fn calibration_file() -> Result<PathBuf, String> {
    Ok(checkout()?.join("fmu-ride").join("data").join("calibration.toml"))
}

/// The joint calibration's settings (starts incl. the identified point, evaluations per local
/// search, seed) and its command line.
pub fn calibration_settings(quick: bool) -> (usize, usize, u64, String) {
    let (starts, evals, seed) = if quick { (2, 400, 2631) } else { (4, 6000, 2631) };
    (starts, evals, seed, format!("harness reproduce --calibrate{}", if quick { " --quick" } else { "" }))
}

/// The header line of a written calibration: its objective and per-table rms.
pub fn calibration_summary(fit: &calibrate::Fit) -> String {
    let rms = fit.tables.iter().map(|x| format!("{} {}", x.id, x.rms_log().map_or("-".into(), |r| format!("{r:.3}")))).collect::<Vec<_>>().join(", ");
    format!("Objective {:.5} (frequency identification alone: {:.5}); rms ln(ours/thesis) per table: {rms}.", fit.objective, fit.identified_objective)
}

/// `harness reproduce --calibrate`: fits the joint calibration on the frequency identification
/// and writes `fmu-ride/data/calibration.toml`. The FMUs and the harness embed that file, so
/// the reproduction with the new set is the next `scripts/reproduce.sh` (which rebuilds them).
/// With `out`, writes there instead and leaves the committed file and the scenarios alone.
pub fn calibrate(quick: bool, out: Option<&Path>) -> Result<String, String> {
    let base = Inputs::identified(thesis::Thesis::embedded()?)?;
    let (starts, evals, seed, cmd) = calibration_settings(quick);
    let fit = calibrate::calibrate(&base, starts, evals, seed, &cmd)?;
    let summary = calibration_summary(&fit);
    let file = match out {
        Some(f) => f.to_path_buf(),
        None => calibration_file()?,
    };
    std::fs::write(&file, fit.calibration.to_toml(&summary)).map_err(|e| format!("{}: {e}", file.display()))?;
    if out.is_some() {
        return Ok(format!("{summary}\nwrote {} (fmu-ride/data/calibration.toml and the scenarios are left as they are)", file.display()));
    }
    let x = |name: &str| fmu_ride::calibration::UNKNOWNS.iter().position(|u| u.name == name).map(|i| fit.calibration.x[i]).unwrap_or(f64::NAN);
    let mut rewritten = Vec::new();
    let dir = checkout()?.join("harness").join("scenarios");
    // The table scenarios are written whole; the cushion pass below leaves them out.
    for (name, text) in scenarios::table_scenarios(&fit.inputs)? {
        let path = dir.join(name);
        std::fs::write(&path, text).map_err(|e| format!("{}: {e}", path.display()))?;
        rewritten.push(path.display().to_string());
    }
    let selections = dir.join("selections");
    let files = [&dir, &selections].into_iter().map(|d| std::fs::read_dir(d).map_err(|e| format!("{}: {e}", d.display()))).collect::<Result<Vec<_>, _>>()?;
    for entry in files.into_iter().flatten() {
        let path = entry.map_err(|e| e.to_string())?.path();
        if path.extension().is_some_and(|e| e == "toml") && !scenarios::written_whole(&path) {
            let text = std::fs::read_to_string(&path).map_err(|e| format!("{}: {e}", path.display()))?;
            let new = with_adopted_cushion(&text, fit.inputs.s6.k_h, fit.inputs.s6.c_h, x("f_h"), x("zeta_h"));
            if new != text {
                std::fs::write(&path, new).map_err(|e| format!("{}: {e}", path.display()))?;
                rewritten.push(path.display().to_string());
            }
        }
    }
    Ok(format!("{summary}\nwrote {}{}\nThe FMUs and the harness embed it: `bash scripts/reproduce.sh` rebuilds them and reproduces with it; `cargo run --release -p fmu-ride --bin identify-ride -- --report-only` refreshes fmu-ride/MODAL.md.", file.display(), rewritten.iter().map(|p| format!("\nwrote the adopted excitation and cushion into {p}")).collect::<String>()))
}

/// The shipped scenarios' copy of the adopted vehicle cushion (Seat.fmu's `k_h`, `c_h` and the
/// comment above them) set to these values; lines of any other shape are left as they are.
/// `--calibrate` rewrites the scenarios with it; a test keeps them equal to fmu-ride's data.
pub fn with_adopted_cushion(text: &str, k_h: f64, c_h: f64, f_h: f64, zeta_h: f64) -> String {
    let mut out = String::with_capacity(text.len());
    // The comment's zeta_h sits on the line after its f_h.
    let mut after_f_h = false;
    for line in text.split_inclusive('\n') {
        let body = line.trim_end_matches('\n');
        let zeta_line = std::mem::take(&mut after_f_h);
        let (k, c) = (body.find("k_h = "), body.find(", c_h = "));
        let (f, z) = (body.find("f_h = "), body.find(" Hz, zeta_h ="));
        match (k, c, f, z) {
            (Some(k), Some(c), _, _) if body.starts_with("parameters = {") && k < c && body.ends_with(" }") => {
                out += &format!("{}k_h = {k_h:?}, c_h = {c_h:?} }}", &body[..k]);
            }
            (_, _, Some(f), Some(z)) if body.starts_with('#') && f < z => {
                out += &format!("{}f_h = {f_h:.3}{}", &body[..f], &body[z..]);
                after_f_h = true;
            }
            _ => match body.strip_prefix("# ").filter(|_| zeta_line).and_then(|r| r.find(", calibrated").map(|i| &r[i..])) {
                Some(rest) => out += &format!("# {zeta_h:.3}{rest}"),
                None => out += body,
            },
        }
        out += &line[body.len()..];
    }
    out
}

/// The joint calibration the tables use: what it fitted, what it bought over the frequency
/// identification alone, and what each table reaches when fitted alone.
fn calibration_section(base: &Inputs, fit: &calibrate::Fit, tables: &[Table], summary: &mut String) -> Result<(String, String), String> {
    let c = &fit.calibration;
    let mut md = String::from("## Joint calibration of the omitted parameters\n\n");
    let met = tables.iter().filter(|t| t.target).all(|t| t.rms_log().is_none_or(|r| r <= report::RMS_LOG_TARGET));
    let cells_ok = tables.iter().filter(|t| t.target).all(|t| t.failures() == 0);
    let _ = writeln!(md, "Fitted by `{}` ({} local starts incl. the identified point and one global start (differential evolution, then the local search), seed {}, {} objective evaluations on a coarser integration grid; the tables are evaluated at full resolution) and committed in `fmu-ride/data/calibration.toml`, which fmu-ride applies on top of its frequency identification: it is the parameter set of the FMUs and of every table in this report. Objective {:.4}; with the frequency identification alone (nominal levels, sensors at the c.g.) {:.4}. One value serves both machines where Table 4-1 gives them the same part (operator station and its mounts, seat, drum and its mounts, tires, instruments; section 3.2), a value per machine where they differ (engine and its mounts, rear frame and body c.g., axle load, the track each drove on: the unknowns ending in 4 or 6); Table 5-4 (the seat rows, on Table 4-1's softer cushion) is in the objective too, as the only table that isolates the cushion damping, but not among the nine tables of the rms target; the objective holds every natural frequency, z_h included, within a {}% band wherever it can (a steep penalty from 2.5%).\n", c.command, c.starts, c.seed, c.evaluations, fit.objective, fit.identified_objective, 100.0 * calibrate::MODE_BAND);
    md += &calibrate::markdown(c, &calibrate::identified_point(base));
    let _ = writeln!(md, "\nTarget (rms ln <= {} in every model table, every cell within tolerance): {}.\n", report::RMS_LOG_TARGET, if met && cells_ok { "**met**" } else { "**not met**; what keeps each cell out is in its reason, and the per-table fits below show which tables cannot reach the target even alone, with the natural frequencies held in their band or not" });
    let _ = writeln!(md, "With the frequency identification alone (for comparison):\n\n{}", report::summary(&fit.identified_tables, &fit.tables.iter().map(|t| t.id).collect::<Vec<_>>()));
    // The cushion contradiction, measured: the same calibration with Table 4-1's printed k_h.
    let printed = base.thesis.f64(&["vehicle", "6cyl", "k_h_z"])?;
    let mut x = c.x.clone();
    let i = fmu_ride::calibration::UNKNOWNS.iter().position(|u| u.name == "f_h").ok_or("no f_h unknown")?;
    x[i] = (printed / base.s6.m_h).sqrt() / (2.0 * std::f64::consts::PI);
    let soft = calibrate::target_tables(&base.calibrated(&x))?;
    let _ = writeln!(md, "The same calibration with Table 4-1's printed cushion k_h = {printed} N/m (f_h = {:.2} Hz instead of {:.2} Hz), the other reading of the cushion contradiction (objective {:.3} instead of {:.3}):\n\n{}", x[i], c.x[i], calibrate::objective_of(&soft), fit.objective, report::summary(&soft, &fit.tables.iter().map(|t| t.id).collect::<Vec<_>>()));
    if !c.alone.is_empty() {
        let _ = writeln!(md, "Each model table's lowest rms ln(ours/thesis) alone: two relaxations of the joint problem (the other tables and the cell tolerances ignored; the same unknowns and bounds), searched globally (differential evolution over the whole bounded space with the joint optimum among its members, twice the joint start's budget, then the local search from its best; coarse grid). *Modes ignored*: the natural-frequency band ignored too. *Modes held*: every natural frequency of Tables 4-2/4-3 held within the 3% band, or within its deviation in the joint fit where that is wider (the 4cyl engine's, which no parameter set places), as the joint fit holds them. A table above {} here cannot meet the target jointly either, as far as this search finds: no parameter set within the bounds (and, for the held column, the modes' band) brings it there even at the cost of every other table; the modes-ignored optima pay for it with natural frequencies far out of band (the occupant mode z_h among them).\n\n| table | joint fit | lowest alone, modes ignored | lowest alone, modes held | reachable alone (modes ignored) |\n|---|---|---|---|---|", report::RMS_LOG_TARGET);
        let mut limits = String::new();
        for a in c.alone.iter().filter(|a| !a.modes_held) {
            let joint = tables.iter().find(|x| x.id == a.table).and_then(|x| x.rms_log()).unwrap_or(f64::NAN);
            let reachable = a.rms <= report::RMS_LOG_TARGET;
            let held = c.alone.iter().find(|h| h.modes_held && h.table == a.table).map_or("-".to_string(), |h| format!("{:.3}", h.rms));
            let _ = writeln!(md, "| {} | {joint:.3} | {:.3} | {held} | {} |", a.table, a.rms, if reachable { "yes" } else { "**no**" });
            if !reachable {
                // What still keeps it above the target at its own best point (full resolution).
                let t = calibrate::single_table(&base.calibrated(&a.x), &a.table)?;
                let mut dev: Vec<(f64, &str)> = t.rows.iter().filter_map(|r| r.ours.filter(|o| *o > 0.0).map(|o| ((o / r.thesis).ln(), r.label.as_str()))).collect();
                dev.sort_by(|x, y| y.0.abs().total_cmp(&x.0.abs()));
                let worst: Vec<String> = dev.iter().take(4).map(|(d, l)| format!("{l} {:+.0}%", 100.0 * d.exp_m1())).collect();
                let _ = writeln!(limits, "- Table {} at its own best point (rms {:.3} at full resolution; {} of {} cells outside tolerance), largest deviations: {}.", a.table, t.rms_log().unwrap_or(f64::NAN), t.failures(), t.rows.len(), worst.join(", "));
            }
        }
        if !limits.is_empty() {
            let _ = writeln!(md, "\nWhat keeps a table above the target even alone (its best point's vector is in `calibration.toml`, [alone]):\n\n{limits}");
        }
        // The trade: every table at each table's own best point with the modes held.
        let held: Vec<&fmu_ride::calibration::Alone> = c.alone.iter().filter(|a| a.modes_held).collect();
        if !held.is_empty() {
            let ids: Vec<&str> = tables.iter().filter(|t| t.target).map(|t| t.id).collect();
            let _ = writeln!(md, "\nWhat each table's own best (modes held) costs the others: every target table's rms at that point (full resolution; the joint fit's row first).\n\n| point | {} |\n|---|{}", ids.join(" | "), "---|".repeat(ids.len()));
            let row = |ts: &[Table]| ids.iter().map(|id| ts.iter().find(|t| t.id == *id).and_then(|t| t.rms_log()).map_or("-".into(), |r| format!("{r:.3}"))).collect::<Vec<String>>().join(" | ");
            let _ = writeln!(md, "| joint fit | {} |", row(tables));
            for h in held {
                let _ = writeln!(md, "| best for {} | {} |", h.table, row(&calibrate::target_tables(&base.calibrated(&h.x))?));
            }
        }
        let _ = writeln!(md);
    }
    let _ = writeln!(summary, "  joint calibration: objective {:.3} (frequency identification alone {:.3}); target {}", fit.objective, fit.identified_objective, if met && cells_ok { "met" } else { "not met" });
    let top = format!("objective {:.3} (frequency identification alone {:.3}); target {}.", fit.objective, fit.identified_objective, if met && cells_ok { "met" } else { "not met: the per-table fits alone (section \"Joint calibration\") show which tables cannot reach it within the bounds" });
    Ok((md, top))
}

/// Runs the whole reproduction and writes the report and figures into `opts.out`.
pub fn run(opts: &Options) -> Result<Outcome, String> {
    let thesis = thesis::Thesis::embedded()?;
    std::fs::create_dir_all(&opts.out).map_err(|e| format!("cannot create the results folder {}: {e}", opts.out.display()))?;
    // Scratch system files live in the system's temp folder (removed on return), never in a build tree.
    let scratch = tempfile::Builder::new().prefix("harness-reproduce-").tempdir().map_err(|e| format!("cannot create a scratch folder: {e}"))?;
    let repo = scratch.path();
    let base = Inputs::identified(thesis)?;
    let fit = calibrate::score(&base, fmu_ride::calibration::Calibration::committed()?)?;
    let inp = fit.inputs.clone();
    let tables = linear_tables(&inp)?;
    let mut statements = conclusions(&inp, &tables)?;
    let linear_figures = figures::linear(&inp, &opts.out)?;
    let comp = if opts.linear_only { None } else { Some(compaction::run(&inp, repo, opts)?) };
    let cosim_md = if opts.linear_only {
        String::new()
    } else {
        let (m, st) = cross_check::run(&inp, repo, opts.quick)?;
        statements.extend(st);
        m
    };
    if let Some(c) = &comp {
        statements.extend(c.statements.clone());
    }
    let figures: Vec<PathBuf> = linear_figures.iter().chain(comp.iter().flat_map(|c| &c.figures)).map(|f| f.path.clone()).collect();
    // The tables the calibration's objective contains (the nine target tables and Table 5-4).
    let fitted: Vec<&str> = fit.tables.iter().map(|t| t.id).collect();

    let mut summary_lines = String::new();
    let mut md = String::new();
    let _ = writeln!(md, "# Reproduction of the thesis's results\n\nGenerated by `harness reproduce{}` from the committed parameter data (`fmu-ride/data/*.toml`, `fmu-compaction/data`), the thesis values in `reference/thesis-tables.toml`. Do not edit by hand. A one-page summary comes first; the appendix has every table, cell, reason and figure.\n", if opts.quick { " --quick" } else { "" });
    let (cal_md, cal_top) = calibration_section(&base, &fit, &tables, &mut summary_lines)?;
    md += &report::front_page(&tables, &fitted, &statements, &format!("With the adopted parameter set (fmu-ride's frequency identification and its joint calibration): {cal_top}"), comp.as_ref().map_or("", |c| c.headline.as_str()), opts.quick);
    let _ = writeln!(md, "# Appendix\n\nContents: tolerances; the checked statements; what is identified from what; the co-simulation cross-check; every table with its figures; compaction (section 4.7 and the section 5.3 sweeps, stationary and rolling); the joint calibration; the list of figures.\n");
    let _ = writeln!(md, "## Tolerances\n\nVertical and pitch cells within 15%, fore-aft cells within 30%, per-table rms of ln(ours/thesis) at most {} over the nine model tables 4-2, 4-3, 4-4, 4-5, 5-1, 5-2, 5-3, 5-5, 5-6 (the target). Deviations are measured and explained, not tuned away: the parameters the thesis omits are fmu-ride's identification from the natural frequencies refined by the joint calibration on the published tables, both reproducible commands (see \"What is identified from what\" and \"Joint calibration\").\n", report::RMS_LOG_TARGET);
    let _ = writeln!(md, "## Section 6.2 conclusions and compaction findings as checked statements\n\n{}", report::statements(&statements));
    let _ = writeln!(md, "{}", explain::identification(&inp, &tables)?);
    let (probes, base_mode) = explain::probes(&inp)?;
    let _ = writeln!(md, "{}", explain::probe_table(&inp, &tables, &probes, base_mode));
    md += &cosim_md;
    let _ = writeln!(md, "## Tables\n");
    for t in &tables {
        md += &report::table(t);
        // The transit PSDs (Figures 4-3..4-6) under the transit table of their machine.
        for f in linear_figures.iter().filter(|f| f.caption.contains(&format!("cells of Table {}.", t.id))) {
            md += &f.embed();
        }
    }
    if let Some(c) = &comp {
        md += &c.markdown;
    }
    md += &cal_md;
    let _ = writeln!(md, "## Figures\n");
    for f in linear_figures.iter().chain(comp.iter().flat_map(|c| &c.figures)) {
        let name = f.path.file_name().map_or(String::new(), |n| n.to_string_lossy().into_owned());
        let _ = writeln!(md, "- [{name}]({name}): {}", f.caption);
    }
    let report_path = opts.out.join("REPRODUCTION.md");
    std::fs::write(&report_path, &md).map_err(|e| format!("cannot write {}: {e}", report_path.display()))?;

    let mut summary = String::new();
    let _ = writeln!(summary, "Reproduction of the thesis ({} tables, {} statements):", tables.len(), statements.len());
    for t in &tables {
        let _ = writeln!(summary, "  Table {:<4} rms ln(ours/thesis) {:>6}  {:>2}/{:<3} cells outside tolerance{}", t.id, t.rms_log().map_or("-".into(), |x| format!("{x:.3}")), t.failures(), t.rows.len(), match report::role(t, &fitted) { "target (fitted)" => String::new(), r => format!("  ({r})") });
    }
    let holds = statements.iter().filter(|s| s.holds).count();
    let _ = writeln!(summary, "  statements: {holds} of {} hold", statements.len());
    summary += &summary_lines;
    let _ = writeln!(summary, "report:  {}\nfigures: {} PNG files in {}", report_path.display(), figures.len(), opts.out.display());
    Ok(Outcome { tables, statements, report: report_path, figures, summary })
}
