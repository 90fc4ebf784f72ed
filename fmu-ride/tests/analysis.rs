//! The frequency-domain library: closed-form limits, the matrix form of Eqs 4.12-4.13 and 4.17,
//! the terrain PSD of Eqs 4.1-4.3 and the band rms of Eq 5.1.

use fmu_ride::analysis::{SeatLinear, Vehicle, track_psd};
use fmu_ride::assembly::Variant;
use fmu_ride::params::{Machine, RideParams};
use nalgebra::{Complex, Matrix2, Vector2};
use std::f64::consts::PI;

fn vehicle(m: Machine, v: Variant) -> (RideParams, Vehicle) {
    let p = RideParams::for_machine(m).unwrap();
    let s = SeatLinear::for_machine(m).unwrap();
    let veh = Vehicle::assemble(&p, v, Some(&s)).unwrap();
    (p, veh)
}

#[test]
fn quasi_static_frf_is_rigid_body_kinematics() {
    for v in [Variant::Dof2, Variant::Dof7, Variant::Dof12] {
        let (p, veh) = vehicle(Machine::FourCyl, v);
        let wb = p.l_d + p.l_t;
        let w = 1e-4;
        // Both contacts in phase (infinite speed): pure heave.
        let h = veh.sensor_frf_travel("cab.z", w, wb, 1e9).unwrap();
        assert!((h - 1.0).norm() < 1e-6);
        if v == Variant::Dof12 {
            continue; // one contact alone also strains the longitudinal springs (Eq 2.15)
        }
        // Drum input alone: rotation about the rear contact.
        let z = veh.sensor_frf("body.z", 0, w).unwrap();
        let phi = veh.sensor_frf("body.phi", 0, w).unwrap();
        assert!((z - p.l_t / wb).norm() < 1e-6, "{v:?} {z}");
        assert!((phi + 1.0 / wb).norm() < 1e-6, "{v:?} {phi}");
        if v != Variant::Dof2 {
            let zh = veh.sensor_frf("seat.z", 0, w).unwrap();
            assert!((zh - (p.l_c + p.l_s + p.l_t) / wb).norm() < 1e-6, "{v:?} seat {zh}");
        }
    }
}

/// Eq 4.17 in its matrix form, diag(H* S0 H'), with S0 of Eq 4.12, equals the library's scalar
/// form |H_f + H_r e^{-jwt}|^2 S_g.
#[test]
fn psd_equals_the_matrix_form_of_eqs_4_12_to_4_17() {
    let (p, veh) = vehicle(Machine::SixCyl, Variant::Dof12);
    let wb = p.l_d + p.l_t;
    let v = 10.0 / 3.6;
    let tau = wb / v;
    let s = track_psd(4.0e-4, 3.0, 4.0, v);
    for f in [0.7, 1.65, 3.3, 4.85, 6.1, 11.0, 17.0] {
        let w = 2.0 * PI * f;
        for sensor in ["seat.z", "cab.phi", "ff.z", "cab.x", "axle.z"] {
            let hf = veh.sensor_frf(sensor, 0, w).unwrap() * Complex::new(-w * w, 0.0);
            let hr = veh.sensor_frf(sensor, 1, w).unwrap() * Complex::new(-w * w, 0.0);
            let h = Vector2::new(hf, hr);
            let e = Complex::from_polar(1.0, -w * tau);
            let s0 = Matrix2::new(Complex::new(1.0, 0.0), e, e.conj(), Complex::new(1.0, 0.0)) * Complex::new(s(f), 0.0);
            let full = (h.map(|c| c.conj()).transpose() * s0 * h)[(0, 0)];
            let lib = veh.accel_psd(sensor, f, wb, v, &s).unwrap();
            assert!(full.im.abs() < 1e-9 * full.re.abs().max(1e-30), "a PSD is real");
            assert!((full.re / lib - 1.0).abs() < 1e-9, "{sensor} {f} Hz: {} vs {lib}", full.re);
        }
    }
}

#[test]
fn track_psd_follows_eqs_4_1_to_4_3() {
    let v = 2.0;
    let s = track_psd(4.0e-4, 3.0, 4.0, v);
    let om0 = 1.0 / (2.0 * PI);
    // At Omega_0 the temporal PSD is S_g(Omega_0) / v; slopes N1 below, N2 above.
    assert!((s(om0 * v) - 4.0e-4 / v).abs() < 1e-15);
    assert!((s(0.5 * om0 * v) / s(om0 * v) - 2f64.powi(3)).abs() < 1e-9);
    assert!((s(2.0 * om0 * v) / s(om0 * v) - 2f64.powi(-4)).abs() < 1e-9);
}

