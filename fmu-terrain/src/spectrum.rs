//! Spatial power spectral densities of road profiles and their temporal form at a speed.
//!
//! All in spatial frequency n (cycle/m) with S(n) in m^3; the angular forms are
//! Omega = 2 pi n (rad/m), S(Omega) = S(n) / (2 pi).

use crate::data::terrain_data;
use crate::{ParamError, check_range, param_error};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// A spatial PSD `S(n) = s0 (n / n0)^-w1` for n <= n0 and `s0 (n / n0)^-w2` above
/// (thesis Eqs 1.9/4.2; S_g(Omega_o) = s0, N1 = w1, N2 = w2). ISO 8608's waviness form is the
/// case w1 = w2 = w.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Spectrum {
    /// cycle/m
    pub n0: f64,
    /// m^3
    pub s0: f64,
    pub w1: f64,
    pub w2: f64,
}

impl Spectrum {
    pub fn two_slope(n0: f64, s0: f64, w1: f64, w2: f64) -> Result<Spectrum, ParamError> {
        check_range("n0", n0, 0.0, 1e3, false)?;
        check_range("s0", s0, 0.0, 1.0, false)?;
        check_range("w1", w1, 0.0, 10.0, true)?;
        check_range("w2", w2, 0.0, 10.0, true)?;
        Ok(Spectrum { n0, s0, w1, w2 })
    }

    /// ISO 8608 class by letter index 0..7 (A..H) at its geometric-mean level.
    pub fn iso8608(class: usize) -> Result<Spectrum, ParamError> {
        let iso = &terrain_data().iso8608;
        let gd = *iso.gd_n0.get(class).ok_or_else(|| param_error("class", class, format!("0..={} (A..H)", iso.gd_n0.len() - 1)))?;
        Spectrum::two_slope(iso.n0, gd, iso.waviness, iso.waviness)
    }

    /// ISO 8608 class by letter ("A".."H").
    pub fn iso8608_letter(letter: &str) -> Result<Spectrum, ParamError> {
        let iso = &terrain_data().iso8608;
        let i = iso.classes.iter().position(|c| c.eq_ignore_ascii_case(letter)).ok_or_else(|| param_error("class", letter, "one of A..H"))?;
        Spectrum::iso8608(i)
    }

    /// A road class ("A".."H") of the two-slope classification the thesis states (Eq 1.9,
    /// N1 = 2.0, N2 = 1.5 at n0 = 1/(2 pi) cycle/m) at its geometric-mean level.
    pub fn two_slope_class(letter: &str) -> Result<Spectrum, ParamError> {
        let c = &terrain_data().two_slope_classes;
        let i = c.classes.iter().position(|k| k.eq_ignore_ascii_case(letter)).ok_or_else(|| param_error("class", letter, "one of A..H"))?;
        Spectrum::two_slope(c.n0, c.s0[i], c.w1, c.w2)
    }

    /// The identified test track of section 4.2.2 (N1 = 3, N2 = 4, S_g(Omega_o) = 4e-4).
    pub fn test_track() -> Spectrum {
        let t = terrain_data().track;
        Spectrum { n0: t.n0, s0: t.s0, w1: t.w1, w2: t.w2 }
    }

    /// The same shape with the level multiplied by `factor` (amplitudes by its square root).
    pub fn scaled(self, factor: f64) -> Result<Spectrum, ParamError> {
        check_range("psd_scale", factor, 0.0, 1e6, false)?;
        Ok(Spectrum { s0: self.s0 * factor, ..self })
    }

    /// S(n), m^3.
    pub fn density(&self, n: f64) -> f64 {
        let w = if n <= self.n0 { self.w1 } else { self.w2 };
        self.s0 * (n / self.n0).powf(-w)
    }

    /// S(Omega) in m^3/rad at angular spatial frequency Omega (rad/m).
    pub fn angular_density(&self, omega: f64) -> f64 {
        self.density(omega / (2.0 * PI)) / (2.0 * PI)
    }

    /// Temporal PSD per Hz at speed v: S_d(f) = S(f / v) / v (Eq 4.1 inverted).
    pub fn temporal_density_hz(&self, f: f64, v: f64) -> f64 {
        self.density(f / v) / v
    }

    /// Temporal PSD per rad/s at speed v (Eq 4.3): S_g(omega) = S_g(Omega) / (2 pi v),
    /// Omega = omega / (2 pi v) cycle/m.
    pub fn temporal_density_rad(&self, omega: f64, v: f64) -> f64 {
        self.density(omega / (2.0 * PI * v)) / (2.0 * PI * v)
    }

    /// Closed-form integral of S(n) over [a, b] (m^2): the profile variance in that band.
    pub fn variance(&self, a: f64, b: f64) -> f64 {
        let piece = |lo: f64, hi: f64, w: f64| {
            if hi <= lo {
                0.0
            } else if (w - 1.0).abs() < 1e-12 {
                self.s0 * self.n0 * (hi / lo).ln()
            } else {
                self.s0 * self.n0 / (1.0 - w) * ((hi / self.n0).powf(1.0 - w) - (lo / self.n0).powf(1.0 - w))
            }
        };
        piece(a, b.min(self.n0), self.w1) + piece(a.max(self.n0), b, self.w2)
    }
}
