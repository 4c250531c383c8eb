//! A figure as data (panels of named series) and its rendering with plotters.

use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// How a series is drawn.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Style {
    Line,
    /// Dots (impact points).
    Points,
    /// One bar per series, from its first point's y to its second's, at its x.
    Bar,
    /// Black crosses, larger than points: a place marked on the data (the glideslope
    /// top, a slot).
    Mark,
}

/// Where a panel's legend goes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Legend {
    /// In the panel's upper right corner, over the plotting area.
    Inside,
    /// In a margin to the right of the plotting area, never over the data.
    Right,
}

/// One line, cloud of points or bar on a panel.
pub struct Series {
    pub name: String,
    pub points: Vec<(f64, f64)>,
    pub style: Style,
}

/// One chart.
pub struct Panel {
    pub title: String,
    pub x_label: String,
    pub y_label: String,
    pub series: Vec<Series>,
}

/// Panels laid out in `columns` columns.
pub struct Figure {
    /// File stem.
    pub name: String,
    pub title: String,
    pub columns: usize,
    pub panels: Vec<Panel>,
    pub legend: Legend,
}

static FONT: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");
static REGISTER: Once = Once::new();

fn register_font() {
    REGISTER.call_once(|| {
        // The embedded file is a valid TrueType font; a failure would show as missing text.
        let _ = plotters::style::register_font("sans-serif", FontStyle::Normal, FONT);
    });
}

/// At most this many points per series are drawn (evenly thinned; ends kept).
const MAX_POINTS: usize = 4000;

fn thin(points: &[(f64, f64)]) -> Vec<(f64, f64)> {
    if points.len() <= MAX_POINTS {
        return points.to_vec();
    }
    let step = points.len().div_ceil(MAX_POINTS);
    let mut v: Vec<(f64, f64)> = points.iter().step_by(step).copied().collect();
    if let Some(last) = points.last() {
        v.push(*last);
    }
    v
}

fn range(values: impl Iterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let pad = if hi > lo {
        0.05 * (hi - lo)
    } else {
        lo.abs().max(1.0) * 0.05
    };
    (lo - pad, hi + pad)
}

