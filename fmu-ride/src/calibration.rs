//! The adopted parameter set: the frequency identification refined by the joint calibration.
//!
//! Two reproducible layers on top of Table 4-1:
//! 1. `data/<machine>.toml`: the values the natural frequencies determine, fitted by
//!    `identify-ride` to Tables 4-2/4-3 (damping from stated assumptions);
//! 2. `data/calibration.toml`: the unknowns below, fitted by `harness reproduce --calibrate`
//!    jointly to the thesis's nine published model tables (frequencies and rms responses).
//!
//! [`crate::params::DataFile::load`] returns layer 1 with layer 2 applied (every changed value's
//! source says so); [`crate::params::DataFile::identified`] returns layer 1 alone, the base of
//! both fits, so rerunning either command reproduces the committed files.

use crate::identify::ZETA_RUBBER;
pub use crate::identify::Unknown;
use crate::params::{Machine, RideParams};
use std::fmt::Write as _;

/// The calibrated unknowns, in the order of the vector in `data/calibration.toml`. One value serves
/// both machines where Table 4-1 gives them the same part (operator station and its mounts, seat,
/// drum and its mounts, tires, instrumentation; section 3.2); a name ending in 4 or 6 is that
/// machine's own where the machines differ (engine and its mounts, rear frame and body c.g., axle
/// load, the track each drove on). The engine's mount geometry, which identify-ride fits to the
/// frequencies alone, is refined here as the cab's is.
pub const UNKNOWNS: [Unknown; 35] = [
    Unknown { name: "zeta_cab", lo: 0.02, hi: 0.30, why: "cab mount damping ratio (z and x): rubber 0.02-0.1, hydro/viscous mounts up to 0.3" },
    Unknown { name: "zeta_eng4", lo: 0.02, hi: 0.30, why: "4cyl engine mount damping ratio (z and x), as the cab's; per machine: the engines and their mounts differ (Table 4-1: 470 vs 600 kg on 0.8 vs 1.0 MN/m)" },
    Unknown { name: "zeta_eng6", lo: 0.02, hi: 0.30, why: "6cyl engine mount damping ratio (z and x), as the cab's; per machine: the engines and their mounts differ (Table 4-1: 470 vs 600 kg on 0.8 vs 1.0 MN/m)" },
    Unknown { name: "f_h", lo: 3.0, hi: 7.0, why: "uncoupled cushion frequency, Hz (section 5.2.3: unsuspended cushions 3-7 Hz)" },
    Unknown { name: "zeta_h", lo: 0.1, hi: 0.5, why: "cushion damping ratio (polyurethane cushions with occupant 0.2-0.35; wider bound)" },
    Unknown { name: "kx_d", lo: 0.1, hi: 1.5, why: "drum mount k_d^x / k_d^z (rubber shear softer than compression)" },
    Unknown { name: "kx_t4", lo: 0.1, hi: 3.0, why: "4cyl tire k_t^x / k_t^z; per machine: the same tires under different axle loads (Table 4-1: body 5700 vs 6100 kg, l_t 1.4 vs 1.3 m), and a tire's longitudinal stiffness grows with its load" },
    Unknown { name: "kx_t6", lo: 0.1, hi: 3.0, why: "6cyl tire k_t^x / k_t^z; per machine: the same tires under different axle loads (Table 4-1: body 5700 vs 6100 kg, l_t 1.4 vs 1.3 m), and a tire's longitudinal stiffness grows with its load" },
    Unknown { name: "kx_e4", lo: 0.2, hi: 5.0, why: "4cyl engine mount k_ej^x / k_ej^z; per machine: the engines and their mounts differ (Table 4-1)" },
    Unknown { name: "kx_e6", lo: 0.2, hi: 5.0, why: "6cyl engine mount k_ej^x / k_ej^z; per machine: the engines and their mounts differ (Table 4-1)" },
    Unknown { name: "kx_c", lo: 0.2, hi: 5.0, why: "cab mount k_cj^x / k_cj^z" },
    Unknown { name: "zeta_x", lo: 0.3, hi: 5.0, why: "scale of the longitudinal drum and tire damping over the vertical c/k ratio (tire-soil shear adds damping)" },
    Unknown { name: "l_ef4", lo: 0.1, hi: 1.0, why: "4cyl front engine mount ahead of the engine c.g., m (within the engine group length); the frequencies alone leave it loose (identify-ride)" },
    Unknown { name: "l_ef6", lo: 0.1, hi: 1.0, why: "6cyl front engine mount ahead of the engine c.g., m (within the engine group length); the frequencies alone leave it loose (identify-ride)" },
    Unknown { name: "l_er4", lo: 0.1, hi: 1.0, why: "4cyl rear engine mount behind the engine c.g., m" },
    Unknown { name: "l_er6", lo: 0.1, hi: 1.0, why: "6cyl rear engine mount behind the engine c.g., m" },
    Unknown { name: "hm_e4", lo: -0.3, hi: 0.5, why: "4cyl engine mount plane above the body c.g., m (mounts on the rear frame 0.6-1.4 m above ground, the body c.g. about 0.9 m)" },
    Unknown { name: "hm_e6", lo: -0.3, hi: 0.5, why: "6cyl engine mount plane above the body c.g., m (mounts on the rear frame 0.6-1.4 m above ground, the body c.g. about 0.9 m)" },
    Unknown { name: "h_em4", lo: 0.05, hi: 0.6, why: "4cyl engine c.g. above its mounts, m" },
    Unknown { name: "h_em6", lo: 0.05, hi: 0.6, why: "6cyl engine c.g. above its mounts, m" },
    Unknown { name: "l_cf", lo: 0.1, hi: 1.0, why: "front cab mount ahead of the cab c.g., m (within the platform length)" },
    Unknown { name: "l_cr", lo: 0.1, hi: 1.0, why: "rear cab mount behind the cab c.g., m" },
    Unknown { name: "h_cm", lo: 0.05, hi: 1.2, why: "cab c.g. above its mounts / floor, m (open platform with ROPS)" },
    Unknown { name: "hm_c4", lo: 0.0, hi: 0.8, why: "4cyl cab mount plane above the body c.g., m (mounts on top of the rear frame); per machine: one operator station on two rear frames of different mass and geometry (Table 4-1: body 5700 vs 6100 kg, the cab at l_c -0.1 vs 0.0 m)" },
    Unknown { name: "hm_c6", lo: 0.0, hi: 0.8, why: "6cyl cab mount plane above the body c.g., m (mounts on top of the rear frame); per machine: one operator station on two rear frames of different mass and geometry (Table 4-1: body 5700 vs 6100 kg, the cab at l_c -0.1 vs 0.0 m)" },
    Unknown { name: "body_x4", lo: -0.3, hi: 1.0, why: "4cyl body IMU ahead of the body c.g., m (section 3.2.3: on the rear frame close to the c.g., 'close to hitch', i.e. towards the articulation); per machine: an offset from a body c.g. that differs between the machines (Table 4-1)" },
    Unknown { name: "body_x6", lo: -0.3, hi: 1.0, why: "6cyl body IMU ahead of the body c.g., m (section 3.2.3: on the rear frame close to the c.g., 'close to hitch', i.e. towards the articulation); per machine: an offset from a body c.g. that differs between the machines (Table 4-1)" },
    Unknown { name: "body_z4", lo: -0.3, hi: 0.8, why: "4cyl body IMU above the body c.g., m (on the rear frame); per machine: an offset from a body c.g. that differs between the machines (Table 4-1)" },
    Unknown { name: "body_z6", lo: -0.3, hi: 0.8, why: "6cyl body IMU above the body c.g., m (on the rear frame); per machine: an offset from a body c.g. that differs between the machines (Table 4-1)" },
    Unknown { name: "platform_x", lo: -0.6, hi: 0.6, why: "platform IMU ahead of the cab c.g., m (section 3.2.3: on the platform floor near the operator seat, 'close to cab c.g.'; its height is the floor's, -h_cm)" },
    Unknown { name: "pad_height", lo: 0.3, hi: 0.7, why: "seat-pad accelerometer above the floor at the seat point, m (seated operator, cushion top)" },
    Unknown { name: "road", lo: 0.5, hi: 2.0, why: "road class level over its geometric mean (a class spans x0.5..x2; the two-slope classes of Eq 1.9), Tables 5-1..5-6" },
    Unknown { name: "track4", lo: 0.5, hi: 2.0, why: "4cyl track level over the identified spectrum, at the slope's pivot (Figure 4-1: the machines' spectra differ below 0.4 cycle/m)" },
    Unknown { name: "track6", lo: 0.5, hi: 2.0, why: "6cyl track level over the identified spectrum, at the slope's pivot" },
    Unknown { name: "track_n2", lo: 1.5, hi: 4.0, why: "slope N2 of the track spectrum above Omega_0 (both machines): section 4.2.2's log-linear fit gives 4.0; its Eq 4.2 prints 1.5, the road classes' slope (Eq 1.9); the levels pivot at the transit band's centre" },
];

