//! A seeded random road profile by harmonic superposition (random phase, deterministic
//! amplitude):
//!
//! z(x) = sum_k a_k cos(2 pi n_k x + phi_k),  n_k = k / L,  a_k = sqrt(2 S(n_k) / L),
//!
//! for every k with n_min <= n_k <= n_max, L the period. The phases phi_k are uniform on
//! [0, 2 pi), drawn from ChaCha8 seeded with `seed`, one per k in increasing order from k = 1
//! (so a narrower band keeps the phases of the harmonics it retains). The periodogram of one
//! period equals S(n_k) at every harmonic and the variance is sum a_k^2 / 2, the Riemann sum
//! of the integral of S.
//!
//! The sum is evaluated once on a uniform grid of at least 8 points per shortest wavelength
//! by an inverse FFT (exact at the grid points) for z and dz/dx; between grid points a cubic
//! Hermite interpolant of those values gives z and its derivative, so the slope is exactly the
//! derivative of the returned z (tested against the direct sum).

use crate::spectrum::Spectrum;
use crate::{ParamError, check_range, param_error};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rustfft::{FftPlanner, num_complex::Complex};
use serde::{Deserialize, Serialize};
use std::f64::consts::PI;

/// Grid points per shortest wavelength (1 / n_max): Hermite error ~ (pi/8)^4 / 384 < 1e-4.
const POINTS_PER_WAVELENGTH: f64 = 8.0;
/// Largest grid (2^22 points: 64 MiB for z and slope).
const MAX_GRID: usize = 1 << 22;

/// The harmonics of a realisation: spatial band and period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Band {
    /// cycle/m
    pub n_min: f64,
    /// cycle/m
    pub n_max: f64,
    /// m, the profile's period (harmonic spacing 1 / length)
    pub length: f64,
}

impl Band {
    /// The defaults of `data/terrain.toml` [realisation].
    pub fn default_realisation() -> Band {
        let r = crate::data::terrain_data().realisation;
        Band { n_min: r.n_min, n_max: r.n_max, length: r.length }
    }

    pub fn check(&self) -> Result<(), ParamError> {
        check_range("length", self.length, 1.0, 1e6, true)?;
        check_range("n_max", self.n_max, 0.0, 1e3, false)?;
        check_range("n_min", self.n_min, 0.0, self.n_max, false)?;
        if self.k_max() < self.k_min() {
            return Err(param_error("n_min", self.n_min, format!("a band [n_min, n_max] holding at least one harmonic k / length = k / {} cycle/m", self.length)));
        }
        if self.grid_points() > MAX_GRID {
            return Err(param_error(
                "n_max",
                self.n_max,
                format!("n_max * length <= {} (grid limit 2^22 points at {POINTS_PER_WAVELENGTH} per wavelength); length = {} m", MAX_GRID as f64 / POINTS_PER_WAVELENGTH, self.length),
            ));
        }
        Ok(())
    }

    pub fn k_min(&self) -> usize {
        ((self.n_min * self.length).ceil() as usize).max(1)
    }

    pub fn k_max(&self) -> usize {
        (self.n_max * self.length).floor() as usize
    }

    fn grid_points(&self) -> usize {
        ((self.n_max * self.length * POINTS_PER_WAVELENGTH).ceil() as usize).max(16).next_power_of_two()
    }
}

/// One realisation, evaluated anywhere on the (periodic) x axis.
#[derive(Debug, Clone, PartialEq)]
pub struct RandomProfile {
    pub spectrum: Spectrum,
    pub band: Band,
    pub seed: u64,
    dx: f64,
    /// Per grid point: z (re) and the slope times dx (im, what the Hermite interpolant uses),
    /// side by side so that a cell's four numbers are two adjacent entries.
    table: Vec<Complex<f64>>,
}

