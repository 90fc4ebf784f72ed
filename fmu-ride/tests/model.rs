//! Parameters, assembly and modal analysis against closed forms, the thesis's equations and
//! its published tables.

use fmu_ride::analysis::{SeatLinear, Vehicle};
use fmu_ride::assembly::{Coord, LinearModel, Variant};
use fmu_ride::identify::{self, LABELS, Targets};
use fmu_ride::modal;
use fmu_ride::params::{DataFile, Machine, PARAMS, RideParams};
use std::f64::consts::PI;
use std::path::PathBuf;

fn shared_reference() -> toml::Table {
    // The project's transcription of the thesis (reference/README.md).
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../reference/thesis-tables.toml");
    let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("the thesis reference {} is required: {e}", path.display()));
    toml::from_str(&text).expect("thesis-tables.toml parses")
}

#[test]
fn every_data_value_has_a_source_and_is_valid() {
    for m in Machine::all() {
        let d = DataFile::load(m).unwrap();
        for (name, e) in d.ride.iter().chain(d.seat.iter()) {
            assert!(e.source.trim().len() > 8, "{}: {name} needs a source", m.key());
            assert!(e.value.is_finite(), "{}: {name}", m.key());
        }
        assert_eq!(d.ride.len(), PARAMS.len(), "{}: every ride parameter is in the data file", m.key());
        d.ride_params().unwrap().validate().unwrap();
        for (name, e) in &d.ride {
            if e.source.starts_with("initial guess") {
                panic!("{}: {name} is still an initial guess", m.key());
            }
        }
    }
}

#[test]
fn table_4_1_values_equal_the_shared_transcription() {
    let r = shared_reference();
    let map = [
        ("m_b", "m_b"), ("m_e", "m_e"), ("m_c", "m_c"), ("m_w", "m_w"), ("i_b", "I_b"), ("i_e", "I_e"), ("i_c", "I_c"),
        ("c_d_z", "c_d_z"), ("c_t_z", "c_t_z"), ("k_d_z", "k_d_z"), ("k_t_z", "k_t_z"), ("k_ef_z", "k_ef_z"), ("k_er_z", "k_er_z"),
        ("k_cf_z", "k_cf_z"), ("k_cr_z", "k_cr_z"), ("h_d", "h_d"), ("h_t", "h_t"), ("l_d", "l_d"), ("l_t", "l_t"), ("l_e", "l_e"),
        ("l_c", "l_c"), ("l_s", "l_s"),
    ];
    for m in Machine::all() {
        let v = &r["vehicle"][m.key()];
        let d = DataFile::load(m).unwrap();
        for (ours, theirs) in map {
            let e = &d.ride[ours];
            let want = v[theirs].as_float().unwrap();
            assert_eq!(e.value, want, "{}: {ours}", m.key());
            assert!(e.source.contains("Table 4-1"), "{}: {ours} source {}", m.key(), e.source);
        }
        assert_eq!(d.seat["m_s"].value, v["m_s"].as_float().unwrap());
        assert_eq!(d.seat["m_h"].value, v["m_h"].as_float().unwrap());
        assert_eq!(d.seat["k_h_printed"].value, v["k_h_z"].as_float().unwrap());
        assert_eq!(v["k_a_z"].as_str(), Some("infinite"));
        assert_eq!(d.ride["axle_suspension"].value, 0.0, "Table 4-1: k_a infinite, the axle is bolted");
    }
}

#[test]
fn targets_equal_shared_reference() {
    let r = shared_reference();
    let f = &r["frequencies"];
    let modes: Vec<&str> = f["modes"].as_array().unwrap().iter().map(|v| v.as_str().unwrap()).collect();
    assert_eq!(modes, LABELS.iter().map(|c| c.name()).collect::<Vec<_>>());
    for m in Machine::all() {
        let t = Targets::load(m).unwrap();
        for (key, ours) in [("model_7dof", &t.dof7), ("model_12dof", &t.dof12)] {
            let theirs: Vec<f64> = f[m.key()][key].as_array().unwrap().iter().map(|v| v.as_float().unwrap()).collect();
            assert_eq!(theirs.len(), ours.len());
            for (a, b) in theirs.iter().zip(ours.iter()) {
                assert!(a == b || (a.is_nan() && b.is_nan()), "{} {key}: {a} vs {b}", m.key());
            }
        }
    }
}

