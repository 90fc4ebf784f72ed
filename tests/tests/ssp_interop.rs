//! The SSP package `harness export-ssp` writes, run by third-party masters: libcosim (libcosimpy's
//! libcosimc) and FMPy's `simulate_ssp` give the harness's results within 1%; the package follows
//! SSP 1.0 (the standard's XSD as shipped with FMPy, plus the rules the schema cannot express).
//!
//! The system is the full transit vehicle of harness/scenarios/transit.toml: terrain (built-in in
//! the harness, Terrain.fmu in the package), the 7-DOF ride FMU and the cushion seat, coupled both
//! ways (floor motion to the seat, seat force back to the ride).

use cosim::system::{Algorithm, System};
use interop_tests::{fmu_path, python_tool};
use std::io::{Read, Write};
use std::path::{Path, PathBuf};
use std::process::Command;

const STEP: f64 = 1e-3;
const STOP: f64 = 40.0;
/// Statistics leave out the start transient.
const FROM: f64 = 5.0;
/// FMPy's simulate_ssp starts every connector at 0 instead of propagating the outputs to the
/// inputs during initialisation: the ride FMU starts with a step of the drum elevation (1 cm here),
/// whose transient decays with the body modes (to 6% of the peak at 8 s, 0.2% at 14 s, 0.05% at
/// 18 s, measured): compare after it.
const FROM_FMPY: f64 = 20.0;

fn python_script(name: &str) -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("python").join(name)
}

/// Runs a script of tests/python with the project venv's Python; fails with its output.
fn run_python(script: &str, args: &[String]) -> String {
    let out = Command::new(python_tool("python")).arg(python_script(script)).args(args).output().expect("running the venv's python");
    assert!(out.status.success(), "{script} {args:?} failed:\n{}{}", String::from_utf8_lossy(&out.stdout), String::from_utf8_lossy(&out.stderr));
    String::from_utf8_lossy(&out.stdout).into_owned()
}

/// The vehicle the proofs run: the shipped transit scenario (terrain + 7-DOF ride + cushion seat,
/// harness/scenarios/transit.toml) cut to STOP, and the variables it records.
fn vehicle() -> (System, Vec<String>) {
    fmu_path("Ride"); // fails with how to build it
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../harness/scenarios/transit.toml");
    let mut system = System::load(&path).unwrap_or_else(|e| panic!("{e}"));
    system.experiment.stop = STOP;
    assert_eq!(system.experiment.step, STEP, "transit.toml's communication step");
    system.output.statistics_from = Some(FROM);
    let names = system.output.record.clone().expect("transit.toml lists its recorded variables");
    (system, names)
}

fn export(system: &System, dir: &Path) -> PathBuf {
    let ssp = dir.join("system.ssp");
    cosim::ssp::export(system, &fmu_path("Terrain"), &ssp).unwrap_or_else(|e| panic!("export-ssp: {e}"));
    ssp
}

/// Rows of a CSV with a header (time first).
fn read_csv(path: &Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(path).unwrap();
    let mut lines = text.lines();
    let header = lines.next().unwrap().split(',').map(|s| s.trim_matches('"').to_string()).collect();
    let rows = lines.map(|l| l.split(',').map(|v| v.parse::<f64>().unwrap_or_else(|_| panic!("{}: bad number {v}", path.display()))).collect()).collect();
    (header, rows)
}

/// Per variable: (harness rms about the mean, other's, |difference| of rms / harness rms, largest
/// pointwise difference / harness peak), over t >= from, rows matched by time.
fn compare(harness_t: &[f64], harness_cols: &[Vec<f64>], other: &[Vec<f64>], from: f64) -> Vec<(f64, f64, f64, f64)> {
    let mut pairs = Vec::new();
    for row in other {
        let k = (row[0] / STEP).round() as usize;
        assert!((row[0] - k as f64 * STEP).abs() < 1e-6 * STEP.max(row[0]), "time {} is not a communication point", row[0]);
        if k < harness_t.len() && harness_t[k] >= from - 1e-9 {
            pairs.push((k, row));
        }
    }
    let stop = harness_t[harness_t.len() - 1];
    assert!(pairs.len() as f64 >= 0.99 * (stop - from) / STEP, "only {} rows matched the harness's times", pairs.len());
    (0..harness_cols.len())
        .map(|j| {
            let a: Vec<f64> = pairs.iter().map(|(k, _)| harness_cols[j][*k]).collect();
            let b: Vec<f64> = pairs.iter().map(|(_, r)| r[j + 1]).collect();
            let (ra, rb) = (rms_ac(&a), rms_ac(&b));
            let peak = a.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
            let worst = a.iter().zip(&b).fold(0.0_f64, |m, (x, y)| m.max((x - y).abs()));
            (ra, rb, (ra - rb).abs() / ra, worst / peak)
        })
        .collect()
}

