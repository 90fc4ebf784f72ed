//! The thesis's linear tables (4-2..4-5, 5-1..5-8) recomputed with the frequency-domain ride
//! library and the committed parameter data of fmu-ride, side by side with the published values.

use super::linear::Travel;
use super::thesis::{Thesis, first_number, numbers};
use evaluation::weighting::Weighting;
use fmu_ride::analysis::{SeatLinear, Vehicle};
use fmu_ride::assembly::Variant;
use fmu_ride::identify;
use fmu_ride::calibration::{self, Calibration, Excitation, SensorLayout};
use fmu_ride::params::{DataFile, Machine, RideParams};
use fmu_terrain::spectrum::Spectrum;

/// Axis of a table cell; it sets the tolerance of the issue (vertical and pitch 15%, fore-aft 30%).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Axis {
    ForeAft,
    Vertical,
    Pitch,
}

impl Axis {
    pub fn tolerance(self) -> f64 {
        match self {
            Axis::ForeAft => 0.30,
            Axis::Vertical | Axis::Pitch => 0.15,
        }
    }
    pub fn name(self) -> &'static str {
        match self {
            Axis::ForeAft => "fore-aft",
            Axis::Vertical => "vertical",
            Axis::Pitch => "pitch",
        }
    }
    /// The thesis's axes order in Tables 5-1..5-8.
    pub const TABLE5: [Axis; 3] = [Axis::ForeAft, Axis::Vertical, Axis::Pitch];
}

/// One compared cell.
#[derive(Debug, Clone)]
pub struct Row {
    pub label: String,
    pub axis: Axis,
    pub unit: &'static str,
    pub thesis: f64,
    /// None: not computed by our models (the reason says why).
    pub ours: Option<f64>,
    pub reason: Option<String>,
}

impl Row {
    pub fn deviation(&self) -> Option<f64> {
        self.ours.map(|o| o / self.thesis - 1.0)
    }
    pub fn within(&self) -> bool {
        self.deviation().is_some_and(|d| d.abs() <= self.axis.tolerance())
    }
}

/// One thesis table and our values.
#[derive(Debug, Clone)]
pub struct Table {
    pub id: &'static str,
    pub title: String,
    /// One of the nine model tables of the fit target.
    pub target: bool,
    pub rows: Vec<Row>,
    /// Interpretations, inputs the thesis does not print, sensitivities (markdown).
    pub notes: Vec<String>,
}

impl Table {
    /// rms of ln(ours / thesis) over the cells we compute.
    pub fn rms_log(&self) -> Option<f64> {
        let v: Vec<f64> = self.rows.iter().filter_map(|r| r.ours.filter(|o| *o > 0.0 && r.thesis > 0.0).map(|o| (o / r.thesis).ln())).collect();
        (!v.is_empty()).then(|| (v.iter().map(|x| x * x).sum::<f64>() / v.len() as f64).sqrt())
    }
    pub fn failures(&self) -> usize {
        self.rows.iter().filter(|r| !r.within()).count()
    }
}

/// The operator-station sensors of Tables 5-1..5-8, with the weightings of section 5.2.1 (Wd, Wk,
/// We): "the cab near the operator seat" is the platform IMU of Tables 4-4/4-5 (section 3.2.3: on
/// the platform floor near the seat), read where the layout puts it, and the station's pitch.
pub const PLATFORM: [(&str, Weighting); 3] = [("thesis.x_c", Weighting::Wd), ("thesis.z_c", Weighting::Wk), ("cab.phi", Weighting::We)];
/// Band of Eq 5.1 for the operating tables (section 5.2.1) and of Tables 4-4/4-5.
pub const OPERATING_BAND: (f64, f64) = (0.5, 80.0);
pub const TRANSIT_BAND: (f64, f64) = (0.5, 20.0);

/// Everything the tables are computed from.
#[derive(Clone)]
pub struct Inputs {
    pub thesis: Thesis,
    /// Road-class level, track levels and slope (nominal: the thesis's printed spectra).
    pub excitation: Excitation,
    /// Where the thesis's body, platform and seat-pad sensors sit on each machine [4cyl, 6cyl].
    pub layouts: [SensorLayout; 2],
    pub p4: RideParams,
    pub s4: SeatLinear,
    pub p6: RideParams,
    pub s6: SeatLinear,
}

impl Inputs {
    /// The adopted set: fmu-ride's identified data with its committed calibration applied.
    pub fn load(thesis: Thesis) -> Result<Self, String> {
        let cal = Calibration::committed()?;
        Ok(Self::identified(thesis)?.calibrated(&cal.x))
    }
    /// The frequency identification alone (Table 4-1 + identify-ride), excitation levels at the
    /// interpretation's nominal, sensors at the c.g.: the base of the joint calibration.
    pub fn identified(thesis: Thesis) -> Result<Self, String> {
        let data = |m: Machine| -> Result<(RideParams, SeatLinear), String> {
            let d = DataFile::identified(m)?;
            Ok((d.ride_params()?, SeatLinear::from_data(&d.seat_data()?)))
        };
        let ((p4, s4), (p6, s6)) = (data(Machine::FourCyl)?, data(Machine::SixCyl)?);
        let excitation = nominal_excitation(&thesis)?;
        Ok(Inputs { thesis, excitation, layouts: [SensorLayout::default(); 2], p4, s4, p6, s6 })
    }
    /// These (identified) inputs with a calibration vector applied (fmu_ride::calibration).
    pub fn calibrated(&self, x: &[f64]) -> Self {
        let mut inp = self.clone();
        for (m, (p, s)) in Machine::all().into_iter().zip([(&mut inp.p4, &mut inp.s4), (&mut inp.p6, &mut inp.s6)]) {
            let (q, k_h, c_h) = calibration::apply(m, p, s.m_h, x);
            *p = q;
            (s.k_h, s.c_h) = (k_h, c_h);
        }
        inp.excitation = calibration::excitation(x);
        inp.layouts = Machine::all().map(|m| calibration::sensor_layout(x, m));
        inp
    }
    /// Where the thesis's sensors sit on machine `m`.
    pub fn layout(&self, m: Machine) -> &SensorLayout {
        &self.layouts[match m {
            Machine::FourCyl => 0,
            Machine::SixCyl => 1,
        }]
    }
    /// The identified test track of section 4.2.2 under which machine `m` drove Tables 4-4/4-5,
    /// as a temporal PSD at `speed` m/s. A slope N2 other than the printed one turns about the
    /// pivot (the transit band's geometric centre at the table speed), where the level factor
    /// applies: a log-linear fit's level and slope are correlated except at its data's centre,
    /// so the level keeps its meaning (and its bounds) while the slope moves.
    pub fn track_psd(&self, m: Machine, speed: f64) -> Result<impl Fn(f64) -> f64 + use<>, String> {
        let th = &self.thesis;
        let (s0, n1) = (th.f64(&["track", "S_g_omega_0"])?, th.f64(&["track", "N1"])?);
        Ok(fmu_ride::analysis::track_psd(s0 * self.track_level(m)?, n1, self.excitation.track_n2, speed))
    }
    /// The track's level over the identified S_g(Omega_0) for machine `m`: its calibrated level
    /// at the pivot, carried to Omega_0 along the calibrated slope.
    pub fn track_level(&self, m: Machine) -> Result<f64, String> {
        let th = &self.thesis;
        let omega0 = 1.0 / (2.0 * std::f64::consts::PI);
        let e = &self.excitation;
        Ok(e.track[(m == Machine::SixCyl) as usize] * (track_pivot(th)? / omega0).powf(e.track_n2 - th.f64(&["track", "N2"])?))
    }
    pub fn machine(&self, m: Machine) -> (&RideParams, &SeatLinear) {
        match m {
            Machine::FourCyl => (&self.p4, &self.s4),
            Machine::SixCyl => (&self.p6, &self.s6),
        }
    }
}