fn p6() -> RideParams {
    RideParams::for_machine(Machine::SixCyl).unwrap()
}

/// The 7-DOF stiffness matrix entries written out by hand from Eqs 2.4-2.7 (independent of the
/// element assembly).
#[test]
fn seven_dof_stiffness_matches_eqs_2_5_to_2_7() {
    let p = p6();
    let m = LinearModel::chassis(&p, Variant::Dof7).unwrap();
    let i = |c| m.index(c).unwrap();
    let k = |a, b| m.k[(i(a), i(b))];
    let (ef, er, cf, cr) = (p.k_ef_z, p.k_er_z, p.k_cf_z, p.k_cr_z);
    let close = |a: f64, b: f64| assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "{a} vs {b}");
    close(k(Coord::Zb, Coord::Zb), p.k_d_z + p.k_t_z + ef + er + cf + cr);
    // d/dphi_b of the body z equation: -k_d l_d + k_t l_t + k_ef (l_e - l_ef) + k_er (l_e + l_er) - k_cf (l_c + l_cf) - k_cr (l_c - l_cr)
    close(k(Coord::Zb, Coord::Pb), -p.k_d_z * p.l_d + p.k_t_z * p.l_t + ef * (p.l_e - p.l_ef) + er * (p.l_e + p.l_er) - cf * (p.l_c + p.l_cf) - cr * (p.l_c - p.l_cr));
    close(k(Coord::Pb, Coord::Pb), p.k_d_z * p.l_d.powi(2) + p.k_t_z * p.l_t.powi(2) + ef * (p.l_e - p.l_ef).powi(2) + er * (p.l_e + p.l_er).powi(2) + cf * (p.l_c + p.l_cf).powi(2) + cr * (p.l_c - p.l_cr).powi(2));
    close(k(Coord::Ze, Coord::Ze), ef + er);
    close(k(Coord::Ze, Coord::Pe), -ef * p.l_ef + er * p.l_er);
    close(k(Coord::Pe, Coord::Pe), ef * p.l_ef.powi(2) + er * p.l_er.powi(2));
    close(k(Coord::Ze, Coord::Zb), -(ef + er));
    close(k(Coord::Ze, Coord::Pb), -ef * (p.l_e - p.l_ef) - er * (p.l_e + p.l_er));
    close(k(Coord::Pe, Coord::Pb), ef * p.l_ef * (p.l_e - p.l_ef) - er * p.l_er * (p.l_e + p.l_er));
    close(k(Coord::Zc, Coord::Pb), cf * (p.l_c + p.l_cf) + cr * (p.l_c - p.l_cr));
    close(k(Coord::Pc, Coord::Pc), cf * p.l_cf.powi(2) + cr * p.l_cr.powi(2));
    // Symmetric, and the terrain forcing of Eq 2.4.
    assert!((&m.k - m.k.transpose()).amax() < 1e-6);
    close(m.k0[(i(Coord::Zb), 0)], p.k_d_z);
    close(m.k0[(i(Coord::Pb), 0)], -p.k_d_z * p.l_d);
    close(m.k0[(i(Coord::Pb), 1)], p.k_t_z * p.l_t);
    close(m.c0[(i(Coord::Zb), 1)], p.c_t_z);
    // Rear wheels bolted: m_w at the axle.
    close(m.m[(i(Coord::Zb), i(Coord::Zb))], p.m_b + p.m_w);
    close(m.m[(i(Coord::Pb), i(Coord::Pb))], p.i_b + p.m_w * p.l_t.powi(2));
}

