//! SVG pictures: workspace panels with trajectories (the paper's Figures 1 and 5) and line charts
//! with an optional ±std band (learning curves). Generic: they take points in metres, not datasets or
//! kinematics — the pusher's outline, reach and cylinder come from [`crate::eval::figure`].
//!
//! Files are rendered to memory and written atomically (a temporary file in the destination folder,
//! then a rename), so a reader never sees half a picture. Only the SVG backend is used: text is left
//! to the viewer's fonts, so no font library is needed.
//!
//! **May use:** [`crate::io`] (atomic writes) and nothing else of this crate.

use anyhow::{Result, anyhow};
use plotters::coord::Shift;
use plotters::prelude::*;
use std::path::Path;

/// A colour as `[r, g, b]`.
pub type Rgb = [u8; 3];

/// Ten distinguishable colours (Tableau 10).
pub const PALETTE: [Rgb; 10] = [
    [31, 119, 180],
    [255, 127, 14],
    [44, 160, 44],
    [214, 39, 40],
    [148, 103, 189],
    [140, 86, 75],
    [227, 119, 194],
    [127, 127, 127],
    [188, 189, 34],
    [23, 190, 207],
];

/// A 2-D polyline to draw in a workspace panel.
#[derive(Debug, Clone, PartialEq)]
pub struct Polyline {
    /// The points `(x, y)` in metres.
    pub points: Vec<[f64; 2]>,
    /// Colour.
    pub color: Rgb,
    /// Stroke width in pixels.
    pub width: u32,
    /// Dashed instead of solid.
    pub dashed: bool,
    /// Opacity in `[0, 1]`.
    pub opacity: f64,
    /// Legend entry, if any.
    pub label: Option<String>,
}

impl Polyline {
    /// A solid, opaque polyline of width 2.
    pub fn new(points: Vec<[f64; 2]>, color: Rgb) -> Self {
        Self {
            points,
            color,
            width: 2,
            dashed: false,
            opacity: 1.0,
            label: None,
        }
    }

    /// The same line with a legend entry.
    pub fn labelled(mut self, label: &str) -> Self {
        self.label = Some(label.to_string());
        self
    }

    /// The same line, dashed.
    pub fn dashed(mut self) -> Self {
        self.dashed = true;
        self
    }

    /// The same line with another width.
    pub fn width(mut self, width: u32) -> Self {
        self.width = width;
        self
    }

    /// The same line with another opacity.
    pub fn opacity(mut self, opacity: f64) -> Self {
        self.opacity = opacity;
        self
    }
}

/// An arm drawn in a workspace panel: its outline as strokes, and a dot at its base.
#[derive(Debug, Clone, PartialEq)]
pub struct Arm {
    /// Polylines of the outline (links, gripper), points in metres, with their widths in pixels.
    pub strokes: Vec<(Vec<[f64; 2]>, u32)>,
    /// The base (m).
    pub base: [f64; 2],
    /// Colour.
    pub color: Rgb,
}

/// One workspace panel: the grey half-disc of reach, arms, polylines, circles and text labels.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Workspace {
    /// Panel title.
    pub title: String,
    /// Radius (m) of the grey half-disc `y >= 0` around the origin (the arm's reach); none when 0.
    pub reach: f64,
    /// Arms to draw.
    pub arms: Vec<Arm>,
    /// Polylines, drawn in order.
    pub lines: Vec<Polyline>,
    /// Outline circles: centre (m), radius (m) and colour.
    pub circles: Vec<([f64; 2], f64, Rgb)>,
    /// Text labels at positions (m).
    pub labels: Vec<([f64; 2], String, Rgb)>,
    /// Visible region `[[x_min, x_max], [y_min, y_max]]` (m); `None` = the reach's bounding box.
    pub view: Option<[[f64; 2]; 2]>,
}

fn color(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

/// A drawing area of the SVG backend.
pub type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

fn draw_err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("drawing failed: {e:?}")
}

/// Write a set of workspace panels (`cols` per row) as one SVG of `panel_px` pixels per panel.
///
/// # Errors
/// When drawing fails or the file cannot be written (naming the path).
pub fn workspace_svg(
    path: &Path,
    panels: &[Workspace],
    cols: usize,
    panel_px: (u32, u32),
) -> Result<()> {
    let cols = cols.max(1);
    let rows = panels.len().div_ceil(cols).max(1);
    let size = (panel_px.0 * cols as u32, panel_px.1 * rows as u32);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let areas = root.split_evenly((rows, cols));
        for (panel, area) in panels.iter().zip(areas.iter()) {
            draw_workspace(area, panel)?;
        }
        root.present().map_err(draw_err)?;
    }
    crate::io::atomic::write(path, svg.as_bytes())
}

