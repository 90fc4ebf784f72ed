//! Identification of the parameters the thesis omits (mount positions, heights, longitudinal
//! stiffness, cushion stiffness) from the natural frequencies of its Tables 4-2/4-3, within
//! physical bounds; damping the frequencies cannot determine follows stated assumptions.
//!
//! One parameter set per machine serves both the 7- and the 12-DOF model (they describe the same
//! vehicle), so the fit minimises the summed squared log-deviation over both models' modes.
//! Used by the `identify-ride` binary; the tests check the committed result, not re-run the fit.

use crate::analysis::{SeatLinear, Vehicle};
use crate::assembly::{Coord, Variant};
use crate::modal::{self, Mode};
use crate::params::{DataFile, Entry, Machine, RideParams, SeatData};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::f64::consts::PI;
use std::fmt::Write as _;

/// Mode labels of Tables 4-2/4-3 (z_w and z_s are "bolted"/infinite there).
pub const LABELS: [Coord; 10] = [Coord::Xb, Coord::Zb, Coord::Pb, Coord::Xe, Coord::Ze, Coord::Pe, Coord::Xc, Coord::Zc, Coord::Pc, Coord::Zh];

/// Natural-rubber mount damping ratio (loss factor eta ~ 0.1, zeta = eta / 2), applied to the
/// uncoupled mount mode of each group; the thesis gives no mount damping (notes.missing).
pub const ZETA_RUBBER: f64 = 0.05;
/// Seat cushion with occupant: damping ratio of the uncoupled cushion mode. Assumption (the thesis
/// gives no c_h), the value fmu-seat uses: within the 0.2-0.35 typical of polyurethane cushions
/// (Rakheja, Afework & Sankar 1994, cited in Section 5.2.3).
pub const ZETA_CUSHION: f64 = 0.25;
/// Axle suspension damping ratio by Eq 5.6 (Table 5-5 study value).
pub const ZETA_AXLE: f64 = 0.2;

#[derive(Debug, Clone, Deserialize)]
struct MachineTargets {
    model_7dof: Vec<f64>,
    model_12dof: Vec<f64>,
}

/// Targets of one machine, Hz, per label (NaN = no such mode).
#[derive(Debug, Clone)]
pub struct Targets {
    pub dof7: Vec<f64>,
    pub dof12: Vec<f64>,
    pub two_dof: Vec<f64>,
}

impl Targets {
    pub fn load(machine: Machine) -> Result<Self, String> {
        #[derive(Deserialize)]
        struct File {
            modes: Vec<String>,
            #[serde(rename = "4cyl")]
            four: MachineTargets,
            #[serde(rename = "6cyl")]
            six: MachineTargets,
            two_dof: Vec<f64>,
        }
        let f: File = toml::from_str(include_str!("../data/targets.toml")).map_err(|e| format!("targets.toml: {e}"))?;
        let names: Vec<&str> = LABELS.iter().map(|c| c.name()).collect();
        if f.modes != names {
            return Err(format!("targets.toml modes {:?} differ from the labels {:?}", f.modes, names));
        }
        let t = match machine {
            Machine::FourCyl => f.four,
            Machine::SixCyl => f.six,
        };
        Ok(Targets { dof7: t.model_7dof, dof12: t.model_12dof, two_dof: f.two_dof })
    }
    pub fn for_variant(&self, v: Variant) -> &[f64] {
        match v {
            Variant::Dof7 => &self.dof7,
            _ => &self.dof12,
        }
    }
}

/// Weight of the frequency proximity in the mode labelling (see [`modal::assign_near`]).
pub const LABEL_FREQ_WEIGHT: f64 = 0.5;

/// One row of the modal comparison.
#[derive(Debug, Clone)]
pub struct Row {
    pub label: Coord,
    pub target: f64,
    pub mode: Mode,
    /// (ours - thesis) / thesis, or NaN without a target.
    pub deviation: f64,
    /// Energy share of the label's coordinate in the assigned mode.
    pub share: f64,
}

/// Modes of a vehicle labelled as in Tables 4-2/4-3; the rest (e.g. z_w, z_s when present)
/// are returned unlabelled.
pub fn labelled_modes(veh: &Vehicle, targets: &[f64]) -> Result<(Vec<Row>, Vec<Mode>), String> {
    let modes = veh.modes()?;
    let pick = modal::assign_near(&veh.model, &modes, &LABELS, targets, LABEL_FREQ_WEIGHT);
    let mut rows = Vec::new();
    let mut used = vec![false; modes.len()];
    for (li, j) in pick.iter().enumerate() {
        if let Some(j) = *j {
            used[j] = true;
            let m = modes[j].clone();
            let ci = veh.model.index(LABELS[li]).expect("assigned label is present");
            let t = targets[li];
            rows.push(Row { label: LABELS[li], target: t, deviation: (m.f_n - t) / t, share: m.energy[ci], mode: m });
        }
    }
    let rest = modes.iter().zip(used).filter(|(_, u)| !u).map(|(m, _)| m.clone()).collect();
    Ok((rows, rest))
}

