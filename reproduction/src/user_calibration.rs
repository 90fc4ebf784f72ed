//! `harness calibrate`: fits chosen ride parameters of a user's own machine (a data file in the
//! schema of `fmu-ride/data/*.toml`) to measured natural frequencies, damping ratios and
//! acceleration rms cells (an output's overall rms under a stated road and speed), with the
//! frequency-domain library (modes, Eqs 4.4-4.7; rms, Eqs 4.12-4.17 and 5.1) and the seeded
//! global search of the thesis calibration. It writes a parameter file: Ride.fmu start values
//! with the provenance of the fit, which a system file takes as an instance's `parameter_file`.
//! The targets format is documented key by key in harness/README.md.

use crate::calibrate::{differential_evolution, nelder_mead};
use cosim::source::TerrainSpec;
use fmu_ride::analysis::{SeatLinear, Vehicle};
use fmu_ride::assembly::{Coord, Variant};
use fmu_ride::identify::{LABELS, labelled_modes};
use fmu_ride::params::{DataFile, PARAMS, RideParams};
use fmu_terrain::spectrum::Spectrum;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::fmt::Write as _;
use std::path::Path;

/// Ride.fmu's chassis acceleration outputs a target can name (`<point>.a`; the point is the
/// analysis sensor of the same name). The thesis's `sensor.*` outputs are left out: their
/// placement is the thesis machines' calibration, not the user's.
pub const OUTPUTS: [&str; 14] = [
    "ff.z", "ff.x", "axle.z", "body.z", "body.x", "body.phi", "engine.z", "engine.x", "engine.phi", "cab.z", "cab.x", "cab.phi", "floor.z", "floor.x",
];

/// Default band of an rms cell (Hz): the band of Tables 4-4/4-5.
pub const DEFAULT_BAND: [f64; 2] = [0.5, 20.0];
/// Intervals of the rms integration (log grid, Simpson): the report's resolution, which
/// resolves the lightly damped peaks. The global search runs on a grid [`COARSE`] times coarser;
/// the polish and the reported residuals on this one.
pub const GRID: usize = 2000;
const COARSE: usize = 10;
/// Default budget of the global search: this many model evaluations per unknown, at least
/// [`MIN_EVALUATIONS`]; the local descents take up to a quarter of it each.
pub const EVALUATIONS_PER_UNKNOWN: usize = 300;
pub const MIN_EVALUATIONS: usize = 600;