/// Draw one workspace panel on a drawing area.
///
/// # Errors
/// When drawing fails.
pub fn draw_workspace(area: &Area<'_>, ws: &Workspace) -> Result<()> {
    let reach = ws.reach;
    let [[x0, x1], [y0, y1]] = ws
        .view
        .unwrap_or([[-reach - 0.05, reach + 0.05], [-0.15, reach + 0.05]]);
    let mut chart = ChartBuilder::on(area)
        .caption(&ws.title, ("sans-serif", 16))
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(36)
        .build_cartesian_2d(x0..x1, y0..y1)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .draw()
        .map_err(draw_err)?;
    // The reach: a grey half-disc (y >= 0) of radius `reach`.
    if reach > 0.0 {
        let disc: Vec<(f64, f64)> = (0..=90)
            .map(|i| {
                let a = core::f64::consts::PI * i as f64 / 90.0;
                (reach * a.cos(), reach * a.sin())
            })
            .collect();
        chart
            .draw_series(std::iter::once(Polygon::new(
                disc,
                RGBColor(225, 225, 225).filled(),
            )))
            .map_err(draw_err)?;
    }
    for line in &ws.lines {
        let style = color(line.color).mix(line.opacity).stroke_width(line.width);
        let pts = line.points.iter().map(|p| (p[0], p[1]));
        let drawn = if line.dashed {
            chart
                .draw_series(DashedLineSeries::new(pts, 6, 4, style))
                .map_err(draw_err)?
        } else {
            chart
                .draw_series(LineSeries::new(pts, style))
                .map_err(draw_err)?
        };
        if let Some(label) = &line.label {
            drawn
                .label(label.clone())
                .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 16, y)], style));
        }
    }
    for (c, r, col) in &ws.circles {
        let ring: Vec<(f64, f64)> = (0..=40)
            .map(|i| {
                let a = core::f64::consts::TAU * i as f64 / 40.0;
                (c[0] + r * a.cos(), c[1] + r * a.sin())
            })
            .collect();
        chart
            .draw_series(std::iter::once(PathElement::new(
                ring,
                color(*col).stroke_width(2),
            )))
            .map_err(draw_err)?;
    }
    for arm in &ws.arms {
        for (p, w) in &arm.strokes {
            chart
                .draw_series(std::iter::once(PathElement::new(
                    p.iter().map(|a| (a[0], a[1])).collect::<Vec<_>>(),
                    color(arm.color).stroke_width(*w),
                )))
                .map_err(draw_err)?;
        }
        chart
            .draw_series(std::iter::once(Circle::new(
                (arm.base[0], arm.base[1]),
                5,
                color(arm.color).filled(),
            )))
            .map_err(draw_err)?;
    }
    if ws.lines.iter().any(|l| l.label.is_some()) {
        chart
            .configure_series_labels()
            .position(SeriesLabelPosition::UpperLeft)
            .background_style(WHITE.mix(0.8))
            .border_style(BLACK)
            .label_font(("sans-serif", 11))
            .draw()
            .map_err(draw_err)?;
    }
    for (p, text, col) in &ws.labels {
        chart
            .draw_series(std::iter::once(Text::new(
                text.clone(),
                (p[0], p[1]),
                ("sans-serif", 12).into_font().color(&color(*col)),
            )))
            .map_err(draw_err)?;
    }
    Ok(())
}

/// A series of a line chart: `mean[i]` at `x[i]`, with an optional ±`std[i]` band; an empty
/// `label` draws the series without a legend entry.
#[derive(Debug, Clone, PartialEq)]
pub struct Series {
    /// Legend label.
    pub label: String,
    /// Colour.
    pub color: Rgb,
    /// Abscissae.
    pub x: Vec<f64>,
    /// Values.
    pub mean: Vec<f64>,
    /// Optional standard deviations (same length), drawn as a translucent band.
    pub std: Option<Vec<f64>>,
    /// Dashed line.
    pub dashed: bool,
}

/// A line chart of several series with optional ±std bands, written atomically as SVG.
///
/// # Errors
/// When a series has mismatched lengths or non-finite values, drawing fails or the file cannot be
/// written.
pub fn line_chart_svg(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    size: (u32, u32),
) -> Result<()> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    let mut xlo = f64::INFINITY;
    let mut xhi = f64::NEG_INFINITY;
    for s in series {
        if s.x.len() != s.mean.len() || s.std.as_ref().is_some_and(|d| d.len() != s.mean.len()) {
            anyhow::bail!("series {:?}: x, mean and std lengths differ", s.label);
        }
        for (i, (&x, &m)) in s.x.iter().zip(&s.mean).enumerate() {
            let d = s.std.as_ref().map_or(0.0, |d| d[i]);
            if !(x.is_finite() && m.is_finite() && d.is_finite()) {
                anyhow::bail!("series {:?}: non-finite value at index {i}", s.label);
            }
            lo = lo.min(m - d);
            hi = hi.max(m + d);
            xlo = xlo.min(x);
            xhi = xhi.max(x);
        }
    }
    if !lo.is_finite() {
        (lo, hi, xlo, xhi) = (0.0, 1.0, 0.0, 1.0);
    }
    let pad = ((hi - lo) * 0.05).max(1e-9);
    let xpad = if xhi > xlo { 0.0 } else { 1.0 };
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(xlo..(xhi + xpad), (lo - pad)..(hi + pad))
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .draw()
            .map_err(draw_err)?;
        for s in series {
            let col = color(s.color);
            if let Some(std) = &s.std {
                let mut band: Vec<(f64, f64)> =
                    s.x.iter()
                        .zip(&s.mean)
                        .zip(std)
                        .map(|((&x, &m), &d)| (x, m + d))
                        .collect();
                band.extend(
                    s.x.iter()
                        .zip(&s.mean)
                        .zip(std)
                        .rev()
                        .map(|((&x, &m), &d)| (x, m - d)),
                );
                chart
                    .draw_series(std::iter::once(Polygon::new(band, col.mix(0.2).filled())))
                    .map_err(draw_err)?;
            }
            let pts: Vec<(f64, f64)> = s.x.iter().copied().zip(s.mean.iter().copied()).collect();
            let style = col.stroke_width(2);
            let legend = move |(x, y): (i32, i32)| {
                PathElement::new(vec![(x, y), (x + 16, y)], col.stroke_width(2))
            };
            // a series with an empty label gets no legend entry
            let drawn = if s.dashed {
                chart
                    .draw_series(DashedLineSeries::new(pts, 6, 4, style))
                    .map_err(draw_err)?
            } else {
                chart
                    .draw_series(LineSeries::new(pts, style))
                    .map_err(draw_err)?
            };
            if !s.label.is_empty() {
                drawn.label(s.label.clone()).legend(legend);
            }
        }
        if series.iter().any(|s| !s.label.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.8))
                .border_style(BLACK)
                .draw()
                .map_err(draw_err)?;
        }
        root.present().map_err(draw_err)?;
    }
    crate::io::atomic::write(path, svg.as_bytes())
}

