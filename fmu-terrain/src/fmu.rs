//! The terrain as an FMI 2.0 co-simulation model: the library's [`Terrain`] behind the
//! [`fmi2_slave::Model`] trait, so the FMU and the harness's built-in terrain are one code.

use crate::data::terrain_data;
use crate::obstacle::Plank;
use crate::profile::{Band, RandomProfile};
use crate::spectrum::Spectrum;
use crate::terrain::{Surface, Terrain, TerrainInputs};
use crate::{ParamError, param_error};
use fmi2_slave::{Model, StepError, Variable};
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// `profile` codes.
pub const PROFILE_TRACK: i32 = 0;
pub const PROFILE_ISO_A: i32 = 1;
pub const PROFILE_ISO_H: i32 = 8;
pub const PROFILE_PLANK: i32 = 9;
pub const PROFILE_TWO_SLOPE: i32 = 10;

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct TerrainFmu {
    // parameters
    pub profile: i32,
    pub seed: i32,
    pub speed: f64,
    pub wheelbase: f64,
    pub x_start: f64,
    pub psd_scale: f64,
    pub n_min: f64,
    pub n_max: f64,
    pub length: f64,
    pub custom_n0: f64,
    pub custom_s0: f64,
    pub custom_w1: f64,
    pub custom_w2: f64,
    pub plank_position: f64,
    pub plank_height: f64,
    pub plank_length: f64,
    pub plank_edge: f64,
    // state
    time_start: f64,
    out: Outputs,
    /// Rebuilt from the parameters when missing (after deserialisation of an FMU state).
    #[serde(skip)]
    terrain: Option<Terrain>,
}

#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize)]
struct Outputs {
    front_z: f64,
    front_v: f64,
    rear_z: f64,
    rear_v: f64,
}

impl From<TerrainInputs> for Outputs {
    fn from(i: TerrainInputs) -> Self {
        Outputs { front_z: i.front_z, front_v: i.front_v, rear_z: i.rear_z, rear_v: i.rear_v }
    }
}

impl Default for TerrainFmu {
    fn default() -> Self {
        let d = terrain_data();
        TerrainFmu {
            profile: PROFILE_TRACK,
            seed: 1,
            speed: d.track.speed_kmh / 3.6,
            wheelbase: d.vehicle.wheelbase,
            x_start: 0.0,
            psd_scale: 1.0,
            n_min: d.realisation.n_min,
            n_max: d.realisation.n_max,
            length: d.realisation.length,
            custom_n0: d.track.n0,
            custom_s0: d.track.s0,
            custom_w1: d.track.w1,
            custom_w2: d.track.w2,
            plank_position: d.plank.position,
            plank_height: d.plank.height,
            plank_length: d.plank.length,
            plank_edge: d.plank.edge,
            time_start: 0.0,
            out: Outputs::default(),
            terrain: None,
        }
    }
}

impl TerrainFmu {
    /// The spectrum selected by `profile` (None for the plank).
    pub fn spectrum(&self) -> Result<Option<Spectrum>, ParamError> {
        let base = match self.profile {
            PROFILE_TRACK => Spectrum::test_track(),
            PROFILE_ISO_A..=PROFILE_ISO_H => Spectrum::iso8608((self.profile - PROFILE_ISO_A) as usize)?,
            PROFILE_PLANK => return Ok(None),
            PROFILE_TWO_SLOPE => Spectrum::two_slope(self.custom_n0, self.custom_s0, self.custom_w1, self.custom_w2)?,
            p => return Err(param_error("profile", p, "0 (test track), 1..8 (ISO 8608 A..H), 9 (plank), 10 (custom two-slope)")),
        };
        base.scaled(self.psd_scale).map(Some)
    }

    /// Builds the library terrain from the parameters, reusing the previous random
    /// realisation when its spectrum, band and seed are unchanged.
    pub fn build(&self) -> Result<Terrain, ParamError> {
        if self.seed < 0 {
            return Err(param_error("seed", self.seed, "[0, 2147483647]"));
        }
        let surface = match self.spectrum()? {
            None => Surface::Plank(Plank::new(self.plank_position, self.plank_height, self.plank_length, self.plank_edge)?),
            Some(spectrum) => {
                let band = Band { n_min: self.n_min, n_max: self.n_max, length: self.length };
                let seed = self.seed as u64;
                match &self.terrain {
                    Some(Terrain { surface: Surface::Random(p), .. }) if p.spectrum == spectrum && p.band == band && p.seed == seed => Surface::Random(p.clone()),
                    _ => Surface::Random(Arc::new(RandomProfile::new(spectrum, band, seed)?)),
                }
            }
        };
        Terrain::new(surface, self.speed, self.wheelbase, self.x_start)
    }

