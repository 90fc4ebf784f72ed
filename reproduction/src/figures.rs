//! PNG figures (plotters' bitmap backend). Text is drawn with plotters' `ab_glyph` renderer from
//! a font shipped inside a crate (epaint_default_fonts' Ubuntu Light), so a fresh machine without
//! system fonts still gets labelled figures.

use super::linear::{Travel, log_grid};
use super::tables::{Inputs, TRANSIT_BAND};
use fmu_ride::analysis::Vehicle;
use fmu_ride::assembly::Variant;
use fmu_ride::params::Machine;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // The font is compiled into the binary; a failure here would be a corrupt crate.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT);
    });
}

/// One curve of a panel.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    /// Draw markers instead of a line.
    pub markers: bool,
}

/// One panel: title, axis labels, log axes, curves.
pub struct Panel {
    pub title: String,
    pub x: String,
    pub y: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
}

const COLORS: [RGBColor; 8] = [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44), RGBColor(255, 127, 14), RGBColor(148, 103, 189), RGBColor(140, 86, 75), RGBColor(227, 119, 194), RGBColor(23, 190, 207)];

fn range(v: impl Iterator<Item = f64> + Clone, log: bool) -> (f64, f64) {
    let ok = |x: &f64| x.is_finite() && (!log || *x > 0.0);
    let lo = v.clone().filter(ok).fold(f64::INFINITY, f64::min);
    let hi = v.filter(ok).fold(f64::NEG_INFINITY, f64::max);
    if !lo.is_finite() || !hi.is_finite() {
        return (if log { 1e-3 } else { 0.0 }, 1.0);
    }
    if log {
        let (lo, hi) = (lo.max(hi * 1e-8), hi);
        (lo / 1.3, hi * 1.3)
    } else {
        let pad = if hi > lo { 0.05 * (hi - lo) } else { 0.5 * hi.abs().max(1e-12) };
        (lo - pad, hi + pad)
    }
}

fn draw_panel<DB: DrawingBackend>(area: &DrawingArea<DB, plotters::coord::Shift>, p: &Panel) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let e = |x: &dyn std::fmt::Display| format!("figure `{}`: {x}", p.title);
    let xs = p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0));
    let ys = p.series.iter().flat_map(|s| s.points.iter().map(|q| q.1));
    let (x0, x1) = range(xs.collect::<Vec<_>>().into_iter(), p.log_x);
    let (y0, y1) = range(ys.collect::<Vec<_>>().into_iter(), p.log_y);
    let mut b = ChartBuilder::on(area);
    b.caption(&p.title, ("sans-serif", 20)).margin(12).x_label_area_size(40).y_label_area_size(70);
    macro_rules! body {
        ($chart:expr) => {{
            let mut c = $chart;
            let fy = |v: &f64| if p.log_y { format!("{v:.0e}") } else { format!("{}", (v * 1e4).round() / 1e4) };
            let fx = |v: &f64| if p.log_x { format!("{v}") } else { format!("{}", (v * 1e4).round() / 1e4) };
            c.configure_mesh().x_desc(p.x.as_str()).y_desc(p.y.as_str()).x_label_formatter(&fx).y_label_formatter(&fy).label_style(("sans-serif", 14)).draw().map_err(|x| e(&x))?;
            for (i, s) in p.series.iter().enumerate() {
                let col = COLORS[i % COLORS.len()];
                let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(|q| q.0.is_finite() && q.1.is_finite() && (!p.log_y || q.1 > 0.0) && (!p.log_x || q.0 > 0.0)).collect();
                let ann = if s.markers {
                    c.draw_series(pts.iter().map(|q| Circle::new(*q, 3, col.filled()))).map_err(|x| e(&x))?
                } else {
                    c.draw_series(LineSeries::new(pts, col.stroke_width(2))).map_err(|x| e(&x))?
                };
                ann.label(s.name.as_str()).legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 18, y)], col.stroke_width(2)));
            }
            c.configure_series_labels().background_style(WHITE.mix(0.8)).border_style(BLACK).label_font(("sans-serif", 13)).draw().map_err(|x| e(&x))?;
        }};
    }
    match (p.log_x, p.log_y) {
        (true, true) => body!(b.build_cartesian_2d((x0..x1).log_scale(), (y0..y1).log_scale()).map_err(|x| e(&x))?),
        (true, false) => body!(b.build_cartesian_2d((x0..x1).log_scale(), y0..y1).map_err(|x| e(&x))?),
        (false, true) => body!(b.build_cartesian_2d(x0..x1, (y0..y1).log_scale()).map_err(|x| e(&x))?),
        (false, false) => body!(b.build_cartesian_2d(x0..x1, y0..y1).map_err(|x| e(&x))?),
    }
    Ok(())
}