/// The visible region of a workspace panel that shows `points` (and the base at the origin): their
/// bounding box padded by `pad` metres, widened to the pixel aspect ratio `px` so that metres are
/// square.
pub fn fit_view(
    points: impl IntoIterator<Item = [f64; 2]>,
    pad: f64,
    px: (u32, u32),
) -> [[f64; 2]; 2] {
    let (mut x0, mut x1, mut y0, mut y1) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for p in points
        .into_iter()
        .filter(|p| p[0].is_finite() && p[1].is_finite())
    {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y0 = y0.min(p[1]);
        y1 = y1.max(p[1]);
    }
    let (mut w, mut h) = (x1 - x0 + 2.0 * pad, y1 - y0 + 2.0 * pad);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    // the plotting area is the panel minus its label areas, roughly
    let aspect =
        f64::from(px.0.saturating_sub(60).max(1)) / f64::from(px.1.saturating_sub(60).max(1));
    if w / h < aspect {
        w = h * aspect;
    } else {
        h = w / aspect;
    }
    [[cx - w / 2.0, cx + w / 2.0], [cy - h / 2.0, cy + h / 2.0]]
}

/// A bar chart under a workspace panel: one bar per parameter, optionally a dot per parameter.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Bars {
    /// Title.
    pub title: String,
    /// Bar heights.
    pub values: Vec<f64>,
    /// Dots (same length as `values`, or empty).
    pub marks: Vec<f64>,
}

fn draw_bars(area: &Area<'_>, bars: &Bars) -> Result<()> {
    let top = bars
        .values
        .iter()
        .chain(&bars.marks)
        .copied()
        .filter(|v| v.is_finite())
        .fold(1e-6, f64::max)
        * 1.1;
    let n = bars.values.len().max(1) as f64;
    let mut chart = ChartBuilder::on(area)
        .caption(&bars.title, ("sans-serif", 13))
        .margin(8)
        .x_label_area_size(28)
        .y_label_area_size(44)
        .build_cartesian_2d(-0.5f64..(n - 0.5), 0f64..top)
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("parameter j*6+b")
        .y_desc("rad")
        .draw()
        .map_err(draw_err)?;
    chart
        .draw_series(bars.values.iter().enumerate().map(|(i, v)| {
            Rectangle::new(
                [(i as f64 - 0.35, 0.0), (i as f64 + 0.35, *v)],
                RGBColor(240, 200, 60).filled(),
            )
        }))
        .map_err(draw_err)?;
    chart
        .draw_series(
            bars.marks
                .iter()
                .enumerate()
                .map(|(i, m)| Circle::new((i as f64, *m), 4, RED.filled())),
        )
        .map_err(draw_err)?;
    Ok(())
}

/// Columns of a workspace panel above a bar chart (the paper's Figure 5), written atomically as SVG;
/// `panel_px` is the size of one column.
///
/// # Errors
/// When drawing fails or the file cannot be written.
pub fn workspace_bars_svg(
    path: &Path,
    columns: &[(Workspace, Bars)],
    panel_px: (u32, u32),
) -> Result<()> {
    let cols = columns.len().max(1);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (panel_px.0 * cols as u32, panel_px.1))
            .into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        for ((ws, bars), area) in columns.iter().zip(root.split_evenly((1, cols)).iter()) {
            let (upper, lower) = area.split_vertically(panel_px.1 * 2 / 3);
            draw_workspace(&upper, ws)?;
            draw_bars(&lower, bars)?;
        }
        root.present().map_err(draw_err)?;
    }
    crate::io::atomic::write(path, svg.as_bytes())
}