    fn update(&mut self, time: f64) -> Result<(), ParamError> {
        if self.terrain.is_none() {
            self.terrain = Some(self.build()?);
        }
        let terrain = self.terrain.as_ref().expect("built above");
        self.out = terrain.inputs(time - self.time_start).into();
        Ok(())
    }
}

macro_rules! real_param {
    ($name:literal, $field:ident, $desc:literal, $unit:literal) => {
        Variable::parameter($name, $desc, |m: &TerrainFmu| m.$field, |m: &mut TerrainFmu, v| m.$field = v).unit($unit)
    };
}

impl Model for TerrainFmu {
    const NAME: &'static str = "Terrain";
    const DESCRIPTION: &'static str = "Terrain excitation of a two-axle compactor: random road (ISO 8608 / identified test track) or plank obstacle, rear input delayed by wheelbase / speed";
    const DOCUMENTATION: &'static str = r#"
# Terrain excitation (fmu-terrain)

Drum (front) and rear-tire vertical inputs of a vehicle driving at constant speed `speed` over
a road, for the ride models of the thesis (sections 1.3, 3.2.2, 4.2.2, 4.3). The outputs are
the values at the current communication time; they depend on time only (`dependencies=""`).

## Kinematics
The drum is at `x_f = x_start + speed (t - t_start)`, the rear tires one `wheelbase` behind:
`z_0r(t) = z_0f(t - tau)`, `tau = wheelbase / speed` (Eq 4.8, `wheelbase = l_d + l_t`).
Rates are `v = speed dz/dx`.

## Profiles (`profile`)
- 0: identified test track, section 4.2.2: `S(n) = S_g(n0) (n/n0)^-N1` for `n <= n0`,
  `(n/n0)^-N2` above, `n0 = 1/(2 pi)` cycle/m (= 1 rad/m), N1 = 3.0, N2 = 4.0,
  `S_g(n0) = 4.0e-4 m^3`. The thesis prints the unit "m^2/Hz"; it is read per cycle/m as Eq
  4.1 defines S_g, the only reading that matches the thesis's own comparison with ISO classes.
- 1..8: ISO 8608 classes A..H, waviness form `S(n) = Gd(n0) (n/n0)^-2`, `n0 = 0.1` cycle/m,
  Gd(n0) the geometric mean of the class (16e-6 m^3 for A, times 4 per class).
- 9: the 5 cm x 10 cm plank of section 3.2.2 (`plank_*`); edges are raised-cosine ramps of
  horizontal length `plank_edge` centred on the plank edges (a modelling choice: the thesis
  gives no contact geometry; a rigid drum of radius R rises over about sqrt(2 R h)).
- 10: custom two-slope form of Eqs 1.9/4.2 (`custom_n0`, `custom_s0`, `custom_w1`, `custom_w2`).

`psd_scale` multiplies the PSD level of profiles 0..8 and 10. Temporal PSD at the speed:
`S_g(omega) = S_g(n) / (2 pi v)` per rad/s (Eq 4.3), `S(f/v)/v` per Hz.

## Random realisation
Harmonic superposition, random phase and deterministic amplitude:
`z(x) = sum_k sqrt(2 S(n_k) / length) cos(2 pi n_k x + phi_k)`, `n_k = k / length` for
`n_min <= n_k <= n_max`, phases uniform from ChaCha8 seeded with `seed` (one per k from k = 1).
The profile repeats every `length` metres. It is tabulated by inverse FFT at 8 or more points per
shortest wavelength and interpolated by cubic Hermite (z and slope consistent).

## Sources
Thesis sections 3.2.2 (plank, 6 and 10 km/h), 4.2.2 (track, Eqs 4.1-4.3), 4.3 (Eq 4.8),
ISO 8608 (classes). Numbers with provenance in `fmu-terrain/data/terrain.toml`.
"#;
    const DEFAULT_STEP: f64 = 1e-3;
    const DEFAULT_STOP: f64 = 30.0;

