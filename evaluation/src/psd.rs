//! Welch power spectral density and integration of a PSD over a frequency range.
//!
//! The thesis's analyser (section 3.3) used a Hann time weighting with 75 % overlap and a
//! resolution of 0.125 Hz; [`welch_psd`] does the same: periodic Hann window, segment mean
//! removed, one-sided density in (unit)^2/Hz, segments averaged.

use crate::{Result, check_fs, check_signal, invalid};
use rustfft::{FftPlanner, num_complex::Complex};

/// A one-sided PSD on the uniform grid `f[k] = k * df`, k = 0..=nperseg/2.
#[derive(Debug, Clone, PartialEq)]
pub struct Psd {
    pub df: f64,
    /// (unit)^2 / Hz
    pub s: Vec<f64>,
    /// Number of averaged segments.
    pub segments: usize,
}

impl Psd {
    pub fn frequency(&self, k: usize) -> f64 {
        k as f64 * self.df
    }

    pub fn frequencies(&self) -> Vec<f64> {
        (0..self.s.len()).map(|k| self.frequency(k)).collect()
    }

    /// Mean square between `f_lo` and `f_hi` (Hz), the PSD taken as constant over each bin
    /// `[f_k - df/2, f_k + df/2]`, so that adjacent ranges add up exactly (Eqs 5.1, 5.2).
    pub fn mean_square_between(&self, f_lo: f64, f_hi: f64) -> Result<f64> {
        if !(f_lo.is_finite() && f_lo >= 0.0) {
            return Err(invalid("f_lo", f_lo, "a finite frequency >= 0 Hz"));
        }
        if !(f_hi.is_finite() && f_hi > f_lo) {
            return Err(invalid("f_hi", f_hi, format!("a finite frequency > f_lo = {f_lo} Hz")));
        }
        let top = (self.s.len() as f64 - 0.5) * self.df;
        if f_hi > top * (1.0 + 1e-12) {
            return Err(invalid("f_hi", f_hi, format!("<= {top} Hz, the top of this PSD's last bin")));
        }
        let mut sum = 0.0;
        for (k, s) in self.s.iter().enumerate() {
            let a = ((k as f64 - 0.5) * self.df).max(0.0);
            let b = (k as f64 + 0.5) * self.df;
            let overlap = b.min(f_hi) - a.max(f_lo);
            if overlap > 0.0 {
                sum += s * overlap;
            }
        }
        Ok(sum)
    }
}

/// Overall rms between two frequencies (Eq 5.1: the thesis uses 0.5..80 Hz).
pub fn rms_between(psd: &Psd, f_lo: f64, f_hi: f64) -> Result<f64> {
    psd.mean_square_between(f_lo, f_hi).map(f64::sqrt)
}

/// Segment length giving the resolution `df` at `fs` (the thesis: 0.125 Hz).
pub fn nperseg_for_resolution(fs: f64, df: f64) -> Result<usize> {
    check_fs(fs)?;
    if !(df.is_finite() && df > 0.0 && df < fs / 2.0) {
        return Err(invalid("df", df, format!("a resolution in (0, fs/2 = {}) Hz", fs / 2.0)));
    }
    Ok((fs / df).round() as usize)
}

/// The segment step and the window of a Welch estimate, after checking its arguments.
fn welch_segments(fs: f64, nperseg: usize, overlap: f64) -> Result<(usize, Vec<f64>)> {
    check_fs(fs)?;
    if nperseg < 4 {
        return Err(invalid("nperseg", nperseg, "at least 4 samples per segment"));
    }
    if !(overlap.is_finite() && (0.0..1.0).contains(&overlap)) {
        return Err(invalid("overlap", overlap, "a fraction in [0, 1)"));
    }
    let step = ((1.0 - overlap) * nperseg as f64).round().max(1.0) as usize;
    // Periodic Hann: w_n = sin^2(pi n / N), the DFT-even form used for spectral analysis.
    let window = (0..nperseg).map(|n| (std::f64::consts::PI * n as f64 / nperseg as f64).sin().powi(2)).collect();
    Ok((step, window))
}

/// One segment, its mean removed and windowed, into `buf`.
fn windowed(seg: &[f64], window: &[f64], buf: &mut [Complex<f64>]) {
    let mean = seg.iter().sum::<f64>() / seg.len() as f64;
    for ((b, v), w) in buf.iter_mut().zip(seg).zip(window) {
        *b = Complex::new((v - mean) * w, 0.0);
    }
}