/// Where a calibrated track slope turns (cycle/m): the transit band's geometric centre at the
/// table speed.
fn track_pivot(th: &Thesis) -> Result<f64, String> {
    Ok((TRANSIT_BAND.0 * TRANSIT_BAND.1).sqrt() / (th.f64(&["track", "speed_kmh"])? / 3.6))
}

/// The thesis's printed spectra: road classes at their geometric means, the track as identified.
pub fn nominal_excitation(th: &Thesis) -> Result<Excitation, String> {
    Ok(Excitation { road: 1.0, track: [1.0, 1.0], track_n2: th.f64(&["track", "N2"])? })
}

fn axis_of_symbol(sym: &str) -> Axis {
    if sym.starts_with("x_") {
        Axis::ForeAft
    } else if sym.starts_with("phi") {
        Axis::Pitch
    } else {
        Axis::Vertical
    }
}

pub fn table_id(kind: &str, m: Machine) -> &'static str {
    match (kind, m) {
        ("modes", Machine::FourCyl) => "4-2",
        ("modes", Machine::SixCyl) => "4-3",
        ("transit", Machine::FourCyl) => "4-4",
        (_, _) => "4-5",
    }
}

/// Tables 4-2/4-3: natural frequencies of the 7- and 12-DOF models.
pub fn modes(inp: &Inputs, m: Machine) -> Result<Table, String> {
    let th = &inp.thesis;
    let labels = th.strings(&["frequencies", "modes"])?;
    let (p, s) = inp.machine(m);
    let mut rows = Vec::new();
    for (v, key) in [(Variant::Dof7, "model_7dof"), (Variant::Dof12, "model_12dof")] {
        let targets = th.floats(&["frequencies", m.key(), key])?;
        let veh = Vehicle::assemble(p, v, Some(s))?;
        let (found, _) = identify::labelled_modes(&veh, &targets)?;
        for (i, sym) in labels.iter().enumerate() {
            if !targets[i].is_finite() {
                continue;
            }
            let ours = found.iter().find(|r| r.label.name() == sym).map(|r| r.mode.f_n);
            rows.push(Row { label: format!("{}-DOF {sym}", v.dof()), axis: axis_of_symbol(sym), unit: "Hz", thesis: targets[i], ours, reason: None });
        }
    }
    Ok(Table {
        id: table_id("modes", m),
        title: format!("Natural frequencies, {} compactor, 7- and 12-DOF models (Hz)", m.key()),
        target: true,
        rows,
        notes: vec!["Our f_n = |lambda|/2pi (Eq 4.6) of the chassis + cushion seat; each thesis mode is matched to the mode with the largest modal kinetic-energy share of its coordinate (fmu_ride::identify::labelled_modes).".into()],
    })
}

/// Our transit rms (0.5-20 Hz, 10 km/h, track) at the thesis's sensors (None: a symbol we do not map).
pub fn transit_values(inp: &Inputs, m: Machine, v: Variant, syms: &[String]) -> Result<Vec<Option<f64>>, String> {
    let th = &inp.thesis;
    let (p, s) = inp.machine(m);
    let speed = th.f64(&["track", "speed_kmh"])? / 3.6;
    let veh = Vehicle::assemble(p, v, Some(s))?.with_sensor_layout(inp.layout(m));
    let tr = Travel { vehicle: &veh, wheelbase: p.l_d + p.l_t, speed };
    let names: Vec<&str> = syms.iter().filter_map(|s| identify::sensor_for(s)).collect();
    let psd = inp.track_psd(m, speed)?;
    let rms = tr.rms(&names, &psd, TRANSIT_BAND.0, TRANSIT_BAND.1)?;
    let mut it = rms.into_iter();
    Ok(syms.iter().map(|s| identify::sensor_for(s).and_then(|_| it.next())).collect())
}

