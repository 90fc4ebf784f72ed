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

/// A selection of the transit vehicle (track, 10 km/h, `stop` s: from 5 s evaluated, 8 h a
/// shift) with `case_set` overrides of the case, the given candidates and `more` (tables after
/// them, e.g. [design]).
fn selection_file(name: &str, stop: f64, case_set: &str, lab: &str, candidates: &str, more: &str) -> PathBuf {
    let text = format!(
        "[machine]\nfloor = {{ z = \"ride.floor.z\", v = \"ride.floor.v\", a = \"ride.floor.z.a\" }}\nforce = \"ride.seat.force\"\n\
         [[cases]]\nname = \"track\"\nsystem = \"{}\"\nstop = {stop}\nhours = 8.0\nset = [{case_set}]\n\
         [lab]\nsweep_duration = 40.0\n{lab}{candidates}{more}",
        scenario("transit.toml")
    );
    let file = scratch().join(format!("{name}.toml"));
    std::fs::write(&file, text).unwrap();
    file
}

fn selection(name: &str, stop: f64, case_set: &str, candidates: &str) -> Selection {
    load(&selection_file(name, stop, case_set, "", candidates, ""))
}

fn load(file: &Path) -> Selection {
    Selection::load(file).unwrap_or_else(|e| panic!("{e}"))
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

/// `harness seats` on a selection file into a fresh directory.
fn seats(file: &Path, out: &str, shard: Option<(usize, usize)>, merge: Vec<PathBuf>) -> Result<PathBuf, String> {
    let out = scratch().join(out);
    let _ = std::fs::remove_dir_all(&out);
    let shard = shard.map(|(k, n)| cosim::shard::Shard::new(k, n).unwrap());
    harness::seats::run(file, &harness::seats::Options { out: out.clone(), shard, merge }).map_err(|e| e.to_string())?;
    Ok(out)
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
/// the (frequency, PSD) bins `floor` (ISO 10326-1's definition in the frequency domain), H from
/// Eq 2.9 in closed form, Wk the response of the digital filter the time-domain a_w uses (so that
/// the comparison is of the seat's dynamics, not of two realisations of Wk).
fn seat_factor_of_spectrum(p: &fmu_seat::params::Resolved, floor: impl Iterator<Item = (f64, f64)>) -> f64 {
    let wk = evaluation::Weighting::Wk.digital(1000.0).unwrap();
    let (mut num, mut den) = (0.0, 0.0);
    for (f, s) in floor {
        let w2 = wk.response(f).norm_sqr() * s;
        num += w2 * fmu_seat::linear::transmissibility(p, f)[1].norm_sqr();
        den += w2;
    }
    (num / den).sqrt()
}

/// The Welch bins of a measured floor PSD (0 Hz left out).
fn bins(psd: &evaluation::Psd) -> impl Iterator<Item = (f64, f64)> + '_ {
    (1..psd.s.len()).map(|k| (psd.frequency(k), psd.s[k]))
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
        let fd = seat_factor_of_spectrum(&p, bins(floor));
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
            let fd = seat_factor_of_spectrum(&p, bins(&m.psd.as_ref().unwrap().1));
            eprintln!("{}: SEAT prescribed {:.4}, coupled {:.4}, Eq 2.8 {fd:.4}", r[i].name, m.seat_factor, ok(&r[i].cases[0].coupled).seat_factor);
            assert!((m.seat_factor / fd - 1.0).abs() < 0.01, "{}: SEAT {} vs Eq 2.8's {fd}", r[i].name, m.seat_factor);
            fd
        })
        .collect();
    let mut expected: Vec<usize> = (0..3).collect();
    expected.sort_by(|&a, &b| predicted[a].total_cmp(&predicted[b]));
    assert_eq!(harness::seats::report::ranking(&r), expected, "ranking by daily A(8) vs Eq 2.8's SEAT order {predicted:?}");
}

/// The adopted vehicle cushion (fmu-ride's data), as the shipped scenarios carry it.
fn cushion() -> String {
    let s = fmu_ride::analysis::SeatLinear::for_machine(fmu_ride::params::Machine::SixCyl).unwrap();
    format!("k_h = {:?}, c_h = {:?}", s.k_h, s.c_h)
}

