//! Vehicle parameters: one struct, its TOML data files with provenance, and validation.
//!
//! Every parameter is declared once in the `ride_params!` table below (name, unit, allowed range,
//! description); the struct, name lookup, TOML reading/writing and range checks derive from it.
//! Numbers live only in `data/<machine>.toml`; each value carries its source (Table 4-1, the
//! thesis text, an assumption with its reason, or "identified by identify-ride").

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::fmt::Write as _;

/// The two test machines of the thesis (Table 4-1).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Machine {
    /// 4-cylinder 10-ton compactor.
    FourCyl,
    /// 6-cylinder 10-ton compactor.
    SixCyl,
}

impl Machine {
    /// From the FMU's integer switch (4 or 6).
    pub fn from_cylinders(n: i32) -> Result<Self, String> {
        match n {
            4 => Ok(Machine::FourCyl),
            6 => Ok(Machine::SixCyl),
            _ => Err(format!("machine = {n} is not a known machine (allowed: 4 or 6, the 4- and 6-cylinder compactors of Table 4-1)")),
        }
    }
    pub fn cylinders(self) -> i32 {
        match self {
            Machine::FourCyl => 4,
            Machine::SixCyl => 6,
        }
    }
    /// Key used in the data file names and in reference/thesis-tables.toml.
    pub fn key(self) -> &'static str {
        match self {
            Machine::FourCyl => "4cyl",
            Machine::SixCyl => "6cyl",
        }
    }
    /// The embedded data file (the committed `data/<key>.toml`).
    pub fn data_text(self) -> &'static str {
        match self {
            Machine::FourCyl => include_str!("../data/4cyl.toml"),
            Machine::SixCyl => include_str!("../data/6cyl.toml"),
        }
    }
    pub fn all() -> [Machine; 2] {
        [Machine::FourCyl, Machine::SixCyl]
    }
}

/// One entry of a data file: the value and where it comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Entry {
    pub value: f64,
    #[serde(default)]
    pub unit: String,
    pub source: String,
}

/// A data file: `[ride]` (this FMU's parameters) and `[seat]` (the seat's linear model used by the
/// analysis library and the seat FMU's cushion; not parameters of this FMU).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DataFile {
    pub machine: String,
    pub ride: BTreeMap<String, Entry>,
    pub seat: BTreeMap<String, Entry>,
}

