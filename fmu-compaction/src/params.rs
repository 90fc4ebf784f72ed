//! Parameters: the data file with provenance, the soil relation k_sp(eps), k_se(eps), and validation.

use serde::{Deserialize, Serialize};
use crate::strip::{CompactionPath, Rolling};
use thiserror::Error;

/// The parameter file, compiled in so the FMU and the tests read the same numbers.
pub const DATA_TOML: &str = include_str!("../data/compaction.toml");

#[derive(Debug, Error, Clone, PartialEq)]
pub enum ParamError {
    #[error("{name} = {value} {unit} is outside the allowed range [{min}, {max}] {unit}")]
    OutOfRange { name: &'static str, value: f64, min: f64, max: f64, unit: &'static str },
    #[error("{name} = {value} is not a finite number")]
    NotFinite { name: &'static str, value: f64 },
    #[error("{0}")]
    Inconsistent(String),
    #[error("data file: {0}")]
    Data(String),
}

/// Checks `min <= value <= max` and finiteness, naming the parameter in the error.
pub fn check(name: &'static str, value: f64, min: f64, max: f64, unit: &'static str) -> Result<(), ParamError> {
    if !value.is_finite() {
        return Err(ParamError::NotFinite { name, value });
    }
    if value < min || value > max {
        return Err(ParamError::OutOfRange { name, value, min, max, unit });
    }
    Ok(())
}

#[derive(Debug, Clone, Deserialize)]
struct Quantity {
    value: f64,
    #[allow(dead_code)]
    unit: String,
    #[allow(dead_code)]
    source: String,
}

#[derive(Debug, Clone, Deserialize)]
struct DataFile {
    machine: MachineData,
    soil: SoilData,
    numerics: NumericsData,
    rolling: RollingData,
}

#[derive(Debug, Clone, Deserialize)]
struct RollingData {
    radius: Quantity,
    width: Quantity,
    speed: Quantity,
    layer: Quantity,
    cell: Quantity,
    window: Quantity,
    kappa_medium: Quantity,
    kappa_dense: Quantity,
}

#[derive(Debug, Clone, Deserialize)]
struct MachineData {
    m_1: Quantity,
    m_d: Quantity,
    k_d: Quantity,
    c_d: Quantity,
    eccentric_moment: Quantity,
    f_v: Quantity,
    g: Quantity,
}

#[derive(Debug, Clone, Deserialize)]
struct SoilData {
    c_se: Quantity,
    table: Vec<SoilPoint>,
    interpolation: Interpolation,
}

#[derive(Debug, Clone, Deserialize)]
struct Interpolation {
    eps_min: f64,
    eps_max: f64,
}

#[derive(Debug, Clone, Deserialize)]
struct NumericsData {
    samples_per_cycle: Quantity,
    event_tolerance: Quantity,
}

/// One Table 4-6 soil.
#[derive(Debug, Clone, Deserialize, Serialize, PartialEq)]
pub struct SoilPoint {
    pub eps: f64,
    pub k_sp: f64,
    pub k_se: f64,
    pub delta_stat_mm: f64,
    pub source: String,
}

/// The soil relation of section 5.3: the Table 4-6 soils and the interpolation between them.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct SoilTable {
    pub points: Vec<SoilPoint>,
    pub c_se: f64,
    pub eps_min: f64,
    pub eps_max: f64,
}

impl SoilTable {
    /// Soil of plasticity parameter `eps` (Eq 2.27). Exact Table 4-6 values at the table soils; otherwise
    /// ln k_se piecewise linear in eps (end segments extended) and k_sp = eps/(1-eps) k_se.
    pub fn soil(&self, eps: f64) -> Result<Soil, ParamError> {
        check("eps", eps, self.eps_min, self.eps_max, "")?;
        if let Some(p) = self.points.iter().find(|p| (p.eps - eps).abs() < 1e-9) {
            return Ok(Soil { k_sp: p.k_sp, k_se: p.k_se, c_se: self.c_se });
        }
        let n = self.points.len();
        // Segment i..i+1 containing eps (or the end segment for extrapolation).
        let i = (0..n - 1).find(|&i| eps <= self.points[i + 1].eps).unwrap_or(n - 2);
        let (a, b) = (&self.points[i], &self.points[i + 1]);
        let w = (eps - a.eps) / (b.eps - a.eps);
        let k_se = (a.k_se.ln() + w * (b.k_se.ln() - a.k_se.ln())).exp();
        Ok(Soil { k_sp: eps / (1.0 - eps) * k_se, k_se, c_se: self.c_se })
    }
}