#[test]
fn shards_merged_give_the_unsharded_ranking_and_a_shard_of_another_selection_is_refused() {
    let cushion = |name: &str, f: f64| {
        let k = 53.0 * (std::f64::consts::TAU * f).powi(2);
        c_candidate(name, 53.0, k, 0.6 * (k * 53.0).sqrt(), "")
    };
    let candidates = [cushion("6 Hz", 6.0), c_candidate("breaks at 1 s", 53.0, 3e4, 800.0, ", broken = 1"), cushion("3 Hz", 3.0), cushion("4.5 Hz", 4.5)].concat();
    let file = selection_file("seats-shards", 15.0, "", "", &candidates, "");
    let whole = seats(&file, "seats-shards-whole", None, vec![]).unwrap();
    let shard = |k: usize, file: &Path, out: &str| seats(file, out, Some((k, 2)), vec![]).unwrap().join(format!("seats-shard-{k}-of-2.toml"));
    let parts = vec![shard(1, &file, "seats-shards-1"), shard(2, &file, "seats-shards-2")];
    let merged = seats(&file, "seats-shards-merged", None, parts.clone()).unwrap();
    for f in ["seats.csv", "seats-cases.csv", "seats.md", "summary.md"] {
        let read = |d: &Path| std::fs::read_to_string(d.join(f)).unwrap();
        assert_eq!(read(&merged), read(&whole), "{f}: merged shards vs the unsharded run");
    }
    // The figures are there to compare: the ranking by A(8), the broken seat last.
    let csv = std::fs::read_to_string(whole.join("seats.csv")).unwrap();
    let names: Vec<&str> = csv.lines().skip(1).map(|l| l.split(',').nth(1).unwrap()).collect();
    assert_eq!(names, ["3 Hz", "4.5 Hz", "6 Hz", "breaks at 1 s"], "{csv}");
    // The same names, one stiffness changed: its shard 2 is of another selection.
    let other = selection_file("seats-shards-other", 15.0, "", "", &candidates.replacen("k = ", "k = 1", 1), "");
    let foreign = shard(2, &other, "seats-shards-other-2");
    let e = seats(&file, "seats-shards-refused", None, vec![parts[0].clone(), foreign.clone()]).unwrap_err();
    assert!(e.contains(&foreign.display().to_string()) && e.contains("another selection"), "{e}");
}

/// The [design] table of a chart over our Seat.fmu's suspension (Eq 2.8).
fn design(frequencies: &str, damping: &str, travels: &str) -> String {
    format!(
        "[design]\ncandidate = \"suspension\"\nfrequency_parameter = \"f_ns\"\ndamping_parameter = \"zeta_s\"\ntravel_parameter = \"delta_s\"\n\
         frequencies = [{frequencies}]\ndamping_ratios = [{damping}]\nhalf_travels = [{travels}]\n"
    )
}

/// The transit case with Seat.fmu's suspension at (f_ns, zeta_s, delta_s) in the seat's place,
/// run directly through the engine (the system file and --set, not `harness seats`): the seat-pan
/// a_w from 5 s and the entries of |travel| beyond delta_s.
fn direct_run(stop: f64, f: f64, z: f64, t: f64) -> (f64, usize) {
    let path = PathBuf::from(scenario("transit.toml"));
    let sets: Vec<String> = ["seat.configuration=2".to_string(), format!("seat.f_ns={f}"), format!("seat.zeta_s={z}"), format!("seat.delta_s={t}"), "seat.m_h=53".into(), "ride.seat.floor_mass=0".into()].into();
    let mut sys = cosim::system::System::parse_with(&std::fs::read_to_string(&path).unwrap(), &path, &sets).unwrap();
    sys.experiment.stop = stop;
    sys.output.record = Some(vec!["seat.operator.a".into(), "seat.suspension.travel".into()]);
    sys.output.evaluate.clear();
    sys.revalidate().unwrap();
    let rec = cosim::master::Master::new(&sys).unwrap().run(&cosim::master::RunOptions { progress: false }).unwrap();
    let first = rec.time().iter().position(|&x| x >= 5.0).unwrap();
    let a = rec.column("seat.operator.a").unwrap();
    let a_w = evaluation::rms(&evaluation::Weighting::Wk.filter(&a[first..], 1000.0).unwrap()).unwrap();
    let travel = rec.column("seat.suspension.travel").unwrap();
    let mut impacts = 0;
    for w in travel[first..].windows(2) {
        if w[1].abs() > t && w[0].abs() <= t {
            impacts += 1;
        }
    }
    impacts += usize::from(travel[first].abs() > t);
    (a_w, impacts)
}

