//! ModelStructure of every shipped FMU checked against the FMU's own behaviour, through its C API:
//! an unknown declared independent of an input does not move when that input moves (initial
//! unknowns: the input set before fmi2ExitInitializationMode; outputs: set at a communication
//! point without a step), and in the linear models (Ride, Seat) every declared dependency moves.
//! The perturbations (0.37 and -29 times max(1, |start|)) differ from those fmi2-slave derives the
//! declaration with, and the modelDescription.xml is read by the harness's parser.

use fmi_sys::fmi2::*;
use cosim::fmu::description::{ModelDescription, Unknown};
use cosim::fmu::{Causality, VarType};
use interop_tests::{RawFmu, SHIPPED_FMUS, c, take_messages};
use std::ptr::null_mut;

const OK: fmi2Status = fmi2Status_fmi2OK;

struct Api {
    fmu: RawFmu,
    md: ModelDescription,
    instantiate: unsafe extern "C" fn(fmi2String, fmi2Type, fmi2String, fmi2String, *const fmi2CallbackFunctions, fmi2Boolean, fmi2Boolean) -> fmi2Component,
    free: unsafe extern "C" fn(fmi2Component),
    setup: unsafe extern "C" fn(fmi2Component, fmi2Boolean, f64, f64, fmi2Boolean, f64) -> fmi2Status,
    enter: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    exit: unsafe extern "C" fn(fmi2Component) -> fmi2Status,
    get_real: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut f64) -> fmi2Status,
    get_integer: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut i32) -> fmi2Status,
    get_boolean: unsafe extern "C" fn(fmi2Component, *const u32, usize, *mut i32) -> fmi2Status,
    set_real: unsafe extern "C" fn(fmi2Component, *const u32, usize, *const f64) -> fmi2Status,
    set_integer: unsafe extern "C" fn(fmi2Component, *const u32, usize, *const i32) -> fmi2Status,
    do_step: unsafe extern "C" fn(fmi2Component, f64, f64, fmi2Boolean) -> fmi2Status,
    get_state: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status,
    set_state: unsafe extern "C" fn(fmi2Component, fmi2FMUstate) -> fmi2Status,
    free_state: unsafe extern "C" fn(fmi2Component, *mut fmi2FMUstate) -> fmi2Status,
    callbacks: fmi2CallbackFunctions,
}

macro_rules! f {
    ($fmu:expr, $ty:ty, $name:literal) => {
        $fmu.function::<$ty>($name).expect(concat!($name, " exported"))
    };
}

impl Api {
    fn open(name: &str) -> Api {
        let fmu = RawFmu::open(name);
        let md = ModelDescription::parse(&fmu.model_description, name).unwrap();
        Api {
            instantiate: f!(fmu, fmi2InstantiateTYPE, "fmi2Instantiate"),
            free: f!(fmu, fmi2FreeInstanceTYPE, "fmi2FreeInstance"),
            setup: f!(fmu, fmi2SetupExperimentTYPE, "fmi2SetupExperiment"),
            enter: f!(fmu, fmi2EnterInitializationModeTYPE, "fmi2EnterInitializationMode"),
            exit: f!(fmu, fmi2ExitInitializationModeTYPE, "fmi2ExitInitializationMode"),
            get_real: f!(fmu, fmi2GetRealTYPE, "fmi2GetReal"),
            get_integer: f!(fmu, fmi2GetIntegerTYPE, "fmi2GetInteger"),
            get_boolean: f!(fmu, fmi2GetBooleanTYPE, "fmi2GetBoolean"),
            set_real: f!(fmu, fmi2SetRealTYPE, "fmi2SetReal"),
            set_integer: f!(fmu, fmi2SetIntegerTYPE, "fmi2SetInteger"),
            do_step: f!(fmu, fmi2DoStepTYPE, "fmi2DoStep"),
            get_state: f!(fmu, fmi2GetFMUstateTYPE, "fmi2GetFMUstate"),
            set_state: f!(fmu, fmi2SetFMUstateTYPE, "fmi2SetFMUstate"),
            free_state: f!(fmu, fmi2FreeFMUstateTYPE, "fmi2FreeFMUstate"),
            callbacks: RawFmu::callbacks(),
            md,
            fmu,
        }
    }

    /// Value of the variable at 0-based `index`, as f64.
    fn get(&self, inst: fmi2Component, index: usize) -> f64 {
        let v = &self.md.variables[index];
        let vr = [v.value_reference];
        let (mut real, mut int) = ([0.0], [0]);
        let status = unsafe {
            match v.ty {
                VarType::Real => (self.get_real)(inst, vr.as_ptr(), 1, real.as_mut_ptr()),
                VarType::Integer => (self.get_integer)(inst, vr.as_ptr(), 1, int.as_mut_ptr()),
                _ => (self.get_boolean)(inst, vr.as_ptr(), 1, int.as_mut_ptr()),
            }
        };
        assert_eq!(status, OK, "{}: get failed: {:?}", v.name, take_messages(&self.md.model_name));
        if v.ty == VarType::Real { real[0] } else { int[0] as f64 }
    }