fn draw<DB: DrawingBackend>(root: DrawingArea<DB, Shift>, fig: &Figure) -> Result<(), String>
where
    DB::ErrorType: 'static,
{
    let err = |e: DrawingAreaErrorKind<DB::ErrorType>| e.to_string();
    root.fill(&WHITE).map_err(err)?;
    let root = root.titled(&fig.title, ("sans-serif", 24)).map_err(err)?;
    let cols = fig.columns.max(1);
    let rows = fig.panels.len().div_ceil(cols);
    let areas = root.split_evenly((rows, cols));
    for (panel, area) in fig.panels.iter().zip(areas) {
        let (mut x0, mut x1) = range(panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.0)));
        if panel.series.iter().any(|s| s.style == Style::Bar) {
            (x0, x1) = (x0 - 0.5, x1 + 0.5);
        }
        let (y0, y1) = range(panel.series.iter().flat_map(|s| s.points.iter().map(|p| p.1)));
        let labelled = panel.series.len() > 1 || panel.series.first().is_some_and(|s| s.name != panel.title);
        // A margin wide enough for the longest name beside its 16-pixel key.
        let legend_width = match fig.legend {
            Legend::Right if labelled => {
                let longest = panel.series.iter().map(|s| s.name.chars().count()).max().unwrap_or(0);
                30 + 7 * longest as u32
            }
            _ => 0,
        };
        let mut chart = ChartBuilder::on(&area)
            .caption(&panel.title, ("sans-serif", 16))
            .margin(8)
            .margin_right(8 + legend_width)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(x0..x1, y0..y1)
            .map_err(err)?;
        let bars = panel.series.iter().any(|s| s.style == Style::Bar);
        let mut mesh = chart.configure_mesh();
        mesh.x_desc(&panel.x_label)
            .y_desc(&panel.y_label)
            .label_style(("sans-serif", 12));
        // Figures with their legends beside them are the newer ones: round labels, and
        // bars (at whole numbers: an order, a rank) labelled at whole numbers only.
        let whole = |v: &f64| {
            if (v - v.round()).abs() < 1e-9 {
                format!("{v:.0}")
            } else {
                String::new()
            }
        };
        let round = |v: &f64| {
            if (x1 - x0).abs() >= 20.0 {
                format!("{v:.0}")
            } else {
                format!("{v}")
            }
        };
        if fig.legend == Legend::Right {
            mesh.x_labels(6);
            if bars {
                mesh.x_label_formatter(&whole);
            } else {
                mesh.x_label_formatter(&round);
            }
        }
        mesh.draw().map_err(err)?;
        for (i, s) in panel.series.iter().enumerate() {
            let color = Palette99::pick(i).to_rgba();
            // Thick lines on dense, jagged data draw miter spikes in plotters' bitmap backend.
            let width = if s.points.len() > 500 { 1 } else { 2 };
            let drawn = match s.style {
                Style::Line => chart
                    .draw_series(LineSeries::new(thin(&s.points), color.stroke_width(width)))
                    .map_err(err)?,
                Style::Points => chart
                    .draw_series(s.points.iter().map(|p| Circle::new(*p, 3, color.filled())))
                    .map_err(err)?,
                Style::Mark => chart
                    .draw_series(s.points.iter().map(|p| Cross::new(*p, 6, BLACK.stroke_width(2))))
                    .map_err(err)?,
                Style::Bar => {
                    let (x, lo) = s.points.first().copied().unwrap_or((0.0, 0.0));
                    let hi = s.points.get(1).map_or(lo, |p| p.1);
                    chart
                        .draw_series(std::iter::once(Rectangle::new(
                            [(x - 0.35, lo), (x + 0.35, hi)],
                            color.filled(),
                        )))
                        .map_err(err)?
                }
            };
            drawn
                .label(&s.name)
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2)));
        }
        match fig.legend {
            Legend::Inside if labelled => {
                chart
                    .configure_series_labels()
                    .background_style(WHITE.mix(0.8))
                    .border_style(BLACK)
                    .label_font(("sans-serif", 11))
                    .draw()
                    .map_err(err)?;
            }
            // plotters clamps what is drawn on a chart to its plotting area, so the
            // legend beside it is drawn on the panel's own area.
            Legend::Right if labelled => {
                let (w, _) = area.dim_in_pixel();
                let x = w as i32 - legend_width as i32;
                for (i, s) in panel.series.iter().enumerate() {
                    let y = 40 + 16 * i as i32;
                    let color = Palette99::pick(i).to_rgba();
                    match s.style {
                        Style::Mark => area.draw(&Cross::new((x + 8, y), 5, BLACK.stroke_width(2))),
                        Style::Bar | Style::Points => {
                            area.draw(&Rectangle::new([(x + 2, y - 5), (x + 14, y + 5)], color.filled()))
                        }
                        Style::Line => area.draw(&PathElement::new(vec![(x, y), (x + 16, y)], color.stroke_width(2))),
                    }
                    .map_err(err)?;
                    area.draw(&Text::new(s.name.as_str(), (x + 22, y - 6), ("sans-serif", 12)))
                        .map_err(err)?;
                }
            }
            _ => {}
        }
    }
    root.present().map_err(err)?;
    Ok(())
}

/// Renders `fig` into `dir/NAME.png` and `dir/NAME.svg`.
pub fn render(fig: &Figure, dir: &Path) -> Result<Vec<PathBuf>, String> {
    // Room beside each panel for a legend that is kept off the data.
    let panel_width = if fig.legend == Legend::Right { 620 } else { 480 };
    let cols = fig.columns.max(1) as u32;
    render_sized(fig, dir, (panel_width * cols.max(2) / cols, 320))
}

/// As [`render`], each panel `panel` (width, height) pixels (a polar figure wants
/// its plotting area square).
pub fn render_sized(fig: &Figure, dir: &Path, panel: (u32, u32)) -> Result<Vec<PathBuf>, String> {
    register_font();
    let cols = fig.columns.max(1) as u32;
    let rows = fig.panels.len().div_ceil(cols as usize).max(1) as u32;
    let size = (panel.0 * cols, panel.1 * rows + 40);
    let png = dir.join(format!("{}.png", fig.name));
    let svg = dir.join(format!("{}.svg", fig.name));
    draw(BitMapBackend::new(&png, size).into_drawing_area(), fig).map_err(|e| format!("{}: {e}", png.display()))?;
    draw(SVGBackend::new(&svg, size).into_drawing_area(), fig).map_err(|e| format!("{}: {e}", svg.display()))?;
    Ok(vec![png, svg])
}