/// A fitted unknown with its physical bounds and the reason for them.
pub struct Unknown {
    pub name: &'static str,
    pub lo: f64,
    pub hi: f64,
    pub why: &'static str,
}

/// The unknowns, in the order of the parameter vector.
pub const UNKNOWNS: [Unknown; 13] = [
    Unknown { name: "l_ef", lo: 0.1, hi: 1.0, why: "front engine mount ahead of the engine c.g., within the engine group length" },
    Unknown { name: "l_er", lo: 0.1, hi: 1.0, why: "rear engine mount behind the engine c.g." },
    Unknown { name: "l_cf", lo: 0.1, hi: 1.0, why: "front platform mount ahead of the cab c.g., within the platform length" },
    Unknown { name: "l_cr", lo: 0.1, hi: 1.0, why: "rear platform mount behind the cab c.g." },
    Unknown { name: "hm_e", lo: -0.3, hi: 0.5, why: "engine mount plane h_e - h_em above the body c.g. (body c.g. about h_t = 0.9 m above ground: mounts on the rear frame 0.6-1.4 m above ground)" },
    Unknown { name: "h_em", lo: 0.05, hi: 0.6, why: "engine c.g. above its mounts" },
    Unknown { name: "hm_c", lo: 0.0, hi: 0.8, why: "platform mount plane h_c - h_cm above the body c.g. (mounts on top of the rear frame, 0.9-1.7 m above ground)" },
    Unknown { name: "h_cm", lo: 0.05, hi: 1.2, why: "cab c.g. above its mounts / floor (open platform with ROPS)" },
    Unknown { name: "kx_e", lo: 0.2, hi: 5.0, why: "engine mount longitudinal/vertical stiffness ratio k_ej^x / k_ej^z (rubber mounts: shear to compression, inclined mounts up to ~5)" },
    Unknown { name: "kx_c", lo: 0.2, hi: 5.0, why: "cab mount longitudinal/vertical stiffness ratio k_cj^x / k_cj^z" },
    Unknown { name: "kx_d", lo: 0.1, hi: 1.5, why: "drum mount longitudinal/vertical stiffness ratio k_d^x / k_d^z (Section 5.2.3 scales both together; rubber mounts are usually softer in shear)" },
    Unknown { name: "kx_t", lo: 0.1, hi: 3.0, why: "tire longitudinal/vertical stiffness ratio k_t^x / k_t^z" },
    Unknown { name: "f_h", lo: 3.0, hi: 7.0, why: "uncoupled cushion frequency sqrt(k_h/m_h)/2pi, Hz: Section 5.2.3, unsuspended cushion seats range from 3 to 7 Hz" },
];

/// Applies an unknown vector and the damping assumptions to the printed parameters.
pub fn apply(base: &RideParams, seat: &SeatData, x: &[f64]) -> (RideParams, SeatData) {
    let mut p = base.clone();
    let mut s = seat.clone();
    for (u, &v) in UNKNOWNS.iter().zip(x) {
        match u.name {
            // Mount-plane heights: h_e = (h_e - h_em) + h_em, set after h_em below.
            "hm_e" | "hm_c" => {}
            "kx_e" => {
                p.k_ef_x = v * p.k_ef_z;
                p.k_er_x = v * p.k_er_z;
            }
            "kx_c" => {
                p.k_cf_x = v * p.k_cf_z;
                p.k_cr_x = v * p.k_cr_z;
            }
            "kx_t" => p.k_t_x = v * p.k_t_z,
            "kx_d" => p.k_d_x = v * p.k_d_z,
            "f_h" => s.k_h = s.m_h * (2.0 * PI * v).powi(2),
            name => {
                assert!(p.set(name, v), "unknown {name} is a ride parameter");
            }
        }
    }
    let get = |n: &str| UNKNOWNS.iter().position(|u| u.name == n).map(|i| x[i]);
    if let Some(hm) = get("hm_e") {
        p.h_e = hm + p.h_em;
    }
    if let Some(hm) = get("hm_c") {
        p.h_c = hm + p.h_cm;
    }
    derive_damping(&mut p, &mut s);
    (p, s)
}

