//! The FMU model in-process: sine response against the frequency-domain library (two
//! independent paths), static equilibrium, energy conservation, step independence, errors.

use fmi2_slave::{Model, StepError};
use fmu_ride::analysis::Vehicle;
use fmu_ride::assembly::Variant;
use fmu_ride::fmu::{INPUTS, RideFmu};
use fmu_ride::params::PARAMS;
use nalgebra::Complex;
use std::f64::consts::PI;

fn var(m: &RideFmu, name: &str) -> f64 {
    let vars = RideFmu::variables();
    let v = vars.iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no variable {name}"));
    v.value_f64(m)
}

fn input(name: &str) -> usize {
    INPUTS.iter().position(|n| *n == name).unwrap()
}

/// Least-squares amplitude and phase (complex amplitude Y with y = Im(Y e^{jwt})) of samples.
fn fit_sine(t: &[f64], y: &[f64], w: f64) -> Complex<f64> {
    let (mut ss, mut sc, mut cc, mut ys, mut yc) = (0.0, 0.0, 0.0, 0.0, 0.0);
    for (&t, &y) in t.iter().zip(y) {
        let (s, c) = (w * t).sin_cos();
        ss += s * s;
        sc += s * c;
        cc += c * c;
        ys += y * s;
        yc += y * c;
    }
    // y = a sin + b cos = Im((a + j b) e^{jwt}).
    let det = ss * cc - sc * sc;
    let a = (ys * cc - yc * sc) / det;
    let b = (yc * ss - ys * sc) / det;
    Complex::new(a, b)
}

#[test]
fn sine_response_equals_the_frf_in_amplitude_and_phase() {
    let speed = 10.0 / 3.6;
    let amp = 0.01;
    let h = 1e-3;
    // (machine, dof, axle suspension): the last case has the wheel DOF z_w on k_a, c_a (Eq 2.14).
    for (machine, dof, axle) in [(6, 12, false), (4, 7, false), (6, 2, false), (4, 12, true)] {
        let new = || {
            let mut m = RideFmu::new(machine, dof);
            // The chassis alone, as the library's vehicle without a seat.
            m.seat_floor_mass = 0.0;
            if axle {
                m.set_param("axle_suspension", 1.0).unwrap();
            }
            m
        };
        let mut fmu = new();
        fmu.initialize(0.0).unwrap();
        let p = fmu.p.clone();
        let wheelbase = p.l_d + p.l_t;
        let tau = wheelbase / speed;
        // The thesis's sensors where the FMU places them (its sensor.* parameters).
        let veh = Vehicle::assemble(&p, Variant::from_dof(dof).unwrap(), None).unwrap().with_sensor_layout(&fmu.layout);
        for f in [1.3, 4.5, 9.0] {
            let w = 2.0 * PI * f;
            let mut fmu = new();
            fmu.initialize(0.0).unwrap();
            let outs = ["body.z.a", "cab.phi.a", "floor.z", "ff.x.a", "drum_mount.force", "sensor.body.z.a", "sensor.pad.x.a"];
            let mut rec: Vec<Vec<f64>> = vec![Vec::new(); outs.len()];
            let mut ts = Vec::new();
            // 40 s: the slowest mode (zeta ~0.04 at 1.6 Hz) has decayed by e^-16 after 40 s - 10 s.
            let n = (40.0 / h) as usize;
            let vars = RideFmu::variables();
            let getters: Vec<_> = outs.iter().map(|o| vars.iter().find(|v| v.name == *o).unwrap()).collect();
            for k in 0..n {
                let t = k as f64 * h;
                fmu.set_input(input("drum.z"), amp * (w * t).sin());
                fmu.set_input(input("drum.v"), amp * w * (w * t).cos());
                fmu.set_input(input("rear.z"), amp * (w * (t - tau)).sin());
                fmu.set_input(input("rear.v"), amp * w * (w * (t - tau)).cos());
                if t >= 30.0 {
                    ts.push(t);
                    for (i, g) in getters.iter().enumerate() {
                        rec[i].push(g.value_f64(&fmu));
                    }
                }
                fmu.do_step(t, h).unwrap();
            }
            let jw = Complex::new(0.0, w);
            let drum = veh.model.springs.iter().find(|s| s.name == "drum mounts z").unwrap();
            let expect = [
                jw * jw * veh.sensor_frf_travel("body.z", w, wheelbase, speed).unwrap() * amp,
                jw * jw * veh.sensor_frf_travel("cab.phi", w, wheelbase, speed).unwrap() * amp,
                veh.sensor_frf_travel("floor.z", w, wheelbase, speed).unwrap() * amp,
                jw * jw * veh.sensor_frf_travel("ff.x", w, wheelbase, speed).unwrap() * amp,
                (Complex::new(drum.k, w * drum.c)) * (veh.sensor_frf_travel("ff.z", w, wheelbase, speed).unwrap() - 1.0) * amp,
                jw * jw * veh.sensor_frf_travel("thesis.z_b", w, wheelbase, speed).unwrap() * amp,
                jw * jw * veh.sensor_frf_travel("thesis.x_h", w, wheelbase, speed).unwrap() * amp,
            ];
            for (i, o) in outs.iter().enumerate() {
                let got = fit_sine(&ts, &rec[i], w);
                let want = expect[i];
                if dof != 12 && *o == "ff.x.a" && want.norm() < 1e-12 {
                    continue;
                }
                let err = (got - want).norm() / want.norm();
                eprintln!("machine {machine} dof {dof} {f} Hz {o}: err {:.4}%", 100.0 * err);
                assert!(err < 0.005, "machine {machine} dof {dof} {f} Hz {o}: fmu {got} vs frf {want} (|err| {:.3}%)", 100.0 * err);
                assert!((got.norm() / want.norm() - 1.0).abs() < 0.005 && (got / want).arg().abs() < 0.005, "{o} amplitude/phase");
            }
        }
    }
}