/// Soil model constants (Figure 2-8): plastic stiffness in series with a Kelvin-Voigt element.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Soil {
    /// k_sp, N/m: plastic stiffness (Eq 2.21).
    pub k_sp: f64,
    /// k_se, N/m: elastic stiffness (Eq 2.22).
    pub k_se: f64,
    /// c_se, N s/m: soil damping (Eq 2.22).
    pub c_se: f64,
}

impl Soil {
    /// eps = k_sp / (k_sp + k_se), Eq 2.27.
    pub fn eps(&self) -> f64 {
        self.k_sp / (self.k_sp + self.k_se)
    }
    /// k_s* = k_se k_sp / (k_se + k_sp), Eq 2.25.
    pub fn k_star(&self) -> f64 {
        self.k_se * self.k_sp / (self.k_se + self.k_sp)
    }
}

/// Machine and vibrator constants.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Machine {
    /// m_1, kg: drum static load (drum + sprung frame share).
    pub m_1: f64,
    /// m_d, kg: drum (unsprung) mass.
    pub m_d: f64,
    /// k_d^z, N/m: drum mounts.
    pub k_d: f64,
    /// c_d^z, N s/m: drum mounts.
    pub c_d: f64,
    /// m_v e, kg m: eccentric moment.
    pub eccentric_moment: f64,
    /// f_v, Hz: nominal vibrator frequency.
    pub f_v: f64,
    /// g, m/s^2.
    pub g: f64,
}

/// Resolution of the event-driven solver (not physics).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Numerics {
    /// Event-detection samples per vibrator cycle.
    pub samples_per_cycle: f64,
    /// Event-time tolerance as a fraction of the vibrator period.
    pub event_tolerance: f64,
}

impl Numerics {
    /// Halves the internal tolerance: twice the samples, half the event-time tolerance.
    pub fn halved(self) -> Self {
        Numerics { samples_per_cycle: 2.0 * self.samples_per_cycle, event_tolerance: 0.5 * self.event_tolerance }
    }
}

/// Which condition separates loading from unloading (see DOCUMENTATION.md).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
pub enum PhaseRule {
    /// Loading while the plastic element flows (p' = F'/k_sp >= 0): p only grows, F is continuous with the
    /// continuous unloading law. Only with [`UnloadingLaw::Continuous`].
    PlasticFlow,
    /// The thesis's conditions (section 2.3.1): loading while the drum moves down, unloading while it moves
    /// up. Default (with the thesis's anchored unloading law).
    #[default]
    DrumVelocity,
}

/// Where the soil springs are anchored after a phase switch (see DOCUMENTATION.md, "Unloading law").
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq, Eq, Default)]
pub enum UnloadingLaw {
    /// The plastic deformation reached in loading is kept: unloading F = k_se s + c_se s' with p locked
    /// where loading left it; F is continuous at every switch and the stationary drum sinks cycle by cycle.
    Continuous,
    /// Eq 2.39 literally: the unloading spring k_se is anchored at the static equilibrium (p = m_1 g / k_sp)
    /// and the loading spring k_sp at the initial surface (Eqs 2.21, 2.32: F_sTot = k_sp p); F jumps at the
    /// loading-to-unloading switch, and the force-deflection loop closes every cycle (no sinking). What the
    /// thesis computed (RESULTS.md); default.
    #[default]
    Anchored,
}

impl UnloadingLaw {
    /// [`Default::default`] as a constant (the FMU's start value is derived from it).
    pub const DEFAULT: UnloadingLaw = UnloadingLaw::Anchored;
}

/// Everything the model needs.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Params {
    pub machine: Machine,
    pub soil: Soil,
    pub numerics: Numerics,
    pub rule: PhaseRule,
    pub unloading: UnloadingLaw,
}

/// The data file, parsed.
#[derive(Debug, Clone)]
pub struct Data {
    pub machine: Machine,
    pub soils: SoilTable,
    pub numerics: Numerics,
    /// The rolling drum's geometry and compaction path, and its travel speed (m/s).
    pub rolling: Rolling,
    pub speed: f64,
}

impl Data {
    pub fn load() -> Result<Data, ParamError> {
        Self::parse(DATA_TOML)
    }

