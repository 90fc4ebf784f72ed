//! The Model implementation: variable table, stand-alone and coupled runs, inputs, state handling.

use fmi2_slave::{Access, Causality, Model, StepError};
use fmu_compaction::sim::SimOptions;
use fmu_compaction::*;

type M = CompactionFmu;

fn real(m: &M, name: &str) -> f64 {
    let v = M::variables().into_iter().find(|v| v.name == name).unwrap_or_else(|| panic!("no {name}"));
    v.value_f64(m)
}

fn set_real(m: &mut M, name: &str, x: f64) {
    let v = M::variables().into_iter().find(|v| v.name == name).unwrap();
    v.check_range(x).unwrap();
    match v.access {
        Access::Real { set: Some(s), .. } => s(m, x),
        Access::Integer { set: Some(s), .. } => s(m, x as i32),
        Access::Boolean { set: Some(s), .. } => s(m, x != 0.0),
        _ => panic!("{name} not settable"),
    }
}

#[test]
fn variable_table_is_consistent() {
    let vars = M::variables();
    let mut names: Vec<_> = vars.iter().map(|v| v.name).collect();
    names.sort();
    let n = names.len();
    names.dedup();
    assert_eq!(n, names.len(), "duplicate variable names");
    for required in ["drum.z", "drum.v", "drum.a", "soil.force", "soil.elastic", "soil.plastic", "phase", "contact", "regime", "mount.force_total", "soil.plastic_per_cycle", "drum.z_surface0", "vibrator.frequency", "mount.force", "mode", "eps"] {
        assert!(names.contains(&required), "{required} missing");
    }
    // No output depends directly on an input: the coupled loop with the ride FMU has no algebraic loop.
    let structure = fmi2_slave::structure::derive(&vars).unwrap();
    for (i, v) in vars.iter().enumerate().filter(|(_, v)| v.causality == Causality::Output) {
        assert_eq!(structure.direct[i], [] as [usize; 0], "{}", v.name);
    }
    // Start values lie in their declared ranges.
    let d = M::default();
    for v in &vars {
        if v.has_start() {
            v.check_range(v.value_f64(&d)).unwrap();
        }
    }
    assert_eq!(real(&d, "vibrator.frequency"), 33.0);
}

fn run_fmu(m: &mut M, h: f64, t_end: f64) {
    m.initialize(0.0).unwrap();
    let n = (t_end / h).round() as usize;
    for i in 0..n {
        m.do_step(i as f64 * h, h).unwrap();
    }
}

#[test]
fn stand_alone_fmu_reproduces_the_library_simulation() {
    let mut m = M::default();
    set_real(&mut m, "soil.model", 0.0);
    set_real(&mut m, "eps", 0.72);
    run_fmu(&mut m, 1e-3, 2.1);
    let s = simulate_standalone(&baseline(0.72).unwrap(), 33.0, SimOptions { duration: 2.1, ..Default::default() }).unwrap();
    let e = m.engine();
    let peak = e.cycles[e.cycles.len() - 16..].iter().map(|c| c.peak_force).fold(0.0, f64::max);
    assert!((peak - s.peak_force).abs() < 1e-6 * s.peak_force, "{peak} vs {}", s.peak_force);
    assert_eq!(real(&m, "regime") as i32, Regime::PartialUplift as i32);
    // Outputs are consistent with the state.
    assert!((real(&m, "drum.z_surface0") + e.depth()).abs() < 1e-15);
    let contact = real(&m, "contact") != 0.0;
    assert_eq!(contact, real(&m, "phase") as i32 != 3);
    if !contact {
        assert_eq!(real(&m, "soil.force"), 0.0);
    }
}

#[test]
fn coupled_with_zero_mount_force_equals_stand_alone_with_free_mounts() {
    // Two paths to the same system: coupled with mount.force = 0, and stand-alone with k_d = c_d = 0
    // (the frame's weight is still carried statically in both).
    let mut a = M::default();
    set_real(&mut a, "mode", 1.0);
    set_real(&mut a, "mount.force", 0.0);
    let mut b = M::default();
    set_real(&mut b, "k_d", 1e3);
    set_real(&mut b, "c_d", 0.0);
    run_fmu(&mut a, 1e-3, 1.0);
    run_fmu(&mut b, 1e-3, 1.0);
    // k_d = 1e3 N/m (its minimum) against 31.9 MN/m of soil: 3e-5 relative effect.
    let (fa, fb) = (real(&a, "soil.force"), real(&b, "soil.force"));
    let (za, zb) = (real(&a, "drum.z_surface0"), real(&b, "drum.z_surface0"));
    assert!((fa - fb).abs() < 1e-3 * 1e5, "{fa} vs {fb}");
    assert!((za - zb).abs() < 1e-3 * zb.abs(), "{za} vs {zb}");
}