/// Damping the natural frequencies cannot determine, from the stated assumptions.
pub fn derive_damping(p: &mut RideParams, s: &mut SeatData) {
    // Stiffness-proportional within each mount group: c_j = 2 zeta k_j / w_u, w_u the group's
    // uncoupled translational frequency.
    let group = |k1: f64, k2: f64, m: f64| 2.0 * ZETA_RUBBER / ((k1 + k2) / m).sqrt();
    let te = group(p.k_ef_z, p.k_er_z, p.m_e);
    p.c_ef_z = te * p.k_ef_z;
    p.c_er_z = te * p.k_er_z;
    let tex = group(p.k_ef_x, p.k_er_x, p.m_e);
    p.c_ef_x = tex * p.k_ef_x;
    p.c_er_x = tex * p.k_er_x;
    let mc = p.m_c + s.m_s + s.m_h;
    let tc = group(p.k_cf_z, p.k_cr_z, mc);
    p.c_cf_z = tc * p.k_cf_z;
    p.c_cr_z = tc * p.k_cr_z;
    let tcx = group(p.k_cf_x, p.k_cr_x, p.m_c);
    p.c_cf_x = tcx * p.k_cf_x;
    p.c_cr_x = tcx * p.k_cr_x;
    // Tire and drum mounts longitudinally: the same c/k as vertically (Table 4-1 gives only z).
    p.c_t_x = p.c_t_z * p.k_t_x / p.k_t_z;
    p.c_d_x = p.c_d_z * p.k_d_x / p.k_d_z;
    // Cushion: zeta_h of the occupant on the cushion.
    s.c_h = 2.0 * ZETA_CUSHION * (s.k_h * s.m_h).sqrt();
    // Axle suspension (only used when switched on): Eq 5.6 with m_2 - m_w the static rear-axle
    // load less the wheels, from the lever rule on the whole vehicle.
    let m_tot = p.m_b + p.m_e + p.m_c + s.m_s + s.m_h;
    let x_cg = (p.m_e * -p.l_e + (p.m_c + s.m_s + s.m_h) * p.l_c) / m_tot;
    let rear_sprung = m_tot * (p.l_d - x_cg) / (p.l_d + p.l_t);
    p.c_a_z = 2.0 * ZETA_AXLE * (rear_sprung * p.k_a_z).sqrt();
}

/// Deviations below this (|ln(f / f_thesis)|, i.e. about 1%) cost nothing: the fit spends its
/// freedom on the modes outside the 3% target.
pub const DEAD_ZONE: f64 = 0.01;
/// Weight of the occupant mode z_h, which no parameter set can place (chain bound, MODAL.md): a
/// full weight would let its unavoidable ~20% deviation pull the placeable modes off target.
pub const WEIGHT_ZH: f64 = 0.1;

/// Summed squared log-deviation (beyond the dead zone) over the 7- and 12-DOF modes with targets.
pub fn objective(base: &RideParams, seat: &SeatData, targets: &Targets, x: &[f64]) -> f64 {
    objective_on(base, seat, targets, x, &LABELS)
}

/// The objective restricted to the modes labelled `only`.
pub fn objective_on(base: &RideParams, seat: &SeatData, targets: &Targets, x: &[f64], only: &[Coord]) -> f64 {
    let (p, s) = apply(base, seat, x);
    objective_of(&p, &s, targets, only)
}

/// The objective of a complete parameter set, with the modes labelled as in the report.
pub fn objective_of(p: &RideParams, s: &SeatData, targets: &Targets, only: &[Coord]) -> f64 {
    let sl = SeatLinear::from_data(s);
    let mut j = 0.0;
    for v in [Variant::Dof7, Variant::Dof12] {
        let Ok(veh) = Vehicle::assemble(p, v, Some(&sl)) else { return f64::INFINITY };
        let Ok((rows, _)) = labelled_modes(&veh, targets.for_variant(v)) else { return f64::INFINITY };
        for r in rows {
            if r.target.is_finite() && only.contains(&r.label) {
                let w = if r.label == Coord::Zh { WEIGHT_ZH } else { 1.0 };
                j += w * ((r.mode.f_n / r.target).ln().abs() - DEAD_ZONE).max(0.0).powi(2);
            }
        }
    }
    j
}

/// Bounded Nelder-Mead on x = lo + (hi - lo) (1 - cos u) / 2 (smooth, bounded, unconstrained u).
fn nelder_mead(f: &dyn Fn(&[f64]) -> f64, u0: &[f64], step: f64, iters: usize) -> (Vec<f64>, f64) {
    let n = u0.len();
    let mut simplex: Vec<Vec<f64>> = vec![u0.to_vec()];
    for i in 0..n {
        let mut v = u0.to_vec();
        v[i] += step;
        simplex.push(v);
    }
    let mut vals: Vec<f64> = simplex.iter().map(|v| f(v)).collect();
    for _ in 0..iters {
        let mut idx: Vec<usize> = (0..=n).collect();
        idx.sort_by(|a, b| vals[*a].partial_cmp(&vals[*b]).unwrap_or(std::cmp::Ordering::Equal));
        simplex = idx.iter().map(|&i| simplex[i].clone()).collect();
        vals = idx.iter().map(|&i| vals[i]).collect();
        if (vals[n] - vals[0]).abs() < 1e-14 {
            break;
        }
        let centroid: Vec<f64> = (0..n).map(|k| simplex[..n].iter().map(|v| v[k]).sum::<f64>() / n as f64).collect();
        let along = |t: f64| -> Vec<f64> { (0..n).map(|k| centroid[k] + t * (simplex[n][k] - centroid[k])).collect() };
        let xr = along(-1.0);
        let fr = f(&xr);
        if fr < vals[0] {
            let xe = along(-2.0);
            let fe = f(&xe);
            if fe < fr {
                simplex[n] = xe;
                vals[n] = fe;
            } else {
                simplex[n] = xr;
                vals[n] = fr;
            }
        } else if fr < vals[n - 1] {
            simplex[n] = xr;
            vals[n] = fr;
        } else {
            let xc = if fr < vals[n] { along(-0.5) } else { along(0.5) };
            let fc = f(&xc);
            if fc < vals[n].min(fr) {
                simplex[n] = xc;
                vals[n] = fc;
            } else {
                for i in 1..=n {
                    simplex[i] = (0..n).map(|k| simplex[0][k] + 0.5 * (simplex[i][k] - simplex[0][k])).collect();
                    vals[i] = f(&simplex[i]);
                }
            }
        }
    }
    let best = (0..=n).min_by(|a, b| vals[*a].partial_cmp(&vals[*b]).unwrap_or(std::cmp::Ordering::Equal)).unwrap_or(0);
    (simplex[best].clone(), vals[best])
}