#[test]
fn design_chart_points_are_single_runs_of_the_seat_and_table_5_4_seats_are_marked() {
    let seat = our_seat("suspension", 53.0, &format!("configuration = 2, {}", cushion()), true);
    let file = selection_file("seats-design", 15.0, "", "", &seat, &design("1.25, 2.5", "0.3", "0.01, 0.05"));
    let sel = load(&file);
    let d = sel.design.as_ref().unwrap();
    let points = harness::seats::design::chart(&sel, d).unwrap();
    // 2 x 1 grid points and Table 5-4's three seats, at each travel.
    assert_eq!(points.len(), 10);
    let at = |f: f64, z: f64, t: f64| points.iter().find(|p| (p.f_ns, p.zeta_s, p.half_travel) == (f, z, t)).unwrap_or_else(|| panic!("no point {f} Hz {z} {t} m"));
    for (f, z) in [(1.0, 0.2), (1.5, 0.3), (2.0, 0.4)] {
        for t in [0.01, 0.05] {
            assert_eq!(at(f, z, t).thesis.as_deref(), Some(format!("f={f:.1} Hz, zeta={z}").as_str()), "Table 5-4's {f} Hz seat is marked at {t} m");
        }
    }
    assert!(at(1.25, 0.3, 0.05).thesis.is_none());
    // The optimum without end-stop impacts on this grid: Table 5-4's softest seat with 5 cm of
    // travel; with 1 cm it hits its stops.
    let best = harness::seats::design::best(&points).unwrap();
    assert_eq!((best.f_ns, best.zeta_s, best.half_travel), (1.0, 0.2, 0.05), "best: {:?}", best.result);
    // With one 8 h case, a point's daily A(8) is its a_w: the same as the seat run on its own,
    // and so are its impacts.
    for (f, z, t) in [(1.0, 0.2, 0.05), (1.0, 0.2, 0.01), (1.5, 0.3, 0.05), (2.5, 0.3, 0.01)] {
        let (a8, impacts) = at(f, z, t).result.clone().unwrap();
        let (a_w, direct_impacts) = direct_run(15.0, f, z, t);
        eprintln!("{f} Hz {z} {t} m: chart A(8) {a8:.6} impacts {impacts}; direct a_w {a_w:.6} impacts {direct_impacts}");
        assert!((a8 / a_w - 1.0).abs() < 1e-9, "{f} Hz {z} {t} m: chart {a8} vs the direct run's a_w {a_w}");
        assert_eq!(impacts, direct_impacts, "{f} Hz {z} {t} m: end-stop impacts");
    }
    assert!(at(1.0, 0.2, 0.01).result.as_ref().unwrap().1 > 0, "1 Hz with 1 cm of travel hits its stops");
    // Table 5-4's seats rank on this machine's track as in the thesis (a_w 0.78 < 1.15 < 1.58 m/s2).
    let thesis = reproduction::thesis::Thesis::embedded().unwrap();
    let mut rows: Vec<(f64, f64)> = [(1.0, 0.2), (1.5, 0.3), (2.0, 0.4)]
        .iter()
        .map(|&(f, z)| {
            let label = at(f, z, 0.05).thesis.clone().unwrap();
            (thesis.f64(&["sensitivity", "seat", &label, "a_w"]).unwrap(), at(f, z, 0.05).result.as_ref().unwrap().0)
        })
        .collect();
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    assert!(rows.windows(2).all(|w| w[0].1 < w[1].1), "A(8) in Table 5-4's order: (thesis a_w, chart A(8)) {rows:?}");
    // The chart marks them: a series of circles at their (f_ns, A(8)), labelled in the report.
    for (panel, t) in harness::seats::design::panels(d, &points).iter().zip([0.01, 0.05]) {
        let marked = panel.series.iter().find(|s| s.name.contains("Table 5-4")).expect("a Table 5-4 series");
        for f in [1.0, 1.5] {
            let p = at(f, if f == 1.0 { 0.2 } else { 0.3 }, t);
            assert!(marked.points.contains(&(f, p.result.as_ref().unwrap().0)), "{f} Hz seat on the {t} m panel");
        }
    }
    let out = scratch().join("seats-design-out");
    std::fs::create_dir_all(&out).unwrap();
    let md = harness::seats::design::write(&sel, d, &points, &out).unwrap();
    assert!(md.contains("f=1.0 Hz, zeta=0.2") && md.contains("f=1.5 Hz, zeta=0.3"), "{md}");
}

