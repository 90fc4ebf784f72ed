//! `harness reproduce`: the report's figures are the libraries' figures (not copies), and the
//! section 6.2 statements are evaluated from the report's own cells.

use fmu_ride::analysis::Vehicle;
use fmu_ride::assembly::Variant;
use fmu_ride::params::Machine;
use reproduction::{tables::Inputs, thesis::Thesis};

fn inputs() -> Inputs {
    Inputs::load(Thesis::embedded().expect("reference/thesis-tables.toml")).unwrap()
}

#[test]
fn table_4_2_modes_are_the_modal_library_s() {
    let inp = inputs();
    let t = reproduction::tables::modes(&inp, Machine::FourCyl).unwrap();
    assert_eq!(t.id, "4-2");
    let targets = inp.thesis.floats(&["frequencies", "4cyl", "model_12dof"]).unwrap();
    let veh = Vehicle::for_machine(Machine::FourCyl, Variant::Dof12).unwrap();
    let (rows, _) = fmu_ride::identify::labelled_modes(&veh, &targets).unwrap();
    let mut checked = 0;
    for r in rows.iter().filter(|r| r.target.is_finite()) {
        let cell = t.rows.iter().find(|c| c.label == format!("12-DOF {}", r.label.name())).expect("row in the report");
        assert_eq!(cell.thesis, r.target);
        assert!((cell.ours.unwrap() - r.mode.f_n).abs() < 1e-12, "{}: {:?} vs {}", cell.label, cell.ours, r.mode.f_n);
        checked += 1;
    }
    assert_eq!(checked, 10, "all ten 12-DOF modes of Table 4-2");
}

#[test]
fn report_is_written_and_the_drum_suspension_statement_is_evaluated() {
    let out = std::path::Path::new(env!("CARGO_TARGET_TMPDIR")).join("reproduce-test");
    let o = reproduction::run(&reproduction::Options { out: out.clone(), quick: true, progress: false, linear_only: true, merge: vec![] }).unwrap();
    let text = std::fs::read_to_string(&o.report).unwrap();
    for id in ["4-2", "4-3", "4-4", "4-5", "5-1", "5-2", "5-3", "5-4", "5-5", "5-6", "5-8"] {
        assert!(text.contains(&format!("### Table {id}:")), "Table {id} missing from REPRODUCTION.md");
    }
    // A one-page summary first, the detail in the appendix, no internal references; Table 5-4
    // is fitted but not in the rms target, and the report says so in one way.
    let (summary, appendix) = text.split_once("\n# Appendix\n").expect("summary, then appendix");
    assert!(summary.contains("## Summary") && summary.contains("the objective is the calibration's figure of merit"), "{summary}");
    assert!(summary.lines().count() < 80, "the summary is {} lines", summary.lines().count());
    assert!(appendix.contains("### Table 4-4:") && !summary.contains("### Table"));
    assert!(!text.contains("issue item") && !text.contains("issue 3") && !text.contains("fit target"), "internal references");
    assert!(summary.contains("| 5-4 | 8 |") && summary.lines().any(|l| l.starts_with("| 5-4 |") && l.ends_with("| fitted, not in the target |")));
    // The transit PSDs sit under their tables with captions.
    let t45 = appendix.find("### Table 4-5:").unwrap();
    let fig = appendix.find("![fig4-4-6cyl-vertical-psd.png]").unwrap();
    assert!(fig > t45 && fig < appendix.find("### Table 5-1:").unwrap());
    // The source column is cut at a word boundary.
    assert_eq!(reproduction::report::clip("engine mount height from the z_e mode", 20), "engine mount height...");
    assert_eq!(reproduction::report::first_sentence("cab c.g. 0.3 m up. Then more", 100), "cab c.g. 0.3 m up");
    // The pneumatic-suspension statement is the ratio of two Table 5-2 cells.
    let t52 = o.tables.iter().find(|t| t.id == "5-2").unwrap();
    let get = |prefix: &str| t52.rows.iter().find(|r| r.label.starts_with(prefix) && r.label.ends_with("vertical a_w")).unwrap().ours.unwrap();
    let ratio = get("0.16") / get("1.00") - 1.0;
    let s = o.statements.iter().find(|s| s.what.contains("pneumatic") && s.what.contains("vertical")).unwrap();
    assert_eq!(s.ours, reproduction::report::pct(ratio));
    assert_eq!(s.holds, (ratio + 0.80).abs() <= 0.10);
    // Linear-model homogeneity: Table 5-1 class D is twice class C in every cell (PSD x 4).
    let t51 = o.tables.iter().find(|t| t.id == "5-1").unwrap();
    for r in t51.rows.iter().filter(|r| r.label.contains("class C")) {
        let d = t51.rows.iter().find(|x| x.label == r.label.replace("class C", "class D")).unwrap();
        assert!((d.ours.unwrap() / r.ours.unwrap() - 2.0).abs() < 1e-9, "{}", r.label);
    }
}