/// 12-DOF longitudinal terms against Eqs 2.13, 2.15, 2.17-2.18 (x reversed, see assembly docs).
#[test]
fn twelve_dof_longitudinal_terms_match_eqs_2_15_to_2_18() {
    let p = p6();
    let m = LinearModel::chassis(&p, Variant::Dof12).unwrap();
    let i = |c| m.index(c).unwrap();
    let k = |a, b| m.k[(i(a), i(b))];
    let close = |a: f64, b: f64| assert!((a - b).abs() <= 1e-9 * b.abs().max(1.0), "{a} vs {b}");
    let (kex, kcx) = (p.k_ef_x + p.k_er_x, p.k_cf_x + p.k_cr_x);
    close(k(Coord::Xb, Coord::Xb), p.k_d_x + p.k_t_x + kex + kcx);
    close(m.m[(i(Coord::Xb), i(Coord::Xb))], p.m_b + p.m_w);
    // Thesis (x rearward): F_e^x = k_e^x [x_e + h_em phi_e - x_b + (h_e - h_em) phi_b]; with x -> -x
    // the x_e-phi_e entry changes sign, the phi-phi entries do not.
    close(k(Coord::Xe, Coord::Pe), -kex * p.h_em);
    close(k(Coord::Xe, Coord::Xb), -kex);
    close(k(Coord::Xe, Coord::Pb), -kex * (p.h_e - p.h_em));
    close(k(Coord::Pe, Coord::Pe), p.k_ef_z * p.l_ef.powi(2) + p.k_er_z * p.l_er.powi(2) + kex * p.h_em.powi(2));
    close(k(Coord::Pc, Coord::Pb), -p.k_cf_z * p.l_cf * (p.l_c + p.l_cf) + p.k_cr_z * p.l_cr * (p.l_c - p.l_cr) + kcx * p.h_cm * (p.h_c - p.h_cm));
    let pb = p.k_d_z * p.l_d.powi(2) + p.k_t_z * p.l_t.powi(2) + p.k_ef_z * (p.l_e - p.l_ef).powi(2) + p.k_er_z * (p.l_e + p.l_er).powi(2) + p.k_cf_z * (p.l_c + p.l_cf).powi(2) + p.k_cr_z * (p.l_c - p.l_cr).powi(2)
        + p.k_d_x * p.h_d.powi(2) + p.k_t_x * p.h_t.powi(2) + kex * (p.h_e - p.h_em).powi(2) + kcx * (p.h_c - p.h_cm).powi(2);
    close(k(Coord::Pb, Coord::Pb), pb);
    close(m.k0[(i(Coord::Xb), 2)], p.k_d_x);
    close(m.k0[(i(Coord::Pb), 3)], -p.k_t_x * p.h_t);
}

/// Undamped 2-DOF bounce-pitch frequencies in closed form (quadratic in w^2) equal the modal
/// analysis of the assembled model with damping removed.
#[test]
fn two_dof_matches_closed_form() {
    let mut p = p6();
    for n in ["c_d_z", "c_t_z"] {
        p.set(n, 0.0);
    }
    let m = LinearModel::chassis(&p, Variant::Dof2).unwrap();
    let modes = modal::modes(&m).unwrap();
    // Eqs 2.1-2.2.
    let ms = p.m_b + p.m_c + p.m_e;
    let lt_s = (p.m_b * p.l_t + p.m_c * (p.l_t + p.l_c) + p.m_e * (p.l_t - p.l_e)) / ms;
    let hb_s = (p.m_c * p.h_c + p.m_e * p.h_e) / ms; // h_b* - h_b
    let is = p.i_b + p.m_b * ((p.l_t - lt_s).powi(2) + hb_s.powi(2)) + p.i_c + p.m_c * ((p.l_t + p.l_c - lt_s).powi(2) + (p.h_c - hb_s).powi(2)) + p.i_e + p.m_e * ((lt_s - p.l_t + p.l_e).powi(2) + (p.h_e - hb_s).powi(2));
    let ld_s = p.l_d + p.l_t - lt_s;
    let (kd, kt) = (p.k_d_z, p.k_t_z);
    let (a, b, c) = ((kd + kt) / ms, (-kd * ld_s + kt * lt_s), (kd * ld_s.powi(2) + kt * lt_s.powi(2)) / is);
    let bb = b * b / (ms * is);
    let disc = ((a - c).powi(2) + 4.0 * bb).sqrt();
    let w1 = ((a + c - disc) / 2.0).sqrt() / (2.0 * PI);
    let w2 = ((a + c + disc) / 2.0).sqrt() / (2.0 * PI);
    assert!((modes[0].f_n / w1 - 1.0).abs() < 1e-9, "{} vs {w1}", modes[0].f_n);
    assert!((modes[1].f_n / w2 - 1.0).abs() < 1e-9, "{} vs {w2}", modes[1].f_n);
    assert!(modes[0].zeta.abs() < 1e-9);
}

