//! Spectra, random realisations and their PSD, against closed forms and the evaluation crate.

use evaluation::welch_psd;
use fmu_terrain::data::{TerrainData, terrain_data};
use fmu_terrain::{Band, RandomProfile, Spectrum, Surface, Terrain};
use std::f64::consts::PI;
use std::sync::Arc;

#[test]
fn classes_equal_shared_reference() {
    let path = concat!(env!("CARGO_MANIFEST_DIR"), "/../reference/iso2631.toml");
    let text = std::fs::read_to_string(path).unwrap_or_else(|e| panic!("the reference transcription {path} must be readable: {e}"));
    let v: toml::Value = toml::from_str(&text).unwrap();
    let iso = &v["iso8608"];
    let classes: Vec<String> = iso["classes"].as_array().unwrap().iter().map(|c| c.as_str().unwrap().to_string()).collect();
    let gd: Vec<f64> = iso["Gd_n0_geometric_mean"].as_array().unwrap().iter().map(|c| c.as_float().unwrap()).collect();
    let ours = &terrain_data().iso8608;
    assert_eq!(classes, ours.classes);
    assert_eq!(gd, ours.gd_n0);
    assert!(TerrainData::parse(fmu_terrain::data::TERRAIN_TOML).is_ok());
}

/// The class (0 = A .. 7 = H) whose geometric-mean line is nearest (in log) to S at n.
fn class_at(s: &Spectrum, n: f64) -> i32 {
    let a = Spectrum::iso8608(0).unwrap().density(n);
    ((s.density(n) / a).ln() / 4f64.ln()).round() as i32
}

/// Section 4.2.2 on Figure 4-2: "medium- and high-frequency components correspond to good to
/// very good (C to A) roads, while the lower frequency components correspond to rougher roads
/// (D to E)". With S_g(Omega_o) read per cycle/m the identified track is D at n0, D..E below,
/// C..A above; the per-rad/m reading (2 pi times more per cycle/m) is E..G low, C..D high.
#[test]
fn track_matches_thesis_class_comparison() {
    let t = Spectrum::test_track();
    assert_eq!(class_at(&t, t.n0), 3, "class D at the transition");
    for n in [0.03, 0.05, 0.1] {
        assert!((3..=4).contains(&class_at(&t, n)), "low n = {n}: class {}", class_at(&t, n));
    }
    // (Above about 1.5 cycle/m the N2 = 4 slope drops below class A.)
    for n in [0.3, 0.5, 1.0] {
        assert!((0..=2).contains(&class_at(&t, n)), "n = {n}: class {}", class_at(&t, n));
    }
    assert_eq!(class_at(&t, 0.3), 2);
    assert_eq!(class_at(&t, 1.0), 0);
    let per_rad = t.scaled(2.0 * PI).unwrap();
    assert_eq!(class_at(&per_rad, 0.05), 5, "the other reading gives class F at 0.05 cycle/m");
}

#[test]
fn spectrum_forms_and_conversions() {
    let c = Spectrum::iso8608_letter("C").unwrap();
    assert_eq!(c.density(0.1), 256e-6);
    assert!((c.density(1.0) - 256e-6 / 100.0).abs() < 1e-18);
    // Omega = 1 rad/m: Gd(Omega0) = 2 pi n0^2 Gd(n0) (shared reference note).
    assert!((c.angular_density(1.0) - 2.0 * PI * 0.01 * 256e-6).abs() < 1e-15);
    // The thesis's two-slope classes (Eq 1.9): C at 64e-6 m^3 at 1/(2 pi) cycle/m, slope 1.5
    // above (x 2^-1.5 per octave), 2.0 below, x4 per class.
    let c2 = Spectrum::two_slope_class("C").unwrap();
    assert_eq!(c2.density(1.0 / (2.0 * PI)), 64e-6);
    assert!((c2.density(2.0 / (2.0 * PI)) - 64e-6 * 2f64.powf(-1.5)).abs() < 1e-18);
    assert!((c2.density(0.5 / (2.0 * PI)) - 64e-6 * 4.0).abs() < 1e-18);
    assert_eq!(Spectrum::two_slope_class("d").unwrap().s0, 4.0 * c2.s0);
    assert!(Spectrum::two_slope_class("Z").unwrap_err().to_string().contains("A..H"));
    let t = Spectrum::test_track();
    assert_eq!(t.density(t.n0), 4e-4);
    assert!((t.density(2.0 * t.n0) - 4e-4 / 16.0).abs() < 1e-18);
    assert!((t.density(0.5 * t.n0) - 4e-4 * 8.0).abs() < 1e-15);
    // Eq 4.3 per rad/s is the per-Hz density over 2 pi.
    let v = 10.0 / 3.6;
    for f in [0.5, 2.0, 20.0] {
        assert!((t.temporal_density_rad(2.0 * PI * f, v) * 2.0 * PI / t.temporal_density_hz(f, v) - 1.0).abs() < 1e-12);
    }
    // Closed-form variance against a fine numerical integral across the slope change.
    let (a, b): (f64, f64) = (0.05, 10.0);
    let m = 200_000;
    let num: f64 = (0..m)
        .map(|i| {
            let n = a * (b / a).powf((i as f64 + 0.5) / m as f64);
            t.density(n) * n * (b / a).ln() / m as f64
        })
        .sum();
    assert!((t.variance(a, b) / num - 1.0).abs() < 1e-6);
    assert!(Spectrum::iso8608(8).unwrap_err().to_string().contains("class"));
    assert!(Spectrum::two_slope(0.1, -1.0, 2.0, 2.0).unwrap_err().to_string().contains("s0"));
}

