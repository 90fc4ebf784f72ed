//! Why a cell deviates: a reason for every cell outside tolerance, and the account of what the
//! committed parameters were identified from and what the published model results could still
//! determine (issue item 2).

use super::tables::{Axis, Inputs, Table};
use fmu_ride::params::{DataFile, Machine};
use std::fmt::Write as _;

/// Fills `reason` of every row outside tolerance.
pub fn reasons(_inp: &Inputs, tables: &mut [Table]) -> Result<(), String> {
    for t in tables.iter_mut() {
        let id = t.id;
        for r in t.rows.iter_mut().filter(|r| !r.within()) {
            r.reason = Some(reason(id, &r.label, r.axis, r.deviation()));
        }
    }
    Ok(())
}

fn reason(id: &str, _label: &str, axis: Axis, dev: Option<f64>) -> String {
    let Some(d) = dev else {
        return "x_h (fore-aft at the seat pad) is not an output of our models: the seat model (Eq 2.8) is vertical only, as the thesis's".into();
    };
    let up = d > 0.0;
    match (id, axis) {
        ("4-2" | "4-3", _) => "the omitted parameters (mount positions, heights, longitudinal stiffnesses, cushion) were identified by fmu-ride from these frequencies within physical bounds; the fit cannot place every mode at once (MODAL.md: best each mode group reaches alone)".into(),
        (_, Axis::ForeAft) => format!("fore-aft response {} than the thesis's: it is set by the longitudinal stiffness and damping of tires and mounts and by the heights of the bodies and mounts, none of which the thesis prints; fmu-ride identified them from frequencies only, and mount damping is an assumption (zeta 0.05)", if up { "larger" } else { "smaller" }),
        (_, Axis::Pitch) => format!("pitch response {} than the thesis's: cab pitch is set by the cab mount positions l_cf, l_cr (identified from frequencies only) and the mount damping (assumed zeta 0.05, not printed)", if up { "larger" } else { "smaller" }),
        (_, Axis::Vertical) => format!("vertical response {} than the thesis's: the lightly damped cab and cushion modes dominate; their damping is not printed (assumed: mounts zeta 0.05, cushion zeta 0.25) and the cushion stiffness is the frequency-identified one", if up { "larger" } else { "smaller" }),
    }
}

/// "What is identified from what": the sources of the committed data, per parameter class.
pub fn identification(_inp: &Inputs, tables: &[Table]) -> Result<String, String> {
    let mut s = String::from("## What is identified from what\n\n");
    let _ = writeln!(s, "The parameters of Table 4-1 are used as printed. The others come from fmu-ride's `identify-ride` (committed data files; source of each value below): positions and heights of the engine and cab mounts, longitudinal stiffness ratios and the cushion stiffness are fitted to the natural frequencies of Tables 4-2/4-3 only; every damping value the thesis omits is an assumption. The joint calibration of item 2 (fitting the same parameters to the published model results of Tables 4-4/4-5, 5-1, 5-2..5-8 as well) is not implemented yet; what it would fit:\n");
    let _ = writeln!(s, "| parameter group | determined now by | published figure that would determine it in the joint calibration |\n|---|---|---|");
    for (g, now, then) in [
        ("cab mount positions l_cf, l_cr; heights h_c, h_cm", "Tables 4-2/4-3 (z_c, phi_c, x_c modes)", "Tables 4-4/4-5 phi_c and x_c rows; Table 5-3 (cab mounts scaled) pitch column"),
        ("engine mount positions l_ef, l_er; heights h_e, h_em", "Tables 4-2/4-3 (z_e, phi_e, x_e modes)", "weakly by any rms table (the engine is not a sensor); stays unidentifiable beyond the frequencies"),
        ("mount damping c_ef, c_er, c_cf, c_cr (z and x)", "assumption zeta = 0.05 (natural rubber)", "the peak heights: Tables 4-4/4-5 z_c, z_h; Table 5-1 vertical a vs a_w"),
        ("cushion k_h, c_h", "k_h from the z_h mode (6.1 Hz); c_h assumption zeta 0.25", "Table 5-4 nominal cushion row; Tables 4-4/4-5 z_h"),
        ("longitudinal stiffness k_d^x, k_t^x, k_ej^x, k_cj^x and damping", "x_b, x_e, x_c modes (12-DOF); damping assumed proportional", "fore-aft columns of Tables 4-4/4-5, 5-1..5-6"),
        ("road levels behind Table 5-1", "ISO 8608 geometric means (interpretation)", "Table 5-1 a columns: one level factor per class (reported under Table 5-1)"),
        ("track spectrum per machine", "one spectrum for both (interpretation)", "Tables 4-4/4-5 model columns: one level factor per machine (reported under the tables)"),
    ] {
        let _ = writeln!(s, "| {g} | {now} | {then} |");
    }
    let _ = writeln!(s, "\nSources of the committed values:\n");
    let _ = writeln!(s, "| machine | parameter | value | source |\n|---|---|---|---|");
    for m in Machine::all() {
        let d = DataFile::load(m)?;
        for (name, e) in d.ride.iter().chain(d.seat.iter()) {
            if e.source.starts_with("Table 4-1") {
                continue;
            }
            let src: String = e.source.split(':').next().unwrap_or("").chars().take(60).collect();
            let _ = writeln!(s, "| {} | {name} | {:.6} {} | {src} |", m.key(), e.value, e.unit);
        }
    }
    let n_fail: usize = tables.iter().filter(|t| t.target).map(Table::failures).sum();
    let _ = writeln!(s, "\n{n_fail} cells of the nine model tables are outside tolerance with these parameters.\n");
    Ok(s)
}
