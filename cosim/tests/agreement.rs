//! Time domain against frequency domain: the seat FMU driven through the harness by a random
//! profile of the identified test track (section 4.2.2) gives the operator acceleration rms that
//! the closed-form transmissibility and the profile PSD give, within 3% over 0.5-20 Hz (the band
//! of Tables 4-4/4-5).
//!
//! Statistics: the profile is a harmonic superposition with deterministic amplitudes and random
//! phases, so a full period of the realisation has the target's variance; a record of T = 295 s
//! (about 1/9 of the 2048 m period) differs by the cross terms of harmonics closer than 1/T.
//! Measured for single seeds 1, 2, 3, 11 the rms deviates by -2.4%, -0.1%, +1.9%, -0.0%: too close to
//! 3% for one seed, so the test averages the mean squares of four seeds (scatter / 2). The
//! coupling error of the held floor velocity at 1e-3 s is below 0.5% at the 3 Hz cushion mode.

mod common;
use common::*;
use cosim::system::System;

#[test]
fn random_transit_rms_matches_the_frequency_domain() {
    let seat = project_fmu("Seat");
    let md = cosim::fmu::Fmu::load(&seat).unwrap().description;
    let start = |n: &str| md.variable(n).and_then(|v| v.start.clone()).unwrap().parse::<f64>().unwrap();
    let (m, k, c) = (start("m_h"), start("k_h"), start("c_h"));
    let v = 10.0 / 3.6;
    let seeds = [1, 2, 3, 4];
    let mut mean_square = 0.0;
    for seed in seeds {
        let text = format!(
            r#"
[experiment]
stop = 300.0
step = 1e-3
[signals.terrain]
kind = "terrain"
profile = "track"
seed = {seed}
speed_kmh = 10.0
[instances.seat]
fmu = "{}"
parameters = {{ configuration = 0 }}
[[connections]]
from = "terrain.front.z"
to = "seat.floor.z"
[[connections]]
from = "terrain.front.v"
to = "seat.floor.v"
[output]
record = ["seat.operator.a"]
statistics_from = 5.0
[[output.evaluate]]
variable = "seat.operator.a"
weighting = "Wk"
range = "transit"
"#,
            seat.display()
        );
        let path = scratch().join(format!("agreement-{seed}.toml"));
        std::fs::write(&path, text).unwrap();
        let out = cosim::run::run(&System::load(&path).unwrap(), None, false, false).unwrap();
        mean_square += out.summary.evaluation["seat.operator.a"].a.powi(2) / seeds.len() as f64;
    }
    let time_domain = mean_square.sqrt();

    // Frequency domain: |T(f)|^2 (2 pi f)^4 S(f), S the track's temporal PSD at v (Eq 4.1).
    let spectrum = fmu_terrain::Spectrum::test_track();
    let integrand = |f: f64| {
        let w = 2.0 * std::f64::consts::PI * f;
        let t2 = (k * k + (c * w).powi(2)) / ((k - m * w * w).powi(2) + (c * w).powi(2));
        t2 * w.powi(4) * spectrum.temporal_density_hz(f, v)
    };
    // Simpson on a log grid (the integrand spans decades), u = ln f.
    let (a, b, n) = (0.5_f64.ln(), 20.0_f64.ln(), 20_000);
    let h = (b - a) / n as f64;
    let g = |i: usize| {
        let f = (a + i as f64 * h).exp();
        integrand(f) * f
    };
    let ms: f64 = (0..=n)
        .map(|i| {
            g(i) * if i == 0 || i == n {
                1.0
            } else if i % 2 == 1 {
                4.0
            } else {
                2.0
            }
        })
        .sum::<f64>()
        * h
        / 3.0;
    let frequency_domain = ms.sqrt();
    let rel = time_domain / frequency_domain - 1.0;
    assert!(rel.abs() < 0.03, "operator rms 0.5-20 Hz: co-simulation {time_domain:.4} vs frequency domain {frequency_domain:.4} m/s2 ({:+.2}%)", rel * 100.0);
}