    fn variables() -> Vec<Variable<Self>> {
        vec![
            Variable::integer_parameter("profile", "0 test track, 1..8 ISO 8608 A..H, 9 plank, 10 custom two-slope", |m: &TerrainFmu| m.profile, |m: &mut TerrainFmu, v| m.profile = v)
                .range(0.0, 10.0),
            Variable::integer_parameter("seed", "seed of the random phases (ChaCha8)", |m: &TerrainFmu| m.seed, |m: &mut TerrainFmu, v| m.seed = v).min(0.0),
            real_param!("speed", speed, "forward speed v", "m/s").range(1e-3, 100.0),
            real_param!("wheelbase", wheelbase, "drum-to-rear-axle distance l_d + l_t (Eq 4.8)", "m").range(0.0, 100.0),
            real_param!("x_start", x_start, "drum position on the profile at the start time", "m"),
            Variable::parameter("psd_scale", "factor on the PSD level (profiles 0..8, 10)", |m: &TerrainFmu| m.psd_scale, |m: &mut TerrainFmu, v| m.psd_scale = v).range(1e-6, 1e6),
            Variable::parameter("n_min", "lowest spatial frequency of the realisation, cycle/m", |m: &TerrainFmu| m.n_min, |m: &mut TerrainFmu, v| m.n_min = v).unit("1/m").range(1e-6, 1e3),
            Variable::parameter("n_max", "highest spatial frequency of the realisation, cycle/m", |m: &TerrainFmu| m.n_max, |m: &mut TerrainFmu, v| m.n_max = v).unit("1/m").range(1e-6, 1e3),
            real_param!("length", length, "period of the random profile", "m").range(1.0, 1e6),
            Variable::parameter("custom_n0", "profile 10: transition spatial frequency n0, cycle/m", |m: &TerrainFmu| m.custom_n0, |m: &mut TerrainFmu, v| m.custom_n0 = v).unit("1/m").range(1e-6, 1e3),
            Variable::parameter("custom_s0", "profile 10: S(n0), m^3 (m^2 per cycle/m)", |m: &TerrainFmu| m.custom_s0, |m: &mut TerrainFmu, v| m.custom_s0 = v).unit("m3").range(1e-15, 1.0),
            Variable::parameter("custom_w1", "profile 10: exponent N1 for n <= n0", |m: &TerrainFmu| m.custom_w1, |m: &mut TerrainFmu, v| m.custom_w1 = v).range(0.0, 10.0),
            Variable::parameter("custom_w2", "profile 10: exponent N2 for n > n0", |m: &TerrainFmu| m.custom_w2, |m: &mut TerrainFmu, v| m.custom_w2 = v).range(0.0, 10.0),
            real_param!("plank_position", plank_position, "profile 9: leading edge of the plank", "m"),
            real_param!("plank_height", plank_height, "profile 9: plank height", "m").range(1e-6, 1.0),
            real_param!("plank_length", plank_length, "profile 9: plank length along the track", "m").range(1e-6, 10.0),
            real_param!("plank_edge", plank_edge, "profile 9: horizontal length of each raised-cosine edge (<= plank_length)", "m").range(1e-6, 10.0),
            Variable::calculated_parameter("delay", "rear-input delay tau = wheelbase / speed (Eq 4.8)", |m: &TerrainFmu| m.wheelbase / m.speed).unit("s"),
            Variable::output("front.z", "drum input elevation z_0f (up positive)", |m: &TerrainFmu| m.out.front_z).unit("m"),
            Variable::output("front.v", "drum input vertical velocity", |m: &TerrainFmu| m.out.front_v).unit("m/s"),
            Variable::output("rear.z", "rear-tire input elevation z_0r(t) = z_0f(t - tau)", |m: &TerrainFmu| m.out.rear_z).unit("m"),
            Variable::output("rear.v", "rear-tire input vertical velocity", |m: &TerrainFmu| m.out.rear_v).unit("m/s"),
        ]
    }

    fn initialize(&mut self, start_time: f64) -> Result<(), String> {
        // Parameters may have changed since the last call: rebuild (the realisation is reused if equal).
        self.terrain = Some(self.build().map_err(|e| e.to_string())?);
        self.time_start = start_time;
        self.update(start_time).map_err(|e| e.to_string())
    }

    fn do_step(&mut self, time: f64, step: f64) -> Result<(), StepError> {
        self.update(time + step).map_err(|e| StepError::Error(e.to_string()))
    }
}
