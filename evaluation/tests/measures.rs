//! Running rms, MTVV, VDV, crest factor, total value and A(8) on analytic signals.

use evaluation::exposure::T8;
use evaluation::{
    Exposure, RunningRms, Verdict, a8, a8_multi, crest_factor, eu_verdict_a8, eu_verdict_vdv, mtvv, rms, running_rms, vdv, vdv_exposure,
    vibration_total_value,
};
use std::f64::consts::PI;

const FS: f64 = 1000.0;

fn sine(a: f64, f: f64, seconds: f64) -> Vec<f64> {
    (0..(seconds * FS) as usize).map(|i| a * (2.0 * PI * f * i as f64 / FS).sin()).collect()
}

#[test]
fn sine_rms_crest_and_vdv() {
    let (a, t) = (1.3, 10.0);
    let x = sine(a, 2.0, t);
    assert!((rms(&x).unwrap() - a / 2f64.sqrt()).abs() < 1e-12);
    // 500 samples per cycle: the peak is sampled exactly.
    assert!((crest_factor(&x).unwrap() - 2f64.sqrt()).abs() < 1e-12);
    // integral of sin^4 over whole cycles is 3T/8.
    assert!((vdv(&x, FS).unwrap() - a * (3.0 * t / 8.0).powf(0.25)).abs() < 1e-12);
}

/// Linear 1 s running rms of a sine with an integer number of cycles per second is constant
/// A/sqrt 2 once the window is full; exponential averaging ripples at 2f with the closed-form
/// maximum A/sqrt2 sqrt(1 + 1/sqrt(1 + (4 pi f tau)^2)).
#[test]
fn running_rms_and_mtvv_of_a_sine() {
    let a = 1.0;
    let x = sine(a, 3.0, 30.0);
    let lin = running_rms(&x, FS, RunningRms::standard()).unwrap();
    for v in &lin[1000..] {
        assert!((v - a / 2f64.sqrt()).abs() < 1e-9);
    }
    assert!((mtvv(&x, FS, RunningRms::standard()).unwrap() - a / 2f64.sqrt()).abs() < 1e-9);
    for f in [0.5, 1.0, 3.0] {
        let x = sine(a, f, 30.0);
        let m = mtvv(&x, FS, RunningRms::Exponential { tau: 1.0 }).unwrap();
        let expect = a / 2f64.sqrt() * (1.0 + 1.0 / (1.0 + (4.0 * PI * f).powi(2)).sqrt()).sqrt();
        assert!((m / expect - 1.0).abs() < 2e-3, "f = {f}: MTVV {m} vs {expect}");
    }
}

/// Sine for 10 s, 2 s of rest, a half-sine shock of 20 m/s^2 and 0.1 s inside the rest:
/// VDV^4 = A^4 3*10/8 + P^4 3 d/8; the MTVV window holds the shock alone: P sqrt(d/2 / tau);
/// crest = P / overall rms.
#[test]
fn sine_plus_shock() {
    let (a, p, d) = (1.0, 20.0, 0.1);
    let mut x = sine(a, 2.0, 10.0);
    x.extend(std::iter::repeat_n(0.0, 2000));
    let t0 = 11_000;
    for k in 0..=100 {
        x[t0 + k] = p * (PI * k as f64 / 100.0).sin();
    }
    let vdv_expect = (a.powi(4) * 3.0 * 10.0 / 8.0 + p.powi(4) * 3.0 * d / 8.0).powf(0.25);
    assert!((vdv(&x, FS).unwrap() / vdv_expect - 1.0).abs() < 1e-9);
    let mtvv_expect = p * (d / 2.0f64).sqrt();
    assert!((mtvv(&x, FS, RunningRms::standard()).unwrap() / mtvv_expect - 1.0).abs() < 1e-9);
    let rms_expect = ((a * a / 2.0 * 10.0 + p * p * d / 2.0) / 12.0).sqrt();
    assert!((crest_factor(&x).unwrap() / (p / rms_expect) - 1.0).abs() < 1e-9);
    // The shock pushes the crest factor past the basic method's limit of 9 and MTVV / a_w past 1.5.
    assert!(crest_factor(&x).unwrap() > evaluation::data::iso2631().evaluation.crest_factor_basic_limit);
    let check = evaluation::basic_method_check(rms_expect, mtvv_expect, vdv_expect, p / rms_expect, 12.0).unwrap();
    assert!(!check.adequate);
    assert!((check.mtvv_ratio - mtvv_expect / rms_expect).abs() < 1e-12 && check.mtvv_ratio > 1.5);
    // A pure sine: MTVV/a_w = 1, VDV/(a_w T^1/4) = (3/8)^(1/4) sqrt 2 = 1.107: adequate.
    let s = sine(1.0, 2.0, 10.0);
    let a = rms(&s).unwrap();
    let c = evaluation::basic_method_check(a, mtvv(&s, FS, RunningRms::standard()).unwrap(), vdv(&s, FS).unwrap(), crest_factor(&s).unwrap(), 10.0).unwrap();
    assert!(c.adequate && (c.vdv_ratio - (3.0f64 / 8.0).powf(0.25) * 2f64.sqrt()).abs() < 1e-9);
}

