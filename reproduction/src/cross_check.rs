//! Time-domain cross-check of the transit tables: Terrain (the harness's built-in terrain, the
//! fmu-terrain code) + Ride.fmu + Seat.fmu co-simulated by the harness, against the
//! frequency-domain library for the same parameters (6cyl, 12-DOF, 10 km/h, identified track).

use super::report::Statement;
use super::tables::{Inputs, TRANSIT_BAND, transit_values};
use fmu_ride::assembly::Variant;
use fmu_ride::params::{Machine, PARAMS};
use std::fmt::Write as _;
use std::path::Path;

/// (thesis symbol, Ride/Seat output) compared.
const CHANNELS: [(&str, &str); 5] = [("z_b", "ride.body.z.a"), ("z_c", "ride.cab.z.a"), ("phi_b", "ride.body.phi.a"), ("phi_c", "ride.cab.phi.a"), ("z_h", "seat.operator.a")];

/// Relative agreement asked of the co-simulation: a finite record of a random profile (statistical
/// error of a band rms over ~2 min about 2-3%) and a first-order hold at 1 ms.
pub const TOLERANCE: f64 = 0.05;

pub fn run(inp: &Inputs, scratch: &Path, quick: bool) -> Result<(String, Vec<Statement>), String> {
    let ride = cosim::fmu::locate::find(Path::new("Ride.fmu"))?;
    let seat = cosim::fmu::locate::find(Path::new("Seat.fmu"))?;
    let mut md = String::from("## Co-simulation cross-check (Terrain + Ride.fmu + Seat.fmu through the harness)\n\n");
    let th = &inp.thesis;
    let (p, s) = inp.machine(Machine::SixCyl);
    let speed_kmh = th.f64(&["track", "speed_kmh"])?;
    // A shorter record has a larger statistical error (30 s: about 10%, measured).
    let stop = if quick { 70.0 } else { 130.0 };
    let from = 10.0;
    // Every ride parameter and the cushion set from the same data the library uses, so the
    // comparison tests the co-simulation, not two parameter sets.
    let mut ride_params = vec!["machine = 6".to_string(), "dof = 12".to_string()];
    for (name, ..) in PARAMS {
        ride_params.push(format!("{name} = {:?}", p.get(name).unwrap_or(f64::NAN)));
    }
    let seat_params = format!("configuration = 0, m_s = {:?}, m_h = {:?}, k_h = {:?}, c_h = {:?}", s.m_s, s.m_h, s.k_h, s.c_h);
    let q = |x: &Path| x.display().to_string().replace('\\', "/");
    let text = format!(
        "name = \"reproduce-transit\"\n[experiment]\nstop = {stop}\nstep = 1e-3\nalgorithm = \"gauss-seidel\"\norder = [\"ride\", \"seat\"]\n\
         [signals.terrain]\nkind = \"terrain\"\nprofile = \"track\"\nseed = 1\nspeed_kmh = {speed_kmh}\nwheelbase = {:?}\n\
         [instances.ride]\nfmu = \"{}\"\nparameters = {{ {} }}\n[instances.seat]\nfmu = \"{}\"\nparameters = {{ {seat_params} }}\n\
         [[connections]]\nfrom = \"terrain.front.z\"\nto = \"ride.drum.z\"\n[[connections]]\nfrom = \"terrain.front.v\"\nto = \"ride.drum.v\"\n\
         [[connections]]\nfrom = \"terrain.rear.z\"\nto = \"ride.rear.z\"\n[[connections]]\nfrom = \"terrain.rear.v\"\nto = \"ride.rear.v\"\n\
         [[connections]]\nfrom = \"ride.floor.z\"\nto = \"seat.floor.z\"\n[[connections]]\nfrom = \"ride.floor.v\"\nto = \"seat.floor.v\"\n\
         [[connections]]\nfrom = \"seat.seat.force\"\nto = \"ride.seat.force\"\n\
         [output]\nrecord = [{}]\nstatistics_from = {from}\n",
        p.l_d + p.l_t,
        q(&ride),
        ride_params.join(", "),
        q(&seat),
        CHANNELS.iter().map(|c| format!("\"{}\"", c.1)).collect::<Vec<_>>().join(", ")
    );
    let path = scratch.join("transit-cosim.toml");
    std::fs::write(&path, &text).map_err(|e| format!("{}: {e}", path.display()))?;
    let sys = cosim::system::System::load(&path).map_err(|e| e.to_string())?;
    let out = cosim::run::run(&sys, None, false, false).map_err(|e| format!("transit co-simulation: {e}"))?;
    let t = out.recording.time();
    let k0 = t.iter().position(|&x| x >= from).unwrap_or(0);
    let fs = 1.0 / sys.experiment.step;
    let syms: Vec<String> = CHANNELS.iter().map(|c| c.0.to_string()).collect();
    // The FMU reports its body and cab at the c.g. (not at the thesis's sensors), on the
    // Terrain FMU's built-in track: the printed spectrum.
    let at_cg = Inputs { layouts: [fmu_ride::calibration::SensorLayout::default(); 2], excitation: super::tables::nominal_excitation(&inp.thesis)?, ..inp.clone() };
    let lin = transit_values(&at_cg, Machine::SixCyl, Variant::Dof12, &syms)?;
    let _ = writeln!(md, "6cyl, 12-DOF, cushion seat, {speed_kmh} km/h on the identified track (built-in terrain, seed 1), step 1 ms, {} s recorded after {from} s; every Ride.fmu parameter and the cushion set from the data the library uses. Band rms 0.5-20 Hz from a Welch PSD (0.25 Hz resolution, 75% overlap) vs the frequency-domain rms (Eqs 4.12-4.17, 5.1). Tolerance {:.0}% (statistics of a finite random record: a 30 s record deviates by about 10%, the 120 s record by about 2%).\n\n| sensor | co-simulation | frequency domain | deviation | verdict |\n|---|---|---|---|---|", stop - from, 100.0 * TOLERANCE);
    // The deviation of largest magnitude, with its sign.
    let mut worst: f64 = 0.0;
    for (k, (sym, col)) in CHANNELS.iter().enumerate() {
        let x = out.recording.column(col).ok_or_else(|| format!("transit co-simulation: no column {col}"))?;
        let n = evaluation::psd::nperseg_for_resolution(fs, 0.25).map_err(|e| e.to_string())?;
        let psd = evaluation::psd::welch_psd(&x[k0..], fs, n, 0.75).map_err(|e| e.to_string())?;
        let a = evaluation::psd::rms_between(&psd, TRANSIT_BAND.0, TRANSIT_BAND.1).map_err(|e| e.to_string())?;
        let l = lin[k].ok_or("no linear value")?;
        let d = a / l - 1.0;
        if d.abs() > worst.abs() {
            worst = d;
        }
        let _ = writeln!(md, "| {sym} ({col}) | {a:.4} | {l:.4} | {:+.2}% | {} |", 100.0 * d, if d.abs() <= TOLERANCE { "ok" } else { "**outside**" });
    }
    let _ = writeln!(md);
    let st = Statement {
        what: "the co-simulated transit vehicle (Terrain + Ride.fmu + Seat.fmu) reproduces the frequency-domain transit rms (6cyl 12-DOF)".into(),
        thesis: "(consistency of our two paths)".into(),
        ours: format!("worst of {} sensors {:+.1}%", CHANNELS.len(), 100.0 * worst),
        holds: worst.abs() <= TOLERANCE,
        note: format!("within {:.0}%", 100.0 * TOLERANCE),
    };
    Ok((md, vec![st]))
}
