//! The variable table: the one place a model declares its interface.
//!
//! Each entry carries the FMI metadata (name, causality, variability, unit, range) *and* the
//! accessor functions the adapter uses for get/set dispatch. modelDescription.xml, the
//! documentation page, the GUID, range checks and get/set are all derived from this table, so the
//! interface is written exactly once. Value references are the entry's index in the table, per type.
//! Start values are read through the getter from `M::default()`: the model's default state *is*
//! its start-value declaration.

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Causality {
    Parameter,
    CalculatedParameter,
    Input,
    Output,
    Local,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Variability {
    Constant,
    Fixed,
    Tunable,
    Discrete,
    Continuous,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Initial {
    Exact,
    Approx,
    Calculated,
}

/// How the adapter reaches the value inside the model.
pub enum Access<M> {
    Real { get: fn(&M) -> f64, set: Option<fn(&mut M, f64)> },
    Integer { get: fn(&M) -> i32, set: Option<fn(&mut M, i32)> },
    Boolean { get: fn(&M) -> bool, set: Option<fn(&mut M, bool)> },
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum ScalarType {
    Real,
    Integer,
    Boolean,
}

impl ScalarType {
    pub fn xml_name(self) -> &'static str {
        match self {
            ScalarType::Real => "Real",
            ScalarType::Integer => "Integer",
            ScalarType::Boolean => "Boolean",
        }
    }
}

pub struct Variable<M> {
    pub name: &'static str,
    pub description: &'static str,
    pub causality: Causality,
    pub variability: Variability,
    /// `None`: the standard's default for the causality/variability pair (no attribute written).
    pub initial: Option<Initial>,
    pub unit: Option<&'static str>,
    pub min: Option<f64>,
    pub max: Option<f64>,
    pub access: Access<M>,
}

impl<M> Variable<M> {
    fn new(name: &'static str, description: &'static str, causality: Causality, variability: Variability, access: Access<M>) -> Self {
        Variable {
            name,
            description,
            causality,
            variability,
            initial: None,
            unit: None,
            min: None,
            max: None,
            access,
        }
    }

    /// A real parameter, fixed after initialisation (`causality="parameter" variability="fixed"`).
    pub fn parameter(name: &'static str, description: &'static str, get: fn(&M) -> f64, set: fn(&mut M, f64)) -> Self {
        Self::new(name, description, Causality::Parameter, Variability::Fixed, Access::Real { get, set: Some(set) })
    }

    /// An integer parameter (used for switches: machine, model variant, configuration).
    pub fn integer_parameter(name: &'static str, description: &'static str, get: fn(&M) -> i32, set: fn(&mut M, i32)) -> Self {
        Self::new(name, description, Causality::Parameter, Variability::Fixed, Access::Integer { get, set: Some(set) })
    }

    /// A boolean parameter.
    pub fn boolean_parameter(name: &'static str, description: &'static str, get: fn(&M) -> bool, set: fn(&mut M, bool)) -> Self {
        Self::new(name, description, Causality::Parameter, Variability::Fixed, Access::Boolean { get, set: Some(set) })
    }

    /// A continuous real input.
    pub fn input(name: &'static str, description: &'static str, get: fn(&M) -> f64, set: fn(&mut M, f64)) -> Self {
        Self::new(name, description, Causality::Input, Variability::Continuous, Access::Real { get, set: Some(set) })
    }

    /// A continuous real output (its dependencies on inputs are measured: [`crate::structure`]).
    pub fn output(name: &'static str, description: &'static str, get: fn(&M) -> f64) -> Self {
        Self::new(name, description, Causality::Output, Variability::Continuous, Access::Real { get, set: None })
    }

    /// A discrete integer output (phase, regime codes).
    pub fn integer_output(name: &'static str, description: &'static str, get: fn(&M) -> i32) -> Self {
        Self::new(name, description, Causality::Output, Variability::Discrete, Access::Integer { get, set: None })
    }

    /// A discrete boolean output (contact flags).
    pub fn boolean_output(name: &'static str, description: &'static str, get: fn(&M) -> bool) -> Self {
        Self::new(name, description, Causality::Output, Variability::Discrete, Access::Boolean { get, set: None })
    }

    /// A value computed from parameters at initialisation (`causality="calculatedParameter"`).
    pub fn calculated_parameter(name: &'static str, description: &'static str, get: fn(&M) -> f64) -> Self {
        Self::new(name, description, Causality::CalculatedParameter, Variability::Fixed, Access::Real { get, set: None })
    }

    /// May be changed between steps (`variability="tunable"`).
    pub fn tunable(mut self) -> Self {
        self.variability = Variability::Tunable;
        self
    }

    pub fn unit(mut self, unit: &'static str) -> Self {
        self.unit = Some(unit);
        self
    }

    pub fn min(mut self, min: f64) -> Self {
        self.min = Some(min);
        self
    }

    pub fn max(mut self, max: f64) -> Self {
        self.max = Some(max);
        self
    }

    pub fn range(self, min: f64, max: f64) -> Self {
        self.min(min).max(max)
    }

    pub fn scalar_type(&self) -> ScalarType {
        match self.access {
            Access::Real { .. } => ScalarType::Real,
            Access::Integer { .. } => ScalarType::Integer,
            Access::Boolean { .. } => ScalarType::Boolean,
        }
    }

    pub fn is_settable(&self) -> bool {
        match self.access {
            Access::Real { set, .. } => set.is_some(),
            Access::Integer { set, .. } => set.is_some(),
            Access::Boolean { set, .. } => set.is_some(),
        }
    }

    /// The `initial` attribute in effect (explicit or the standard's default).
    pub fn effective_initial(&self) -> Option<Initial> {
        if self.initial.is_some() {
            return self.initial;
        }
        match (self.causality, self.variability) {
            (Causality::Parameter, _) => Some(Initial::Exact),
            (Causality::CalculatedParameter, _) => Some(Initial::Calculated),
            (Causality::Output, Variability::Constant) | (Causality::Local, Variability::Constant) => Some(Initial::Exact),
            (Causality::Output, _) | (Causality::Local, _) => Some(Initial::Calculated),
            (Causality::Input, _) => None,
        }
    }

    /// Whether modelDescription.xml must (and may) carry a start value.
    pub fn has_start(&self) -> bool {
        self.causality == Causality::Input || matches!(self.effective_initial(), Some(Initial::Exact | Initial::Approx))
    }

    /// The value as f64 (booleans 0/1), for documentation, range reports and start values.
    pub fn value_f64(&self, model: &M) -> f64 {
        match self.access {
            Access::Real { get, .. } => get(model),
            Access::Integer { get, .. } => get(model) as f64,
            Access::Boolean { get, .. } => get(model) as i32 as f64,
        }
    }

    /// "[min, max]" in words, for error messages.
    pub fn range_text(&self) -> String {
        let lo = self.min.map_or("-inf".to_string(), |v| format!("{v}"));
        let hi = self.max.map_or("+inf".to_string(), |v| format!("{v}"));
        format!("[{lo}, {hi}]")
    }

    /// Checks a value against the declared range; the error names the variable and the range.
    pub fn check_range(&self, value: f64) -> Result<(), String> {
        if value.is_nan() || value.is_infinite() {
            return Err(format!("{} = {value} is not a finite number (allowed range {})", self.name, self.range_text()));
        }
        if self.min.is_some_and(|lo| value < lo) || self.max.is_some_and(|hi| value > hi) {
            return Err(format!("{} = {value} is outside the allowed range {}{}", self.name, self.range_text(), self.unit.map_or(String::new(), |u| format!(" {u}"))));
        }
        Ok(())
    }
}
