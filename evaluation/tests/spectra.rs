//! Welch PSD, band rms and weighted rms against analytic signals.

use evaluation::psd::nperseg_for_resolution;
use evaluation::{BandSpectrum, FactorSource, Weighting, rms, rms_between, third_octave_bands, welch_psd};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use std::f64::consts::PI;

fn sine(a: f64, f: f64, fs: f64, n: usize) -> Vec<f64> {
    (0..n).map(|i| a * (2.0 * PI * f * i as f64 / fs).sin()).collect()
}

/// Unit-variance Gaussian white noise (Box-Muller on a seeded ChaCha stream).
fn white(n: usize, seed: u64) -> Vec<f64> {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            let u1: f64 = 1.0 - rng.random::<f64>();
            let u2: f64 = rng.random();
            (-2.0 * u1.ln()).sqrt() * (2.0 * PI * u2).cos()
        })
        .collect()
}

/// The thesis's analyser: 256 Hz, 0.125 Hz resolution, Hann, 75 % overlap. A sine on a bin
/// carries exactly A^2/2 (Parseval of the windowed segment, integer cycles).
#[test]
fn welch_of_a_sine_gives_its_power() {
    let fs = 256.0;
    let nperseg = nperseg_for_resolution(fs, 0.125).unwrap();
    assert_eq!(nperseg, 2048);
    let a = 1.7;
    let x = sine(a, 10.0, fs, 30 * 256);
    let psd = welch_psd(&x, fs, nperseg, 0.75).unwrap();
    assert_eq!(psd.df, 0.125);
    // 30 s, 8 s segments every 2 s: 12 segments.
    assert_eq!(psd.segments, 12);
    let power = psd.mean_square_between(9.0, 11.0).unwrap();
    assert!((power / (a * a / 2.0) - 1.0).abs() < 1e-10, "power {power}");
    let kmax = (0..psd.s.len()).max_by(|i, j| psd.s[*i].total_cmp(&psd.s[*j])).unwrap();
    assert_eq!(psd.frequency(kmax), 10.0);
    // Off-bin frequency: Hann leakage stays inside +-1 Hz to 1e-3.
    let x = sine(a, 10.0625, fs, 30 * 256);
    let psd = welch_psd(&x, fs, nperseg, 0.75).unwrap();
    let p = psd.mean_square_between(9.0625, 11.0625).unwrap();
    assert!((p / (a * a / 2.0) - 1.0).abs() < 1e-3, "off-bin power {p}");
}

/// White noise of variance 1: the one-sided level is 2/fs and the integral the variance.
/// 600 s at 256 Hz gives ~1200 averaged segments: the mean level over ~1000 bins is known to
/// well under 1 %; 2 % is the tolerance.
#[test]
fn welch_of_white_noise_satisfies_parseval() {
    let fs = 256.0;
    let x = white(600 * 256, 7);
    let var = rms(&x).unwrap().powi(2);
    let psd = welch_psd(&x, fs, 512, 0.75).unwrap();
    let total = psd.mean_square_between(0.0, fs / 2.0).unwrap();
    assert!((total / var - 1.0).abs() < 0.02, "integral {total} vs variance {var}");
    let inner = &psd.s[1..psd.s.len() - 1];
    let level = inner.iter().sum::<f64>() / inner.len() as f64;
    assert!((level / (2.0 / fs) - 1.0).abs() < 0.02, "level {level}");
}

#[test]
fn band_rms_puts_a_sine_in_its_band_and_adds_up() {
    let fs = 256.0;
    let x: Vec<f64> = sine(1.0, 4.0, fs, 64 * 256).iter().zip(sine(0.5, 31.5, fs, 64 * 256)).map(|(a, b)| a + b).collect();
    let psd = welch_psd(&x, fs, 2048, 0.75).unwrap();
    let bands = third_octave_bands(0.5, 80.0).unwrap();
    let spec = BandSpectrum::from_psd(&psd, &bands).unwrap();
    for (b, a) in spec.bands.iter().zip(&spec.rms) {
        let expect = match b.nominal {
            4.0 => 1.0 / 2f64.sqrt(),
            31.5 => 0.5 / 2f64.sqrt(),
            _ => 0.0,
        };
        assert!((a - expect).abs() < 1e-6, "band {} rms {a} expected {expect}", b.nominal);
    }
    // Bands tile the range: their mean squares add up to the integral over it (Eq 5.1 vs 5.4).
    let whole = rms_between(&psd, bands[0].lower, bands.last().unwrap().upper).unwrap();
    assert!((spec.overall() - whole).abs() < 1e-12);
}

/// Eqs 5.3-5.4 against the time-domain filter (two independent paths): a 4 Hz sine of rms 1
/// weighted by the Wk table factor 0.967 and by filtering at 2 kHz agree within the table's
/// rounding plus the filter's accuracy (0.5 % + 0.4 %).
#[test]
fn band_weighting_agrees_with_time_domain_filtering() {
    let fs = 2000.0;
    for (w, f) in [(Weighting::Wk, 4.0), (Weighting::Wd, 1.0), (Weighting::We, 2.0), (Weighting::Wk, 16.0)] {
        let x = sine(2f64.sqrt(), f, fs, 60 * 2000);
        let y = w.filter(&x, fs).unwrap();
        let steady = rms(&y[40 * 2000..]).unwrap();
        // 1/32 Hz resolution: the Hann main lobe (+-1 bin) lies inside the band for f >= 1 Hz.
        let psd = welch_psd(&x, fs, 64_000, 0.75).unwrap();
        let spec = BandSpectrum::from_psd(&psd, &third_octave_bands(0.5, 80.0).unwrap()).unwrap();
        let aw = w.weighted_rms(&spec, FactorSource::Table).unwrap();
        assert!((aw / steady - 1.0).abs() < 9e-3, "{} at {f} Hz: bands {aw} vs filter {steady}", w.name());
        assert!((aw - w.table_factor(f).unwrap()).abs() < 1e-6, "{aw} vs {:?}", w.table_factor(f));
    }
}

