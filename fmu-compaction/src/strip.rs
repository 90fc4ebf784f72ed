//! The soil strip under a rolling drum: cells along the travel path, each with its own plastic set (rut
//! depth) and compaction state, kept only in a window around the drum (bounded memory for any pass length).
//!
//! The drum-soil contact stays the lumped model of the thesis (one k_sp, k_se, c_se for the drum); the strip
//! decides what soil the drum stands on. Over the static contact patch of half-length a = sqrt(2 R delta_stat)
//! (a rigid cylinder of radius R pressed delta_stat into the surface) the drum's plastic surface P is the
//! patch mean. Rolling at speed v renews the patch at the rate r = |v| / (2 a) with soil whose plastic set is
//! D (the mean of the cells about to enter), so P' gains -r (P - D) (engine.rs). At the end of every vibrator
//! cycle the cells under the patch take the drum's plastic surface (d = max(d, P)), their accumulated plastic
//! strain grows by the increase over the layer thickness, and the soil for the next loading is the patch
//! mean on the compaction path (`CompactionPath`).

use crate::params::{ParamError, Soil, check};
use serde::{Deserialize, Serialize};
use std::collections::VecDeque;

/// Geometry of the rolling drum and the strip (parameters).
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct Rolling {
    /// Drum radius R, m.
    pub radius: f64,
    /// Drum width B, m (line-load output only; the Table 4-6 stiffnesses are per drum).
    pub width: f64,
    /// Thickness H of the compacted lift, m: plastic strain = plastic set / H.
    pub layer: f64,
    /// Cell length along the path, m.
    pub cell: f64,
    /// Cells are kept within this distance of the drum, m; farther ones are dropped (virgin if revisited).
    pub window: f64,
    pub path: CompactionPath,
}

/// The compaction path: k_sp and k_se as functions of the accumulated plastic strain kappa, through the
/// three Table 4-6 soils at kappa = 0 (loose: eps 0.34), kappa_medium (eps 0.72) and kappa_dense (eps 0.87);
/// ln k piecewise linear in kappa between them, constant beyond the dense soil.
#[derive(Debug, Clone, Copy, Serialize, Deserialize, PartialEq)]
pub struct CompactionPath {
    /// (kappa, k_sp, k_se) of the three soils, kappa increasing from 0.
    pub points: [(f64, f64, f64); 3],
}

impl CompactionPath {
    pub fn soil(&self, kappa: f64, c_se: f64) -> Soil {
        let p = &self.points;
        let k = kappa.max(0.0);
        let (a, b) = if k <= p[1].0 { (p[0], p[1]) } else { (p[1], p[2]) };
        let w = ((k - a.0) / (b.0 - a.0)).clamp(0.0, 1.0);
        let lerp = |x: f64, y: f64| (x.ln() + w * (y.ln() - x.ln())).exp();
        Soil { k_sp: lerp(a.1, b.1), k_se: lerp(a.2, b.2), c_se }
    }
}

impl CompactionPath {
    /// The strain at which the path's soil has plasticity `eps` (the path's eps grows monotonically).
    pub fn kappa_of_eps(&self, eps: f64, c_se: f64) -> Result<f64, ParamError> {
        // The printed eps of Table 4-6 are rounded to 5e-4 (0.34 for 0.34002): that much is accepted at the ends.
        let (lo, hi) = (self.soil(0.0, c_se).eps(), self.soil(self.points[2].0, c_se).eps());
        check("eps (initial soil on the compaction path)", eps, (lo * 1e3).round() / 1e3, (hi * 1e3).round() / 1e3, "")?;
        let (mut a, mut b) = (0.0, self.points[2].0);
        for _ in 0..100 {
            let m = 0.5 * (a + b);
            if self.soil(m, c_se).eps() < eps { a = m } else { b = m }
        }
        Ok(0.5 * (a + b))
    }
}