/// Tables 4-4/4-5: transit rms of the eleven sensors, both models.
pub fn transit(inp: &Inputs, m: Machine) -> Result<Table, String> {
    let th = &inp.thesis;
    let syms = th.strings(&["rms_transit", "sensors"])?;
    let measured = th.floats(&["rms_transit", m.key(), "measured"])?;
    let mut rows = Vec::new();
    let mut scale_logs = Vec::new();
    let mut measured_cmp = String::from("| sensor | measured | thesis 7-DOF | ours 7-DOF | thesis 12-DOF | ours 12-DOF |\n|---|---|---|---|---|---|\n");
    let mut ours_by_v = Vec::new();
    for (v, key) in [(Variant::Dof7, "model_7dof"), (Variant::Dof12, "model_12dof")] {
        let t = th.floats(&["rms_transit", m.key(), key])?;
        let ours = transit_values(inp, m, v, &syms)?;
        for (i, sym) in syms.iter().enumerate() {
            let axis = axis_of_symbol(sym);
            if let Some(o) = ours[i]
                && axis != Axis::ForeAft
            {
                scale_logs.push((t[i] / o).ln());
            }
            rows.push(Row { label: format!("{}-DOF {sym}", v.dof()), axis, unit: if axis == Axis::Pitch { "rad/s2" } else { "m/s2" }, thesis: t[i], ours: ours[i], reason: None });
        }
        ours_by_v.push((t, ours));
    }
    let f2 = |x: Option<f64>| x.map_or("not modelled".to_string(), |x| format!("{x:.2}"));
    for (i, sym) in syms.iter().enumerate() {
        measured_cmp += &format!("| {sym} | {} | {} | {} | {} | {} |\n", measured[i], ours_by_v[0].0[i], f2(ours_by_v[0].1[i]), ours_by_v[1].0[i], f2(ours_by_v[1].1[i]));
    }
    // Interpretation: both machines on the one identified track spectrum (section 4.2.2 gives one
    // "mean of mean" PSD for the two vehicles, Figure 4-2). Sensitivity: the rms of a linear model
    // scales with sqrt(S_g); the level that would fit the vertical and pitch rows best says how
    // far a machine-specific spectrum would have to differ.
    let k = (scale_logs.iter().sum::<f64>() / scale_logs.len().max(1) as f64).exp();
    let s0 = th.f64(&["track", "S_g_omega_0"])?;
    let level = inp.excitation.track[(m == Machine::SixCyl) as usize];
    let n2 = inp.excitation.track_n2;
    // The front-frame and axle sensors sit on the body at known points (l_d ahead, l_t behind
    // the c.g.), so with phi_b they fix, by rigid-body kinematics, the correlation of bounce and
    // pitch at the c.g., which no sensor position can change: the stiff drum mounts put z_ff on
    // the 4.9 Hz mode, the soft tires z_a on the 1.7 Hz one, so the spectrum's slope sets it.
    let p = inp.machine(m).0;
    let idx = |sym: &str| syms.iter().position(|x| x == sym);
    let mut corr = String::new();
    if let (Some(f), Some(a), Some(ph)) = (idx("z_ff"), idx("z_a"), idx("phi_b")) {
        for (vi, v) in [Variant::Dof7, Variant::Dof12].iter().enumerate() {
            let (t, o) = &ours_by_v[vi];
            let th_rho = bounce_pitch_correlation(t[f], t[a], t[ph], p.l_d, p.l_t);
            let our_rho = match (o[f], o[a], o[ph]) {
                (Some(zf), Some(za), Some(pb)) => bounce_pitch_correlation(zf, za, pb, p.l_d, p.l_t),
                _ => f64::NAN,
            };
            corr += &format!("{}{}-DOF: thesis {th_rho:+.2}, ours {our_rho:+.2}", if vi > 0 { "; " } else { "" }, v.dof());
        }
    }
    Ok(Table {
        id: table_id("transit", m),
        title: format!("Transit rms 0.5-20 Hz at {} km/h on the identified track, {} compactor (m/s2, rad/s2)", th.f64(&["track", "speed_kmh"])?, m.key()),
        target: true,
        rows,
        notes: vec![
            format!("Input: the identified track of section 4.2.2 (S_g(Omega_0) = {s0} m^3, N1 = {}, printed N2 = {}) with the calibrated slope N2 = {n2:.2} above Omega_0 and the calibrated level {level:.3} for this machine, applied at the transit band's centre ({:.2} cycle/m at the table speed) about which the slope turns. The thesis identifies one mean track spectrum from both vehicles' drum responses (Figure 4-2), its Eq 4.2 prints the road classes' exponents (2.0/1.5, as its Eq 1.9) where its text gives the track's fitted 3.0/4.0, and it does not say whether Tables 4-4/4-5 used a spectrum per machine. Sensitivity: every rms scales with the square root of the level; the single level that would best fit this table's vertical and pitch model cells alone is {:.2} x the one used (rms x {k:.2}).", th.f64(&["track", "N1"])?, th.f64(&["track", "N2"])?, track_pivot(th)?, k * k),
            format!("Bounce-pitch correlation at the body c.g. implied by the z_ff, z_a and phi_b cells through rigid-body kinematics (z_ff = z - l_d phi, z_a = z + l_t phi): {corr}. The stiff drum mounts put the front frame on the second body mode (4.9 Hz) and the soft rear tires put the axle on the first (1.7 Hz), so the ratio z_ff/z_a, and with it this correlation, is set by how the track spectrum weights 4.9 Hz against 1.7 Hz: with the printed N2 = 4 ours is near zero (z_ff/z_a = 1.0 against the thesis's 1.6-1.9); a slope near 3 gives the thesis's ratio (REPRODUCTION.md, track slope)."),
            format!("Measured values (not compared; the model columns are the targets):\n\n{measured_cmp}"),
        ],
    })
}

/// Correlation coefficient of bounce z and pitch phi at the body c.g. from the rms of two body
/// points at -l_d and +l_t (lever arms as in `point_row`: z_point = z - X phi) and of phi.
pub fn bounce_pitch_correlation(z_ff: f64, z_a: f64, phi: f64, l_d: f64, l_t: f64) -> f64 {
    let c = ((l_d * l_d - l_t * l_t) * phi * phi - (z_ff * z_ff - z_a * z_a)) / (2.0 * (l_d + l_t));
    let var_z = z_ff * z_ff - l_d * l_d * phi * phi + 2.0 * l_d * c;
    c / (var_z.max(0.0).sqrt() * phi)
}

/// The road classes behind Tables 5-1..5-8, whose levels and form the thesis does not print.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum RoadClasses {
    /// Adopted: the classification the thesis states (Eq 1.9, Figure 1-11): two slopes
    /// N1 = 2.0, N2 = 1.5 about 1/(2 pi) cycle/m (the exponents its Eq 4.2 prints). Table 5-1's
    /// speed trend confirms N2 (rms ~ v^((N2-1)/2), see [`speed_exponent`]).
    TwoSlope,
    /// ISO 8608's waviness form (w = 2 at 0.1 cycle/m): the sensitivity case.
    Iso8608,
}

