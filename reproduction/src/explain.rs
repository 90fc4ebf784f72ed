//! Why a cell deviates: a reason for every cell outside tolerance, and the account of what the
//! adopted parameters were identified from and what the published model results could still
//! determine (issue item 2).

use super::linear::Travel;
use super::tables::{Axis, Inputs, Operating, TRANSIT_BAND, Table};
use evaluation::weighting::Weighting;
use fmu_ride::analysis::{SeatLinear, Vehicle};
use fmu_ride::assembly::Variant;
use fmu_ride::identify;
use fmu_ride::params::{DataFile, Machine, RideParams};
use std::fmt::Write as _;

/// One variation of an omitted parameter group and what it does to the nominal cells.
pub struct Probe {
    pub name: &'static str,
    /// Ratios to the nominal: Table 5-1 10 km/h class C floor a (fore-aft, vertical, pitch),
    /// Table 5-4 seat a, Table 4-5 12-DOF z_h, phi_c, x_c.
    pub ratios: [f64; 7],
    /// Largest |deviation| of the 6cyl 12-DOF natural frequencies from Table 4-3 after the change.
    pub worst_mode: f64,
}

pub const PROBE_CELLS: [&str; 7] = ["5-1 fore-aft a", "5-1 vertical a", "5-1 pitch a", "5-4 seat a", "4-5 z_h", "4-5 phi_c", "4-5 x_c"];

fn cells(inp: &Inputs, p: &RideParams, s: &SeatLinear) -> Result<[f64; 7], String> {
    let op = Operating::of(inp);
    let floor = op.platform(p, s, 10.0, "C")?;
    let seat = op.at(p, s, 10.0, "C", &[("seat.z", Weighting::Wk)])?;
    let veh = Vehicle::assemble(p, Variant::Dof12, Some(s))?;
    let th = &inp.thesis;
    let speed = th.f64(&["track", "speed_kmh"])? / 3.6;
    let psd = inp.track_psd(Machine::SixCyl, speed)?;
    let tr = Travel { vehicle: &veh, wheelbase: p.l_d + p.l_t, speed };
    let t = tr.rms(&["seat.z", "cab.phi", "cab.x"], &psd, TRANSIT_BAND.0, TRANSIT_BAND.1)?;
    Ok([floor[0].0, floor[1].0, floor[2].0, seat[0].0, t[0], t[1], t[2]])
}

fn worst_mode(inp: &Inputs, p: &RideParams, s: &SeatLinear) -> Result<f64, String> {
    let targets = inp.thesis.floats(&["frequencies", "6cyl", "model_12dof"])?;
    let veh = Vehicle::assemble(p, Variant::Dof12, Some(s))?;
    let (rows, _) = identify::labelled_modes(&veh, &targets)?;
    Ok(rows.iter().filter(|r| r.target.is_finite()).map(|r| r.deviation.abs()).fold(0.0, f64::max))
}

