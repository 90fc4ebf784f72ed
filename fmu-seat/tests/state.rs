//! A restored FMU state continues bit for bit (issue 13): the serialized state (postcard, as
//! fmi2SerializeFMUstate writes it) leaves out the cached exact steps, which are rebuilt from the
//! parameters and the step length alone.

use fmi2_slave::Model;
use fmu_seat::SeatFmu;
use fmu_seat::dynamics::Friction;
use fmu_seat::params::SeatParameters;
use std::f64::consts::PI;

const H: f64 = 1e-3;

/// Steps from step `from` to `to` under a 2 Hz, 20 mm floor; the bits of the state and of the
/// outputs after each step.
fn run(fmu: &mut SeatFmu, from: usize, to: usize) -> Vec<[u64; 7]> {
    let w = 2.0 * PI * 2.0;
    (from..to)
        .map(|i| {
            let t = i as f64 * H;
            fmu.set_floor(0.02 * (w * t).sin(), 0.02 * w * (w * t).cos());
            fmu.do_step(t, H).unwrap();
            let y = fmu.seat.y;
            [y[0], y[1], y[2], y[3], fmu.force(), fmu.operator_acceleration(), fmu.seat_acceleration()].map(f64::to_bits)
        })
        .collect()
}

#[test]
fn serialized_state_continues_bit_for_bit_with_the_cache_cold() {
    // No friction (the exact step and its cache), friction caught mid-slip (the integrator and
    // its step-size guess), cushion only (the exact step).
    for (configuration, f_s) in [(2, 0.0), (2, 40.0), (0, 0.0)] {
        let mut a = SeatFmu::default();
        a.params = SeatParameters { configuration, f_s, delta_s: 0.2, ..SeatParameters::default() };
        a.set_floor(0.0, 0.02 * 2.0 * PI * 2.0);
        a.initialize(0.0).unwrap();
        let mut at = 700;
        run(&mut a, 0, at);
        if f_s > 0.0 {
            while !matches!(a.seat.friction, Friction::Slip(d) if d != 0) {
                run(&mut a, at, at + 1);
                at += 1;
            }
        }
        let bytes = postcard::to_allocvec(&a).unwrap();
        let mut copy = a.clone();
        let mut restored: SeatFmu = postcard::from_bytes(&bytes).unwrap();
        let uninterrupted = run(&mut a, at, at + 800);
        assert_eq!(run(&mut copy, at, at + 800), uninterrupted, "configuration {configuration}, f_s {f_s}: get/set state");
        assert_eq!(run(&mut restored, at, at + 800), uninterrupted, "configuration {configuration}, f_s {f_s}: serialized state (cache cold)");
    }
}