impl RoadClasses {
    pub fn spectrum(self, class: &str) -> Result<Spectrum, String> {
        match self {
            RoadClasses::TwoSlope => Spectrum::two_slope_class(class),
            RoadClasses::Iso8608 => Spectrum::iso8608_letter(class),
        }
        .map_err(|e| e.to_string())
    }
    fn describe(self) -> Result<String, String> {
        let c = self.spectrum("C")?;
        Ok(match self {
            RoadClasses::TwoSlope => format!("the two-slope classes of the thesis's Eq 1.9 (n0 = 1/(2 pi) = {:.4} cycle/m, N1 = {}, N2 = {}; class C S_g(n0) = {:e} m^3, the geometric mean of its range)", c.n0, c.w1, c.w2, c.s0),
            RoadClasses::Iso8608 => format!("ISO 8608's waviness form (n0 = {} cycle/m, w = {}; class C Gd(n0) = {:e} m^3)", c.n0, c.w1, c.s0),
        })
    }
}

/// The vehicle figures of Tables 5-1..5-8: 12-DOF 6cyl on a road class, platform IMU (or seat).
pub struct Operating<'a> {
    pub th: &'a Thesis,
    /// Level factor on every class's geometric-mean PSD (the calibrated `road`).
    pub road: f64,
    pub classes: RoadClasses,
    /// Where the 6cyl machine's sensors sit (the platform IMU of Tables 4-4/4-5).
    pub layout: SensorLayout,
}

impl<'a> Operating<'a> {
    /// The adopted road for these inputs.
    pub fn of(inp: &'a Inputs) -> Self {
        Operating { th: &inp.thesis, road: inp.excitation.road, classes: RoadClasses::TwoSlope, layout: *inp.layout(Machine::SixCyl) }
    }
    /// Temporal PSD (per Hz) of road class `class` at `v` m/s.
    pub fn road_psd(&self, class: &str, v: f64) -> Result<impl Fn(f64) -> f64 + use<>, String> {
        let (spec, road) = (self.classes.spectrum(class)?, self.road);
        Ok(move |f: f64| road * spec.temporal_density_hz(f, v))
    }
    /// a and a_w of the platform IMU (fore-aft, vertical) and the station's pitch for a vehicle
    /// at `speed_kmh` on road class `class`.
    pub fn platform(&self, p: &RideParams, s: &SeatLinear, speed_kmh: f64, class: &str) -> Result<Vec<(f64, f64)>, String> {
        self.at(p, s, speed_kmh, class, &PLATFORM)
    }
    pub fn at(&self, p: &RideParams, s: &SeatLinear, speed_kmh: f64, class: &str, sensors: &[(&str, Weighting)]) -> Result<Vec<(f64, f64)>, String> {
        Ok(self.cases(p, s, &[(speed_kmh, class)], sensors)?.remove(0))
    }
    /// [`Operating::at`] for several (speed km/h, road class) cases of one vehicle.
    pub fn cases(&self, p: &RideParams, s: &SeatLinear, cases: &[(f64, &str)], sensors: &[(&str, Weighting)]) -> Result<Vec<Vec<(f64, f64)>>, String> {
        let key = |speed_kmh: f64, class: &str| CaseKey::new(self, p, s, speed_kmh, class, sensors);
        let mut out: Vec<Option<Vec<(f64, f64)>>> = cases.iter().map(|(v, c)| CASES.with_borrow(|m| m.get(&key(*v, c)))).collect();
        if out.iter().any(Option::is_none) {
            let veh = Vehicle::assemble(p, Variant::Dof12, Some(s))?.with_sensor_layout(&self.layout);
            let names: Vec<&str> = sensors.iter().map(|s| s.0).collect();
            let modal = super::linear::SensorModes::of(&veh, &names)?;
            let missing: Vec<(usize, &(f64, &str))> = cases.iter().enumerate().filter(|(i, _)| out[*i].is_none()).collect();
            let travels: Vec<Travel> = missing.iter().map(|(_, (speed_kmh, _))| Travel { vehicle: &veh, wheelbase: p.l_d + p.l_t, speed: speed_kmh / 3.6 }).collect();
            let psds = missing.iter().map(|(_, (speed_kmh, class))| self.road_psd(class, speed_kmh / 3.6)).collect::<Result<Vec<_>, _>>()?;
            let with: Vec<(&Travel, &dyn Fn(f64) -> f64)> = travels.iter().zip(&psds).map(|(t, p)| (t, p as &dyn Fn(f64) -> f64)).collect();
            let figures = Travel::iso_cases(&with, &modal, sensors, OPERATING_BAND.0, OPERATING_BAND.1)?;
            for ((i, (speed_kmh, class)), r) in missing.into_iter().zip(figures) {
                CASES.with_borrow_mut(|m| m.put(key(*speed_kmh, class), r.clone()));
                out[i] = Some(r);
            }
        }
        Ok(out.into_iter().flatten().collect())
    }
}

