//! Wheelbase delay, rates and the plank obstacle.

use fmu_terrain::{Band, Plank, RandomProfile, Spectrum, Surface, Terrain};
use std::sync::Arc;

fn random_terrain(v: f64, wheelbase: f64) -> Terrain {
    let p = RandomProfile::new(Spectrum::iso8608(2).unwrap(), Band { n_min: 0.05, n_max: 20.0, length: 256.0 }, 8).unwrap();
    Terrain::new(Surface::Random(Arc::new(p)), v, wheelbase, 3.0).unwrap()
}

/// Eq 4.8: the rear input is the front input delayed by tau = L / v.
#[test]
fn rear_is_front_delayed_by_wheelbase_over_speed() {
    let t = random_terrain(10.0 / 3.6, 2.9);
    assert!((t.delay() - 2.9 / (10.0 / 3.6)).abs() < 1e-15);
    assert!((t.delay() - 1.044).abs() < 1e-3);
    let scale = t.sample(100.0, 2000).iter().map(|i| i.front_z.abs()).fold(0.0, f64::max);
    for k in 0..500 {
        let time = 2.0 + k as f64 * 0.0173;
        let now = t.inputs(time);
        let earlier = t.inputs(time - t.delay());
        assert!((now.rear_z - earlier.front_z).abs() < 1e-9 * scale);
        assert!((now.rear_v - earlier.front_v).abs() < 1e-9 * scale * 100.0);
    }
}

/// The rate is the time derivative of the elevation (central difference, h = 1e-5 s).
#[test]
fn rates_are_time_derivatives() {
    let t = random_terrain(4.0, 2.9);
    let h = 1e-5;
    let vmax = t.sample(1000.0, 5000).iter().map(|i| i.front_v.abs()).fold(0.0, f64::max);
    for k in 0..400 {
        let time = 0.5 + k as f64 * 0.0119;
        let d = (t.inputs(time + h).front_z - t.inputs(time - h).front_z) / (2.0 * h);
        assert!((t.inputs(time).front_v - d).abs() < 1e-4 * vmax, "at {time}");
        let dr = (t.inputs(time + h).rear_z - t.inputs(time - h).rear_z) / (2.0 * h);
        assert!((t.inputs(time).rear_v - dr).abs() < 1e-4 * vmax);
    }
}

/// The thesis's plank (5 cm x 10 cm): full height on top, area h l, half height exactly at the
/// plank edges, so the drum spends l / v above half height: 60 ms at 6 km/h, 36 ms at 10 km/h.
#[test]
fn plank_geometry_and_crossing_times() {
    let p = Plank::thesis();
    assert_eq!((p.height, p.length), (0.05, 0.10));
    assert_eq!(p.at(p.position + 0.05).0, 0.05);
    assert_eq!(p.at(p.position - 0.02).0, 0.0);
    assert_eq!(p.at(p.position + 0.12).0, 0.0);
    assert!((p.at(p.position).0 - 0.025).abs() < 1e-15 && (p.at(p.position + 0.1).0 - 0.025).abs() < 1e-15);
    let dx = 1e-6;
    let area: f64 = (0..200_000).map(|i| p.at(p.position - 0.05 + (i as f64 + 0.5) * dx).0 * dx).sum();
    assert!((area - 0.005).abs() < 1e-9, "area {area}");
    // Steepest slope of a raised-cosine ramp: h pi / (2 e).
    let smax = (0..20_000).map(|i| p.at(p.position - 0.01 + i as f64 * 1e-6).1).fold(0.0, f64::max);
    assert!((smax / (0.05 * std::f64::consts::PI / (2.0 * p.edge)) - 1.0).abs() < 1e-6);
    for (kmh, ms) in [(6.0, 60.0), (10.0, 36.0)] {
        let v = kmh / 3.6;
        let t = Terrain::new(Surface::Plank(p), v, 2.9, 0.0).unwrap();
        let fs = 1e5;
        let samples = t.sample(fs, (8.0 * fs) as usize);
        let above = samples.iter().filter(|i| i.front_z > 0.025).count() as f64 / fs;
        assert!((above * 1000.0 - ms).abs() < 0.02, "{kmh} km/h: {} ms above half height", above * 1000.0);
        // Front reaches the half-height point at position / v, the rear tau = L / v later.
        let first = |f: &dyn Fn(&fmu_terrain::TerrainInputs) -> f64| samples.iter().position(|i| f(i) > 0.025).unwrap() as f64 / fs;
        assert!((first(&|i| i.front_z) - p.position / v).abs() < 2.0 / fs);
        assert!((first(&|i| i.rear_z) - (p.position + 2.9) / v).abs() < 2.0 / fs);
    }
}

