//! One call for the usual evaluation of one axis, as the thesis reports it (Tables 4-4, 5-1):
//! unweighted overall rms from the PSD (Eq 5.1), one-third-octave band rms (Eq 5.2) and the
//! weighted overall rms from band factors (Eqs 5.3-5.4); at fs >= 1 kHz also the time-domain
//! weighted signal's rms, MTVV, VDV and crest factor (ISO 2631-1 clause 6).

use crate::bands::{BandSpectrum, third_octave_bands};
use crate::metrics::{BasicMethodCheck, RunningRms, basic_method_check, crest_factor, mtvv, rms, vdv};
use crate::psd::{Psd, nperseg_for_resolution, rms_between, welch_psd};
use crate::weighting::{FactorSource, Weighting};
use crate::{Result, invalid};

/// Lowest sampling rate for the time-domain measures: the digital weightings are within 1.5 %
/// of the analog definition up to 80 Hz from here on.
pub const MIN_FS_TIME_DOMAIN: f64 = 1000.0;

#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Config {
    /// Nominal centre of the lowest and highest band, and the limits of Eq 5.1 (Hz).
    pub f_lo: f64,
    pub f_hi: f64,
    /// Welch resolution (Hz) and overlap; the thesis's analyser: 0.125 Hz, 0.75.
    pub resolution: f64,
    pub overlap: f64,
    pub factors: FactorSource,
}

impl Config {
    /// Table 5-1: 0.5..80 Hz, 0.125 Hz, 75 % overlap, the standard's band factors.
    pub fn thesis() -> Config {
        Config { f_lo: 0.5, f_hi: 80.0, resolution: 0.125, overlap: 0.75, factors: FactorSource::Table }
    }

    /// Tables 4-4/4-5: the same over 0.5..20 Hz.
    pub fn thesis_transit() -> Config {
        Config { f_hi: 20.0, ..Config::thesis() }
    }
}

/// Time-domain measures of the weighted signal.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TimeDomain {
    pub a_w: f64,
    pub mtvv: f64,
    pub vdv: f64,
    pub crest: f64,
    /// ISO 2631-1 clause 6.3.3 over the whole record.
    pub check: BasicMethodCheck,
}

#[derive(Debug, Clone, PartialEq)]
pub struct AxisEvaluation {
    pub weighting: Weighting,
    pub psd: Psd,
    pub bands: BandSpectrum,
    /// Eq 5.1 between f_lo and f_hi.
    pub a: f64,
    /// Eqs 5.2-5.4.
    pub a_w: f64,
    /// `None` below [`MIN_FS_TIME_DOMAIN`].
    pub time_domain: Option<TimeDomain>,
}

/// Evaluates one acceleration signal (m/s^2 or rad/s^2) sampled at `fs`.
pub fn evaluate_axis(x: &[f64], fs: f64, weighting: Weighting, config: &Config) -> Result<AxisEvaluation> {
    if !(config.overlap.is_finite() && (0.0..1.0).contains(&config.overlap)) {
        return Err(invalid("overlap", config.overlap, "a fraction in [0, 1)"));
    }
    let nperseg = nperseg_for_resolution(fs, config.resolution)?;
    let psd = welch_psd(x, fs, nperseg, config.overlap)?;
    let bands = BandSpectrum::from_psd(&psd, &third_octave_bands(config.f_lo, config.f_hi)?)?;
    let a = rms_between(&psd, config.f_lo, config.f_hi)?;
    let a_w = weighting.weighted_rms(&bands, config.factors)?;
    let time_domain = if fs >= MIN_FS_TIME_DOMAIN {
        let y = weighting.filter(x, fs)?;
        let (a_w, mtvv, vdv, crest) = (rms(&y)?, mtvv(&y, fs, RunningRms::standard())?, vdv(&y, fs)?, crest_factor(&y)?);
        let check = basic_method_check(a_w, mtvv, vdv, crest, x.len() as f64 / fs)?;
        Some(TimeDomain { a_w, mtvv, vdv, crest, check })
    } else {
        None
    };
    Ok(AxisEvaluation { weighting, psd, bands, a, a_w, time_domain })
}