/// How the nominal 6cyl cells respond to each omitted-parameter group (evidence for the reasons
/// and for what the joint calibration can identify).
pub fn probes(inp: &Inputs) -> Result<(Vec<Probe>, f64), String> {
    let (p0, s0) = (&inp.p6, &inp.s6);
    let base = cells(inp, p0, s0)?;
    let base_mode = worst_mode(inp, p0, s0)?;
    let mul = |p: &mut RideParams, names: &[&str], f: f64| {
        for n in names {
            let v = p.get(n).expect("known parameter");
            p.set(n, v * f);
        }
    };
    let printed_kh = inp.thesis.f64(&["vehicle", "6cyl", "k_h_z"])?;
    type Change = Box<dyn Fn(&mut RideParams, &mut SeatLinear)>;
    let changes: Vec<(&'static str, Change)> = vec![
        ("all engine and cab mount damping x3", Box::new(move |p, _| mul(p, &["c_ef_z", "c_er_z", "c_cf_z", "c_cr_z", "c_ef_x", "c_er_x", "c_cf_x", "c_cr_x"], 3.0))),
        ("cab mount damping x3", Box::new(move |p, _| mul(p, &["c_cf_z", "c_cr_z", "c_cf_x", "c_cr_x"], 3.0))),
        ("cushion damping c_h x2", Box::new(|_, s| s.c_h *= 2.0)),
        ("cushion k_h = Table 4-1's printed value", Box::new(move |_, s| s.k_h = printed_kh)),
        ("longitudinal stiffness of tires and all mounts x0.5", Box::new(move |p, _| mul(p, &["k_d_x", "k_t_x", "k_ef_x", "k_er_x", "k_cf_x", "k_cr_x"], 0.5))),
        ("longitudinal damping of tires and all mounts x3", Box::new(move |p, _| mul(p, &["c_d_x", "c_t_x", "c_ef_x", "c_er_x", "c_cf_x", "c_cr_x"], 3.0))),
        ("cab mount spacing l_cf, l_cr x1.5", Box::new(move |p, _| mul(p, &["l_cf", "l_cr"], 1.5))),
        ("cab c.g. above its mounts h_cm x0.5 (h_c kept)", Box::new(move |p, _| mul(p, &["h_cm"], 0.5))),
    ];
    let mut out = Vec::new();
    for (name, f) in changes {
        let (mut p, mut s) = (p0.clone(), s0.clone());
        f(&mut p, &mut s);
        let c = cells(inp, &p, &s)?;
        let mut ratios = [0.0; 7];
        for k in 0..7 {
            ratios[k] = c[k] / base[k];
        }
        out.push(Probe { name, ratios, worst_mode: worst_mode(inp, &p, &s)? });
    }
    Ok((out, base_mode))
}

