//! Whole-body-vibration figures of recorded accelerations (ISO 2631-1 via the `evaluation`
//! crate), as the thesis reports them: unweighted overall rms (Eq 5.1), weighted rms from band
//! factors (Eqs 5.2-5.4), time-domain weighted rms, MTVV, VDV, crest factor, and the daily
//! exposure A(8) with the Directive 2002/44/EC verdict.

use crate::error::{Error, Result};
use crate::record::Recording;
use evaluation::report::{Config, evaluate_axis};
use evaluation::{Exposure, Verdict, Weighting, a8_multi, eu_verdict_a8};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Range {
    /// 0.5..20 Hz, Tables 4-4/4-5 (transit on the test track).
    Transit,
    /// 0.5..80 Hz, Table 5-1 and ISO 2631-1.
    Operating,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, Deserialize, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Axis {
    X,
    Y,
    Z,
}

/// `[[output.evaluate]]` entries of the system file.
#[derive(Debug, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct EvaluateSpec {
    /// A recorded acceleration, m/s^2 (or rad/s^2 for We).
    pub variable: String,
    /// "Wk" (vertical), "Wd" (horizontal), "We" (rotational), "Wc" (seat-back).
    pub weighting: String,
    #[serde(default = "default_range")]
    pub range: Range,
    /// Seat axis for A(8) (k = 1.4 for x, y; 1.0 for z). Default: z for Wk, x otherwise.
    pub axis: Option<Axis>,
    /// Daily exposure time for A(8) and the EU verdict, h.
    pub exposure_hours: Option<f64>,
}

fn default_range() -> Range {
    Range::Operating
}

#[derive(Debug, Clone, Serialize)]
pub struct Figures {
    pub weighting: String,
    /// Unit of every acceleration figure: m/s2, or rad/s2 for the rotational weighting We.
    pub unit: &'static str,
    pub range_hz: [f64; 2],
    pub sampling_hz: f64,
    pub duration_s: f64,
    /// Unweighted overall rms, Eq 5.1.
    pub a: f64,
    /// Weighted overall rms from one-third-octave band factors, Eqs 5.2-5.4.
    pub a_w: f64,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub a_w_time_domain: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mtvv: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub vdv: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub crest_factor: Option<f64>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub a8: Option<f64>,
    /// Which a_w A(8) was computed from: "a_w_time_domain" (the weighting filter applied to
    /// the record, as ISO 2631-1 section 6 does) or "a_w" (band factors) when there is no
    /// time-domain figure.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub a8_from: Option<&'static str>,
    #[serde(skip_serializing_if = "Option::is_none")]
    pub eu_verdict: Option<String>,
}

fn weighting(name: &str) -> Option<Weighting> {
    match name {
        "Wk" => Some(Weighting::Wk),
        "Wd" => Some(Weighting::Wd),
        "We" => Some(Weighting::We),
        "Wc" => Some(Weighting::Wc),
        _ => None,
    }
}

/// Checks an entry before the run (names the entry and the allowed values).
pub fn check(spec: &EvaluateSpec, recorded: &[String]) -> std::result::Result<(), String> {
    if weighting(&spec.weighting).is_none() {
        return Err(format!("output.evaluate '{}': weighting = \"{}\" is not one of Wk, Wd, We, Wc", spec.variable, spec.weighting));
    }
    if !recorded.iter().any(|r| r == &spec.variable) {
        return Err(format!("output.evaluate '{}': the variable is not in output.record", spec.variable));
    }
    if let Some(h) = spec.exposure_hours {
        if !(h.is_finite() && h > 0.0 && h <= 24.0) {
            return Err(format!("output.evaluate '{}': exposure_hours = {h} must be in (0, 24] h", spec.variable));
        }
        // Directive 2002/44/EC's A(8) is a translational seat-axis value.
        if !matches!(spec.weighting.as_str(), "Wk" | "Wd") {
            return Err(format!(
                "output.evaluate '{}': exposure_hours needs weighting Wk (vertical) or Wd (horizontal); A(8) is not defined for {}",
                spec.variable, spec.weighting
            ));
        }
    }
    Ok(())
}

/// Evaluates one entry over the samples with t >= `from`; `fs` is the recording rate.
pub fn evaluate(spec: &EvaluateSpec, rec: &Recording, from: f64, fs: f64) -> Result<Figures> {
    let err = |p: String| Error::Other(format!("output.evaluate '{}': {p}", spec.variable));
    let w = weighting(&spec.weighting).ok_or_else(|| err(format!("unknown weighting {}", spec.weighting)))?;
    let t = rec.time();
    let x = rec.column(&spec.variable).ok_or_else(|| err("not recorded".into()))?;
    let first = t.iter().position(|&v| v >= from).unwrap_or(t.len());
    let x = &x[first..];
    let config = match spec.range {
        Range::Transit => Config::thesis_transit(),
        Range::Operating => Config::thesis(),
    };
    let e = evaluate_axis(x, fs, w, &config).map_err(|e| err(e.to_string()))?;
    let duration = x.len() as f64 / fs;
    let (a8, a8_from, verdict) = match spec.exposure_hours {
        None => (None, None, None),
        Some(h) => {
            let axis = spec.axis.unwrap_or(if w == Weighting::Wk { Axis::Z } else { Axis::X });
            let mut a_w = [0.0; 3];
            let (a_w_used, from) = e.time_domain.map_or((e.a_w, "a_w"), |td| (td.a_w, "a_w_time_domain"));
            a_w[axis as usize] = a_w_used;
            let a8 = a8_multi(&[Exposure { a_w, t: h * 3600.0 }]).map_err(|e| err(e.to_string()))?;
            let v = eu_verdict_a8(a8).map_err(|e| err(e.to_string()))?;
            let text = match v {
                Verdict::BelowAction => "below the action value",
                Verdict::ActionExceeded => "action value exceeded",
                Verdict::LimitExceeded => "limit value exceeded",
            };
            (Some(a8), Some(from), Some(text.to_string()))
        }
    };
    Ok(Figures {
        weighting: spec.weighting.clone(),
        unit: if w == Weighting::We { "rad/s2" } else { "m/s2" },
        range_hz: [config.f_lo, config.f_hi],
        sampling_hz: fs,
        duration_s: duration,
        a: e.a,
        a_w: e.a_w,
        a_w_time_domain: e.time_domain.map(|t| t.a_w),
        mtvv: e.time_domain.map(|t| t.mtvv),
        vdv: e.time_domain.map(|t| t.vdv),
        crest_factor: e.time_domain.map(|t| t.crest),
        a8,
        a8_from,
        eu_verdict: verdict,
    })
}
