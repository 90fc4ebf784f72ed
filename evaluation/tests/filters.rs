//! The digital weighting filters against the analog definition.

use evaluation::{Weighting, rms};
use std::f64::consts::PI;

const ALL: [Weighting; 4] = [Weighting::Wk, Weighting::Wd, Weighting::We, Weighting::Wc];

fn worst_error(w: Weighting, fs: f64) -> f64 {
    let d = w.digital(fs).unwrap();
    let mut worst: f64 = 0.0;
    let mut f: f64 = 0.1;
    while f <= 80.0 {
        worst = worst.max((d.response(f).norm() / w.magnitude(f) - 1.0).abs());
        f *= 1.01;
    }
    worst.max((d.response(80.0).norm() / w.magnitude(80.0) - 1.0).abs())
}

#[test]
fn digital_matches_analog_at_1khz_within_1_5_percent() {
    for w in ALL {
        let e = worst_error(w, 1000.0);
        assert!(e < 0.015, "{}: {e}", w.name());
    }
}

#[test]
fn digital_matches_analog_at_2khz_within_0_4_percent() {
    for w in ALL {
        let e = worst_error(w, 2000.0);
        assert!(e < 0.004, "{}: {e}", w.name());
    }
}

/// Each stage is pre-warped at its corner, so the digital response is exact there.
#[test]
fn digital_is_exact_at_the_high_pass_corner_region() {
    for w in ALL {
        let d = w.digital(1000.0).unwrap();
        let e = (d.response(0.4).norm() / w.magnitude(0.4) - 1.0).abs();
        assert!(e < 1e-4, "{} at 0.4 Hz: {e}", w.name());
    }
}

/// Time stepping against the transfer function: the steady-state gain for a sine equals
/// |H_d(f)| (independent: recursion vs evaluation of the z-domain formula).
#[test]
fn time_domain_gain_equals_frequency_response() {
    let fs = 1000.0;
    for w in ALL {
        let d = w.digital(fs).unwrap();
        for f in [0.5, 2.0, 8.0, 31.5, 80.0] {
            let n = 60_000;
            let x: Vec<f64> = (0..n).map(|i| (2.0 * PI * f * i as f64 / fs).sin()).collect();
            let y = d.filter(&x).unwrap();
            // The last 20 s hold an integer number of cycles of every test frequency.
            let gain = rms(&y[40_000..]).unwrap() * 2f64.sqrt();
            let expect = d.response(f).norm();
            assert!((gain / expect - 1.0).abs() < 1e-4, "{} at {f} Hz: {gain} vs {expect}", w.name());
        }
    }
}

#[test]
fn too_low_sampling_rate_is_refused() {
    let e = Weighting::Wk.digital(150.0).unwrap_err().to_string();
    assert!(e.contains("fs") && e.contains("200"), "{e}");
    assert!(Weighting::Wk.digital(f64::NAN).is_err());
}

/// Digital filters at 1 kHz against ISO 2631-1 Tables 3/4 at the nominal centres 0.5..80 Hz:
/// within the table's rounding (0.5 %) plus the filter's 1.5 %.
#[test]
fn digital_matches_band_tables_at_1khz() {
    let t = &evaluation::data::iso2631().bands;
    for w in [Weighting::Wk, Weighting::Wd, Weighting::We] {
        let d = w.digital(1000.0).unwrap();
        for f in &t.f_nominal {
            let table = w.table_factor(*f).unwrap();
            let e = (d.response(*f).norm() / table - 1.0).abs();
            assert!(e < 0.02, "{} at {f} Hz: digital {} vs table {table}", w.name(), d.response(*f).norm());
        }
    }
}
