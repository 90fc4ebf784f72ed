//! `boundary`: per-call cost of the FMI boundary on a trivial model, through the slave layer's C
//! bodies in-process and through the importer (Seat.fmu).

use super::*;

/// A model whose step does nothing: the cost of the FMI boundary alone.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
pub struct Trivial {
    pub u: f64,
    pub y: f64,
}

impl Model for Trivial {
    const NAME: &'static str = "Trivial";
    const DESCRIPTION: &'static str = "y = u, nothing to integrate: the FMI boundary's own cost";
    const DOCUMENTATION: &'static str = "";
    fn variables() -> Vec<Variable<Self>> {
        vec![
            Variable::input("u", "input", |m: &Trivial| m.u, |m: &mut Trivial, v| m.u = v),
            Variable::output("y", "output", |m: &Trivial| m.y),
        ]
    }
    fn initialize(&mut self, _start_time: f64) -> std::result::Result<(), String> {
        self.y = self.u;
        Ok(())
    }
    fn do_step(&mut self, _time: f64, _step: f64) -> std::result::Result<(), StepError> {
        self.y = self.u;
        Ok(())
    }
}

/// A Trivial instance behind fmi2-slave's C bodies (the code every one of our FMUs exports),
/// called in-process through the same `unsafe extern "C"`-compatible functions a master calls
/// after dlopen (minus the indirect call).
pub struct TrivialSlave {
    c: fmi2_slave::fmi2::fmi2Component,
    _callbacks: Box<fmi2_slave::fmi2::fmi2CallbackFunctions>,
    pub time: f64,
}

impl TrivialSlave {
    pub fn new() -> Result<TrivialSlave> {
        use fmi2_slave::fmi2 as f;
        let callbacks = Box::new(f::fmi2CallbackFunctions {
            logger: None,
            allocateMemory: Some(libc::calloc),
            freeMemory: Some(libc::free),
            stepFinished: None,
            componentEnvironment: std::ptr::null_mut(),
        });
        let guid = std::ffi::CString::new(fmi2_slave::description::guid::<Trivial>()).map_err(|e| Error::Other(e.to_string()))?;
        // SAFETY: NUL-terminated strings and callbacks that outlive the call (and the instance).
        let c =
            unsafe { fmi2_slave::ffi::instantiate::<Trivial>(c"bench".as_ptr(), f::fmi2Type_fmi2CoSimulation, guid.as_ptr(), c"".as_ptr(), &*callbacks, 0, 0) };
        if c.is_null() {
            return Err(Error::Other("Trivial: fmi2Instantiate failed".into()));
        }
        let s = TrivialSlave {
            c,
            _callbacks: callbacks,
            time: 0.0,
        };
        // SAFETY: a valid component.
        let ok = unsafe {
            fmi2_slave::ffi::setup_experiment::<Trivial>(c, 0, 0.0, 0.0, 0, 0.0) == f::fmi2Status_fmi2OK
                && fmi2_slave::ffi::enter_initialization_mode::<Trivial>(c) == f::fmi2Status_fmi2OK
                && fmi2_slave::ffi::exit_initialization_mode::<Trivial>(c) == f::fmi2Status_fmi2OK
        };
        if !ok {
            return Err(Error::Other("Trivial: initialisation failed".into()));
        }
        Ok(s)
    }

    pub fn do_step(&mut self, h: f64) -> fmi2_slave::fmi2::fmi2Status {
        // SAFETY: a valid component in step mode.
        let s = unsafe { fmi2_slave::ffi::do_step::<Trivial>(self.c, self.time, h, 1) };
        self.time += h;
        s
    }

    pub fn set_real(&mut self, vrs: &[u32], values: &[f64]) -> fmi2_slave::fmi2::fmi2Status {
        // SAFETY: both slices hold vrs.len() elements.
        unsafe { fmi2_slave::ffi::set_real::<Trivial>(self.c, vrs.as_ptr(), vrs.len().min(values.len()), values.as_ptr()) }
    }

    pub fn get_real(&mut self, vrs: &[u32], out: &mut [f64]) -> fmi2_slave::fmi2::fmi2Status {
        let n = vrs.len().min(out.len());
        // SAFETY: both slices hold at least n elements.
        unsafe { fmi2_slave::ffi::get_real::<Trivial>(self.c, vrs.as_ptr(), n, out.as_mut_ptr()) }
    }
}

impl Drop for TrivialSlave {
    fn drop(&mut self) {
        // SAFETY: freed exactly once; the callbacks are dropped after.
        unsafe { fmi2_slave::ffi::free_instance::<Trivial>(self.c) }
    }
}

/// Nanoseconds per call of `f`, the best of `repeats` batches of `n` calls (the best batch is
/// the one least disturbed by other processes on a shared machine).
pub fn ns_per_call(n: usize, repeats: usize, mut f: impl FnMut() -> u32) -> f64 {
    let mut best = f64::INFINITY;
    for _ in 0..repeats {
        let t = Instant::now();
        let mut bad = 0;
        for _ in 0..n {
            // fmi2OK is 0: any other status leaves a bit set.
            bad |= f();
        }
        let dt = t.elapsed().as_secs_f64();
        assert_eq!(bad, 0, "a benchmarked FMI call did not return fmi2OK");
        best = best.min(dt / n as f64 * 1e9);
    }
    best
}

pub(super) fn boundary(t: &mut Table) -> Result<()> {
    let mut s = TrivialSlave::new()?;
    let (vr, mut out) = ([0u32], [0.0f64]);
    let n = 2_000_000;
    let step = ns_per_call(n, 5, || s.do_step(1e-3));
    let set = ns_per_call(n, 5, || s.set_real(&vr, &[1.0]));
    let get = ns_per_call(n, 5, || s.get_real(&vr, &mut out));
    t.row(
        "FMI boundary, fmi2-slave, trivial model: fmi2DoStep / fmi2SetReal(1) / fmi2GetReal(1)",
        format!("{step:.1} / {set:.1} / {get:.1} ns"),
        "in-process calls of the exported C bodies".into(),
    );
    // Through the harness's import: dlopen'ed Seat.fmu, one value per call (accessor-only calls).
    let fmu = Fmu::load(&repo_root().join("target/fmu/Seat.fmu"))?;
    let mut inst = fmu.instantiate("seat", false)?;
    let vr_of = |name: &str| {
        fmu.description
            .variables
            .iter()
            .find(|v| v.name == name)
            .map(|v| v.value_reference)
            .ok_or_else(|| Error::Other(format!("Seat.fmu has no {name}")))
    };
    let (vin, vout) = ([vr_of("floor.z")?], [vr_of("seat.force")?]);
    inst.setup_experiment(None, 0.0, None)?;
    inst.enter_initialization_mode()?;
    inst.exit_initialization_mode()?;
    let ok = |r: Result<()>| if r.is_ok() { 0 } else { 1 };
    let set = ns_per_call(n, 5, || ok(inst.set_real(&vin, &[0.0])));
    let get = ns_per_call(n, 5, || ok(inst.get_real(&vout, &mut out)));
    let mut time = 0.0;
    let step = ns_per_call(200_000, 5, || {
        let r = inst.do_step(time, 1e-3);
        time += 1e-3;
        ok(r.map(|_| ()))
    });
    t.row(
        "harness import (dlopen, status checks), Seat.fmu: fmi2SetReal(1) / fmi2GetReal(1) / fmi2DoStep (suspension-free seat)",
        format!("{set:.1} / {get:.1} / {step:.1} ns"),
        "DoStep includes the seat model".into(),
    );
    Ok(())
}