fn rms_ac(x: &[f64]) -> f64 {
    let mean = x.iter().sum::<f64>() / x.len() as f64;
    (x.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / x.len() as f64).sqrt()
}

fn harness_run(system: &System, algorithm: Algorithm, names: &[String]) -> (Vec<f64>, Vec<Vec<f64>>) {
    let mut s = system.clone();
    s.experiment.algorithm = algorithm;
    let out = cosim::run::run(&s, None, false, false).unwrap_or_else(|e| panic!("harness run: {e}"));
    let cols = names.iter().map(|n| out.recording.column(n).unwrap_or_else(|| panic!("harness recorded no {n}"))).collect();
    (out.recording.time(), cols)
}

#[test]
fn libcosim_and_fmpy_run_the_exported_vehicle_like_the_harness() {
    let dir = tempfile::tempdir().unwrap();
    let (system, names) = vehicle();
    let ssp = export(&system, dir.path());
    let args = |out: &str| -> Vec<String> { [ssp.display().to_string(), format!("{STEP:?}"), format!("{STOP:?}"), dir.path().join(out).display().to_string()].into_iter().chain(names.iter().map(|n| n.to_string())).collect() };

    run_python("run_libcosim.py", &args("libcosim.csv"));
    let (header, libcosim) = read_csv(&dir.path().join("libcosim.csv"));
    assert_eq!(header[1..], names[..]);
    assert_eq!(libcosim.len(), (STOP / STEP).round() as usize, "libcosim: one row per step");

    run_python("run_fmpy_ssp.py", &args("fmpy.csv"));
    let (_, mut fmpy) = read_csv(&dir.path().join("fmpy.csv"));
    // FMPy labels the state after a step with the step's start time: relabel with its end. Its
    // accumulated time may run one step past STOP: drop that row.
    for row in fmpy.iter_mut() {
        row[0] += STEP;
    }
    fmpy.retain(|r| r[0] <= STOP + 0.5 * STEP);

    // Both third-party masters are Jacobi-type: compare with the harness's Jacobi run, point by
    // point and in rms, within 1%. The harness's default Gauss-Seidel run differs from any
    // Jacobi master by the coupling error of the 1 ms step itself (1.2% of the operator rms with
    // the identified 6.3 Hz cushion; Gauss-Seidel is the converged one, within 0.33% of 2.5e-4 s
    // by `harness study`), which says nothing about the third-party tools.
    for algorithm in [Algorithm::Jacobi] {
        let (t, cols) = harness_run(&system, algorithm, &names);
        for (tool, rows, from) in [("libcosim", &libcosim, FROM), ("FMPy", &fmpy, FROM_FMPY)] {
            for (name, (ra, rb, drms, dpeak)) in names.iter().zip(compare(&t, &cols, rows, from)) {
                println!("{algorithm:?} vs {tool:<8} {name:<24} rms {ra:.6e} vs {rb:.6e}: {:.4}% of rms, largest difference {:.4}% of peak", 100.0 * drms, 100.0 * dpeak);
                // Gauss-Seidel hands the seat the floor at t_k+1 where a Jacobi master hands it at t_k:
                // a one-step shift, so point by point only the Jacobi run is comparable (the shift of
                // the seat's response alone is 2% of its peak); the rms the harness reports agrees.
                let pointwise = algorithm == Algorithm::Jacobi;
                assert!(drms < 0.01 && (!pointwise || dpeak < 0.01), "{tool} vs harness ({algorithm:?}) on {name}: rms {ra:e} vs {rb:e} ({:.3}%), largest difference {:.3}% of the peak", 100.0 * drms, 100.0 * dpeak);
            }
        }
    }
}

