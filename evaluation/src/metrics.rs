//! Time-domain measures of a (weighted) acceleration signal: rms (Eq 5.1 in the time domain),
//! running rms and MTVV, VDV, crest factor (ISO 2631-1 clauses 6.1-6.3), vibration total value
//! (clause 6.5).

use crate::{Result, check_fs, check_signal, invalid};

/// Root mean square.
pub fn rms(x: &[f64]) -> Result<f64> {
    check_signal("x", x, 1)?;
    Ok((x.iter().map(|v| v * v).sum::<f64>() / x.len() as f64).sqrt())
}

/// Largest absolute sample.
pub fn peak(x: &[f64]) -> Result<f64> {
    check_signal("x", x, 1)?;
    Ok(x.iter().fold(0.0, |m: f64, v| m.max(v.abs())))
}

/// Crest factor: peak / rms (ISO 2631-1 clause 6.2.1; the basic method holds up to 9).
pub fn crest_factor(x: &[f64]) -> Result<f64> {
    let r = rms(x)?;
    if r == 0.0 {
        return Err(invalid("x", "all zero", "a signal with nonzero rms"));
    }
    Ok(peak(x)? / r)
}

/// Vibration dose value VDV = (integral a_w^4 dt)^(1/4), m/s^1.75 (ISO 2631-1 Eq 8),
/// rectangle rule over the samples.
pub fn vdv(x: &[f64], fs: f64) -> Result<f64> {
    check_fs(fs)?;
    check_signal("x", x, 1)?;
    Ok((x.iter().map(|v| v.powi(4)).sum::<f64>() / fs).powf(0.25))
}

/// How the running rms integrates (ISO 2631-1 clause 6.3.1).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum RunningRms {
    /// Eq 6: sqrt(1/tau * integral over the last tau of a_w^2); the first tau uses 1/tau too.
    Linear { tau: f64 },
    /// ISO 8041 exponential averaging, time constant tau: exact discretisation of
    /// d(ms)/dt = (a^2 - ms)/tau with a^2 held over each sample.
    Exponential { tau: f64 },
}

impl RunningRms {
    /// The standard's choice for MTVV: tau = 1 s (from the data file), linear integration.
    pub fn standard() -> Self {
        RunningRms::Linear { tau: crate::data::iso2631().evaluation.running_rms_tau_s }
    }

    fn tau(self) -> f64 {
        match self {
            RunningRms::Linear { tau } | RunningRms::Exponential { tau } => tau,
        }
    }
}

/// The running rms at every sample.
pub fn running_rms(x: &[f64], fs: f64, kind: RunningRms) -> Result<Vec<f64>> {
    check_fs(fs)?;
    check_signal("x", x, 1)?;
    let tau = kind.tau();
    if !(tau.is_finite() && tau > 0.0) {
        return Err(invalid("tau", tau, "a finite integration time > 0 s"));
    }
    let dt = 1.0 / fs;
    match kind {
        RunningRms::Linear { .. } => {
            let n = ((tau * fs).round() as usize).max(1);
            let mut out = Vec::with_capacity(x.len());
            // Sliding sum of squares; re-summed every window length to bound rounding drift.
            let mut sum = 0.0;
            for i in 0..x.len() {
                if i % n == 0 && i >= n {
                    sum = x[i + 1 - n..i].iter().map(|v| v * v).sum();
                } else if i >= n {
                    sum -= x[i - n] * x[i - n];
                }
                sum += x[i] * x[i];
                out.push((sum.max(0.0) * dt / tau).sqrt());
            }
            Ok(out)
        }
        RunningRms::Exponential { .. } => {
            let alpha = (-dt / tau).exp();
            let mut ms = 0.0;
            Ok(x.iter()
                .map(|v| {
                    ms = alpha * ms + (1.0 - alpha) * v * v;
                    ms.sqrt()
                })
                .collect())
        }
    }
}

/// Maximum transient vibration value: the largest running rms (ISO 2631-1 Eq 7).
pub fn mtvv(x: &[f64], fs: f64, kind: RunningRms) -> Result<f64> {
    Ok(running_rms(x, fs, kind)?.into_iter().fold(0.0, f64::max))
}

/// Vibration total value a_v = sqrt(kx^2 a_x^2 + ky^2 a_y^2 + kz^2 a_z^2) (ISO 2631-1 Eq 9),
/// `a` and `k` in axis order x, y, z.
pub fn vibration_total_value(a: [f64; 3], k: [f64; 3]) -> Result<f64> {
    for (i, (ai, ki)) in a.iter().zip(&k).enumerate() {
        if !(ai.is_finite() && *ai >= 0.0) {
            return Err(invalid(["a_x", "a_y", "a_z"][i], ai, "a finite rms >= 0"));
        }
        if !(ki.is_finite() && *ki >= 0.0) {
            return Err(invalid(["k_x", "k_y", "k_z"][i], ki, "a finite factor >= 0"));
        }
    }
    Ok(a.iter().zip(&k).map(|(a, k)| (k * a).powi(2)).sum::<f64>().sqrt())
}

/// ISO 2631-1 clause 6.3.3: is the basic (rms) evaluation enough for this signal?
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BasicMethodCheck {
    pub crest: f64,
    /// MTVV / a_w (Eq 10)
    pub mtvv_ratio: f64,
    /// VDV / (a_w T^(1/4)) (Eq 11)
    pub vdv_ratio: f64,
    /// Crest factor <= 9 and both ratios within 1.5 and 1.75.
    pub adequate: bool,
}

/// Checks a weighted signal of duration `t` (s) with its rms `a_w`, `mtvv`, `vdv` and crest factor.
pub fn basic_method_check(a_w: f64, mtvv: f64, vdv: f64, crest: f64, t: f64) -> Result<BasicMethodCheck> {
    if !(a_w.is_finite() && a_w > 0.0) {
        return Err(invalid("a_w", a_w, "a finite rms > 0"));
    }
    if !(t.is_finite() && t > 0.0) {
        return Err(invalid("t", t, "a finite duration > 0 s"));
    }
    let d = crate::data::iso2631();
    let limits = d.additional_methods.ok_or_else(|| crate::Error::Data("[additional_methods] missing".into()))?;
    let mtvv_ratio = mtvv / a_w;
    let vdv_ratio = vdv / (a_w * t.powf(0.25));
    let adequate = crest <= d.evaluation.crest_factor_basic_limit && mtvv_ratio <= limits.mtvv_ratio && vdv_ratio <= limits.vdv_ratio;
    Ok(BasicMethodCheck { crest, mtvv_ratio, vdv_ratio, adequate })
}
