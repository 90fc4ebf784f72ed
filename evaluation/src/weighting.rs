//! ISO 2631-1 frequency weightings: the analog definition H(s) (Annex A), the one-third-octave
//! band factors (Tables 3/4, thesis Eqs 5.3-5.4) and a digital time-domain filter.
//!
//! The digital filter is the analog H(s) split into its second-order stages (high-pass,
//! low-pass, a-v transition, upward step), each mapped by the bilinear transform pre-warped at
//! the stage's own corner frequency, so every corner is exact. The remaining frequency warping
//! grows as (pi f / fs)^2 / 3: up to 80 Hz the magnitude stays within 1.5 % of the analog
//! definition at fs = 1 kHz and within 0.4 % at fs = 2 kHz (measured 1.39 % and 0.35 %, worst
//! at 80 Hz, scaling as 1/fs^2; tests `digital_matches_analog_*`). Below 1 kHz the error grows
//! fast (5 % at 512 Hz, 24 % at 256 Hz): resample or use the band factors there.

use crate::bands::{Band, BandSpectrum};
use crate::data::{FilterDef, iso2631};
use crate::{Result, check_fs, check_signal, invalid};
use rustfft::num_complex::Complex;
use std::f64::consts::{FRAC_1_SQRT_2, PI};

/// The weightings of ISO 2631-1 used by the thesis (Wk vertical, Wd horizontal, We rotational)
/// plus Wc (seat-back fore-aft).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum Weighting {
    Wk,
    Wd,
    We,
    Wc,
}

/// Where a band weighting factor comes from.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum FactorSource {
    /// ISO 2631-1 Tables 3/4 at the nominal centre, as the thesis applies them (Eq 5.3);
    /// only for the tabulated bands 0.5..80 Hz and Wk, Wd, We.
    Table,
    /// |H(j 2 pi f_m)| of the analog definition at the exact band centre.
    AnalogAtCentre,
}

/// One analog second-order stage (b0 s^2 + b1 s + b2) / (a0 s^2 + a1 s + a2) and the
/// frequency (rad/s) at which its bilinear map is pre-warped.
#[derive(Debug, Clone, Copy)]
struct AnalogStage {
    b: [f64; 3],
    a: [f64; 3],
    prewarp: f64,
}

impl AnalogStage {
    fn eval(&self, s: Complex<f64>) -> Complex<f64> {
        let num = s * s * self.b[0] + s * self.b[1] + self.b[2];
        let den = s * s * self.a[0] + s * self.a[1] + self.a[2];
        num / den
    }
}

