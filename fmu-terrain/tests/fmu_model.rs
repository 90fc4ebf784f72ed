//! TerrainFmu through the Model trait and through the slave layer's state machine: its outputs
//! must equal the library terrain (the harness's built-in terrain) for the same parameters.

use fmi2_slave::instance::{Instance, Status};
use fmi2_slave::logging::Logger;
use fmi2_slave::{Model, Variable};
use fmu_terrain::fmu::{PROFILE_PLANK, PROFILE_TRACK, PROFILE_TWO_SLOPE};
use fmu_terrain::{Band, Plank, RandomProfile, Spectrum, Surface, Terrain, TerrainFmu, TerrainInputs};
use std::sync::Arc;

/// A model with some parameters changed from the start values.
fn with(f: impl FnOnce(&mut TerrainFmu)) -> TerrainFmu {
    let mut m = TerrainFmu::default();
    f(&mut m);
    m
}

fn outputs(m: &TerrainFmu) -> [f64; 4] {
    let vars = TerrainFmu::variables();
    ["front.z", "front.v", "rear.z", "rear.v"].map(|name| vars.iter().find(|v| v.name == name).unwrap().value_f64(m))
}

fn lib(i: TerrainInputs) -> [f64; 4] {
    [i.front_z, i.front_v, i.rear_z, i.rear_v]
}

/// Steps of 1 ms from t0 = 2 s, the master's time accumulated as t += h: the FMU's outputs at
/// each communication point equal the library terrain at t - t0, bit for bit.
fn assert_reproduces(fmu: &mut TerrainFmu, terrain: &Terrain, steps: usize) {
    let (t0, h) = (2.0, 1e-3);
    fmu.initialize(t0).unwrap();
    assert_eq!(outputs(fmu), lib(terrain.inputs(0.0)));
    let mut t = t0;
    for _ in 0..steps {
        fmu.do_step(t, h).unwrap();
        t += h;
        assert_eq!(outputs(fmu), lib(terrain.inputs(t - t0)), "at t = {t}");
    }
}

#[test]
fn track_fmu_equals_library_profile() {
    let mut fmu = with(|m| { m.seed = 17; m.speed = 10.0 / 3.6; m.wheelbase = 2.9; m.x_start = 1.5; });
    assert_eq!(fmu.profile, PROFILE_TRACK);
    let p = RandomProfile::new(Spectrum::test_track(), Band::default_realisation(), 17).unwrap();
    let terrain = Terrain::new(Surface::Random(Arc::new(p)), 10.0 / 3.6, 2.9, 1.5).unwrap();
    assert_reproduces(&mut fmu, &terrain, 3000);
    assert!(outputs(&fmu).iter().any(|v| *v != 0.0));
}

#[test]
fn iso_class_and_custom_fmu_equal_library() {
    let small = Band { n_min: 0.05, n_max: 20.0, length: 512.0 };
    for class in 1..=8 {
        let mut fmu = with(|m| { m.profile = class; m.seed = 3; m.psd_scale = 2.0; m.n_min = small.n_min; m.n_max = small.n_max; m.length = small.length; });
        let spec = Spectrum::iso8608(class as usize - 1).unwrap().scaled(2.0).unwrap();
        let terrain = Terrain::new(Surface::Random(Arc::new(RandomProfile::new(spec, small, 3).unwrap())), fmu.speed, fmu.wheelbase, 0.0).unwrap();
        assert_reproduces(&mut fmu, &terrain, 200);
    }
    let mut fmu = with(|m| { m.profile = PROFILE_TWO_SLOPE; m.custom_s0 = 1e-5; m.custom_w1 = 2.0; m.custom_w2 = 1.5; m.n_min = small.n_min; m.n_max = small.n_max; m.length = small.length; });
    let spec = Spectrum::two_slope(fmu.custom_n0, 1e-5, 2.0, 1.5).unwrap();
    let terrain = Terrain::new(Surface::Random(Arc::new(RandomProfile::new(spec, small, 1).unwrap())), fmu.speed, fmu.wheelbase, 0.0).unwrap();
    assert_reproduces(&mut fmu, &terrain, 200);
}

/// The plank at 6 km/h: the FMU reproduces the library and the drum rises after position / v.
#[test]
fn plank_fmu_equals_library() {
    let v = 6.0 / 3.6;
    let mut fmu = with(|m| { m.profile = PROFILE_PLANK; m.speed = v; m.plank_position = 0.5; });
    let plank = Plank::new(0.5, 0.05, 0.10, fmu.plank_edge).unwrap();
    let terrain = Terrain::new(Surface::Plank(plank), v, fmu.wheelbase, 0.0).unwrap();
    assert_reproduces(&mut fmu, &terrain, 3000);
    let peak = terrain.sample(1000.0, 3000).iter().map(|i| i.front_z).fold(0.0, f64::max);
    assert_eq!(peak, 0.05);
}

