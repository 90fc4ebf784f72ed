//! Swapping in a supplier's seat by configuration: `tests/python/supplier_seat.py`, an
//! independent Python implementation of the seat equations packaged with pythonfmu (other
//! exporter, other variable names, no units), replaces Seat.fmu in the transit vehicle's system
//! file (harness/scenarios/transit.toml: terrain, 7-DOF ride, seat force fed back to the ride) by
//! one instance entry and its variable mapping.
//! - With our seat's parameters it gives our seat's result within 1% (suspension seat and
//!   cushion only).
//! - With a different (the supplier's catalogue) parameter set the operator's response changes as
//!   the seat's physics says: the linear 2-DOF transfer function of Eq 2.8, applied to the floor
//!   motion recorded in the same run, predicts the operator acceleration of every run and the
//!   change between the parameter sets.

use cosim::system::System;
use interop_tests::{fmu_path, python_tool};
use std::path::{Path, PathBuf};
use std::process::Command;

const STEP: f64 = 1e-3;
const STOP: f64 = 70.0;
const FROM: f64 = 5.0;

/// A seat's port names in the system file.
struct Ports {
    z: &'static str,
    v: &'static str,
    force: &'static str,
    accel: &'static str,
}
const OURS: Ports = Ports { z: "floor.z", v: "floor.v", force: "seat.force", accel: "operator.a" };
const SUPPLIER: Ports = Ports { z: "base_z", v: "base_v", force: "F_floor", accel: "a_occupant" };

/// The floor velocity the seat sees (recorded for the prediction).
const FLOOR_V: &str = "ride.floor.v";

/// The shipped transit vehicle (harness/scenarios/transit.toml: terrain, 7-DOF ride, seat) with a
/// seat swapped in by configuration: its FMU, parameters (a TOML inline table) and the mapping of
/// its port names in the three seat connections and the recorded variables; nothing else changes.
fn vehicle(seat_fmu: &Path, parameters: &str, p: &Ports) -> String {
    fmu_path("Ride"); // fails with how to build it
    let scenario = Path::new(env!("CARGO_MANIFEST_DIR")).join("../harness/scenarios/transit.toml");
    let mut text = std::fs::read_to_string(&scenario).unwrap();
    // The seat's parameter line (cushion-only, with the vehicle's identified cushion) is replaced whole.
    let seat_line = text.lines().find(|l| l.starts_with("parameters = { configuration = 0")).map(str::to_string).expect("transit.toml has the seat's parameter line");
    let target = Path::new(env!("CARGO_MANIFEST_DIR")).join("../target/fmu/");
    let mut swap = |from: &str, to: &str| {
        assert!(text.contains(from), "transit.toml no longer contains {from:?}: update this test's seat swap");
        text = text.replace(from, to);
    };
    swap("fmu = \"../../target/fmu/Seat.fmu\"", &format!("fmu = \"{}\"", seat_fmu.display()));
    swap(&seat_line, &format!("parameters = {parameters}"));
    swap("to = \"seat.floor.z\"", &format!("to = \"seat.{}\"", p.z));
    swap("to = \"seat.floor.v\"", &format!("to = \"seat.{}\"", p.v));
    swap("\"seat.seat.force\"", &format!("\"seat.{}\"", p.force));
    swap("\"seat.operator.a\"", &format!("\"seat.{}\"", p.accel));
    swap("\"../../target/fmu/", &format!("\"{}", target.display()));
    text.replace("stop = 60.0", &format!("stop = {STOP:?}"))
}

/// Builds SupplierSeat.fmu from tests/python/supplier_seat.py with pythonfmu (no network).
fn supplier_fmu(dir: &Path) -> PathBuf {
    let script = Path::new(env!("CARGO_MANIFEST_DIR")).join("python/supplier_seat.py");
    let o = Command::new(python_tool("pythonfmu")).args(["build", "-f"]).arg(&script).arg("-d").arg(dir).output().expect("running pythonfmu");
    let fmu = dir.join("SupplierSeat.fmu");
    assert!(o.status.success() && fmu.is_file(), "pythonfmu build failed:\n{}{}", String::from_utf8_lossy(&o.stdout), String::from_utf8_lossy(&o.stderr));
    fmu
}