impl RandomProfile {
    pub fn new(spectrum: Spectrum, band: Band, seed: u64) -> Result<RandomProfile, ParamError> {
        band.check()?;
        let n = band.grid_points();
        let dx = band.length / n as f64;
        // z = Re sum A_k e^{i 2 pi k j / N} (A_k = a_k e^{i phi_k}) and dz/dx (B_k = A_k i 2 pi n_k)
        // are real: with each coefficient split half at k, half conjugated at N - k, the inverse
        // transform of X = (A + i B) gives z + i dz/dx, both at once (k_max < N / 2).
        //
        // The N-point transform as P = 8 of N / 8 points, one per residue r of j mod P:
        // x[P m + r] = sum_q Y_r[q] e^{i 2 pi m q / (N / P)} with Y_r[q] = sum over k = q mod N / P
        // of X[k] w^{r k}, w = e^{i 2 pi / N}. Only the 2 (k_max - k_min + 1) non-zero X enter,
        // so this needs k_max twiddle factors instead of the planner's ~N for one N-point plan,
        // and transforms that fit the cache.
        const P: usize = 8;
        let m = n / P;
        let mut y = vec![Complex::new(0.0, 0.0); n];
        let i = Complex::new(0.0, 1.0);
        for (k, phi) in Self::phases(seed, band.k_max()).into_iter().enumerate().map(|(i, p)| (i + 1, p)) {
            if k < band.k_min() {
                continue;
            }
            let nk = k as f64 / band.length;
            let a = (2.0 * spectrum.density(nk) / band.length).sqrt();
            let ak = Complex::from_polar(a, phi);
            let bk = ak * Complex::new(0.0, 2.0 * PI * nk);
            let (up, down) = (0.5 * (ak + i * bk), 0.5 * (ak.conj() + i * bk.conj()));
            let wk = Complex::from_polar(1.0, 2.0 * PI * k as f64 / n as f64);
            // w^{r (N - k)} = conj(w^{r k}).
            let mut wr = Complex::new(1.0, 0.0);
            for r in 0..P {
                y[r * m + k % m] += up * wr;
                y[r * m + (n - k) % m] += down * wr.conj();
                wr *= wk;
            }
        }
        // One plan, applied to each of the P blocks of m.
        FftPlanner::<f64>::new().plan_fft_inverse(m).process(&mut y);
        // Written in grid order (x[P q + r] = block r at q), so the table is filled once.
        let table = (0..n).map(|j| y[(j % P) * m + j / P]).map(|v| Complex::new(v.re, v.im * dx)).collect();
        Ok(RandomProfile { spectrum, band, seed, dx, table })
    }

    /// The phases phi_1..phi_kmax of the seed.
    pub fn phases(seed: u64, k_max: usize) -> Vec<f64> {
        let mut rng = ChaCha8Rng::seed_from_u64(seed);
        (0..k_max).map(|_| 2.0 * PI * rng.random::<f64>()).collect()
    }

    /// The harmonics (n_k, a_k, phi_k) of this realisation: the direct-sum definition.
    pub fn harmonics(&self) -> Vec<(f64, f64, f64)> {
        let (kmin, kmax) = (self.band.k_min(), self.band.k_max());
        Self::phases(self.seed, kmax)
            .into_iter()
            .enumerate()
            .map(|(i, p)| (i + 1, p))
            .filter(|(k, _)| *k >= kmin)
            .map(|(k, p)| {
                let nk = k as f64 / self.band.length;
                (nk, (2.0 * self.spectrum.density(nk) / self.band.length).sqrt(), p)
            })
            .collect()
    }

    /// Grid spacing of the evaluation table, m.
    pub fn dx(&self) -> f64 {
        self.dx
    }

    /// The exact values on the grid x_j = j dx (one period).
    pub fn grid(&self) -> Vec<f64> {
        self.table.iter().map(|e| e.re).collect()
    }

    /// The grid cell of x: values and scaled slopes at its ends and the local coordinate t in [0, 1).
    fn cell(&self, x: f64) -> (f64, f64, f64, f64, f64) {
        let n = self.table.len();
        let u = x.rem_euclid(self.band.length) / self.dx;
        let j = (u.floor() as usize).min(n - 1);
        let (a, b) = (self.table[j], self.table[(j + 1) % n]);
        (a.re, b.re, a.im, b.im, u - j as f64)
    }

    /// Curvature d2z/dx2 of the interpolant at x (1/m): piecewise linear, the derivative of
    /// the slope returned by [`RandomProfile::at`].
    pub fn curvature(&self, x: f64) -> f64 {
        let (z0, z1, m0, m1, t) = self.cell(x);
        ((12.0 * t - 6.0) * z0 + (6.0 * t - 4.0) * m0 + (6.0 - 12.0 * t) * z1 + (6.0 * t - 2.0) * m1) / (self.dx * self.dx)
    }

    /// Elevation z (m) and slope dz/dx at x (m); periodic with `band.length`.
    pub fn at(&self, x: f64) -> (f64, f64) {
        let (z0, z1, m0, m1, t) = self.cell(x);
        let (t2, t3) = (t * t, t * t * t);
        let z = (2.0 * t3 - 3.0 * t2 + 1.0) * z0 + (t3 - 2.0 * t2 + t) * m0 + (-2.0 * t3 + 3.0 * t2) * z1 + (t3 - t2) * m1;
        let dz = ((6.0 * t2 - 6.0 * t) * z0 + (3.0 * t2 - 4.0 * t + 1.0) * m0 + (-6.0 * t2 + 6.0 * t) * z1 + (3.0 * t2 - 2.0 * t) * m1) / self.dx;
        (z, dz)
    }
}