/// Replaces SystemStructure.ssd in a copy of the package (the FMUs and .ssv files kept).
fn with_ssd(ssp: &Path, out: &Path, edit: impl Fn(&str) -> String) -> PathBuf {
    let mut src = zip::ZipArchive::new(std::fs::File::open(ssp).unwrap()).unwrap();
    let mut dst = zip::ZipWriter::new(std::fs::File::create(out).unwrap());
    for i in 0..src.len() {
        let mut f = src.by_index(i).unwrap();
        let name = f.name().to_string();
        let mut bytes = Vec::new();
        f.read_to_end(&mut bytes).unwrap();
        if name == "SystemStructure.ssd" {
            bytes = edit(&String::from_utf8(bytes).unwrap()).into_bytes();
        }
        dst.start_file(name, zip::write::SimpleFileOptions::default()).unwrap();
        dst.write_all(&bytes).unwrap();
    }
    dst.finish().unwrap();
    out.to_path_buf()
}

#[test]
fn the_exported_package_follows_ssp_1_0() {
    let dir = tempfile::tempdir().unwrap();
    let (system, _) = vehicle();
    let ssp = export(&system, dir.path());
    let report = run_python("validate_ssp.py", &[ssp.display().to_string()]);
    println!("{report}");
    assert!(report.contains("schema-valid") && report.trim_end().ends_with("OK"), "{report}");

    // The validator can fail: each of these breaks one rule of the standard.
    let broken: [(&str, &str, &str); 5] = [
        ("component source (schema)", " source=\"resources/Seat.fmu\"", ""),
        ("version", "version=\"1.0\" name=", "version=\"1.1\" name="),
        ("connector name", "<ssd:Connector name=\"configuration\" kind=\"parameter\">", "<ssd:Connector name=\"configurations\" kind=\"parameter\">"),
        ("unit", "<ssc:Real unit=\"m/s\"/>", "<ssc:Real unit=\"mm/s\"/>"),
        ("connection units", "startConnector=\"front.z\"", "startConnector=\"front.v\""),
    ];
    for (i, (what, from, to)) in broken.iter().enumerate() {
        let bad = with_ssd(&ssp, &dir.path().join(format!("broken{i}.ssp")), |s| {
            assert!(s.contains(from), "the SSD has no {from}");
            s.replacen(from, to, 1)
        });
        let out = Command::new(python_tool("python")).arg(python_script("validate_ssp.py")).arg(&bad).output().unwrap();
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(!out.status.success() && stdout.contains("problem:"), "a package with a broken {what} was not refused with a named problem:\n{stdout}{}", String::from_utf8_lossy(&out.stderr));
        println!("broken {what}: {}", stdout.lines().next().unwrap_or(""));
    }
}

/// A seat on the terrain through connections with a gain: a small system for the transformation.
fn seat_with_gain(dir: &Path, gain: f64) -> System {
    let text = format!(
        r#"
[experiment]
stop = 10.0
step = {STEP:?}
algorithm = "jacobi"
[signals.terrain]
kind = "terrain"
profile = "iso-C"
seed = 4
speed_kmh = 10.0
[instances.seat]
fmu = "{seat}"
parameters = {{ configuration = 2 }}
[[connections]]
from = "terrain.front.z"
to = "seat.floor.z"
gain = {gain:?}
[[connections]]
from = "terrain.front.v"
to = "seat.floor.v"
gain = {gain:?}
[output]
record = ["seat.operator.a"]
"#,
        seat = fmu_path("Seat").display()
    );
    let path = dir.join("gain.toml");
    std::fs::write(&path, text).unwrap();
    System::load(&path).unwrap()
}