fn small_band() -> Band {
    Band { n_min: 0.1, n_max: 4.0, length: 64.0 }
}

/// A direct DFT of the grid recovers each harmonic's amplitude sqrt(2 S(n_k)/L) and phase,
/// and nothing outside the band: the FFT synthesis has the right scale and indices.
#[test]
fn grid_holds_exactly_the_harmonics() {
    let spec = Spectrum::iso8608(2).unwrap();
    let p = RandomProfile::new(spec, small_band(), 42).unwrap();
    let z = p.grid();
    let n = z.len();
    let harmonics = p.harmonics();
    assert_eq!(harmonics.len(), 256 - 7 + 1, "k = 7..=256 for 0.1..4 cycle/m over 64 m");
    for k in [3usize, 7, 50, 256, 300] {
        let (mut c, mut s) = (0.0, 0.0);
        for (j, zj) in z.iter().enumerate() {
            let arg = 2.0 * PI * (k * j % n) as f64 / n as f64;
            c += zj * arg.cos();
            s += zj * arg.sin();
        }
        let (c, s) = (2.0 * c / n as f64, 2.0 * s / n as f64);
        let amp = c.hypot(s);
        match harmonics.iter().find(|h| (h.0 * 64.0 - k as f64).abs() < 1e-9) {
            Some(&(nk, a, phi)) => {
                assert!((amp - (2.0 * spec.density(nk) / 64.0).sqrt()).abs() < 1e-12 && (amp - a).abs() < 1e-12, "k = {k}");
                // z = a cos(theta + phi): cosine part a cos phi, sine part -a sin phi.
                assert!((c - a * phi.cos()).abs() < 1e-12 && (s + a * phi.sin()).abs() < 1e-12, "phase at k = {k}");
            }
            None => assert!(amp < 1e-14, "k = {k} outside the band holds {amp}"),
        }
    }
}

/// Hermite interpolation between grid points against the direct harmonic sum.
#[test]
fn interpolation_matches_direct_sum() {
    let p = RandomProfile::new(Spectrum::test_track(), small_band(), 3).unwrap();
    let h = p.harmonics();
    let direct = |x: f64| -> (f64, f64) {
        h.iter().fold((0.0, 0.0), |(z, s), (n, a, phi)| {
            let th = 2.0 * PI * n * x + phi;
            (z + a * th.cos(), s - a * 2.0 * PI * n * th.sin())
        })
    };
    let rms_z = (h.iter().map(|(_, a, _)| a * a / 2.0).sum::<f64>()).sqrt();
    let rms_s = (h.iter().map(|(n, a, _)| (a * 2.0 * PI * n).powi(2) / 2.0).sum::<f64>()).sqrt();
    for i in 0..997 {
        let x = -30.0 + i as f64 * 0.1371;
        let (z, s) = p.at(x);
        let (zd, sd) = direct(x);
        assert!((z - zd).abs() < 1e-4 * rms_z, "z at {x}: {z} vs {zd}");
        assert!((s - sd).abs() < 1e-3 * rms_s, "slope at {x}: {s} vs {sd}");
    }
    // Periodic with the period length.
    assert!((p.at(1.234).0 - p.at(1.234 + 64.0).0).abs() < 1e-12 * rms_z);
}

/// Variance of one period = sum a_k^2 / 2 = Riemann sum of S; equals the closed-form integral
/// plus the Euler-Maclaurin end correction dn (S(n_a) + S(n_b)) / 2 to O(dn^2).
#[test]
fn variance_equals_integral_of_target() {
    for spec in [Spectrum::test_track(), Spectrum::iso8608(3).unwrap()] {
        let band = Band::default_realisation();
        let p = RandomProfile::new(spec, band, 9).unwrap();
        let z = p.grid();
        let var = z.iter().map(|v| v * v).sum::<f64>() / z.len() as f64;
        let dn = 1.0 / band.length;
        let (na, nb) = (band.k_min() as f64 * dn, band.k_max() as f64 * dn);
        let expect = spec.variance(na, nb) + dn * (spec.density(na) + spec.density(nb)) / 2.0;
        assert!((var / expect - 1.0).abs() < 1e-3, "variance {var} vs {expect}");
    }
}

