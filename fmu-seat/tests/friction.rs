//! Coulomb friction and end stops of Seat.fmu (issue 18). The reference shares no code with
//! `dynamics.rs`: Eq 2.8 with the friction smoothed (f_s tanh(v_rel / eps), eps = 1e-4 m/s as in
//! the issue), the exact sinusoidal floor motion (no input hold) and classical RK4 at a fixed
//! 4 us step, below the smoothed law's stiffness (f_s / (eps m_s) = 2e5 /s at 200 N: 0.8 of a
//! step). Its own error, from a finer run (eps 3e-5 m/s, 1.2 us): 5e-4 in travel rms.

use fmi2_slave::Model;
use fmu_seat::SeatFmu;
use fmu_seat::params::{Resolved, SeatParameters};
use std::f64::consts::PI;

/// The issue's seat: configuration 2, f_ns 1.5 Hz, zeta_s 0.3, stops out of play (delta_s 0.2 m).
fn issue_seat(f_s: f64) -> SeatParameters {
    SeatParameters { configuration: 2, f_ns: 1.5, zeta_s: 0.3, delta_s: 0.2, f_s, ..SeatParameters::default() }
}

/// The floor: 10 mm amplitude at `f` Hz.
const AMPLITUDE: f64 = 0.01;
/// Run length and the start of the window the rms is taken over (transients below e^-14).
const DURATION: f64 = 20.0;
const SETTLE: f64 = 5.0;

fn floor(f: f64, t: f64) -> (f64, f64) {
    let w = 2.0 * PI * f;
    (AMPLITUDE * (w * t).sin(), AMPLITUDE * w * (w * t).cos())
}

/// rms of travel and of the force on the floor over [SETTLE, DURATION], sampled every 1 ms.
#[derive(Debug, Clone, Copy)]
struct Rms {
    travel: f64,
    force: f64,
}

fn rms(samples: &[(f64, f64, f64)]) -> Rms {
    let kept: Vec<_> = samples.iter().filter(|s| s.0 > SETTLE + 1e-9).collect();
    let n = kept.len() as f64;
    Rms { travel: (kept.iter().map(|s| s.1 * s.1).sum::<f64>() / n).sqrt(), force: (kept.iter().map(|s| s.2 * s.2).sum::<f64>() / n).sqrt() }
}

/// Seat.fmu as a master drives it: floor.z, floor.v from the exact motion at each communication
/// point, step `h`; samples (t, suspension.travel, seat.force) after each step.
fn fmu_run(params: SeatParameters, f: f64, h: f64) -> Vec<(f64, f64, f64)> {
    let mut fmu = SeatFmu::default();
    fmu.params = params;
    let (z0, v0) = floor(f, 0.0);
    fmu.set_floor(z0, v0);
    fmu.initialize(0.0).unwrap();
    let n = (DURATION / h).round() as usize;
    let mut out = Vec::with_capacity(n);
    for i in 0..n {
        let t = i as f64 * h;
        let (z, v) = floor(f, t);
        fmu.set_floor(z, v);
        fmu.do_step(t, h).unwrap();
        out.push((t + h, fmu.travel(), fmu.force()));
    }
    out
}

/// The issue's table: travel rms of Seat.fmu at 1 ms within 1% of the reference.
#[test]
fn issue_18_table_matches_the_smoothed_friction_reference() {
    let mut worst = 0.0f64;
    for (f, f_s) in [(1.0, 0.0), (2.0, 0.0), (2.0, 50.0), (4.0, 50.0), (4.0, 200.0)] {
        let params = issue_seat(f_s);
        let p = params.resolve().unwrap();
        let reference = rms(&reference(&p, f, 4e-6, 1e-4));
        let ours = rms(&fmu_run(params, f, 1e-3));
        let dev = ours.travel / reference.travel - 1.0;
        eprintln!("{f} Hz, f_s {f_s} N: Seat.fmu travel {:.3} mm, reference {:.3} mm ({:+.2}%); force {:.2} N vs {:.2} N", ours.travel * 1e3, reference.travel * 1e3, dev * 100.0, ours.force, reference.force);
        worst = worst.max(dev.abs());
    }
    assert!(worst < 0.01, "largest deviation {:.2}%", worst * 100.0);
}