/// A single damped oscillator: f_n = sqrt(k/m)/2pi and zeta = c / (2 sqrt(k m)) exactly (Eqs 4.6-4.7).
#[test]
fn modal_analysis_of_a_single_oscillator() {
    let p = p6();
    let mut m = LinearModel::chassis(&p, Variant::Dof7).unwrap();
    // A heavy occupant-like mass on a known spring on the floor: check only its own mode after
    // making the chassis very stiff would be indirect; instead build the seat on the 2-DOF-free
    // part: compare the cushion mode's undamped frequency in the limit of a rigid chassis.
    let n = m.n();
    m.k *= 1e6;
    m.k0 *= 1e6;
    let ih = m.add_coord(Coord::Zh, 50.0);
    let mut e = nalgebra::DVector::zeros(n + 1);
    e[ih] = 1.0;
    let floor = m.floor_row();
    m.add_spring("test", 2.0e4, 300.0, e - floor, nalgebra::DVector::zeros(4));
    let modes = modal::modes(&m).unwrap();
    let zh = modes.iter().find(|md| md.dominant == Coord::Zh).unwrap();
    let f = (2.0e4_f64 / 50.0).sqrt() / (2.0 * PI);
    let z = 300.0 / (2.0 * (2.0e4_f64 * 50.0).sqrt());
    assert!((zh.f_n / f - 1.0).abs() < 1e-4, "{} vs {f}", zh.f_n);
    assert!((zh.zeta / z - 1.0).abs() < 1e-3, "{} vs {z}", zh.zeta);
    assert!((zh.f_d - f * (1.0 - z * z).sqrt()).abs() < 1e-3);
}

/// Gravity loads on the drum mounts and tires equal the lever rule on the whole vehicle.
#[test]
fn static_loads_follow_the_lever_rule() {
    for mach in Machine::all() {
        let p = RideParams::for_machine(mach).unwrap();
        // The 12-DOF static loads are taken from the vertical model (the FMU does the same): its
        // longitudinal ground springs would otherwise react the gravity pitch, which a rolling
        // vehicle does not.
        for v in [Variant::Dof2, Variant::Dof7] {
            let m = LinearModel::chassis(&p, v).unwrap();
            let (_, f) = m.static_state(9.81).unwrap();
            let get = |n: &str| f.iter().find(|x| x.0 == n).unwrap().1;
            let (mass, moment) = match v {
                Variant::Dof2 => (p.m_b + p.m_e + p.m_c, -p.m_e * p.l_e + p.m_c * p.l_c),
                _ => (p.m_b + p.m_e + p.m_c + p.m_w, -p.m_e * p.l_e + p.m_c * p.l_c - p.m_w * p.l_t),
            };
            let x_cg = moment / mass;
            let w = mass * 9.81;
            let tire = w * (p.l_d - x_cg) / (p.l_d + p.l_t);
            let drum = w - tire;
            assert!((get("rear tires z") / tire - 1.0).abs() < 1e-9, "{v:?}: {} vs {tire}", get("rear tires z"));
            assert!((get("drum mounts z") / drum - 1.0).abs() < 1e-9, "{v:?}");
            if v != Variant::Dof2 {
                assert!((get("engine front z") + get("engine rear z") - p.m_e * 9.81).abs() < 1e-6 * w);
                assert!((get("cab front z") + get("cab rear z") - p.m_c * 9.81).abs() < 1e-6 * w);
            }
        }
    }
}

/// A bolted axle (constraint) equals the limit of a very stiff axle suspension.
#[test]
fn bolted_axle_is_the_stiff_suspension_limit() {
    let mut p = p6();
    let bolted = modal::modes(&LinearModel::chassis(&p, Variant::Dof12).unwrap()).unwrap();
    p.axle_suspension = 1.0;
    p.k_a_z = 1e10;
    p.c_a_z = 0.0;
    let stiff = modal::modes(&LinearModel::chassis(&p, Variant::Dof12).unwrap()).unwrap();
    assert_eq!(stiff.len(), bolted.len() + 1, "z_w adds one mode");
    for (a, b) in bolted.iter().zip(&stiff) {
        assert!((a.f_n / b.f_n - 1.0).abs() < 1e-4, "{} vs {}", a.f_n, b.f_n);
    }
    assert_eq!(stiff.last().unwrap().dominant, Coord::Zw);
}

