//! Seat parameters (Eq 2.8, Eqs 5.4-5.5) and their checks.

use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// How the seat is built.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Configuration {
    /// Cushion only: the suspension is rigid (k_s infinite), so m_s moves with the floor and the
    /// occupant sits on the cushion k_h, c_h. This is the seat of the thesis's test vehicles.
    CushionOnly,
    /// Suspension seat with k_s, c_s given directly.
    SuspensionStiffness,
    /// Suspension seat with k_s, c_s from f_ns, zeta_s (Eqs 5.4-5.5).
    SuspensionFrequency,
}

impl Configuration {
    pub fn from_code(code: i32) -> Option<Self> {
        match code {
            0 => Some(Configuration::CushionOnly),
            1 => Some(Configuration::SuspensionStiffness),
            2 => Some(Configuration::SuspensionFrequency),
            _ => None,
        }
    }

    pub fn code(self) -> i32 {
        match self {
            Configuration::CushionOnly => 0,
            Configuration::SuspensionStiffness => 1,
            Configuration::SuspensionFrequency => 2,
        }
    }
}

#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeatParameters {
    pub configuration: i32,
    /// m_s, kg
    pub m_s: f64,
    /// m_h, kg
    pub m_h: f64,
    /// k_h, N/m
    pub k_h: f64,
    /// c_h, N s/m
    pub c_h: f64,
    /// k_s, N/m (configuration 1)
    pub k_s: f64,
    /// c_s, N s/m (configuration 1)
    pub c_s: f64,
    /// f_ns, Hz (configuration 2)
    pub f_ns: f64,
    /// zeta_s (configuration 2)
    pub zeta_s: f64,
    /// f_s, N: Coulomb friction of the suspension
    pub f_s: f64,
    /// delta_s, m: half travel
    pub delta_s: f64,
    /// k_st, N/m: end-stop stiffness
    pub k_st: f64,
}

/// The shipped defaults as read from data/seat.toml.
#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct SeatData {
    configuration: i32,
    m_s: f64,
    m_h: f64,
    k_h: f64,
    zeta_h: f64,
    f_ns: f64,
    zeta_s: f64,
    f_s: f64,
    delta_s: f64,
    k_st: f64,
}

const DEFAULTS: &str = include_str!("../data/seat.toml");

/// Eq 5.4 inverted: k_s for a nominal frequency on m_h + m_s.
pub fn stiffness_for(f_ns: f64, m_h: f64, m_s: f64) -> f64 {
    (2.0 * PI * f_ns).powi(2) * (m_h + m_s)
}

/// Eq 5.5 inverted: c_s for a nominal damping ratio.
pub fn damping_for(zeta_s: f64, k_s: f64, m_h: f64, m_s: f64) -> f64 {
    2.0 * zeta_s * ((m_h + m_s) * k_s).sqrt()
}

impl Default for SeatParameters {
    fn default() -> Self {
        // The file is compiled in and checked by a test, so a parse failure is a build defect.
        let d: SeatData = toml::from_str(DEFAULTS).expect("data/seat.toml is valid");
        let k_s = stiffness_for(d.f_ns, d.m_h, d.m_s);
        SeatParameters {
            configuration: d.configuration,
            m_s: d.m_s,
            m_h: d.m_h,
            k_h: d.k_h,
            c_h: 2.0 * d.zeta_h * (d.k_h * d.m_h).sqrt(),
            k_s,
            c_s: damping_for(d.zeta_s, k_s, d.m_h, d.m_s),
            f_ns: d.f_ns,
            zeta_s: d.zeta_s,
            f_s: d.f_s,
            delta_s: d.delta_s,
            k_st: d.k_st,
        }
    }
}

/// The parameters the dynamics use, after the configuration has been resolved.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Resolved {
    pub configuration: Configuration,
    pub m_s: f64,
    pub m_h: f64,
    pub k_h: f64,
    pub c_h: f64,
    pub k_s: f64,
    pub c_s: f64,
    pub f_s: f64,
    pub delta_s: f64,
    pub k_st: f64,
}

impl SeatParameters {
    /// Checks every value and resolves k_s, c_s; errors name the parameter and allowed range.
    pub fn resolve(&self) -> Result<Resolved, String> {
        let configuration = Configuration::from_code(self.configuration).ok_or_else(|| format!("configuration = {} is not one of 0 (cushion only), 1 (k_s, c_s), 2 (f_ns, zeta_s)", self.configuration))?;
        let positive = |name: &str, v: f64| if v.is_finite() && v > 0.0 { Ok(()) } else { Err(format!("{name} = {v} must be > 0")) };
        let non_negative = |name: &str, v: f64| if v.is_finite() && v >= 0.0 { Ok(()) } else { Err(format!("{name} = {v} must be >= 0")) };
        positive("m_s", self.m_s)?;
        positive("m_h", self.m_h)?;
        positive("k_h", self.k_h)?;
        non_negative("c_h", self.c_h)?;
        let (k_s, c_s) = match configuration {
            Configuration::CushionOnly => (f64::INFINITY, 0.0),
            Configuration::SuspensionStiffness => {
                positive("k_s", self.k_s)?;
                non_negative("c_s", self.c_s)?;
                (self.k_s, self.c_s)
            }
            Configuration::SuspensionFrequency => {
                positive("f_ns", self.f_ns)?;
                non_negative("zeta_s", self.zeta_s)?;
                let k = stiffness_for(self.f_ns, self.m_h, self.m_s);
                (k, damping_for(self.zeta_s, k, self.m_h, self.m_s))
            }
        };
        non_negative("f_s", self.f_s)?;
        positive("delta_s", self.delta_s)?;
        non_negative("k_st", self.k_st)?;
        Ok(Resolved { configuration, m_s: self.m_s, m_h: self.m_h, k_h: self.k_h, c_h: self.c_h, k_s, c_s, f_s: self.f_s, delta_s: self.delta_s, k_st: self.k_st })
    }
}

impl Resolved {
    /// Eq 5.4 for the resolved suspension (infinite for cushion only).
    pub fn nominal_frequency(&self) -> f64 {
        (self.k_s / (self.m_h + self.m_s)).sqrt() / (2.0 * PI)
    }

    /// Eq 5.5 for the resolved suspension (0 for cushion only).
    pub fn nominal_damping_ratio(&self) -> f64 {
        if self.k_s.is_finite() { self.c_s / (2.0 * ((self.m_h + self.m_s) * self.k_s).sqrt()) } else { 0.0 }
    }
}
