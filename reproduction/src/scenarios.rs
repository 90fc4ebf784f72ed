//! The reproduced tables' set-ups as harness scenarios (`harness/scenarios/table-*.toml`), so a
//! user can co-simulate a table cell through the FMUs and compare it with the table.
//!
//! Each file is written whole from the adopted inputs by `harness reproduce --calibrate` (the
//! track and road levels, the track slope and the cushion are calibrated; Ride.fmu takes the
//! rest from its embedded data): a test keeps the shipped files equal to [`table_scenarios`].
//! The profile repeats every [`PERIOD_M`] metres and one period is recorded after
//! [`SETTLE_S`], so the band rms of the record is the frequency-domain cell's sum over the
//! profile's harmonics, free of the statistics of a finite random record.

use super::tables::{Inputs, Operating, PLATFORM, TRANSIT_BAND, table_id};
use fmu_ride::identify::sensor_for;
use fmu_ride::params::Machine;
use std::fmt::Write as _;

/// Period of the random profile, m: 36 s at 10 km/h, harmonics every 0.028 Hz.
pub const PERIOD_M: f64 = 100.0;
/// Start transient left out, s (the slowest chassis mode decays in about 1 s).
pub const SETTLE_S: f64 = 10.0;
/// Table 5-1's reference case of the operating scenario.
pub const OPERATING_CASE: (f64, &str) = (10.0, "C");

/// The Ride.fmu / Seat.fmu output that reads the thesis sensor `sym` (Tables 4-4/4-5).
pub fn output_of(sym: &str) -> Option<String> {
    let sensor = sensor_for(sym)?;
    Some(match sensor {
        "seat.z" => "seat.operator.a".into(),
        s => format!("ride.{}.a", fmu_ride::fmu::output_prefix(s)?),
    })
}

/// A scenario file this module writes whole (the other shipped scenarios only get the adopted
/// cushion, by [`crate::with_adopted_cushion`]).
pub fn written_whole(path: &std::path::Path) -> bool {
    path.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("table-") && n.ends_with(".toml"))
}

/// (file name, text) of every table scenario.
pub fn table_scenarios(inp: &Inputs) -> Result<Vec<(String, String)>, String> {
    let mut out = Vec::new();
    for m in Machine::all() {
        out.push((format!("table-{}.toml", table_id("transit", m)), transit(inp, m)?));
    }
    out.push(("table-5-1.toml".into(), operating(inp)?));
    Ok(out)
}

fn header(title: &str, lines: &[String]) -> String {
    let mut s = format!("# {title}\n# Written by `harness reproduce --calibrate` from the adopted parameters; do not edit by hand.\n");
    for l in lines {
        let _ = writeln!(s, "# {l}");
    }
    s
}

fn connections(cushion: &fmu_ride::analysis::SeatLinear) -> String {
    let mut s = format!("\n[instances.seat]\nfmu = \"../../target/fmu/Seat.fmu\"\n# The vehicle's cushion seat (Table 4-1 masses, the calibrated cushion).\nparameters = {{ configuration = 0, m_s = {:?}, m_h = {:?}, k_h = {:?}, c_h = {:?} }}\n", cushion.m_s, cushion.m_h, cushion.k_h, cushion.c_h);
    for (from, to) in [("terrain.front.z", "ride.drum.z"), ("terrain.front.v", "ride.drum.v"), ("terrain.rear.z", "ride.rear.z"), ("terrain.rear.v", "ride.rear.v"), ("ride.floor.z", "seat.floor.z"), ("ride.floor.v", "seat.floor.v"), ("seat.seat.force", "ride.seat.force")] {
        let _ = write!(s, "\n[[connections]]\nfrom = \"{from}\"\nto = \"{to}\"\n");
    }
    s
}

fn experiment(speed_kmh: f64) -> String {
    let stop = SETTLE_S + PERIOD_M / (speed_kmh / 3.6);
    format!("\n[experiment]\nstop = {stop:?}          # s: {SETTLE_S} s to settle, then one period of the profile\nstep = 1e-3\nalgorithm = \"gauss-seidel\"\norder = [\"ride\", \"seat\"]\n")
}

fn terrain(n0: f64, s0: f64, w1: f64, w2: f64, speed_kmh: f64, wheelbase: f64) -> String {
    // l_d + l_t in floating point (1.6 + 1.3 = 2.9000000000000004) to the nanometre.
    let wheelbase = (wheelbase * 1e9).round() / 1e9;
    format!("\n[signals.terrain]\nkind = \"terrain\"\nprofile = \"two-slope\"\ncustom_n0 = {n0:?}   # cycle/m\ncustom_s0 = {s0:?}   # m^3, S_g(n0)\ncustom_w1 = {w1:?}\ncustom_w2 = {w2:?}\nlength = {PERIOD_M:?}          # m, period of the profile\nseed = 1\nspeed_kmh = {speed_kmh:?}\nwheelbase = {wheelbase:?}      # m, l_d + l_t (Table 4-1)\n")
}