#[test]
fn the_adopted_set_is_the_committed_calibration_on_the_identification_and_fits_better() {
    let base = Inputs::identified(Thesis::embedded().unwrap()).unwrap();
    let fit = reproduction::calibrate::score(&base, fmu_ride::calibration::Calibration::committed().unwrap()).unwrap();
    // The fit's first start is the identification, every unknown known by name.
    let x0 = reproduction::calibrate::identified_point(&base);
    assert!(x0.iter().all(|v| v.is_finite()), "{x0:?}");
    // It is the identification (a shared unknown takes the 6cyl value): every 6cyl table is the
    // identification's, with the sensors where x0 puts them (the platform IMU on the floor).
    let at_identified_sensors = Inputs { layouts: Machine::all().map(|m| fmu_ride::calibration::sensor_layout(&x0, m)), ..base.clone() };
    let (at_x0, ident) = (reproduction::calibrate::target_tables(&base.calibrated(&x0)).unwrap(), reproduction::calibrate::target_tables(&at_identified_sensors).unwrap());
    for (a, b) in at_x0.iter().zip(&ident).filter(|(a, _)| a.id != "4-2" && a.id != "4-4") {
        let rms = |t: &reproduction::tables::Table| t.rms_log().unwrap();
        assert!((rms(a) - rms(b)).abs() < 1e-12, "Table {}: {} vs {}", a.id, rms(a), rms(b));
    }
    // What the tables use is what the FMUs start with (fmu-ride's adopted data).
    let inp = inputs();
    for m in Machine::all() {
        let (p, s) = inp.machine(m);
        assert_eq!(*p, fmu_ride::params::RideParams::for_machine(m).unwrap(), "{}", m.key());
        assert_eq!(*s, fmu_ride::analysis::SeatLinear::for_machine(m).unwrap(), "{}", m.key());
        assert_eq!(fit.inputs.machine(m).0, p);
    }
    for m in Machine::all() {
        assert_eq!(*inp.layout(m), fmu_ride::calibration::SensorLayout::committed(m).unwrap(), "{}", m.key());
    }
    // Re-evaluated at full resolution: the calibration fits the nine tables better than the
    // frequency identification alone.
    assert_eq!(reproduction::calibrate::target_tables(&fit.inputs).unwrap().len(), 10, "the nine target tables and 5-4");
    assert!(fit.objective < 0.5 * fit.identified_objective, "{} vs {}", fit.objective, fit.identified_objective);
}

#[test]
fn bounce_pitch_correlation_inverts_rigid_body_kinematics() {
    let (sz, sp, rho, l_d, l_t) = (0.35_f64, 0.24_f64, -0.49_f64, 1.5_f64, 1.4_f64);
    let c = rho * sz * sp;
    let z_ff = (sz * sz + l_d * l_d * sp * sp - 2.0 * l_d * c).sqrt();
    let z_a = (sz * sz + l_t * l_t * sp * sp + 2.0 * l_t * c).sqrt();
    let got = reproduction::tables::bounce_pitch_correlation(z_ff, z_a, sp, l_d, l_t);
    assert!((got - rho).abs() < 1e-12, "{got}");
}

