//! The standard's numbers (ISO 2631-1 weightings, band factors, EU 2002/44/EC values), parsed
//! once from the embedded data file `data/iso2631.toml`, which carries their provenance.

use serde::Deserialize;
use std::collections::BTreeMap;
use std::sync::OnceLock;

/// The analog definition of one weighting (ISO 2631-1 Annex A, Table A.1). Frequencies in Hz;
/// `f5 = f6 = inf` means the upward-step stage is absent, `f3 = inf` a numerator of 1.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct FilterDef {
    pub f1: f64,
    pub f2: f64,
    pub f3: f64,
    pub f4: f64,
    #[serde(rename = "Q4")]
    pub q4: f64,
    pub f5: f64,
    #[serde(rename = "Q5")]
    pub q5: f64,
    pub f6: f64,
    #[serde(rename = "Q6")]
    pub q6: f64,
    #[serde(rename = "K")]
    pub k: f64,
}

/// ISO 2631-1 Tables 3/4: factors x1000 at the nominal one-third-octave centres.
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct BandTable {
    pub f_nominal: Vec<f64>,
    #[serde(rename = "Wk")]
    pub wk: Vec<f64>,
    #[serde(rename = "Wd")]
    pub wd: Vec<f64>,
    #[serde(rename = "We")]
    pub we: Vec<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct AxisFactors {
    pub x: f64,
    pub y: f64,
    pub z: f64,
}

/// Directive 2002/44/EC Art. 3.2 daily exposure action and limit values.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct EuValues {
    /// m/s^2
    #[serde(rename = "action_A8")]
    pub action_a8: f64,
    #[serde(rename = "limit_A8")]
    pub limit_a8: f64,
    /// m/s^1.75
    #[serde(rename = "action_VDV")]
    pub action_vdv: f64,
    #[serde(rename = "limit_VDV")]
    pub limit_vdv: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct EvaluationValues {
    pub health_k: AxisFactors,
    pub running_rms_tau_s: f64,
    pub crest_factor_basic_limit: f64,
    pub eu_2002_44: EuValues,
}

/// ISO 2631-1 clause 6.3.3: ratios above which the basic method is to be supplemented.
#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct AdditionalMethods {
    pub mtvv_ratio: f64,
    pub vdv_ratio: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Iso2631 {
    pub filters: BTreeMap<String, FilterDef>,
    pub bands: BandTable,
    pub evaluation: EvaluationValues,
    /// Only in this crate's file (the reference transcription (reference/iso2631.toml) lacks it).
    #[serde(default)]
    pub additional_methods: Option<AdditionalMethods>,
}

/// The embedded data file as text (for tests comparing it with the reference transcription (reference/iso2631.toml)).
pub const ISO2631_TOML: &str = include_str!("../data/iso2631.toml");

impl Iso2631 {
    /// Parses a file in the layout of `data/iso2631.toml`.
    pub fn parse(text: &str) -> crate::Result<Self> {
        let d: Iso2631 = toml::from_str(text).map_err(|e| crate::Error::Data(e.to_string()))?;
        for name in ["Wk", "Wd", "We", "Wc"] {
            if !d.filters.contains_key(name) {
                return Err(crate::Error::Data(format!("[filters] lacks {name}")));
            }
        }
        let n = d.bands.f_nominal.len();
        if d.bands.wk.len() != n || d.bands.wd.len() != n || d.bands.we.len() != n {
            return Err(crate::Error::Data(format!("[bands]: every row must have {n} entries like f_nominal")));
        }
        Ok(d)
    }
}

/// The embedded standard data (parsed once; the embedded file is checked by the tests).
pub fn iso2631() -> &'static Iso2631 {
    static DATA: OnceLock<Iso2631> = OnceLock::new();
    DATA.get_or_init(|| Iso2631::parse(ISO2631_TOML).expect("embedded data/iso2631.toml is valid (tested)"))
}
