//! `harness seats`: candidate seats from three exporters (our Seat.fmu, a pythonfmu seat, a
//! hand-written C seat built here) ranked on the transit vehicle's floor motion, against
//! independent figures: a rigid seat's SEAT is 1, a linear seat's SEAT is the frequency-domain
//! integral of its transmissibility over the floor spectrum, coupled and prescribed agree when
//! the seat's mass is negligible, the ranking follows Eq 2.8's prediction, a broken candidate is
//! reported without stopping the others.

#[path = "../../cosim/tests/common/mod.rs"]
mod common;
use common::*;
use harness::seats::{Outcome, SeatResult, selection::Selection};
use std::path::{Path, PathBuf};

fn c_seat() -> PathBuf {
    let lib = c_library("CSeat.c", &[], "CSeat.so");
    c_fmu("CSeat", &std::fs::read_to_string(data("CSeat.xml")).unwrap(), &lib, "CSeat")
}

fn scenario(name: &str) -> String {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios").join(name).display().to_string()
}

/// A selection of the transit vehicle (track, 10 km/h, `stop` s: from 5 s evaluated) with
/// `case_set` overrides of the case and the given candidates.
fn selection(name: &str, stop: f64, case_set: &str, candidates: &str) -> Selection {
    let text = format!(
        "[machine]\nfloor = {{ z = \"ride.floor.z\", v = \"ride.floor.v\", a = \"ride.floor.z.a\" }}\nforce = \"ride.seat.force\"\n\
         [[cases]]\nname = \"track\"\nsystem = \"{}\"\nstop = {stop}\nhours = 8.0\nset = [{case_set}]\n\
         [lab]\nsweep_duration = 40.0\n{candidates}",
        scenario("transit.toml")
    );
    let file = scratch().join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    Selection::load(&file).unwrap_or_else(|e| panic!("{e}"))
}

fn c_candidate(name: &str, m: f64, k: f64, c: f64, extra: &str) -> String {
    format!(
        "[[candidates]]\nname = \"{name}\"\nfmu = \"{}\"\noperator_mass = {m}\nmass_parameter = \"m\"\nparameters = {{ k = {k}, c = {c}{extra} }}\n\
         inputs = {{ floor_disp = \"z\", floor_vel = \"v\", floor_acc = \"a\" }}\nacceleration = \"pan_acc\"\nforce = \"force_up\"\n\
         travel = \"deflection\"\nstroke = 0.2\n",
        c_seat().display()
    )
}

fn run(sel: &Selection) -> Vec<SeatResult> {
    harness::seats::evaluate(sel, &(0..sel.candidates.len()).collect::<Vec<_>>()).unwrap_or_else(|e| panic!("{e}"))
}

fn ok<T: std::fmt::Debug>(o: &Outcome<T>) -> &T {
    match o {
        Outcome::Ok(t) => t,
        Outcome::Failed(e) => panic!("failed: {e}"),
    }
}

#[test]
fn rigid_seat_has_seat_factor_one_and_a_broken_candidate_does_not_stop_the_others() {
    let candidates = [
        c_candidate("rigid", 53.0, 1.0, 0.0, ", rigid = 1"),
        c_candidate("breaks at 1 s", 53.0, 3e4, 800.0, ", broken = 1"),
        c_candidate("wrong names", 53.0, 3e4, 800.0, ", spring = 1"),
        "[[candidates]]\nname = \"no such file\"\nfmu = \"missing/Nothing.fmu\"\noperator_mass = 53\nmass_parameter = \"m\"\ninputs = { z = \"z\" }\nacceleration = \"a\"\nforce = \"f\"\n".into(),
        c_candidate("cushion", 53.0, 3e4, 800.0, ""),
    ]
    .concat();
    let sel = selection("seats-rigid", 15.0, "", &candidates);
    let r = run(&sel);
    let rigid = &r[0];
    assert_eq!(ok(&rigid.cases[0].coupled).seat_factor, 1.0, "coupled rigid seat");
    assert_eq!(ok(&rigid.cases[0].prescribed).seat_factor, 1.0, "prescribed rigid seat");
    assert_eq!(ok(&rigid.sweep).peak, 1.0, "rigid transmissibility");
    for (i, why) in [(1, "broken on purpose"), (2, "no variable 'spring'"), (3, "Nothing.fmu")] {
        let f = r[i].failure().unwrap_or_else(|| panic!("{} is reported as failed", r[i].name));
        assert!(f.contains(why), "{}: {f}", r[i].name);
    }
    let cushion = ok(&r[4].cases[0].coupled);
    assert!(cushion.seat_factor > 0.3 && cushion.seat_factor < 3.0, "the cushion after the broken ones ran: SEAT {}", cushion.seat_factor);
    let out = scratch().join("seats-rigid-out");
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    harness::seats::report::write(&sel, &r, &out, false).unwrap();
    let csv = std::fs::read_to_string(out.join("seats.csv")).unwrap();
    let lines: Vec<&str> = csv.lines().collect();
    assert_eq!(lines.len(), 6, "{csv}");
    assert!(lines[3].contains("broken on purpose") && lines[4].contains("no variable 'spring'") && lines[5].contains("Nothing.fmu"), "failures ranked last, in file order:\n{csv}");
}