/// Eq 5.1 by the library's log-grid Simpson rule equals a dense linear-grid trapezoid sum.
#[test]
fn band_rms_agrees_with_an_independent_quadrature() {
    let (p, veh) = vehicle(Machine::FourCyl, Variant::Dof7);
    let wb = p.l_d + p.l_t;
    let v = 10.0 / 3.6;
    let s = track_psd(4.0e-4, 3.0, 4.0, v);
    let lib = veh.rms_band("cab.z", 0.5, 20.0, wb, v, &s, 4000).unwrap();
    let n = 200_000;
    let df = 19.5 / n as f64;
    let mut sum = 0.0;
    for i in 0..=n {
        let f = 0.5 + i as f64 * df;
        let g = veh.accel_psd("cab.z", f, wb, v, &s).unwrap();
        sum += if i == 0 || i == n { 0.5 * g } else { g };
    }
    let trap = (sum * df).sqrt();
    assert!((lib / trap - 1.0).abs() < 1e-4, "{lib} vs {trap}");
    assert!(veh.rms_band("cab.z", 5.0, 1.0, wb, v, &s, 100).is_err());
    assert!(veh.accel_psd("no.such", 1.0, wb, v, &s).unwrap_err().contains("unknown sensor"));
}

/// The thesis's off-c.g. sensors (Eq 4.16's R_sens) are rigid-body points: at the default layout
/// the IMUs are the c.g. outputs, and any offset adds the lever arm of the pitch.
#[test]
fn thesis_sensors_are_rigid_body_points_of_the_layout() {
    use fmu_ride::calibration::SensorLayout;
    let row = |veh: &Vehicle, n: &str| veh.sensor(n).unwrap().row.clone();
    for v in [Variant::Dof7, Variant::Dof12] {
        let (p, veh) = vehicle(Machine::SixCyl, v);
        for (thesis, ours) in [("thesis.z_b", "body.z"), ("thesis.x_b", "body.x"), ("thesis.z_c", "cab.z"), ("thesis.x_c", "cab.x")] {
            assert_eq!(row(&veh, thesis), row(&veh, ours), "{v:?} {thesis}");
        }
        let l = SensorLayout { body: (0.4, 0.3), platform: (-0.2, -0.25), pad_height: 0.5 };
        let moved = veh.clone().with_sensor_layout(&l);
        let (pb, pc) = (row(&veh, "body.phi"), row(&veh, "cab.phi"));
        // z = z_cg - X phi, x = x_cg + Y phi (the sign convention of point_row: pitch nose-down positive).
        assert!((row(&moved, "thesis.z_b") - (row(&veh, "body.z") - 0.4 * &pb)).amax() < 1e-12);
        assert!((row(&moved, "thesis.x_b") - (row(&veh, "body.x") + 0.3 * &pb)).amax() < 1e-12);
        assert!((row(&moved, "thesis.z_c") - (row(&veh, "cab.z") + 0.2 * &pc)).amax() < 1e-12);
        assert!((row(&moved, "thesis.x_c") - (row(&veh, "cab.x") - 0.25 * &pc)).amax() < 1e-12);
        // The seat pad moves fore-aft with the platform at pad_height above the floor (h_cm below the cab c.g.).
        assert!((row(&moved, "thesis.x_h") - (row(&veh, "cab.x") + (0.5 - p.h_cm) * &pc)).amax() < 1e-12);
        if v == Variant::Dof7 {
            // The 7-DOF model has no fore-aft coordinates: its fore-aft cells come from pitch alone.
            assert_eq!(row(&veh, "body.x").amax(), 0.0);
            // Its cab rides on mounts stiff fore-aft (Eq 2.5 has no x): the mount plane, h_c -
            // h_cm above the body c.g., follows the body pitch and the cab pivots about it (the
            // 12-DOF mount plane's motion in the limit of rigid shear mounts); the engine alike.
            let pe = row(&veh, "engine.phi");
            assert!((row(&veh, "cab.x") - ((p.h_c - p.h_cm) * &pb + p.h_cm * &pc)).amax() < 1e-12);
            assert!((row(&veh, "engine.x") - ((p.h_e - p.h_em) * &pb + p.h_em * &pe)).amax() < 1e-12);
            assert!((row(&veh, "floor.x") - (p.h_c - p.h_cm) * &pb).amax() < 1e-12, "the floor is the mount plane");
        }
    }
}