/// An unknown's name without its machine suffix, and the machine it belongs to (None: shared).
pub fn split_machine(name: &str) -> (&str, Option<Machine>) {
    for m in Machine::all() {
        if let Some(base) = name.strip_suffix(&m.cylinders().to_string()) {
            return (base, Some(m));
        }
    }
    (name, None)
}

/// The shared unknown `name` in `x`.
fn shared(x: &[f64], name: &str) -> f64 {
    x[UNKNOWNS.iter().position(|u| u.name == name).expect("a calibration unknown")]
}

/// Unknown `name` of machine `m` in `x`: the machine's own value where it has one, else the shared.
fn value(x: &[f64], name: &str, m: Machine) -> f64 {
    UNKNOWNS.iter().position(|u| split_machine(u.name) == (name, Some(m))).map_or_else(|| shared(x, name), |i| x[i])
}

/// Where the thesis's sensors sit (section 3.2.3; Eq 4.16's R_sens), which it does not print:
/// offsets (forward, up) from the body and cab c.g. and the seat pad's height above the floor.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
pub struct SensorLayout {
    pub body: (f64, f64),
    pub platform: (f64, f64),
    pub pad_height: f64,
}

impl Default for SensorLayout {
    /// IMUs at the c.g. (our outputs), the pad at a typical seat height.
    fn default() -> Self {
        SensorLayout { body: (0.0, 0.0), platform: (0.0, 0.0), pad_height: 0.45 }
    }
}