macro_rules! ride_params {
    ($( $name:ident : $unit:literal, $min:expr, $max:expr, $desc:literal; )*) => {
        /// Physical parameters of the chassis ride model (SI units). Symbols as in the thesis:
        /// `k_ef_z` is k_ef^z, `l_cf` is l_cf, etc. Lengths are measured from the body c.g. (l_*)
        /// or from the sub-body c.g. (l_ef, l_er, l_cf, l_cr, l_s), forward positive for l_d, l_c, l_s,
        /// l_ef, l_cf and rearward positive for l_t, l_e, l_er, l_cr (Figure 2-4); heights h_* as in Figure 2-6.
        #[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
        pub struct RideParams {
            $( #[doc = $desc] pub $name: f64, )*
        }

        /// (name, unit, min, max, description) of every ride parameter, in declaration order.
        pub const PARAMS: &[(&str, &str, f64, f64, &str)] = &[ $( (stringify!($name), $unit, $min, $max, $desc), )* ];

        impl RideParams {
            /// Value by parameter name.
            pub fn get(&self, name: &str) -> Option<f64> {
                match name { $( stringify!($name) => Some(self.$name), )* _ => None }
            }
            /// Sets a value by name; false if the name is unknown.
            pub fn set(&mut self, name: &str, v: f64) -> bool {
                match name { $( stringify!($name) => { self.$name = v; true } )* _ => false }
            }
            /// Builds the struct from a data file's `[ride]` table; every parameter must be present.
            pub fn from_entries(t: &BTreeMap<String, Entry>) -> Result<Self, String> {
                for k in t.keys() {
                    if !PARAMS.iter().any(|p| p.0 == k) {
                        return Err(format!("unknown ride parameter `{k}` in data file"));
                    }
                }
                let get = |n: &str| t.get(n).map(|e| e.value).ok_or_else(|| format!("ride parameter `{n}` missing from data file"));
                Ok(RideParams { $( $name: get(stringify!($name))?, )* })
            }
            /// Fields as a generated accessor table for the FMU variable list.
            pub const ACCESSORS: &[(&str, fn(&RideParams) -> f64, fn(&mut RideParams, f64))] = &[
                $( (stringify!($name), |p| p.$name, |p, v| p.$name = v), )*
            ];
        }
    };
}

ride_params! {
    m_b: "kg", 1.0, 1e6, "vehicle body mass m_b (front + rear frame, rear axle bolted)";
    m_e: "kg", 1.0, 1e5, "engine group mass m_e";
    m_c: "kg", 1.0, 1e5, "operator station (cab / platform) mass m_c";
    m_w: "kg", 0.0, 1e5, "rear wheels (unsprung) mass m_w, 12-DOF only";
    i_b: "kg.m2", 1.0, 1e7, "body pitch inertia I_b about its c.g.";
    i_e: "kg.m2", 0.1, 1e6, "engine group pitch inertia I_e";
    i_c: "kg.m2", 0.1, 1e6, "operator station pitch inertia I_c";
    k_d_z: "N/m", 1.0, 1e10, "drum mounts vertical stiffness k_d^z";
    c_d_z: "N.s/m", 0.0, 1e8, "drum mounts vertical damping c_d^z";
    k_d_x: "N/m", 1.0, 1e10, "drum mounts longitudinal stiffness k_d^x (12-DOF)";
    c_d_x: "N.s/m", 0.0, 1e8, "drum mounts longitudinal damping c_d^x (12-DOF)";
    k_t_z: "N/m", 1.0, 1e10, "rear tires vertical stiffness k_t^z";
    c_t_z: "N.s/m", 0.0, 1e8, "rear tires vertical damping c_t^z";
    k_t_x: "N/m", 1.0, 1e10, "rear tires longitudinal stiffness k_t^x (12-DOF)";
    c_t_x: "N.s/m", 0.0, 1e8, "rear tires longitudinal damping c_t^x (12-DOF)";
    axle_suspension: "1", 0.0, 1.0, "1: rear axle suspension k_a^z, c_a^z with wheel DOF z_w (12-DOF); 0: axle bolted (k_a = infinite, a constraint)";
    k_a_z: "N/m", 1.0, 1e10, "axle suspension stiffness k_a^z (used when axle_suspension = 1)";
    c_a_z: "N.s/m", 0.0, 1e8, "axle suspension damping c_a^z (used when axle_suspension = 1)";
    k_ef_z: "N/m", 1.0, 1e10, "front engine mount vertical stiffness k_ef^z";
    c_ef_z: "N.s/m", 0.0, 1e8, "front engine mount vertical damping c_ef^z";
    k_er_z: "N/m", 1.0, 1e10, "rear engine mount vertical stiffness k_er^z";
    c_er_z: "N.s/m", 0.0, 1e8, "rear engine mount vertical damping c_er^z";
    k_ef_x: "N/m", 1.0, 1e10, "front engine mount longitudinal stiffness k_ef^x (12-DOF)";
    c_ef_x: "N.s/m", 0.0, 1e8, "front engine mount longitudinal damping c_ef^x (12-DOF)";
    k_er_x: "N/m", 1.0, 1e10, "rear engine mount longitudinal stiffness k_er^x (12-DOF)";
    c_er_x: "N.s/m", 0.0, 1e8, "rear engine mount longitudinal damping c_er^x (12-DOF)";
    k_cf_z: "N/m", 1.0, 1e10, "front cab mount vertical stiffness k_cf^z";
    c_cf_z: "N.s/m", 0.0, 1e8, "front cab mount vertical damping c_cf^z";
    k_cr_z: "N/m", 1.0, 1e10, "rear cab mount vertical stiffness k_cr^z";
    c_cr_z: "N.s/m", 0.0, 1e8, "rear cab mount vertical damping c_cr^z";
    k_cf_x: "N/m", 1.0, 1e10, "front cab mount longitudinal stiffness k_cf^x (12-DOF)";
    c_cf_x: "N.s/m", 0.0, 1e8, "front cab mount longitudinal damping c_cf^x (12-DOF)";
    k_cr_x: "N/m", 1.0, 1e10, "rear cab mount longitudinal stiffness k_cr^x (12-DOF)";
    c_cr_x: "N.s/m", 0.0, 1e8, "rear cab mount longitudinal damping c_cr^x (12-DOF)";
    l_d: "m", 0.01, 10.0, "drum centre ahead of the body c.g., l_d";
    l_t: "m", 0.01, 10.0, "rear axle behind the body c.g., l_t";
    l_e: "m", -10.0, 10.0, "engine c.g. behind the body c.g., l_e";
    l_c: "m", -10.0, 10.0, "cab c.g. ahead of the body c.g., l_c";
    l_s: "m", -5.0, 5.0, "seat point ahead of the cab c.g., l_s";
    l_ef: "m", -5.0, 5.0, "front engine mount ahead of the engine c.g., l_ef";
    l_er: "m", -5.0, 5.0, "rear engine mount behind the engine c.g., l_er";
    l_cf: "m", -5.0, 5.0, "front cab mount ahead of the cab c.g., l_cf";
    l_cr: "m", -5.0, 5.0, "rear cab mount behind the cab c.g., l_cr";
    h_d: "m", -5.0, 5.0, "drum centre below the body c.g., h_d";
    h_t: "m", -5.0, 5.0, "tire-ground contact below the body c.g., h_t";
    h_e: "m", -5.0, 5.0, "engine c.g. above the body c.g., h_e";
    h_c: "m", -5.0, 5.0, "cab c.g. above the body c.g., h_c";
    h_em: "m", -5.0, 5.0, "engine c.g. above its mounts, h_em";
    h_cm: "m", -5.0, 5.0, "cab c.g. above its mounts (and the floor), h_cm";
}

/// The seat's linear data kept with the vehicle (Table 4-1 and the identified cushion).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SeatData {
    pub m_s: f64,
    pub m_h: f64,
    pub k_h: f64,
    pub c_h: f64,
    /// Suspension-seat stiffness; `0` in the data file means "not present" (k_s = infinite, Table 4-1).
    pub k_s: f64,
    pub c_s: f64,
}

