//! What is measured on each seat in each case (ISO 2631-1 via the `evaluation` crate, the SEAT
//! factor as ISO 10326-1 / ISO 7096 define it), the duty cycle's daily exposure and the sine
//! sweep's transmissibility.

use evaluation::{Psd, Verdict, Weighting};
use serde::{Deserialize, Serialize};

#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Measures {
    /// Frequency-weighted (Wk) rms of the seat pan and of the floor, time domain, m/s2.
    pub a_w_seat: f64,
    pub a_w_floor: f64,
    /// SEAT = a_w seat / a_w floor.
    pub seat_factor: f64,
    pub vdv: f64,
    pub mtvv: f64,
    pub crest: f64,
    /// Evaluated length, s.
    pub duration: f64,
    /// End-stop impacts (entries beyond +-stroke/2) and the largest |seat-pan acceleration|
    /// while beyond, m/s2 (None without a travel output).
    pub impacts: Option<usize>,
    pub impact_peak: Option<f64>,
    /// (max - min travel) / stroke.
    pub travel_fraction: Option<f64>,
    /// Welch PSDs (0.125 Hz) of the seat pan and the floor, (m/s2)^2/Hz, for the plots.
    #[serde(skip)]
    pub psd: Option<(Psd, Psd)>,
}

/// Measures one run from its whole columns, over the samples from index `first` on (the Wk
/// filter starts there too, as `[[output.evaluate]]` does: its start transient is 0.1 % of a
/// 1.5 Hz seat's a_w over 60 s).
pub fn measure(seat_all: &[f64], floor_all: &[f64], first: usize, travel: Option<(&[f64], f64)>, fs: f64) -> Result<Measures, String> {
    if fs < evaluation::report::MIN_FS_TIME_DOMAIN {
        return Err(format!("recorded at {fs} Hz: the time-domain measures need >= {} Hz (output.every of the case)", evaluation::report::MIN_FS_TIME_DOMAIN));
    }
    if seat_all.len() != floor_all.len() || first >= seat_all.len() {
        return Err(format!("{} seat and {} floor samples, evaluated from sample {first}: nothing to evaluate", seat_all.len(), floor_all.len()));
    }
    let weighted = |x: &[f64], what: &str| -> Result<(Vec<f64>, Psd), String> {
        let e = |err: evaluation::Error| format!("{what}: {err}");
        let x = &x[first..];
        let y = Weighting::Wk.filter(x, fs).map_err(e)?;
        let n = evaluation::psd::nperseg_for_resolution(fs, 0.125).map_err(e)?;
        let psd = evaluation::welch_psd(x, fs, n, 0.75).map_err(e)?;
        Ok((y, psd))
    };
    let (s, s_psd) = weighted(seat_all, "seat-pan acceleration")?;
    let (f, f_psd) = weighted(floor_all, "floor acceleration")?;
    let td = |y: &[f64], what: &str| -> Result<(f64, f64, f64, f64), String> {
        let e = |err: evaluation::Error| format!("{what}: {err}");
        Ok((evaluation::rms(y).map_err(e)?, evaluation::vdv(y, fs).map_err(e)?, evaluation::mtvv(y, fs, evaluation::RunningRms::standard()).map_err(e)?, evaluation::crest_factor(y).map_err(e)?))
    };
    let (a_w_seat, vdv, mtvv, crest) = td(&s, "seat-pan acceleration")?;
    let a_w_floor = evaluation::rms(&f).map_err(|e| format!("floor acceleration: {e}"))?;
    let seat = &seat_all[first..];
    let (mut impacts, mut impact_peak, mut travel_fraction) = (None, None, None);
    if let Some((x, stroke)) = travel {
        let half = stroke / 2.0;
        let (mut n, mut peak, mut beyond) = (0, 0.0f64, false);
        for (r, a) in x.iter().zip(seat) {
            let now = r.abs() > half;
            if now && !beyond {
                n += 1;
            }
            if now {
                peak = peak.max(a.abs());
            }
            beyond = now;
        }
        let (lo, hi) = x.iter().fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), v| (l.min(*v), h.max(*v)));
        impacts = Some(n);
        impact_peak = Some(peak);
        travel_fraction = Some((hi - lo) / stroke);
    }
    Ok(Measures {
        a_w_seat,
        a_w_floor,
        seat_factor: a_w_seat / a_w_floor,
        vdv,
        mtvv,
        crest,
        duration: seat.len() as f64 / fs,
        impacts,
        impact_peak,
        travel_fraction,
        psd: Some((s_psd, f_psd)),
    })
}