#[test]
fn total_value_and_daily_exposure() {
    let k = evaluation::data::iso2631().evaluation.health_k;
    let av = vibration_total_value([0.3, 0.4, 1.0], [k.x, k.y, k.z]).unwrap();
    assert!((av - 1.49f64.sqrt()).abs() < 1e-12);
    // 2 h at 1 m/s^2: A(8) = sqrt(2/8) = 0.5, exactly the action value (reached = exceeded).
    let e = a8(1.0, 2.0 * 3600.0).unwrap();
    assert!((e - 0.5).abs() < 1e-12);
    assert_eq!(eu_verdict_a8(e).unwrap(), Verdict::ActionExceeded);
    assert_eq!(eu_verdict_a8(0.49).unwrap(), Verdict::BelowAction);
    assert_eq!(eu_verdict_a8(1.15).unwrap(), Verdict::ActionExceeded);
    assert_eq!(eu_verdict_a8(1.16).unwrap(), Verdict::LimitExceeded);
    // Largest of 1.4 a_x, 1.4 a_y, a_z over a full day.
    let day = a8_multi(&[Exposure { a_w: [0.5, 0.1, 0.6], t: T8 }]).unwrap();
    assert!((day - 0.7).abs() < 1e-12);
    // Two 4 h exposures on z: sqrt((1^2 4 + 0.5^2 4)/8).
    let two = a8_multi(&[Exposure { a_w: [0.0, 0.0, 1.0], t: 4.0 * 3600.0 }, Exposure { a_w: [0.0, 0.0, 0.5], t: 4.0 * 3600.0 }]).unwrap();
    assert!((two - 0.625f64.sqrt()).abs() < 1e-12);
    // VDV scales with the fourth root of time: 16 x the time doubles it.
    assert!((vdv_exposure(5.0, 1800.0, 16.0 * 1800.0).unwrap() - 10.0).abs() < 1e-12);
    assert_eq!(eu_verdict_vdv(10.0).unwrap(), Verdict::ActionExceeded);
    // Daily VDV: largest of 1.4 VDV_x, 1.4 VDV_y, VDV_z, each scaled to the exposure time.
    let d = evaluation::exposure::daily_vdv([5.0, 1.0, 6.0], 1800.0, 16.0 * 1800.0).unwrap();
    assert!((d - 14.0).abs() < 1e-12);
    assert_eq!(eu_verdict_vdv(21.5).unwrap(), Verdict::LimitExceeded);
}

/// The thesis's Table 5-1 floor value for class C at 10 km/h (a_w = 3.24 m/s^2 vertical):
/// 8 h of it exceeds the limit; the limit 1.15 m/s^2 is reached after 8 h (1.15/3.24)^2 = 1.008 h.
#[test]
fn thesis_floor_level_against_the_directive() {
    let aw = 3.24;
    assert_eq!(eu_verdict_a8(a8(aw, T8).unwrap()).unwrap(), Verdict::LimitExceeded);
    let t_limit = T8 * (1.15f64 / aw).powi(2);
    assert!((a8(aw, t_limit).unwrap() - 1.15).abs() < 1e-12);
    assert!((t_limit / 3600.0 - 1.008).abs() < 1e-3);
}

#[test]
fn bad_inputs_are_named() {
    assert!(a8(-1.0, 10.0).unwrap_err().to_string().contains("a_w"));
    assert!(a8(1.0, f64::NAN).unwrap_err().to_string().contains("t ="));
    assert!(a8_multi(&[]).unwrap_err().to_string().contains("exposures"));
    assert!(vdv(&[1.0], 0.0).unwrap_err().to_string().contains("fs"));
    assert!(rms(&[]).unwrap_err().to_string().contains("at least 1"));
    assert!(crest_factor(&[0.0; 4]).is_err());
    assert!(running_rms(&[1.0], FS, RunningRms::Linear { tau: 0.0 }).unwrap_err().to_string().contains("tau"));
    assert!(vibration_total_value([1.0, f64::INFINITY, 0.0], [1.4, 1.4, 1.0]).unwrap_err().to_string().contains("a_y"));
}