/// The vehicle half of an unknown vector applied to the identified parameters `p` of `machine`
/// (and the cushion on an occupant of mass `m_h`): returns the parameters and (k_h, c_h).
/// `p` must be the identified set: its mount damping is the ZETA_RUBBER assumption.
pub fn apply(machine: Machine, p: &RideParams, m_h: f64, x: &[f64]) -> (RideParams, f64, f64) {
    let v = |n: &str| value(x, n, machine);
    let mut p = p.clone();
    let (zc, ze) = (v("zeta_cab") / ZETA_RUBBER, v("zeta_eng") / ZETA_RUBBER);
    // Longitudinal mount stiffness from its ratio; damping at constant zeta scales with sqrt(k)
    // (c = 2 zeta sqrt(k m)).
    for (kx, kz, cx, ratio, z) in [("k_ef_x", "k_ef_z", "c_ef_x", v("kx_e"), ze), ("k_er_x", "k_er_z", "c_er_x", v("kx_e"), ze), ("k_cf_x", "k_cf_z", "c_cf_x", v("kx_c"), zc), ("k_cr_x", "k_cr_z", "c_cr_x", v("kx_c"), zc)] {
        let (old, kzv, c) = (p.get(kx).expect("ride parameter"), p.get(kz).expect("ride parameter"), p.get(cx).expect("ride parameter"));
        let new = ratio * kzv;
        p.set(kx, new);
        p.set(cx, c * (new / old).sqrt() * z);
    }
    for (n, z) in [("c_ef_z", ze), ("c_er_z", ze), ("c_cf_z", zc), ("c_cr_z", zc)] {
        let c = p.get(n).expect("ride parameter");
        p.set(n, c * z);
    }
    p.k_d_x = v("kx_d") * p.k_d_z;
    p.c_d_x = v("zeta_x") * p.c_d_z / p.k_d_z * p.k_d_x;
    p.k_t_x = v("kx_t") * p.k_t_z;
    p.c_t_x = v("zeta_x") * p.c_t_z / p.k_t_z * p.k_t_x;
    p.l_ef = v("l_ef");
    p.l_er = v("l_er");
    p.h_em = v("h_em");
    p.h_e = v("h_em") + v("hm_e");
    p.l_cf = v("l_cf");
    p.l_cr = v("l_cr");
    p.h_cm = v("h_cm");
    p.h_c = v("h_cm") + v("hm_c");
    let w = 2.0 * std::f64::consts::PI * v("f_h");
    let k_h = w * w * m_h;
    let c_h = 2.0 * v("zeta_h") * (k_h * m_h).sqrt();
    (p, k_h, c_h)
}

impl SensorLayout {
    /// The offsets in the order of Ride.fmu's `sensor.*` parameters.
    pub fn offsets_mut(&mut self) -> [&mut f64; 5] {
        [&mut self.body.0, &mut self.body.1, &mut self.platform.0, &mut self.platform.1, &mut self.pad_height]
    }
    /// The committed calibration's layout on `machine`.
    pub fn committed(machine: Machine) -> Result<Self, String> {
        Ok(sensor_layout(&Calibration::committed()?.x, machine))
    }
}