/// The smoothed-friction reference (stops included): samples (t, travel, force on the floor)
/// every millisecond.
fn reference(p: &Resolved, f: f64, dt: f64, eps: f64) -> Vec<(f64, f64, f64)> {
    let (z0, v0) = floor(f, 0.0);
    let mut y = [z0, v0, z0, v0];
    let stop = |r: f64| if r.abs() > p.delta_s { p.k_st * (r.abs() - p.delta_s) * r.signum() } else { 0.0 };
    let der = |t: f64, y: [f64; 4]| {
        let (zc, vc) = floor(f, t);
        let f_h = p.k_h * (y[2] - y[0]) + p.c_h * (y[3] - y[1]);
        let fs = p.k_s * (y[0] - zc) + p.c_s * (y[1] - vc) + p.f_s * ((y[1] - vc) / eps).tanh() + stop(y[0] - zc);
        [y[1], (f_h - fs) / p.m_s, y[3], -f_h / p.m_h]
    };
    let per_sample = (1e-3 / dt).round() as usize;
    let n = (DURATION / dt).round() as usize;
    let mut out = Vec::new();
    for i in 0..n {
        let t = i as f64 * dt;
        let k1 = der(t, y);
        let add = |a: [f64; 4], k: [f64; 4], c: f64| std::array::from_fn::<f64, 4, _>(|j| a[j] + c * k[j]);
        let k2 = der(t + dt / 2.0, add(y, k1, dt / 2.0));
        let k3 = der(t + dt / 2.0, add(y, k2, dt / 2.0));
        let k4 = der(t + dt, add(y, k3, dt));
        y = std::array::from_fn(|j| y[j] + dt / 6.0 * (k1[j] + 2.0 * k2[j] + 2.0 * k3[j] + k4[j]));
        if (i + 1) % per_sample == 0 {
            let (zc, vc) = floor(f, t + dt);
            let force = p.k_s * (y[0] - zc) + p.c_s * (y[1] - vc) + p.f_s * ((y[1] - vc) / eps).tanh() + stop(y[0] - zc);
            out.push((t + dt, y[0] - zc, force));
        }
    }
    out
}


/// The input-hold error between communication steps h1 and h2 (the floor given as floor.z,
/// floor.v sampled at each communication point): the held velocity is the one at the step's
/// start, a lag of h/2 (a phase of w h / 2), and floor.z, floor.v disagree by a h^2 / 2 per step,
/// which over a half period moves the floor against a stuck seat by h A w. Bounds: travel rms
/// A w |h1 - h2| (absolute), force rms w |h1 - h2| (relative).
fn hold_error(f: f64, h1: f64, h2: f64) -> (f64, f64) {
    let w = 2.0 * PI * f;
    (AMPLITUDE * w * (h1 - h2).abs(), w * (h1 - h2).abs())
}

/// Seat.fmu's step with the friction power f v_rel seen at every internal step: it must never
/// be negative (friction only dissipates). With the old start of a step (the slip direction kept
/// across a communication point): -10.3 W at 2 Hz, 50 N.
#[test]
fn friction_power_is_never_negative_at_any_internal_step() {
    use fmu_seat::dynamics::{Friction, LinearHold, Seat};
    for (f, f_s) in [(1.0, 20.0), (2.0, 50.0), (4.0, 50.0), (4.0, 200.0)] {
        let p = issue_seat(f_s).resolve().unwrap();
        let (z0, v0) = floor(f, 0.0);
        let mut seat = Seat::at_rest(p, z0, v0);
        seat.settle_friction([z0, v0, 0.0]);
        let h = 1e-3;
        let (mut worst, mut slipping, mut samples, mut events) = (f64::INFINITY, 0usize, 0usize, 0usize);
        for i in 0..(5.0 / h) as usize {
            let (z, v) = floor(f, i as f64 * h);
            let stats = seat
                .advance_observed(h, &LinearHold { z, v }, |_, s, b| {
                    let power = s.friction_force(&s.y, b) * (s.y[1] - b[1]);
                    worst = worst.min(power);
                    samples += 1;
                    slipping += matches!(s.friction, Friction::Slip(d) if d != 0) as usize;
                })
                .unwrap();
            events += stats.events;
        }
        eprintln!("{f} Hz, {f_s} N: {samples} internal steps, {slipping} slipping, {events} events, smallest friction power {worst:.3e} W");
        assert!(slipping > samples / 10 && events > 10, "{f} Hz, {f_s} N: the case must slip ({slipping} of {samples}, {events} events)");
        assert!(worst >= 0.0, "{f} Hz, {f_s} N: friction power {worst} W < 0");
    }
}