/// Welch PSD of `x` sampled at `fs`: segments of `nperseg` samples overlapping by the fraction
/// `overlap` (0.75 for the thesis), periodic Hann window, each segment's mean removed.
pub fn welch_psd(x: &[f64], fs: f64, nperseg: usize, overlap: f64) -> Result<Psd> {
    let (step, window) = welch_segments(fs, nperseg, overlap)?;
    check_signal("x", x, nperseg)?;
    let w2: f64 = window.iter().map(|w| w * w).sum();
    let fft = FftPlanner::<f64>::new().plan_fft_forward(nperseg);
    let nbins = nperseg / 2 + 1;
    let mut acc = vec![0.0; nbins];
    let mut buf = vec![Complex::new(0.0, 0.0); nperseg];
    let mut segments = 0;
    let mut start = 0;
    while start + nperseg <= x.len() {
        windowed(&x[start..start + nperseg], &window, &mut buf);
        fft.process(&mut buf);
        for (a, b) in acc.iter_mut().zip(&buf) {
            *a += b.norm_sqr();
        }
        segments += 1;
        start += step;
    }
    Ok(Psd { df: fs / nperseg as f64, s: one_sided(&acc, nperseg, 1.0 / (fs * w2 * segments as f64)), segments })
}

/// One-sided density from summed |X_k|^2 of `n`-point DFTs: times `scale` (1 / (fs sum w^2
/// segments)), doubled except at DC and (even n) Nyquist.
fn one_sided(acc: &[f64], n: usize, scale: f64) -> Vec<f64> {
    acc.iter()
        .enumerate()
        .map(|(k, a)| {
            let one_sided = if k == 0 || (n.is_multiple_of(2) && k == n / 2) { 1.0 } else { 2.0 };
            a * scale * one_sided
        })
        .collect()
}

/// The PSD of one whole period of a periodic record (rectangular window, mean removed): each
/// harmonic of the period falls on its own bin, so a band's mean square is exact, free of the
/// leakage and the statistics of a Welch estimate.
pub fn periodogram(x: &[f64], fs: f64) -> Result<Psd> {
    check_fs(fs)?;
    check_signal("x", x, 4)?;
    let n = x.len();
    let mean = x.iter().sum::<f64>() / n as f64;
    let mut buf: Vec<Complex<f64>> = x.iter().map(|v| Complex::new(v - mean, 0.0)).collect();
    FftPlanner::<f64>::new().plan_fft_forward(n).process(&mut buf);
    let acc: Vec<f64> = buf[..n / 2 + 1].iter().map(|b| b.norm_sqr()).collect();
    Ok(Psd { df: fs / n as f64, s: one_sided(&acc, n, 1.0 / (fs * n as f64)), segments: 1 })
}

/// Transfer-function magnitude |H1(f)| = |S_xy| / S_xx from `x` (input) to `y` (output), Welch
/// averages with the window and segments of [`welch_psd`]: output content not driven by the
/// input at that frequency (an end-stop impact's harmonics while a sweep is elsewhere) averages
/// out of the cross spectrum. Returns (f, |H1|) for k = 1..=nperseg/2 where S_xx > 0.
pub fn welch_transfer(x: &[f64], y: &[f64], fs: f64, nperseg: usize, overlap: f64) -> Result<Vec<(f64, f64)>> {
    let (step, window) = welch_segments(fs, nperseg, overlap)?;
    check_signal("x", x, nperseg)?;
    check_signal("y", y, nperseg)?;
    if x.len() != y.len() {
        return Err(invalid("y", format!("{} samples", y.len()), format!("as many samples as x ({})", x.len())));
    }
    let fft = FftPlanner::<f64>::new().plan_fft_forward(nperseg);
    let nbins = nperseg / 2 + 1;
    let (mut sxx, mut sxy) = (vec![0.0; nbins], vec![Complex::new(0.0, 0.0); nbins]);
    let (mut bx, mut by) = (vec![Complex::new(0.0, 0.0); nperseg], vec![Complex::new(0.0, 0.0); nperseg]);
    let mut start = 0;
    while start + nperseg <= x.len() {
        for (buf, sig) in [(&mut bx, x), (&mut by, y)] {
            windowed(&sig[start..start + nperseg], &window, buf);
            fft.process(buf);
        }
        for k in 0..nbins {
            sxx[k] += bx[k].norm_sqr();
            sxy[k] += bx[k].conj() * by[k];
        }
        start += step;
    }
    let df = fs / nperseg as f64;
    Ok((1..nbins).filter(|&k| sxx[k] > 0.0).map(|k| (k as f64 * df, sxy[k].norm() / sxx[k])).collect())
}
