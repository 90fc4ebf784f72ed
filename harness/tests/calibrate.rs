//! `harness calibrate` as a user meets it: a fit of their machine written as a parameter file,
//! which a scenario then runs through Ride.fmu; bad input refused naming the file and key.

#[path = "../../cosim/tests/common/mod.rs"]
mod common;
use common::*;
use std::path::{Path, PathBuf};
use std::process::Command;

fn harness(args: &[&str]) -> (bool, String, String) {
    let o = Command::new(env!("CARGO_BIN_EXE_harness")).args(args).output().expect("running the harness binary");
    (o.status.success(), String::from_utf8_lossy(&o.stdout).into_owned(), String::from_utf8_lossy(&o.stderr).into_owned())
}

fn machine() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../fmu-ride/data/4cyl.toml")
}

/// Three unknowns of the 4cyl machine against four modal values and four rms cells: the model's
/// values (to 3 digits) with k_d_z = 3.6e6 N/m, c_d_z = 17600 N.s/m, k_t_z = 4.5e5 N/m, the
/// machine file's 3e6, 22000 and 5e5 the start.
const TARGETS: &str = r#"
seed = 3
[unknowns]
k_d_z = { min = 1.0e6, max = 8.0e6 }
c_d_z = {}
k_t_z = {}
[[modes]]
mode = "z_b"
f_n = 1.66
zeta = 0.045
[[modes]]
mode = "phi_b"
f_n = 5.91
[[modes]]
mode = "z_c"
f_n = 5.05
[[rms]]
output = "body.z.a"
value = 0.346
excitation = { profile = "track", speed_kmh = 10 }
[[rms]]
output = "body.phi.a"
value = 0.233
excitation = { profile = "track", speed_kmh = 10 }
[[rms]]
output = "cab.z.a"
value = 0.703
excitation = { profile = "track", speed_kmh = 10 }
[[rms]]
output = "cab.z.a"
value = 1.42
excitation = { profile = "iso-B", speed_kmh = 5 }
"#;

#[test]
fn a_fitted_machine_runs_through_ride_fmu_as_its_parameter_file() {
    let dir = scratch().join("calibrate");
    std::fs::create_dir_all(&dir).unwrap();
    let targets = dir.join("my-targets.toml");
    std::fs::write(&targets, TARGETS).unwrap();
    let fitted = dir.join("my-fitted.toml");
    let (ok, out, err) = harness(&["calibrate", "--machine", machine().to_str().unwrap(), "--targets", targets.to_str().unwrap(), "--out", fitted.to_str().unwrap()]);
    assert!(ok, "{out}{err}");
    assert!(out.contains("3 unknown(s) fitted to 8 measured value(s)") && out.contains("| k_d_z |"), "{out}");

    let doc: toml::Table = std::fs::read_to_string(&fitted).unwrap().parse().unwrap();
    let prov = doc["provenance"].as_table().unwrap();
    assert_eq!(prov["targets_file"].as_str(), Some(targets.to_str().unwrap()));
    assert_eq!(prov["seed"].as_integer(), Some(3));
    assert!(prov["date"].as_str().unwrap().ends_with('Z'));
    let model = |output: &str| {
        let r = prov["residuals"].as_array().unwrap().iter().find(|r| r["target"].as_str().unwrap().contains(&format!("{output} (track"))).unwrap();
        r["model"].as_float().unwrap()
    };
    let seat = prov["seat"].as_table().unwrap();
    let p = doc["parameters"].as_table().unwrap();
    // Rounding the targets to 3 digits moves the optimum by a few tenths of a percent.
    for (name, truth) in [("k_d_z", 3.6e6), ("c_d_z", 17600.0), ("k_t_z", 4.5e5)] {
        let x = p[name].as_float().unwrap();
        assert!((x / truth - 1.0).abs() < 0.01, "{name}: {x} vs {truth}");
        assert_eq!(prov["unknowns"][name]["value"].as_float(), Some(x));
    }
    let wheelbase = p["l_d"].as_float().unwrap() + p["l_t"].as_float().unwrap();

    // The scenario: the track at 10 km/h with a 100 m period (36 s), 10 s to settle, then one
    // period recorded. Ride.fmu takes the fitted machine from the file; the seat its cushion.
    let outputs = ["body.z.a", "body.phi.a", "cab.z.a"];
    let sys = dir.join("my-transit.toml");
    std::fs::write(
        &sys,
        format!(
            "[experiment]\nstop = 46.0\nstep = 1e-3\norder = [\"ride\", \"seat\"]\n\
             [signals.terrain]\nkind = \"terrain\"\nprofile = \"track\"\nseed = 1\nspeed_kmh = 10.0\nlength = 100.0\nwheelbase = {wheelbase:?}\n\
             [instances.ride]\nfmu = \"{}\"\nparameter_file = \"my-fitted.toml\"\n\
             [instances.seat]\nfmu = \"{}\"\nparameters = {{ configuration = 0, m_s = {}, m_h = {}, k_h = {}, c_h = {} }}\n\
             [[connections]]\nfrom = \"terrain.front.z\"\nto = \"ride.drum.z\"\n[[connections]]\nfrom = \"terrain.front.v\"\nto = \"ride.drum.v\"\n\
             [[connections]]\nfrom = \"terrain.rear.z\"\nto = \"ride.rear.z\"\n[[connections]]\nfrom = \"terrain.rear.v\"\nto = \"ride.rear.v\"\n\
             [[connections]]\nfrom = \"ride.floor.z\"\nto = \"seat.floor.z\"\n[[connections]]\nfrom = \"ride.floor.v\"\nto = \"seat.floor.v\"\n\
             [[connections]]\nfrom = \"seat.seat.force\"\nto = \"ride.seat.force\"\n\
             [output]\nrecord = [{}]\n",
            project_fmu("Ride").display(),
            project_fmu("Seat").display(),
            seat["m_s"],
            seat["m_h"],
            seat["k_h"],
            seat["c_h"],
            outputs.map(|o| format!("\"ride.{o}\"")).join(", ")
        ),
    )
    .unwrap();
    let (ok, out, err) = harness(&["check", sys.to_str().unwrap()]);
    assert!(ok, "{out}{err}");
    let res = dir.join("out");
    let (ok, out, err) = harness(&["run", sys.to_str().unwrap(), "--out", res.to_str().unwrap(), "-q"]);
    assert!(ok, "{out}{err}");
    let csv = std::fs::read_to_string(res.join("my-transit.csv")).unwrap();
    let rows: Vec<Vec<f64>> = csv.lines().skip(1).map(|l| l.split(',').map(|v| v.parse().unwrap()).collect()).filter(|r: &Vec<f64>| r[0] > 10.0005).collect();
    assert_eq!(rows.len(), 36000);
    for (j, o) in outputs.iter().enumerate() {
        let x: Vec<f64> = rows.iter().map(|r| r[j + 1]).collect();
        // One period of a periodic record: the profile's harmonics sit on the periodogram's bins.
        let cosim = evaluation::psd::periodogram(&x, 1000.0).unwrap().mean_square_between(0.5, 20.0).unwrap().sqrt();
        let fd = model(o);
        println!("{o}: co-simulated {cosim:.5}, frequency domain {fd:.5}, {:+.3}%", 100.0 * (cosim / fd - 1.0));
        assert!((cosim / fd - 1.0).abs() < 0.03, "{o}: co-simulated {cosim} vs the fitted model's {fd}");
    }

    // One FMU alone takes the file too (`harness run Ride.fmu`, as fmpy simulate), with
    // --start-values over it.
    let single = dir.join("single.csv");
    let (ok, out, err) = harness(&[
        "run", project_fmu("Ride").to_str().unwrap(), "--stop", "0.01", "--step", "1e-3", "--parameter-file", fitted.to_str().unwrap(),
        "--start-values", "k_t_z", "123456", "--output-variables", "k_d_z", "k_t_z", "dof", "--output-file", single.to_str().unwrap(),
    ]);
    assert!(ok, "{out}{err}");
    let last: Vec<f64> = std::fs::read_to_string(&single).unwrap().lines().last().unwrap().split(',').map(|v| v.parse().unwrap()).collect();
    assert_eq!(last[1..], [12.0, p["k_d_z"].as_float().unwrap(), 123456.0], "dof, k_d_z, k_t_z (model-description order)");

    // An explicit parameter wins over the file's.
    let text = std::fs::read_to_string(&sys).unwrap().replace("parameter_file = \"my-fitted.toml\"", "parameter_file = \"my-fitted.toml\"\nparameters = { k_d_z = 1.0 }");
    std::fs::write(&sys, text).unwrap();
    let sys_parsed = cosim::system::System::load(&sys).unwrap();
    assert_eq!(sys_parsed.instances["ride"].parameters["k_d_z"].as_float(), Some(1.0));
    assert_eq!(sys_parsed.instances["ride"].parameters["dof"].as_integer(), Some(12));
}

