//! The compaction model as an FMI 2.0 co-simulation model: its variable table and step.

use crate::engine::{Engine, F, Mode, P, Phase, S, VD, YD};
use crate::params::{Data, Params, PhaseRule, Soil, UnloadingLaw};
use crate::regime::Regime;
use crate::strip::Rolling;
use fmi2_slave::{Model, StepError, Variable};
use serde::{Deserialize, Serialize};
use std::sync::OnceLock;

fn data() -> &'static Data {
    static DATA: OnceLock<Data> = OnceLock::new();
    // The compiled-in data file is checked by the tests (tests/params.rs); it cannot fail at run time.
    DATA.get_or_init(|| Data::load().expect("compiled-in data/compaction.toml parses"))
}

/// Outputs frozen at the end of the last step (or at initialisation), so that none of them depends
/// directly on an input set afterwards: drum.a and the mount force use the inputs held over the step.
#[derive(Debug, Clone, Default, Serialize, Deserialize)]
struct Outputs {
    z: f64,
    v: f64,
    a: f64,
    mount_force: f64,
    vib_force: f64,
}

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct CompactionFmu {
    /// 0 stand-alone (frame m_1 - m_d on the mounts inside), 1 coupled (mount force from the ride FMU).
    pub mode: i32,
    /// Soil plasticity parameter eps (Eq 2.27); k_sp, k_se from Table 4-6 / the section 5.3 relation.
    pub eps: f64,
    /// false: use soil_k_sp, soil_k_se as given instead of eps.
    pub soil_from_eps: bool,
    pub soil: Soil,
    pub machine: crate::params::Machine,
    pub numerics: crate::params::Numerics,
    /// 0 plastic-flow phase rule, 1 the thesis's drum-velocity rule (default).
    pub phase_rule: i32,
    /// 0 the thesis's Eq 2.39 anchored at static equilibrium, 1 continuous (see documentation).
    pub unloading_law: i32,
    /// Report drum.z, drum.v relative to the ground line that follows the mean plastic sinkage.
    pub ground_following: bool,
    /// 0 the stationary soil column of the thesis, 1 the rolling drum over a soil strip (default).
    pub soil_model: i32,
    pub rolling: Rolling,
    /// Inputs.
    pub f_v_in: f64,
    pub mount_force_in: f64,
    pub speed_in: f64,
    engine: Engine,
    out: Outputs,
}

impl Default for CompactionFmu {
    fn default() -> Self {
        let d = data();
        let eps = 0.72;
        let p = d.params(eps).expect("baseline eps = 0.72 is valid");
        let engine = Engine::new(p, Mode::StandAlone, p.machine.f_v, 0.0).expect("baseline parameters are valid");
        let mut m = CompactionFmu {
            mode: 0,
            eps,
            soil_from_eps: true,
            soil: p.soil,
            machine: p.machine,
            numerics: p.numerics,
            // Off by default: coupled to Ride.fmu the moving ground line acts inside the
            // drum-mount feedback loop and destabilised the 7-DOF vehicle (measured, harness/tests/compaction_vehicle.rs).
            ground_following: false,
            phase_rule: 1,
            unloading_law: UNLOADING_DEFAULT,
            soil_model: 1,
            rolling: d.rolling,
            f_v_in: p.machine.f_v,
            mount_force_in: 0.0,
            speed_in: d.speed,
            engine,
            out: Outputs::default(),
        };
        m.engine = m.build_engine(0.0).expect("the default parameters are valid");
        m.freeze_outputs();
        m
    }
}

impl CompactionFmu {
    /// Parameters in effect (eps resolved to stiffnesses unless overridden).
    pub fn resolved(&self) -> Result<Params, String> {
        let mode_ok = self.mode == 0 || self.mode == 1;
        if !mode_ok {
            return Err(format!("mode = {} is not allowed (0 = stand-alone, 1 = coupled)", self.mode));
        }
        let soil = if self.soil_from_eps { data().soils.soil(self.eps).map_err(|e| e.to_string())? } else { self.soil };
        let rule = match self.phase_rule {
            0 => PhaseRule::PlasticFlow,
            1 => PhaseRule::DrumVelocity,
            r => return Err(format!("phase_rule = {r} is not allowed (0 = plastic flow, 1 = thesis drum-velocity rule)")),
        };
        let unloading = match self.unloading_law {
            0 => UnloadingLaw::Anchored,
            1 => UnloadingLaw::Continuous,
            r => return Err(format!("unloading_law = {r} is not allowed (0 = Eq 2.39 anchored at static equilibrium, 1 = continuous)")),
        };
        let p = Params { machine: self.machine, soil, numerics: self.numerics, rule, unloading };
        p.validate().map_err(|e| e.to_string())?;
        Ok(p)
    }

