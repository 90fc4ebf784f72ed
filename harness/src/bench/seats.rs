//! `seats`: `harness seats` on a selection of 10 candidate seats (Seat.fmu parameter sets: the
//! cushion and suspension seats over f_ns 1.0-2.0 Hz) x 6 operating cases x 120 s (track at 10
//! and 5 km/h, ISO C at 6 km/h, ISO D at 4 km/h, the plank at 6 km/h, compaction), everything the
//! command does (reference runs, coupled and prescribed runs, sweeps, reports, plots), all cores.

use super::*;

fn selection(dir: &Path) -> Result<PathBuf> {
    let scenarios = repo_root().join("harness/scenarios");
    let fmu = repo_root().join("target/fmu/Seat.fmu");
    let mut s = String::from(
        "name = \"bench\"\n[machine]\nfloor = { z = \"ride.floor.z\", v = \"ride.floor.v\", a = \"ride.floor.z.a\" }\nforce = \"ride.seat.force\"\n",
    );
    let cases = [
        ("track 10", "transit.toml", "", 2.0),
        ("track 5", "transit.toml", "\"terrain.speed_kmh=5\"", 1.0),
        ("ISO C 6", "transit.toml", "\"terrain.profile=iso-C\", \"terrain.speed_kmh=6\"", 1.0),
        ("ISO D 4", "transit.toml", "\"terrain.profile=iso-D\", \"terrain.speed_kmh=4\"", 0.5),
        ("plank 6", "obstacle-6kmh.toml", "", 0.5),
        ("compaction", "compaction.toml", "", 3.0),
    ];
    for (name, file, set, hours) in cases {
        s += &format!("[[cases]]\nname = \"{name}\"\nsystem = \"{}\"\nset = [{set}]\nstop = 120.0\nhours = {hours}\n", scenarios.join(file).display());
    }
    // The adopted vehicle cushion on every candidate (fmu-ride's data, as the scenarios carry it).
    let cushion = fmu_ride::analysis::SeatLinear::for_machine(fmu_ride::params::Machine::SixCyl).map_err(Error::Other)?;
    let seat = |name: &str, params: &str, suspension: bool| {
        let extra = if suspension { "travel = \"suspension.travel\"\nstroke = 0.1\nmachine_set = [\"ride.seat.floor_mass=0\"]\n" } else { "" };
        format!(
            "[[candidates]]\nname = \"{name}\"\nfmu = \"{}\"\nparameters = {{ {params}, k_h = {:?}, c_h = {:?} }}\noperator_mass = 53.0\nmass_parameter = \"m_h\"\n\
             inputs = {{ \"floor.z\" = \"z\", \"floor.v\" = \"v\" }}\nacceleration = \"operator.a\"\nforce = \"seat.force\"\n{extra}",
            fmu.display(),
            cushion.k_h,
            cushion.c_h
        )
    };
    s += &seat("cushion", "configuration = 0", false);
    for (i, (f, z)) in [(1.0, 0.2), (1.0, 0.4), (1.25, 0.3), (1.5, 0.2), (1.5, 0.3), (1.5, 0.4), (1.75, 0.3), (2.0, 0.3), (2.0, 0.4)].iter().enumerate() {
        s += &seat(&format!("suspension {} {f} Hz {z}", i + 1), &format!("configuration = 2, f_ns = {f}, zeta_s = {z}"), true);
    }
    let path = dir.join("bench-seats.toml");
    std::fs::write(&path, s).map_err(|e| Error::Io { path: path.clone(), source: e })?;
    Ok(path)
}

pub(super) fn seats(t: &mut Table) -> Result<()> {
    let dir = tempfile::tempdir().map_err(|e| Error::Other(e.to_string()))?;
    let file = selection(dir.path())?;
    let out = dir.path().join("out");
    let opts = crate::seats::Options { out: out.clone(), shard: None, merge: vec![] };
    let (t0, c0) = (Instant::now(), process_cpu_s());
    crate::seats::run(&file, &opts)?;
    let (wall, cpu) = (t0.elapsed().as_secs_f64(), process_cpu_s() - c0);
    let cores = std::thread::available_parallelism().map_or(1, |n| n.get());
    // With other processes on the cores the wall time is theirs too: CPU / cores is what the
    // selection needs of idle cores (its runs keep every core busy but for the last one's tail).
    t.row(
        "`harness seats`: 10 candidates x 6 cases x 120 s (coupled + prescribed + sine sweep, reports, plots)",
        secs(wall),
        format!("CPU {cpu:.1} s (every thread), {:.1} s per core; {cores} cores (rayon); goal 60 s on 2 cores; load average {}", cpu / cores as f64, loadavg()),
    );
    Ok(())
}