#[test]
fn input_spectrum_test_gives_the_seat_factor_of_the_frequency_domain_integral() {
    // A class-like spectrum: 0.5-20 Hz, broad plateau 2-6 Hz (m/s2)^2/Hz.
    let points = [(0.5, 0.01), (2.0, 0.04), (6.0, 0.04), (12.0, 0.01), (20.0, 0.0)];
    let psd = scratch().join("seats-class.csv");
    std::fs::write(&psd, "frequency_hz,psd\n".to_string() + &points.iter().map(|(f, s)| format!("{f},{s}\n")).collect::<String>()).unwrap();
    let params = "configuration = 2, f_ns = 1.5, zeta_s = 0.3, f_s = 0.0, delta_s = 0.5, k_st = 0.0";
    let lab = format!("psd = \"{}\"\npsd_duration = 60.0\n", psd.display());
    let sel = load(&selection_file("seats-spectrum", 15.0, "", &lab, &our_seat("linear 1.5 Hz", 53.0, params, true), ""));
    let r = run(&sel);
    let m = ok(r[0].spectrum.as_ref().expect("the spectrum test ran"));
    // The file's spectrum on the lab's 0.05 Hz grid (linear between its points), independently.
    let s_at = |f: f64| points.windows(2).find(|w| w[0].0 <= f && f < w[1].0).map_or(0.0, |w| w[0].1 + (w[1].1 - w[0].1) * (f - w[0].0) / (w[1].0 - w[0].0));
    let grid: Vec<(f64, f64)> = (1..=400).map(|k| k as f64 * 0.05).map(|f| (f, s_at(f))).filter(|(_, s)| *s > 0.0).collect();
    let p = fmu_seat::params::SeatParameters { configuration: 2, m_h: 53.0, f_ns: 1.5, zeta_s: 0.3, f_s: 0.0, delta_s: 0.5, k_st: 0.0, ..Default::default() }.resolve().unwrap();
    let fd = seat_factor_of_spectrum(&p, grid.iter().copied());
    let wk = evaluation::Weighting::Wk.digital(1000.0).unwrap();
    let floor_fd = grid.iter().map(|&(f, s)| wk.response(f).norm_sqr() * s * 0.05).sum::<f64>().sqrt();
    eprintln!("spectrum test: SEAT {:.5} time domain, {fd:.5} frequency domain ({:+.3} %); floor a_w {:.5} vs {floor_fd:.5} ({:+.3} %)", m.seat_factor, 100.0 * (m.seat_factor / fd - 1.0), m.a_w_floor, 100.0 * (m.a_w_floor / floor_fd - 1.0));
    // Measured -0.02 % and +0.19 % (60 s, three periods of the 0.05 Hz grid; the seat starts at
    // rest on a moving floor).
    assert!((m.a_w_floor / floor_fd - 1.0).abs() < 0.001, "floor a_w {} vs the spectrum's {floor_fd}", m.a_w_floor);
    assert!((m.seat_factor / fd - 1.0).abs() < 0.005, "SEAT {} vs the frequency-domain integral {fd}", m.seat_factor);
}