#[test]
fn static_equilibrium_for_held_inputs() {
    for dof in [2, 7, 12] {
        // Both contacts raised alike: a rigid heave, no spring deflects.
        let mut fmu = RideFmu::new(6, dof);
        fmu.seat_floor_mass = 0.0; // the lever rule below counts the chassis masses
        let lift = 0.03;
        fmu.set_input(input("drum.z"), lift);
        fmu.set_input(input("rear.z"), lift);
        fmu.initialize(0.0).unwrap();
        let close = |a: f64, b: f64, what: &str| assert!((a - b).abs() < 1e-12, "dof {dof} {what}: {a} vs {b}");
        for o in ["body.z.d", "ff.z.d", "axle.z.d", "cab.z.d", "engine.z.d", "floor.z"] {
            close(var(&fmu, o), lift, o);
        }
        for o in ["body.phi.d", "cab.phi.d", "engine.phi.d", "body.x.d", "cab.x.d", "floor.x.d"] {
            close(var(&fmu, o), 0.0, o);
        }
        // An equilibrium is a fixed point of the step and has no acceleration or mount force.
        for k in 0..500 {
            fmu.do_step(k as f64 * 0.002, 0.002).unwrap();
        }
        close(var(&fmu, "floor.z"), lift, "floor.z after 1 s");
        close(var(&fmu, "body.z.a"), 0.0, "body.z.a");
        close(var(&fmu, "cab.phi.a"), 0.0, "cab.phi.a");
        assert!(var(&fmu, "drum_mount.force").abs() < 1e-6, "drum mount force {}", var(&fmu, "drum_mount.force"));
        let p = fmu.p.clone();
        let (mass, moment) = if dof == 2 { (p.m_b + p.m_e + p.m_c, -p.m_e * p.l_e + p.m_c * p.l_c) } else { (p.m_b + p.m_e + p.m_c + p.m_w, -p.m_e * p.l_e + p.m_c * p.l_c - p.m_w * p.l_t) };
        let w = mass * 9.81;
        let tire = w * (p.l_d - moment / mass) / (p.l_d + p.l_t);
        assert!((var(&fmu, "static.rear_tire_load") / tire - 1.0).abs() < 1e-9, "lever rule");
        assert!((var(&fmu, "static.drum_mount_load") + var(&fmu, "static.rear_tire_load") - w).abs() < 1e-6 * w);

        if dof == 12 {
            continue; // Raising one contact also strains the longitudinal springs (Eq 2.15).
        }
        // Only the drum raised: the vertical-only models rotate rigidly about the rear contact.
        let mut fmu = RideFmu::new(6, dof);
        fmu.set_input(input("drum.z"), lift);
        fmu.initialize(0.0).unwrap();
        let wb = p.l_d + p.l_t;
        let rigid = |x: f64| lift * (x + p.l_t) / wb;
        close(var(&fmu, "body.z.d"), rigid(0.0), "body.z");
        close(var(&fmu, "body.phi.d"), -lift / wb, "body.phi");
        close(var(&fmu, "axle.z.d"), 0.0, "axle.z");
        close(var(&fmu, "floor.z"), rigid(p.l_c + p.l_s), "floor.z");
        if dof == 7 {
            close(var(&fmu, "cab.z.d"), rigid(p.l_c), "cab.z");
            close(var(&fmu, "engine.z.d"), rigid(-p.l_e), "engine.z");
            close(var(&fmu, "cab.phi.d"), -lift / wb, "cab.phi");
        }
        for k in 0..100 {
            fmu.do_step(k as f64 * 0.01, 0.01).unwrap();
        }
        close(var(&fmu, "floor.z"), rigid(p.l_c + p.l_s), "floor.z after 1 s");
    }
}

