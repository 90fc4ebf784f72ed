//! Frequency-domain figures of the ride library (Eqs 4.8-4.17, 5.1-5.4): overall rms over a band
//! and ISO 2631-1 band-weighted rms of sensors, for a terrain PSD traversed at a speed.
//!
//! The vehicle's FRF matrix is solved once per frequency and shared by every sensor asked for
//! (`Vehicle::rms_band` would solve it again per sensor), which keeps the ~40 vehicle cases of
//! the report well under a second.

use evaluation::bands::third_octave_bands;
use evaluation::weighting::Weighting;
use fmu_ride::analysis::Vehicle;
use nalgebra::Complex;
use std::f64::consts::PI;
use std::sync::atomic::{AtomicUsize, Ordering};

/// Divides the integration grids (1 = the report's resolution). The calibration's inner loop
/// uses a coarser grid and re-evaluates its result at full resolution.
pub static GRID_DIVISOR: AtomicUsize = AtomicUsize::new(1);

/// Points of a grid of `n` at the current divisor.
pub fn grid(n: usize) -> usize {
    (n / GRID_DIVISOR.load(Ordering::Relaxed).max(1)).max(8)
}

/// A vehicle traversing a profile: rear input delayed by wheelbase / speed (Eqs 4.8, 4.9).
pub struct Travel<'a> {
    pub vehicle: &'a Vehicle,
    pub wheelbase: f64,
    /// m/s
    pub speed: f64,
}

impl Travel<'_> {
    /// Acceleration gains w^4 |H_travel(w)|^2 of each sensor at `f` Hz (PSD per unit terrain PSD, Eq 4.17).
    pub fn gains(&self, sensors: &[&str], f: f64) -> Result<Vec<f64>, String> {
        let w = 2.0 * PI * f;
        let h = self.vehicle.frf_terrain(w)?;
        let delay = Complex::from_polar(1.0, -w * self.wheelbase / self.speed);
        let n = self.vehicle.model.n();
        sensors
            .iter()
            .map(|s| {
                let r = &self.vehicle.sensor(s)?.row;
                let hf: Complex<f64> = (0..n).map(|i| h[(i, 0)] * r[i]).sum();
                let hr: Complex<f64> = (0..n).map(|i| h[(i, 1)] * r[i]).sum();
                Ok(w.powi(4) * (hf + hr * delay).norm_sqr())
            })
            .collect()
    }

    /// Mean squares of the sensors' accelerations over [lo, hi] Hz for the temporal terrain PSD
    /// `psd` (m^2/Hz): Simpson's rule on a logarithmic grid of `n` intervals.
    pub fn mean_squares(&self, sensors: &[&str], psd: &dyn Fn(f64) -> f64, lo: f64, hi: f64, n: usize) -> Result<Vec<f64>, String> {
        let n = n.max(2) + n % 2;
        let (a, b) = (lo.ln(), hi.ln());
        let du = (b - a) / n as f64;
        let mut sum = vec![0.0; sensors.len()];
        for i in 0..=n {
            let f = (a + i as f64 * du).exp();
            let wgt = if i == 0 || i == n { 1.0 } else if i % 2 == 1 { 4.0 } else { 2.0 };
            let s = psd(f) * f * wgt;
            for (acc, g) in sum.iter_mut().zip(self.gains(sensors, f)?) {
                *acc += g * s;
            }
        }
        Ok(sum.into_iter().map(|x| x * du / 3.0).collect())
    }

    /// Overall rms over [lo, hi] (Eq 5.1).
    pub fn rms(&self, sensors: &[&str], psd: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> Result<Vec<f64>, String> {
        Ok(self.mean_squares(sensors, psd, lo, hi, grid(2000))?.into_iter().map(f64::sqrt).collect())
    }

    /// Unweighted a over [lo, hi] (Eq 5.1) and a_w (Eqs 5.2-5.4: one-third-octave band rms from
    /// nominal `lo` to `hi`, ISO 2631-1 table factors) for each (sensor, weighting).
    pub fn iso(&self, sensors: &[(&str, Weighting)], psd: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> Result<Vec<(f64, f64)>, String> {
        let names: Vec<&str> = sensors.iter().map(|s| s.0).collect();
        let a = self.rms(&names, psd, lo, hi)?;
        let bands = third_octave_bands(lo, hi).map_err(|e| e.to_string())?;
        let mut aw2 = vec![0.0; sensors.len()];
        for band in &bands {
            // 96 intervals per band resolve a mode of zeta 0.02 at the band centre.
            let ms = self.mean_squares(&names, psd, band.lower, band.upper, grid(96))?;
            for (k, (_, wgt)) in sensors.iter().enumerate() {
                let factor = wgt.table_factor(band.nominal).ok_or_else(|| format!("no ISO 2631-1 table factor for {} at {} Hz", wgt.name(), band.nominal))?;
                aw2[k] += factor * factor * ms[k];
            }
        }
        Ok(a.into_iter().zip(aw2).map(|(a, w2)| (a, w2.sqrt())).collect())
    }

    /// Acceleration PSD of each sensor at the frequencies `f`.
    pub fn psd(&self, sensors: &[&str], psd: &dyn Fn(f64) -> f64, f: &[f64]) -> Result<Vec<Vec<f64>>, String> {
        let mut out = vec![Vec::with_capacity(f.len()); sensors.len()];
        for &fi in f {
            for (k, g) in self.gains(sensors, fi)?.into_iter().enumerate() {
                out[k].push(g * psd(fi));
            }
        }
        Ok(out)
    }
}

/// Logarithmic frequency grid of `n` points from `lo` to `hi`.
pub fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| (lo.ln() + (hi / lo).ln() * i as f64 / (n - 1) as f64).exp()).collect()
}