/// The probe table (markdown) with the thesis/ours ratio each cell would need.
pub fn probe_table(inp: &Inputs, tables: &[Table], probes: &[Probe], base_mode: f64) -> String {
    let need = |id: &str, label: &str| tables.iter().find(|t| t.id == id).and_then(|t| t.rows.iter().find(|r| r.label == label)).and_then(|r| r.ours.map(|o| r.thesis / o));
    let needed = [
        need("5-1", "10 km/h class C fore-aft a"),
        need("5-1", "10 km/h class C vertical a"),
        need("5-1", "10 km/h class C pitch a"),
        need("5-4", "nominal soft cushion vertical a"),
        need("4-5", "12-DOF z_h"),
        need("4-5", "12-DOF phi_c"),
        need("4-5", "12-DOF x_c"),
    ];
    let _ = inp;
    let mut s = String::from("## Sensitivity of the nominal 6cyl cells to the omitted parameters

Each row changes one group the thesis does not print and gives ours(changed) / ours(adopted) for seven cells, and the worst deviation of the 12-DOF natural frequencies from Table 4-3 after the change. A group that moves an rms cell strongly while the frequencies stay put can only be identified from the rms tables (the joint calibration, section \"Joint calibration\", which fitted the adopted set).

");
    let _ = writeln!(s, "| change | {} | worst 12-DOF mode deviation |
|---|{}---|", PROBE_CELLS.join(" | "), "---|".repeat(7));
    let f = |x: Option<f64>| x.map_or("-".into(), |v| format!("{v:.2}"));
    let _ = writeln!(s, "| **thesis / ours (what a fit would need)** | {} | {:.1}% (adopted) |", needed.iter().map(|x| f(*x)).collect::<Vec<_>>().join(" | "), 100.0 * base_mode);
    for p in probes {
        let _ = writeln!(s, "| {} | {} | {:.1}% |", p.name, p.ratios.iter().map(|x| format!("{x:.2}")).collect::<Vec<_>>().join(" | "), 100.0 * p.worst_mode);
    }
    s
}

/// Fills `reason` of every row outside tolerance, citing the measured probe that moves that
/// kind of cell most.
pub fn reasons(inp: &Inputs, tables: &mut [Table]) -> Result<(), String> {
    let (pr, _) = probes(inp)?;
    let strongest = |k: usize| -> String {
        let best = pr.iter().max_by(|a, b| (a.ratios[k].ln().abs()).total_cmp(&b.ratios[k].ln().abs()));
        best.map_or(String::new(), |b| format!(" (measured: {} changes the {} cell by x{:.2} while the worst mode deviation becomes {:.0}%)", b.name, PROBE_CELLS[k], b.ratios[k], 100.0 * b.worst_mode))
    };
    let hint = [strongest(0), strongest(1), strongest(2), strongest(3)];
    for t in tables.iter_mut() {
        let id = t.id;
        for r in t.rows.iter_mut().filter(|r| !r.within()) {
            let seat = r.label.contains("z_h") || id == "5-4";
            let h = match (r.axis, seat) {
                (_, true) => &hint[3],
                (Axis::ForeAft, _) => &hint[0],
                (Axis::Vertical, _) => &hint[1],
                (Axis::Pitch, _) => &hint[2],
            };
            r.reason = Some(format!("{}{}", reason(id, &r.label, r.axis, r.deviation()), if id.starts_with("4-2") || id.starts_with("4-3") { "" } else { h.as_str() }));
        }
    }
    Ok(())
}

fn reason(id: &str, label: &str, axis: Axis, dev: Option<f64>) -> String {
    let Some(d) = dev else {
        return "not computed by our models".into();
    };
    let up = if d > 0.0 { "larger" } else { "smaller" };
    let seat = label.contains("z_h") || id == "5-4";
    match (id, axis) {
        ("4-2" | "4-3", _) => "natural frequency: the mount positions, heights and longitudinal ratios are shared by the frequency fit and the rms tables, and the joint calibration trades this mode against the rms cells (fmu-ride MODAL.md: the best each mode group reaches alone, and the cushion/cab-bounce chain bound for z_h)".into(),
        ("5-4", _) => format!("occupant response {up} than the thesis's: the suspension-seat rows' a_w/a of 0.85-0.89 (thesis) needs occupant motion in the 4-8 Hz band, which a 1-2 Hz suspension under a linear cushion does not pass (ours 0.66-0.77, as W_k at 1-2 Hz is 0.5-0.7); the seat suspension and cushion are as Eqs 5.4-5.5 and Table 4-1 print them"),
        _ if seat => format!("occupant response {up} than the thesis's: a base-excited cushion passes the floor with a gain of at least 1 below sqrt(2) f_h whatever its damping, so with the z_h mode held at 6.1 Hz (Tables 4-2/4-3) the occupant moves more than the floor under it over the platform's 1.7-5.6 Hz modes; the calibration takes zeta_h to its bound (0.5) against it, while the thesis's z_h/z_c is 0.87-1.04"),
        (_, Axis::ForeAft) => format!("fore-aft response {up} than the thesis's: set by the longitudinal stiffness and damping of tires and mounts and by the heights of bodies, mounts and sensors, none printed (calibrated within bounds); the 7-DOF model's fore-aft cells come only from pitch at the sensor heights"),
        (_, Axis::Pitch) => format!("pitch response {up} than the thesis's: cab pitch is set by the cab mount spacing l_cf, l_cr and the mount damping, neither printed (calibrated within bounds)"),
        (_, Axis::Vertical) => format!("vertical response {up} than the thesis's: the lightly damped body and cab modes dominate; mount damping and sensor positions are not printed (calibrated within bounds)"),
    }
}

/// "What is identified from what": the sources of the adopted data, per parameter class.
pub fn identification(_inp: &Inputs, tables: &[Table]) -> Result<String, String> {
    let mut s = String::from("## What is identified from what\n\n");
    let _ = writeln!(s, "The parameters of Table 4-1 are used as printed. The others come in two reproducible layers: fmu-ride's `identify-ride` fits engine and cab mount positions, heights, longitudinal stiffness ratios and the cushion to the natural frequencies of Tables 4-2/4-3 (damping from stated assumptions; `fmu-ride/data/*.toml`); `harness reproduce --calibrate` then refines the groups below jointly on the nine published model tables (`fmu-ride/data/calibration.toml`, section \"Joint calibration\"). The FMUs and every table use the result. Which published figure determines which group:\n");
    let _ = writeln!(s, "| parameter group | frequency identification | joint calibration |\n|---|---|---|");
    for (g, now, then) in [
        ("cab mount positions l_cf, l_cr; heights h_c, h_cm", "Tables 4-2/4-3 (z_c, phi_c, x_c modes)", "with Tables 4-4/4-5 phi_c, x_c and Tables 5-1, 5-3 pitch and fore-aft columns"),
        ("sensor positions (body IMU, platform IMU, seat pad; Eq 4.16)", "at the c.g.", "Tables 4-4/4-5: the 7-DOF fore-aft cells (pitch at the sensor height), z_b, z_c, x_h; the body IMU's offset per machine (one mounting place, two body c.g.)"),
        ("engine mount positions l_ef, l_er; heights h_e, h_em", "Tables 4-2/4-3 (z_e, phi_e, x_e modes)", "per machine, with every table through the engine's coupling to the body (no rms table has an engine sensor), the modes held in their band"),
        ("mount damping (z and x), engine and cab", "assumption zeta = 0.05 (natural rubber)", "peak heights: Tables 4-4/4-5 z_c, z_h; Table 5-1 a vs a_w; Table 5-3; the engine's per machine"),
        ("vehicle cushion k_h, c_h (Tables 4-2..4-5, floor tables)", "k_h from the z_h mode; c_h assumption zeta 0.25", "Tables 4-4/4-5 z_h together with the z_h mode; zeta_h also by Table 5-4"),
        ("Table 5-4's softer cushion", "-", "Table 4-1's k_h = 22 kN/m as printed (section 5.2.3: 'an unsuspended seat comprising a softer cushion'), the vehicle cushion's zeta_h"),
        ("longitudinal stiffness ratios and damping", "x_b, x_e, x_c modes (12-DOF); damping with the vertical c/k", "fore-aft columns of Tables 4-4/4-5, 5-1..5-6; the engine mount and tire ratios per machine"),
        ("road classes behind Table 5-1", "the two-slope classes of Eq 1.9 (N2 = 1.5, confirmed by the speed trend) at their geometric means (interpretation)", "one level factor for all classes (Tables 5-1..5-6)"),
        ("track spectrum per machine", "the printed one for both (N1 = 3, N2 = 4)", "one level factor per machine and one slope N2 above Omega_0 (Tables 4-4/4-5: z_ff against z_a sets the slope)"),
        ("drum mass, articulation geometry (Tables 5-6/5-7)", "interpretations stated under the tables", "not calibrated"),
    ] {
        let _ = writeln!(s, "| {g} | {now} | {then} |");
    }
    let _ = writeln!(s, "\nSources of the adopted values:\n");
    let _ = writeln!(s, "| machine | parameter | value | source |\n|---|---|---|---|");
    for m in Machine::all() {
        let d = DataFile::load(m)?;
        for (name, e) in d.ride.iter().chain(d.seat.iter()) {
            if e.source.starts_with("Table 4-1") {
                continue;
            }
            let src = super::report::clip(e.source.split(':').next().unwrap_or(""), 60);
            let _ = writeln!(s, "| {} | {name} | {:.6} {} | {src} |", m.key(), e.value, e.unit);
        }
    }
    let n_fail: usize = tables.iter().filter(|t| t.target).map(Table::failures).sum();
    let _ = writeln!(s, "\n{n_fail} cells of the nine model tables are outside tolerance with these parameters.\n");
    Ok(s)
}