#[test]
fn bad_parameters_are_named() {
    let e = Terrain::new(Surface::Flat, 0.0, 2.9, 0.0).unwrap_err();
    assert_eq!(e.name, "speed");
    assert!(e.to_string().contains("(0, 100]"));
    assert_eq!(Terrain::new(Surface::Flat, 1.0, -1.0, 0.0).unwrap_err().name, "wheelbase");
    assert_eq!(Plank::new(0.0, 0.05, 0.1, 0.2).unwrap_err().name, "plank_edge");
    assert_eq!(Plank::new(0.0, 0.05, 0.1, 0.0).unwrap_err().name, "plank_edge");
    assert_eq!(Plank::new(0.0, f64::NAN, 0.1, 0.02).unwrap_err().name, "plank_height");
}

/// Eq 4.12: with the rear input delayed by tau, the sum z_0f + z_0r has the PSD
/// S(f) |1 + e^{-j 2 pi f tau}|^2 = S(f) (2 + 2 cos(2 pi f tau)): wheelbase filtering with
/// zeros at f = (2k + 1) / (2 tau). Octave-band Welch averages within the statistical tolerance
/// of tests/profiles.rs, and the first notch (0.48 Hz for 2.9 m at 10 km/h) holds well under
/// 5 % of the in-phase level.
#[test]
fn front_rear_sum_shows_wheelbase_filtering() {
    use evaluation::welch_psd;
    let band = Band::default_realisation();
    let spec = Spectrum::test_track();
    let v = 10.0 / 3.6;
    let (wb, fs) = (2.9, 50.0);
    let t = Terrain::new(Surface::Random(Arc::new(RandomProfile::new(spec, band, 12).unwrap())), v, wb, 0.0).unwrap();
    let tau = t.delay();
    let n = (band.length / v * fs) as usize;
    let sum: Vec<f64> = t.sample(fs, n).iter().map(|i| i.front_z + i.rear_z).collect();
    let psd = welch_psd(&sum, fs, 8192, 0.75).unwrap();
    let target = |f: f64| spec.temporal_density_hz(f, v) * (2.0 + 2.0 * (2.0 * std::f64::consts::PI * f * tau).cos());
    let mut lo = 0.5;
    while lo * 2.0 <= 16.0 {
        let bins: Vec<usize> = (0..psd.s.len()).filter(|&k| psd.frequency(k) >= lo && psd.frequency(k) < 2.0 * lo).collect();
        let est: f64 = bins.iter().map(|&k| psd.s[k]).sum();
        let tgt: f64 = bins.iter().map(|&k| target(psd.frequency(k))).sum();
        let tol = 0.02 + 4.0 / ((bins.len() * psd.segments) as f64 / 4.0).sqrt();
        assert!((est / tgt - 1.0).abs() < tol, "{lo}..{} Hz: ratio {} (tolerance {tol})", 2.0 * lo, est / tgt);
        lo *= 2.0;
    }
    let notch = 1.0 / (2.0 * tau);
    assert!((notch - 0.479).abs() < 1e-3);
    let k = (notch / psd.df).round() as usize;
    assert!(psd.s[k] < 0.05 * 4.0 * spec.temporal_density_hz(notch, v), "notch holds {}", psd.s[k]);
}

/// Accelerations are the time derivatives of the rates: one-sided differences (h = 1e-6 s;
/// the interpolant's curvature steps at grid points, so one side of the point may straddle a
/// step; the other must match), for the random profile and the plank ramps.
#[test]
fn accelerations_are_derivatives_of_rates() {
    let h = 1e-6;
    let plank = Terrain::new(Surface::Plank(Plank::thesis()), 10.0 / 3.6, 2.9, 4.9).unwrap();
    for t in [random_terrain(4.0, 2.9), plank] {
        let amax = (0..20_000).map(|k| t.accelerations(k as f64 * 1e-4)[0].abs()).fold(0.0, f64::max);
        assert!(amax > 0.0);
        for k in 0..500 {
            let time = 0.0013 + k as f64 * 0.00371;
            let (now, ahead, behind) = (t.inputs(time), t.inputs(time + h), t.inputs(time - h));
            let a = t.accelerations(time);
            let fits = |a: f64, v0: f64, vp: f64, vm: f64| ((vp - v0) / h - a).abs() < 1e-3 * amax || ((v0 - vm) / h - a).abs() < 1e-3 * amax;
            assert!(fits(a[0], now.front_v, ahead.front_v, behind.front_v), "front at {time}: {a:?}");
            assert!(fits(a[1], now.rear_v, ahead.rear_v, behind.rear_v), "rear at {time}: {a:?}");
        }
    }
}