/// At a fixed floor motion, travel falls monotonically as f_s rises from 0 until the suspension
/// locks (travel rms at the input-hold level A w h). The force on the floor moves monotonically
/// from its frictionless value to its locked value: it falls at 1 Hz; at 2 and 4 Hz, above the
/// frequency where the frictionless seat begins to transmit less than a locked one, friction
/// raises it (the reference gives the same: 2 Hz 67.4 -> 100.5 N, 4 Hz 62.6 -> 340 N).
#[test]
fn travel_and_force_are_monotone_in_friction_until_lock() {
    let h = 1e-3;
    for f in [1.0, 2.0, 4.0] {
        let lock = AMPLITUDE * 2.0 * PI * f * h;
        let mut runs = Vec::new();
        for f_s in [0.0, 10.0, 20.0, 40.0, 80.0, 160.0, 320.0, 640.0, 1280.0] {
            let r = rms(&fmu_run(issue_seat(f_s), f, h));
            runs.push((f_s, r));
            if r.travel < lock {
                break;
            }
        }
        let line: Vec<String> = runs.iter().map(|(f_s, r)| format!("{f_s} N: {:.3} mm {:.2} N", r.travel * 1e3, r.force)).collect();
        eprintln!("{f} Hz: {}", line.join(", "));
        let (free, locked) = (runs[0].1, runs[runs.len() - 1].1);
        assert!(locked.travel < lock, "{f} Hz: not locked at {} N ({} m)", runs[runs.len() - 1].0, locked.travel);
        let rising = (locked.force - free.force).signum();
        for pair in runs.windows(2) {
            let ((a_fs, a), (b_fs, b)) = (pair[0], pair[1]);
            assert!(b.travel < a.travel, "{f} Hz: travel {} m at {b_fs} N >= {} m at {a_fs} N", b.travel, a.travel);
            assert!((b.force - a.force) * rising > 0.0, "{f} Hz: force {} N at {b_fs} N not beyond {} N at {a_fs} N towards the locked {} N", b.force, a.force, locked.force);
        }
        assert_eq!(rising < 0.0, f < 1.5, "{f} Hz: the force should fall with friction only below the suspension frequency");
    }
}

/// 1 ms and 0.1 ms communication steps agree within the input-hold error (`hold_error`), with
/// and without friction, from slipping to locked. Measured largest share of the bound: 0.7 (travel,
/// 4 Hz, locked), 0.5 (force, 4 Hz, no friction).
#[test]
fn communication_steps_of_1_and_0_1_ms_agree_within_the_input_hold_error() {
    for (f, f_s) in [(1.0, 0.0), (1.0, 20.0), (2.0, 50.0), (2.0, 120.0), (4.0, 0.0), (4.0, 200.0), (4.0, 640.0)] {
        let (coarse, fine) = (rms(&fmu_run(issue_seat(f_s), f, 1e-3)), rms(&fmu_run(issue_seat(f_s), f, 1e-4)));
        let (travel_bound, force_bound) = hold_error(f, 1e-3, 1e-4);
        let (dt, df) = ((coarse.travel - fine.travel).abs(), (coarse.force / fine.force - 1.0).abs());
        eprintln!("{f} Hz, {f_s} N: travel {:.4} / {:.4} mm ({:.2} of the bound), force {:.3} / {:.3} N ({:.2} of the bound)", coarse.travel * 1e3, fine.travel * 1e3, dt / travel_bound, coarse.force, fine.force, df / force_bound);
        assert!(dt < travel_bound, "{f} Hz, {f_s} N: travel rms differs by {dt} m, input-hold bound {travel_bound} m");
        assert!(df < force_bound, "{f} Hz, {f_s} N: force rms differs by {df} (relative), input-hold bound {force_bound}");
    }
}