/// Broadband check of the same: white noise through Wk, band path (analog at exact centres)
/// against the time-domain filter. The band method treats W as constant over a band; for a
/// flat spectrum that differs from the true weighted power by less than 2 %.
#[test]
fn weighted_noise_band_and_filter_paths_agree() {
    let fs = 1000.0;
    let x = white(300 * 1000, 11);
    let y = Weighting::Wk.filter(&x, fs).unwrap();
    let psd_y = welch_psd(&y[10_000..], fs, 8000, 0.75).unwrap();
    let direct = rms_between(&psd_y, 0.4467, 89.13).unwrap();
    let psd = welch_psd(&x[10_000..], fs, 8000, 0.75).unwrap();
    let spec = BandSpectrum::from_psd(&psd, &third_octave_bands(0.5, 80.0).unwrap()).unwrap();
    let bands = Weighting::Wk.weighted_rms(&spec, FactorSource::AnalogAtCentre).unwrap();
    assert!((bands / direct - 1.0).abs() < 0.02, "band path {bands} vs filter path {direct}");
}

#[test]
fn bad_arguments_are_named() {
    let x = vec![0.0; 100];
    assert!(welch_psd(&x, 0.0, 16, 0.75).unwrap_err().to_string().contains("fs"));
    assert!(welch_psd(&x, 100.0, 200, 0.75).unwrap_err().to_string().contains("at least 200"));
    assert!(welch_psd(&x, 100.0, 16, 1.0).unwrap_err().to_string().contains("overlap"));
    let mut y = x.clone();
    y[5] = f64::NAN;
    assert!(welch_psd(&y, 100.0, 16, 0.75).unwrap_err().to_string().contains("index 5"));
    let psd = welch_psd(&x, 100.0, 16, 0.75).unwrap();
    assert!(psd.mean_square_between(1.0, 80.0).unwrap_err().to_string().contains("f_hi"));
    assert!(Weighting::Wc.band_factor(&evaluation::Band::from_nominal(1.0).unwrap(), FactorSource::Table).is_err());
}

/// The one-call report on a two-tone signal: Eq 5.1 gives the total power in 0.5..80 Hz, the
/// band path the table-weighted sum, and the time-domain path agrees with it within the
/// filter's 1.5 % and the table's rounding.
#[test]
fn evaluate_axis_on_two_tones() {
    use evaluation::report::{Config, evaluate_axis};
    let fs = 1024.0;
    let n = 64 * 1024;
    let x: Vec<f64> = sine(1.0, 2.0, fs, n).iter().zip(sine(0.5, 16.0, fs, n)).map(|(a, b)| a + b).collect();
    let r = evaluate_axis(&x, fs, Weighting::Wk, &Config::thesis()).unwrap();
    assert!((r.a - (0.5f64 + 0.125).sqrt()).abs() < 1e-9, "a = {}", r.a);
    let expect = ((0.531f64 / 2f64.sqrt()).powi(2) + (0.768f64 * 0.5 / 2f64.sqrt()).powi(2)).sqrt();
    assert!((r.a_w - expect).abs() < 1e-6, "a_w = {} vs {expect}", r.a_w);
    let td = r.time_domain.unwrap();
    // The 0.4 Hz high-pass start transient makes the whole-record rms slightly larger.
    assert!((td.a_w / r.a_w - 1.0).abs() < 0.02, "time-domain {} vs bands {}", td.a_w, r.a_w);
    assert!(evaluate_axis(&x[..1000], fs, Weighting::Wk, &Config::thesis()).is_err());
    assert!(evaluate_axis(&x, 256.0, Weighting::Wk, &Config::thesis()).unwrap().time_domain.is_none());
}

/// One period of a sum of harmonics: each harmonic's power A^2/2 sits in its own bin, exactly,
/// and two harmonics one bin apart are told apart (a Hann-windowed Welch estimate smears them).
#[test]
fn periodogram_of_one_period_gives_each_harmonic_its_power() {
    let (fs, n) = (100.0, 3600);
    let df = fs / n as f64;
    let x: Vec<f64> = (0..n).map(|i| 0.3 + sine(1.5, 40.0 * df, fs, n)[i] + sine(0.5, 41.0 * df, fs, n)[i]).collect();
    let psd = evaluation::psd::periodogram(&x, fs).unwrap();
    assert_eq!(psd.df, df);
    let bin = |k: f64| psd.mean_square_between((k - 0.5) * df, (k + 0.5) * df).unwrap();
    assert!((bin(40.0) / (1.5 * 1.5 / 2.0) - 1.0).abs() < 1e-12, "{}", bin(40.0));
    assert!((bin(41.0) / (0.5 * 0.5 / 2.0) - 1.0).abs() < 1e-12, "{}", bin(41.0));
    // The mean is removed; nothing else carries power.
    let total = psd.mean_square_between(0.0, fs / 2.0).unwrap();
    assert!((total - (1.5f64.powi(2) + 0.5f64.powi(2)) / 2.0).abs() < 1e-12, "{total}");
}