/// SEAT of a linear seat from the floor spectrum: sqrt(sum |Wk|^2 |H|^2 S / sum |Wk|^2 S) over
/// the Welch bins of the floor acceleration (ISO 10326-1's definition in the frequency domain),
/// H from Eq 2.9 in closed form, Wk the response of the digital filter the time-domain a_w uses
/// (so that the comparison is of the seat's dynamics, not of two realisations of Wk).
fn seat_factor_frequency_domain(p: &fmu_seat::params::Resolved, floor: &evaluation::Psd) -> f64 {
    let wk = evaluation::Weighting::Wk.digital(1000.0).unwrap();
    let (mut num, mut den) = (0.0, 0.0);
    for k in 1..floor.s.len() {
        let f = floor.frequency(k);
        let w2 = wk.response(f).norm_sqr() * floor.s[k];
        num += w2 * fmu_seat::linear::transmissibility(p, f)[1].norm_sqr();
        den += w2;
    }
    (num / den).sqrt()
}

fn our_seat(name: &str, m_h: f64, parameters: &str, travel: bool) -> String {
    let travel = if travel { "travel = \"suspension.travel\"\nstroke = 1.0\nmachine_set = [\"ride.seat.floor_mass=0\"]\n" } else { "" };
    format!(
        "[[candidates]]\nname = \"{name}\"\nfmu = \"{}\"\noperator_mass = {m_h}\nmass_parameter = \"m_h\"\nparameters = {{ {parameters} }}\n\
         inputs = {{ \"floor.z\" = \"z\", \"floor.v\" = \"v\" }}\nacceleration = \"operator.a\"\nforce = \"seat.force\"\n{travel}",
        project_fmu("Seat").display()
    )
}

#[test]
fn linear_seat_factor_equals_the_frequency_domain_integral() {
    // Eq 2.9: the suspension seat of section 5.2.3 without friction and away from its stops.
    // 300 s evaluated: Welch's segments weight the record's ends less than the time-domain rms
    // does, which on 60 s of the track moved the 1.5 Hz seat's SEAT by +3.4 % (+0.7 % coupled,
    // +0.8 % prescribed on 300 s).
    let params = "configuration = 2, f_ns = 1.5, zeta_s = 0.3, f_s = 0.0, delta_s = 0.5, k_st = 0.0";
    let sel = selection("seats-linear", 305.0, "", &our_seat("linear 1.5 Hz", 53.0, params, true));
    let r = run(&sel);
    let p = fmu_seat::params::SeatParameters { configuration: 2, m_h: 53.0, f_ns: 1.5, zeta_s: 0.3, f_s: 0.0, delta_s: 0.5, k_st: 0.0, ..Default::default() }.resolve().unwrap();
    for (mode, m) in [("coupled", ok(&r[0].cases[0].coupled)), ("prescribed", ok(&r[0].cases[0].prescribed))] {
        let (_, floor) = m.psd.as_ref().unwrap();
        let fd = seat_factor_frequency_domain(&p, floor);
        let dev = m.seat_factor / fd - 1.0;
        eprintln!("{mode}: SEAT {:.4} time domain, {fd:.4} frequency domain ({:+.2} %)", m.seat_factor, 100.0 * dev);
        assert!(dev.abs() < 0.01, "{mode}: SEAT {} vs the frequency-domain integral {fd}", m.seat_factor);
        assert_eq!(m.impacts, Some(0), "{mode}: no end-stop impact with +-0.5 m of travel");
    }
}