#[test]
fn static_seat_force_deflection_equals_the_frf_at_zero_frequency() {
    let mut fmu = RideFmu::new(4, 7);
    fmu.set_input(input("seat.force"), -600.0);
    fmu.initialize(0.0).unwrap();
    let veh = Vehicle::assemble(&fmu.p, Variant::Dof7, None).unwrap();
    let want = veh.sensor_frf("floor.z", 4, 0.0).unwrap().re * -600.0;
    let got = var(&fmu, "floor.z");
    assert!((got / want - 1.0).abs() < 1e-9, "{got} vs {want}");
    assert!(got < 0.0, "a downward seat force lowers the floor");
}

#[test]
fn energy_is_conserved_without_damping() {
    let mut fmu = RideFmu::new(6, 12);
    for (name, ..) in PARAMS {
        if name.starts_with("c_") {
            fmu.set_param(name, 0.0).unwrap();
        }
    }
    fmu.initialize(0.0).unwrap();
    let h = 0.005;
    // Excite with an engine moment and a seat force pulse, then let it ring.
    fmu.set_input(input("engine.moment"), 2000.0);
    fmu.set_input(input("seat.force"), 500.0);
    for k in 0..20 {
        fmu.do_step(k as f64 * h, h).unwrap();
    }
    fmu.set_input(input("engine.moment"), 0.0);
    fmu.set_input(input("seat.force"), 0.0);
    let e0 = fmu.energy();
    assert!(e0 > 1e-3, "the pulse put energy in: {e0}");
    let mut emin = e0;
    let mut emax = e0;
    for k in 20..4020 {
        fmu.do_step(k as f64 * h, h).unwrap();
        let e = fmu.energy();
        emin = emin.min(e);
        emax = emax.max(e);
    }
    assert!((emax - emin) / e0 < 1e-9, "energy drift {:.3e} of {e0}", (emax - emin) / e0);
    // With the nominal damping the same pulse decays.
    let mut damped = RideFmu::new(6, 12);
    damped.initialize(0.0).unwrap();
    damped.set_input(input("engine.moment"), 2000.0);
    for k in 0..20 {
        damped.do_step(k as f64 * h, h).unwrap();
    }
    damped.set_input(input("engine.moment"), 0.0);
    let d0 = damped.energy();
    for k in 20..2020 {
        damped.do_step(k as f64 * h, h).unwrap();
    }
    assert!(damped.energy() < 1e-3 * d0);
}

#[test]
fn constant_inputs_give_step_independent_results() {
    let run = |h: f64| {
        let mut fmu = RideFmu::new(6, 12);
        fmu.initialize(0.0).unwrap();
        fmu.set_input(input("engine.moment"), 1500.0);
        fmu.set_input(input("rear.z"), 0.01);
        let n = (2.0 / h).round() as usize;
        for k in 0..n {
            fmu.do_step(k as f64 * h, h).unwrap();
        }
        ["body.z.d", "cab.phi.v", "floor.z", "engine.phi.a", "drum_mount.force"].map(|o| var(&fmu, o))
    };
    let a = run(1e-3);
    for h in [0.01, 0.1, 0.25] {
        let b = run(h);
        for (x, y) in a.iter().zip(&b) {
            assert!((x - y).abs() <= 1e-9 * x.abs().max(1e-6), "h = {h}: {x} vs {y}");
        }
    }
}

#[test]
fn ramp_input_with_rate_is_integrated_exactly() {
    // A terrain ramp z = s t at both contacts is followed by the rigid vehicle after the
    // transient; the first-order hold makes the result independent of the step.
    let run = |h: f64| {
        let mut fmu = RideFmu::new(4, 12);
        fmu.initialize(0.0).unwrap();
        let s = 0.02;
        let n = (3.0 / h).round() as usize;
        for k in 0..n {
            let t = k as f64 * h;
            for (z, v) in [("drum.z", "drum.v"), ("rear.z", "rear.v")] {
                fmu.set_input(input(z), s * t);
                fmu.set_input(input(v), s);
            }
            fmu.do_step(t, h).unwrap();
        }
        var(&fmu, "cab.z.d")
    };
    let a = run(1e-3);
    let b = run(0.05);
    assert!((a - b).abs() < 1e-10, "{a} vs {b}");
}