fn to_x(u: &[f64]) -> Vec<f64> {
    UNKNOWNS.iter().zip(u).map(|(k, &u)| k.lo + (k.hi - k.lo) * (1.0 - u.cos()) / 2.0).collect()
}

/// Multi-start fit (seeded, reproducible). Returns the best unknown vector and its objective.
pub fn fit(data: &DataFile, machine: Machine, starts: usize, seed: u64) -> Result<(Vec<f64>, f64), String> {
    fit_on(data, machine, starts, seed, &LABELS)
}

/// The fit restricted to the modes labelled `only` (the best any parameter set can do for them).
pub fn fit_on(data: &DataFile, machine: Machine, starts: usize, seed: u64, only: &[Coord]) -> Result<(Vec<f64>, f64), String> {
    let base = data.ride_params()?;
    let seat = data.seat_data()?;
    let targets = Targets::load(machine)?;
    let f = |u: &[f64]| objective_on(&base, &seat, &targets, &to_x(u), only);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut best = (Vec::new(), f64::INFINITY);
    for _ in 0..starts {
        let u0: Vec<f64> = (0..UNKNOWNS.len()).map(|_| rng.random_range(0.2..(PI - 0.2))).collect();
        let (mut u, mut v) = nelder_mead(&f, &u0, 0.4, 3000);
        // Restart from the result to escape a collapsed simplex.
        for _ in 0..2 {
            let r = nelder_mead(&f, &u, 0.1, 2000);
            u = r.0;
            v = r.1;
        }
        if v < best.1 {
            best = (to_x(&u), v);
        }
    }
    Ok(best)
}

/// Groups of modes that share their parameters (a sub-body on its mounts, with the occupant on
/// the cab): the best fit of one group alone bounds what the joint fit can reach for it.
pub const GROUPS: [(&str, &[Coord]); 3] = [
    ("body (x_b, z_b, phi_b)", &[Coord::Xb, Coord::Zb, Coord::Pb]),
    ("engine (x_e, z_e, phi_e)", &[Coord::Xe, Coord::Ze, Coord::Pe]),
    ("cab and occupant (x_c, z_c, phi_c, z_h)", &[Coord::Xc, Coord::Zc, Coord::Pc, Coord::Zh]),
];

