//! PNG figures (plotters' bitmap backend). Text is drawn with plotters' `ab_glyph` renderer from
//! a font shipped inside a crate (epaint_default_fonts' Ubuntu Light), so a fresh machine without
//! system fonts still gets labelled figures.

use super::linear::{Travel, log_grid};
use super::tables::{Inputs, TRANSIT_BAND};
use fmu_ride::analysis::Vehicle;
use fmu_ride::assembly::Variant;
use fmu_ride::params::Machine;
use plotters::prelude::*;
use plotters::element::{Drawable, PointCollection};
use plotters_backend::{BackendCoord, DrawingErrorKind};
use std::path::{Path, PathBuf};
use std::sync::Once;

static FONT: Once = Once::new();

fn register_font() {
    FONT.call_once(|| {
        // The font is compiled into the binary; a failure here would be a corrupt crate.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, epaint_default_fonts::UBUNTU_LIGHT);
    });
}

/// A written figure and its caption (the report shows it next to the table it belongs to).
pub struct Figure {
    pub path: PathBuf,
    pub caption: String,
}

impl Figure {
    /// The figure inline in Markdown, its caption under it.
    pub fn embed(&self) -> String {
        let name = self.path.file_name().map_or(String::new(), |n| n.to_string_lossy().into_owned());
        format!("![{name}]({name})\n\n*{}*\n\n", self.caption)
    }
}

/// How a curve is drawn: the line pattern and an optional marker at every point, so that curves
/// lying on top of each other stay distinguishable.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Line {
    Solid,
    Dashed,
    Dotted,
    /// Markers only.
    None,
}

#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Marker {
    Circle,
    Triangle,
    Square,
    Cross,
}

/// One curve of a panel.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub line: Line,
    pub marker: Option<Marker>,
    /// Index into the palette (curves of one variant share it).
    pub color: usize,
    pub width: u32,
}

impl Series {
    pub fn line(name: impl Into<String>, points: Vec<(f64, f64)>, color: usize) -> Series {
        Series { name: name.into(), points, line: Line::Solid, marker: None, color, width: 2 }
    }

    pub fn drawn(mut self, line: Line, marker: Option<Marker>) -> Series {
        self.line = line;
        self.marker = marker;
        self
    }

    pub fn width(mut self, width: u32) -> Series {
        self.width = width;
        self
    }
}

/// A filled rectangle in data coordinates (regime regions); rectangles with the same label share
/// one legend entry.
pub struct Rect {
    pub x: (f64, f64),
    pub y: (f64, f64),
    pub color: RGBColor,
    pub label: String,
}

/// Where the legend goes (away from the lines that matter).
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Legend {
    UpperRight,
    UpperLeft,
    LowerRight,
    LowerLeft,
    MiddleLeft,
}

/// One panel: title, axis labels, log axes, curves.
pub struct Panel {
    pub title: String,
    pub x: String,
    pub y: String,
    pub log_x: bool,
    pub log_y: bool,
    pub series: Vec<Series>,
    pub rects: Vec<Rect>,
    /// Text at data coordinates (row names of a regime strip).
    pub texts: Vec<(f64, f64, String)>,
    /// Vertical reference lines (x, label): drawn dashed in grey, labelled at the top.
    pub marks: Vec<(f64, String)>,
    pub legend: Legend,
    /// No y tick labels (a regime strip's rows are named by `texts`).
    pub hide_y_labels: bool,
    /// Fixed axis ranges (None: from the data).
    pub x_range: Option<(f64, f64)>,
    pub y_range: Option<(f64, f64)>,
    pub height: u32,
}

impl Panel {
    pub fn new(title: impl Into<String>, x: impl Into<String>, y: impl Into<String>, series: Vec<Series>) -> Panel {
        Panel { title: title.into(), x: x.into(), y: y.into(), log_x: false, log_y: false, series, rects: Vec::new(), texts: Vec::new(), marks: Vec::new(), legend: Legend::UpperRight, hide_y_labels: false, x_range: None, y_range: None, height: 360 }
    }

    pub fn log_y(mut self) -> Panel {
        self.log_y = true;
        self
    }

    pub fn legend(mut self, at: Legend) -> Panel {
        self.legend = at;
        self
    }
}

pub const COLORS: [RGBColor; 8] = [RGBColor(31, 119, 180), RGBColor(214, 39, 40), RGBColor(44, 160, 44), RGBColor(255, 127, 14), RGBColor(148, 103, 189), RGBColor(140, 86, 75), RGBColor(227, 119, 194), RGBColor(23, 190, 207)];