#[test]
fn coupled_with_an_external_frame_matches_stand_alone() {
    // The frame (m_1 - m_d on k_d, c_d) integrated outside the FMU, as a ride FMU would, exchanging
    // mount force and drum motion every 0.1 ms (Jacobi).
    // The continuous unloading law, on which the frame changes the peak force most.
    let mut p = baseline(0.72).unwrap();
    p.unloading = UnloadingLaw::Continuous;
    p.rule = PhaseRule::PlasticFlow;
    let (k, c, mf) = (p.machine.k_d, p.machine.c_d, p.machine.m_1 - p.machine.m_d);
    let mut m = M::default();
    set_real(&mut m, "soil.model", 0.0);
    set_real(&mut m, "unloading_law", 1.0);
    set_real(&mut m, "phase_rule", 0.0);
    set_real(&mut m, "mode", 1.0);
    set_real(&mut m, "drum.ground_following", 0.0);
    m.initialize(0.0).unwrap();
    let h = 1e-4;
    let (mut yf, mut vf) = (0.0f64, 0.0f64);
    let mut peak = 0.0f64;
    for i in 0..20000 {
        let (zd, vd) = (real(&m, "drum.z"), real(&m, "drum.v"));
        let force = k * (yf - zd) + c * (vf - vd);
        set_real(&mut m, "mount.force", force);
        m.do_step(i as f64 * h, h).unwrap();
        // Frame: semi-implicit Euler with the drum motion of the step start.
        let af = -force / mf;
        vf += af * h;
        yf += vf * h;
        if i >= 20000 - 16 * 303 {
            peak = peak.max(real(&m, "soil.force"));
        }
    }
    let s = simulate_standalone(&p, 33.0, SimOptions { duration: 2.0, ..Default::default() }).unwrap();
    // The frame changes the peak force by about 1% (free mounts: 124.9 kN vs 126.2 kN); the coupled run
    // must reproduce the stand-alone value to a tenth of that effect (0.02% found).
    let mut q = p;
    q.machine.k_d = 1e3;
    q.machine.c_d = 0.0;
    let free = simulate_standalone(&q, 33.0, SimOptions { duration: 2.0, ..Default::default() }).unwrap();
    let effect = (s.peak_force - free.peak_force).abs();
    assert!(effect > 0.005 * s.peak_force, "frame effect {effect}");
    assert!((peak - s.peak_force).abs() < 0.1 * effect, "coupled {peak} vs stand-alone {}", s.peak_force);
}

#[test]
fn frequency_input_changes_without_phase_jump() {
    let mut m = M::default();
    m.initialize(0.0).unwrap();
    let h = 1e-3;
    let mut phi_unwrapped = 0.0;
    let mut prev = real(&m, "vibrator.phase");
    let mut expected = 0.0;
    for i in 0..500 {
        let f = if i < 250 { 33.0 } else { 30.0 };
        set_real(&mut m, "vibrator.frequency", f);
        m.do_step(i as f64 * h, h).unwrap();
        expected += 2.0 * std::f64::consts::PI * f * h;
        let now = real(&m, "vibrator.phase");
        let mut d = now - prev;
        if d < 0.0 {
            d += 2.0 * std::f64::consts::PI;
        }
        phi_unwrapped += d;
        prev = now;
    }
    assert!((phi_unwrapped - expected).abs() < 1e-9, "{phi_unwrapped} vs {expected}");
}