#[test]
fn coupled_and_prescribed_agree_for_a_negligible_seat_mass() {
    // The reference seat (the transit scenario's Seat.fmu cushion) and the candidate both weigh
    // next to nothing against the cab: the fed-back force cannot move the floor.
    let light = c_candidate("0.5 kg", 0.5, 0.5 * (std::f64::consts::TAU * 4.0).powi(2), 0.6 * (0.5f64 * 0.5 * (std::f64::consts::TAU * 4.0).powi(2)).sqrt(), "");
    let heavy = c_candidate("80 kg", 80.0, 80.0 * (std::f64::consts::TAU * 4.0).powi(2), 0.6 * (80.0f64 * 80.0 * (std::f64::consts::TAU * 4.0).powi(2)).sqrt(), "");
    let sel = selection("seats-light", 15.0, "\"seat.m_h=1\", \"ride.seat.floor_mass=0\"", &(light + &heavy));
    let r = run(&sel);
    let diff = |i: usize| ok(&r[i].cases[0].prescribed).a_w_seat / ok(&r[i].cases[0].coupled).a_w_seat - 1.0;
    eprintln!("prescribed vs coupled a_w: 0.5 kg {:+.3} %, 80 kg {:+.3} %", 100.0 * diff(0), 100.0 * diff(1));
    assert!(diff(0).abs() < 0.002, "0.5 kg seat: prescribed vs coupled {:+.4}", diff(0));
    assert!(diff(1).abs() > 10.0 * diff(0).abs(), "the 80 kg seat's feedback shows ({:+.4} vs {:+.4})", diff(1), diff(0));
}

#[test]
fn three_exporters_rank_as_eq_2_8_predicts() {
    let _python = python_runtime();
    let supplier = pythonfmu_at(&Path::new(env!("CARGO_MANIFEST_DIR")).join("scenarios/supplier/CushionSeat.py"));
    // Cushion seats (Eq 2.8 without the suspension) at 2, 3.5 and 6 Hz, damping ratio 0.3.
    let cushion = |f: f64| {
        let k = 53.0 * (std::f64::consts::TAU * f).powi(2);
        (k, 0.6 * (k * 53.0).sqrt())
    };
    let (k1, c1) = cushion(2.0);
    let (k2, c2) = cushion(3.5);
    let (k3, c3) = cushion(6.0);
    let candidates = [
        our_seat("ours 2 Hz", 53.0, &format!("configuration = 0, k_h = {k1}, c_h = {c1}"), false),
        format!(
            "[[candidates]]\nname = \"pythonfmu 3.5 Hz\"\nfmu = \"{}\"\noperator_mass = 53.0\nmass_parameter = \"mass\"\nparameters = {{ stiffness = {k2}, damping = {c2} }}\n\
             inputs = {{ base_displacement = \"z\", base_velocity = \"v\" }}\nacceleration = \"operator_acceleration\"\nforce = \"force_on_base\"\n",
            supplier.display()
        ),
        c_candidate("C 6 Hz", 53.0, k3, c3, ""),
    ]
    .concat();
    let sel = selection("seats-exporters", 305.0, "", &candidates);
    let r = run(&sel);
    let predicted: Vec<f64> = [(k1, c1), (k2, c2), (k3, c3)]
        .iter()
        .enumerate()
        .map(|(i, &(k, c))| {
            let p = fmu_seat::params::SeatParameters { configuration: 0, m_h: 53.0, k_h: k, c_h: c, ..Default::default() }.resolve().unwrap();
            let m = ok(&r[i].cases[0].prescribed);
            let fd = seat_factor_frequency_domain(&p, &m.psd.as_ref().unwrap().1);
            eprintln!("{}: SEAT prescribed {:.4}, coupled {:.4}, Eq 2.8 {fd:.4}", r[i].name, m.seat_factor, ok(&r[i].cases[0].coupled).seat_factor);
            assert!((m.seat_factor / fd - 1.0).abs() < 0.01, "{}: SEAT {} vs Eq 2.8's {fd}", r[i].name, m.seat_factor);
            fd
        })
        .collect();
    let mut expected: Vec<usize> = (0..3).collect();
    expected.sort_by(|&a, &b| predicted[a].total_cmp(&predicted[b]));
    assert_eq!(harness::seats::report::ranking(&r), expected, "ranking by daily A(8) vs Eq 2.8's SEAT order {predicted:?}");
}