pub fn sensor_layout(x: &[f64], machine: Machine) -> SensorLayout {
    let v = |n: &str| value(x, n, machine);
    // One platform IMU for every table (section 3.2.3: "on the platform floor near the operator
    // seat"; section 5.2.1 reads "the cab near the operator seat"): on the floor, so its height is
    // the floor's, h_cm below the cab c.g.; only its fore-aft place is unknown.
    SensorLayout { body: (v("body_x"), v("body_z")), platform: (v("platform_x"), -v("h_cm")), pad_height: v("pad_height") }
}

/// The excitation behind the thesis's tables, which it prints only in part.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Excitation {
    /// Level factor on the ISO 8608 class spectra of Tables 5-1..5-8 (1 = geometric mean).
    pub road: f64,
    /// Level factors [4cyl, 6cyl] on the identified track of Tables 4-4/4-5, at the pivot.
    pub track: [f64; 2],
    /// The track spectrum's slope above Omega_0 (section 4.2.2 prints N2 = 4).
    pub track_n2: f64,
}

pub fn excitation(x: &[f64]) -> Excitation {
    Excitation { road: shared(x, "road"), track: Machine::all().map(|m| value(x, "track", m)), track_n2: shared(x, "track_n2") }
}

/// How the committed vector was fitted, and the evidence it leaves.
#[derive(Debug, Clone, PartialEq)]
pub struct Calibration {
    pub command: String,
    pub seed: u64,
    pub starts: usize,
    pub evaluations: usize,
    pub x: Vec<f64>,
    /// Each model table fitted alone by a global search: its lowest rms and where.
    pub alone: Vec<Alone>,
}

/// A model table's lowest rms ln(ours/thesis) when the other tables are ignored, and the unknown
/// vector (in [`UNKNOWNS`] order) that reaches it.
#[derive(Debug, Clone, PartialEq)]
pub struct Alone {
    pub table: String,
    pub rms: f64,
    pub x: Vec<f64>,
    /// Searched with every natural frequency of Tables 4-2/4-3 held in its band, as the joint fit
    /// holds them (else: the modes ignored too).
    pub modes_held: bool,
}

pub fn at_bound(u: &Unknown, x: f64) -> bool {
    let d = 0.01 * (u.hi - u.lo);
    x <= u.lo + d || x >= u.hi - d
}

impl Calibration {
    /// The committed `data/calibration.toml`.
    pub fn committed() -> Result<Self, String> {
        Self::parse(include_str!("../data/calibration.toml")).map_err(|e| format!("fmu-ride/data/calibration.toml: {e}"))
    }

    pub fn parse(text: &str) -> Result<Self, String> {
        let t: toml::Table = toml::from_str(text).map_err(|e| e.to_string())?;
        let vals = t.get("values").and_then(|v| v.as_table()).ok_or("no [values] table")?;
        let meta = t.get("calibration").and_then(|v| v.as_table()).ok_or("no [calibration] table")?;
        let int = |k: &str| meta.get(k).and_then(|v| v.as_integer()).unwrap_or(0).max(0);
        let mut x = Vec::new();
        for u in &UNKNOWNS {
            let v = vals.get(u.name).and_then(|e| e.get("value")).and_then(|v| v.as_float()).ok_or_else(|| format!("unknown `{}` missing; rerun `harness reproduce --calibrate`", u.name))?;
            if !(u.lo..=u.hi).contains(&v) {
                return Err(format!("{} = {v} is outside its bounds [{}, {}] ({})", u.name, u.lo, u.hi, u.why));
            }
            x.push(v);
        }
        if let Some(extra) = vals.keys().find(|k| !UNKNOWNS.iter().any(|u| u.name == k.as_str())) {
            return Err(format!("`{extra}` is not a calibration unknown (known: {})", UNKNOWNS.iter().map(|u| u.name).collect::<Vec<_>>().join(", ")));
        }
        let mut alone = Vec::new();
        for (section, modes_held) in [("alone", false), ("held", true)] {
            for (k, v) in t.get(section).and_then(|v| v.as_table()).into_iter().flatten() {
                let rms = v.get("rms").and_then(|r| r.as_float()).ok_or_else(|| format!("[{section}.\"{k}\"]: no rms"))?;
                let x: Vec<f64> = v.get("x").and_then(|x| x.as_array()).map(|a| a.iter().filter_map(|e| e.as_float()).collect()).unwrap_or_default();
                if x.len() != UNKNOWNS.len() {
                    return Err(format!("[{section}.\"{k}\"]: x has {} values, the unknowns are {}", x.len(), UNKNOWNS.len()));
                }
                alone.push(Alone { table: k.clone(), rms, x, modes_held });
            }
        }
        Ok(Calibration {
            command: meta.get("command").and_then(|v| v.as_str()).unwrap_or("harness reproduce --calibrate").to_string(),
            seed: int("seed") as u64,
            starts: int("starts") as usize,
            evaluations: int("evaluations") as usize,
            x,
            alone,
        })
    }