/// pythonfmu binaries call the Python C API of the host process: load the venv's libpython.
fn preload_libpython() {
    let o = Command::new(python_tool("python"))
        .args(["-c", "import sysconfig, os; print(os.path.join(sysconfig.get_config_var('LIBDIR'), sysconfig.get_config_var('LDLIBRARY')))"])
        .output()
        .unwrap();
    let lib = String::from_utf8_lossy(&o.stdout).trim().to_string();
    cosim::fmu::preload(Path::new(&lib)).unwrap_or_else(|e| panic!("cannot preload libpython {lib}: {e}"));
}

struct Run {
    floor_v: Vec<f64>,
    accel: Vec<f64>,
    force: Vec<f64>,
}

fn run(dir: &Path, name: &str, text: &str, p: &Ports) -> Run {
    let path = dir.join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    let system = System::load(&path).unwrap_or_else(|e| panic!("{name}: {e}"));
    let out = cosim::run::run(&system, None, false, false).unwrap_or_else(|e| panic!("{name}: {e}"));
    let col = |v: String| out.recording.column(&v).unwrap_or_else(|| panic!("{name}: no column {v}"));
    Run { floor_v: col(FLOOR_V.into()), accel: col(format!("seat.{}", p.accel)), force: col(format!("seat.{}", p.force)) }
}

fn tail(x: &[f64]) -> &[f64] {
    &x[(FROM / STEP).round() as usize..]
}

fn rms_ac(x: &[f64]) -> f64 {
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64).sqrt()
}

/// (relative rms difference, largest difference / peak) of b against a, over t >= FROM.
fn agreement(a: &[f64], b: &[f64]) -> (f64, f64) {
    let (a, b) = (tail(a), tail(b));
    let peak = a.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let worst = a.iter().zip(b).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
    ((rms_ac(a) - rms_ac(b)).abs() / rms_ac(a), worst / peak)
}

#[derive(Clone, Copy)]
struct C(f64, f64);
impl C {
    fn add(self, o: C) -> C {
        C(self.0 + o.0, self.1 + o.1)
    }
    fn sub(self, o: C) -> C {
        C(self.0 - o.0, self.1 - o.1)
    }
    fn mul(self, o: C) -> C {
        C(self.0 * o.0 - self.1 * o.1, self.0 * o.1 + self.1 * o.0)
    }
    fn div(self, o: C) -> C {
        let d = o.0 * o.0 + o.1 * o.1;
        C((self.0 * o.0 + self.1 * o.1) / d, (self.1 * o.0 - self.0 * o.1) / d)
    }
    fn norm2(self) -> f64 {
        self.0 * self.0 + self.1 * self.1
    }
}

/// Linear seat (Eq 2.8 without friction and stops): masses, cushion and suspension.
/// `k_s = None`: cushion only (the pan moves with the floor).
struct SeatModel {
    m_h: f64,
    m_s: f64,
    k_h: f64,
    c_h: f64,
    k_s: Option<(f64, f64)>,
}

impl SeatModel {
    /// Operator acceleration per floor velocity at angular frequency w: j w Z_h / Z_b.
    fn accel_per_velocity(&self, w: f64) -> C {
        let kh = C(self.k_h, w * self.c_h);
        // Operator on the cushion over the pan: Z_h = K_h / (K_h - m_h w^2) Z_pan.
        let g = kh.div(kh.sub(C(self.m_h * w * w, 0.0)));
        let t = match self.k_s {
            None => g,
            Some((k, c)) => {
                // Pan on the suspension: (K_s + K_h (1 - G) - m_s w^2) Z_pan = K_s Z_b.
                let ks = C(k, w * c);
                g.mul(ks).div(ks.add(kh.mul(C(1.0, 0.0).sub(g))).sub(C(self.m_s * w * w, 0.0)))
            }
        };
        C(0.0, w).mul(t)
    }
}

/// In-place radix-2 FFT (length a power of two).
fn fft(x: &mut [C]) {
    let n = x.len();
    let mut j = 0;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            x.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let a = -2.0 * std::f64::consts::PI / len as f64;
        for start in (0..n).step_by(len) {
            for k in 0..len / 2 {
                let w = C((a * k as f64).cos(), (a * k as f64).sin());
                let u = x[start + k];
                let v = x[start + k + len / 2].mul(w);
                x[start + k] = u.add(v);
                x[start + k + len / 2] = u.sub(v);
            }
        }
        len <<= 1;
    }
}