#[test]
fn bad_parameters_are_refused_with_their_name() {
    let mut m = M::default();
    m.machine.m_d = 7000.0;
    let e = m.initialize(0.0).unwrap_err();
    assert!(e.contains("m_d") && e.contains("m_1"), "{e}");
    let mut m = M::default();
    m.mode = 3;
    assert!(m.initialize(0.0).unwrap_err().contains("mode"));
    let mut m = M::default();
    m.eps = 0.99;
    let e = m.initialize(0.0).unwrap_err();
    assert!(e.contains("eps") && e.contains("0.97"), "{e}");
    let mut m = M::default();
    m.soil_from_eps = false;
    m.soil.k_sp = f64::NAN;
    assert!(m.initialize(0.0).unwrap_err().contains("k_sp"));
    let mut m = M::default();
    m.initialize(0.0).unwrap();
    m.f_v_in = 0.0;
    match m.do_step(0.0, 1e-3) {
        Err(StepError::Discard(s)) => assert!(s.contains("vibrator.frequency"), "{s}"),
        other => panic!("{other:?}"),
    }
    assert!(m.do_step(0.0, f64::NAN).is_err());
}

#[test]
fn state_round_trips_through_serialization() {
    let mut m = M::default();
    run_fmu(&mut m, 1e-3, 0.5);
    let bytes = postcard::to_allocvec(&m).unwrap();
    let mut copy: M = postcard::from_bytes(&bytes).unwrap();
    for i in 0..100 {
        m.do_step(0.5 + i as f64 * 1e-3, 1e-3).unwrap();
        copy.do_step(0.5 + i as f64 * 1e-3, 1e-3).unwrap();
    }
    assert_eq!(real(&m, "soil.force"), real(&copy, "soil.force"));
    assert_eq!(real(&m, "drum.z"), real(&copy, "drum.z"));
}

#[test]
fn ground_following_keeps_drum_z_centred_while_the_soil_sinks() {
    // The continuous unloading law on soft soil: the stationary drum sinks 5.2 mm per cycle (0.35 m in 2 s). With ground following the
    // reported drum.z stays centred on 0 within 15% of its oscillation range over the last 16 cycles.
    let mut a = M::default();
    set_real(&mut a, "eps", 0.34);
    set_real(&mut a, "soil.model", 0.0);
    set_real(&mut a, "unloading_law", 1.0);
    set_real(&mut a, "phase_rule", 0.0);
    let mut b = a.clone();
    set_real(&mut a, "drum.ground_following", 1.0);
    set_real(&mut b, "drum.ground_following", 0.0);
    let h = 1e-4;
    a.initialize(0.0).unwrap();
    b.initialize(0.0).unwrap();
    let (mut zs, mut zb_end) = (Vec::new(), 0.0);
    for i in 0..21000 {
        a.do_step(i as f64 * h, h).unwrap();
        b.do_step(i as f64 * h, h).unwrap();
        if i >= 21000 - 4848 {
            zs.push(real(&a, "drum.z"));
        }
        zb_end = real(&b, "drum.z");
    }
    let (lo, hi) = zs.iter().fold((f64::MAX, f64::MIN), |(l, u), &z| (l.min(z), u.max(z)));
    let mean = zs.iter().sum::<f64>() / zs.len() as f64;
    assert!(mean.abs() < 0.15 * (hi - lo), "mean {mean}, range {lo}..{hi}");
    assert!(hi - lo < 0.02, "range {}", hi - lo);
    assert!(zb_end < -0.2, "without ground following the drum sinks: {zb_end}");
}

#[test]
fn model_description_is_generated_and_declares_the_ports() {
    // The adapter's own table checks (names, ranges, units known to the base-unit list) pass, and the
    // coupling ports carry the attributes the ride FMU and the harness rely on.
    fmi2_slave::description::check_table::<M>(&M::variables()).unwrap();
    let xml = fmi2_slave::description::model_description::<M>().unwrap();
    for port in ["drum.z", "drum.v", "drum.a", "mount.force", "vibrator.frequency", "regime", "phase", "contact"] {
        assert!(xml.contains(&format!("name=\"{port}\"")), "{port} not in modelDescription.xml");
    }
    assert!(xml.contains("causality=\"input\""));
    // ModelStructure/Outputs lists every output, each with dependencies="" (no direct feedthrough).
    let outs = &xml[xml.find("<Outputs>").unwrap()..xml.find("</Outputs>").unwrap()];
    let n_out = M::variables().iter().filter(|v| v.causality == Causality::Output).count();
    assert_eq!(outs.matches("<Unknown ").count(), n_out);
    assert_eq!(outs.matches("dependencies=\"\"").count(), n_out);
}
