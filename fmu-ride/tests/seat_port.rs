//! The seat port closed by the seat FMU (suspension seat, linear settings) in-process with a
//! Gauss-Seidel coupling: the occupant's sine response equals the frequency-domain model of
//! chassis + SeatLinear (two independent paths: co-simulation of two models vs one assembled FRF).

use fmi2_slave::Model;
use fmu_ride::analysis::{SeatLinear, Vehicle};
use fmu_ride::assembly::Variant;
use fmu_ride::fmu::{INPUTS, RideFmu};
use fmu_seat::SeatFmu;
use nalgebra::Complex;
use std::f64::consts::PI;

fn input(name: &str) -> usize {
    INPUTS.iter().position(|n| *n == name).unwrap()
}

fn get<M: Model>(m: &M, name: &str) -> f64 {
    M::variables().iter().find(|v| v.name == name).unwrap().value_f64(m)
}

#[test]
fn ride_and_seat_fmus_coupled_equal_the_assembled_vehicle() {
    // A suspension seat (the seat FMU carries m_s) and the cushion-only seat of the test vehicles
    // (m_s moves with the floor: the ride FMU carries it as seat.floor_mass).
    for suspended in [true, false] {
        coupled_case(suspended);
    }
}

fn coupled_case(suspended: bool) {
    let (k_s, c_s) = (8.0e3, 600.0);
    let mut ride = RideFmu::new(6, 12);
    let mut seat = SeatFmu::default();
    ride.seat_floor_mass = if suspended { 0.0 } else { seat.params.m_s };
    ride.initialize(0.0).unwrap();
    let p = ride.p.clone();
    seat.params.configuration = if suspended { 1 } else { 0 };
    seat.params.k_s = k_s;
    seat.params.c_s = c_s;
    seat.params.f_s = 0.0;
    seat.params.delta_s = 1.0; // no end stops within the motion
    seat.initialize(0.0).unwrap();
    let sl = SeatLinear { m_s: seat.params.m_s, m_h: seat.params.m_h, k_s: suspended.then_some(k_s), c_s, k_h: seat.params.k_h, c_h: seat.params.c_h };
    let veh = Vehicle::assemble(&p, Variant::Dof12, Some(&sl)).unwrap();
    let (f, amp, h) = (2.5, 0.005, 5e-4);
    let w = 2.0 * PI * f;
    let speed = 10.0 / 3.6;
    let tau = veh.wheelbase / speed;
    let (mut ts, mut zh) = (Vec::new(), Vec::new());
    let n = (30.0 / h) as usize;
    for k in 0..n {
        let t = k as f64 * h;
        ride.set_input(input("drum.z"), amp * (w * t).sin());
        ride.set_input(input("drum.v"), amp * w * (w * t).cos());
        ride.set_input(input("rear.z"), amp * (w * (t - tau)).sin());
        ride.set_input(input("rear.v"), amp * w * (w * (t - tau)).cos());
        // Gauss-Seidel: the seat force of the seat's current state drives the ride step, then the
        // seat follows the floor at the new time.
        ride.set_input(input("seat.force"), get(&seat, "seat.force"));
        if t >= 20.0 {
            ts.push(t);
            zh.push(get(&seat, "operator.z"));
        }
        ride.do_step(t, h).unwrap();
        seat.set_floor(get(&ride, "floor.z"), get(&ride, "floor.v"));
        seat.do_step(t, h).unwrap();
    }
    // Least-squares complex amplitude of the occupant displacement.
    let (mut a, mut b, mut ss, mut cc, mut sc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (&t, &y) in ts.iter().zip(&zh) {
        let (s, c) = (w * t).sin_cos();
        ss += s * s;
        cc += c * c;
        sc += s * c;
        a += y * s;
        b += y * c;
    }
    let det = ss * cc - sc * sc;
    let got = Complex::new((a * cc - b * sc) / det, (b * ss - a * sc) / det);
    let want = veh.sensor_frf_travel("seat.z", w, veh.wheelbase, speed).unwrap() * amp;
    let err = (got - want).norm() / want.norm();
    eprintln!("seat port coupling error (suspended: {suspended}) {:.3}%", 100.0 * err);
    assert!(err < 0.01, "co-simulation {got} vs assembled FRF {want}: {:.2}%", 100.0 * err);
}