/// The daily exposure of a duty cycle against Directive 2002/44/EC (vertical axis, k = 1).
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Daily {
    pub a8: f64,
    pub vdv: f64,
    pub a8_verdict: String,
    pub vdv_verdict: String,
    /// Hours of the shift's mix of cases until the A(8) action and limit values, and the VDV
    /// action and limit values, are reached.
    pub hours_a8_action: f64,
    pub hours_a8_limit: f64,
    pub hours_vdv_action: f64,
    pub hours_vdv_limit: f64,
}

/// `parts`: per case, (measures, hours per shift).
pub fn daily(parts: &[(&Measures, f64)]) -> Result<Daily, String> {
    let exposures: Vec<evaluation::Exposure> = parts.iter().map(|(m, h)| evaluation::Exposure { a_w: [0.0, 0.0, m.a_w_seat], t: h * 3600.0 }).collect();
    let a8 = evaluation::a8_multi(&exposures).map_err(|e| e.to_string())?;
    let vdv = evaluation::vdv_total(&parts.iter().map(|(m, h)| (m.vdv, m.duration, h * 3600.0)).collect::<Vec<_>>()).map_err(|e| e.to_string())?;
    let eu = &evaluation::data::iso2631().evaluation.eu_2002_44;
    let hours: f64 = parts.iter().map(|(_, h)| h).sum();
    Ok(Daily {
        a8,
        vdv,
        a8_verdict: verdict(evaluation::eu_verdict_a8(a8).map_err(|e| e.to_string())?),
        vdv_verdict: verdict(evaluation::eu_verdict_vdv(vdv).map_err(|e| e.to_string())?),
        hours_a8_action: evaluation::hours_to_a8(a8, hours, eu.action_a8),
        hours_a8_limit: evaluation::hours_to_a8(a8, hours, eu.limit_a8),
        hours_vdv_action: evaluation::hours_to_vdv(vdv, hours, eu.action_vdv),
        hours_vdv_limit: evaluation::hours_to_vdv(vdv, hours, eu.limit_vdv),
    })
}

pub fn verdict(v: Verdict) -> String {
    match v {
        Verdict::BelowAction => "below action",
        Verdict::ActionExceeded => "ACTION exceeded",
        Verdict::LimitExceeded => "LIMIT exceeded",
    }
    .into()
}

/// Transmissibility |seat / floor| from the sweep, 0.5-20 Hz: H1 (cross spectrum over the
/// floor's auto spectrum, 0.125 Hz Welch), so that end-stop impacts at one point of the sweep do
/// not show at the frequencies their harmonics fall on.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct Transmissibility {
    pub peak: f64,
    pub peak_hz: f64,
    /// (Hz, |T|)
    #[serde(skip)]
    pub curve: Vec<(f64, f64)>,
}

pub fn transmissibility(seat: &[f64], floor: &[f64], fs: f64) -> Result<Transmissibility, String> {
    let n = evaluation::psd::nperseg_for_resolution(fs, 0.125).map_err(|e| e.to_string())?;
    let curve: Vec<(f64, f64)> = evaluation::welch_transfer(floor, seat, fs, n, 0.75).map_err(|e| e.to_string())?.into_iter().filter(|(hz, t)| (0.5..=20.0).contains(hz) && t.is_finite()).collect();
    let &(peak_hz, peak) = curve.iter().max_by(|a, b| a.1.total_cmp(&b.1)).ok_or("no transmissibility bins in 0.5-20 Hz")?;
    Ok(Transmissibility { peak, peak_hz, curve })
}