/// Everything a floor case's figures are computed from, bit for bit: the vehicle's parameters,
/// the road, the sensors and the resolution. Table 5-1's 10 km/h class C case is the nominal row of Tables
/// 5-2, 5-3, 5-5 and 5-6, and the calibration evaluates them together tens of thousands of times.
#[derive(PartialEq)]
struct CaseKey {
    bits: Vec<u64>,
    class: String,
    sensors: Vec<(String, &'static str)>,
    classes: RoadClasses,
}

impl CaseKey {
    fn new(op: &Operating, p: &RideParams, s: &SeatLinear, speed_kmh: f64, class: &str, sensors: &[(&str, Weighting)]) -> Self {
        let mut bits: Vec<u64> = RideParams::ACCESSORS.iter().map(|(_, get, _)| get(p).to_bits()).collect();
        bits.extend([s.m_s, s.m_h, s.k_s.unwrap_or(f64::NAN), s.c_s, s.k_h, s.c_h, op.road, speed_kmh].map(f64::to_bits));
        let l = op.layout;
        bits.extend([l.body.0, l.body.1, l.platform.0, l.platform.1, l.pad_height].map(f64::to_bits));
        // The resolution and the FRF path the figures were computed with.
        bits.extend([s.k_s.is_some() as u64, super::linear::grid(1 << 20) as u64, super::linear::DIRECT_FRF.load(std::sync::atomic::Ordering::Relaxed) as u64]);
        CaseKey { bits, class: class.into(), sensors: sensors.iter().map(|(n, w)| (n.to_string(), w.name())).collect(), classes: op.classes }
    }
}

/// The last floor cases computed on this thread (a handful: one evaluation's repeats).
#[derive(Default)]
struct CaseCache(std::collections::VecDeque<(CaseKey, Vec<(f64, f64)>)>);

impl CaseCache {
    const SIZE: usize = 16;
    fn get(&self, k: &CaseKey) -> Option<Vec<(f64, f64)>> {
        self.0.iter().find(|(key, _)| key == k).map(|(_, v)| v.clone())
    }
    fn put(&mut self, k: CaseKey, v: Vec<(f64, f64)>) {
        if self.0.len() == Self::SIZE {
            self.0.pop_front();
        }
        self.0.push_back((k, v));
    }
}

thread_local! {
    static CASES: std::cell::RefCell<CaseCache> = Default::default();
}

fn rows_a_aw(label: &str, thesis: &(Vec<f64>, Vec<f64>), ours: &[(f64, f64)], axes: &[Axis]) -> Vec<Row> {
    let mut rows = Vec::new();
    for (k, axis) in axes.iter().enumerate() {
        let unit = if *axis == Axis::Pitch { "rad/s2" } else { "m/s2" };
        rows.push(Row { label: format!("{label} {} a", axis.name()), axis: *axis, unit, thesis: thesis.0[k], ours: Some(ours[k].0), reason: None });
        rows.push(Row { label: format!("{label} {} a_w", axis.name()), axis: *axis, unit, thesis: thesis.1[k], ours: Some(ours[k].1), reason: None });
    }
    rows
}

/// One unweighted cell of Table 5-1, for the level and speed-trend notes.
struct SpeedCell {
    speed_kmh: f64,
    class: String,
    /// Index in [`Axis::TABLE5`] (0 fore-aft, 1 vertical, 2 pitch).
    axis: usize,
    thesis: f64,
    ours: f64,
}

/// Table 5-1's rows on one road-class form at level `road`, and its unweighted cells.
fn operating_cells(inp: &Inputs, classes: RoadClasses, road: f64) -> Result<(Vec<Row>, Vec<SpeedCell>), String> {
    let th = &inp.thesis;
    let op = Operating { classes, road, ..Operating::of(inp) };
    let t = th.table(&["operating"])?;
    let mut speeds: Vec<(f64, String)> = t.iter().filter(|(_, v)| v.is_table()).filter_map(|(k, _)| first_number(k).map(|s| (s, k.clone()))).collect();
    speeds.sort_by(|a, b| a.0.total_cmp(&b.0));
    let (mut rows, mut cells) = (Vec::new(), Vec::new());
    let mut cases = Vec::new();
    for (speed, key) in &speeds {
        let mut classes: Vec<&String> = th.table(&["operating", key])?.keys().collect();
        classes.sort();
        cases.extend(classes.into_iter().map(|c| (*speed, key, c.as_str())));
    }
    let all = op.cases(&inp.p6, &inp.s6, &cases.iter().map(|(v, _, c)| (*v, *c)).collect::<Vec<_>>(), &PLATFORM)?;
    for ((speed, key, class), ours) in cases.into_iter().zip(all) {
        let thesis = th.a_aw(&["operating", key, class])?;
        for (axis, (t, o)) in thesis.0.iter().zip(&ours).enumerate() {
            cells.push(SpeedCell { speed_kmh: speed, class: class.to_string(), axis, thesis: *t, ours: o.0 });
        }
        rows.extend(rows_a_aw(&format!("{speed:.0} km/h class {class}"), &thesis, &ours, &Axis::TABLE5));
    }
    Ok((rows, cells))
}

/// The exponent p of rms a ~ v^p over Table 5-1's speeds, fitted by least squares in log to the
/// vertical and pitch a cells (thesis, ours). A linear vehicle on a road of slope N2 has
/// p = (N2 - 1) / 2 but for the wheelbase filter: 0.25 for the two-slope classes, 0.5 for
/// ISO 8608's w = 2.
fn speed_exponent(cells: &[SpeedCell]) -> (f64, f64) {
    let fit = |val: &dyn Fn(&SpeedCell) -> f64| {
        // Per (class, axis) group, slope of ln(a) against ln(v); groups pooled (same speeds).
        let vz: Vec<&SpeedCell> = cells.iter().filter(|c| c.axis != 0).collect();
        let (mut num, mut den) = (0.0, 0.0);
        for g in &vz {
            let group: Vec<_> = vz.iter().filter(|c| c.class == g.class && c.axis == g.axis).collect();
            let mx = group.iter().map(|c| c.speed_kmh.ln()).sum::<f64>() / group.len() as f64;
            let my = group.iter().map(|c| val(c).ln()).sum::<f64>() / group.len() as f64;
            num += (g.speed_kmh.ln() - mx) * (val(g).ln() - my);
            den += (g.speed_kmh.ln() - mx).powi(2);
        }
        num / den
    };
    (fit(&|c| c.thesis), fit(&|c| c.ours))
}

/// [`speed_exponent`] of Table 5-1 (thesis, ours) with the road classes `classes`.
pub fn speed_trend(inp: &Inputs, classes: RoadClasses) -> Result<(f64, f64), String> {
    Ok(speed_exponent(&operating_cells(inp, classes, inp.excitation.road)?.1))
}

/// Table 5-1: speeds x road classes, 12-DOF 6cyl, operator-station floor. `with_notes`: also
/// the interpretation notes, which compute the table twice more on ISO 8608's form (the report
/// wants them; the calibration's objective, which evaluates the table thousands of times, not).
pub fn operating(inp: &Inputs, with_notes: bool) -> Result<Table, String> {
    let adopted = RoadClasses::TwoSlope;
    let (rows, cells) = operating_cells(inp, adopted, inp.excitation.road)?;
    let mut table = Table {
        id: "5-1",
        title: "Speeds x road classes B, C, D, 12-DOF 6cyl, operator station (the platform IMU of Tables 4-4/4-5 and the station's pitch), 0.5-80 Hz (a: Eq 5.1; a_w: Eqs 5.2-5.4 with Wd fore-aft, Wk vertical, We pitch)".into(),
        target: true,
        rows,
        notes: vec![],
    };
    if !with_notes {
        return Ok(table);
    }
    let mut per_class = String::from("| class | S_g(n0) used, m^3 | level that fits the thesis's vertical+pitch a best (x S_g) |\n|---|---|---|\n");
    let mut classes: Vec<String> = cells.iter().map(|c| c.class.clone()).collect();
    classes.sort();
    classes.dedup();
    for c in &classes {
        let l: Vec<f64> = cells.iter().filter(|x| &x.class == c && x.axis != 0).map(|x| (x.thesis / x.ours).ln()).collect();
        let k = (l.iter().sum::<f64>() / l.len() as f64).exp();
        per_class += &format!("| {c} | {:e} | {:.2} |\n", adopted.spectrum(c)?.s0, k * k);
    }
    let (p_thesis, p_ours) = speed_exponent(&cells);
    // The other form at the level that fits it best (vertical and pitch a cells, in log).
    let iso_cells = operating_cells(inp, RoadClasses::Iso8608, 1.0)?.1;
    let p_iso = speed_exponent(&iso_cells).1;
    let vp: Vec<f64> = iso_cells.iter().filter(|c| c.axis != 0).map(|c| (c.thesis / c.ours).ln()).collect();
    let iso_level = (2.0 * vp.iter().sum::<f64>() / vp.len() as f64).exp();
    let iso_rows = operating_cells(inp, RoadClasses::Iso8608, iso_level)?.0;
    let iso_rms = Table { id: "5-1", title: String::new(), target: false, rows: iso_rows, notes: vec![] }.rms_log().unwrap_or(f64::NAN);
    let adopted_rms = table.rms_log().unwrap_or(f64::NAN);
    table.notes = vec![
            format!("Input the thesis does not print: the form and levels of its road classes B, C, D (\"good\", \"average\", \"poor\", section 5.2.2). Interpretation: {}, the classification the thesis itself states (section 1.4), at each class's geometric mean times the calibrated level {:.3}. Evidence: on a road of slope N2 a linear vehicle's rms grows as v^((N2-1)/2) (apart from the wheelbase filter). The thesis's vertical and pitch a cells grow as v^{p_thesis:.2} over 5-15 km/h; ours as v^{p_ours:.2} on these classes, v^{p_iso:.2} on ISO 8608's waviness form (w = 2), which would put the 5 km/h cells about {:.0}% low against the 15 km/h ones. The thesis's cells also have C/B = D/C = 2.0 in every row (PSD x 4 per class), as both forms do.", adopted.describe()?, inp.excitation.road, 100.0 * (1.0 - 3f64.powf(p_thesis - p_iso))),
            format!("Sensitivity to the road's form: with {} at the level that fits it best ({iso_level:.2} x its geometric means{}), this table's rms ln(ours/thesis) would be {iso_rms:.3} (adopted: {adopted_rms:.3}). Within a class the level spans half to double the mean PSD, so each cell could lie anywhere in x0.71..x1.41 of ours; the fore-aft/vertical/pitch ratios and the speed trend do not depend on the level.", RoadClasses::Iso8608.describe()?, if iso_level > 2.0 { ", above a class's upper limit of x2" } else { "" }),
            format!("Level per class that would fit the thesis best (ours at the geometric mean x the calibrated level = 1.00):\n\n{per_class}"),
            "Pitch is weighted with We (ISO 2631-1 rotational), as section 5.2.1 says (\"W_e for the pitch axis\").".into(),
    ];
    Ok(table)
}

/// Variation of a parameter set for Tables 5-2..5-8.
fn scale(p: &mut RideParams, names: &[&str], f: f64) {
    for n in names {
        let v = p.get(n).expect("known parameter");
        p.set(n, v * f);
    }
}

/// Rear-axle static load m_2 and drum load m_1 - m_d (kg): the static spring forces / g.
/// From the 7-DOF model: in the 12-DOF model the longitudinal tire and drum springs, at
/// different heights, take part of the static pitch moment, which a real wheel (free to roll)
/// does not.
pub fn static_loads(p: &RideParams, s: &SeatLinear) -> Result<(f64, f64), String> {
    let g = 9.81;
    let veh = Vehicle::assemble(p, Variant::Dof7, Some(s))?;
    let (_, forces) = veh.model.static_state(g)?;
    let f = |name: &str| forces.iter().find(|(n, _)| *n == name).map(|x| x.1 / g).ok_or_else(|| format!("no spring `{name}`"));
    Ok((f("rear tires z")?, f("drum mounts z")?))
}

/// The sensitivity tables 5-2..5-8.
pub fn sensitivity(inp: &Inputs) -> Result<Vec<Table>, String> {
    sensitivity_tables(inp, true, None)
}

/// Tables 5-2..5-8; `all = false` leaves out 5-4 and 5-8 (not in the rms target; the calibration adds 5-4 on its own), for the calibration's inner loop.
/// `only`: compute that table alone (the calibration's objective and per-table fits), without
/// Table 5-4's cross-check note through the seat FMU's equations (half its cost).
pub fn sensitivity_tables(inp: &Inputs, all: bool, only: Option<&str>) -> Result<Vec<Table>, String> {
    let want = |id: &str| only.is_none_or(|o| o == id);
    let th = &inp.thesis;
    let op = Operating::of(inp);
    let (speed, class) = (10.0, "C");
    let base = &inp.p6;
    let seat = &inp.s6;
    let mut out = Vec::new();
    let keys = |k: &str| -> Result<Vec<String>, String> { Ok(th.table(&["sensitivity", k])?.keys().cloned().collect()) };
    let common = "12-DOF 6cyl, 10 km/h, class C (as Table 5-1), operator station (platform IMU), 0.5-80 Hz";

    if want("5-2") {
    // Table 5-2: drum mounts, stiffness and damping together, x and z alike (section 5.2.3).
    let mut rows = Vec::new();
    for key in keys("drum_mounts")? {
        let mut p = base.clone();
        if key.contains("k_d = k_t") {
            // The pneumatic drum suspension: k_d^z = k_t^z, c_d^z = c_t^z; k_d^x, c_d^x by the same ratios.
            let (rk, rc) = (p.k_t_z / p.k_d_z, p.c_t_z / p.c_d_z);
            scale(&mut p, &["k_d_z", "k_d_x"], rk);
            scale(&mut p, &["c_d_z", "c_d_x"], rc);
        } else {
            let f = first_number(&key).ok_or_else(|| format!("drum_mounts key `{key}` has no factor"))?;
            scale(&mut p, &["k_d_z", "k_d_x", "c_d_z", "c_d_x"], f);
        }
        rows.extend(rows_a_aw(&format!("{key} k_d/c_d"), &th.a_aw(&["sensitivity", "drum_mounts", &key])?, &op.platform(&p, seat, speed, class)?, &Axis::TABLE5));
    }
    out.push(Table { id: "5-2", title: format!("Drum mounts (k_d^x, k_d^z, c_d^x, c_d^z scaled together; 0.16 = pneumatic drum suspension k_d = k_t, c_d = c_t), {common}"), target: true, rows, notes: vec![] });

    }

    if want("5-3") {
    // Table 5-3: operator-station mounts, k_cj^x, k_cj^z and damping scaled together.
    let mut rows = Vec::new();
    for key in keys("cab_mounts")? {
        let mut p = base.clone();
        let f = first_number(&key).ok_or_else(|| format!("cab_mounts key `{key}` has no factor"))?;
        scale(&mut p, &["k_cf_z", "k_cr_z", "k_cf_x", "k_cr_x", "c_cf_z", "c_cr_z", "c_cf_x", "c_cr_x"], f);
        rows.extend(rows_a_aw(&format!("{key} k_c/c_c"), &th.a_aw(&["sensitivity", "cab_mounts", &key])?, &op.platform(&p, seat, speed, class)?, &Axis::TABLE5));
    }
    out.push(Table { id: "5-3", title: format!("Operator-station mounts (k_cj^x, k_cj^z and damping scaled together), {common}"), target: true, rows, notes: vec![] });

    }

    if all && want("5-4") {
    // Table 5-4: suspension seats (Eqs 5.4-5.5), occupant vertical at the seat interface.
    let mut rows = Vec::new();
    let sp = fmu_seat::params::SeatParameters::default();
    let mut seat_check = Vec::new();
    // Section 5.2.3: Table 5-4 "also presents ... an unsuspended seat comprising a softer
    // cushion": Table 4-1's k_h (22 kN/m, 3.2 Hz), not the stiffer cushion of the ride
    // validation (the z_h = 6.1 Hz of Tables 4-2/4-3). The same cushion material: its damping
    // ratio is the vehicle cushion's.
    let k_soft = th.f64(&["vehicle", "6cyl", "k_h_z"])?;
    let zeta_h = seat.c_h / (2.0 * (seat.k_h * seat.m_h).sqrt());
    for key in keys("seat")? {
        let mut s = seat.clone();
        let nums = numbers(&key);
        if nums.len() >= 2 {
            // k_s, c_s from f_ns, zeta_s by the seat FMU's own Eqs 5.4-5.5 on its m_h + m_s.
            let k = fmu_seat::params::stiffness_for(nums[0], sp.m_h, sp.m_s);
            s.k_s = Some(k);
            s.c_s = fmu_seat::params::damping_for(nums[1], k, sp.m_h, sp.m_s);
            s.m_s = sp.m_s;
            s.m_h = sp.m_h;
        }
        s.k_h = k_soft;
        s.c_h = 2.0 * zeta_h * (k_soft * s.m_h).sqrt();
        let ours = op.at(base, &s, speed, class, &[("seat.z", Weighting::Wk)])?;
        rows.extend(rows_a_aw(&key, &th.a_aw(&["sensitivity", "seat", &key])?, &ours, &[Axis::Vertical]));
        // Cross-check through the seat FMU's own linear model (fmu_seat::linear, the FMU's
        // equations without friction and stops): occupant PSD = |T_h|^2 x floor PSD of the
        // coupled vehicle. A note of the report: the calibration (`only`) does not read it.
        if only.is_some() {
            continue;
        }
        let mut fp = sp.clone();
        fp.configuration = if nums.len() >= 2 { 2 } else { 0 };
        (fp.m_s, fp.m_h, fp.k_h, fp.c_h) = (s.m_s, s.m_h, s.k_h, s.c_h);
        if nums.len() >= 2 {
            (fp.f_ns, fp.zeta_s) = (nums[0], nums[1]);
        }
        let resolved = fp.resolve()?;
        let veh = Vehicle::assemble(base, Variant::Dof12, Some(&s))?;
        let v = speed / 3.6;
        let tr = Travel { vehicle: &veh, wheelbase: base.l_d + base.l_t, speed: v };
        let floor_psd = op.road_psd(class, v)?;
        let f = super::linear::log_grid(OPERATING_BAND.0, OPERATING_BAND.1, super::linear::grid(4001));
        let floor = tr.psd(&["floor.z"], &floor_psd, &f)?;
        let mut ms = 0.0;
        for k in 1..f.len() {
            let g = |i: usize| floor[0][i] * fmu_seat::linear::transmissibility(&resolved, f[i])[1].norm_sqr();
            ms += 0.5 * (g(k) + g(k - 1)) * (f[k] - f[k - 1]);
        }
        seat_check.push(format!("{key}: {:.3} vs {:.3} m/s2 ({:+.2}%)", ms.sqrt(), ours[0].0, 100.0 * (ms.sqrt() / ours[0].0 - 1.0)));
    }
    out.push(Table {
        id: "5-4",
        title: format!("Suspension seats (f_ns, zeta_s by Eqs 5.4-5.5), occupant vertical at the seat interface, {}", common.replace("operator station (platform IMU), ", "")),
        target: false,
        rows,
        notes: [format!("Seat suspension k_s, c_s from f_ns, zeta_s by the seat FMU's Eqs 5.4-5.5 (fmu_seat::params) on its m_h = {} kg, m_s = {} kg; cushion on every row: the \"softer cushion\" the text names for this table, Table 4-1's k_h = {k_soft:.0} N/m (3.2 Hz with the vehicle's occupant), at the vehicle cushion's damping ratio zeta_h = {zeta_h:.3}. The ride validation (Tables 4-2..4-5) and the floor tables keep the stiffer vehicle cushion of the z_h = 6.1 Hz mode (f_h calibrated): the two cushions are the thesis's resolution of its own Table 4-1 / Table 4-2 contradiction (fmu-ride MODAL.md).", sp.m_h, sp.m_s)].into_iter().chain((!seat_check.is_empty()).then(|| format!("Cross-check through the seat FMU's equations: the occupant a from fmu_seat::linear::transmissibility (the Seat FMU's model without friction and end stops) times the floor PSD of the coupled vehicle, against the table's a: {}.", seat_check.join("; ")))).collect(),
    });

    }

    if want("5-5") {
    // Table 5-5: axle suspension k_a = n k_t, c_a by Eq 5.6 with zeta_a of Table 5-5.
    let mut rows = Vec::new();
    let (m2, _) = static_loads(base, seat)?;
    for key in keys("axle")? {
        let mut p = base.clone();
        if let Some(n) = first_number(&key) {
            p.axle_suspension = 1.0;
            p.k_a_z = n * p.k_t_z;
            p.c_a_z = 2.0 * identify::ZETA_AXLE * ((m2 - p.m_w) * p.k_a_z).sqrt();
        }
        rows.extend(rows_a_aw(&key, &th.a_aw(&["sensitivity", "axle", &key])?, &op.platform(&p, seat, speed, class)?, &Axis::TABLE5));
    }
    out.push(Table { id: "5-5", title: format!("Rear-axle suspension (k_a = n k_t, c_a by Eq 5.6 with zeta_a = {}), {common}", identify::ZETA_AXLE), target: true, rows, notes: vec![format!("Eq 5.6 with our static rear-axle load m_2 = {m2:.0} kg (from the statics of the model), m_w = {} kg.", base.m_w)] });

    }

    let star = |p: &RideParams| {
        let ms = p.m_b + p.m_c + p.m_e;
        let x = (p.m_c * p.l_c - p.m_e * p.l_e) / ms;
        (p.l_t + x, p.l_d - x)
    };
    let (la0, ld0) = star(base);
    if want("5-6") {
    // Table 5-6: axle position X_a scaled.
    let mut rows = Vec::new();
    let wb = base.l_d + base.l_t;
    let mut geo = String::from("| case | wheelbase / WB | l_a* / l_a* nominal | l_d* / l_d* nominal |\n|---|---|---|---|\n");
    for key in keys("axle_position")? {
        let mut p = base.clone();
        let f = first_number(&key).ok_or_else(|| format!("axle_position key `{key}` has no factor"))?;
        // X_a read as the axle's distance from the body c.g. (l_t): the only reference point the
        // pitch-plane model has; the rear wheels m_w move with the axle.
        p.l_t *= f;
        let (la, ld) = star(&p);
        geo += &format!("| {key} | {:.3} | {:.3} | {:.3} |\n", (p.l_d + p.l_t) / wb, la / la0, ld / ld0);
        rows.extend(rows_a_aw(&key, &th.a_aw(&["sensitivity", "axle_position", &key])?, &op.platform(&p, seat, speed, class)?, &Axis::TABLE5));
    }
    out.push(Table {
        id: "5-6",
        title: format!("Rear-axle position X_a, {common}"),
        target: true,
        rows,
        notes: vec![format!("Interpretation: X_a (axle from the articulation) is taken as l_t, the axle's distance from the body c.g., since the model has no articulation point. Resulting geometry (the thesis prints 0.87/1.13 WB, 0.71/1.29 l_a*, 0.97/1.03 l_d*):\n\n{geo}")],
    });

    }

    if all && want("5-8") {
    // Tables 5-7/5-8: configurations A (6cyl), B (4cyl rear frame), C (heavier front frame).
    let mut rows = Vec::new();
    let m_d = th.f64(&["vehicle", "6cyl", "m_d"])?;
    // Table 5-7's totals leave the seat and operator out (A: 10750 kg = the Table 4-1 masses).
    let mass = |p: &RideParams, _s: &SeatLinear| p.m_b + p.m_e + p.m_c + p.m_w + m_d;
    let mut cfg = String::from("| configuration | m_tot thesis | m_tot ours | m_1 thesis | m_1 ours | l_a* / A | l_d* / A |\n|---|---|---|---|---|---|---|\n");
    let a_cfg = th.table(&["sensitivity", "configuration", "A"])?;
    let num = |t: &toml::Table, k: &str| t.get(k).and_then(|v| v.as_float()).ok_or_else(|| format!("configuration entry `{k}` missing"));
    for key in keys("configuration")? {
        let t = th.table(&["sensitivity", "configuration", &key])?;
        let (p, s) = match key.as_str() {
            "A" => (base.clone(), seat.clone()),
            "B" => (inp.p4.clone(), inp.s4.clone()),
            _ => {
                // A heavier front frame: the added mass of Table 5-7 (m_tot C - A) on the body,
                // placed so that the static drum load rises by m_1 C - m_1 A (Table 5-7).
                let dm = num(t, "m_tot")? - num(a_cfg, "m_tot")?;
                let dm1 = num(t, "m_1")? - num(a_cfg, "m_1")?;
                let mut p = base.clone();
                let x = dm1 / dm * (p.l_d + p.l_t) - p.l_t; // ahead of the body c.g.
                let shift = dm * x / (p.m_b + dm);
                p.i_b += p.m_b * shift * shift + dm * (x - shift).powi(2);
                p.m_b += dm;
                p.l_d -= shift;
                p.l_t += shift;
                p.l_e += shift;
                p.l_c -= shift;
                (p, seat.clone())
            }
        };
        let (_, drum) = static_loads(&p, &s)?;
        let (la, ld) = star(&p);
        cfg += &format!("| {key} | {} | {:.0} | {} | {:.0} | {:.2} | {:.2} |\n", num(t, "m_tot")?, mass(&p, &s), num(t, "m_1")?, drum + m_d, la / la0, ld / ld0);
        rows.extend(rows_a_aw(&format!("configuration {key}"), &th.a_aw(&["sensitivity", "configuration", &key])?, &op.platform(&p, &s, speed, class)?, &Axis::TABLE5));
    }
    out.push(Table {
        id: "5-8",
        title: format!("Configurations A/B/C of Table 5-7, {common}"),
        target: false,
        rows,
        notes: vec![format!("A = the 6cyl data set; B = the 4cyl data set (its shorter rear frame, Table 4-1); C = A with the added mass of Table 5-7 on the body, placed where it raises the static drum load by the printed amount (the printed drum load grows by more than the added mass, so the mass must sit ahead of the drum axis: an interpretation, the thesis gives no geometry). m_1 = drum mass + static drum-mount load of the model. The thesis's Table 5-8 header gives l_a*, l_d* ratios 1.17/0.89 (B) and 1.45/0.72 (C).\n\n{cfg}")],
    });
    }
    Ok(out)
}
