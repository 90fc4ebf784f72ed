//! Frequency-domain figures of the ride library (Eqs 4.8-4.17, 5.1-5.4): overall rms over a band
//! and ISO 2631-1 band-weighted rms of sensors, for a terrain PSD traversed at a speed.
//!
//! The sensors' FRFs come from the vehicle's modal expansion, made once per vehicle and shared
//! by every sensor, speed and road asked for ([`SensorModes`]; a frequency then costs 2n complex
//! divisions instead of an LU of the dynamic stiffness): the calibration evaluates the tables
//! tens of thousands of times.

use evaluation::bands::third_octave_bands;
use evaluation::weighting::Weighting;
use fmu_ride::analysis::Vehicle;
use nalgebra::{Complex, DMatrix, DVector};
use std::f64::consts::PI;
use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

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
        let delay = self.delay(w);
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

    /// The rear input's delay e^{-j w tau}, tau = wheelbase / speed (Eq 4.8).
    fn delay(&self, w: f64) -> Complex<f64> {
        Complex::from_polar(1.0, -w * self.wheelbase / self.speed)
    }

    /// The sensors' gains at `f` from their modal expansion, or by the direct solve where the
    /// expansion could not be had (repeated eigenvalues).
    fn gains_by(&self, modal: &Option<SensorModes>, sensors: &[&str], f: f64) -> Result<Vec<f64>, String> {
        match modal {
            Some(m) => {
                let w = 2.0 * PI * f;
                Ok(m.frf(w, self.delay(w)).into_iter().map(|h| w.powi(4) * h.norm_sqr()).collect())
            }
            None => self.gains(sensors, f),
        }
    }

    /// Mean squares of the sensors' accelerations over [lo, hi] Hz for the temporal terrain PSD
    /// `psd` (m^2/Hz): Simpson's rule on a logarithmic grid of `n` intervals.
    pub fn mean_squares(&self, sensors: &[&str], psd: &dyn Fn(f64) -> f64, lo: f64, hi: f64, n: usize) -> Result<Vec<f64>, String> {
        self.mean_squares_by(&SensorModes::of(self.vehicle, sensors)?, sensors, psd, lo, hi, n)
    }

    fn mean_squares_by(&self, modal: &Option<SensorModes>, sensors: &[&str], psd: &dyn Fn(f64) -> f64, lo: f64, hi: f64, n: usize) -> Result<Vec<f64>, String> {
        let grid = SimpsonGrid::new(lo, hi, n);
        let frfs = modal.as_ref().map(|m| grid.frfs(m));
        self.mean_squares_on(&grid, frfs.as_deref(), sensors, psd)
    }

    /// Mean squares on `grid`, from the sensors' front and rear FRFs at its points (`frfs`, by
    /// [`SimpsonGrid::frfs`]) or, without them, by the direct solve.
    fn mean_squares_on(&self, grid: &SimpsonGrid, frfs: Option<&[Vec<[Complex<f64>; 2]>]>, sensors: &[&str], psd: &dyn Fn(f64) -> f64) -> Result<Vec<f64>, String> {
        let mut sum = vec![0.0; sensors.len()];
        for (i, &(f, wgt)) in grid.points.iter().enumerate() {
            let s = psd(f) * f * wgt;
            match frfs {
                Some(h) => {
                    let w = 2.0 * PI * f;
                    let delay = self.delay(w);
                    for (acc, [hf, hr]) in sum.iter_mut().zip(&h[i]) {
                        *acc += w.powi(4) * (hf + hr * delay).norm_sqr() * s;
                    }
                }
                None => {
                    for (acc, g) in sum.iter_mut().zip(self.gains(sensors, f)?) {
                        *acc += g * s;
                    }
                }
            }
        }
        Ok(sum.into_iter().map(|x| x * grid.du / 3.0).collect())
    }

    /// Overall rms over [lo, hi] (Eq 5.1).
    pub fn rms(&self, sensors: &[&str], psd: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> Result<Vec<f64>, String> {
        Ok(self.mean_squares(sensors, psd, lo, hi, grid(2000))?.into_iter().map(f64::sqrt).collect())
    }

    /// Unweighted a over [lo, hi] (Eq 5.1) and a_w (Eqs 5.2-5.4: one-third-octave band rms from
    /// nominal `lo` to `hi`, ISO 2631-1 table factors) for each (sensor, weighting).
    pub fn iso(&self, sensors: &[(&str, Weighting)], psd: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> Result<Vec<(f64, f64)>, String> {
        let names: Vec<&str> = sensors.iter().map(|s| s.0).collect();
        self.iso_by(&SensorModes::of(self.vehicle, &names)?, sensors, psd, lo, hi)
    }

    /// [`Travel::iso`] with the modal expansion of these sensors on this vehicle already made
    /// (one vehicle at several speeds and roads).
    pub fn iso_by(&self, modal: &Option<SensorModes>, sensors: &[(&str, Weighting)], psd: &dyn Fn(f64) -> f64, lo: f64, hi: f64) -> Result<Vec<(f64, f64)>, String> {
        Ok(Self::iso_cases(&[(self, psd)], modal, sensors, lo, hi)?.remove(0))
    }

    /// [`Travel::iso_by`] for several travels of one vehicle (speeds, each on its road PSD): the
    /// sensors' FRFs at each integration point are made once for all of them.
    pub fn iso_cases(travels: &[(&Travel, &dyn Fn(f64) -> f64)], modal: &Option<SensorModes>, sensors: &[(&str, Weighting)], lo: f64, hi: f64) -> Result<Vec<Vec<(f64, f64)>>, String> {
        let names: Vec<&str> = sensors.iter().map(|s| s.0).collect();
        let on = |grid: &SimpsonGrid| -> Result<Vec<Vec<f64>>, String> {
            let frfs = modal.as_ref().map(|m| grid.frfs(m));
            travels.iter().map(|(tr, psd)| tr.mean_squares_on(grid, frfs.as_deref(), &names, psd)).collect()
        };
        let a = on(&SimpsonGrid::new(lo, hi, grid(2000)))?;
        let bands = third_octave_bands(lo, hi).map_err(|e| e.to_string())?;
        let mut aw2 = vec![vec![0.0; sensors.len()]; travels.len()];
        for band in &bands {
            // 96 intervals per band resolve a mode of zeta 0.02 at the band centre.
            let ms = on(&SimpsonGrid::new(band.lower, band.upper, grid(96)))?;
            for (aw2, ms) in aw2.iter_mut().zip(ms) {
                for (k, (_, wgt)) in sensors.iter().enumerate() {
                    let factor = wgt.table_factor(band.nominal).ok_or_else(|| format!("no ISO 2631-1 table factor for {} at {} Hz", wgt.name(), band.nominal))?;
                    aw2[k] += factor * factor * ms[k];
                }
            }
        }
        Ok(a.into_iter().zip(aw2).map(|(a, aw2)| a.into_iter().zip(aw2).map(|(a, w2)| (a.sqrt(), w2.sqrt())).collect()).collect())
    }

    /// Acceleration PSD of each sensor at the frequencies `f`.
    pub fn psd(&self, sensors: &[&str], psd: &dyn Fn(f64) -> f64, f: &[f64]) -> Result<Vec<Vec<f64>>, String> {
        let modal = SensorModes::of(self.vehicle, sensors)?;
        let mut out = vec![Vec::with_capacity(f.len()); sensors.len()];
        for &fi in f {
            for (k, g) in self.gains_by(&modal, sensors, fi)?.into_iter().enumerate() {
                out[k].push(g * psd(fi));
            }
        }
        Ok(out)
    }
}

/// Simpson's rule on a logarithmic grid of `n` intervals (made even) over [lo, hi] Hz: each
/// point's frequency and weight f x (1, 4, 2, ..., 4, 1); the integral is du / 3 times the sum.
struct SimpsonGrid {
    points: Vec<(f64, f64)>,
    du: f64,
}

impl SimpsonGrid {
    fn new(lo: f64, hi: f64, n: usize) -> Self {
        let n = n.max(2) + n % 2;
        let (a, b) = (lo.ln(), hi.ln());
        let du = (b - a) / n as f64;
        let points = (0..=n).map(|i| ((a + i as f64 * du).exp(), if i == 0 || i == n { 1.0 } else if i % 2 == 1 { 4.0 } else { 2.0 })).collect();
        SimpsonGrid { points, du }
    }

    /// At every point, each sensor's displacement FRFs to the front and the rear input.
    fn frfs(&self, m: &SensorModes) -> Vec<Vec<[Complex<f64>; 2]>> {
        let mut inv = Vec::new();
        self.points
            .iter()
            .map(|&(f, _)| {
                let mut h = vec![[Complex::new(0.0, 0.0); 2]; m.residue.len()];
                m.inputs_into(2.0 * PI * f, &mut inv, &mut h);
                h
            })
            .collect()
    }
}

/// The sensors' displacement FRFs to the two vertical terrain inputs as sums over the vehicle's
/// 2n modes. M, C and K are symmetric, so (s^2 M + s C + K)^-1 = sum_k v_k v_k^T / (a_k (s -
/// lambda_k)) with a_k = v_k^T (2 lambda_k M + C) v_k (the symmetric first-order form); with the
/// forcing K0 + s C0 of Eq 4.10 projected on each mode once, a frequency costs 2n complex
/// divisions instead of an LU of the dynamic stiffness, for the same FRF (agreement with the
/// direct solve is checked on every vehicle; a vehicle whose expansion misses it, as with a
/// repeated eigenvalue, keeps the direct solve).
pub struct SensorModes {
    lambda: Vec<Complex<f64>>,
    /// Per sensor, per mode: the residue of the front and of the rear input. The forcing
    /// K0 + s C0 over (s - lambda) is C0 + (K0 + lambda C0) / (s - lambda): the C0 parts summed
    /// over the modes are the direct terms in `direct`.
    residue: Vec<Vec<[Complex<f64>; 2]>>,
    direct: Vec<[Complex<f64>; 2]>,
}

/// Relative agreement with the direct solve that a modal expansion must show to be used.
pub const MODAL_AGREEMENT: f64 = 1e-8;

/// Set: every FRF by the direct solve (the reference the modal expansion is tested against).
pub static DIRECT_FRF: AtomicBool = AtomicBool::new(false);

impl SensorModes {
    /// The expansion, unless [`DIRECT_FRF`] is set.
    pub fn of(vehicle: &Vehicle, sensors: &[&str]) -> Result<Option<Self>, String> {
        if DIRECT_FRF.load(Ordering::Relaxed) {
            return Ok(None);
        }
        Self::expand(vehicle, sensors)
    }

    /// The expansion, or None where it misses the direct solve.
    pub fn expand(vehicle: &Vehicle, sensors: &[&str]) -> Result<Option<Self>, String> {
        let m = &vehicle.model;
        let n = m.n();
        let rows: Vec<&DVector<f64>> = sensors.iter().map(|s| vehicle.sensor(s).map(|x| &x.row)).collect::<Result<_, _>>()?;
        let eig = fmu_ride::modal::dynamic_matrix(m)?.complex_eigenvalues();
        let scale = eig.iter().map(|l| l.norm()).fold(0.0, f64::max);
        let tiny = 1e-9 * scale.max(1.0);
        // Conjugate pairs share conjugate coefficients (real matrices): solve the upper half and
        // the real eigenvalues only.
        let upper: Vec<Complex<f64>> = eig.iter().copied().filter(|l| l.im > tiny).collect();
        let reals: Vec<Complex<f64>> = eig.iter().copied().filter(|l| l.im.abs() <= tiny).map(|l| Complex::new(l.re, 0.0)).collect();
        if 2 * upper.len() + reals.len() != 2 * n {
            return Ok(None);
        }
        let cm = |a: &DMatrix<f64>| a.map(|x| Complex::new(x, 0.0));
        let (mm, cc, kk) = (cm(&m.m), cm(&m.c), cm(&m.k));
        let (k0, c0) = (cm(&m.k0), cm(&m.c0));
        let mut out = SensorModes { lambda: Vec::with_capacity(2 * n), residue: vec![Vec::with_capacity(2 * n); sensors.len()], direct: vec![[Complex::new(0.0, 0.0); 2]; sensors.len()] };
        for (l, conj) in upper.iter().map(|l| (*l, true)).chain(reals.iter().map(|l| (*l, false))) {
            // The mode shape by inverse iteration next to lambda, the eigenvalue refined from it by
            // the quadratic's Rayleigh quotient (v^T (l^2 M + l C + K) v = 0, the root nearest),
            // three times: a fixed shift d leaves an error of order d in v (the shifted matrix's own
            // eigenvector), so each solve shifts less from the refined value (FRF error ~1e-12).
            let mut v = DVector::from_element(n, Complex::new(1.0, 0.0));
            let mut l = l;
            let (mut a2, mut a1) = (Complex::new(0.0, 0.0), Complex::new(0.0, 0.0));
            for shift in [1e-8, 1e-11, 1e-14] {
                let mu = l * Complex::new(1.0 + shift, shift);
                v = (&mm * (mu * mu) + &cc * mu + &kk).lu().solve(&v).ok_or("modal expansion: singular shifted dynamic stiffness")?;
                let big = v.iter().map(|c| c.norm()).fold(0.0, f64::max);
                if !(big.is_finite() && big > 0.0) {
                    return Ok(None);
                }
                v /= Complex::new(big, 0.0);
                let q = |a: &DMatrix<Complex<f64>>| (v.transpose() * a * &v)[(0, 0)];
                let a0;
                (a2, a1, a0) = (q(&mm), q(&cc), q(&kk));
                let disc = (a1 * a1 - a2 * a0 * 4.0).sqrt();
                let near = [(-a1 + disc) / (a2 * 2.0), (-a1 - disc) / (a2 * 2.0)].into_iter().min_by(|x, y| (x - l).norm().total_cmp(&(y - l).norm())).expect("two roots");
                l = if conj { near } else { Complex::new(near.re, 0.0) };
            }
            let a = a2 * (l * 2.0) + a1;
            // Per input c: the K0 and C0 parts projected on the mode, over a_k.
            let part = |c: usize| ((v.transpose() * k0.column(c))[(0, 0)] / a, (v.transpose() * c0.column(c))[(0, 0)] / a);
            let parts = [part(0), part(1)];
            for (k, r) in rows.iter().enumerate() {
                let rv: Complex<f64> = (0..n).map(|i| v[i] * r[i]).sum();
                let res = parts.map(|(pk, pc)| rv * (pk + l * pc));
                let dir = parts.map(|(_, pc)| rv * pc);
                out.residue[k].push(res);
                for (acc, d) in out.direct[k].iter_mut().zip(dir) {
                    *acc += if conj { d + d.conj() } else { d };
                }
                if conj {
                    out.residue[k].push(res.map(|x| x.conj()));
                }
            }
            out.lambda.push(l);
            if conj {
                out.lambda.push(l.conj());
            }
        }
        // The expansion against the direct solve at the geometric mean of the modes.
        let w = (out.lambda.iter().map(|l| l.norm().ln()).sum::<f64>() / out.lambda.len() as f64).exp();
        let direct = vehicle.frf_terrain(w)?;
        let s = Complex::new(0.0, w);
        for (k, r) in rows.iter().enumerate() {
            for c in 0..2 {
                let want: Complex<f64> = (0..n).map(|i| direct[(i, c)] * r[i]).sum();
                let got = out.direct[k][c] + out.lambda.iter().zip(&out.residue[k]).map(|(l, q)| q[c] / (s - l)).sum::<Complex<f64>>();
                if (got - want).norm() > MODAL_AGREEMENT * want.norm().max(1e-300) {
                    return Ok(None);
                }
            }
        }
        Ok(Some(out))
    }

    /// Each sensor's displacement FRFs to the front and to the rear input, into `out`.
    fn inputs_into(&self, w: f64, inv: &mut Vec<Complex<f64>>, out: &mut [[Complex<f64>; 2]]) {
        let s = Complex::new(0.0, w);
        inv.clear();
        inv.extend(self.lambda.iter().map(|l| (s - l).inv()));
        for ((h, q), d) in out.iter_mut().zip(&self.residue).zip(&self.direct) {
            let (mut hf, mut hr) = (d[0], d[1]);
            for (q, i) in q.iter().zip(inv.iter()) {
                hf += q[0] * i;
                hr += q[1] * i;
            }
            *h = [hf, hr];
        }
    }

    /// The sensors' displacement FRFs to a profile traversed with the rear input delayed by
    /// `delay`.
    pub fn frf(&self, w: f64, delay: Complex<f64>) -> Vec<Complex<f64>> {
        let mut h = vec![[Complex::new(0.0, 0.0); 2]; self.residue.len()];
        self.inputs_into(w, &mut Vec::new(), &mut h);
        h.into_iter().map(|[hf, hr]| hf + hr * delay).collect()
    }
}

/// Logarithmic frequency grid of `n` points from `lo` to `hi`.
pub fn log_grid(lo: f64, hi: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| (lo.ln() + (hi / lo).ln() * i as f64 / (n - 1) as f64).exp()).collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use fmu_ride::analysis::SeatLinear;
    use fmu_ride::assembly::Variant;
    use fmu_ride::params::{Machine, RideParams};

    /// The modal expansion is the direct solve's FRF, for every variant, with and without a
    /// suspension seat, from 0.3 to 100 Hz: within 1e-7 (near 1e-12 at the modes; the terms cancel
    /// as the response rolls off, to 1e-8 at 90 Hz where the occupant moves 1e-5 of the ground).
    #[test]
    fn modal_frf_equals_the_direct_solve() {
        for m in Machine::all() {
            let p = RideParams::for_machine(m).unwrap();
            let cushion = SeatLinear::for_machine(m).unwrap();
            let suspended = SeatLinear { k_s: Some(2.0e4), c_s: 600.0, m_s: 20.0, ..cushion.clone() };
            for (v, s) in [(Variant::Dof7, &cushion), (Variant::Dof12, &cushion), (Variant::Dof12, &suspended)] {
                let veh = Vehicle::assemble(&p, v, Some(s)).unwrap();
                let sensors = ["floor.z", "floor.x", "cab.phi", "seat.z", "ff.z", "thesis.x_h"];
                let modal = SensorModes::expand(&veh, &sensors).unwrap().expect("distinct eigenvalues");
                let tr = Travel { vehicle: &veh, wheelbase: p.l_d + p.l_t, speed: 10.0 / 3.6 };
                let mut peak = vec![0.0f64; sensors.len()];
                let mut pairs = Vec::new();
                for f in log_grid(0.3, 100.0, 301) {
                    let w = 2.0 * PI * f;
                    let got = modal.frf(w, tr.delay(w));
                    let h = veh.frf_terrain(w).unwrap();
                    for (k, name) in sensors.iter().enumerate() {
                        let r = &veh.sensor(name).unwrap().row;
                        let want: Complex<f64> = (0..veh.model.n()).map(|i| (h[(i, 0)] + h[(i, 1)] * tr.delay(w)) * r[i]).sum();
                        peak[k] = peak[k].max(want.norm());
                        pairs.push((k, f, got[k], want));
                    }
                }
                for (k, f, got, want) in pairs {
                    let err = (got - want).norm();
                    assert!(err <= 1e-9 * peak[k] && err <= 1e-5 * want.norm(), "{} {v:?} {} {f} Hz: {got} vs {want}", m.key(), sensors[k]);
                }
            }
        }
    }
}