#[test]
fn a_connection_gain_is_a_linear_transformation_libcosim_applies_and_the_fmpy_runner_refuses() {
    let dir = tempfile::tempdir().unwrap();
    let system = seat_with_gain(dir.path(), 0.5);
    let ssp = dir.path().join("gain.ssp");
    let warnings = cosim::ssp::export(&system, &fmu_path("Terrain"), &ssp).unwrap();
    assert!(warnings.iter().any(|w| w.contains("ssc:LinearTransformation") && w.contains("FMPy")), "{warnings:?}");
    assert!(run_python("validate_ssp.py", &[ssp.display().to_string()]).trim_end().ends_with("OK"), "the transformation is SSP 1.0");
    let csv = dir.path().join("gain.csv");
    let args = |out: &Path| vec![ssp.display().to_string(), format!("{STEP:?}"), "10.0".into(), out.display().to_string(), "seat.operator.a".into()];
    run_python("run_libcosim.py", &args(&csv));
    let (_, rows) = read_csv(&csv);
    let (_, cols) = harness_run(&system, Algorithm::Jacobi, &["seat.operator.a".to_string()]);
    let ours = &cols[0][1..];
    let peak = ours.iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    let worst = ours.iter().zip(&rows).fold(0.0_f64, |m, (a, r)| m.max((a - r[1]).abs()));
    println!("gain 0.5: libcosim vs harness, operator acceleration: largest difference {:.2e} of the peak {peak:.3e}", worst / peak);
    assert!(worst <= 1e-9 * peak, "libcosim with ssc:LinearTransformation vs harness gain: {worst:e} of peak {peak:e}");
    // Halving the excitation halves the linear seat's response: the factor did act.
    let (_, full) = harness_run(&seat_with_gain(dir.path(), 1.0), Algorithm::Jacobi, &["seat.operator.a".to_string()]);
    let peak_full = full[0].iter().fold(0.0_f64, |m, x| m.max(x.abs()));
    assert!((peak / peak_full - 0.5).abs() < 1e-6, "gain 0.5 peak {peak} vs gain 1 peak {peak_full}");

    let out = Command::new(python_tool("python")).arg(python_script("run_fmpy_ssp.py")).args(args(&dir.path().join("fmpy.csv"))).output().unwrap();
    assert!(!out.status.success() && String::from_utf8_lossy(&out.stderr).contains("ignores connection transformations"), "the FMPy runner must refuse a transformation it would ignore:\n{}", String::from_utf8_lossy(&out.stderr));
}

#[test]
fn export_errors_name_the_terrain_fmu() {
    let dir = tempfile::tempdir().unwrap();
    let system = seat_with_gain(dir.path(), 1.0);
    let missing = dir.path().join("no/Terrain.fmu");
    let e = cosim::ssp::export(&system, &missing, &dir.path().join("a.ssp")).unwrap_err().to_string();
    assert!(e.contains("signal 'terrain'") && e.contains(&missing.display().to_string()) && e.contains("cargo xtask fmu"), "{e}");
    let e = cosim::ssp::export(&system, &fmu_path("Seat"), &dir.path().join("b.ssp")).unwrap_err().to_string();
    assert!(e.contains("has no Integer parameter 'profile'") && e.contains("Seat.fmu"), "{e}");
}

#[test]
fn libcosim_runs_the_12_dof_vehicle_with_a_suspension_seat_like_the_harness() {
    // The scenario's variants go through export-ssp like through run: `--set` overrides.
    let dir = tempfile::tempdir().unwrap();
    fmu_path("Ride");
    let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("../harness/scenarios/transit.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let sets = ["ride.dof=12".to_string(), "seat.configuration=2".into(), "seat.f_ns=1.0".into(), "seat.zeta_s=0.2".into()];
    let mut system = System::parse_with(&text, &path, &sets).unwrap_or_else(|e| panic!("{e}"));
    let stop = 20.0;
    system.experiment.stop = stop;
    let ssp = export(&system, dir.path());
    let names = system.output.record.clone().unwrap();
    let csv = dir.path().join("libcosim.csv");
    let args: Vec<String> = [ssp.display().to_string(), format!("{STEP:?}"), format!("{stop:?}"), csv.display().to_string()].into_iter().chain(names.iter().cloned()).collect();
    run_python("run_libcosim.py", &args);
    let (_, rows) = read_csv(&csv);
    let (t, cols) = harness_run(&system, Algorithm::Jacobi, &names);
    for (name, (ra, rb, drms, dpeak)) in names.iter().zip(compare(&t, &cols, &rows, FROM)) {
        println!("12-DOF, seat f_ns 1.0 Hz: libcosim {name:<24} rms {ra:.6e} vs {rb:.6e}, largest difference {:.2e} of peak", dpeak);
        assert!(drms < 1e-6 && dpeak < 1e-6, "12-DOF vehicle, {name}: libcosim differs from the harness's Jacobi run by {drms:e} in rms, {dpeak:e} of the peak");
    }
}
