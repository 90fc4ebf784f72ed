//! Built-in signal sources: pseudo-components that only have outputs, evaluated by the master
//! at each communication point with their exact time derivative (used for input extrapolation).
//! Each source has the outputs `y` and `dy` (= dy/dt).

use serde::Deserialize;

#[derive(Debug, Clone, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum SignalSpec {
    /// y = offset + amplitude sin(2 pi frequency (t - delay) + phase) for t >= delay, else offset + amplitude sin(phase).
    Sine {
        amplitude: f64,
        /// Hz
        frequency: f64,
        #[serde(default)]
        phase: f64,
        #[serde(default)]
        offset: f64,
        /// s
        #[serde(default)]
        delay: f64,
        unit: Option<String>,
    },
    /// y = offset + slope t
    Ramp {
        slope: f64,
        #[serde(default)]
        offset: f64,
        unit: Option<String>,
    },
    Constant { value: f64, unit: Option<String> },
}

impl SignalSpec {
    /// The outputs: (name, unit).
    pub fn ports(&self) -> Vec<(String, Option<String>)> {
        let unit = match self {
            SignalSpec::Sine { unit, .. } | SignalSpec::Ramp { unit, .. } | SignalSpec::Constant { unit, .. } => unit.clone(),
        };
        let rate = unit.as_ref().map(|u| format!("{u}/s"));
        vec![("y".into(), unit), ("dy".into(), rate)]
    }

    /// Checks the numbers; the message names the parameter.
    pub fn check(&self, name: &str) -> Result<(), String> {
        let finite = |what: &str, v: f64| if v.is_finite() { Ok(()) } else { Err(format!("signal '{name}': {what} = {v} must be finite")) };
        match *self {
            SignalSpec::Sine { amplitude, frequency, phase, offset, delay, .. } => {
                finite("amplitude", amplitude)?;
                finite("phase", phase)?;
                finite("offset", offset)?;
                finite("delay", delay)?;
                if !(frequency.is_finite() && frequency >= 0.0) {
                    return Err(format!("signal '{name}': frequency = {frequency} Hz must be finite and >= 0"));
                }
                Ok(())
            }
            SignalSpec::Ramp { slope, offset, .. } => finite("slope", slope).and(finite("offset", offset)),
            SignalSpec::Constant { value, .. } => finite("value", value),
        }
    }

    /// (y, dy/dt, d2y/dt2) at time t.
    pub fn evaluate(&self, t: f64) -> [f64; 3] {
        match *self {
            SignalSpec::Sine { amplitude, frequency, phase, offset, delay, .. } => {
                let w = 2.0 * std::f64::consts::PI * frequency;
                if t < delay {
                    return [offset + amplitude * phase.sin(), 0.0, 0.0];
                }
                let a = w * (t - delay) + phase;
                [offset + amplitude * a.sin(), amplitude * w * a.cos(), -amplitude * w * w * a.sin()]
            }
            SignalSpec::Ramp { slope, offset, .. } => [offset + slope * t, slope, 0.0],
            SignalSpec::Constant { value, .. } => [value, 0.0, 0.0],
        }
    }
}