/// Default bounds of an unknown without `min`/`max`: a factor of 2 about the machine file's
/// value for a quantity that cannot be negative, +-0.5 m about it for a signed length.
const DEFAULT_FACTOR: f64 = 2.0;
const DEFAULT_SPAN_M: f64 = 0.5;

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TargetsFile {
    dof: Option<i32>,
    seed: Option<u64>,
    evaluations: Option<usize>,
    unknowns: BTreeMap<String, BoundSpec>,
    #[serde(default)]
    modes: Vec<ModeSpec>,
    #[serde(default)]
    rms: Vec<RmsSpec>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct BoundSpec {
    min: Option<f64>,
    max: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct ModeSpec {
    mode: String,
    f_n: f64,
    zeta: Option<f64>,
    weight: Option<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RmsSpec {
    output: String,
    value: f64,
    excitation: TerrainSpec,
    band_hz: Option<[f64; 2]>,
    weight: Option<f64>,
}

/// A fitted parameter and its search interval.
#[derive(Debug, Clone)]
pub struct Unknown {
    pub name: String,
    pub min: f64,
    pub max: f64,
    /// The machine file's value (the search's first member, clamped into the interval).
    pub start: f64,
}

impl Unknown {
    /// Positive intervals are searched on a log scale, so a stiffness's decades weigh alike.
    fn log(&self) -> bool {
        self.min > 0.0
    }
    fn value(&self, u: f64) -> f64 {
        let u = u.clamp(0.0, 1.0);
        if self.log() { self.min * (self.max / self.min).powf(u) } else { self.min + u * (self.max - self.min) }
    }
    fn unit(&self, x: f64) -> f64 {
        let x = x.clamp(self.min, self.max);
        if self.log() { (x / self.min).ln() / (self.max / self.min).ln() } else { (x - self.min) / (self.max - self.min) }
    }
}

/// A measured mode: natural frequency and optionally its damping ratio.
#[derive(Debug, Clone)]
pub struct ModeTarget {
    pub label: Coord,
    pub f_n: f64,
    pub zeta: Option<f64>,
    pub weight: f64,
}

/// A measured rms cell.
#[derive(Debug, Clone)]
pub struct RmsTarget {
    /// The Ride.fmu output, e.g. `cab.z.a`.
    pub output: String,
    /// Its analysis sensor (`cab.z`).
    pub sensor: &'static str,
    pub value: f64,
    pub spectrum: Spectrum,
    /// m/s
    pub speed: f64,
    pub band: [f64; 2],
    pub weight: f64,
    /// The excitation as written (for the residual table).
    pub excitation: String,
}

/// A user's calibration problem: the machine, the targets and where they came from.
#[derive(Debug, Clone)]
pub struct Problem {
    pub machine: DataFile,
    pub base: RideParams,
    pub seat: SeatLinear,
    pub variant: Variant,
    pub seed: u64,
    pub evaluations: usize,
    pub unknowns: Vec<Unknown>,
    pub modes: Vec<ModeTarget>,
    pub rms: Vec<RmsTarget>,
    pub machine_file: String,
    pub targets_file: String,
    /// SHA-1 of the two files' bytes (`sha1sum` prints the same).
    pub machine_sha1: String,
    pub targets_sha1: String,
}

fn num_ok(x: f64) -> bool {
    x.is_finite()
}

/// The sensor name of a Ride.fmu acceleration output.
fn sensor_of(output: &str) -> Option<&'static str> {
    let point = output.strip_suffix(".a")?;
    OUTPUTS.iter().copied().find(|p| *p == point)
}

/// The spectrum and speed of a target's excitation, with the harness terrain signal's keys and
/// meaning (`cosim::source::TerrainSpec`): only the keys that shape the PSD are accepted.
fn excitation(spec: &TerrainSpec, at: &str) -> Result<(Spectrum, f64, String), String> {
    let realisation = [
        ("seed", spec.seed.is_some()),
        ("wheelbase", spec.wheelbase.is_some()),
        ("x_start", spec.x_start.is_some()),
        ("n_min", spec.n_min.is_some()),
        ("n_max", spec.n_max.is_some()),
        ("length", spec.length.is_some()),
        ("plank_position", spec.plank_position.is_some()),
        ("plank_height", spec.plank_height.is_some()),
        ("plank_length", spec.plank_length.is_some()),
        ("plank_edge", spec.plank_edge.is_some()),
    ];
    if let Some((k, _)) = realisation.iter().find(|r| r.1) {
        return Err(format!(
            "{at}.excitation.{k}: not a key of a target's excitation (it shapes a time record, not the PSD; the wheelbase delay is the machine's l_d + l_t). Allowed: profile, speed_kmh or speed, psd_scale, custom_n0, custom_s0, custom_w1, custom_w2"
        ));
    }
    if spec.speed.is_none() && spec.speed_kmh.is_none() {
        return Err(format!("{at}.excitation: give speed_kmh (or speed, m/s): the rms depends on it"));
    }
    let model = spec.model(&format!("{at}.excitation")).map_err(|e| e.replace("signal '", "'"))?;
    let speed = model.speed;
    if !(num_ok(speed) && speed > 0.0 && speed <= 100.0) {
        return Err(format!("{at}.excitation: speed {speed} m/s must be in (0, 100]"));
    }
    let spectrum = model
        .spectrum()
        .map_err(|e| format!("{at}.excitation: {e}"))?
        .ok_or_else(|| format!("{at}.excitation.profile = \"plank\": a single obstacle has no PSD; use track, iso-A .. iso-H or two-slope"))?;
    let text = format!("{} at {:.3} km/h{}", spec.profile, speed * 3.6, spec.psd_scale.map_or(String::new(), |s| format!(", psd_scale {s}")));
    Ok((spectrum, speed, text))
}

fn sha1_hex(bytes: &[u8]) -> String {
    sha1_smol::Sha1::from(bytes).digest().to_string()
}

impl Problem {
    /// Reads the two files; every message names the file and the key at fault.
    pub fn load(machine: &Path, targets: &Path) -> Result<Problem, String> {
        let read = |p: &Path| std::fs::read_to_string(p).map_err(|e| format!("{}: {e}", p.display()));
        Self::parse(&read(machine)?, &machine.display().to_string(), &read(targets)?, &targets.display().to_string())
    }

    /// As [`Problem::load`], from the files' text and names.
    pub fn parse(machine_text: &str, machine_file: &str, targets_text: &str, targets_file: &str) -> Result<Problem, String> {
        let merr = |e: String| format!("{machine_file}: {e}");
        let machine: DataFile = toml::from_str(machine_text).map_err(|e| merr(e.to_string()))?;
        let base = machine.ride_params().map_err(merr)?;
        base.validate().map_err(merr)?;
        let seat = SeatLinear::from_data(&machine.seat_data().map_err(merr)?);
        seat.validate().map_err(merr)?;

        let terr = |e: String| format!("{targets_file}: {e}");
        let t: TargetsFile = toml::from_str(targets_text).map_err(|e| terr(e.to_string()))?;
        let dof = t.dof.unwrap_or(12);
        let variant = match dof {
            7 => Variant::Dof7,
            12 => Variant::Dof12,
            _ => return Err(terr(format!("dof = {dof}: the model is 7 or 12 (the 2-DOF model has no seat, engine or cab)"))),
        };

        if t.unknowns.is_empty() {
            return Err(terr("[unknowns] is empty: name at least one ride parameter to fit".into()));
        }
        let mut unknowns = Vec::new();
        for (name, b) in &t.unknowns {
            let at = format!("unknowns.{name}");
            let (_, unit, lo, hi, desc) = PARAMS.iter().find(|p| p.0 == name).ok_or_else(|| {
                terr(format!("{at}: `{name}` is not a ride parameter (known: {})", PARAMS.iter().map(|p| p.0).filter(|n| *n != "axle_suspension").collect::<Vec<_>>().join(", ")))
            })?;
            if *name == "axle_suspension" {
                return Err(terr(format!("{at}: axle_suspension is a switch (0 or 1), not a fitted quantity; set it in {machine_file}")));
            }
            let start = base.get(name).unwrap_or(f64::NAN);
            let (dmin, dmax) = if *lo >= 0.0 {
                if start > 0.0 { (start / DEFAULT_FACTOR, start * DEFAULT_FACTOR) } else { (f64::NAN, f64::NAN) }
            } else {
                (start - DEFAULT_SPAN_M, start + DEFAULT_SPAN_M)
            };
            let (min, max) = (b.min.unwrap_or(dmin.max(*lo)), b.max.unwrap_or(dmax.min(*hi)));
            if min.is_nan() || max.is_nan() {
                return Err(terr(format!("{at}: {machine_file} gives {name} = {start} {unit}, so no default interval (a factor of 2 about it) exists: give min and max")));
            }
            for (k, v) in [("min", min), ("max", max)] {
                if !(num_ok(v) && v >= *lo && v <= *hi) {
                    return Err(terr(format!("{at}.{k} = {v} {unit} is outside the allowed range [{lo}, {hi}] of {name} ({desc})")));
                }
            }
            if min >= max {
                return Err(terr(format!("{at}: min = {min} must be below max = {max} {unit}")));
            }
            unknowns.push(Unknown { name: name.clone(), min, max, start });
        }

        let evaluations = t.evaluations.unwrap_or((EVALUATIONS_PER_UNKNOWN * unknowns.len()).max(MIN_EVALUATIONS));
        if !(100..=1_000_000).contains(&evaluations) {
            return Err(terr(format!("evaluations = {evaluations} is outside [100, 1000000]")));
        }

        // Which mode labels this model has (the machine's own vehicle).
        let veh = Vehicle::assemble(&base, variant, Some(&seat)).map_err(merr)?;
        let weight = |w: Option<f64>, at: &str| -> Result<f64, String> {
            let w = w.unwrap_or(1.0);
            if num_ok(w) && w > 0.0 { Ok(w) } else { Err(terr(format!("{at}.weight = {w} must be positive"))) }
        };
        let mut modes = Vec::new();
        for (i, m) in t.modes.iter().enumerate() {
            let at = format!("modes[{i}]");
            let names: Vec<&str> = LABELS.iter().filter(|c| veh.model.index(**c).is_some()).map(|c| c.name()).collect();
            let label = LABELS.iter().copied().find(|c| c.name() == m.mode).ok_or_else(|| terr(format!("{at}.mode = \"{}\" is not a mode label (known: {})", m.mode, names.join(", "))))?;
            if veh.model.index(label).is_none() {
                return Err(terr(format!("{at}.mode = \"{}\": the {dof}-DOF model has no such coordinate (known: {})", m.mode, names.join(", "))));
            }
            if modes.iter().any(|x: &ModeTarget| x.label == label) {
                return Err(terr(format!("{at}.mode = \"{}\" is given twice", m.mode)));
            }
            if !(num_ok(m.f_n) && m.f_n > 0.0 && m.f_n < 1000.0) {
                return Err(terr(format!("{at}.f_n = {} Hz must be in (0, 1000)", m.f_n)));
            }
            if let Some(z) = m.zeta.filter(|z| !(num_ok(*z) && *z > 0.0 && *z < 1.0)) {
                return Err(terr(format!("{at}.zeta = {z} must be in (0, 1) (an underdamped mode's damping ratio)")));
            }
            modes.push(ModeTarget { label, f_n: m.f_n, zeta: m.zeta, weight: weight(m.weight, &at)? });
        }
        let mut rms = Vec::new();
        for (i, r) in t.rms.iter().enumerate() {
            let at = format!("rms[{i}]");
            let sensor = sensor_of(&r.output).ok_or_else(|| {
                terr(format!("{at}.output = \"{}\" is not a Ride.fmu chassis acceleration output (known: {})", r.output, OUTPUTS.map(|o| format!("{o}.a")).join(", ")))
            })?;
            if !(num_ok(r.value) && r.value > 0.0) {
                return Err(terr(format!("{at}.value = {} must be a positive rms (m/s2, rad/s2 for a pitch)", r.value)));
            }
            let band = r.band_hz.unwrap_or(DEFAULT_BAND);
            if !(num_ok(band[0]) && num_ok(band[1]) && band[0] > 0.0 && band[1] > band[0] && band[1] <= 1000.0) {
                return Err(terr(format!("{at}.band_hz = [{}, {}] must satisfy 0 < low < high <= 1000 Hz", band[0], band[1])));
            }
            let (spectrum, speed, excitation) = excitation(&r.excitation, &at).map_err(terr)?;
            rms.push(RmsTarget { output: r.output.clone(), sensor, value: r.value, spectrum, speed, band, weight: weight(r.weight, &at)?, excitation });
        }
        let n_targets = modes.iter().map(|m| 1 + usize::from(m.zeta.is_some())).sum::<usize>() + rms.len();
        if n_targets < unknowns.len() {
            return Err(terr(format!(
                "{} unknown(s) but {n_targets} measured value(s) ([[modes]] f_n and zeta, [[rms]]): the fit is underdetermined; add targets or fix parameters",
                unknowns.len()
            )));
        }
        Ok(Problem {
            machine,
            base,
            seat,
            variant,
            seed: t.seed.unwrap_or(1),
            evaluations,
            unknowns,
            modes,
            rms,
            machine_file: machine_file.into(),
            targets_file: targets_file.into(),
            machine_sha1: sha1_hex(machine_text.as_bytes()),
            targets_sha1: sha1_hex(targets_text.as_bytes()),
        })
    }

    /// The machine's parameters with the unknowns at `x`.
    pub fn params(&self, x: &[f64]) -> RideParams {
        let mut p = self.base.clone();
        for (u, v) in self.unknowns.iter().zip(x) {
            p.set(&u.name, *v);
        }
        p
    }

    /// The model's value of every measured quantity, in the order of [`Problem::labels`]:
    /// each mode's f_n (and zeta when measured), then each rms cell, on a grid of `grid` intervals.
    pub fn predict(&self, p: &RideParams, grid: usize) -> Result<Vec<f64>, String> {
        p.validate()?;
        let veh = Vehicle::assemble(p, self.variant, Some(&self.seat))?;
        let mut out = Vec::new();
        if !self.modes.is_empty() {
            let mut near = [f64::NAN; LABELS.len()];
            for m in &self.modes {
                near[LABELS.iter().position(|c| *c == m.label).expect("parsed label")] = m.f_n;
            }
            let (rows, _) = labelled_modes(&veh, &near)?;
            for m in &self.modes {
                let row = rows.iter().find(|r| r.label == m.label).ok_or_else(|| format!("no mode labelled {}", m.label.name()))?;
                out.push(row.mode.f_n);
                if m.zeta.is_some() {
                    out.push(row.mode.zeta);
                }
            }
        }
        // One FRF solve per frequency serves every cell of the same band, whatever its speed
        // and road (Travel::gains would solve once per speed): acceleration gain
        // w^4 |H_f + H_r e^(-j w tau)|^2 (Eqs 4.9, 4.17), Simpson's rule on a log grid (Eq 5.1).
        let n = veh.model.n();
        let rows: Vec<&nalgebra::DVector<f64>> = self.rms.iter().map(|r| veh.sensor(r.sensor).map(|s| &s.row)).collect::<Result<_, _>>()?;
        let wheelbase = p.l_d + p.l_t;
        let mut values = vec![0.0; self.rms.len()];
        let mut bands: Vec<[f64; 2]> = Vec::new();
        for r in &self.rms {
            if !bands.contains(&r.band) {
                bands.push(r.band);
            }
        }
        for band in bands {
            let cells: Vec<usize> = (0..self.rms.len()).filter(|&j| self.rms[j].band == band).collect();
            let grid = grid.max(2) + grid % 2;
            let (a, b) = (band[0].ln(), band[1].ln());
            let du = (b - a) / grid as f64;
            for i in 0..=grid {
                let f = (a + i as f64 * du).exp();
                let w = 2.0 * std::f64::consts::PI * f;
                let h = veh.frf_terrain(w)?;
                let simpson = if i == 0 || i == grid { 1.0 } else if i % 2 == 1 { 4.0 } else { 2.0 };
                for &j in &cells {
                    let (r, cell) = (rows[j], &self.rms[j]);
                    let hf: nalgebra::Complex<f64> = (0..n).map(|k| h[(k, 0)] * r[k]).sum();
                    let hr: nalgebra::Complex<f64> = (0..n).map(|k| h[(k, 1)] * r[k]).sum();
                    let gain = w.powi(4) * (hf + hr * nalgebra::Complex::from_polar(1.0, -w * wheelbase / cell.speed)).norm_sqr();
                    values[j] += simpson * gain * cell.spectrum.temporal_density_hz(f, cell.speed) * f * du / 3.0;
                }
            }
        }
        let values: Vec<f64> = values.into_iter().map(f64::sqrt).collect();
        out.extend(values);
        Ok(out)
    }

    /// The measured values, in the order of [`Problem::predict`], with their weights and names.
    pub fn labels(&self) -> Vec<(String, f64, f64)> {
        let mut out = Vec::new();
        for (i, m) in self.modes.iter().enumerate() {
            out.push((format!("modes[{i}] {} f_n (Hz)", m.label.name()), m.f_n, m.weight));
            if let Some(z) = m.zeta {
                out.push((format!("modes[{i}] {} zeta", m.label.name()), z, m.weight));
            }
        }
        for (i, r) in self.rms.iter().enumerate() {
            out.push((format!("rms[{i}] {} ({}, {}-{} Hz)", r.output, r.excitation, r.band[0], r.band[1]), r.value, r.weight));
        }
        out
    }

    /// Weighted sum of squared log-deviations (each relative deviation counts alike, whatever
    /// its unit); infinite where the model cannot be built.
    pub fn objective(&self, x: &[f64], grid: usize) -> f64 {
        let Ok(pred) = self.predict(&self.params(x), grid) else { return f64::INFINITY };
        self.labels().iter().zip(pred).map(|((_, v, w), m)| if m > 0.0 { w * (m / v).ln().powi(2) } else { f64::INFINITY }).sum()
    }
}

/// A fitted machine.
#[derive(Debug, Clone)]
pub struct Fit {
    /// The unknowns' values, in the order of [`Problem::unknowns`].
    pub x: Vec<f64>,
    pub params: RideParams,
    /// (target, measured, model) of every measured value, on the full grid.
    pub residuals: Vec<(String, f64, f64)>,
    pub objective: f64,
    pub evaluations: usize,
}

impl Problem {
    fn x_of(&self, u: &[f64]) -> Vec<f64> {
        self.unknowns.iter().zip(u).map(|(k, u)| k.value(*u)).collect()
    }

    /// Differential evolution over the unknowns' intervals (the machine file's values among its
    /// members) on a coarse rms grid, then Nelder-Mead on the full grid from its best: seeded
    /// (`seed`), so a fit is reproducible, and the same on any number of threads.
    pub fn fit(&self) -> Result<Fit, String> {
        let n = self.unknowns.len();
        let u0: Vec<f64> = self.unknowns.iter().map(|u| u.unit(u.start)).collect();
        let coarse = |u: &[f64]| self.objective(&self.x_of(u), GRID / COARSE);
        let (ug, _, e1) = differential_evolution(&coarse, n, (4 * n).max(12), &[u0], self.evaluations, self.seed);
        // The local descent on the coarse grid, then a restart on the full grid from its best
        // (which also tightens a simplex that has collapsed).
        let (u1, _, e2) = nelder_mead(&coarse, &ug, 0.05, self.evaluations / 4);
        let fine = |u: &[f64]| self.objective(&self.x_of(u), GRID);
        let (u2, objective, e3) = nelder_mead(&fine, &u1, 0.01, self.evaluations / 4);
        if !objective.is_finite() {
            return Err(format!("{}: no parameter set within the unknowns' intervals gives a valid model", self.targets_file));
        }
        let x = self.x_of(&u2);
        let params = self.params(&x);
        let pred = self.predict(&params, GRID)?;
        let residuals = self.labels().into_iter().zip(pred).map(|((name, v, _), m)| (name, v, m)).collect();
        Ok(Fit { x, params, residuals, objective, evaluations: e1 + e2 + e3 })
    }

    /// The parameter file: every Ride.fmu parameter of the fitted machine (the model variant,
    /// the seat frame it carries, the 49 physical parameters) under `[parameters]`, and how it
    /// was made under `[provenance]`. `date` is RFC 3339.
    pub fn parameter_file(&self, fit: &Fit, date: &str) -> String {
        let q = |s: &str| toml::Value::String(s.to_string()).to_string();
        let mut s = String::new();
        let _ = writeln!(s, "# Ride.fmu parameters of the machine in {}, {} fitted to {} by `harness calibrate`.", self.machine_file, self.unknowns.len(), self.targets_file);
        let _ = writeln!(s, "# Use: `parameter_file = \"<this file>\"` in a system file's [instances.<ride>] (harness/README.md).");
        let _ = writeln!(s, "# The seat is the Seat FMU's: give it [provenance.seat] (a cushion seat: configuration = 0, k_h, c_h).\n");
        let _ = writeln!(s, "[provenance]\ntool = {}\ndate = {}", q(&format!("harness calibrate {}", env!("CARGO_PKG_VERSION"))), q(date));
        let _ = writeln!(s, "machine_file = {}\nmachine_sha1 = {}\ntargets_file = {}\ntargets_sha1 = {}", q(&self.machine_file), q(&self.machine_sha1), q(&self.targets_file), q(&self.targets_sha1));
        let _ = writeln!(s, "seed = {}\nevaluations = {}\nobjective = {:?}   # weighted sum of squared ln(model / measured)", self.seed, fit.evaluations, fit.objective);
        let _ = writeln!(s, "\n[provenance.unknowns]");
        for (u, x) in self.unknowns.iter().zip(&fit.x) {
            let unit = PARAMS.iter().find(|p| p.0 == u.name).map_or("", |p| p.1);
            let _ = writeln!(s, "{} = {{ value = {x:?}, start = {:?}, min = {:?}, max = {:?}, unit = {} }}", u.name, u.start, u.min, u.max, q(unit));
        }
        for (name, measured, model) in &fit.residuals {
            let _ = writeln!(s, "\n[[provenance.residuals]]\ntarget = {}\nmeasured = {measured:?}\nmodel = {model:?}\ndeviation = {:?}", q(name), model / measured - 1.0);
        }
        let seat = &self.seat;
        let _ = writeln!(s, "\n[provenance.seat]   # from {}", self.machine_file);
        let _ = writeln!(s, "m_s = {:?}\nm_h = {:?}\nk_h = {:?}\nc_h = {:?}\nk_s = {:?}\nc_s = {:?}", seat.m_s, seat.m_h, seat.k_h, seat.c_h, seat.k_s.unwrap_or(0.0), seat.c_s);
        let _ = writeln!(s, "\n[parameters]\ndof = {}", self.variant.dof());
        // A cushion-only seat's frame rides rigidly on the floor (Ride.fmu carries it); a
        // suspension seat's mass is the Seat FMU's.
        let _ = writeln!(s, "\"seat.floor_mass\" = {:?}", if seat.k_s.is_none() { seat.m_s } else { 0.0 });
        for (name, unit, ..) in PARAMS {
            let v = fit.params.get(name).unwrap_or(f64::NAN);
            let fitted = if self.unknowns.iter().any(|u| u.name == *name) { ", fitted" } else { "" };
            let _ = writeln!(s, "{name} = {v:?}   # {unit}{fitted}");
        }
        s
    }
}

/// `harness calibrate`: fits, writes the parameter file to `out` and returns the summary
/// (unknowns, residuals, the time the fit took).
pub fn run(machine: &Path, targets: &Path, out: &Path) -> Result<String, String> {
    let problem = Problem::load(machine, targets)?;
    let started = std::time::Instant::now();
    let fit = problem.fit()?;
    let seconds = started.elapsed().as_secs_f64();
    let now = std::time::SystemTime::now().duration_since(std::time::UNIX_EPOCH).map_or(0, |d| d.as_secs());
    std::fs::write(out, problem.parameter_file(&fit, &utc_time(now))).map_err(|e| format!("{}: {e}", out.display()))?;
    let mut s = format!(
        "{} unknown(s) fitted to {} measured value(s) in {seconds:.1} s ({} model evaluations, seed {})\n\n| unknown | start | fitted | interval |\n|---|---|---|---|\n",
        problem.unknowns.len(),
        fit.residuals.len(),
        fit.evaluations,
        problem.seed
    );
    for (u, x) in problem.unknowns.iter().zip(&fit.x) {
        let edge = if (x - u.min).abs() <= 1e-6 * (u.max - u.min) || (u.max - x).abs() <= 1e-6 * (u.max - u.min) { " (at a bound)" } else { "" };
        let _ = writeln!(s, "| {} | {:.6} | {x:.6}{edge} | [{}, {}] |", u.name, u.start, u.min, u.max);
    }
    let _ = writeln!(s, "\n| target | measured | model | deviation |\n|---|---|---|---|");
    for (what, measured, model) in &fit.residuals {
        let _ = writeln!(s, "| {what} | {measured:.5} | {model:.5} | {:+.2}% |", 100.0 * (model / measured - 1.0));
    }
    let _ = write!(s, "\nparameter file: {}", out.display());
    Ok(s)
}

/// The synthetic machine of the recovery test (and of `harness bench`): the 6cyl data with
/// these parameters moved (factor, or metres for l_c), to be found from the start values.
pub const SYNTHETIC_HIDDEN: [(&str, f64); 6] = [("k_d_z", 1.25), ("c_d_z", 0.7), ("k_t_z", 0.85), ("c_t_z", 1.3), ("k_cf_z", 1.2), ("l_c", 0.15)];

/// A targets file of the synthetic machine: nine modes (two with damping) and five rms cells on
/// two roads; `value(i)` is the i-th measured value in the order of [`Problem::labels`].
fn synthetic_targets(value: &dyn Fn(usize) -> f64) -> String {
    let mut t = String::from("seed = 7\n[unknowns]\n");
    for (name, _) in SYNTHETIC_HIDDEN {
        t += &format!("{name} = {{}}\n");
    }
    let mut k = 0;
    let mut next = || {
        k += 1;
        value(k - 1)
    };
    for m in ["x_b", "z_b", "phi_b", "z_e", "phi_e", "x_c", "z_c", "phi_c", "z_h"] {
        t += &format!("[[modes]]\nmode = \"{m}\"\nf_n = {:?}\n", next());
        if ["z_b", "phi_b"].contains(&m) {
            t += &format!("zeta = {:?}\n", next());
        }
    }
    for (out, road) in [("body.z.a", "track"), ("body.phi.a", "track"), ("cab.z.a", "track"), ("ff.z.a", "iso-C"), ("axle.z.a", "iso-C")] {
        t += &format!("[[rms]]\noutput = \"{out}\"\nvalue = {:?}\nexcitation = {{ profile = \"{road}\", speed_kmh = 10 }}\n", next());
    }
    t
}

/// The synthetic problem (its targets the hidden machine's own model values, on the full grid)
/// and the hidden parameters.
pub fn synthetic() -> Result<(Problem, RideParams), String> {
    let machine = fmu_ride::params::Machine::SixCyl.data_text();
    let data = DataFile::parse(machine)?;
    let base = data.ride_params()?;
    let mut hidden = base.clone();
    for (name, f) in SYNTHETIC_HIDDEN {
        let v = base.get(name).unwrap_or(f64::NAN);
        hidden.set(name, if name == "l_c" { v + f } else { v * f });
    }
    // Mode labels at the hidden machine's own frequencies (a draft with placeholder damping and
    // rms), then every value from the model.
    let seat = SeatLinear::from_data(&data.seat_data()?);
    let (rows, _) = labelled_modes(&Vehicle::assemble(&hidden, Variant::Dof12, Some(&seat))?, &[f64::NAN; LABELS.len()])?;
    let f_of = |m: &str| rows.iter().find(|r| r.label.name() == m).map_or(f64::NAN, |r| r.mode.f_n);
    let order = ["x_b", "z_b", "", "phi_b", "", "z_e", "phi_e", "x_c", "z_c", "phi_c", "z_h"];
    let draft_text = synthetic_targets(&|i| order.get(i).filter(|m| !m.is_empty()).map_or(0.1, |m| f_of(m)));
    let draft = Problem::parse(machine, "my-machine.toml", &draft_text, "my-targets.toml")?;
    let values = draft.predict(&hidden, GRID)?;
    let problem = Problem::parse(machine, "my-machine.toml", &synthetic_targets(&|i| values[i]), "my-targets.toml")?;
    Ok((problem, hidden))
}

/// Seconds since the Unix epoch as an RFC 3339 UTC time (civil calendar from days, H. Hinnant).
pub fn utc_time(secs: u64) -> String {
    let days = (secs / 86400) as i64;
    let rem = secs % 86400;
    let z = days + 719_468;
    let era = z.div_euclid(146_097);
    let doe = z - era * 146_097;
    let yoe = (doe - doe / 1460 + doe / 36524 - doe / 146_096) / 365;
    let doy = doe - (365 * yoe + yoe / 4 - yoe / 100);
    let mp = (5 * doy + 2) / 153;
    let d = doy - (153 * mp + 2) / 5 + 1;
    let m = if mp < 10 { mp + 3 } else { mp - 9 };
    let y = yoe + era * 400 + i64::from(m <= 2);
    format!("{y:04}-{m:02}-{d:02}T{:02}:{:02}:{:02}Z", rem / 3600, rem % 3600 / 60, rem % 60)
}

#[cfg(test)]
mod tests {
    use super::*;

    const MACHINE: &str = include_str!("../../fmu-ride/data/6cyl.toml");

    fn parse(targets: &str) -> Result<Problem, String> {
        Problem::parse(MACHINE, "my-machine.toml", targets, "my-targets.toml")
    }

    const GOOD: &str = r#"
[unknowns]
k_d_z = {}
l_c = { min = 0.0, max = 1.0 }
[[modes]]
mode = "z_b"
f_n = 2.5
zeta = 0.2
[[rms]]
output = "cab.z.a"
value = 0.6
excitation = { profile = "iso-C", speed_kmh = 8 }
"#;

    #[test]
    fn a_valid_file_gives_the_stated_defaults() {
        let p = parse(GOOD).unwrap();
        assert_eq!(p.variant, Variant::Dof12);
        assert_eq!((p.seed, p.evaluations), (1, MIN_EVALUATIONS));
        let k = &p.unknowns[0];
        assert_eq!((k.name.as_str(), k.start, k.min, k.max), ("k_d_z", 3.0e6, 1.5e6, 6.0e6));
        assert_eq!((p.unknowns[1].min, p.unknowns[1].max), (0.0, 1.0));
        assert_eq!(p.rms[0].band, DEFAULT_BAND);
        assert!((p.rms[0].speed - 8.0 / 3.6).abs() < 1e-12);
        // ISO 8608 class C at its geometric mean, as the harness terrain signal's iso-C.
        assert_eq!(p.rms[0].spectrum, Spectrum::iso8608_letter("C").unwrap());
        assert_eq!(p.labels().len(), 3);
        // `sha1sum` of the same bytes.
        assert_eq!(sha1_hex(b"abc"), "a9993e364706816aba3e25717850c26c9cd0d89d");
    }

    #[test]
    fn every_output_is_a_ride_fmu_variable() {
        use fmi2_slave::Model;
        let vars: Vec<&str> = fmu_ride::RideFmu::variables().iter().map(|v| v.name).collect();
        for o in OUTPUTS {
            assert!(vars.contains(&format!("{o}.a").as_str()), "{o}.a");
        }
    }

    /// Each bad input is refused with the file, the key and what is allowed.
    #[test]
    fn bad_input_is_named_by_file_and_key() {
        let cases: [(&str, &str, &[&str]); 11] = [
            ("k_d_z = {}", "k_dz = {}", &["my-targets.toml", "unknowns.k_dz", "not a ride parameter", "k_d_z"]),
            ("k_d_z = {}", "k_d_z = { min = 0.5 }", &["my-targets.toml", "unknowns.k_d_z.min = 0.5", "[1, 10000000000]"]),
            ("k_d_z = {}", "k_d_z = { min = 5e6, max = 4e6 }", &["unknowns.k_d_z", "min = 5000000 must be below max = 4000000"]),
            ("k_d_z = {}", "k_d_z = { mn = 1e6 }", &["my-targets.toml", "unknown field `mn`"]),
            ("k_d_z = {}", "axle_suspension = {}", &["unknowns.axle_suspension", "switch"]),
            ("output = \"cab.z.a\"", "output = \"cabin.z.a\"", &["my-targets.toml", "rms[0].output = \"cabin.z.a\"", "cab.z.a"]),
            ("mode = \"z_b\"", "mode = \"z_q\"", &["modes[0].mode = \"z_q\"", "z_b"]),
            ("f_n = 2.5", "f_n = -1", &["modes[0].f_n = -1"]),
            ("speed_kmh = 8", "speed_kmh = 8, seed = 3", &["rms[0].excitation.seed"]),
            ("iso-C", "iso-Q", &["rms[0].excitation", "iso-Q", "iso-A .. iso-H"]),
            ("zeta = 0.2", "zeta = 1.5", &["modes[0].zeta = 1.5", "(0, 1)"]),
        ];
        for (from, to, want) in cases {
            let text = GOOD.replace(from, to);
            assert_ne!(text, GOOD, "{from}");
            let e = parse(&text).err().unwrap_or_else(|| panic!("{to} accepted"));
            for w in want {
                assert!(e.contains(w), "{to}: `{e}` lacks `{w}`");
            }
        }
        // The 7-DOF model has no fore-aft modes.
        let e = parse(&GOOD.replace("[unknowns]", "dof = 7\n[unknowns]").replace("\"z_b\"", "\"x_b\"")).err().unwrap();
        assert!(e.contains("modes[0].mode = \"x_b\": the 7-DOF model has no such coordinate"), "{e}");
        // More unknowns than measured values.
        let e = parse(&GOOD.replace("l_c =", "k_t_z = {}\nc_t_z = {}\nl_c =")).err().unwrap();
        assert!(e.contains("4 unknown(s) but 3 measured value(s)"), "{e}");
        // The machine file is checked too, and named.
        let bad = MACHINE.replace("m_b = { value = 6100.0", "m_b = { value = -6100.0");
        let e = Problem::parse(&bad, "my-machine.toml", GOOD, "my-targets.toml").err().unwrap();
        assert!(e.starts_with("my-machine.toml: m_b = -6100"), "{e}");
    }

    /// The hidden parameters are recovered from their own computed targets: stiffnesses and
    /// damping within 1%, the cab c.g. within 5 mm, every residual within 0.1%.
    #[test]
    fn a_synthetic_machine_is_recovered_from_its_own_targets() {
        let (problem, hidden) = synthetic().unwrap();
        let base = DataFile::parse(MACHINE).unwrap().ride_params().unwrap();
        assert_eq!(problem.labels().len(), 16);
        assert!(problem.objective(&problem.unknowns.iter().map(|u| u.start).collect::<Vec<_>>(), GRID) > 1e-2, "the start is off target");

        let fit = problem.fit().unwrap();
        let fitted = |name: &str| fit.x[problem.unknowns.iter().position(|u| u.name == name).unwrap()];
        for (name, f) in SYNTHETIC_HIDDEN {
            let x = fitted(name);
            let truth = hidden.get(name).unwrap();
            if name == "l_c" {
                assert!((x - truth).abs() < 0.005, "{name}: {x} vs {truth} (moved by {f} m)");
            } else {
                assert!((x / truth - 1.0).abs() < 0.01, "{name}: {x} vs {truth} (x{f})");
            }
        }
        for (what, measured, model) in &fit.residuals {
            assert!((model / measured - 1.0).abs() < 1e-3, "{what}: {model} vs {measured}");
        }

        // The parameter file: Ride.fmu's variables, the fitted values, the provenance.
        let text = problem.parameter_file(&fit, "2026-12-23T20:00:00Z");
        let doc: toml::Table = toml::from_str(&text).unwrap();
        let params = doc["parameters"].as_table().unwrap();
        assert_eq!(params.len(), PARAMS.len() + 2);
        assert_eq!(params["dof"].as_integer(), Some(12));
        assert_eq!(params["seat.floor_mass"].as_float(), Some(problem.seat.m_s));
        for (name, _) in SYNTHETIC_HIDDEN {
            assert_eq!(params[name].as_float(), Some(fitted(name)), "{name}");
        }
        assert_eq!(params["m_b"].as_float(), Some(base.m_b));
        let prov = doc["provenance"].as_table().unwrap();
        assert_eq!(prov["targets_sha1"].as_str(), Some(problem.targets_sha1.as_str()));
        assert_eq!(prov["machine_file"].as_str(), Some("my-machine.toml"));
        assert_eq!(prov["seed"].as_integer(), Some(7));
        assert_eq!(prov["residuals"].as_array().unwrap().len(), 16);
        assert_eq!(prov["unknowns"]["k_d_z"]["value"].as_float(), Some(fitted("k_d_z")));
    }

    #[test]
    fn utc_time_is_the_civil_calendar() {
        assert_eq!(utc_time(0), "1970-01-01T00:00:00Z");
        assert_eq!(utc_time(951_782_400), "2000-02-29T00:00:00Z");
        assert_eq!(utc_time(1_798_057_482), "2026-12-23T20:24:42Z");
    }
}
