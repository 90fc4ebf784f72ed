//! Built-in signal sources: pseudo-components that only have outputs, evaluated by the master
//! at each communication point with their exact time derivative where known (used for input
//! extrapolation). Analytic sources have the outputs `y` and `dy` (= dy/dt); the terrain has
//! `front.z`, `front.v`, `rear.z`, `rear.v`, the same names and numbers as the terrain FMU
//! (one library, fmu_terrain, computes both).

use fmu_terrain::TerrainFmu;
use serde::Deserialize;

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
        Ok(Signal { spec: spec.clone(), terrain, t0: start })
    }

    pub fn ports(&self) -> Vec<(String, Option<String>)> {
        self.spec.ports()
    }

    /// Values and exact time derivatives of every port at t.
    /// The values alone, for a master that passes no input derivatives (the terrain's
    /// accelerations cost as much as its values).
    pub fn evaluate_values(&self, t: f64, values: &mut [f64]) {
        if let Some(terrain) = &self.terrain {
            let i = terrain.inputs(t - self.t0);
            values.copy_from_slice(&[i.front_z, i.front_v, i.rear_z, i.rear_v]);
        } else {
            values.copy_from_slice(&self.spec.evaluate(t)[..2]);
        }
    }

    pub fn evaluate(&self, t: f64, values: &mut [f64], ders: &mut [f64]) {
        if let Some(terrain) = &self.terrain {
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
        }
    }

    /// (y, dy/dt, d2y/dt2) at time t (analytic sources; the terrain is evaluated by [`Signal`]).
    fn evaluate(&self, t: f64) -> [f64; 3] {
        match *self {
            SignalSpec::Sine { amplitude, frequency, phase, offset, delay, .. } => {
                let w = 2.0 * std::f64::consts::PI * frequency;
                if t < delay {
                    return [offset + amplitude * phase.sin(), 0.0, 0.0];
                }
                let a = w * (t - delay) + phase;
                [offset + amplitude * a.sin(), amplitude * w * a.cos(), -amplitude * w * w * a.sin()]
            }
            SignalSpec::Ramp { slope, offset, .. } => [offset + slope * t, slope, 0.0],
            SignalSpec::Constant { value, .. } => [value, 0.0, 0.0],
            SignalSpec::Terrain(_) => [f64::NAN; 3],
        }
    }
}
