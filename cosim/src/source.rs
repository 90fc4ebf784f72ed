//! Built-in signal sources: pseudo-components that only have outputs, evaluated by the master
//! at each communication point with their exact time derivative where known (used for input
//! extrapolation). Analytic sources have the outputs `y` and `dy` (= dy/dt); the terrain has
//! `front.z`, `front.v`, `rear.z`, `rear.v`, the same names and numbers as the terrain FMU
//! (one library, fmu_terrain, computes both). A table source (a CSV record: time, then one
//! column per output) interpolates as FMPy's `Input` does, so a single-FMU run with
//! `--input-file` gives FMPy's numbers: linear between samples (`w0 v0 + w1 v1`), the first and
//! last values held outside the record, and a repeated time is a step (the later row holds from
//! that time on). The analytic sources and the table are computed by `fmu_signal`, the code of
//! the signal FMU that replaces them in an exported SSP package.

use fmu_terrain::TerrainFmu;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The built-in terrain: the terrain FMU's parameters, with the profile by name. Unset values
/// are the terrain library's defaults (its data file, with provenance).
#[derive(Debug, Clone, Default, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TerrainSpec {
    /// "track" (identified test track, section 4.2.2), "iso-A" .. "iso-H" (ISO 8608),
    /// "plank" (section 3.2.2), "two-slope" (custom Eq 4.2 with custom_*).
    pub profile: String,
    pub seed: Option<u32>,
    /// m/s (or give speed_kmh)
    pub speed: Option<f64>,
    pub speed_kmh: Option<f64>,
    /// m, drum to rear axle (rear input delayed by wheelbase / speed, Eq 4.8)
    pub wheelbase: Option<f64>,
    pub x_start: Option<f64>,
    pub psd_scale: Option<f64>,
    pub n_min: Option<f64>,
    pub n_max: Option<f64>,
    pub length: Option<f64>,
    pub custom_n0: Option<f64>,
    pub custom_s0: Option<f64>,
    pub custom_w1: Option<f64>,
    pub custom_w2: Option<f64>,
    pub plank_position: Option<f64>,
    pub plank_height: Option<f64>,
    pub plank_length: Option<f64>,
    pub plank_edge: Option<f64>,
}

impl TerrainSpec {
    /// The terrain FMU model with these parameters (so the built-in terrain equals the FMU's).
    pub fn model(&self, name: &str) -> Result<TerrainFmu, String> {
        let mut m = TerrainFmu::default();
        m.profile = match self.profile.as_str() {
            "track" => fmu_terrain::fmu::PROFILE_TRACK,
            "plank" => fmu_terrain::fmu::PROFILE_PLANK,
            "two-slope" => fmu_terrain::fmu::PROFILE_TWO_SLOPE,
            p => match p.strip_prefix("iso-").and_then(|c| "ABCDEFGH".find(c).filter(|_| c.len() == 1)) {
                Some(i) => fmu_terrain::fmu::PROFILE_ISO_A + i as i32,
                None => return Err(format!("signal '{name}': profile = \"{p}\" is not one of track, iso-A .. iso-H, plank, two-slope")),
            },
        };
        if let Some(s) = self.seed {
            m.seed = i32::try_from(s).map_err(|_| format!("signal '{name}': seed = {s} must be in [0, 2147483647]"))?;
        }
        match (self.speed, self.speed_kmh) {
            (Some(_), Some(_)) => return Err(format!("signal '{name}': give speed (m/s) or speed_kmh, not both")),
            (Some(v), None) => m.speed = v,
            (None, Some(v)) => m.speed = v / 3.6,
            (None, None) => {}
        }
        let set = |dst: &mut f64, v: Option<f64>| {
            if let Some(v) = v {
                *dst = v;
            }
        };
        set(&mut m.wheelbase, self.wheelbase);
        set(&mut m.x_start, self.x_start);
        set(&mut m.psd_scale, self.psd_scale);
        set(&mut m.n_min, self.n_min);
        set(&mut m.n_max, self.n_max);
        set(&mut m.length, self.length);
        set(&mut m.custom_n0, self.custom_n0);
        set(&mut m.custom_s0, self.custom_s0);
        set(&mut m.custom_w1, self.custom_w1);
        set(&mut m.custom_w2, self.custom_w2);
        set(&mut m.plank_position, self.plank_position);
        set(&mut m.plank_height, self.plank_height);
        set(&mut m.plank_length, self.plank_length);
        set(&mut m.plank_edge, self.plank_edge);
        Ok(m)
    }
}

/// A source ready to evaluate.
pub struct Signal {
    spec: SignalSpec,
    terrain: Option<fmu_terrain::Terrain>,
    table: Option<Arc<Table>>,
    /// The terrain's time origin (experiment start), as in the terrain FMU.
    t0: f64,
}