    /// The file text; `summary` lines become the header comment.
    pub fn to_toml(&self, summary: &str) -> String {
        let mut s = String::from("# Joint calibration written by `harness reproduce --calibrate`; do not edit by hand.\n# Applied on top of the frequency identification in 4cyl.toml / 6cyl.toml by fmu_ride::params::DataFile::load.\n");
        for line in summary.lines() {
            let _ = writeln!(s, "# {line}");
        }
        let _ = writeln!(s, "[calibration]\ncommand = \"{}\"\nseed = {}\nstarts = {}\nevaluations = {}\n\n[values]", self.command, self.seed, self.starts, self.evaluations);
        for (u, x) in UNKNOWNS.iter().zip(&self.x) {
            let _ = writeln!(s, "{} = {{ value = {x:?}, lo = {}, hi = {}, at_bound = {}, why = \"{}\" }}", u.name, u.lo, u.hi, at_bound(u, *x), u.why);
        }
        let _ = writeln!(s, "\n# Lowest rms ln(ours/thesis) of each table fitted alone (global search, other tables ignored),\n# and the unknowns (in [values] order) that reach it: [alone] with the natural frequencies ignored\n# too, [held] with every one held in its band as the joint fit holds them.");
        for a in &self.alone {
            let _ = writeln!(s, "[{}.\"{}\"]\nrms = {:.5}\nx = {:?}", if a.modes_held { "held" } else { "alone" }, a.table, a.rms, a.x);
        }
        s
    }

    /// Provenance text of a value this calibration set.
    pub fn source(&self, what: &str) -> String {
        format!("calibrated by `{}` (seed {}, {} local starts and a global one): joint fit of Tables 4-2..4-5, 5-1..5-6 within physical bounds, data/calibration.toml; {what}", self.command, self.seed, self.starts)
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::DataFile;

    /// An unknown the frequency identification also fits keeps identify-ride's bounds (the
    /// bounds are physical limits of the part, whichever fit searches them).
    #[test]
    fn bounds_shared_with_the_identification_are_the_same() {
        let mut shared = 0;
        for u in &UNKNOWNS {
            if let Some(i) = crate::identify::UNKNOWNS.iter().find(|i| i.name == split_machine(u.name).0) {
                assert_eq!((u.lo, u.hi), (i.lo, i.hi), "{}", u.name);
                shared += 1;
            }
        }
        assert_eq!(shared, 20, "unknowns fitted by both");
    }

    /// A machine's own unknown moves that machine's parameters only; a shared one both.
    #[test]
    fn a_machine_s_own_unknown_moves_only_that_machine() {
        assert_eq!(split_machine("body_x6"), ("body_x", Some(Machine::SixCyl)));
        assert_eq!(split_machine("track_n2"), ("track_n2", None));
        let x = Calibration::committed().unwrap().x;
        let moved = |name: &str, v: f64| {
            let mut y = x.clone();
            y[UNKNOWNS.iter().position(|u| u.name == name).unwrap()] = v;
            y
        };
        for m in Machine::all() {
            let p = DataFile::identified(m).unwrap().ride_params().unwrap();
            let at = |y: &[f64]| apply(m, &p, 53.0, y).0;
            let own = at(&moved("kx_e4", 1.0));
            assert_eq!(own.k_ef_x == p.k_ef_z, m == Machine::FourCyl, "{}", m.key());
            assert_eq!(own.k_ef_x != at(&x).k_ef_x, m == Machine::FourCyl, "{}", m.key());
            assert_eq!(at(&moved("kx_c", 1.0)).k_cf_x, p.k_cf_z, "{}: kx_c is shared", m.key());
            assert_eq!(sensor_layout(&moved("body_z6", 0.5), m).body.1 == 0.5, m == Machine::SixCyl);
        }
    }
}