#[test]
fn a_calibrated_track_slope_turns_about_the_transit_band_centre() {
    let mut inp = Inputs::identified(Thesis::embedded().unwrap()).unwrap();
    let v = 10.0 / 3.6;
    let printed = fmu_ride::analysis::track_psd(4.0e-4, 3.0, 4.0, v);
    let nominal = inp.track_psd(Machine::SixCyl, v).unwrap();
    for f in [0.2, 1.0, 7.0] {
        assert_eq!(nominal(f), printed(f), "nominal excitation is the printed track at {f} Hz");
    }
    inp.excitation.track_n2 = 3.0;
    inp.excitation.track[1] = 1.5;
    let turned = inp.track_psd(Machine::SixCyl, v).unwrap();
    // Pivot: the geometric centre of 0.5-20 Hz (3.162 Hz), where only the level acts.
    let fp = 10.0_f64.sqrt();
    assert!((turned(fp) / printed(fp) - 1.5).abs() < 1e-12);
    // One octave above, the slope 3 against 4 doubles the PSD relative to the printed one.
    assert!((turned(2.0 * fp) / printed(2.0 * fp) - 3.0).abs() < 1e-12);
    // Below Omega_0 (0.44 Hz at 10 km/h) the printed N1 = 3 stays, continuous at Omega_0.
    let f0 = v / (2.0 * std::f64::consts::PI);
    assert!((turned(0.2) / turned(0.1) - 0.5_f64.powi(3)).abs() < 1e-12);
    assert!((turned(f0 * (1.0 - 1e-9)) / turned(f0 * (1.0 + 1e-9)) - 1.0).abs() < 1e-6);
}

#[test]
fn table_5_4_s_softer_cushion_attenuates_the_floor_as_the_thesis_s() {
    // Section 5.2.3: the nominal row is "an unsuspended seat comprising a softer cushion"; the
    // thesis's seat/floor ratio (Table 5-4 nominal over Table 5-3's nominal floor) is
    // 2.72 / 3.21 = 0.85 unweighted, 2.65 / 3.24 = 0.82 weighted. With Table 4-1's 22 kN/m our
    // ratio is within 15% of it; the stiffer validation cushion (f_h ~ 5-6 Hz) amplifies instead.
    let inp = inputs();
    let t = reproduction::tables::sensitivity_tables(&inp, true, None).unwrap();
    let cell = |id: &str, label: &str| t.iter().find(|x| x.id == id).unwrap().rows.iter().find(|r| r.label == label).unwrap_or_else(|| panic!("{id} {label}")).clone();
    for (seat, floor) in [("nominal soft cushion vertical a", "1.00 k_c/c_c vertical a"), ("nominal soft cushion vertical a_w", "1.00 k_c/c_c vertical a_w")] {
        let (s, f) = (cell("5-4", seat), cell("5-3", floor));
        let (ours, thesis) = (s.ours.unwrap() / f.ours.unwrap(), s.thesis / f.thesis);
        assert!(ours < 1.0 && (ours / thesis - 1.0).abs() < 0.15, "{seat}: seat/floor {ours:.3} vs the thesis's {thesis:.3}");
    }
}

/// Table 5-1's speed trend fixes the road's slope: a linear vehicle's rms grows as
/// v^((N2-1)/2) but for the wheelbase filter. The thesis's vertical and pitch cells grow as
/// v^0.24 (10/5 km/h: 1.19 = 2^0.25); the adopted two-slope classes of its Eq 1.9 (N2 = 1.5)
/// give the same, ISO 8608's waviness form (w = 2) about v^0.5. The exponent does not depend on
/// the level, so this holds whatever the calibration.
#[test]
fn table_5_1_s_speed_trend_is_the_two_slope_road_s() {
    use reproduction::tables::{RoadClasses, speed_trend};
    let inp = inputs();
    let (thesis, adopted) = speed_trend(&inp, RoadClasses::TwoSlope).unwrap();
    let (_, iso) = speed_trend(&inp, RoadClasses::Iso8608).unwrap();
    assert!((thesis - 0.24).abs() < 0.01, "thesis exponent {thesis}");
    assert!((adopted - thesis).abs() < 0.03, "two-slope classes: v^{adopted:.3} against the thesis's v^{thesis:.3}");
    assert!(iso - thesis > 0.2, "ISO 8608 w = 2: v^{iso:.3}, expected about v^0.5");
    // Same classes: the two-slope form's class C is its printed geometric mean at 1/(2 pi).
    let c = RoadClasses::TwoSlope.spectrum("C").unwrap();
    assert_eq!((c.w1, c.w2, c.s0), (2.0, 1.5, 64e-6));
}
