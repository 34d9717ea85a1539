//! Pictures (plotters), each written as PNG and SVG with the embedded DejaVu Sans font:
//!
//! * [`subpavings`]: `(x, y)` projections of the subpavings of a fleet at several epochs — the
//!   own subpavings before cooperation as black outlines, the cooperative ones filled, one colour
//!   per drone, truth, landmarks and base station marked (the paper's Figures 6 and 7);
//! * [`time_series`]: domain widths and errors over time per drone, with and without
//!   cooperation.

use anyhow::{Context, Result, anyhow, bail};
use plotters::coord::Shift;
use plotters::element::DashedPathElement;
use plotters::prelude::*;
use plotters::style::FontStyle;
use setloc_model::result::Box3;
use std::path::{Path, PathBuf};
use std::sync::Once;

/// DejaVu Sans (Bitstream Vera license, `assets/DejaVuSans.LICENSE`): text renders without
/// system fonts.
static FONT: &[u8] = include_bytes!("../assets/DejaVuSans.ttf");
pub(crate) const SANS: &str = "sans-serif";

fn register_font() {
    static ONCE: Once = Once::new();
    ONCE.call_once(|| {
        // The bytes are a valid TrueType font, checked by the figure tests.
        let _ = plotters::style::register_font(SANS, FontStyle::Normal, FONT);
    });
}

/// Colour of drone number `k` (0-based): R1 green, R2 red, R3 blue as in the paper.
pub fn drone_colour(k: usize) -> RGBColor {
    const C: [RGBColor; 8] = [
        RGBColor(30, 150, 50),
        RGBColor(215, 40, 40),
        RGBColor(40, 80, 215),
        RGBColor(235, 150, 0),
        RGBColor(150, 60, 180),
        RGBColor(120, 80, 40),
        RGBColor(0, 170, 190),
        RGBColor(220, 90, 170),
    ];
    C[k % C.len()]
}

pub(crate) fn draw_err<E: std::fmt::Display>(e: E) -> anyhow::Error {
    anyhow!("drawing: {e}")
}

/// The static part of a map panel.
#[derive(Clone, Debug)]
pub struct MapScene {
    /// Room `[[x_lo, x_hi], [y_lo, y_hi]]` (m): the panel's extent.
    pub room: [[f64; 2]; 2],
    /// Landmark positions `(x, y)`.
    pub landmarks: Vec<[f64; 2]>,
    /// Base stations `(x, y)`.
    pub bases: Vec<[f64; 2]>,
}

/// One drone in a map panel.
#[derive(Clone, Debug)]
pub struct MapDrone {
    /// Index of the drone in the fleet (its colour).
    pub index: usize,
    /// Drone id (its label `R<id>`).
    pub id: u32,
    /// Subpaving before cooperation (outlined).
    pub before: Vec<Box3>,
    /// Subpaving after cooperation (filled).
    pub after: Vec<Box3>,
    /// True `(x, y)`.
    pub truth: Option<[f64; 2]>,
}

/// One map panel.
#[derive(Clone, Debug)]
pub struct MapPanel {
    /// Caption.
    pub caption: String,
    /// The drones to draw.
    pub drones: Vec<MapDrone>,
    /// The part of the room shown `[[x_lo, x_hi], [y_lo, y_hi]]` (m); `None`: all of it.
    pub extent: Option<[[f64; 2]; 2]>,
}

/// Writes `base.png` and `base.svg`, returning both paths.
pub(crate) fn both(
    base: &Path,
    size: (u32, u32),
    draw_png: impl Fn(DrawingArea<BitMapBackend, Shift>) -> Result<()>,
    draw_svg: impl Fn(DrawingArea<SVGBackend, Shift>) -> Result<()>,
) -> Result<Vec<PathBuf>> {
    register_font();
    let png = base.with_extension("png");
    let svg = base.with_extension("svg");
    draw_png(BitMapBackend::new(&png, size).into_drawing_area())?;
    draw_svg(SVGBackend::new(&svg, size).into_drawing_area())?;
    embed_font_in_svg(&svg)?;
    Ok(vec![png, svg])
}

