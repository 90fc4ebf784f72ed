//! The dependencies of ModelStructure (Outputs, InitialUnknowns), measured on the model itself.
//!
//! A hand-written list goes stale: Ride.fmu once declared floor.z independent of every input at
//! initialisation, although its static equilibrium moves with drum.z, rear.z, seat.force and
//! engine.moment, and a master that believed it coupled the seat to a floor computed before the
//! terrain arrived. So the adapter perturbs each input, through the variable table's own
//! accessors, and records which unknowns move:
//! - InitialUnknowns: the input is set before `initialize` (initialisation mode);
//! - Outputs (direct feedthrough at a communication point): the input is set after `initialize`,
//!   after [`STEPS`] steps of `DEFAULT_STEP`, and after as many with every input moved by its
//!   scale (away from rest), and the outputs are read without a step.
//!
//! A declaration holds for every parameter value, so this is done in every combination of the
//! discrete parameters (Boolean, and Integer with a declared range of at most [`MAX_SPAN`] + 1
//! values; combinations whose `initialize` fails are not models), other parameters at their
//! start values. Each input moves from its start value x0 by +-1e-3, +-1 and +-1e3 times
//! max(1, |x0|), within its declared range: the small steps see smooth dependencies, the large
//! ones thresholds (contact flags). Any change of an unknown, however small, is a dependency,
//! so a declared independence was observed in every probe; what no probe reaches (a regime
//! only a long simulation enters) cannot be seen, which is why the large steps are included.

use crate::model::Model;
use crate::variable::{Access, Causality, Variable};

/// Steps before the second probe of direct feedthrough (away from the initial rest state).
pub const STEPS: usize = 100;
/// Integer parameters with more values than this + 1 (seeds, counts) keep their start value.
pub const MAX_SPAN: i64 = 32;
/// More combinations of discrete parameters than this is refused: the table would need a
/// different way of saying which switches matter.
pub const MAX_CONFIGURATIONS: usize = 1024;

/// Dependencies per variable (index in the table), as sorted indices of inputs in the table.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct Structure {
    /// Outputs: the inputs each depends on directly at a communication point.
    pub direct: Vec<Vec<usize>>,
    /// Outputs and calculated parameters: the inputs that move them when set in initialisation
    /// mode (the adapter initialises again before such a read, so this is not a superset of
    /// `direct`: a seat force at rest is zero whatever the floor, though it feeds through later).
    pub initial: Vec<Vec<usize>>,
}

fn set_value<M>(v: &Variable<M>, m: &mut M, x: f64) {
    match v.access {
        Access::Real { set: Some(set), .. } => set(m, x),
        Access::Integer { set: Some(set), .. } => set(m, x as i32),
        Access::Boolean { set: Some(set), .. } => set(m, x != 0.0),
        _ => {}
    }
}

fn same(a: f64, b: f64) -> bool {
    a == b || (a.is_nan() && b.is_nan())
}

/// The values input `v` is moved to from `x0`, within its declared range.
fn perturbations<M>(v: &Variable<M>, x0: f64) -> Vec<f64> {
    let candidates: Vec<f64> = match v.access {
        Access::Boolean { .. } => vec![if x0 != 0.0 { 0.0 } else { 1.0 }],
        Access::Integer { .. } => [1.0, 1000.0].iter().flat_map(|d| [x0 + d, x0 - d]).collect(),
        Access::Real { .. } => {
            let scale = x0.abs().max(1.0);
            [1e-3, 1.0, 1e3].iter().flat_map(|f| [x0 + f * scale, x0 - f * scale]).collect()
        }
    };
    let mut out: Vec<f64> = Vec::new();
    for x in candidates {
        let x = x.clamp(v.min.unwrap_or(f64::NEG_INFINITY), v.max.unwrap_or(f64::INFINITY));
        if x.is_finite() && !same(x, x0) && !out.iter().any(|&y| same(x, y)) {
            out.push(x);
        }
    }
    out
}

/// Every combination of the discrete parameters, from the start values.
fn configurations<M: Model>(variables: &[Variable<M>]) -> Result<Vec<M>, String> {
    let mut configs = vec![M::default()];
    let mut switches = Vec::new();
    for v in variables.iter().filter(|v| v.causality == Causality::Parameter && v.is_settable()) {
        let values: Vec<f64> = match (&v.access, v.min, v.max) {
            (Access::Boolean { .. }, _, _) => vec![0.0, 1.0],
            (Access::Integer { .. }, Some(lo), Some(hi)) if hi >= lo && (hi - lo) as i64 <= MAX_SPAN => (lo as i64..=hi as i64).map(|i| i as f64).collect(),
            _ => continue,
        };
        switches.push(v.name);
        configs = configs
            .iter()
            .flat_map(|c| {
                values.iter().map(move |&x| {
                    let mut m = c.clone();
                    set_value(v, &mut m, x);
                    m
                })
            })
            .collect();
        if configs.len() > MAX_CONFIGURATIONS {
            return Err(format!("{}: the discrete parameters {} have more than {MAX_CONFIGURATIONS} combinations to derive the ModelStructure from", M::NAME, switches.join(", ")));
        }
    }
    Ok(configs)
}

/// Adds input `j` to `deps[k]` for every unknown `k` whose value in `after` differs from `before`.
fn record<M>(variables: &[Variable<M>], unknowns: &[usize], before: &[f64], after: &M, j: usize, deps: &mut [Vec<usize>]) {
    for (&k, &x0) in unknowns.iter().zip(before) {
        if !same(variables[k].value_f64(after), x0) && !deps[k].contains(&j) {
            deps[k].push(j);
        }
    }
}

