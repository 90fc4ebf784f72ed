//! The discrete obstacle of section 3.2.2: a plank of height h and length l lying across the
//! track, its edges smoothed by raised-cosine ramps of horizontal length e centred on the
//! edges (a modelling choice: the thesis gives no contact geometry; the ramps keep the rate
//! finite and the area h l).

use crate::data::terrain_data;
use crate::{ParamError, check_range};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Plank {
    /// m, leading edge of the plank on the x axis
    pub position: f64,
    /// m
    pub height: f64,
    /// m, along the travel direction
    pub length: f64,
    /// m, horizontal length of each edge ramp, 0 < edge <= length
    pub edge: f64,
}

impl Plank {
    pub fn new(position: f64, height: f64, length: f64, edge: f64) -> Result<Plank, ParamError> {
        check_range("plank_position", position, -1e6, 1e6, true)?;
        check_range("plank_height", height, 0.0, 1.0, false)?;
        check_range("plank_length", length, 0.0, 10.0, false)?;
        check_range("plank_edge", edge, 0.0, length, false)?;
        Ok(Plank { position, height, length, edge })
    }

    /// The thesis's 5 cm x 10 cm plank with the data file's edge and position.
    pub fn thesis() -> Plank {
        let p = &terrain_data().plank;
        Plank { position: p.position, height: p.height, length: p.length, edge: p.edge }
    }

    /// Elevation and slope of one ramp rising from 0 to h over [c - e/2, c + e/2].
    fn ramp(&self, x: f64, centre: f64) -> (f64, f64) {
        let s = (x - centre) / self.edge + 0.5;
        if s <= 0.0 {
            (0.0, 0.0)
        } else if s >= 1.0 {
            (self.height, 0.0)
        } else {
            (self.height * 0.5 * (1.0 - (PI * s).cos()), self.height * 0.5 * PI * (PI * s).sin() / self.edge)
        }
    }

    /// Curvature d2z/dx2 at x (1/m); steps at the ends of each ramp.
    pub fn curvature(&self, x: f64) -> f64 {
        let ramp = |centre: f64| {
            let s = (x - centre) / self.edge + 0.5;
            if s <= 0.0 || s >= 1.0 { 0.0 } else { self.height * 0.5 * PI * PI * (PI * s).cos() / (self.edge * self.edge) }
        };
        ramp(self.position) - ramp(self.position + self.length)
    }

    /// Elevation z (m) and slope dz/dx at x.
    pub fn at(&self, x: f64) -> (f64, f64) {
        let (up, dup) = self.ramp(x, self.position);
        let (down, ddown) = self.ramp(x, self.position + self.length);
        (up - down, dup - ddown)
    }
}