/// Makes the SVG carry its font: plotters' SVG backend names `sans-serif`, which each viewer
/// resolves to some local font; an `@font-face` with the TrueType bytes as a data URL makes the
/// text render as in the PNG everywhere.
fn embed_font_in_svg(path: &Path) -> Result<()> {
    use base64::Engine as _;
    let text =
        std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
    let Some(end) = text.find('>') else {
        bail!("{}: not an SVG document", path.display())
    };
    let data = base64::engine::general_purpose::STANDARD.encode(FONT);
    let style = format!(
        "\n<defs><style>@font-face {{ font-family: \"setloc DejaVu Sans\"; src: url(data:font/ttf;base64,{data}) format(\"truetype\"); }}</style></defs>"
    );
    let body = text[end + 1..].replace(
        "font-family=\"sans-serif\"",
        "font-family=\"setloc DejaVu Sans, DejaVu Sans, sans-serif\"",
    );
    std::fs::write(path, format!("{}{style}{body}", &text[..=end]))
        .with_context(|| format!("writing {}", path.display()))?;
    Ok(())
}

/// Draws map panels in a grid (2 columns) to `base.{png,svg}`.
pub fn subpavings(
    base: &Path,
    title: &str,
    scene: &MapScene,
    panels: &[MapPanel],
) -> Result<Vec<PathBuf>> {
    let cols = panels.len().clamp(1, 2);
    let rows = panels.len().div_ceil(2).max(1);
    let size = (560 * cols as u32, 560 * rows as u32 + 40);
    both(
        base,
        size,
        |a| draw_maps(a, title, scene, panels, rows, cols),
        |a| draw_maps(a, title, scene, panels, rows, cols),
    )
}

fn draw_maps<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    scene: &MapScene,
    panels: &[MapPanel],
    rows: usize,
    cols: usize,
) -> Result<()> {
    root.fill(&WHITE).map_err(draw_err)?;
    let root = root.titled(title, (SANS, 22)).map_err(draw_err)?;
    let (w, h) = root.dim_in_pixel();
    let (grid, legend) = root.split_vertically(h.saturating_sub(34));
    let drones: Vec<(usize, u32)> = panels
        .iter()
        .max_by_key(|p| p.drones.len())
        .map(|p| p.drones.iter().map(|d| (d.index, d.id)).collect())
        .unwrap_or_default();
    draw_map_legend(&legend, &drones, w)?;
    let areas = grid.split_evenly((rows, cols));
    for (panel, area) in panels.iter().zip(areas.iter()) {
        draw_map(area, scene, panel)?;
    }
    root.present().map_err(draw_err)
}

/// The legend strip under the map panels, in pixel coordinates.
fn draw_map_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    drones: &[(usize, u32)],
    width: u32,
) -> Result<()> {
    let font = (SANS, 15).into_font().color(&BLACK);
    let y = 14;
    let mut x = (width as i32 / 2 - 60 * drones.len() as i32 - 280).max(10);
    let text = |x: i32, s: &str| Text::new(s.to_string(), (x, y - 8), font.clone());
    for &(k, id) in drones {
        let c = drone_colour(k);
        area.draw(&Rectangle::new(
            [(x, y - 7), (x + 14, y + 7)],
            c.mix(0.7).filled(),
        ))
        .map_err(draw_err)?;
        area.draw(&text(x + 20, &format!("R{id}")))
            .map_err(draw_err)?;
        x += 60;
    }
    x += 20;
    area.draw(&Rectangle::new(
        [(x, y - 7), (x + 14, y + 7)],
        BLACK.stroke_width(1),
    ))
    .map_err(draw_err)?;
    area.draw(&text(x + 20, "before cooperation"))
        .map_err(draw_err)?;
    x += 175;
    area.draw(&Cross::new((x + 7, y), 5, BLACK.stroke_width(2)))
        .map_err(draw_err)?;
    area.draw(&text(x + 20, "truth")).map_err(draw_err)?;
    x += 75;
    area.draw(&TriangleMarker::new((x + 7, y), 7, BLACK.filled()))
        .map_err(draw_err)?;
    area.draw(&text(x + 20, "landmark")).map_err(draw_err)?;
    x += 105;
    area.draw(&Circle::new((x + 7, y), 6, BLACK.filled()))
        .map_err(draw_err)?;
    area.draw(&text(x + 20, "base station")).map_err(draw_err)?;
    Ok(())
}