/// Best deviations of each group fitted alone: (group, [(variant, label, target, f_n)]).
pub type GroupBest = Vec<(&'static str, f64, Vec<(Variant, Coord, f64, f64)>)>;

pub fn group_bounds(data: &DataFile, machine: Machine, starts: usize, seed: u64) -> Result<GroupBest, String> {
    let base = data.ride_params()?;
    let seat = data.seat_data()?;
    let targets = Targets::load(machine)?;
    let mut out = Vec::new();
    for (name, labels) in GROUPS {
        let (x, obj) = fit_on(data, machine, starts, seed, labels)?;
        let (p, s) = apply(&base, &seat, &x);
        let mut rows = Vec::new();
        for v in [Variant::Dof7, Variant::Dof12] {
            let veh = Vehicle::assemble(&p, v, Some(&SeatLinear::from_data(&s)))?;
            let (rs, _) = labelled_modes(&veh, targets.for_variant(v))?;
            for r in rs {
                if labels.contains(&r.label) && r.target.is_finite() {
                    rows.push((v, r.label, r.target, r.mode.f_n));
                }
            }
        }
        out.push((name, obj, rows));
    }
    Ok(out)
}

/// Writes the identified values into a data file, with provenance.
pub fn update_data(data: &mut DataFile, x: &[f64], cmd: &str) -> Result<(), String> {
    let base = data.ride_params()?;
    let seat = data.seat_data()?;
    let (p, s) = apply(&base, &seat, x);
    let idf = format!("identified by {cmd}: fit of Tables 4-2/4-3 natural frequencies");
    let set = |t: &mut BTreeMap<String, Entry>, name: &str, v: f64, src: String| {
        let e = t.get_mut(name).ok_or_else(|| format!("{name} missing from data file"))?;
        e.value = v;
        e.source = src;
        Ok::<(), String>(())
    };
    for (u, &v) in UNKNOWNS.iter().zip(x) {
        let b = format!("{idf}, bounds [{}, {}]: {}", u.lo, u.hi, u.why);
        match u.name {
            "kx_e" => {
                set(&mut data.ride, "k_ef_x", p.k_ef_x, format!("{b}; ratio {v:.4}"))?;
                set(&mut data.ride, "k_er_x", p.k_er_x, format!("{b}; ratio {v:.4}"))?;
            }
            "kx_c" => {
                set(&mut data.ride, "k_cf_x", p.k_cf_x, format!("{b}; ratio {v:.4}"))?;
                set(&mut data.ride, "k_cr_x", p.k_cr_x, format!("{b}; ratio {v:.4}"))?;
            }
            "kx_t" => set(&mut data.ride, "k_t_x", p.k_t_x, format!("{b}; ratio {v:.4}"))?,
            "kx_d" => set(&mut data.ride, "k_d_x", p.k_d_x, format!("{b}; ratio {v:.4}"))?,
            "hm_e" => set(&mut data.ride, "h_e", p.h_e, format!("{b}; h_e = h_em + {v:.4}"))?,
            "hm_c" => set(&mut data.ride, "h_c", p.h_c, format!("{b}; h_c = h_cm + {v:.4}"))?,
            "f_h" => set(&mut data.seat, "k_h", s.k_h, format!("{b}; f_h = {v:.4} Hz. Replaces Table 4-1's 22 kN/m, which contradicts the z_h = 6.1 Hz of Tables 4-2/4-3 (see MODAL.md)"))?,
            name => set(&mut data.ride, name, v, b)?,
        }
    }
    let rubber = format!("assumption: natural-rubber mount zeta = {ZETA_RUBBER} (loss factor ~0.1) on the group's uncoupled mode, c_j = 2 zeta k_j / w_u; computed by {cmd}");
    for n in ["c_ef_z", "c_er_z", "c_ef_x", "c_er_x", "c_cf_z", "c_cr_z", "c_cf_x", "c_cr_x"] {
        set(&mut data.ride, n, p.get(n).unwrap_or(f64::NAN), rubber.clone())?;
    }
    set(&mut data.ride, "c_t_x", p.c_t_x, format!("assumption: c_t^x / k_t^x = c_t^z / k_t^z (Table 4-1); computed by {cmd}"))?;
    set(&mut data.ride, "c_d_x", p.c_d_x, format!("thesis text 5.2.3: drum-mount stiffness and damping scaled together, c_d^x / k_d^x = c_d^z / k_d^z; computed by {cmd}"))?;
    set(&mut data.ride, "c_a_z", p.c_a_z, format!("Eq 5.6 with zeta_a = {ZETA_AXLE} (Table 5-5), m_2 - m_w the static rear-axle sprung load; used only when axle_suspension = 1; computed by {cmd}"))?;
    set(&mut data.seat, "c_h", s.c_h, format!("assumption: cushion zeta_h = {ZETA_CUSHION} (thesis gives no c_h; 0.2-0.35 typical of polyurethane cushions, Rakheja, Afework & Sankar 1994; as fmu-seat); computed by {cmd}"))?;
    Ok(())
}

/// Lower bound of the frequency ratio of the two modes of an occupant m_h on a cushion on a
/// platform of mass m_p on mounts (a two-mass chain on rigid ground), for any positive
/// stiffnesses: w2/w1 >= sqrt((1 + s) / (1 - s)), s = sqrt(mu / (1 + mu)), mu = m_h / m_p.
pub fn chain_min_ratio(m_h: f64, m_p: f64) -> f64 {
    let mu = m_h / m_p;
    let s = (mu / (1.0 + mu)).sqrt();
    ((1.0 + s) / (1.0 - s)).sqrt()
}

/// Tables 4-4/4-5 and the test track of Section 4.2.2, as transcribed in data/targets.toml.
#[derive(Debug, Clone, Deserialize)]
pub struct Transit {
    pub sensors: Vec<String>,
    pub measured: Vec<f64>,
    pub model_7dof: Vec<f64>,
    pub model_12dof: Vec<f64>,
    pub n1: f64,
    pub n2: f64,
    pub s0: f64,
    pub speed: f64,
}

impl Transit {
    pub fn load(machine: Machine) -> Result<Self, String> {
        #[derive(Deserialize)]
        struct M {
            measured: Vec<f64>,
            model_7dof: Vec<f64>,
            model_12dof: Vec<f64>,
        }
        #[derive(Deserialize)]
        struct R {
            sensors: Vec<String>,
            #[serde(rename = "4cyl")]
            four: M,
            #[serde(rename = "6cyl")]
            six: M,
        }
        #[derive(Deserialize)]
        #[allow(non_snake_case)]
        struct T {
            N1: f64,
            N2: f64,
            S_g_omega_0: f64,
            speed_kmh: f64,
        }
        #[derive(Deserialize)]
        struct F {
            rms_transit: R,
            track: T,
        }
        let f: F = toml::from_str(include_str!("../data/targets.toml")).map_err(|e| format!("targets.toml: {e}"))?;
        let m = if machine == Machine::FourCyl { f.rms_transit.four } else { f.rms_transit.six };
        Ok(Transit { sensors: f.rms_transit.sensors, measured: m.measured, model_7dof: m.model_7dof, model_12dof: m.model_12dof, n1: f.track.N1, n2: f.track.N2, s0: f.track.S_g_omega_0, speed: f.track.speed_kmh / 3.6 })
    }
}

/// Our sensor for a thesis sensor symbol of Tables 4-4/4-5 (x_h, the fore-aft seat pad, is not modelled).
pub fn sensor_for(symbol: &str) -> Option<&'static str> {
    Some(match symbol {
        "z_ff" => "ff.z",
        "z_a" => "axle.z",
        "z_b" => "thesis.z_b",
        "z_c" => "thesis.z_c",
        "z_h" => "seat.z",
        "phi_b" => "body.phi",
        "phi_c" => "cab.phi",
        "x_ff" => "ff.x",
        "x_b" => "thesis.x_b",
        "x_c" => "thesis.x_c",
        "x_h" => "thesis.x_h",
        _ => return None,
    })
}