/// Derives the Outputs and InitialUnknowns dependencies of `M` (see the module documentation).
pub fn derive<M: Model>(variables: &[Variable<M>]) -> Result<Structure, String> {
    let n = variables.len();
    let mut s = Structure { direct: vec![Vec::new(); n], initial: vec![Vec::new(); n] };
    let inputs: Vec<usize> = (0..n).filter(|&i| variables[i].causality == Causality::Input && variables[i].is_settable()).collect();
    if inputs.is_empty() {
        return Ok(s);
    }
    let outputs: Vec<usize> = (0..n).filter(|&i| variables[i].causality == Causality::Output).collect();
    let initial_unknowns: Vec<usize> = (0..n).filter(|&i| matches!(variables[i].causality, Causality::Output | Causality::CalculatedParameter)).collect();
    let values = |m: &M, which: &[usize]| -> Vec<f64> { which.iter().map(|&k| variables[k].value_f64(m)).collect() };
    let mut models = 0;
    for config in configurations(variables)? {
        let mut start = config.clone();
        if start.initialize(0.0).is_err() {
            continue;
        }
        models += 1;
        let before = values(&start, &initial_unknowns);
        for &j in &inputs {
            for x in perturbations(&variables[j], variables[j].value_f64(&config)) {
                let mut m = config.clone();
                set_value(&variables[j], &mut m, x);
                if m.initialize(0.0).is_ok() {
                    record(variables, &initial_unknowns, &before, &m, j, &mut s.initial);
                }
            }
        }
        // Direct feedthrough at rest, after steps at rest, and after steps with every input moved
        // (away from equilibrium: stick, contact and other states rest does not show).
        let mut moved = start.clone();
        for &j in &inputs {
            let v = &variables[j];
            let x0 = v.value_f64(&moved);
            if let Some(&x) = perturbations(v, x0).iter().filter(|x| (*x - x0).abs() <= x0.abs().max(1.0)).max_by(|a, b| (*a - x0).abs().total_cmp(&(*b - x0).abs())) {
                set_value(v, &mut moved, x);
            }
        }
        let mut points = vec![start.clone()];
        for mut m in [start, moved] {
            if (0..STEPS).all(|i| m.do_step(i as f64 * M::DEFAULT_STEP, M::DEFAULT_STEP).is_ok()) {
                points.push(m);
            }
        }
        for point in &points {
            let before = values(point, &outputs);
            for &j in &inputs {
                for x in perturbations(&variables[j], variables[j].value_f64(point)) {
                    let mut m = point.clone();
                    set_value(&variables[j], &mut m, x);
                    record(variables, &outputs, &before, &m, j, &mut s.direct);
                }
            }
        }
    }
    if models == 0 {
        return Err(format!("{}: no combination of the discrete parameters initialises, so the ModelStructure cannot be derived", M::NAME));
    }
    for deps in s.direct.iter_mut().chain(s.initial.iter_mut()) {
        deps.sort_unstable();
    }
    Ok(s)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::model::StepError;
    use serde::{Deserialize, Serialize};

    /// y = gain u (direct); z: equilibrium u / k set at initialisation, then a state; flag: a
    /// threshold on u far from the start value; w: depends on v only when `mode` is 1.
    #[derive(Debug, Clone, Default, Serialize, Deserialize)]
    struct Probe {
        mode: i32,
        u: f64,
        v: f64,
        z: f64,
        w: f64,
    }

    impl Model for Probe {
        const NAME: &'static str = "Probe";
        const DESCRIPTION: &'static str = "";
        const DOCUMENTATION: &'static str = "";
        fn variables() -> Vec<Variable<Self>> {
            type V = Variable<Probe>;
            vec![
                V::integer_parameter("mode", "", |m| m.mode, |m, x| m.mode = x).range(0.0, 1.0),
                V::input("u", "", |m| m.u, |m, x| m.u = x),
                V::input("v", "", |m| m.v, |m, x| m.v = x).range(-10.0, 10.0),
                V::output("y", "", |m| 2.0 * m.u),
                V::output("z", "", |m| m.z),
                V::boolean_output("flag", "", |m| m.u > 500.0),
                V::output("w", "", |m| m.w),
                V::output("still", "", |_| 1.0),
                V::calculated_parameter("half", "", |m| 0.5 * m.mode as f64),
            ]
        }
        fn initialize(&mut self, _t: f64) -> Result<(), String> {
            self.z = self.u / 4.0;
            self.w = if self.mode == 1 { self.v } else { 0.0 };
            Ok(())
        }
        fn do_step(&mut self, _t: f64, h: f64) -> Result<(), StepError> {
            self.z += h * (self.u - self.z);
            Ok(())
        }
    }

    #[test]
    fn dependencies_are_those_the_model_shows() {
        let vars = Probe::variables();
        let s = derive(&vars).unwrap();
        let (u, v) = (1, 2);
        // y and flag directly (flag only through the large steps), z only at initialisation,
        // w only in mode 1, which is not the start value.
        assert_eq!(s.direct[3..8], [vec![u], vec![], vec![u], vec![], vec![]]);
        assert_eq!(s.initial[3..9], [vec![u], vec![u], vec![u], vec![v], vec![], vec![]]);
    }

    #[test]
    fn perturbations_stay_in_the_range() {
        let vars = Probe::variables();
        assert_eq!(perturbations(&vars[2], 0.0), [1e-3, -1e-3, 1.0, -1.0, 10.0, -10.0]);
        assert_eq!(perturbations(&vars[0], 0.0), [1.0]);
        assert_eq!(perturbations(&vars[5], 0.0), [1.0]);
    }
}