/// Hann-windowed spectrum of the last 2^16 samples (65.5 s at 1 kHz). The window smooths the
/// spectrum over ~4 bins (0.06 Hz), fine against the seat resonances' widths (> 0.5 Hz).
fn spectrum(x: &[f64]) -> Vec<C> {
    let n = 1 << 16;
    let x = &x[x.len() - n..];
    let mean = x.iter().sum::<f64>() / n as f64;
    let mut s: Vec<C> = x.iter().enumerate().map(|(i, v)| C((v - mean) * (0.5 - 0.5 * (2.0 * std::f64::consts::PI * i as f64 / n as f64).cos()), 0.0)).collect();
    fft(&mut s);
    s
}

/// (simulated, predicted) operator acceleration energy between 0.3 and 40 Hz: the run's own
/// spectrum, and the transfer function times the spectrum of the run's floor velocity.
fn energies(r: &Run, seat: &SeatModel) -> (f64, f64) {
    let (a, v) = (spectrum(&r.accel), spectrum(&r.floor_v));
    let df = 1.0 / (a.len() as f64 * STEP);
    let (mut sim, mut pred) = (0.0, 0.0);
    for k in (0.3 / df).ceil() as usize..=(40.0 / df) as usize {
        let w = 2.0 * std::f64::consts::PI * k as f64 * df;
        sim += a[k].norm2();
        pred += seat.accel_per_velocity(w).mul(v[k]).norm2();
    }
    (sim, pred)
}

fn start_value(md: &cosim::fmu::ModelDescription, name: &str) -> f64 {
    md.variable(name).and_then(|v| v.start.as_deref()).and_then(|s| s.parse().ok()).unwrap_or_else(|| panic!("Seat.fmu has no numeric start value for {name}"))
}

