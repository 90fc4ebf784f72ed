//! ISO 2631-1 figures in the run summary, for an analytic acceleration: a 4 Hz sine of
//! amplitude 1 m/s^2 has a = 1/sqrt(2) (Eq 5.1) and a_w = 0.967 a (Wk factor at the 4 Hz band,
//! ISO 2631-1 Table 3 in reference/iso2631.toml).

use cosim::system::System;

const WK_4HZ: f64 = 0.967;

fn summary(extra: &str) -> cosim::Result<cosim::run::Outcome> {
    let text = format!(
        r#"
[experiment]
stop = 42.0
step = 1e-3
[signals.acc]
kind = "sine"
amplitude = 1.0
frequency = 4.0
unit = "m/s2"
[output]
record = ["acc.y"]
statistics_from = 2.0
{extra}
"#
    );
    let sys = System::parse(&text, std::path::Path::new("evaluate-test.toml"))?;
    cosim::run::run(&sys, None, false, false)
}

#[test]
fn sine_figures_and_the_eu_verdict() {
    let out = summary("[[output.evaluate]]\nvariable = \"acc.y\"\nweighting = \"Wk\"\nexposure_hours = 8.0\n").unwrap();
    let f = &out.summary.evaluation["acc.y"];
    let a = 1.0 / 2f64.sqrt();
    assert!((f.a / a - 1.0).abs() < 1e-3, "a = {}", f.a);
    assert!((f.a_w / (WK_4HZ * a) - 1.0).abs() < 2e-3, "a_w (bands) = {}", f.a_w);
    // The time-domain filter is the analog Wk at 4 Hz exactly: |H| within 1% of the table factor.
    let td = f.a_w_time_domain.unwrap();
    assert!((td / (WK_4HZ * a) - 1.0).abs() < 1e-2, "a_w (time domain) = {td}");
    // A sine has crest factor sqrt(2); the weighting filter's start transient (its 0.4 Hz
    // high-pass starts from rest at the first evaluated sample) adds a few percent to the peak.
    let crest = f.crest_factor.unwrap();
    assert!(crest >= 2f64.sqrt() * 0.999 && crest < 2f64.sqrt() * 1.05, "crest {crest}");
    // 8 h at a_w ~ 0.68 m/s^2 (z, k = 1): A(8) = a_w, above the 0.5 action value, below the 1.15 limit.
    assert!((f.a8.unwrap() / td - 1.0).abs() < 1e-12);
    assert_eq!(f.eu_verdict.as_deref(), Some("action value exceeded"));
}

#[test]
fn evaluation_entries_are_checked() {
    let e = summary("[[output.evaluate]]\nvariable = \"acc.y\"\nweighting = \"Wz\"\n").err().unwrap().to_string();
    assert!(e.contains("weighting = \"Wz\"") && e.contains("Wk, Wd, We, Wc"), "{e}");
    let e = summary("[[output.evaluate]]\nvariable = \"acc.dy\"\nweighting = \"Wk\"\n").err().unwrap().to_string();
    assert!(e.contains("not in output.record"), "{e}");
}
