//! The excitation of a two-axle vehicle at constant speed: the drum (front) at
//! x_f = x_start + v t, the rear tires one wheelbase behind at x_f - L, i.e. the front input
//! delayed by tau = L / v (Eq 4.8). Rates are z' = v dz/dx.

use crate::obstacle::Plank;
use crate::profile::RandomProfile;
use crate::{ParamError, check_range};
use std::sync::Arc;

/// What the vehicle drives on.
#[derive(Debug, Clone, PartialEq)]
pub enum Surface {
    Flat,
    /// Shared: one realisation can feed many runs (harness) without copying its tables.
    Random(Arc<RandomProfile>),
    Plank(Plank),
}

impl Surface {
    /// Elevation (m) and slope at x.
    pub fn at(&self, x: f64) -> (f64, f64) {
        match self {
            Surface::Flat => (0.0, 0.0),
            Surface::Random(p) => p.at(x),
            Surface::Plank(p) => p.at(x),
        }
    }

    /// Curvature d2z/dx2 at x (1/m).
    pub fn curvature(&self, x: f64) -> f64 {
        match self {
            Surface::Flat => 0.0,
            Surface::Random(p) => p.curvature(x),
            Surface::Plank(p) => p.curvature(x),
        }
    }
}

/// Inputs to the ride model at one instant: drum (front) and rear tires (m, m/s, up positive).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TerrainInputs {
    /// z_0f
    pub front_z: f64,
    /// dz_0f/dt
    pub front_v: f64,
    /// z_0r(t) = z_0f(t - tau)
    pub rear_z: f64,
    pub rear_v: f64,
}

#[derive(Debug, Clone, PartialEq)]
pub struct Terrain {
    pub surface: Surface,
    /// m/s, > 0
    pub speed: f64,
    /// m, l_d + l_t (Eq 4.8)
    pub wheelbase: f64,
    /// m, drum position at t = 0
    pub x_start: f64,
}

impl Terrain {
    pub fn new(surface: Surface, speed: f64, wheelbase: f64, x_start: f64) -> Result<Terrain, ParamError> {
        check_range("speed", speed, 0.0, 100.0, false)?;
        check_range("wheelbase", wheelbase, 0.0, 100.0, true)?;
        check_range("x_start", x_start, -1e7, 1e7, true)?;
        Ok(Terrain { surface, speed, wheelbase, x_start })
    }

    /// tau = L / v (Eq 4.8), s.
    pub fn delay(&self) -> f64 {
        self.wheelbase / self.speed
    }

    /// Drum position at time t (s from the start).
    pub fn front_x(&self, t: f64) -> f64 {
        self.x_start + self.speed * t
    }

    /// The inputs at time t (s from the start).
    pub fn inputs(&self, t: f64) -> TerrainInputs {
        let xf = self.front_x(t);
        let (zf, sf) = self.surface.at(xf);
        let (zr, sr) = self.surface.at(xf - self.wheelbase);
        TerrainInputs { front_z: zf, front_v: self.speed * sf, rear_z: zr, rear_v: self.speed * sr }
    }

    /// Vertical accelerations [front, rear] at time t: v^2 d2z/dx2, the time derivative of the
    /// rates in [`Terrain::inputs`] (for input extrapolation by a master).
    pub fn accelerations(&self, t: f64) -> [f64; 2] {
        let xf = self.front_x(t);
        let v2 = self.speed * self.speed;
        [v2 * self.surface.curvature(xf), v2 * self.surface.curvature(xf - self.wheelbase)]
    }

    /// The inputs sampled at fs from t = 0 for `n` samples (harness convenience).
    pub fn sample(&self, fs: f64, n: usize) -> Vec<TerrainInputs> {
        (0..n).map(|i| self.inputs(i as f64 / fs)).collect()
    }
}
