//! The seat model against closed forms and an independent integration.

use fmi2_slave::Model;
use fmu_seat::dynamics::{LinearHold, Seat};
use fmu_seat::linear::transmissibility;
use fmu_seat::params::{Configuration, Resolved, SeatParameters};
use fmu_seat::SeatFmu;
use std::f64::consts::PI;

fn suspension_seat(f_ns: f64, zeta_s: f64) -> Resolved {
    SeatParameters { configuration: 2, f_ns, zeta_s, m_h: 53.6, ..SeatParameters::default() }.resolve().unwrap()
}

/// Amplitude and phase of the component at `w` in samples (t, y), by least squares over whole periods.
fn harmonic(t: &[f64], y: &[f64], w: f64) -> (f64, f64) {
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    let mean = y.iter().sum::<f64>() / y.len() as f64;
    for (&ti, &yi) in t.iter().zip(y) {
        let (s, c) = (w * ti).sin_cos();
        ss += s * s;
        sc += s * c;
        cc += c * c;
        ys += (yi - mean) * s;
        yc += (yi - mean) * c;
    }
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det;
    let b = (yc * ss - ys * sc) / det;
    ((a * a + b * b).sqrt(), b.atan2(a))
}

#[test]
fn free_vibration_gives_eq_5_4_and_5_5() {
    // Eqs 5.4-5.5 describe the suspension with the occupant rigidly on it: make the cushion rigid
    // (k_h 1e9 N/m: its mode at ~700 Hz shifts the suspension mode by ~1e-6).
    for (f_ns, zeta) in [(2.0, 0.4), (1.5, 0.3), (1.0, 0.2)] {
        let mut p = suspension_seat(f_ns, zeta);
        p.k_h = 1e9;
        p.c_h = 2.0 * 0.05 * (p.k_h * p.m_h).sqrt();
        let mut seat = Seat::at_rest(p, 0.0, 0.0);
        seat.y = [0.01, 0.0, 0.01, 0.0];
        let dt = 1e-4;
        let (mut prev, mut peaks) = (seat.y[2], Vec::new());
        let mut rising = false;
        for i in 1..=60_000 {
            seat.advance(dt, &LinearHold { z: 0.0, v: 0.0 }).unwrap();
            let now = seat.y[2];
            if rising && now < prev {
                peaks.push(((i - 1) as f64 * dt, prev));
            }
            rising = now > prev;
            prev = now;
            if peaks.len() == 3 {
                break;
            }
        }
        let period = peaks[2].0 - peaks[1].0;
        let f_d = 1.0 / period;
        let delta = (peaks[1].1 / peaks[2].1).ln();
        let zeta_measured = delta / (4.0 * PI * PI + delta * delta).sqrt();
        let f_n = f_d / (1.0 - zeta_measured * zeta_measured).sqrt();
        assert!((f_n / f_ns - 1.0).abs() < 2e-3, "f_ns: {f_n} vs {f_ns}");
        assert!((zeta_measured / zeta - 1.0).abs() < 5e-3, "zeta_s: {zeta_measured} vs {zeta}");
    }
}

fn steady_state_ratio(p: Resolved, f: f64) -> [f64; 2] {
    let w = 2.0 * PI * f;
    let z0 = 1e-3;
    let mut seat = Seat::at_rest(p, 0.0, z0 * w);
    let dt = 1.0 / (f * 200.0);
    let settle = (12.0 * f).ceil() / f; // > 12 s: slowest transient (1.5 Hz, zeta 0.3) decays e^-60
    let measure = (4.0 * f).ceil().max(4.0) / f;
    let (mut t, mut ts, mut zs, mut zh) = (0.0, Vec::new(), Vec::new(), Vec::new());
    while t < settle + measure - 1e-12 {
        let t0 = t;
        seat.advance(dt, &|tau: f64| {
            let s = w * (t0 + tau);
            [z0 * s.sin(), z0 * w * s.cos(), -z0 * w * w * s.sin()]
        })
        .unwrap();
        t += dt;
        if t > settle {
            ts.push(t);
            zs.push(seat.y[0]);
            zh.push(seat.y[2]);
        }
    }
    [harmonic(&ts, &zs, w).0 / z0, harmonic(&ts, &zh, w).0 / z0]
}