/// Transit rms table (Eq 5.1 over 0.5-20 Hz, Eqs 4.12-4.17) vs Tables 4-4/4-5.
pub fn rms_table(machine: Machine, p: &RideParams, sl: &SeatLinear, k_h_printed: f64) -> Result<String, String> {
    let t = Transit::load(machine)?;
    let psd = crate::analysis::track_psd(t.s0, t.n1, t.n2, t.speed);
    let wb = p.l_d + p.l_t;
    let mut s = String::new();
    // The same with Table 4-1's cushion k_h = 22 kN/m (damping ratio as assumed), for the choice.
    let mut soft = sl.clone();
    soft.k_h = k_h_printed;
    soft.c_h = 2.0 * ZETA_CUSHION * (soft.k_h * soft.m_h).sqrt();
    let _ = writeln!(s, "Transit at {:.0} km/h on the test track of Section 4.2.2 (S_g(Omega_0) = {} m^3/cycle, N1 = {}, N2 = {}), overall rms 0.5-20 Hz (Eq 5.1; m/s^2, rad/s^2) against Tables 4-4/4-5 (reported, not fitted); \"22k\" columns: the same vehicle with Table 4-1's cushion k_h = 22 kN/m:\n\n| sensor | measured | thesis 7-DOF | ours 7-DOF | ours 7-DOF 22k | thesis 12-DOF | ours 12-DOF | ours 12-DOF 22k |\n|---|---|---|---|---|---|---|---|", t.speed * 3.6, t.s0, t.n1, t.n2);
    let vs = [Vehicle::assemble(p, Variant::Dof7, Some(sl))?, Vehicle::assemble(p, Variant::Dof7, Some(&soft))?, Vehicle::assemble(p, Variant::Dof12, Some(sl))?, Vehicle::assemble(p, Variant::Dof12, Some(&soft))?];
    for (i, sym) in t.sensors.iter().enumerate() {
        let ours = |v: &Vehicle| -> Result<String, String> {
            Ok(match sensor_for(sym) {
                Some(name) => format!("{:.2}", v.rms_band(name, 0.5, 20.0, wb, t.speed, &psd, 2000)?),
                None => "not modelled".into(),
            })
        };
        let _ = writeln!(s, "| {sym} | {} | {} | {} | {} | {} | {} | {} |", t.measured[i], t.model_7dof[i], ours(&vs[0])?, ours(&vs[1])?, t.model_12dof[i], ours(&vs[2])?, ours(&vs[3])?);
    }
    let _ = writeln!(s);
    Ok(s)
}

/// The 7- and 12-DOF comparison tables of MODAL.md for one machine (also used by the tests to
/// check that MODAL.md is current).
pub fn mode_tables(p: &RideParams, sl: &SeatLinear, t: &Targets) -> Result<String, String> {
    let mut s = String::new();
    for v in [Variant::Dof7, Variant::Dof12] {
        let veh = Vehicle::assemble(p, v, Some(sl))?;
        let (rows, rest) = labelled_modes(&veh, t.for_variant(v))?;
        let _ = writeln!(s, "### {}-DOF (ride + cushion seat)\n\n| mode | thesis Hz | ours f_n Hz | deviation | f_d Hz | zeta | share | dominant |\n|---|---|---|---|---|---|---|---|", v.dof());
        for r in &rows {
            let dev = if r.target.is_finite() { format!("{:+.1}%{}", 100.0 * r.deviation, if r.deviation.abs() > 0.03 { " **>3%**" } else { "" }) } else { "-".into() };
            let _ = writeln!(s, "| {} | {} | {:.3} | {} | {:.3} | {:.3} | {:.2} | {} |", r.label.name(), if r.target.is_finite() { format!("{}", r.target) } else { "-".into() }, r.mode.f_n, dev, r.mode.f_d, r.mode.zeta, r.share, r.mode.dominant.name());
        }
        for m in &rest {
            let _ = writeln!(s, "| (unlabelled) | - | {:.3} | - | {:.3} | {:.3} | - | {} |", m.f_n, m.f_d, m.zeta, m.dominant.name());
        }
        let _ = writeln!(s);
    }
    Ok(s)
}