/// Modes outside the 3% target, each with the largest deviation allowed and why (MODAL.md shows
/// every one). Every other mode of the 7- and 12-DOF vehicles of both machines must be within 3%
/// of Tables 4-2/4-3.
const EXCEPTIONS: &[(&str, Coord, &[Variant], f64, &str)] = &[
    ("4cyl", Coord::Ze, &[Variant::Dof7, Variant::Dof12], 0.08, "the engine group fitted alone reaches no better than +3.8% / +6.8% (MODAL.md group table); the calibration's own engine geometry (per machine) does not bring it lower either"),
    ("4cyl", Coord::Pe, &[Variant::Dof7, Variant::Dof12], 0.08, "the engine group fitted alone reaches no better than +5.7% / +5.4%"),
    ("6cyl", Coord::Zb, &[Variant::Dof12], 0.035, "the joint calibration trades it (identified -2.9%, calibrated -3.1%): its penalty from 2.5% costs less than the tables the cab geometry and sensor placement buy"),
];

#[test]
fn modal_targets_of_tables_4_2_and_4_3() {
    let mut report = String::new();
    let mut failures = Vec::new();
    for mach in Machine::all() {
        let t = Targets::load(mach).unwrap();
        for v in [Variant::Dof7, Variant::Dof12] {
            let veh = Vehicle::for_machine(mach, v).unwrap();
            let (rows, _) = identify::labelled_modes(&veh, t.for_variant(v)).unwrap();
            assert_eq!(rows.len(), if v == Variant::Dof7 { 7 } else { 10 });
            for r in rows {
                if !r.target.is_finite() {
                    continue;
                }
                report += &format!("{} {:?} {}: thesis {} ours {:.3} ({:+.1}%)\n", mach.key(), v, r.label.name(), r.target, r.mode.f_n, 100.0 * r.deviation);
                let limit = EXCEPTIONS.iter().find(|e| e.0 == mach.key() && e.1 == r.label && e.2.contains(&v)).map_or(0.03, |e| e.3);
                if r.deviation.abs() > limit {
                    failures.push(format!("{} {:?} {}: {:+.1}%", mach.key(), v, r.label.name(), 100.0 * r.deviation));
                }
            }
        }
    }
    println!("{report}");
    assert!(failures.is_empty(), "modes outside their limits: {failures:?}\n{report}");
    // The exceptions are real: each is indeed outside 3% (else it should be removed).
    for e in EXCEPTIONS {
        let m = if e.0 == "4cyl" { Machine::FourCyl } else { Machine::SixCyl };
        let t = Targets::load(m).unwrap();
        for v in e.2 {
            let veh = Vehicle::for_machine(m, *v).unwrap();
            let (rows, _) = identify::labelled_modes(&veh, t.for_variant(*v)).unwrap();
            let r = rows.iter().find(|r| r.label == e.1).unwrap();
            assert!(r.deviation.abs() > 0.03, "{} {:?} {} is within 3% now ({:+.1}%): drop the exception ({})", e.0, v, e.1.name(), 100.0 * r.deviation, e.4);
        }
    }
}

#[test]
fn two_dof_modes_near_1_6_and_4_8_hz() {
    let p = p6();
    let m = modal::modes(&LinearModel::chassis(&p, Variant::Dof2).unwrap()).unwrap();
    assert!((m[0].f_n / 1.6 - 1.0).abs() < 0.06, "{}", m[0].f_n);
    assert!((m[1].f_n / 4.8 - 1.0).abs() < 0.03, "{}", m[1].f_n);
}

#[test]
fn chain_bound_is_the_two_mass_closed_form() {
    // For the chain, w1^2 w2^2 = wc^2 wh^2 and w1^2 + w2^2 = wc^2 + (1 + mu) wh^2; the ratio is
    // smallest for wc^2 = (1 + mu) wh^2. Scan the stiffness ratio and compare.
    let (mh, mp) = (53.0, 360.0);
    let mu = mh / mp;
    let mut best = f64::INFINITY;
    for i in 0..20001 {
        let r = 10f64.powf(-4.0 + 8.0 * i as f64 / 20000.0); // wc^2 / wh^2 over 1e-4..1e4
        let s = r + 1.0 + mu;
        let pr = r;
        let d = (s * s - 4.0 * pr).sqrt();
        best = best.min(((s + d) / (s - d)).sqrt());
    }
    let b = identify::chain_min_ratio(mh, mp);
    assert!((best / b - 1.0).abs() < 1e-6, "{best} vs {b}");
    assert!(6.1 / 5.6 < b);
}