    /// The engine for the parameters: stationary, or rolling on a strip whose untouched soil is the
    /// compaction path's soil of plasticity `eps`.
    fn build_engine(&self, t0: f64) -> Result<Engine, String> {
        let mut p = self.resolved()?;
        match self.soil_model {
            0 => Engine::new(p, self.mode_enum(), self.f_v_in, t0),
            1 => {
                if !self.soil_from_eps {
                    return Err("soil.from_eps = false is only allowed with soil.model = 0: the rolling drum's soil follows the compaction path".into());
                }
                let kappa0 = self.rolling.path.kappa_of_eps(self.eps, p.soil.c_se).map_err(|e| e.to_string())?;
                p.soil = self.rolling.path.soil(kappa0, p.soil.c_se);
                Engine::new(p, self.mode_enum(), self.f_v_in, t0)?.rolling(self.rolling, kappa0, self.speed_in)
            }
            m => Err(format!("soil.model = {m} is not allowed (0 = stationary soil column, 1 = rolling drum over a soil strip)")),
        }
    }

    fn strip_value(&self, f: impl Fn(&Engine, &crate::strip::Strip) -> f64) -> f64 {
        self.engine.strip.as_ref().map_or(0.0, |s| f(&self.engine, s))
    }

    fn mode_enum(&self) -> Mode {
        if self.mode == 1 { Mode::Coupled } else { Mode::StandAlone }
    }

    fn freeze_outputs(&mut self) {
        let e = &self.engine;
        let (gz, gv) = if self.ground_following { (e.ground, e.ground_rate) } else { (0.0, 0.0) };
        let w = 2.0 * std::f64::consts::PI * e.f_v;
        self.out = Outputs {
            z: e.x[YD] - gz,
            v: e.x[VD] - gv,
            a: e.accel(),
            mount_force: e.mount_force_total(),
            vib_force: -e.params.machine.eccentric_moment * w * w * e.phi.sin(),
        };
    }

    pub fn engine(&self) -> &Engine {
        &self.engine
    }

    pub fn regime(&self) -> Regime {
        self.engine.regime
    }

    fn plastic_per_cycle(&self) -> f64 {
        self.engine.cycles.last().map_or(0.0, |c| c.dp)
    }
}

/// The FMU's start value of `unloading_law`, the code of [`UnloadingLaw::default`].
const UNLOADING_DEFAULT: i32 = match UnloadingLaw::DEFAULT {
    UnloadingLaw::Anchored => 0,
    UnloadingLaw::Continuous => 1,
};

const DOCUMENTATION: &str = include_str!("../DOCUMENTATION.md");

impl Model for CompactionFmu {
    const NAME: &'static str = "Compaction";
    const DESCRIPTION: &'static str = "Vibratory drum on elasto-plastic soil (thesis section 2.3, Table 4-6): loading, unloading and drum-hop phases located as events";
    const DOCUMENTATION: &'static str = DOCUMENTATION;
    const DEFAULT_STEP: f64 = 1e-3;
    const DEFAULT_STOP: f64 = 2.0;