/// The modal report (MODAL.md): thesis vs ours for every machine and model.
pub fn report(cmd: &str, fits: &[(Machine, DataFile, GroupBest)], samples: usize) -> Result<String, String> {
    let mut s = String::new();
    let _ = writeln!(s, "# Modal report of the ride model\n\nGenerated by `{cmd}` from the committed data files `fmu-ride/data/{{4cyl,6cyl}}.toml`; do not edit by hand.");
    let _ = writeln!(s, "Natural frequency f_n = |lambda|/2pi and damped frequency f_d = Im(lambda)/2pi (Eq 4.6), damping ratio zeta = -Re(lambda)/|lambda| (Eq 4.7), of the eigenvalues of the dynamic matrix (Eqs 4.4-4.5) of the chassis + cushion seat (the thesis's 7- and 12-DOF vehicles; the 12-DOF with k_a and k_s infinite, i.e. z_w and z_s removed as constraints). Each thesis mode is matched to one of our modes by an exact assignment maximising the summed score (modal kinetic-energy share of the labelled coordinate) - {LABEL_FREQ_WEIGHT} |ln(f_n / f_thesis)|: the energy share decides, the frequency only separates strongly mixed modes of similar share; \"share\" is that energy fraction, \"dominant\" the coordinate with the largest share.\n");
    for (machine, data, groups) in fits {
        let p = data.ride_params()?;
        let seat = data.seat_data()?;
        let sl = SeatLinear::from_data(&seat);
        let t = Targets::load(*machine)?;
        let obj = objective_of(&p, &seat, &t, &LABELS);
        let mut adopted = data.clone();
        adopted.calibrate(*machine, &crate::calibration::Calibration::committed()?)?;
        let _ = writeln!(s, "## {} compactor\n\n### Adopted parameter set (this identification + the joint calibration of data/calibration.toml)\n\nThe set the FMUs and the reproduction use: `harness reproduce --calibrate` refines cab geometry, longitudinal ratios, damping and the cushion on the published rms tables, keeping the modes within 3% where it can.\n", machine.key());
        s += &mode_tables(&adopted.ride_params()?, &SeatLinear::from_data(&adopted.seat_data()?), &t)?.replace("### ", "#### ");
        let _ = writeln!(s, "### Frequency identification alone (data/{}.toml)\n\nFit objective (sum over both models of w (|ln(f/f_thesis)| - {DEAD_ZONE})+^2, w = {WEIGHT_ZH} for z_h, 1 otherwise): {obj:.5}\n", machine.key());
        s += &mode_tables(&p, &sl, &t)?.replace("### ", "#### ");
        let two = Vehicle::assemble(&p, Variant::Dof2, None)?;
        let m2 = two.modes()?;
        // The 2-DOF body lumps m_b, m_e, m_c on k_d and k_t: Table 4-1 values; the identified
        // heights only shift its c.g. and inertia. Its reachable range shows what they can do.
        let mut rng2 = ChaCha8Rng::seed_from_u64(7);
        let (mut lo2, mut hi2) = ([f64::INFINITY; 2], [f64::NEG_INFINITY; 2]);
        for _ in 0..samples.min(500) {
            let x: Vec<f64> = UNKNOWNS.iter().map(|u| rng2.random_range(u.lo..u.hi)).collect();
            let (pp, _) = apply(&p, &seat, &x);
            for (k, m) in Vehicle::assemble(&pp, Variant::Dof2, None)?.modes()?.iter().take(2).enumerate() {
                (lo2[k], hi2[k]) = (lo2[k].min(m.f_n), hi2[k].max(m.f_n));
            }
        }
        let _ = writeln!(s, "### 2-DOF (Eqs 2.1-2.4)\n\nSection 4.4: modes near {} and {} Hz. Ours: {:.3} Hz (zeta {:.3}) and {:.3} Hz (zeta {:.3}), deviations {:+.1}% and {:+.1}%. Over the identified parameters' bounds the two modes range over {:.2}-{:.2} Hz and {:.2}-{:.2} Hz: the identified parameters barely move them (they only shift the lumped body's c.g. and inertia); masses, inertias, support stiffnesses and positions are Table 4-1's, so a deviation here is the printed data's, not the identification's.\n", t.two_dof[0], t.two_dof[1], m2[0].f_n, m2[0].zeta, m2[1].f_n, m2[1].zeta, 100.0 * (m2[0].f_n / t.two_dof[0] - 1.0), 100.0 * (m2[1].f_n / t.two_dof[1] - 1.0), lo2[0], hi2[0], lo2[1], hi2[1]);

        let k_h_printed = data.seat.get("k_h_printed").map(|e| e.value).ok_or("seat entry k_h_printed (Table 4-1) missing")?;
        s += &rms_table(*machine, &p, &sl, k_h_printed)?;

        // Reachable range of each labelled mode over the whole bounds box (random sampling).
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        let mut lo = [[f64::INFINITY; 10]; 2];
        let mut hi = [[f64::NEG_INFINITY; 10]; 2];
        for _ in 0..samples {
            let x: Vec<f64> = UNKNOWNS.iter().map(|u| rng.random_range(u.lo..u.hi)).collect();
            let (pp, ss) = apply(&data.ride_params()?, &seat, &x);
            for (vi, v) in [Variant::Dof7, Variant::Dof12].into_iter().enumerate() {
                let veh = Vehicle::assemble(&pp, v, Some(&SeatLinear::from_data(&ss)))?;
                let (rows, _) = labelled_modes(&veh, t.for_variant(v))?;
                for r in rows {
                    let li = LABELS.iter().position(|c| *c == r.label).unwrap_or(0);
                    lo[vi][li] = lo[vi][li].min(r.mode.f_n);
                    hi[vi][li] = hi[vi][li].max(r.mode.f_n);
                }
            }
        }
        let _ = writeln!(s, "Range each labelled mode takes over {samples} random parameter sets inside the bounds (Hz; evidence of which targets the omitted parameters can move):\n\n| mode | 7-DOF range | 12-DOF range |\n|---|---|---|");
        for (li, c) in LABELS.iter().enumerate() {
            let r = |vi: usize| if lo[vi][li].is_finite() { format!("{:.2} - {:.2}", lo[vi][li], hi[vi][li]) } else { "-".into() };
            let _ = writeln!(s, "| {} | {} | {} |", c.name(), r(0), r(1));
        }
        let _ = writeln!(s);
        let _ = writeln!(s, "Best each group of modes can reach when fitted alone over all unknowns (same multi-start fit, only that group's modes in the objective): a mode outside 3% here cannot be placed by any parameter set found within the bounds, whatever the other modes do.\n\n| group | objective alone | mode | model | thesis Hz | best alone Hz | deviation |\n|---|---|---|---|---|---|---|");
        for (g, o, rows) in groups {
            for (v, c, t, f) in rows {
                let d = f / t - 1.0;
                let _ = writeln!(s, "| {g} | {o:.5} | {} | {}-DOF | {t} | {f:.3} | {:+.1}%{} |", c.name(), v.dof(), 100.0 * d, if d.abs() > 0.03 { " **>3%**" } else { "" });
            }
        }
        let _ = writeln!(s);
        let ratio = chain_min_ratio(seat.m_h, p.m_c + seat.m_s);
        let f22 = (k_h_printed / seat.m_h).sqrt() / (2.0 * PI);
        let a_seat = adopted.seat_data()?;
        let f_adopted = (a_seat.k_h / a_seat.m_h).sqrt() / (2.0 * PI);
        let z_adopted = a_seat.c_h / (2.0 * (a_seat.k_h * a_seat.m_h).sqrt());
        let _ = writeln!(s, "Cushion and cab bounce (the contradiction of Table 4-1's k_h = 22 kN/m, uncoupled {f22:.2} Hz, with the z_h = 6.1 Hz of Tables 4-2/4-3): an occupant m_h = {} kg on a cushion on a platform of {} kg (m_c + m_s) on its mounts forms a two-mass chain whose two undamped frequencies are at least a factor {:.3} apart for any stiffnesses (`chain_min_ratio`); the thesis's z_c = 5.6 Hz and z_h = 6.1 Hz are a factor {:.3} apart. The frequency fit alone (tables above) therefore keeps z_c and leaves z_h about 20% high with a stiff cushion. The thesis resolves it with two cushions. Section 5.2.3 says Table 5-4 'also presents ... an unsuspended seat comprising a softer cushion': with Table 4-1's 22 kN/m that row attenuates the floor as the thesis's does (seat/floor 0.85; Table 5-4's 2.72 m/s2 vs 3.21 at the floor), which no 5-7 Hz cushion does. So the reproduction uses Table 4-1's cushion for Table 5-4, and the ride validation (Tables 4-2..4-5) a stiffer vehicle cushion from the joint calibration, which holds z_h to the 3% band like every other mode: f_h = {f_adopted:.2} Hz (k_h = {:.0} N/m), zeta_h = {z_adopted:.2}. With that much cushion damping the two modes are strongly damped and coupled, and their f_n = |lambda|/2pi (Eq 4.6, the thesis's definition) is not bound by the undamped chain: the adopted tables above have z_c and z_h both near the thesis's. The seat FMU's k_h, c_h select any cushion.\n", seat.m_h, p.m_c + seat.m_s, ratio, 6.1 / 5.6, a_seat.k_h);
    }
    let _ = writeln!(s, "## Bounds of the identified parameters\n\n| unknown | lower | upper | reason |\n|---|---|---|---|");
    for u in &UNKNOWNS {
        let _ = writeln!(s, "| {} | {} | {} | {} |", u.name, u.lo, u.hi, u.why);
    }
    let _ = writeln!(s, "\nDamping assumptions: mounts zeta = {ZETA_RUBBER} (natural rubber, loss factor ~0.1), cushion zeta_h = {ZETA_CUSHION}, axle (Table 5-5 study only) zeta_a = {ZETA_AXLE} by Eq 5.6; longitudinal tire and drum-mount damping with the vertical c/k ratio of Table 4-1.");
    Ok(s)
}