/// Tables 4-4/4-5: machine `m` on the identified track at the table speed, the 7-DOF model
/// (`--set ride.dof=12` for the 12-DOF column), the eleven sensors recorded.
fn transit(inp: &Inputs, m: Machine) -> Result<String, String> {
    let th = &inp.thesis;
    let speed_kmh = th.f64(&["track", "speed_kmh"])?;
    let (p, s) = inp.machine(m);
    let (s0, n1) = (th.f64(&["track", "S_g_omega_0"])?, th.f64(&["track", "N1"])?);
    let level = inp.track_level(m)?;
    let syms = th.strings(&["rms_transit", "sensors"])?;
    let outputs: Vec<String> = syms.iter().map(|s| output_of(s).ok_or_else(|| format!("no output reads sensor {s}"))).collect::<Result<_, _>>()?;
    let id = table_id("transit", m);
    let mut text = header(
        &format!("Table {id}: the {} compactor on the identified test track (section 4.2.2) at {speed_kmh} km/h, 7-DOF ride model.", m.key()),
        &[
            "The 12-DOF column: --set ride.dof=12. Each recorded output is one sensor of the table, in its order:".into(),
            syms.iter().zip(&outputs).map(|(s, o)| format!("{s} = {o}")).collect::<Vec<_>>().join(", "),
            format!("Band rms {}-{} Hz of one profile period (the `a` of the transit evaluations below) is the table's cell.", TRANSIT_BAND.0, TRANSIT_BAND.1),
            format!("Track: N1 = {n1}, N2 = {:.4} and its level {level:.4} x S_g(Omega_0) = {s0:e} (calibrated; fmu-ride/data/calibration.toml).", inp.excitation.track_n2),
        ],
    );
    let _ = write!(text, "name = \"table-{id}\"\ndescription = \"Table {id} set-up: {} compactor, identified track, {speed_kmh} km/h, 7-DOF (--set ride.dof=12 for 12-DOF)\"\n", m.key());
    text += &experiment(speed_kmh);
    text += &terrain(1.0 / (2.0 * std::f64::consts::PI), s0 * level, n1, inp.excitation.track_n2, speed_kmh, p.l_d + p.l_t);
    let _ = write!(text, "\n[instances.ride]\nfmu = \"../../target/fmu/Ride.fmu\"\nparameters = {{ machine = {}, dof = 7 }}\n", m.cylinders());
    text += &connections(s);
    let _ = write!(text, "\n[output]\nrecord = [{}]\nstatistics_from = {SETTLE_S:?}\n", outputs.iter().map(|o| format!("\"{o}\"")).collect::<Vec<_>>().join(", "));
    for (sym, o) in syms.iter().zip(&outputs) {
        let w = if sym.starts_with("phi") { "We" } else if sym.starts_with("x_") { "Wd" } else { "Wk" };
        let _ = write!(text, "\n[[output.evaluate]]\nvariable = \"{o}\"\nweighting = \"{w}\"\nrange = \"transit\"\n");
    }
    Ok(text)
}

/// Table 5-1's set-up (also the base of Tables 5-2..5-8): the 6cyl 12-DOF vehicle on a road class.
fn operating(inp: &Inputs) -> Result<String, String> {
    let (speed_kmh, class) = OPERATING_CASE;
    let op = Operating::of(inp);
    let spec = op.classes.spectrum(class)?;
    let (p, s) = inp.machine(Machine::SixCyl);
    let outputs = PLATFORM.map(|(sensor, _)| format!("ride.{}.a", fmu_ride::fmu::output_prefix(sensor).expect("a reported point")));
    let classes: Vec<String> = "ABCDE".chars().map(|c| op.classes.spectrum(&c.to_string()).map(|x| format!("{c} {:e}", x.s0 * op.road))).collect::<Result<_, _>>()?;
    let mut text = header(
        &format!("Table 5-1: the 6-cylinder compactor, 12-DOF ride model, cushion seat, on road class {class} at {speed_kmh} km/h."),
        &[
            "Recorded: the platform IMU fore-aft and vertical (the one of Tables 4-4/4-5) and the station's pitch;".into(),
            "their evaluations below (0.5-80 Hz, Wd, Wk, We) give the table's a and a_w.".into(),
            format!("Road classes (Eq 1.9, two slopes, times the calibrated level {:.4}), custom_s0 per class: {}.", op.road, classes.join(", ")),
            "Other speeds: --set terrain.speed_kmh=5 (stop: 10 s plus one period, 100 m / speed).".into(),
            "Tables 5-2..5-8 are this set-up with the row's parameter changed (--set ride.<parameter>=...).".into(),
        ],
    );
    let _ = write!(text, "name = \"table-5-1\"\ndescription = \"Table 5-1 set-up: 6cyl, 12-DOF, cushion seat, class {class}, {speed_kmh} km/h\"\n");
    text += &experiment(speed_kmh);
    text += &terrain(spec.n0, spec.s0 * op.road, spec.w1, spec.w2, speed_kmh, p.l_d + p.l_t);
    text += "\n[instances.ride]\nfmu = \"../../target/fmu/Ride.fmu\"\nparameters = { machine = 6, dof = 12 }\n";
    text += &connections(s);
    let _ = write!(text, "\n[output]\nrecord = [{}]\nstatistics_from = {SETTLE_S:?}\n", outputs.iter().map(|o| format!("\"{o}\"")).collect::<Vec<_>>().join(", "));
    for ((_, w), o) in PLATFORM.iter().zip(&outputs) {
        let _ = write!(text, "\n[[output.evaluate]]\nvariable = \"{o}\"\nweighting = \"{}\"\nrange = \"operating\"\n", w.name());
    }
    Ok(text)
}