impl SeatData {
    pub fn from_entries(t: &BTreeMap<String, Entry>) -> Result<Self, String> {
        let get = |n: &str| t.get(n).map(|e| e.value).ok_or_else(|| format!("seat parameter `{n}` missing from data file"));
        Ok(SeatData { m_s: get("m_s")?, m_h: get("m_h")?, k_h: get("k_h")?, c_h: get("c_h")?, k_s: get("k_s")?, c_s: get("c_s")? })
    }
}

impl DataFile {
    pub fn parse(text: &str) -> Result<Self, String> {
        toml::from_str(text).map_err(|e| format!("ride data file: {e}"))
    }
    /// The adopted data of a machine: the identification with the committed calibration applied.
    pub fn load(machine: Machine) -> Result<Self, String> {
        let mut d = Self::identified(machine)?;
        d.calibrate(machine, &crate::calibration::Calibration::committed()?)?;
        Ok(d)
    }
    /// The committed `data/<machine>.toml` alone (Table 4-1 and the frequency identification):
    /// the base of `identify-ride` and of the joint calibration.
    pub fn identified(machine: Machine) -> Result<Self, String> {
        Self::parse(machine.data_text())
    }
    /// Applies a calibration (on the identified data of `machine`); every value it changes names
    /// it as source.
    pub fn calibrate(&mut self, machine: Machine, cal: &crate::calibration::Calibration) -> Result<(), String> {
        let (p, s) = (self.ride_params()?, self.seat_data()?);
        let (q, k_h, c_h) = crate::calibration::apply(machine, &p, s.m_h, &cal.x);
        let set = |t: &mut BTreeMap<String, Entry>, name: &str, old: f64, new: f64| {
            if let Some(e) = t.get_mut(name).filter(|_| old != new) {
                e.source = cal.source(&format!("the frequency identification gave {old:.6}"));
                e.value = new;
            }
        };
        for (name, ..) in PARAMS {
            set(&mut self.ride, name, p.get(name).unwrap_or(f64::NAN), q.get(name).unwrap_or(f64::NAN));
        }
        set(&mut self.seat, "k_h", s.k_h, k_h);
        set(&mut self.seat, "c_h", s.c_h, c_h);
        Ok(())
    }
    pub fn ride_params(&self) -> Result<RideParams, String> {
        RideParams::from_entries(&self.ride)
    }
    pub fn seat_data(&self) -> Result<SeatData, String> {
        SeatData::from_entries(&self.seat)
    }
    /// Writes the file back in a stable, commented layout (parameter declaration order).
    pub fn to_toml(&self, header: &str) -> String {
        let mut s = String::new();
        for line in header.lines() {
            let _ = writeln!(s, "# {line}");
        }
        let _ = writeln!(s, "machine = \"{}\"\n\n[ride]", self.machine);
        let fmt = |s: &mut String, name: &str, e: &Entry| {
            let _ = writeln!(s, "{name} = {{ value = {:?}, unit = \"{}\", source = \"{}\" }}", e.value, e.unit, e.source.replace('"', "'"));
        };
        for (name, ..) in PARAMS {
            if let Some(e) = self.ride.get(*name) {
                fmt(&mut s, name, e);
            }
        }
        let _ = writeln!(s, "\n[seat]");
        for (name, e) in &self.seat {
            fmt(&mut s, name, e);
        }
        s
    }
}

impl RideParams {
    /// The adopted data set of a machine (identified, then calibrated).
    pub fn for_machine(machine: Machine) -> Result<Self, String> {
        DataFile::load(machine)?.ride_params()
    }

    /// Range check of every parameter; the message names the parameter, its value and the range.
    pub fn validate(&self) -> Result<(), String> {
        let mut errs = Vec::new();
        for (name, unit, lo, hi, desc) in PARAMS {
            let v = self.get(name).unwrap_or(f64::NAN);
            if !v.is_finite() || v < *lo || v > *hi {
                errs.push(format!("{name} = {v} {unit} is outside the allowed range [{lo}, {hi}] ({desc})"));
            }
        }
        if self.axle_suspension != 0.0 && self.axle_suspension != 1.0 {
            errs.push(format!("axle_suspension = {} must be 0 (bolted axle) or 1 (suspended axle)", self.axle_suspension));
        }
        if errs.is_empty() { Ok(()) } else { Err(errs.join("; ")) }
    }

    pub fn axle_suspended(&self) -> bool {
        self.axle_suspension == 1.0
    }
}