#[test]
fn bad_targets_and_parameter_files_are_named() {
    let dir = scratch().join("calibrate-errors");
    std::fs::create_dir_all(&dir).unwrap();
    let targets = dir.join("bad-targets.toml");
    for (from, to, want) in [
        ("k_t_z = {}", "k_tz = {}", "unknowns.k_tz: `k_tz` is not a ride parameter"),
        ("c_d_z = {}", "c_d_z = { max = 2e8 }", "unknowns.c_d_z.max = 200000000 N.s/m is outside the allowed range [0, 100000000]"),
        ("output = \"cab.z.a\"", "output = \"seat.z.a\"", "rms[2].output = \"seat.z.a\" is not a Ride.fmu chassis acceleration output"),
    ] {
        std::fs::write(&targets, TARGETS.replace(from, to)).unwrap();
        let (ok, _, err) = harness(&["calibrate", "--machine", machine().to_str().unwrap(), "--targets", targets.to_str().unwrap(), "--out", dir.join("x.toml").to_str().unwrap()]);
        assert!(!ok && err.starts_with(&format!("error: {}: {want}", targets.display())), "{to}: {err}");
    }
    // A parameter file without [parameters], and one naming a variable Ride.fmu lacks.
    let pf = dir.join("bad-parameters.toml");
    let sys = dir.join("bad-system.toml");
    std::fs::write(&sys, format!("[experiment]\nstop = 1.0\nstep = 1e-3\n[instances.ride]\nfmu = \"{}\"\nparameter_file = \"bad-parameters.toml\"\n", project_fmu("Ride").display())).unwrap();
    std::fs::write(&pf, "[parameter]\nk_d_z = 1e6\n").unwrap();
    let (ok, _, err) = harness(&["check", sys.to_str().unwrap()]);
    assert!(!ok && err.contains("instance 'ride': parameter_file") && err.contains("bad-parameters.toml") && err.contains("parameter"), "{err}");
    std::fs::write(&pf, "[parameters]\nk_dz = 1e6\n").unwrap();
    let (ok, _, err) = harness(&["check", sys.to_str().unwrap()]);
    assert!(!ok && err.contains("no variable 'k_dz' (set by parameters or by parameter_file") && err.contains("bad-parameters.toml"), "{err}");
}
