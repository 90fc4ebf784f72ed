//! The linear seat (Eq 2.9: no friction, no stops) in closed form, for tests and analysis.

use crate::params::{Configuration, Resolved};
use num_complex::Complex64;

/// Steady-state amplitude ratios [z_s / z_c, z_h / z_c] for a harmonic floor motion at `f` Hz.
pub fn transmissibility(p: &Resolved, f: f64) -> [Complex64; 2] {
    let w = 2.0 * std::f64::consts::PI * f;
    let j = Complex64::i();
    let k_h = p.k_h + j * w * p.c_h;
    // Occupant on the cushion: (K_h - m_h w^2) Z_h = K_h Z_s.
    let occupant = k_h / (k_h - p.m_h * w * w);
    if p.configuration == Configuration::CushionOnly {
        return [Complex64::new(1.0, 0.0), occupant];
    }
    let k_s = p.k_s + j * w * p.c_s;
    // Seat mass: -m_s w^2 Z_s = -K_s (Z_s - Z_c) + K_h (Z_h - Z_s).
    let z_s = k_s / (k_s - p.m_s * w * w + k_h * (1.0 - occupant));
    [z_s, z_s * occupant]
}