    fn set_input(&self, inst: fmi2Component, index: usize, x: f64) {
        let v = &self.md.variables[index];
        assert_eq!(v.ty, VarType::Real, "{}: the shipped FMUs' inputs are Real", v.name);
        assert_eq!(unsafe { (self.set_real)(inst, [v.value_reference].as_ptr(), 1, [x].as_ptr()) }, OK, "{} = {x}: {:?}", v.name, take_messages(&self.md.model_name));
    }

    /// A new instance with integer parameters set, in initialisation mode.
    fn initialising(&self, parameters: &[(&str, i32)]) -> fmi2Component {
        let name = self.md.model_name.as_str();
        unsafe {
            let inst = (self.instantiate)(c(name).as_ptr(), fmi2Type_fmi2CoSimulation, self.fmu.guid.as_ptr(), c("file:///tmp").as_ptr(), &self.callbacks, 0, 0);
            assert!(!inst.is_null(), "{name}: fmi2Instantiate failed: {:?}", take_messages(name));
            for (p, value) in parameters {
                assert_eq!((self.set_integer)(inst, [self.fmu.vr(p)].as_ptr(), 1, [*value].as_ptr()), OK, "{p} = {value}");
            }
            assert_eq!((self.setup)(inst, 0, 0.0, 0.0, 0, 0.0), OK);
            assert_eq!((self.enter)(inst), OK);
            inst
        }
    }

    fn inputs(&self) -> Vec<usize> {
        (0..self.md.variables.len()).filter(|&i| self.md.variables[i].causality == Causality::Input).collect()
    }

    /// The values each input is moved to: away from its start, within its declared range.
    fn perturbations(&self, index: usize) -> Vec<f64> {
        let v = &self.md.variables[index];
        let x0: f64 = v.start.as_deref().map_or(0.0, |s| s.parse().unwrap());
        let scale = x0.abs().max(1.0);
        [0.37, -29.0].iter().map(|f| (x0 + f * scale).clamp(v.min.unwrap_or(f64::MIN), v.max.unwrap_or(f64::MAX))).filter(|&x| x != x0).collect()
    }
}

/// The declared dependencies, 0-based; every Unknown must carry the attribute (without it an
/// unknown depends on every known, which is not what these FMUs mean).
fn declared(md: &ModelDescription, unknowns: &[Unknown], what: &str) -> Vec<(usize, Vec<usize>)> {
    unknowns
        .iter()
        .map(|u| {
            let deps = u.dependencies.as_ref().unwrap_or_else(|| panic!("{}: {what} {} has no dependencies attribute", md.model_name, md.variables[u.index - 1].name));
            (u.index - 1, deps.iter().map(|d| d - 1).collect())
        })
        .collect()
}

/// Parameter sets probed per FMU: the start values and each other variant of the main switch.
fn variants(fmu: &str) -> Vec<Vec<(&'static str, i32)>> {
    match fmu {
        // Both machines: the declaration is measured over every discrete parameter, and an
        // initial acceleration can move by rounding in one machine's static equilibrium only.
        "Ride" => vec![vec![], vec![("dof", 7)], vec![("dof", 2)], vec![("machine", 4)], vec![("machine", 4), ("dof", 7)], vec![("machine", 4), ("dof", 2)]],
        "Seat" => vec![vec![], vec![("configuration", 1)], vec![("configuration", 2)]],
        "Compaction" => vec![vec![], vec![("mode", 1)]],
        _ => vec![vec![]],
    }
}

const LINEAR: [&str; 2] = ["Ride", "Seat"];

/// Records, per (unknown, input), whether the input moved the unknown; panics on a move the
/// declaration says cannot happen.
fn compare(api: &Api, unknowns: &[(usize, Vec<usize>)], before: &[f64], after: &[f64], input: usize, x: f64, when: &str, moved: &mut Vec<(usize, usize)>) {
    let var = |i: usize| api.md.variables[i].name.as_str();
    for ((k, deps), (&b, &a)) in unknowns.iter().zip(before.iter().zip(after)) {
        let same = a == b || (a.is_nan() && b.is_nan());
        if !same {
            assert!(deps.contains(&input), "{}: {} is declared independent of {} but moves {b} -> {a} when {} = {x} {when}", api.md.model_name, var(*k), var(input), var(input));
            moved.push((*k, input));
        }
    }
}

