//! IEC 61260 base-10 one-third-octave bands and band rms from a PSD (thesis Eq 5.2).
//!
//! Band index `k` (k = 0 at 1 kHz): exact centre `f_m = 1000 * 10^(k/10)` Hz, edges
//! `f_m * 10^(-+1/20)`. The nominal label is the R10 preferred number of the centre
//! (1, 1.25, 1.6, 2, 2.5, 3.15, 4, 5, 6.3, 8 times a power of ten).

use crate::psd::Psd;
use crate::{Result, invalid};

/// R10 preferred numbers: the nominal mantissas of the ten bands in a decade.
const R10: [f64; 10] = [1.0, 1.25, 1.6, 2.0, 2.5, 3.15, 4.0, 5.0, 6.3, 8.0];

/// One one-third-octave band.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Band {
    /// IEC 61260 band number relative to 1 kHz.
    pub index: i32,
    /// Nominal centre frequency (the label in tables), Hz.
    pub nominal: f64,
    /// Exact base-10 centre frequency, Hz.
    pub centre: f64,
    pub lower: f64,
    pub upper: f64,
}

impl Band {
    pub fn from_index(index: i32) -> Band {
        let centre = 1000.0 * 10f64.powf(index as f64 / 10.0);
        let decade = index.div_euclid(10);
        let nominal = R10[index.rem_euclid(10) as usize] * 10f64.powi(decade + 3);
        let half = 10f64.powf(1.0 / 20.0);
        Band { index, nominal, centre, lower: centre / half, upper: centre * half }
    }

    /// The band whose nominal label is `nominal` (e.g. 0.5, 0.63, 80), if it is one.
    pub fn from_nominal(nominal: f64) -> Option<Band> {
        if !(nominal.is_finite() && nominal > 0.0) {
            return None;
        }
        let band = Band::from_index((10.0 * (nominal / 1000.0).log10()).round() as i32);
        ((band.nominal - nominal).abs() <= 1e-9 * nominal).then_some(band)
    }
}

/// The bands from nominal `f_min` to nominal `f_max` inclusive (the thesis: 0.5 to 80 Hz).
pub fn third_octave_bands(f_min: f64, f_max: f64) -> Result<Vec<Band>> {
    let lo = Band::from_nominal(f_min).ok_or_else(|| invalid("f_min", f_min, "a nominal one-third-octave centre (e.g. 0.5, 0.63, 0.8, 1 Hz)"))?;
    let hi = Band::from_nominal(f_max).ok_or_else(|| invalid("f_max", f_max, "a nominal one-third-octave centre (e.g. 63, 80, 100 Hz)"))?;
    if hi.index < lo.index {
        return Err(invalid("f_max", f_max, format!(">= f_min = {f_min} Hz")));
    }
    Ok((lo.index..=hi.index).map(Band::from_index).collect())
}

/// Band rms values `a(f_i)` of one signal (Eq 5.2).
#[derive(Debug, Clone, PartialEq)]
pub struct BandSpectrum {
    pub bands: Vec<Band>,
    pub rms: Vec<f64>,
}

impl BandSpectrum {
    /// Eq 5.2: `a(f_i) = sqrt(integral over [f_l, f_u] of S(f) df)` for each band.
    pub fn from_psd(psd: &Psd, bands: &[Band]) -> Result<BandSpectrum> {
        let rms = bands.iter().map(|b| psd.mean_square_between(b.lower, b.upper).map(f64::sqrt)).collect::<Result<Vec<_>>>()?;
        Ok(BandSpectrum { bands: bands.to_vec(), rms })
    }

    /// Root of the sum of the band mean squares (Eq 5.4 without weighting).
    pub fn overall(&self) -> f64 {
        self.rms.iter().map(|a| a * a).sum::<f64>().sqrt()
    }
}