fn draw_map<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    scene: &MapScene,
    panel: &MapPanel,
) -> Result<()> {
    let [rx, ry] = panel.extent.unwrap_or(scene.room);
    let mut chart = ChartBuilder::on(area)
        .caption(&panel.caption, (SANS, 17))
        .margin(12)
        .x_label_area_size(38)
        .y_label_area_size(44)
        .build_cartesian_2d(rx[0]..rx[1], ry[0]..ry[1])
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .label_style((SANS, 13))
        .axis_desc_style((SANS, 14))
        .light_line_style(WHITE.mix(0.0))
        .bold_line_style(BLACK.mix(0.08))
        .draw()
        .map_err(draw_err)?;
    let rect = |b: &Box3| [(b[0][0], b[1][0]), (b[0][1], b[1][1])];
    // Outlines first (light, so that dense subpavings stay grey), filled domains on top.
    for d in &panel.drones {
        chart
            .draw_series(
                d.before
                    .iter()
                    .map(|b| Rectangle::new(rect(b), BLACK.mix(0.35).stroke_width(1))),
            )
            .map_err(draw_err)?;
    }
    for d in &panel.drones {
        let c = drone_colour(d.index);
        chart
            .draw_series(
                d.after
                    .iter()
                    .map(|b| Rectangle::new(rect(b), c.mix(0.7).filled())),
            )
            .map_err(draw_err)?;
    }
    chart
        .draw_series(
            scene
                .landmarks
                .iter()
                .map(|&[x, y]| TriangleMarker::new((x, y), 7, BLACK.filled())),
        )
        .map_err(draw_err)?;
    chart
        .draw_series((scene.bases.iter()).map(|&[bx, by]| Circle::new((bx, by), 6, BLACK.filled())))
        .map_err(draw_err)?;
    chart
        .draw_series(
            panel
                .drones
                .iter()
                .filter_map(|d| d.truth)
                .map(|[x, y]| Cross::new((x, y), 4, BLACK.stroke_width(2))),
        )
        .map_err(draw_err)?;
    Ok(())
}

/// One drone's series over time: `(t, value)` with and without cooperation (`None`: no value).
#[derive(Clone, Debug)]
pub struct Series {
    /// Drone index (colour).
    pub index: usize,
    /// Drone id (label).
    pub id: u32,
    /// After cooperation.
    pub coop: Vec<(f64, Option<f64>)>,
    /// Alone (own solve).
    pub alone: Vec<(f64, Option<f64>)>,
}

/// Two stacked log-scale panels (widths, errors) over time to `base.{png,svg}`.
pub fn time_series(
    base: &Path,
    title: &str,
    widths: &[Series],
    errors: &[Series],
) -> Result<Vec<PathBuf>> {
    both(
        base,
        (1200, 900),
        |a| draw_series_panels(a, title, widths, errors),
        |a| draw_series_panels(a, title, widths, errors),
    )
}

fn draw_series_panels<DB: DrawingBackend>(
    root: DrawingArea<DB, Shift>,
    title: &str,
    widths: &[Series],
    errors: &[Series],
) -> Result<()> {
    root.fill(&WHITE).map_err(draw_err)?;
    let root = root.titled(title, (SANS, 20)).map_err(draw_err)?;
    let (top, bottom) = root.split_vertically(root.dim_in_pixel().1 / 2);
    draw_series_panel(
        &top,
        "max(wx, wy) of the horizontal bounding box (m)",
        widths,
    )?;
    draw_series_panel(&bottom, "horizontal error of the box centre (m)", errors)?;
    root.present().map_err(draw_err)
}