impl Rolling {
    pub fn validate(&self) -> Result<(), ParamError> {
        check("drum.radius", self.radius, 0.1, 5.0, "m")?;
        check("drum.width", self.width, 0.1, 10.0, "m")?;
        check("soil.layer", self.layer, 0.01, 10.0, "m")?;
        check("strip.cell", self.cell, 1e-3, 0.5, "m")?;
        check("strip.window", self.window, 1.0, 1e4, "m")?;
        let p = &self.path.points;
        if !(p[0].0 == 0.0 && p[1].0 > 0.0 && p[2].0 > p[1].0) {
            return Err(ParamError::Inconsistent(format!(
                "compaction path strains must be 0 < compaction.kappa_medium < compaction.kappa_dense (got {}, {})",
                p[1].0, p[2].0
            )));
        }
        Ok(())
    }
}

/// One soil cell.
#[derive(Debug, Clone, Copy, Default, Serialize, Deserialize, PartialEq)]
pub struct Cell {
    /// Plastic set below the initial surface (rut depth), m.
    pub d: f64,
    /// Accumulated plastic strain (compaction state), 1.
    pub kappa: f64,
    /// Regime code (crate::Regime) of the drum when it last pressed this cell (0: never).
    pub regime: u8,
}

/// The cells near the drum. Cell i covers [i dx, (i+1) dx) of the path.
#[derive(Debug, Clone, Serialize, Deserialize, PartialEq)]
pub struct Strip {
    pub geo: Rolling,
    /// Index of cells[0].
    pub first: i64,
    pub cells: VecDeque<Cell>,
    /// State of a cell the drum has not touched.
    pub virgin: Cell,
    /// Drum position along the path, m.
    pub x: f64,
}

impl Strip {
    pub fn new(geo: Rolling, x: f64, kappa0: f64) -> Strip {
        let mut s = Strip { geo, first: 0, cells: VecDeque::new(), virgin: Cell { d: 0.0, kappa: kappa0, regime: 0 }, x };
        s.first = s.index(x - geo.window);
        s.keep_window();
        s
    }

    fn index(&self, x: f64) -> i64 {
        (x / self.geo.cell).floor() as i64
    }

    /// The cell at `i` (virgin outside the window).
    pub fn cell(&self, i: i64) -> Cell {
        usize::try_from(i - self.first).ok().and_then(|k| self.cells.get(k)).copied().unwrap_or(self.virgin)
    }

    /// Keeps exactly the cells within `window` of the drum: memory is bounded by 2 window / cell.
    pub fn keep_window(&mut self) {
        let (lo, hi) = (self.index(self.x - self.geo.window), self.index(self.x + self.geo.window));
        while self.first < lo && !self.cells.is_empty() {
            self.cells.pop_front();
            self.first += 1;
        }
        if self.cells.is_empty() {
            self.first = lo;
        }
        while self.first > lo {
            self.cells.push_front(self.virgin);
            self.first -= 1;
        }
        while self.first + self.cells.len() as i64 > hi + 1 {
            self.cells.pop_back();
        }
        while self.first + (self.cells.len() as i64) <= hi {
            self.cells.push_back(self.virgin);
        }
    }

    /// Cells whose centre lies in [x0, x1] (x0 <= x1).
    pub fn range(&self, x0: f64, x1: f64) -> std::ops::RangeInclusive<i64> {
        let dx = self.geo.cell;
        ((x0 / dx - 0.5).ceil() as i64)..=((x1 / dx - 0.5).floor() as i64)
    }

    /// Mean of `f` over [x0, x1], each cell weighted by its overlap: continuous in x0, x1, so the patch
    /// soil does not flicker as cell edges pass the patch edges.
    fn mean(&self, x0: f64, x1: f64, f: impl Fn(Cell) -> f64) -> f64 {
        let dx = self.geo.cell;
        let (i0, i1) = (self.index(x0), self.index(x1));
        if i0 == i1 {
            return f(self.cell(i0));
        }
        let mut sum = 0.0;
        for i in i0..=i1 {
            let lo = (i as f64 * dx).max(x0);
            let hi = ((i + 1) as f64 * dx).min(x1);
            sum += f(self.cell(i)) * (hi - lo).max(0.0);
        }
        sum / (x1 - x0)
    }

    /// Mean plastic set and compaction state under the patch [x - a, x + a].
    pub fn patch(&self, a: f64) -> Cell {
        Cell { d: self.mean(self.x - a, self.x + a, |c| c.d), kappa: self.mean(self.x - a, self.x + a, |c| c.kappa), regime: 0 }
    }