#[test]
fn seed_reproducibility_and_band_nesting() {
    let spec = Spectrum::test_track();
    let a = RandomProfile::new(spec, small_band(), 5).unwrap();
    let b = RandomProfile::new(spec, small_band(), 5).unwrap();
    assert_eq!(a, b);
    let c = RandomProfile::new(spec, small_band(), 6).unwrap();
    let diff = a.grid().iter().zip(c.grid()).map(|(x, y)| (x - y).abs()).fold(0.0, f64::max);
    assert!(diff > 1e-3, "another seed must give another profile");
    // A narrower band keeps the phases of the harmonics it retains.
    let narrow = RandomProfile::new(spec, Band { n_min: 0.5, n_max: 2.0, length: 64.0 }, 5).unwrap();
    for h in narrow.harmonics() {
        assert!(a.harmonics().contains(&h));
    }
}

/// Octave-band averages of the Welch PSD of the sampled profile (through the interpolant,
/// off the grid) against the target. Statistical tolerance: deterministic amplitudes with
/// random phases give a Welch estimate with relative standard deviation about
/// 1/sqrt(M K / 4) for M bins and K segments (Hann and 75 % overlap each halve the
/// independent count); the tolerance is 4 of those plus 2 % bias.
#[test]
fn welch_psd_of_profile_matches_target() {
    let band = Band::default_realisation();
    for (spec, seed) in [(Spectrum::test_track(), 1u64), (Spectrum::iso8608(2).unwrap(), 2)] {
        let p = RandomProfile::new(spec, band, seed).unwrap();
        let per_m = 200.0;
        let x: Vec<f64> = (0..(band.length * per_m) as usize).map(|i| p.at(i as f64 / per_m + 0.0013).0).collect();
        let psd = welch_psd(&x, per_m, 1 << 15, 0.75).unwrap();
        let mut lo = 0.1;
        while lo * 2.0 <= 51.3 {
            let bins: Vec<usize> = (0..psd.s.len()).filter(|&k| psd.frequency(k) >= lo && psd.frequency(k) < 2.0 * lo).collect();
            let est = bins.iter().map(|&k| psd.s[k]).sum::<f64>();
            let target = bins.iter().map(|&k| spec.density(psd.frequency(k))).sum::<f64>();
            let tol = 0.02 + 4.0 / ((bins.len() * psd.segments) as f64 / 4.0).sqrt();
            assert!((est / target - 1.0).abs() < tol, "octave {lo}..{}: ratio {} (tolerance {tol})", 2.0 * lo, est / target);
            lo *= 2.0;
        }
    }
}

/// Eq 4.3: the drum input in time at speed v has the PSD S(f/v)/v per Hz (Welch, same
/// statistical tolerance as above), 0.5..20 Hz at 10 km/h.
#[test]
fn temporal_psd_at_speed_follows_eq_4_3() {
    let band = Band::default_realisation();
    let spec = Spectrum::test_track();
    let v = 10.0 / 3.6;
    let terrain = Terrain::new(Surface::Random(Arc::new(RandomProfile::new(spec, band, 4).unwrap())), v, 2.9, 0.0).unwrap();
    let fs = 100.0;
    let n = (band.length / v * fs) as usize;
    let z: Vec<f64> = terrain.sample(fs, n).iter().map(|i| i.front_z).collect();
    let psd = welch_psd(&z, fs, 4096, 0.75).unwrap();
    let mut lo = 0.5;
    while lo * 2.0 <= 20.0 {
        let bins: Vec<usize> = (0..psd.s.len()).filter(|&k| psd.frequency(k) >= lo && psd.frequency(k) < 2.0 * lo).collect();
        let est = bins.iter().map(|&k| psd.s[k]).sum::<f64>();
        let target = bins.iter().map(|&k| spec.temporal_density_hz(psd.frequency(k), v)).sum::<f64>();
        let tol = 0.02 + 4.0 / ((bins.len() * psd.segments) as f64 / 4.0).sqrt();
        assert!((est / target - 1.0).abs() < tol, "{lo}..{} Hz: ratio {} (tolerance {tol})", 2.0 * lo, est / target);
        lo *= 2.0;
    }
}

#[test]
fn bad_bands_are_named() {
    let spec = Spectrum::test_track();
    let e = RandomProfile::new(spec, Band { n_min: 5.0, n_max: 1.0, length: 64.0 }, 1).unwrap_err();
    assert_eq!(e.name, "n_min");
    let e = RandomProfile::new(spec, Band { n_min: 0.1, n_max: 1000.0, length: 1e5 }, 1).unwrap_err();
    assert_eq!(e.name, "n_max");
    assert!(e.to_string().contains("n_max * length"));
    let e = RandomProfile::new(spec, Band { n_min: 0.1, n_max: 1.0, length: f64::NAN }, 1).unwrap_err();
    assert_eq!(e.name, "length");
    let e = RandomProfile::new(spec, Band { n_min: 0.101, n_max: 0.109, length: 10.0 }, 1).unwrap_err();
    assert!(e.to_string().contains("at least one harmonic"));
}