#[test]
fn bad_parameters_are_named_errors() {
    let mut m = RideFmu::new(5, 12);
    let e = m.initialize(0.0).unwrap_err();
    assert!(e.contains("machine") && e.contains("4 or 6"), "{e}");
    let mut m = RideFmu::new(6, 3);
    let e = m.initialize(0.0).unwrap_err();
    assert!(e.contains("dof") && e.contains("2, 7 or 12"), "{e}");
    let mut m = RideFmu::new(6, 12);
    m.set_param("k_d_z", -5.0).unwrap();
    let e = m.initialize(0.0).unwrap_err();
    assert!(e.contains("k_d_z") && e.contains("range"), "{e}");
    let mut m = RideFmu::new(6, 7);
    m.set_param("m_b", f64::NAN).unwrap();
    let e = m.initialize(0.0).unwrap_err();
    assert!(e.contains("m_b"), "{e}");
    let mut m = RideFmu::new(6, 7);
    m.set_param("axle_suspension", 0.5).unwrap();
    assert!(m.initialize(0.0).unwrap_err().contains("axle_suspension"));
    let mut m = RideFmu::new(6, 7);
    m.input_hold = 3;
    assert!(m.initialize(0.0).unwrap_err().contains("input_hold"));
    let mut m = RideFmu::new(6, 7);
    m.initialize(0.0).unwrap();
    assert!(matches!(m.do_step(0.0, f64::NAN), Err(StepError::Error(_))));
    assert!(matches!(m.do_step(0.0, 0.0), Err(StepError::Error(_))));
    let mut fresh = RideFmu::default();
    assert!(matches!(fresh.do_step(0.0, 0.01), Err(StepError::Error(_))));
}

#[test]
fn set_parameters_survive_a_change_of_machine_and_start_values_follow_it() {
    let mut m = RideFmu::default();
    assert_eq!(m.machine, 6);
    assert_eq!(var(&m, "m_b"), 6100.0);
    m.set_param("k_t_z", 4.0e5).unwrap();
    m.set_machine(4);
    assert_eq!(var(&m, "m_b"), 5700.0, "start values follow the machine");
    assert_eq!(var(&m, "k_t_z"), 4.0e5, "an explicitly set value is kept");
}

#[test]
fn variable_table_gives_a_valid_model_description() {
    let xml = fmi2_slave::description::model_description::<RideFmu>().unwrap();
    for name in ["drum.z", "drum.v", "rear.z", "rear.v", "seat.force", "engine.moment", "floor.z", "floor.v", "drum_mount.force", "body.phi.a", "cab.x.a", "ff.z.a", "axle.z.a", "machine", "dof", "k_d_z"] {
        assert!(xml.contains(&format!("name=\"{name}\"")), "{name} missing");
    }
}

/// The static loads count the seat frame carried at the floor in every variant.
#[test]
fn static_loads_include_the_seat_floor_mass() {
    for dof in [2, 7, 12] {
        let mut a = RideFmu::new(4, dof);
        a.seat_floor_mass = 0.0;
        a.initialize(0.0).unwrap();
        let mut b = RideFmu::new(4, dof);
        b.seat_floor_mass = 10.0;
        b.initialize(0.0).unwrap();
        let total = |m: &RideFmu| var(m, "static.drum_mount_load") + var(m, "static.rear_tire_load");
        assert!((total(&b) - total(&a) - 10.0 * 9.81).abs() < 1e-6, "dof {dof}: {} vs {}", total(&b), total(&a));
    }
}

/// The body IMU's offsets are calibrated per machine (from its own body c.g.): switching
/// `machine` switches them, as it switches the data set, and an offset set explicitly survives
/// the switch in either order of setting.
#[test]
fn the_sensor_layout_follows_the_machine_and_explicit_offsets_survive() {
    use fmi2_slave::variable::Access;
    use fmu_ride::calibration::SensorLayout;
    use fmu_ride::params::Machine;
    let set = |m: &mut RideFmu, name: &str, x: f64| {
        let vars = RideFmu::variables();
        match vars.iter().find(|v| v.name == name).unwrap().access {
            Access::Real { set: Some(set), .. } => set(m, x),
            Access::Integer { set: Some(set), .. } => set(m, x as i32),
            _ => panic!("{name} is not settable"),
        }
    };
    let (four, six) = (SensorLayout::committed(Machine::FourCyl).unwrap(), SensorLayout::committed(Machine::SixCyl).unwrap());
    assert_ne!(four.body, six.body, "the committed calibration places the body IMU per machine");
    let mut m = RideFmu::default();
    assert_eq!(m.layout, six);
    set(&mut m, "machine", 4.0);
    assert_eq!(m.layout, four);
    assert_eq!(var(&m, "sensor.body.x_offset"), four.body.0);
    set(&mut m, "sensor.body.z_offset", 0.123);
    set(&mut m, "machine", 6.0);
    assert_eq!((m.layout.body.0, m.layout.body.1, m.layout.platform, m.layout.pad_height), (six.body.0, 0.123, six.platform, six.pad_height));
}