/// Lower clamp of the log-scale axes (m).
const LOG_FLOOR: f64 = 1e-3;

fn draw_series_panel<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    ylabel: &str,
    series: &[Series],
) -> Result<()> {
    let all = series.iter().flat_map(|s| s.coop.iter().chain(&s.alone));
    let (mut t0, mut t1, mut hi) = (f64::INFINITY, f64::NEG_INFINITY, LOG_FLOOR * 10.0);
    for &(t, v) in all {
        t0 = t0.min(t);
        t1 = t1.max(t);
        if let Some(v) = v {
            hi = hi.max(v);
        }
    }
    if t0 > t1 {
        (t0, t1) = (0.0, 1.0);
    }
    if t1 <= t0 {
        t1 = t0 + 1.0;
    }
    let (plot, legend) = area.split_horizontally(area.dim_in_pixel().0.saturating_sub(190));
    draw_series_legend(&legend, series)?;
    let mut chart = ChartBuilder::on(&plot)
        .margin(12)
        .x_label_area_size(38)
        .y_label_area_size(60)
        .build_cartesian_2d(t0..t1, (LOG_FLOOR..hi * 1.5).log_scale())
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .x_desc("t (s)")
        .y_desc(ylabel)
        .label_style((SANS, 13))
        .axis_desc_style((SANS, 14))
        .y_label_formatter(&|v| format!("{v}"))
        .light_line_style(BLACK.mix(0.04))
        .bold_line_style(BLACK.mix(0.15))
        .draw()
        .map_err(draw_err)?;
    let clamp = |v: f64| v.max(LOG_FLOOR);
    for s in series {
        let c = drone_colour(s.index);
        for part in segments(&s.alone) {
            chart
                .draw_series(DashedLineSeries::new(
                    part.into_iter().map(|(t, v)| (t, clamp(v))),
                    6,
                    4,
                    c.stroke_width(2),
                ))
                .map_err(draw_err)?;
        }
        for part in segments(&s.coop) {
            chart
                .draw_series(LineSeries::new(
                    part.into_iter().map(|(t, v)| (t, clamp(v))),
                    c.stroke_width(2),
                ))
                .map_err(draw_err)?;
        }
    }
    Ok(())
}

/// The legend column right of a time-series panel, in pixel coordinates.
fn draw_series_legend<DB: DrawingBackend>(
    area: &DrawingArea<DB, Shift>,
    series: &[Series],
) -> Result<()> {
    let font = (SANS, 14).into_font().color(&BLACK);
    let mut y = 30;
    for s in series {
        let c = drone_colour(s.index);
        area.draw(&PathElement::new([(5, y), (35, y)], c.stroke_width(2)))
            .map_err(draw_err)?;
        area.draw(&Text::new(
            format!("R{} cooperative", s.id),
            (42, y - 8),
            font.clone(),
        ))
        .map_err(draw_err)?;
        y += 22;
        area.draw(&DashedPathElement::new(
            [(5, y), (35, y)],
            6,
            4,
            c.stroke_width(2),
        ))
        .map_err(draw_err)?;
        area.draw(&Text::new(
            format!("R{} alone", s.id),
            (42, y - 8),
            font.clone(),
        ))
        .map_err(draw_err)?;
        y += 28;
    }
    Ok(())
}

/// Splits a series at its missing values.
fn segments(s: &[(f64, Option<f64>)]) -> Vec<Vec<(f64, f64)>> {
    let mut out = vec![Vec::new()];
    for &(t, v) in s {
        match v {
            Some(v) => out.last_mut().expect("non-empty").push((t, v)),
            None if !out.last().expect("non-empty").is_empty() => out.push(Vec::new()),
            None => {}
        }
    }
    out.retain(|p| !p.is_empty());
    out
}