#[test]
fn transmissibility_matches_closed_form_0_5_to_20_hz() {
    for p in [suspension_seat(1.5, 0.3), SeatParameters::default().resolve().unwrap()] {
        for f in [0.5, 1.0, 1.6, 2.5, 4.0, 6.3, 10.0, 20.0] {
            let simulated = steady_state_ratio(p, f);
            let exact = transmissibility(&p, f);
            for (sim, ex) in simulated.iter().zip(exact) {
                let rel = sim / ex.norm() - 1.0;
                assert!(rel.abs() < 1e-3, "{:?} at {f} Hz: simulated {sim}, closed form {}", p.configuration, ex.norm());
            }
        }
    }
}

/// An independent integration of the same friction/stop law: semi-implicit Euler at 2 us with the
/// Karnopp stick band (|v_rel| < v_band => stick if the demanded force is within f_s).
fn karnopp(p: &Resolved, duration: f64, base: impl Fn(f64) -> [f64; 3]) -> Vec<f64> {
    let dt = 2e-6;
    let band = 1e-4;
    let (mut zs, mut vs, mut zh, mut vh) = (0.0, 0.0, 0.0, 0.0);
    let stop = |r: f64| if r.abs() > p.delta_s { p.k_st * (r.abs() - p.delta_s) * r.signum() } else { 0.0 };
    let mut out = Vec::new();
    let n = (duration / dt).round() as usize;
    for i in 0..n {
        let b = base(i as f64 * dt);
        let r = zs - b[0];
        let f_h = p.k_h * (zh - zs) + p.c_h * (vh - vs);
        let elastic = p.k_s * r + p.c_s * (vs - b[1]) + stop(r);
        let rel_v = vs - b[1];
        let demand = f_h - elastic;
        let friction = if rel_v.abs() < band && demand.abs() <= p.f_s { demand - p.m_s * b[2] } else if rel_v.abs() < band { p.f_s * demand.signum() } else { p.f_s * rel_v.signum() };
        let a_s = (f_h - elastic - friction) / p.m_s;
        let a_h = -f_h / p.m_h;
        vs += a_s * dt;
        vh += a_h * dt;
        zs += vs * dt;
        zh += vh * dt;
        if (i + 1) % 500 == 0 {
            out.push(zh);
        }
    }
    out
}

#[test]
fn friction_and_end_stops_agree_with_independent_integration() {
    let mut p = suspension_seat(1.5, 0.1);
    p.f_s = 40.0;
    p.delta_s = 0.012;
    p.k_st = 60e3;
    // 1.8 Hz floor motion of 20 mm: the suspension sticks near reversals and hits the stops.
    let (z0, w) = (0.02, 2.0 * PI * 1.8);
    let base = move |t: f64| [z0 * (w * t).sin(), z0 * w * (w * t).cos(), -z0 * w * w * (w * t).sin()];
    let duration = 3.0;
    let reference = karnopp(&p, duration, base);
    let mut seat = Seat::at_rest(p, 0.0, z0 * w);
    seat.y[1] = 0.0; // both start with the suspension mass at rest
    seat.y[3] = 0.0;
    let dt = 1e-3;
    let mut ours = Vec::new();
    let (mut events, mut hit_stop, mut stuck) = (0, false, false);
    for i in 0..(duration / dt).round() as usize {
        let t0 = i as f64 * dt;
        let stats = seat.advance(dt, &|tau: f64| base(t0 + tau)).unwrap();
        events += stats.events;
        hit_stop |= (seat.y[0] - base(t0 + dt)[0]).abs() > p.delta_s;
        stuck |= seat.friction == fmu_seat::dynamics::Friction::Stick;
        ours.push(seat.y[2]);
    }
    assert!(hit_stop && stuck && events > 4, "the case must exercise stops and stick-slip (events {events})");
    let peak = reference.iter().fold(0.0f64, |m, v| m.max(v.abs()));
    let worst = ours.iter().zip(&reference).map(|(a, b)| (a - b).abs()).fold(0.0, f64::max);
    eprintln!("friction/stop case: largest difference {worst:.3e} m, peak {peak:.3e} m, {events} events");
    assert!(worst < 0.01 * peak, "largest difference {worst} m vs peak {peak} m");
}

