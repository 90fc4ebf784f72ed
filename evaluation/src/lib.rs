//! Whole-body vibration evaluation of sampled signals, as the thesis (section 5.2.1) and
//! ISO 2631-1:1997 define it.
//!
//! Every function works on plain `&[f64]` samples at a sampling rate `fs` (Hz) and returns a
//! [`Error`] naming the offending argument instead of panicking.
//!
//! - [`psd`]: Welch PSD (Hann window, 75 % overlap, like the thesis's FFT analyser) and
//!   integration of a PSD over a frequency range (Eq 5.1).
//! - [`bands`]: IEC 61260 base-10 one-third-octave bands and their rms from a PSD (Eq 5.2).
//! - [`weighting`]: ISO 2631-1 Wk, Wd, We, Wc: analog definition, band factors (Eqs 5.3-5.4)
//!   and digital time-domain filters.
//! - [`metrics`]: rms, running rms and MTVV, VDV, crest factor, vibration total value.
//! - [`exposure`]: A(8), VDV exposure and the EU 2002/44/EC verdict.
//! - [`report`]: all of the above for one axis in one call ([`report::evaluate_axis`]).
//! - [`data`]: the standard's numbers, loaded from `data/iso2631.toml`.

pub mod bands;
pub mod data;
pub mod exposure;
pub mod metrics;
pub mod psd;
pub mod report;
pub mod weighting;

pub use bands::{Band, BandSpectrum, third_octave_bands};
pub use exposure::{Exposure, Verdict, a8, a8_multi, daily_vdv, eu_verdict_a8, eu_verdict_vdv, hours_to_a8, hours_to_vdv, vdv_exposure, vdv_total};
pub use metrics::{BasicMethodCheck, RunningRms, basic_method_check, crest_factor, mtvv, peak, rms, running_rms, vdv, vibration_total_value};
pub use psd::{Psd, rms_between, welch_psd, welch_transfer};
pub use weighting::{DigitalWeighting, FactorSource, Weighting};

/// Why an evaluation could not be done. The message names the argument and the allowed range.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum Error {
    #[error("invalid argument {name} = {value}: {allowed}")]
    InvalidArgument { name: &'static str, value: String, allowed: String },
    #[error("signal {name} has {len} samples, needs at least {needed}")]
    TooShort { name: &'static str, len: usize, needed: usize },
    #[error("signal {name} holds a non-finite sample at index {index}")]
    NonFinite { name: &'static str, index: usize },
    #[error("data file: {0}")]
    Data(String),
}

pub type Result<T> = std::result::Result<T, Error>;

pub(crate) fn invalid(name: &'static str, value: impl std::fmt::Display, allowed: impl Into<String>) -> Error {
    Error::InvalidArgument { name, value: value.to_string(), allowed: allowed.into() }
}

/// `fs` must be a finite positive sampling rate.
pub(crate) fn check_fs(fs: f64) -> Result<()> {
    if fs.is_finite() && fs > 0.0 { Ok(()) } else { Err(invalid("fs", fs, "a finite sampling rate > 0 Hz")) }
}

/// Every sample finite and at least `needed` of them.
pub(crate) fn check_signal(name: &'static str, x: &[f64], needed: usize) -> Result<()> {
    if x.len() < needed {
        return Err(Error::TooShort { name, len: x.len(), needed });
    }
    match x.iter().position(|v| !v.is_finite()) {
        Some(index) => Err(Error::NonFinite { name, index }),
        None => Ok(()),
    }
}