    pub fn parse(text: &str) -> Result<Data, ParamError> {
        let d: DataFile = toml::from_str(text).map_err(|e| ParamError::Data(e.to_string()))?;
        let m = &d.machine;
        let machine = Machine {
            m_1: m.m_1.value,
            m_d: m.m_d.value,
            k_d: m.k_d.value,
            c_d: m.c_d.value,
            eccentric_moment: m.eccentric_moment.value,
            f_v: m.f_v.value,
            g: m.g.value,
        };
        if d.soil.table.len() < 2 {
            return Err(ParamError::Data("soil.table needs at least two soils".into()));
        }
        let soils = SoilTable {
            points: d.soil.table.clone(),
            c_se: d.soil.c_se.value,
            eps_min: d.soil.interpolation.eps_min,
            eps_max: d.soil.interpolation.eps_max,
        };
        let numerics = Numerics {
            samples_per_cycle: d.numerics.samples_per_cycle.value,
            event_tolerance: d.numerics.event_tolerance.value,
        };
        let r = &d.rolling;
        // The Table 4-6 soils in order of compaction are the path's three points.
        let [loose, medium, dense] = &soils.points[..] else {
            return Err(ParamError::Data("the compaction path needs exactly three soil.table soils".into()));
        };
        let path = CompactionPath { points: [(0.0, loose.k_sp, loose.k_se), (r.kappa_medium.value, medium.k_sp, medium.k_se), (r.kappa_dense.value, dense.k_sp, dense.k_se)] };
        let rolling = Rolling { radius: r.radius.value, width: r.width.value, layer: r.layer.value, cell: r.cell.value, window: r.window.value, path };
        rolling.validate()?;
        Ok(Data { machine, soils, numerics, rolling, speed: r.speed.value })
    }

    /// The thesis baseline (Table 4-6, 6-cylinder machine) on the soil of plasticity `eps`.
    pub fn params(&self, eps: f64) -> Result<Params, ParamError> {
        let p = Params { machine: self.machine, soil: self.soils.soil(eps)?, numerics: self.numerics, rule: PhaseRule::default(), unloading: UnloadingLaw::default() };
        p.validate()?;
        Ok(p)
    }
}

/// The baseline parameters for soil `eps` (panics only if the compiled-in data file is broken, which
/// the tests rule out).
pub fn baseline(eps: f64) -> Result<Params, ParamError> {
    Data::load()?.params(eps)
}

impl Params {
    /// Range checks with the parameter's name; ranges are physical plausibility for a single-drum roller.
    pub fn validate(&self) -> Result<(), ParamError> {
        let m = &self.machine;
        check("m_1", m.m_1, 100.0, 1.0e5, "kg")?;
        check("m_d", m.m_d, 10.0, 1.0e5, "kg")?;
        if m.m_d > m.m_1 {
            return Err(ParamError::Inconsistent(format!(
                "m_d = {} kg exceeds the drum static load m_1 = {} kg (allowed: m_d <= m_1)",
                m.m_d, m.m_1
            )));
        }
        check("k_d", m.k_d, 1.0e3, 1.0e10, "N/m")?;
        check("c_d", m.c_d, 0.0, 1.0e8, "N s/m")?;
        check("eccentric_moment", m.eccentric_moment, 0.0, 100.0, "kg m")?;
        check("f_v", m.f_v, 1.0, 200.0, "Hz")?;
        check("g", m.g, 9.0, 10.5, "m/s2")?;
        let s = &self.soil;
        check("k_sp", s.k_sp, 1.0e4, 1.0e10, "N/m")?;
        check("k_se", s.k_se, 1.0e4, 1.0e10, "N/m")?;
        check("c_se", s.c_se, 1.0, 1.0e8, "N s/m")?;
        if self.unloading == UnloadingLaw::Anchored && self.rule == PhaseRule::PlasticFlow {
            // At the force peak the drum still moves down, so the re-anchored unloading force grows at
            // once and the phases would switch back and forth without end.
            return Err(ParamError::Inconsistent(
                "unloading_law = 0 (Eq 2.39 anchored at static equilibrium) needs phase_rule = 1 (drum-velocity rule); the plastic-flow rule (phase_rule = 0) goes with unloading_law = 1".into(),
            ));
        }
        let n = &self.numerics;
        check("samples_per_cycle", n.samples_per_cycle, 8.0, 1.0e5, "")?;
        check("event_tolerance", n.event_tolerance, 1.0e-15, 1.0e-3, "")?;
        Ok(())
    }

    /// delta_s^stat = m_1 g / k_s*, Eq 2.25: depth of the drum below the initial soil surface at rest.
    pub fn delta_stat(&self) -> f64 {
        self.machine.m_1 * self.machine.g / self.soil.k_star()
    }

    /// F_cent = m_v e omega_v^2 at frequency `f_v`, Eq 2.24.
    pub fn f_cent(&self, f_v: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * f_v;
        self.machine.eccentric_moment * w * w
    }
}