impl Signal {
    pub fn new(spec: &SignalSpec, name: &str, start: f64) -> Result<Signal, String> {
        spec.check(name)?;
        let terrain = match spec {
            SignalSpec::Terrain(t) => Some(t.model(name)?.build().map_err(|e| format!("signal '{name}': {e}"))?),
            _ => None,
        };
        let table = match spec {
            SignalSpec::Table(t) => t.data.clone(),
            _ => None,
        };
        Ok(Signal { spec: spec.clone(), terrain, table, t0: start })
    }

    pub fn ports(&self) -> Vec<(String, Option<String>)> {
        self.spec.ports()
    }

    /// Values and exact time derivatives of every port at t.
    /// The values alone, for a master that passes no input derivatives (the terrain's
    /// accelerations cost as much as its values).
    pub fn evaluate_values(&self, t: f64, values: &mut [f64]) {
        if let Some(table) = &self.table {
            table.evaluate(t, values, None);
        } else if let Some(terrain) = &self.terrain {
            let i = terrain.inputs(t - self.t0);
            values.copy_from_slice(&[i.front_z, i.front_v, i.rear_z, i.rear_v]);
        } else {
            values.copy_from_slice(&self.spec.evaluate(t)[..2]);
        }
    }

    pub fn evaluate(&self, t: f64, values: &mut [f64], ders: &mut [f64]) {
        if let Some(table) = &self.table {
            table.evaluate(t, values, Some(ders));
        } else if let Some(terrain) = &self.terrain {
            let i = terrain.inputs(t - self.t0);
            let [front_a, rear_a] = terrain.accelerations(t - self.t0);
            values.copy_from_slice(&[i.front_z, i.front_v, i.rear_z, i.rear_v]);
            ders.copy_from_slice(&[i.front_v, front_a, i.rear_v, rear_a]);
        } else {
            let e = self.spec.evaluate(t);
            values.copy_from_slice(&e[..2]);
            ders.copy_from_slice(&e[1..]);
        }
    }
}

#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SignalSpec {
    /// y = offset + amplitude sin(2 pi frequency (t - delay) + phase) for t >= delay, else offset + amplitude sin(phase).
    Sine {
        amplitude: f64,
        /// Hz
        frequency: f64,
        #[serde(default)]
        phase: f64,
        #[serde(default)]
        offset: f64,
        /// s
        #[serde(default)]
        delay: f64,
        unit: Option<String>,
    },
    /// y = offset + slope t
    Ramp {
        slope: f64,
        #[serde(default)]
        offset: f64,
        unit: Option<String>,
    },
    Constant {
        value: f64,
        unit: Option<String>,
    },
    /// The terrain excitation of the vehicle (fmu_terrain library).
    Terrain(TerrainSpec),
    /// A recorded signal: CSV with `time` first, one output per further column.
    Table(TableSpec),
}

/// `kind = "table"`: `file` (relative to the system file), optional `units` per column.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct TableSpec {
    pub file: PathBuf,
    #[serde(default)]
    pub units: BTreeMap<String, String>,
    /// Read by [`TableSpec::load`] (the system file's loader calls it).
    #[serde(skip)]
    pub data: Option<Arc<Table>>,
}

impl TableSpec {
    /// A table source of `file` (already resolved), read now.
    pub fn from_file(file: &Path) -> Result<TableSpec, String> {
        let mut t = TableSpec { file: file.to_path_buf(), units: BTreeMap::new(), data: None };
        t.load(Path::new(""))?;
        Ok(t)
    }

    /// Resolves `file` against `base` and reads it.
    pub fn load(&mut self, base: &Path) -> Result<(), String> {
        if self.file.is_relative() {
            self.file = base.join(&self.file);
        }
        let table = Table::read(&self.file)?;
        if let Some(c) = self.units.keys().find(|c| !table.columns.contains(c)) {
            return Err(format!("{}: units names column '{c}', which the file does not have (it has {})", self.file.display(), table.columns.join(", ")));
        }
        self.data = Some(Arc::new(table));
        Ok(())
    }
}

/// A sampled record: strictly ordered times (a repeated time is a step), one row per time.
#[derive(Debug, Clone, PartialEq)]
pub struct Table {
    pub columns: Vec<String>,
    pub time: Vec<f64>,
    /// values[column][row]
    pub values: Vec<Vec<f64>>,
}

impl Table {
    /// Reads a CSV as FMPy writes and reads it: a header of (optionally double-quoted) names,
    /// `time` first; numbers separated by commas.
    pub fn read(path: &Path) -> Result<Table, String> {
        let text = std::fs::read_to_string(path).map_err(|e| format!("{}: {e}", path.display()))?;
        Self::parse(&text).map_err(|e| format!("{}: {e}", path.display()))
    }