#[test]
fn a_supplier_seat_swapped_in_by_configuration_matches_ours_and_follows_its_physics() {
    let dir = tempfile::tempdir().unwrap();
    let seat = fmu_path("Seat");
    let supplier = supplier_fmu(dir.path());
    preload_libpython();

    // Our seat's parameters, from its model description, given to the supplier's under its names.
    let (md, _unpacked) = cosim::fmu::read_description(&seat).unwrap();
    let [m_h, m_s, k_h, c_h, k_s, c_s] = ["m_h", "m_s", "k_h", "c_h", "k_s", "c_s"].map(|n| start_value(&md, n));
    let same = |suspended: i32| format!("{{ suspended = {suspended}, m_occ = {m_h:?}, m_pan = {m_s:?}, k_c = {k_h:?}, c_c = {c_h:?}, k_susp = {k_s:?}, c_susp = {c_s:?} }}");
    let catalogue = SeatModel { m_h: 60.0, m_s: 12.0, k_h: 30.0e3, c_h: 600.0, k_s: Some((2.9e3, 360.0)) };
    let catalogue_text = format!(
        "{{ suspended = 1, m_occ = {:?}, m_pan = {:?}, k_c = {:?}, c_c = {:?}, k_susp = {:?}, c_susp = {:?} }}",
        catalogue.m_h,
        catalogue.m_s,
        catalogue.k_h,
        catalogue.c_h,
        catalogue.k_s.unwrap().0,
        catalogue.k_s.unwrap().1
    );

    // The swapped vehicle exports to SSP like any other, and libcosim runs it (the pythonfmu seat
    // inside libcosim's process) to the harness's Jacobi result; 20 s keep the Python seat quick.
    // libcosim runs in its own process while this one runs the comparisons below.
    let catalogue_vehicle = vehicle(&supplier, &catalogue_text, &SUPPLIER);
    let path = dir.path().join("catalogue.toml");
    std::fs::write(&path, &catalogue_vehicle).unwrap();
    let mut system = System::load(&path).unwrap();
    system.experiment.stop = 20.0;
    system.experiment.algorithm = cosim::system::Algorithm::Jacobi;
    let ssp = dir.path().join("catalogue.ssp");
    cosim::ssp::export(&system, &fmu_path("Terrain"), &ssp).unwrap_or_else(|e| panic!("export-ssp: {e}"));
    let names = [FLOOR_V.to_string(), format!("seat.{}", SUPPLIER.accel), format!("seat.{}", SUPPLIER.force)];
    let csv = dir.path().join("libcosim.csv");
    let mut libcosim = Command::new(python_tool("python"))
        .arg(Path::new(env!("CARGO_MANIFEST_DIR")).join("python/run_libcosim.py"))
        .arg(&ssp)
        .args([format!("{STEP:?}"), "20.0".into()])
        .arg(&csv)
        .args(&names)
        // To a file: a full pipe would stall libcosim until this process reads it.
        .stdout(std::fs::File::create(dir.path().join("libcosim.log")).unwrap())
        .stderr(std::process::Stdio::from(std::fs::File::create(dir.path().join("libcosim.err")).unwrap()))
        .spawn()
        .unwrap();

    let mut predictions = Vec::new();
    for (configuration, suspended) in [(1, 1), (0, 0)] {
        // Suspension by k_s, c_s (configuration 1), and cushion only.
        let ours = run(dir.path(), &format!("ours{configuration}"), &vehicle(&seat, &format!("{{ configuration = {configuration} }}"), &OURS), &OURS);
        let theirs = run(dir.path(), &format!("supplier{suspended}"), &vehicle(&supplier, &same(suspended), &SUPPLIER), &SUPPLIER);
        for (what, a, b) in [("operator acceleration", &ours.accel, &theirs.accel), ("seat force", &ours.force, &theirs.force), ("floor velocity (ride)", &ours.floor_v, &theirs.floor_v)] {
            let (drms, dpeak) = agreement(a, b);
            println!("configuration {configuration}: supplier vs ours, {what}: rms {:.4}%, largest difference {:.4}% of peak", 100.0 * drms, 100.0 * dpeak);
            assert!(drms < 0.01 && dpeak < 0.01, "configuration {configuration}, {what}: supplier differs from ours by {:.3}% in rms, {:.3}% of the peak", 100.0 * drms, 100.0 * dpeak);
        }
        let model = SeatModel { m_h, m_s, k_h, c_h, k_s: (suspended == 1).then_some((k_s, c_s)) };
        predictions.push((format!("ours, configuration {configuration}"), energies(&ours, &model)));
        predictions.push((format!("supplier, suspended = {suspended}"), energies(&theirs, &model)));
    }
    let other = run(dir.path(), "catalogue", &catalogue_vehicle, &SUPPLIER);
    predictions.push(("supplier, catalogue parameters".into(), energies(&other, &catalogue)));

    // Every run's operator acceleration is what the transfer function makes of its floor motion.
    for (what, (sim, pred)) in &predictions {
        let ratio = (sim / pred).sqrt();
        println!("{what}: simulated / predicted operator acceleration rms (0.3-40 Hz) = {ratio:.4}");
        assert!((ratio - 1.0).abs() < 0.01, "{what}: simulated rms is {ratio} of the transfer function's prediction");
    }
    // The supplier's own parameter set changes the response by what the physics predicts, and by
    // a material amount.
    let (same_sim, same_pred) = predictions[1].1;
    let (cat_sim, cat_pred) = predictions[4].1;
    let (simulated, predicted) = ((cat_sim / same_sim).sqrt(), (cat_pred / same_pred).sqrt());
    println!("catalogue / project parameters, operator acceleration rms: simulated {simulated:.4}, predicted {predicted:.4}");
    assert!((simulated / predicted - 1.0).abs() < 0.01, "change of the rms: simulated x{simulated}, predicted x{predicted}");
    assert!((simulated - 1.0).abs() > 0.1, "the parameter sets should differ materially: x{simulated}");

    let ours = cosim::run::run(&system, None, false, false).unwrap_or_else(|e| panic!("harness: {e}"));
    let status = libcosim.wait().unwrap();
    let log = |name: &str| std::fs::read_to_string(dir.path().join(name)).unwrap_or_default();
    assert!(status.success(), "run_libcosim.py failed:\n{}{}", log("libcosim.log"), log("libcosim.err"));
    let text = std::fs::read_to_string(&csv).unwrap();
    let rows: Vec<Vec<f64>> = text.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).collect();
    for (j, name) in names.iter().enumerate() {
        // libcosim's row k is t = (k + 1) STEP; the harness's row k is t = k STEP.
        let a = &ours.recording.column(name).unwrap()[1..];
        let b: Vec<f64> = rows.iter().map(|r| r[j + 1]).collect();
        let (drms, dpeak) = agreement(a, &b);
        println!("libcosim vs harness (Jacobi), swapped seat, {name}: rms {:.4}%, largest difference {:.4}% of peak", 100.0 * drms, 100.0 * dpeak);
        assert!(drms < 0.01 && dpeak < 0.01, "libcosim vs harness on the swapped seat's {name}: {:.3}% rms, {:.3}% of the peak", 100.0 * drms, 100.0 * dpeak);
    }
}