impl Weighting {
    pub fn name(self) -> &'static str {
        match self {
            Weighting::Wk => "Wk",
            Weighting::Wd => "Wd",
            Weighting::We => "We",
            Weighting::Wc => "Wc",
        }
    }

    /// The standard's parameters from the data file.
    pub fn definition(self) -> FilterDef {
        iso2631().filters[self.name()]
    }

    /// H(s) as its stages, in the order Hh, Hl, Ht, Hs (Hs omitted when absent).
    fn stages(self) -> (Vec<AnalogStage>, f64) {
        let d = self.definition();
        let w = |f: f64| 2.0 * PI * f;
        let (w1, w2, w4) = (w(d.f1), w(d.f2), w(d.f4));
        let mut st = vec![
            // Hh = s^2 / (s^2 + w1 s / Q1 + w1^2), Q1 = 1/sqrt(2)
            AnalogStage { b: [1.0, 0.0, 0.0], a: [1.0, w1 / FRAC_1_SQRT_2, w1 * w1], prewarp: w1 },
            // Hl = w2^2 / (s^2 + w2 s / Q2 + w2^2), Q2 = 1/sqrt(2)
            AnalogStage { b: [0.0, 0.0, w2 * w2], a: [1.0, w2 / FRAC_1_SQRT_2, w2 * w2], prewarp: w2 },
            // Ht = (1 + s/w3) / (1 + s/(Q4 w4) + s^2/w4^2)
            AnalogStage {
                b: [0.0, if d.f3.is_finite() { 1.0 / w(d.f3) } else { 0.0 }, 1.0],
                a: [1.0 / (w4 * w4), 1.0 / (d.q4 * w4), 1.0],
                prewarp: w4,
            },
        ];
        if d.f5.is_finite() && d.f6.is_finite() {
            let (w5, w6) = (w(d.f5), w(d.f6));
            // Hs = (s^2 + w5 s/Q5 + w5^2) / (s^2 + w6 s/Q6 + w6^2)
            st.push(AnalogStage { b: [1.0, w5 / d.q5, w5 * w5], a: [1.0, w6 / d.q6, w6 * w6], prewarp: (w5 * w6).sqrt() });
        }
        (st, d.k)
    }

    /// H(j 2 pi f) of the analog definition.
    pub fn analog(self, f: f64) -> Complex<f64> {
        let s = Complex::new(0.0, 2.0 * PI * f);
        let (stages, k) = self.stages();
        stages.iter().fold(Complex::new(k, 0.0), |h, st| h * st.eval(s))
    }

    /// |H(j 2 pi f)|.
    pub fn magnitude(self, f: f64) -> f64 {
        self.analog(f).norm()
    }

    /// The ISO 2631-1 table factor (not x1000) at a nominal band centre, if tabulated.
    pub fn table_factor(self, nominal: f64) -> Option<f64> {
        let t = &iso2631().bands;
        let row = match self {
            Weighting::Wk => &t.wk,
            Weighting::Wd => &t.wd,
            Weighting::We => &t.we,
            Weighting::Wc => return None,
        };
        t.f_nominal.iter().position(|f| (f - nominal).abs() <= 1e-9 * nominal).map(|i| row[i] / 1000.0)
    }

    /// The factor W_j(f_i) of Eq 5.3 for one band.
    pub fn band_factor(self, band: &Band, source: FactorSource) -> Result<f64> {
        match source {
            FactorSource::AnalogAtCentre => Ok(self.magnitude(band.centre)),
            FactorSource::Table => self.table_factor(band.nominal).ok_or_else(|| {
                invalid("band", band.nominal, format!("a band tabulated for {} in ISO 2631-1 (0.5..80 Hz; Wc not tabulated): use FactorSource::AnalogAtCentre", self.name()))
            }),
        }
    }

    /// Eqs 5.3-5.4: a_w = sqrt(sum_i (W_j(f_i) a(f_i))^2).
    pub fn weighted_rms(self, spectrum: &BandSpectrum, source: FactorSource) -> Result<f64> {
        let mut sum = 0.0;
        for (band, a) in spectrum.bands.iter().zip(&spectrum.rms) {
            let aw = self.band_factor(band, source)? * a;
            sum += aw * aw;
        }
        Ok(sum.sqrt())
    }

    /// The digital time-domain filter at sampling rate `fs` (needs fs > 2 f2 = 200 Hz so the
    /// low-pass corner lies below Nyquist; >= 1 kHz for the stated accuracy up to 80 Hz).
    pub fn digital(self, fs: f64) -> Result<DigitalWeighting> {
        check_fs(fs)?;
        let d = self.definition();
        if fs <= 2.0 * d.f2 {
            return Err(invalid("fs", fs, format!("> {} Hz (twice the {} band-limiting low-pass corner f2)", 2.0 * d.f2, self.name())));
        }
        let (stages, gain) = self.stages();
        let t = 1.0 / fs;
        let sections = stages
            .iter()
            .map(|st| {
                // s -> c (z - 1)/(z + 1), c = wp / tan(wp T / 2): exact at the stage's corner wp.
                let c = st.prewarp / (st.prewarp * t / 2.0).tan();
                let map = |p: [f64; 3]| {
                    let (q0, q1, q2) = (p[0] * c * c, p[1] * c, p[2]);
                    [q0 + q1 + q2, 2.0 * (q2 - q0), q0 - q1 + q2]
                };
                let (b, a) = (map(st.b), map(st.a));
                Biquad { b: [b[0] / a[0], b[1] / a[0], b[2] / a[0]], a: [a[1] / a[0], a[2] / a[0]] }
            })
            .collect();
        Ok(DigitalWeighting { weighting: self, fs, gain, sections })
    }

    /// Filters `x` sampled at `fs` (zero initial state): shorthand for `digital(fs)?.filter(x)`.
    pub fn filter(self, x: &[f64], fs: f64) -> Result<Vec<f64>> {
        self.digital(fs)?.filter(x)
    }
}

/// y[n] = b0 x[n] + b1 x[n-1] + b2 x[n-2] - a1 y[n-1] - a2 y[n-2].
#[derive(Debug, Clone, Copy, PartialEq)]
struct Biquad {
    b: [f64; 3],
    a: [f64; 2],
}

/// A weighting as a cascade of digital biquads at one sampling rate.
#[derive(Debug, Clone, PartialEq)]
pub struct DigitalWeighting {
    pub weighting: Weighting,
    pub fs: f64,
    gain: f64,
    sections: Vec<Biquad>,
}

impl DigitalWeighting {
    /// The digital frequency response at `f` Hz: H(e^{j 2 pi f / fs}).
    pub fn response(&self, f: f64) -> Complex<f64> {
        let z1 = Complex::from_polar(1.0, -2.0 * PI * f / self.fs); // z^-1
        self.sections.iter().fold(Complex::new(self.gain, 0.0), |h, q| {
            let num = Complex::new(q.b[0], 0.0) + z1 * q.b[1] + z1 * z1 * q.b[2];
            let den = Complex::new(1.0, 0.0) + z1 * q.a[0] + z1 * z1 * q.a[1];
            h * num / den
        })
    }

    /// Filters a whole signal from rest (transposed direct form II per section).
    pub fn filter(&self, x: &[f64]) -> Result<Vec<f64>> {
        check_signal("x", x, 0)?;
        let mut y: Vec<f64> = x.iter().map(|v| v * self.gain).collect();
        for q in &self.sections {
            let (mut s1, mut s2) = (0.0, 0.0);
            for v in y.iter_mut() {
                let input = *v;
                let out = q.b[0] * input + s1;
                s1 = q.b[1] * input - q.a[0] * out + s2;
                s2 = q.b[2] * input - q.a[1] * out;
                *v = out;
            }
        }
        Ok(y)
    }
}