    pub fn parse(text: &str) -> Result<Table, String> {
        let mut lines = text.lines().enumerate().filter(|(_, l)| !l.trim().is_empty());
        let (_, header) = lines.next().ok_or("empty file: expected a header `time,<name>,...`")?;
        let names: Vec<String> = header.split(',').map(|n| n.trim().trim_matches('"').to_string()).collect();
        if names[0] != "time" || names.len() < 2 {
            return Err(format!("the header must be `time,<name>,...` (it is `{header}`)"));
        }
        let columns = names[1..].to_vec();
        if let Some(d) = columns.iter().enumerate().find(|(i, c)| c.is_empty() || columns[..*i].contains(c)) {
            return Err(format!("column '{}' is empty or repeated", d.1));
        }
        let (mut time, mut values) = (Vec::new(), vec![Vec::new(); columns.len()]);
        for (i, line) in lines {
            let cells: Vec<&str> = line.split(',').collect();
            if cells.len() != names.len() {
                return Err(format!("line {}: {} values, the header has {}", i + 1, cells.len(), names.len()));
            }
            let mut row = Vec::with_capacity(cells.len());
            for (c, cell) in cells.iter().enumerate() {
                let v: f64 = cell.trim().parse().map_err(|_| format!("line {}: '{}' ({}) is not a number", i + 1, cell.trim(), names[c]))?;
                if !v.is_finite() {
                    return Err(format!("line {}: {} = {v} is not finite", i + 1, names[c]));
                }
                row.push(v);
            }
            if let Some(&last) = time.last()
                && row[0] < last
            {
                return Err(format!("line {}: time {} is before the previous row's {last} (times must not decrease)", i + 1, row[0]));
            }
            time.push(row[0]);
            for (c, v) in row[1..].iter().enumerate() {
                values[c].push(*v);
            }
        }
        if time.is_empty() {
            return Err("no rows after the header".into());
        }
        Ok(Table { columns, time, values })
    }

    /// (value, slope) of every column at `t` ([`fmu_signal::interpolate`], the signal FMU's code).
    pub fn evaluate(&self, t: f64, values: &mut [f64], mut slopes: Option<&mut [f64]>) {
        let at = fmu_signal::locate(&self.time, t);
        for (c, column) in self.values.iter().enumerate() {
            let (v, s) = at.apply(&self.time, column, t);
            values[c] = v;
            if let Some(d) = slopes.as_deref_mut() {
                d[c] = s;
            }
        }
    }
}

impl SignalSpec {
    /// The outputs: (name, unit).
    pub fn ports(&self) -> Vec<(String, Option<String>)> {
        let unit = match self {
            SignalSpec::Sine { unit, .. } | SignalSpec::Ramp { unit, .. } | SignalSpec::Constant { unit, .. } => unit.clone(),
            SignalSpec::Terrain(_) => {
                let p = |n: &str, u: &str| (n.to_string(), Some(u.to_string()));
                return vec![p("front.z", "m"), p("front.v", "m/s"), p("rear.z", "m"), p("rear.v", "m/s")];
            }
            SignalSpec::Table(t) => {
                let columns = t.data.as_ref().map_or(&[][..], |d| &d.columns[..]);
                return columns.iter().map(|c| (c.clone(), t.units.get(c).cloned())).collect();
            }
        };
        let rate = unit.as_ref().map(|u| format!("{u}/s"));
        vec![("y".into(), unit), ("dy".into(), rate)]
    }

    /// Checks the numbers; the message names the parameter.
    pub fn check(&self, name: &str) -> Result<(), String> {
        let finite = |what: &str, v: f64| if v.is_finite() { Ok(()) } else { Err(format!("signal '{name}': {what} = {v} must be finite")) };
        match *self {
            SignalSpec::Sine { amplitude, frequency, phase, offset, delay, .. } => {
                finite("amplitude", amplitude)?;
                finite("phase", phase)?;
                finite("offset", offset)?;
                finite("delay", delay)?;
                if !(frequency.is_finite() && frequency >= 0.0) {
                    return Err(format!("signal '{name}': frequency = {frequency} Hz must be finite and >= 0"));
                }
                Ok(())
            }
            SignalSpec::Ramp { slope, offset, .. } => finite("slope", slope).and(finite("offset", offset)),
            SignalSpec::Constant { value, .. } => finite("value", value),
            SignalSpec::Terrain(_) => Ok(()),
            SignalSpec::Table(ref t) if t.data.is_none() => Err(format!("signal '{name}': the table {} was not read", t.file.display())),
            SignalSpec::Table(_) => Ok(()),
        }
    }

    /// (y, dy/dt, d2y/dt2) at time t (analytic sources; the terrain is evaluated by [`Signal`]).
    fn evaluate(&self, t: f64) -> [f64; 3] {
        match *self {
            SignalSpec::Sine { amplitude, frequency, phase, offset, delay, .. } => fmu_signal::sine(t, amplitude, frequency, phase, offset, delay),
            SignalSpec::Ramp { slope, offset, .. } => fmu_signal::ramp(t, slope, offset),
            SignalSpec::Constant { value, .. } => [value, 0.0, 0.0],
            SignalSpec::Terrain(_) | SignalSpec::Table(_) => [f64::NAN; 3],
        }
    }
}