/// Writes panels stacked vertically into one PNG.
pub fn write(path: &Path, panels: &[Panel]) -> Result<PathBuf, String> {
    register_font();
    let h = 360 * panels.len() as u32;
    {
        let root = BitMapBackend::new(path, (1000, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| format!("{}: {e}", path.display()))?;
        let areas = root.split_evenly((panels.len(), 1));
        for (a, p) in areas.iter().zip(panels) {
            draw_panel(a, p)?;
        }
        root.present().map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(path.to_path_buf())
}

/// Figures 4-3..4-6: vertical and pitch acceleration PSDs of the 7- and 12-DOF models in transit
/// (10 km/h, identified track), the thesis's panels (seat, operator station, body).
pub fn linear(inp: &Inputs, out: &Path) -> Result<Vec<PathBuf>, String> {
    let th = &inp.thesis;
    let speed = th.f64(&["track", "speed_kmh"])? / 3.6;
    let f = log_grid(TRANSIT_BAND.0, TRANSIT_BAND.1, 600);
    let mut files = Vec::new();
    for (fig, machine, sensors, what) in [
        ("fig4-3", Machine::FourCyl, vec![("seat.z", "seat (z_h)"), ("cab.z", "operator station (z_c)"), ("body.z", "vehicle body (z_b)")], "vertical"),
        ("fig4-4", Machine::SixCyl, vec![("seat.z", "seat (z_h)"), ("cab.z", "operator station (z_c)"), ("body.z", "vehicle body (z_b)")], "vertical"),
        ("fig4-5", Machine::FourCyl, vec![("cab.phi", "operator station (phi_c)"), ("body.phi", "vehicle body (phi_b)")], "pitch"),
        ("fig4-6", Machine::SixCyl, vec![("cab.phi", "operator station (phi_c)"), ("body.phi", "vehicle body (phi_b)")], "pitch"),
    ] {
        let (p, s) = inp.machine(machine);
        let psd = inp.track_psd(machine, speed)?;
        let mut per_variant = Vec::new();
        for v in [Variant::Dof7, Variant::Dof12] {
            let veh = Vehicle::assemble(p, v, Some(s))?;
            let tr = Travel { vehicle: &veh, wheelbase: p.l_d + p.l_t, speed };
            let names: Vec<&str> = sensors.iter().map(|x| x.0).collect();
            per_variant.push((v, tr.psd(&names, &psd, &f)?));
        }
        let unit = if what == "pitch" { "(rad/s2)^2/Hz" } else { "(m/s2)^2/Hz" };
        let panels: Vec<Panel> = sensors
            .iter()
            .enumerate()
            .map(|(k, (_, label))| Panel {
                title: format!("{} {what} acceleration PSD, {label}, 10 km/h, identified track (adopted level and slope)", machine.key()),
                x: "frequency, Hz".into(),
                y: format!("PSD, {unit}"),
                log_x: false,
                log_y: true,
                series: per_variant.iter().map(|(v, d)| Series { name: format!("{}-DOF model", v.dof()), points: f.iter().copied().zip(d[k].iter().copied()).collect(), markers: false }).collect(),
            })
            .collect();
        files.push(write(&out.join(format!("{fig}-{}-{what}-psd.png", machine.key())), &panels)?);
    }
    Ok(files)
}