    /// Mean plastic set of the band the drum enters while it travels `dist` (signed) beyond its patch edge.
    pub fn entering(&self, a: f64, dist: f64) -> f64 {
        if dist >= 0.0 {
            self.mean(self.x + a, self.x + a + dist.max(self.geo.cell), |c| c.d)
        } else {
            self.mean(self.x - a + dist.min(-self.geo.cell), self.x - a, |c| c.d)
        }
    }

    /// Presses the cells under the patch to the drum's plastic surface `p` (depth below the initial surface).
    /// `regime` is recorded in every cell under the patch.
    pub fn press(&mut self, a: f64, p: f64, regime: u8) {
        let layer = self.geo.layer;
        for i in self.range(self.x - a, self.x + a) {
            if let Some(c) = usize::try_from(i - self.first).ok().and_then(|k| self.cells.get_mut(k)) {
                c.regime = regime;
                if p > c.d {
                    c.kappa += (p - c.d) / layer;
                    c.d = p;
                }
            }
        }
    }

    /// Plastic set of the cell just behind the patch (the rut the drum leaves), m.
    pub fn rut_behind(&self, a: f64, speed: f64) -> f64 {
        let x = if speed >= 0.0 { self.x - a - 0.5 * self.geo.cell } else { self.x + a + 0.5 * self.geo.cell };
        self.cell(self.index(x)).d
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn geo() -> Rolling {
        let path = CompactionPath { points: [(0.0, 6.44e6, 12.5e6), (0.02, 82.1e6, 31.9e6), (0.04, 283e6, 42.3e6)] };
        Rolling { radius: 0.75, width: 2.1, layer: 0.3, cell: 0.01, window: 2.0, path }
    }

    #[test]
    fn window_is_bounded_and_follows_the_drum() {
        let mut s = Strip::new(geo(), 0.0, 0.0);
        assert_eq!(s.cells.len(), 401);
        s.press(0.1, 0.01, 1);
        assert_eq!(s.cell(0).d, 0.01);
        assert_eq!(s.cell(-10).d, 0.01);
        assert_eq!(s.cell(10).d, 0.0); // centre 0.105 outside the patch
        s.x = 1000.0;
        s.keep_window();
        assert_eq!(s.cells.len(), 401);
        assert_eq!(s.cell(0).d, 0.0); // dropped: virgin again
        s.x = 999.0;
        s.keep_window();
        assert_eq!(s.cells.len(), 401);
    }

    #[test]
    fn path_passes_through_the_three_soils_and_is_monotone() {
        let g = geo();
        for (k, ksp, kse) in g.path.points {
            let s = g.path.soil(k, 7e4);
            assert!((s.k_sp / ksp - 1.0).abs() < 1e-12 && (s.k_se / kse - 1.0).abs() < 1e-12);
        }
        let mut last = g.path.soil(0.0, 7e4);
        for i in 1..100 {
            let s = g.path.soil(i as f64 * 5e-4, 7e4);
            assert!(s.k_sp >= last.k_sp && s.k_se >= last.k_se && s.eps() >= last.eps() - 1e-12);
            last = s;
        }
        assert_eq!(g.path.soil(1.0, 7e4), g.path.soil(0.04, 7e4));
    }

    #[test]
    fn press_raises_strain_by_the_set_over_the_layer() {
        let mut s = Strip::new(geo(), 0.0, 0.0);
        s.press(0.05, 0.006, 1);
        s.press(0.05, 0.003, 2); // shallower: no change but the regime
        let c = s.cell(0);
        assert_eq!(c.d, 0.006);
        assert!((c.kappa - 0.02).abs() < 1e-15);
        assert_eq!(c.regime, 2);
        let p = s.patch(0.05);
        assert!((p.d - 0.006).abs() < 1e-15);
        assert_eq!(s.entering(0.05, 0.03), 0.0);
        s.x = 0.02; // the drum moved on: the cell just behind the patch was under it
        assert_eq!(s.rut_behind(0.05, 1.0), 0.006);
        assert_eq!(s.rut_behind(0.05, -1.0), 0.0);
    }
}