    fn variables() -> Vec<Variable<Self>> {
        type V = Variable<CompactionFmu>;
        vec![
            V::integer_parameter("mode", "0 = stand-alone: the sprung frame m_1 - m_d on the mounts k_d, c_d is inside this FMU; 1 = coupled: mount.force comes from the ride FMU", |m| m.mode, |m, v| m.mode = v).range(0.0, 1.0),
            V::parameter("eps", "Soil plasticity parameter eps = k_sp/(k_sp+k_se) (Eq 2.27); Table 4-6 soils at 0.34, 0.72, 0.87, interpolated between (see documentation)", |m| m.eps, |m, v| m.eps = v).range(0.05, 0.97),
            V::boolean_parameter("soil.from_eps", "true: k_sp, k_se from eps; false: soil.k_sp and soil.k_se as given", |m| m.soil_from_eps, |m, v| m.soil_from_eps = v),
            V::parameter("soil.k_sp", "Plastic soil stiffness k_sp (used when soil.from_eps = false)", |m| m.soil.k_sp, |m, v| m.soil.k_sp = v).unit("N/m").range(1e4, 1e10),
            V::parameter("soil.k_se", "Elastic soil stiffness k_se (used when soil.from_eps = false)", |m| m.soil.k_se, |m, v| m.soil.k_se = v).unit("N/m").range(1e4, 1e10),
            V::parameter("soil.c_se", "Soil damping c_se (Table 4-6)", |m| m.soil.c_se, |m, v| m.soil.c_se = v).unit("N.s/m").range(1.0, 1e8),
            V::parameter("m_1", "Drum static load m_1 (drum + sprung frame share), Table 4-6", |m| m.machine.m_1, |m, v| m.machine.m_1 = v).unit("kg").range(100.0, 1e5),
            V::parameter("m_d", "Drum (unsprung) mass m_d, Table 4-1; must not exceed m_1", |m| m.machine.m_d, |m, v| m.machine.m_d = v).unit("kg").range(10.0, 1e5),
            V::parameter("k_d", "Drum-mount stiffness k_d^z (stand-alone mode), Table 4-1", |m| m.machine.k_d, |m, v| m.machine.k_d = v).unit("N/m").range(1e3, 1e10),
            V::parameter("c_d", "Drum-mount damping c_d^z (stand-alone mode), Table 4-1", |m| m.machine.c_d, |m, v| m.machine.c_d = v).unit("N.s/m").range(0.0, 1e8),
            V::parameter("vibrator.eccentric_moment", "Eccentric moment m_v e (5.7 kg m, section 4.6)", |m| m.machine.eccentric_moment, |m, v| m.machine.eccentric_moment = v).unit("kg.m").range(0.0, 100.0),
            V::parameter("g", "Gravitational acceleration", |m| m.machine.g, |m, v| m.machine.g = v).unit("m/s2").range(9.0, 10.5),
            V::integer_parameter("phase_rule", "0 = plastic-flow rule (loading while p' >= 0; only with unloading_law = 1), 1 = the thesis's rule (loading while the drum moves down; default)", |m| m.phase_rule, |m, v| m.phase_rule = v).range(0.0, 1.0),
            V::integer_parameter("unloading_law", "0 = Eq 2.39 as printed: the unloading spring anchored at static equilibrium and the loading spring at the initial surface (closed loop, force jump at the loading-to-unloading switch); 1 = continuous: unloading starts where loading left the plastic deformation (no force jump, the stationary drum sinks). See documentation", |m| m.unloading_law, |m, v| m.unloading_law = v).range(0.0, 1.0),
            V::boolean_parameter("drum.ground_following", "true: drum.z, drum.v relative to a ground line following the drum's mean sinkage (a rolling drum leaves its plastic set behind; the oscillation is kept in full); false: relative to the initial static equilibrium", |m| m.ground_following, |m, v| m.ground_following = v),
            V::parameter("numerics.samples_per_cycle", "Event-detection samples per vibrator cycle (solver resolution, not physics)", |m| m.numerics.samples_per_cycle, |m, v| m.numerics.samples_per_cycle = v).range(8.0, 1e5),
            V::parameter("numerics.event_tolerance", "Event-time tolerance as a fraction of the vibrator period", |m| m.numerics.event_tolerance, |m, v| m.numerics.event_tolerance = v).range(1e-15, 1e-3),
            V::calculated_parameter("soil.delta_stat", "Static soil deflection m_1 g / k_s* (Eq 2.25)", |m| m.engine.params.delta_stat()).unit("m"),
            V::calculated_parameter("soil.k_sp_used", "k_sp in effect", |m| m.engine.params.soil.k_sp).unit("N/m"),
            V::calculated_parameter("soil.k_se_used", "k_se in effect", |m| m.engine.params.soil.k_se).unit("N/m"),
            V::integer_parameter("soil.model", "0 = the stationary soil column of the thesis (section 2.3); 1 = the rolling drum over a soil strip (default): cells along the path keep their plastic set and compaction state, the drum stands on the mean of its contact patch (see documentation)", |m| m.soil_model, |m, v| m.soil_model = v).range(0.0, 1.0),
            V::parameter("drum.radius", "Rolling: drum radius R (static contact half-length sqrt(2 R delta_stat))", |m| m.rolling.radius, |m, v| m.rolling.radius = v).unit("m").range(0.1, 5.0),
            V::parameter("drum.width", "Rolling: drum width B (line-load output only; the Table 4-6 stiffnesses are per drum)", |m| m.rolling.width, |m, v| m.rolling.width = v).unit("m").range(0.1, 10.0),
            V::parameter("soil.layer", "Rolling: thickness of the compacted lift; plastic strain = plastic set / layer", |m| m.rolling.layer, |m, v| m.rolling.layer = v).unit("m").range(0.01, 10.0),
            V::parameter("strip.cell", "Rolling: cell length along the path (resolution, not physics)", |m| m.rolling.cell, |m, v| m.rolling.cell = v).unit("m").range(1e-3, 0.5),
            V::parameter("strip.window", "Rolling: cells are kept within this distance of the drum (memory bound); farther ones are forgotten", |m| m.rolling.window, |m, v| m.rolling.window = v).unit("m").range(1.0, 1e4),
            V::parameter("compaction.kappa_medium", "Rolling: accumulated plastic strain at which the soil is Table 4-6's medium-dense soil (eps 0.72); the loose soil (0.34) is at 0", |m| m.rolling.path.points[1].0, |m, v| m.rolling.path.points[1].0 = v).range(1e-4, 10.0),
            V::parameter("compaction.kappa_dense", "Rolling: accumulated plastic strain at which the soil is Table 4-6's dense soil (eps 0.87); stiffer soils are not reached", |m| m.rolling.path.points[2].0, |m, v| m.rolling.path.points[2].0 = v).range(1e-4, 10.0),
            V::input("travel.speed", "Rolling: travel speed of the drum along the strip, signed (forward positive, reverse negative)", |m| m.speed_in, |m, v| m.speed_in = v).unit("m/s").range(-5.0, 5.0),
            V::input("vibrator.frequency", "Vibrator frequency f_v; the phase is integrated (phi' = 2 pi f_v), so a change gives no phase jump", |m| m.f_v_in, |m, v| m.f_v_in = v).unit("Hz").range(1.0, 200.0),
            V::input("mount.force", "Coupled mode: dynamic part of the vertical force the drum mounts exert on the drum (ride FMU drum_mount.force), positive up; the static frame weight (m_1 - m_d) g is added here. Ignored stand-alone", |m| m.mount_force_in, |m, v| m.mount_force_in = v).unit("N").range(-1e8, 1e8),
            V::output("drum.z", "Drum elevation relative to its static-equilibrium position (see drum.ground_following), positive up", |m| m.out.z).unit("m"),
            V::output("drum.v", "Rate of drum.z", |m| m.out.v).unit("m/s"),
            V::output("drum.a", "Drum acceleration (inputs held over the last step)", |m| m.out.a).unit("m/s2"),
            V::output("drum.z_surface0", "Drum elevation relative to the initial soil surface (negative: below it; includes all plastic sinkage)", |m| -m.engine.depth()).unit("m"),
            V::output("soil.deflection", "Soil deflection under the drum from the surface the current impact started on, plus the static plastic set (thesis section 4.7 'soil deflection'), positive down", |m| m.engine.deflection()).unit("m"),
            V::output("soil.force", "Total soil force F_sTot = F_s + m_1 g (Eq 2.26), compressive positive; 0 in drum hop", |m| m.engine.x[F]).unit("N"),
            V::output("soil.elastic", "Elastic soil deformation z_se, compression positive", |m| m.engine.x[S]).unit("m"),
            V::output("soil.plastic", "Accumulated plastic soil deformation (from the initial surface, incl. the static share m_1 g / k_sp), compression positive", |m| m.engine.x[P]).unit("m"),
            V::output("soil.surface_z", "Elevation of the soil surface under the drum relative to the initial surface (follows the drum in contact)", |m| -(m.engine.x[P] + m.engine.x[S])).unit("m"),
            V::output("soil.plastic_per_cycle", "Plastic deformation added during the last completed vibrator cycle", |m| m.plastic_per_cycle()).unit("m"),
            V::output("mount.force_total", "Total vertical force of the drum mounts on the drum, positive up (incl. -(m_1 - m_d) g)", |m| m.out.mount_force).unit("N"),
            V::output("vibrator.force", "Vertical vibrator force on the drum, positive up: -m_v e w^2 sin(phi) (Eq 2.24, thesis F(t) acts downward)", |m| m.out.vib_force).unit("N"),
            V::output("vibrator.phase", "Vibrator phase phi in [0, 2 pi)", |m| m.engine.phi).unit("rad"),
            V::output("drum.x", "Rolling: drum position along the strip", |m| m.strip_value(|_, s| s.x)).unit("m"),
            V::output("soil.rut_depth", "Rolling: plastic set of the soil just behind the contact patch (the rut the drum leaves), positive down", |m| m.strip_value(|e, s| s.rut_behind(e.half_patch, e.speed))).unit("m"),
            V::output("soil.compaction", "Rolling: accumulated plastic strain (compaction state) of the soil under the contact patch", |m| m.strip_value(|e, s| s.patch(e.half_patch).kappa)),
            V::output("soil.eps", "Plasticity parameter eps = k_sp/(k_sp+k_se) of the soil in effect under the drum", |m| m.engine.params.soil.eps()),
            V::output("soil.contact_length", "Rolling: static contact-patch length 2 sqrt(2 R delta_stat) of the soil in effect", |m| 2.0 * m.engine.half_patch).unit("m"),
            V::output("soil.line_load", "Rolling: soil force per drum width F_sTot / B (the roller makers' linear load)", |m| m.strip_value(|e, s| e.x[F] / s.geo.width)).unit("N/m"),
            V::output("ccc.cmv", "Compaction Meter Value CMV = 300 A(2 f_v) / A(f_v) of the drum's vertical acceleration over the last two vibrator cycles (Geodynamik, Thurner & Sandstroem; see documentation)", |m| m.engine.ccc.cmv),
            V::output("ccc.rmv", "Resonance Meter Value RMV = A(f_v / 2) / A(f_v) of the drum's vertical acceleration over the last two cycles: large in the double jump (Geodynamik, Adam & Kopf)", |m| m.engine.ccc.rmv),
            V::output("ccc.k_b", "Drum-soil stiffness k_b: secant of the last cycle's force-deflection loop through its turning points (after Anderegg & Kaufmann)", |m| m.engine.ccc.k_b).unit("N/m"),
            V::integer_output("pass", "Rolling: passes begun (1 on the first travel, +1 at every reversal of travel.speed)", |m| m.engine.pass as i32),
            V::integer_output("phase", "Drum-soil phase: 1 loading (plastic flow), 2 unloading (elastic recovery), 3 drum hop (no contact)", |m| m.engine.phase as i32),
            V::boolean_output("contact", "Drum in contact with the soil (phase 1 or 2)", |m| m.engine.phase != Phase::Hop),
            V::integer_output("regime", "From the last 8 vibrator cycles: 0 not yet known, 1 continuous contact, 2 partial uplift, 3 double jump (period 2 cycles; rolling drum: with an f_v/2 line of the soil force >= 0.1 of its f_v line), 4 chaotic", |m| m.regime() as i32),
        ]
    }

    fn initialize(&mut self, start_time: f64) -> Result<(), String> {
        self.engine = self.build_engine(start_time)?;
        self.engine.set_inputs(self.f_v_in, if self.mode == 1 { self.mount_force_in } else { 0.0 })?;
        self.freeze_outputs();
        Ok(())
    }

    fn do_step(&mut self, _time: f64, step: f64) -> Result<(), StepError> {
        let mf = if self.mode == 1 { self.mount_force_in } else { 0.0 };
        self.engine.set_inputs(self.f_v_in, mf).map_err(StepError::Discard)?;
        if self.engine.strip.is_some() {
            self.engine.set_speed(self.speed_in).map_err(StepError::Discard)?;
        }
        self.engine.advance(step).map_err(StepError::Error)?;
        self.freeze_outputs();
        Ok(())
    }
}