#[test]
fn seat_linear_cushion_adds_the_occupant_mode() {
    let p = p6();
    let s = SeatLinear::for_machine(Machine::SixCyl).unwrap();
    let veh = Vehicle::assemble(&p, Variant::Dof7, Some(&s)).unwrap();
    assert_eq!(veh.model.n(), 7);
    let sus = SeatLinear { k_s: Some(2.0e4), c_s: 500.0, ..s.clone() };
    let veh12 = Vehicle::assemble(&p, Variant::Dof12, Some(&sus)).unwrap();
    assert_eq!(veh12.model.n(), 11, "9 chassis + z_s + z_h");
    // Total mass in vertical translation: uniform lift of every vertical coordinate.
    let n = veh.model.n();
    let mut up = nalgebra::DVector::zeros(n);
    for c in [Coord::Zb, Coord::Ze, Coord::Zc, Coord::Zh] {
        up[veh.model.index(c).unwrap()] = 1.0;
    }
    let mass = (up.transpose() * &veh.model.m * &up)[(0, 0)];
    let want = p.m_b + p.m_w + p.m_e + p.m_c + s.m_s + s.m_h;
    assert!((mass / want - 1.0).abs() < 1e-12, "{mass} vs {want}");
    // A rigid lift together with both contacts deflects no spring: K up = K0 (1, 1, 0, 0).
    let w = nalgebra::DVector::from_vec(vec![1.0, 1.0, 0.0, 0.0]);
    assert!((&veh.model.k * &up - &veh.model.k0 * w).amax() < 1e-6);
}

/// MODAL.md shows the modes of the adopted and of the identified data (regenerate with identify-ride).
#[test]
fn modal_report_is_current() {
    let md = std::fs::read_to_string(PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("MODAL.md")).unwrap();
    for m in Machine::all() {
        for d in [DataFile::load(m).unwrap(), DataFile::identified(m).unwrap()] {
            let tables = identify::mode_tables(&d.ride_params().unwrap(), &SeatLinear::from_data(&d.seat_data().unwrap()), &Targets::load(m).unwrap()).unwrap().replace("### ", "#### ");
            assert!(md.contains(&tables), "MODAL.md is stale for {}: run identify-ride --report-only", m.key());
        }
    }
}

/// The adopted data is the identification with the committed calibration applied, and every
/// value the calibration changed says so; a bad calibration file is refused by name and range.
#[test]
fn adopted_data_is_identified_plus_calibration_with_provenance() {
    use fmu_ride::calibration::{Calibration, UNKNOWNS};
    let cal = Calibration::committed().unwrap();
    for m in Machine::all() {
        let (ident, adopted) = (DataFile::identified(m).unwrap(), DataFile::load(m).unwrap());
        let mut changed = 0;
        for (name, e) in adopted.ride.iter().chain(adopted.seat.iter()) {
            let before = ident.ride.get(name).or_else(|| ident.seat.get(name)).unwrap();
            if e.value != before.value {
                changed += 1;
                assert!(e.source.starts_with("calibrated by `harness reproduce --calibrate"), "{name}: {}", e.source);
            } else {
                assert_eq!(e.source, before.source, "{name}");
            }
        }
        assert!(changed >= 10, "{}: the calibration sets damping, longitudinal ratios, cab geometry and the cushion ({changed} changed)", m.key());
        let p = adopted.ride_params().unwrap();
        p.validate().unwrap();
        assert_eq!(p.k_cf_z, ident.ride["k_cf_z"].value, "Table 4-1 values are not calibrated");
    }
    let text = cal.to_toml("");
    assert_eq!(Calibration::parse(&text).unwrap(), cal, "the file format round-trips (values, provenance, the searches alone)");
    assert_eq!(cal.alone.iter().filter(|a| !a.modes_held).count(), 9, "every model table's search alone is recorded, with its point");
    assert_eq!(cal.alone.iter().filter(|a| a.modes_held).count(), 7, "and every rms table's with the modes held");
    let u = &UNKNOWNS[0];
    let bad = text.replace(&format!("{} = {{ value = {:?}", u.name, cal.x[0]), &format!("{} = {{ value = 9.0", u.name));
    let e = Calibration::parse(&bad).unwrap_err();
    assert!(e.contains(u.name) && e.contains(&format!("[{}, {}]", u.lo, u.hi)), "{e}");
    let e = Calibration::parse(&text.replace("[values]", "[values]\nzeta_typo = { value = 1.0 }")).unwrap_err();
    assert!(e.contains("zeta_typo"), "{e}");
}
