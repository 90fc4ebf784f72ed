//! Terrain numbers from `data/terrain.toml` (embedded; provenance in the file).

use serde::Deserialize;
use std::sync::OnceLock;

#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct Iso8608 {
    /// cycle/m
    pub n0: f64,
    pub waviness: f64,
    pub classes: Vec<String>,
    /// m^3
    pub gd_n0: Vec<f64>,
}

/// The two-slope road classes of the thesis's Eq 1.9 (`data/terrain.toml` [two_slope_classes]).
#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct TwoSlopeClasses {
    /// cycle/m
    pub n0: f64,
    pub w1: f64,
    pub w2: f64,
    pub classes: Vec<String>,
    /// m^3
    pub s0: Vec<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct Track {
    pub n0: f64,
    pub w1: f64,
    pub w2: f64,
    pub s0: f64,
    pub speed_kmh: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct PlankData {
    pub height: f64,
    pub length: f64,
    pub speeds_kmh: Vec<f64>,
    pub edge: f64,
    pub position: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct Realisation {
    pub n_min: f64,
    pub n_max: f64,
    pub length: f64,
}

#[derive(Debug, Clone, Copy, PartialEq, Deserialize)]
pub struct Vehicle {
    pub wheelbase: f64,
}

#[derive(Debug, Clone, PartialEq, Deserialize)]
pub struct TerrainData {
    pub iso8608: Iso8608,
    pub two_slope_classes: TwoSlopeClasses,
    pub track: Track,
    pub plank: PlankData,
    pub realisation: Realisation,
    pub vehicle: Vehicle,
}

pub const TERRAIN_TOML: &str = include_str!("../data/terrain.toml");

impl TerrainData {
    pub fn parse(text: &str) -> Result<Self, String> {
        let d: TerrainData = toml::from_str(text).map_err(|e| e.to_string())?;
        if d.iso8608.classes.len() != d.iso8608.gd_n0.len() {
            return Err("[iso8608]: classes and gd_n0 differ in length".into());
        }
        if d.two_slope_classes.classes.len() != d.two_slope_classes.s0.len() {
            return Err("[two_slope_classes]: classes and s0 differ in length".into());
        }
        Ok(d)
    }
}

/// The embedded data (parsed once; its validity is tested).
pub fn terrain_data() -> &'static TerrainData {
    static DATA: OnceLock<TerrainData> = OnceLock::new();
    DATA.get_or_init(|| TerrainData::parse(TERRAIN_TOML).expect("embedded data/terrain.toml is valid (tested)"))
}