#[test]
fn results_do_not_depend_on_the_communication_step() {
    // Under a piecewise-linear floor motion the input hold is exact, so any communication step
    // must give the same answer to integration tolerance, with friction and stops active.
    let ramp = |t: f64| if t < 0.3 { 0.1 * t } else { 0.03 - 0.05 * (t - 0.3) };
    let run = |h: f64| {
        let mut fmu = SeatFmu::default();
        fmu.params = SeatParameters { configuration: 2, f_s: 30.0, delta_s: 0.005, ..SeatParameters::default() };
        fmu.set_floor(0.0, 0.1);
        fmu.initialize(0.0).unwrap();
        let n = (1.0 / h).round() as usize;
        for i in 0..n {
            let t = i as f64 * h;
            fmu.set_floor(ramp(t), (ramp(t + h) - ramp(t)) / h);
            fmu.do_step(t, h).unwrap();
        }
        (fmu.seat.y, fmu.force())
    };
    let (fine, f_fine) = run(1e-3);
    for h in [0.02, 0.05, 0.1] {
        let (coarse, f_coarse) = run(h);
        for (a, b) in fine.iter().zip(&coarse) {
            assert!((a - b).abs() < 1e-7, "h = {h}: state {coarse:?} vs {fine:?}");
        }
        assert!((f_fine - f_coarse).abs() < 1e-3 * f_fine.abs().max(1.0), "h = {h}: force {f_coarse} vs {f_fine}");
    }
}

#[test]
fn invalid_parameters_are_named_with_their_range() {
    let bad = SeatParameters { configuration: 7, ..SeatParameters::default() };
    assert!(bad.resolve().unwrap_err().contains("configuration = 7"));
    let bad = SeatParameters { configuration: 1, k_s: -5.0, ..SeatParameters::default() };
    assert!(bad.resolve().unwrap_err().contains("k_s = -5 must be > 0"));
}

#[test]
fn cushion_only_seat_force_is_the_cushion_force() {
    let p = SeatParameters::default().resolve().unwrap();
    assert_eq!(p.configuration, Configuration::CushionOnly);
    let mut seat = Seat::at_rest(p, 0.0, 0.0);
    seat.y = [0.0, 0.0, 0.002, 0.01];
    let f = seat.suspension_force(&seat.y, [0.0, 0.0, 0.0]);
    assert!((f - (p.k_h * 0.002 + p.c_h * 0.01)).abs() < 1e-9);
}

/// The exact step of the smooth motion (first-order hold, no friction, off the stops) equals the
/// event-locating Dormand-Prince integration of the same motion (the same hold given as a
/// closure, which takes the integrator's path) to its tolerance; with a stop contact in the run,
/// the steps that touch the stop go through the integrator and the two still agree.
#[test]
fn exact_smooth_step_equals_the_integrator() {
    for (configuration, delta_s) in [(0, 0.05), (2, 0.05), (2, 0.002)] {
        let p = SeatParameters { configuration, f_ns: 1.5, zeta_s: 0.3, delta_s, ..SeatParameters::default() }.resolve().unwrap();
        let (mut exact, mut integrated) = (Seat::at_rest(p, 0.0, 0.0), Seat::at_rest(p, 0.0, 0.0));
        let h = 1e-3;
        let (mut z, mut peak, mut worst) = (0.0, 0.0f64, 0.0f64);
        let mut contact = false;
        for k in 0..3000 {
            // A floor moving with 1.5 and 7 Hz components, as the ride model's floor does.
            let t = k as f64 * h;
            let v = 0.05 * (2.0 * PI * 1.5 * t).cos() + 0.01 * (2.0 * PI * 7.0 * t).sin();
            exact.advance(h, &LinearHold { z, v }).unwrap();
            let hold = |tau: f64| [z + v * tau, v, 0.0];
            integrated.advance(h, &hold).unwrap();
            z += v * h;
            contact |= (exact.y[0] - z).abs() > delta_s;
            for (a, b) in exact.y.iter().zip(&integrated.y) {
                worst = worst.max((a - b).abs());
                peak = peak.max(b.abs());
            }
        }
        assert!(peak > 1e-3, "the case must move the seat ({peak} m)");
        assert_eq!(contact, delta_s < 0.01, "configuration {configuration}, delta_s {delta_s}: stop contact {contact}");
        // Measured: 1e-13 (cushion), 2e-12 and 4e-12 m on peaks of 0.08-0.1 m; not 0: the
        // exact path ran.
        assert!(worst > 0.0, "configuration {configuration}: the two paths gave the same bits (exact path not taken?)");
        assert!(worst < 1e-9 * peak, "configuration {configuration}, delta_s {delta_s}: largest difference {worst} vs peak {peak}");
    }
}
