//! The built-in terrain source (fmu_terrain library) through the master: the plank of section
//! 3.2.2 against its closed-form area and the wheelbase delay of Eq 4.8.

use cosim::system::System;

fn system(extra: &str) -> System {
    let text = format!(
        r#"
[experiment]
stop = 6.0
step = 1e-4
[signals.road]
kind = "terrain"
{extra}
[output]
record = ["road.front.z", "road.rear.z", "road.front.v"]
"#
    );
    System::parse(&text, std::path::Path::new("terrain-test.toml")).unwrap()
}

#[test]
fn plank_area_and_rear_delay_through_the_master() {
    let (v, wheelbase) = (6.0 / 3.6, 2.9);
    let sys = system(&format!("profile = \"plank\"\nspeed_kmh = 6.0\nwheelbase = {wheelbase}\nplank_position = 2.0"));
    let out = cosim::run::run(&sys, None, false, false).unwrap();
    let t = out.recording.time();
    let (front, rear, front_v) =
        (out.recording.column("road.front.z").unwrap(), out.recording.column("road.rear.z").unwrap(), out.recording.column("road.front.v").unwrap());
    let h = 1e-4;
    // Area under the profile along x: height x length = 0.05 m x 0.10 m (section 3.2.2).
    let area = |z: &[f64]| z.iter().sum::<f64>() * h * v;
    assert!((area(&front) / 5e-3 - 1.0).abs() < 1e-3, "front area {}", area(&front));
    assert!((area(&rear) / 5e-3 - 1.0).abs() < 1e-3, "rear area {}", area(&rear));
    assert!((front.iter().copied().fold(0.0, f64::max) - 0.05).abs() < 1e-12);
    // Centroids in time: the rear input lags the drum by tau = wheelbase / v (Eq 4.8).
    let centroid = |z: &[f64]| t.iter().zip(z).map(|(t, z)| t * z).sum::<f64>() / z.iter().sum::<f64>();
    let tau = centroid(&rear) - centroid(&front);
    assert!((tau - wheelbase / v).abs() < 1e-6, "delay {tau} s vs {}", wheelbase / v);
    // front.v is the time derivative of front.z: over the rising edge (x < 2.0 + 0.067 m, between
    // the two ramps) it integrates to the plank height.
    let rise: f64 = front_v.iter().zip(&t).filter(|(_, t)| **t < 2.0 / v + 0.04).map(|(v, _)| v * h).sum();
    assert!((rise - 0.05).abs() < 1e-3, "integral of front.v over the rising edge {rise}");
}

#[test]
fn terrain_parameters_are_checked_by_name() {
    let sys = system("profile = \"iso-Z\"");
    let e = cosim::master::Master::new(&sys).err().unwrap().to_string();
    assert!(e.contains("profile = \"iso-Z\"") && e.contains("iso-A .. iso-H"), "{e}");
    let sys = system("profile = \"track\"\nspeed = -1.0");
    let e = cosim::master::Master::new(&sys).err().unwrap().to_string();
    assert!(e.contains("speed"), "{e}");
}

#[test]
fn built_in_terrain_equals_the_terrain_fmu_for_the_same_seed() {
    let fmu = {
        let target = std::env::var_os("CARGO_TARGET_DIR")
            .map(std::path::PathBuf::from)
            .unwrap_or_else(|| std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("../target"));
        let p = target.join("fmu/Terrain.fmu");
        assert!(p.is_file(), "{} is missing: build the FMUs first with `cargo xtask fmu`", p.display());
        p
    };
    for (profile, code) in [("track", 0), ("iso-C", 3)] {
        let text = format!(
            r#"
[experiment]
stop = 3.0
step = 1e-3
[signals.builtin]
kind = "terrain"
profile = "{profile}"
seed = 7
speed_kmh = 10.0
wheelbase = 2.9
[instances.fmu]
fmu = "{f}"
parameters = {{ profile = {code}, seed = 7, speed = {v}, wheelbase = 2.9 }}
[output]
record = ["builtin.front.z", "fmu.front.z", "builtin.rear.v", "fmu.rear.v"]
"#,
            f = fmu.display(),
            v = 10.0 / 3.6
        );
        let sys = System::parse(&text, std::path::Path::new("terrain-vs-fmu.toml")).unwrap();
        let out = cosim::run::run(&sys, None, false, false).unwrap();
        for (a, b) in [("builtin.front.z", "fmu.front.z"), ("builtin.rear.v", "fmu.rear.v")] {
            let (x, y) = (out.recording.column(a).unwrap(), out.recording.column(b).unwrap());
            // The same library evaluates both; the only difference is the time argument's last
            // bit (the FMU's time is t_k + h as doStep gives it, the harness's start + (k+1) h).
            let scale = x.iter().fold(0.0_f64, |m, v| m.max(v.abs()));
            let worst = x.iter().zip(&y).fold(0.0_f64, |m, (p, q)| m.max((p - q).abs()));
            assert!(worst <= 1e-12 * scale, "{profile}: {a} vs {b} differ by up to {worst:e} (scale {scale:e})");
            assert!(x.iter().any(|v| *v != 0.0));
        }
    }
}