/// Every declared dependency moved in some probe (linear models only).
fn assert_real(api: &Api, unknowns: &[(usize, Vec<usize>)], moved: &[(usize, usize)], what: &str) {
    if !LINEAR.contains(&api.md.model_name.as_str()) {
        return;
    }
    for (k, deps) in unknowns {
        for j in deps.iter().filter(|&&j| api.md.variables[j].causality == Causality::Input) {
            assert!(moved.contains(&(*k, *j)), "{}: {what} {} is declared to depend on {}, which never moved it", api.md.model_name, api.md.variables[*k].name, api.md.variables[*j].name);
        }
    }
}

#[test]
fn initial_unknowns_move_exactly_with_their_declared_inputs() {
    for name in SHIPPED_FMUS {
        let api = Api::open(name);
        let unknowns = declared(&api.md, api.md.initial_unknowns.as_deref().expect("InitialUnknowns present"), "initial unknown");
        let indices: Vec<usize> = unknowns.iter().map(|u| u.0).collect();
        let mut moved = Vec::new();
        let mut probes = 0;
        for parameters in variants(name) {
            let reference = api.initialising(&parameters);
            let before: Vec<f64> = indices.iter().map(|&k| api.get(reference, k)).collect();
            unsafe { (api.free)(reference) };
            for j in api.inputs() {
                for x in api.perturbations(j) {
                    let inst = api.initialising(&parameters);
                    api.set_input(inst, j, x);
                    // Read as a master does in initialisation mode, and again after leaving it.
                    let during: Vec<f64> = indices.iter().map(|&k| api.get(inst, k)).collect();
                    compare(&api, &unknowns, &before, &during, j, x, &format!("in initialisation mode ({parameters:?})"), &mut moved);
                    assert_eq!(unsafe { (api.exit)(inst) }, OK);
                    let after: Vec<f64> = indices.iter().map(|&k| api.get(inst, k)).collect();
                    compare(&api, &unknowns, &before, &after, j, x, &format!("before fmi2ExitInitializationMode ({parameters:?})"), &mut moved);
                    unsafe { (api.free)(inst) };
                    probes += 1;
                }
            }
        }
        assert_real(&api, &unknowns, &moved, "initial unknown");
        assert_eq!(probes == 0, api.inputs().is_empty(), "{name}: every input probed");
        // The defect of issue 13: Ride's floor.z and Seat's operator.z, seat.z at initialisation.
        let depends = |unknown: &str, input: &str| {
            let (k, j) = (api.md.variables.iter().position(|v| v.name == unknown).unwrap(), api.md.variables.iter().position(|v| v.name == input).unwrap());
            unknowns.iter().any(|(i, d)| *i == k && d.contains(&j))
        };
        match *name {
            "Ride" => {
                for input in ["drum.z", "rear.z", "seat.force", "engine.moment"] {
                    assert!(depends("floor.z", input), "Ride: floor.z must depend on {input} at initialisation");
                }
            }
            "Seat" => assert!(depends("operator.z", "floor.z") && depends("seat.z", "floor.z")),
            _ => {}
        }
    }
}

#[test]
fn outputs_move_at_a_communication_point_exactly_with_their_declared_inputs() {
    for name in SHIPPED_FMUS {
        let api = Api::open(name);
        let outputs = declared(&api.md, &api.md.outputs, "output");
        let n_outputs = api.md.variables.iter().filter(|v| v.causality == Causality::Output).count();
        assert_eq!(outputs.len(), n_outputs, "{name}: ModelStructure/Outputs lists every output");
        let indices: Vec<usize> = outputs.iter().map(|u| u.0).collect();
        let h = api.md.default_experiment.step_size.unwrap();
        let mut moved = Vec::new();
        for parameters in variants(name) {
            let inst = api.initialising(&parameters);
            assert_eq!(unsafe { (api.exit)(inst) }, OK);
            // At the start and after 50 steps with every input moved (away from rest).
            for point in 0..2 {
                if point == 1 {
                    for j in api.inputs() {
                        api.set_input(inst, j, api.perturbations(j)[0]);
                    }
                    for i in 0..50 {
                        assert_eq!(unsafe { (api.do_step)(inst, i as f64 * h, h, 0) }, OK, "{name}: step {i}");
                    }
                }
                let mut state: fmi2FMUstate = null_mut();
                assert_eq!(unsafe { (api.get_state)(inst, &mut state) }, OK);
                let before: Vec<f64> = indices.iter().map(|&k| api.get(inst, k)).collect();
                for j in api.inputs() {
                    for x in api.perturbations(j) {
                        api.set_input(inst, j, x);
                        let after: Vec<f64> = indices.iter().map(|&k| api.get(inst, k)).collect();
                        compare(&api, &outputs, &before, &after, j, x, &format!("at a communication point ({parameters:?}, point {point})"), &mut moved);
                        assert_eq!(unsafe { (api.set_state)(inst, state) }, OK);
                    }
                }
                assert_eq!(unsafe { (api.free_state)(inst, &mut state) }, OK);
            }
            unsafe { (api.free)(inst) };
        }
        assert_real(&api, &outputs, &moved, "output");
    }
}