/// Energy of the seat and occupant on a fixed floor: kinetic, suspension and cushion springs,
/// end stop.
fn energy(p: &Resolved, y: &[f64; 4]) -> f64 {
    let excess = (y[0].abs() - p.delta_s).max(0.0);
    0.5 * (p.m_s * y[1] * y[1] + p.m_h * y[3] * y[3] + p.k_s * y[0] * y[0] + p.k_h * (y[2] - y[0]).powi(2) + p.k_st * excess * excess)
}

/// End stops: the stop force only resists penetration (zero inside the half travel, directed back
/// towards the middle beyond it) at every internal step, and over one impact the energy the seat
/// loses equals what its dampers dissipate: the stop itself (elastic, no damping) neither takes
/// nor gives energy. Seat on a fixed floor, launched upwards into the stop; undamped and damped.
#[test]
fn end_stop_only_resists_penetration_and_conserves_energy_over_an_impact() {
    use fmu_seat::dynamics::{LinearHold, Seat};
    for (c_s, c_h) in [(0.0, 0.0), (300.0, 500.0)] {
        let p = SeatParameters { configuration: 1, k_s: 6000.0, c_s, c_h, f_s: 0.0, delta_s: 0.01, k_st: 1e5, ..SeatParameters::default() }.resolve().unwrap();
        let mut seat = Seat::at_rest(p, 0.0, 0.0);
        seat.y = [0.0, 0.4, 0.0, 0.4];
        let h = 1e-4;
        // (tau from the start, energy, dissipated so far, travel) at every internal step.
        let mut trace: Vec<(f64, f64, f64, f64)> = vec![(0.0, energy(&p, &seat.y), 0.0, 0.0)];
        let mut last_power = c_s * seat.y[1].powi(2) + c_h * (seat.y[3] - seat.y[1]).powi(2);
        let mut wrong_sign = 0usize;
        for i in 0..(0.3 / h) as usize {
            let t0 = i as f64 * h;
            seat.advance_observed(h, &LinearHold { z: 0.0, v: 0.0 }, |tau, s, b| {
                let r = s.y[0] - b[0];
                let stop = s.stop_force(r);
                if (r.abs() <= p.delta_s && stop != 0.0) || stop * r < 0.0 {
                    wrong_sign += 1;
                }
                let power = c_s * (s.y[1] - b[1]).powi(2) + c_h * (s.y[3] - s.y[1]).powi(2);
                let &(t_prev, _, d_prev, _) = trace.last().unwrap();
                let t = t0 + tau;
                trace.push((t, energy(&p, &s.y), d_prev + 0.5 * (power + last_power) * (t - t_prev), r));
                last_power = power;
            })
            .unwrap();
        }
        assert_eq!(wrong_sign, 0, "stop force pulled or acted inside the half travel");
        let entry = trace.iter().position(|s| s.3 > p.delta_s).expect("the seat must reach the stop");
        let exit = entry + trace[entry..].iter().position(|s| s.3 <= p.delta_s).expect("and leave it");
        let peak = trace[entry..exit].iter().map(|s| s.3).fold(0.0, f64::max);
        let stored = 0.5 * p.k_st * (peak - p.delta_s).powi(2);
        let (a, b) = (trace[entry], trace[exit]);
        let stop_loss = (a.1 - b.1) - (b.2 - a.2);
        eprintln!("c_s {c_s}, c_h {c_h}: impact {:.1} ms, {:.2} mm into the stop, {stored:.3} J stored, energy {:.5} -> {:.5} J, dampers {:.3e} J, stop {stop_loss:.2e} J", (b.0 - a.0) * 1e3, (peak - p.delta_s) * 1e3, a.1, b.1, b.2 - a.2);
        assert!(stored > 0.05 * a.1, "the impact must store a real share of the energy ({stored} of {} J)", a.1);
        assert!(stop_loss.abs() < 1e-6 * a.1, "the stop took {stop_loss} J of {} J", a.1);
    }
}
