//! Daily exposure A(8), VDV exposure and the verdict against Directive 2002/44/EC.

use crate::data::iso2631;
use crate::{Result, invalid};

/// Eight hours, the reference duration of A(8), in s.
pub const T8: f64 = 8.0 * 3600.0;

fn check_nonneg(name: &'static str, v: f64, what: &str) -> Result<()> {
    if v.is_finite() && v >= 0.0 { Ok(()) } else { Err(invalid(name, v, format!("a finite {what} >= 0"))) }
}

/// A(8) of one exposure: a_w sqrt(T / 8 h), `a_w` the (k-weighted) rms in m/s^2, `t` in s.
pub fn a8(a_w: f64, t: f64) -> Result<f64> {
    check_nonneg("a_w", a_w, "rms acceleration in m/s^2")?;
    check_nonneg("t", t, "exposure time in s")?;
    Ok(a_w * (t / T8).sqrt())
}

/// One exposure of a working day: per-axis frequency-weighted rms (x, y, z) and its duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Exposure {
    pub a_w: [f64; 3],
    pub t: f64,
}

/// Daily exposure over several exposures: per axis A_j(8) = k_j sqrt(sum_i a_wji^2 T_i / 8 h),
/// k = (1.4, 1.4, 1.0) for a seated operator; A(8) is the largest axis value (2002/44/EC Annex B).
pub fn a8_multi(exposures: &[Exposure]) -> Result<f64> {
    if exposures.is_empty() {
        return Err(invalid("exposures", "[]", "at least one exposure"));
    }
    let k = iso2631().evaluation.health_k;
    let k = [k.x, k.y, k.z];
    let mut sum = [0.0; 3];
    for e in exposures {
        check_nonneg("t", e.t, "exposure time in s")?;
        for (j, a) in e.a_w.iter().enumerate() {
            check_nonneg(["a_wx", "a_wy", "a_wz"][j], *a, "rms acceleration in m/s^2")?;
            sum[j] += a * a * e.t;
        }
    }
    Ok((0..3).map(|j| k[j] * (sum[j] / T8).sqrt()).fold(0.0, f64::max))
}

/// VDV over an exposure of `t_exp` s from a VDV measured over `t_meas` s of a representative
/// period: VDV (t_exp / t_meas)^(1/4) (ISO 2631-1 Annex C.2).
pub fn vdv_exposure(vdv_meas: f64, t_meas: f64, t_exp: f64) -> Result<f64> {
    check_nonneg("vdv_meas", vdv_meas, "VDV in m/s^1.75")?;
    if !(t_meas.is_finite() && t_meas > 0.0) {
        return Err(invalid("t_meas", t_meas, "a finite measurement time > 0 s"));
    }
    check_nonneg("t_exp", t_exp, "exposure time in s")?;
    Ok(vdv_meas * (t_exp / t_meas).powf(0.25))
}

/// Daily VDV for the directive: max_j k_j VDV_j (t_exp / t_meas)^(1/4), k = (1.4, 1.4, 1.0),
/// from per-axis VDVs (x, y, z) measured over `t_meas` s.
pub fn daily_vdv(vdv_axes: [f64; 3], t_meas: f64, t_exp: f64) -> Result<f64> {
    let k = iso2631().evaluation.health_k;
    let k = [k.x, k.y, k.z];
    let mut worst: f64 = 0.0;
    for (j, v) in vdv_axes.iter().enumerate() {
        worst = worst.max(k[j] * vdv_exposure(*v, t_meas, t_exp)?);
    }
    Ok(worst)
}

/// Where a daily exposure stands against Directive 2002/44/EC Art. 3.2.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum Verdict {
    BelowAction,
    /// The exposure action value is reached or exceeded: measures required.
    ActionExceeded,
    /// The exposure limit value is exceeded.
    LimitExceeded,
}

fn verdict(value: f64, action: f64, limit: f64) -> Verdict {
    if value > limit {
        Verdict::LimitExceeded
    } else if value >= action {
        Verdict::ActionExceeded
    } else {
        Verdict::BelowAction
    }
}

/// A(8) (m/s^2) against the action (0.5) and limit (1.15) values.
pub fn eu_verdict_a8(a8: f64) -> Result<Verdict> {
    check_nonneg("a8", a8, "A(8) in m/s^2")?;
    let v = iso2631().evaluation.eu_2002_44;
    Ok(verdict(a8, v.action_a8, v.limit_a8))
}

/// Daily VDV (m/s^1.75, k-weighted) against the action (9.1) and limit (21) values.
pub fn eu_verdict_vdv(vdv: f64) -> Result<Verdict> {
    check_nonneg("vdv", vdv, "VDV in m/s^1.75")?;
    let v = iso2631().evaluation.eu_2002_44;
    Ok(verdict(vdv, v.action_vdv, v.limit_vdv))
}

/// Daily VDV of a working day made of several exposures, each a VDV measured over `t_meas` s
/// and lasting `t_exp` s: (sum_i (VDV_i (t_exp,i / t_meas,i)^(1/4))^4)^(1/4) (ISO 2631-1 Eq C.1
/// and Annex C.2; one axis, its k applied by the caller).
pub fn vdv_total(parts: &[(f64, f64, f64)]) -> Result<f64> {
    if parts.is_empty() {
        return Err(invalid("parts", "[]", "at least one exposure"));
    }
    let mut sum = 0.0;
    for &(vdv, t_meas, t_exp) in parts {
        sum += vdv_exposure(vdv, t_meas, t_exp)?.powi(4);
    }
    Ok(sum.powf(0.25))
}

/// Hours of the same mix of exposures until a value is reached: A(8) grows as sqrt(T), so
/// `hours (value / a8)^2`; VDV grows as T^(1/4), so `hours (value / vdv)^4`. Infinite for no
/// exposure.
pub fn hours_to_a8(a8: f64, hours: f64, value: f64) -> f64 {
    if a8 > 0.0 { hours * (value / a8).powi(2) } else { f64::INFINITY }
}

pub fn hours_to_vdv(vdv: f64, hours: f64, value: f64) -> f64 {
    if vdv > 0.0 { hours * (value / vdv).powi(4) } else { f64::INFINITY }
}