#[test]
fn variable_table_is_valid() {
    let vars = TerrainFmu::variables();
    fmi2_slave::description::check_table::<TerrainFmu>(&vars).unwrap();
    let xml = fmi2_slave::description::model_description::<TerrainFmu>().unwrap();
    for name in ["front.z", "front.v", "rear.z", "rear.v", "profile", "seed", "speed", "wheelbase", "delay"] {
        assert!(xml.contains(&format!("name=\"{name}\"")), "{name} missing from the model description");
    }
    assert!(xml.contains(r#"<Unknown index="19" dependencies=""/>"#), "front.z is time-driven");
    // Every start value lies in its declared range.
    let m = TerrainFmu::default();
    for v in &vars {
        if v.is_settable() {
            v.check_range(v.value_f64(&m)).unwrap();
        }
    }
    let delay = vars.iter().find(|v| v.name == "delay").unwrap().value_f64(&with(|m| { m.speed = 2.0; m.wheelbase = 3.0; }));
    assert_eq!(delay, 1.5);
}

#[test]
fn bad_parameters_are_refused_with_their_name() {
    let e = with(|m| { m.profile = 11; }).initialize(0.0).unwrap_err();
    assert!(e.contains("profile") && e.contains("10 (custom two-slope)"), "{e}");
    let e = with(|m| { m.seed = -1; }).initialize(0.0).unwrap_err();
    assert!(e.contains("seed"), "{e}");
    let e = with(|m| { m.n_min = 70.0; }).initialize(0.0).unwrap_err();
    assert!(e.contains("n_min"), "{e}");
    let e = with(|m| { m.profile = PROFILE_PLANK; m.plank_edge = 0.5; }).initialize(0.0).unwrap_err();
    assert!(e.contains("plank_edge"), "{e}");
}

/// Through the slave layer's state machine (set in initialisation mode, get, step, FMU state
/// snapshot/restore and postcard round trip): outputs still equal the library terrain.
#[test]
fn through_the_slave_layer_with_state_round_trip() {
    let mut inst: Instance<TerrainFmu> = Instance::new(Logger::silent("terrain"));
    assert_eq!(inst.setup_experiment(None, 0.0, Some(10.0)), Status::Ok);
    assert_eq!(inst.enter_initialization_mode(), Status::Ok);
    let speed = fmi2_vr("speed");
    let st = inst.set_values(&[speed], &[4.0], |v: f64| v);
    assert_eq!(st, Status::Ok);
    // Out of range is refused with the variable's name (the slave layer's range check).
    assert_ne!(inst.set_values(&[speed], &[-1.0], |v: f64| v), Status::Ok);
    assert_eq!(inst.exit_initialization_mode(), Status::Ok);
    let p = RandomProfile::new(Spectrum::test_track(), Band::default_realisation(), 1).unwrap();
    let terrain = Terrain::new(Surface::Random(Arc::new(p)), 4.0, inst.model.wheelbase, 0.0).unwrap();
    let outs: Vec<u32> = ["front.z", "front.v", "rear.z", "rear.v"].iter().map(|n| fmi2_vr(n)).collect();
    let mut got = [0.0; 4];
    let mut t = 0.0;
    for _ in 0..500 {
        assert_eq!(inst.do_step(t, 0.002), Status::Ok);
        t += 0.002;
    }
    let snap = inst.snapshot();
    let bytes = postcard::to_allocvec(&snap).unwrap();
    let t_snap = t;
    for _ in 0..500 {
        assert_eq!(inst.do_step(t, 0.002), Status::Ok);
        t += 0.002;
    }
    assert_eq!(inst.get_values(&outs, &mut got, |v: f64| v), Status::Ok);
    assert_eq!(got, lib(terrain.inputs(t)));
    let after = got;
    // Restore the deserialised state (its realisation is rebuilt lazily) and redo the steps.
    let restored: fmi2_slave::instance::Snapshot<TerrainFmu> = postcard::from_bytes(&bytes).unwrap();
    inst.restore(&restored);
    let mut t = t_snap;
    for _ in 0..500 {
        assert_eq!(inst.do_step(t, 0.002), Status::Ok);
        t += 0.002;
    }
    assert_eq!(inst.get_values(&outs, &mut got, |v: f64| v), Status::Ok);
    assert_eq!(got, after);
}

/// The value reference of a variable as the slave layer numbers them (index in the table).
fn fmi2_vr(name: &str) -> u32 {
    TerrainFmu::variables().iter().position(|v: &Variable<TerrainFmu>| v.name == name).unwrap() as u32
}