/// Colours of the compaction regimes (continuous contact, partial uplift, double jump), light enough
/// for curves drawn over them.
pub const REGIME_COLORS: [RGBColor; 3] = [RGBColor(171, 221, 164), RGBColor(253, 204, 138), RGBColor(244, 165, 130)];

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
    let xs = p.series.iter().flat_map(|s| s.points.iter().map(|q| q.0)).chain(p.rects.iter().flat_map(|r| [r.x.0, r.x.1]));
    let ys = p.series.iter().flat_map(|s| s.points.iter().map(|q| q.1)).chain(p.rects.iter().flat_map(|r| [r.y.0, r.y.1]));
    let (x0, x1) = p.x_range.unwrap_or_else(|| range(xs.collect::<Vec<_>>().into_iter(), p.log_x));
    let (y0, y1) = p.y_range.unwrap_or_else(|| range(ys.collect::<Vec<_>>().into_iter(), p.log_y));
    let mut b = ChartBuilder::on(area);
    b.caption(&p.title, ("sans-serif", 20)).margin(12).x_label_area_size(40).y_label_area_size(if p.hide_y_labels { 10 } else { 70 });
    macro_rules! body {
        ($chart:expr) => {{
            let mut c = $chart;
            let fy = |v: &f64| if p.hide_y_labels { String::new() } else if p.log_y { format!("{v:.0e}") } else { format!("{}", (v * 1e4).round() / 1e4) };
            let fx = |v: &f64| if p.log_x { format!("{v}") } else { format!("{}", (v * 1e4).round() / 1e4) };
            c.configure_mesh().x_desc(p.x.as_str()).y_desc(p.y.as_str()).x_label_formatter(&fx).y_label_formatter(&fy).label_style(("sans-serif", 14)).draw().map_err(|x| e(&x))?;
            let mut labelled: Vec<&str> = Vec::new();
            for r in &p.rects {
                let col = r.color;
                let ann = c.draw_series(std::iter::once(Rectangle::new([(r.x.0, r.y.0), (r.x.1, r.y.1)], col.filled()))).map_err(|x| e(&x))?;
                if !r.label.is_empty() && !labelled.contains(&r.label.as_str()) {
                    labelled.push(&r.label);
                    ann.label(r.label.as_str()).legend(move |(x, y)| Rectangle::new([(x, y - 5), (x + 18, y + 5)], col.filled()));
                }
            }
            for (x, label) in &p.marks {
                let grey = RGBColor(90, 90, 90);
                c.draw_series(DashedLineSeries::new(vec![(*x, y0), (*x, y1)], 6, 4, grey.stroke_width(1))).map_err(|x| e(&x))?;
                c.draw_series(std::iter::once(Text::new(label.clone(), (*x, y1), ("sans-serif", 13).into_font().color(&grey)))).map_err(|x| e(&x))?;
            }
            for s in &p.series {
                let col = COLORS[s.color % COLORS.len()];
                let style = col.stroke_width(s.width);
                let pts: Vec<(f64, f64)> = s.points.iter().copied().filter(|q| q.0.is_finite() && q.1.is_finite() && (!p.log_y || q.1 > 0.0) && (!p.log_x || q.0 > 0.0)).collect();
                let (line, mark, width) = (s.line, s.marker, s.width);
                // The legend entry goes with the last part drawn (markers if any, else the line).
                macro_rules! labelled {
                    ($anno:expr, $last:expr) => {{
                        let anno = $anno;
                        if $last {
                            anno.label(s.name.as_str()).legend(move |at| Glyph { at, line: Some(line), marker: mark, color: col, width });
                        }
                    }};
                }
                let bare = mark.is_none();
                match line {
                    Line::Solid => labelled!(c.draw_series(LineSeries::new(pts.clone(), style)).map_err(|x| e(&x))?, bare),
                    Line::Dashed => labelled!(c.draw_series(DashedLineSeries::new(pts.clone(), 10, 6, style)).map_err(|x| e(&x))?, bare),
                    Line::Dotted => labelled!(c.draw_series(DashedLineSeries::new(pts.clone(), 2, 4, style)).map_err(|x| e(&x))?, bare),
                    Line::None => {}
                }
                if let Some(m) = mark {
                    labelled!(c.draw_series(pts.iter().map(|q| Glyph { at: *q, line: None, marker: Some(m), color: col, width })).map_err(|x| e(&x))?, true);
                }
            }
            for (x, y, t) in &p.texts {
                c.draw_series(std::iter::once(Text::new(t.clone(), (*x, *y), ("sans-serif", 13)))).map_err(|x| e(&x))?;
            }
            let at = match p.legend {
                Legend::UpperRight => SeriesLabelPosition::UpperRight,
                Legend::UpperLeft => SeriesLabelPosition::UpperLeft,
                Legend::LowerRight => SeriesLabelPosition::LowerRight,
                Legend::LowerLeft => SeriesLabelPosition::LowerLeft,
                Legend::MiddleLeft => SeriesLabelPosition::MiddleLeft,
            };
            c.configure_series_labels().position(at).background_style(WHITE.mix(0.85)).border_style(BLACK).label_font(("sans-serif", 13)).draw().map_err(|x| e(&x))?;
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

/// A marker and/or a short line piece at one point, drawn in pixels: the point markers of a curve
/// (`line` None) and its legend entry (line piece and marker), one type for every style.
struct Glyph<C> {
    at: C,
    line: Option<Line>,
    marker: Option<Marker>,
    color: RGBColor,
    width: u32,
}

impl<'a, C: 'a> PointCollection<'a, C> for &'a Glyph<C> {
    type Point = &'a C;
    type IntoIter = std::iter::Once<&'a C>;
    fn point_iter(self) -> std::iter::Once<&'a C> {
        std::iter::once(&self.at)
    }
}

impl<C, DB: DrawingBackend> Drawable<DB> for Glyph<C> {
    fn draw<I: Iterator<Item = BackendCoord>>(&self, mut pos: I, backend: &mut DB, _: (u32, u32)) -> Result<(), DrawingErrorKind<DB::ErrorType>> {
        let Some((x, y)) = pos.next() else { return Ok(()) };
        let style = self.color.stroke_width(self.width);
        // A legend entry's line piece is 24 px long, its marker in the middle.
        let pieces: &[(i32, i32)] = match self.line {
            Some(Line::Solid) => &[(0, 24)],
            Some(Line::Dashed) => &[(0, 9), (15, 24)],
            Some(Line::Dotted) => &[(0, 2), (6, 8), (12, 14), (18, 20)],
            Some(Line::None) | None => &[],
        };
        for (a, b) in pieces {
            backend.draw_line((x + a, y), (x + b, y), &style)?;
        }
        let cx = if self.line.is_some() { x + 12 } else { x };
        let fill = self.color.filled();
        match self.marker {
            Some(Marker::Circle) => backend.draw_circle((cx, y), 4, &fill, true)?,
            Some(Marker::Triangle) => backend.fill_polygon(vec![(cx, y - 5), (cx - 5, y + 4), (cx + 5, y + 4)], &fill)?,
            Some(Marker::Square) => backend.draw_rect((cx - 4, y - 4), (cx + 4, y + 4), &fill, true)?,
            Some(Marker::Cross) => {
                let s = self.color.stroke_width(2);
                backend.draw_line((cx - 4, y - 4), (cx + 4, y + 4), &s)?;
                backend.draw_line((cx - 4, y + 4), (cx + 4, y - 4), &s)?;
            }
            None => {}
        }
        Ok(())
    }
}

/// Writes panels stacked vertically into one PNG (each panel its own height).
pub fn write(path: &Path, panels: &[Panel]) -> Result<PathBuf, String> {
    register_font();
    let h: u32 = panels.iter().map(|p| p.height).sum();
    {
        let root = BitMapBackend::new(path, (1000, h)).into_drawing_area();
        root.fill(&WHITE).map_err(|e| format!("{}: {e}", path.display()))?;
        let mut rest = root.clone();
        for p in panels {
            let (a, below) = rest.split_vertically(p.height);
            draw_panel(&a, p)?;
            rest = below;
        }
        root.present().map_err(|e| format!("{}: {e}", path.display()))?;
    }
    Ok(path.to_path_buf())
}

/// Figures 4-3..4-6: vertical and pitch acceleration PSDs of the 7- and 12-DOF models in transit
/// (10 km/h, identified track), the thesis's panels (seat, operator station, body).
pub fn linear(inp: &Inputs, out: &Path) -> Result<Vec<Figure>, String> {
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
        // Where the two models agree their curves coincide: the 7-DOF one is drawn wide and solid
        // underneath, the 12-DOF one dashed on top, so both stay visible.
        let panels: Vec<Panel> = sensors
            .iter()
            .enumerate()
            .map(|(k, (_, label))| {
                let series = per_variant
                    .iter()
                    .enumerate()
                    .map(|(i, (v, d))| {
                        let s = Series::line(format!("{}-DOF model", v.dof()), f.iter().copied().zip(d[k].iter().copied()).collect(), i);
                        if i == 0 { s.width(4) } else { s.drawn(Line::Dashed, None) }
                    })
                    .collect();
                Panel::new(format!("{} {what} acceleration PSD, {label}, 10 km/h, identified track (adopted level and slope)", machine.key()), "frequency, Hz", format!("PSD, {unit}"), series).log_y()
            })
            .collect();
        let caption = format!(
            "{} (after the thesis's Figure {}): {what} acceleration PSDs of the {} machine in transit at 10 km/h on the identified track, 7-DOF model (wide, solid) and 12-DOF model (dashed), {}; the band rms of these spectra are the {} cells of Table {}.",
            fig.replace("fig", "Figure "),
            &fig[3..],
            machine.key(),
            sensors.iter().map(|s| s.1).collect::<Vec<_>>().join(", "),
            what,
            if machine == Machine::FourCyl { "4-4" } else { "4-5" }
        );
        files.push(Figure { path: write(&out.join(format!("{fig}-{}-{what}-psd.png", machine.key())), &panels)?, caption });
    }
    Ok(files)
}
