//! Workspace panels: the grey half-disc of the arm's reach, arms, polylines, circles and labels,
//! points in metres; and the view (the visible region) that fits a set of points with square
//! metres.
//!
//! **May use:** the crate root (colours, fonts, the drawing area) and [`crate::ticks`](mod@crate::ticks).

use crate::ticks::{Ticked, tick_label, ticks};
use crate::{AXIS_FONT, Area, PANEL_TITLE_FONT, Rgb, TICK_FONT, color, draw_err};
use anyhow::Result;
use plotters::prelude::*;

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

/// A set of workspace panels (`cols` per row) as one SVG of `panel_px` pixels per panel.
///
/// # Errors
/// When drawing fails.
pub fn workspace_svg(panels: &[Workspace], cols: usize, panel_px: (u32, u32)) -> Result<String> {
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
    Ok(svg)
}

/// Draw one workspace panel on a drawing area.
///
/// # Errors
/// When drawing fails.
pub fn draw_workspace(area: &Area<'_>, ws: &Workspace) -> Result<()> {
    draw_workspace_with(area, ws, false)
}

/// [`draw_workspace`] as in a run's figures (`paper = false`: the legend of the labelled lines
/// inside the panel), or for a paper's figure (no legend, the caller draws a key; ticks at round
/// values; axis labels well clear of the tick labels).
pub(crate) fn draw_workspace_with(area: &Area<'_>, ws: &Workspace, paper: bool) -> Result<()> {
    let reach = ws.reach;
    let [[x0, x1], [y0, y1]] = ws
        .view
        .unwrap_or([[-reach - 0.05, reach + 0.05], [-0.15, reach + 0.05]]);
    if !paper {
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
        return draw_workspace_contents(&mut chart, ws, true);
    }
    let (xt, xd) = ticks(x0, x1, 6, false);
    let (yt, yd) = ticks(y0, y1, 6, false);
    let x_fmt = move |v: &f64| tick_label(*v, xd);
    let y_fmt = move |v: &f64| tick_label(*v, yd);
    let mut chart = ChartBuilder::on(area)
        .caption(&ws.title, ("sans-serif", PANEL_TITLE_FONT))
        .margin_left(8)
        .margin_right(12)
        .margin_top(4)
        .margin_bottom(4)
        .x_label_area_size(46)
        .y_label_area_size(60)
        .build_cartesian_2d(Ticked::new(x0, x1, &xt), Ticked::new(y0, y1, &yt))
        .map_err(draw_err)?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x (m)")
        .y_desc("y (m)")
        .x_label_formatter(&x_fmt)
        .y_label_formatter(&y_fmt)
        .label_style(("sans-serif", TICK_FONT))
        .axis_desc_style(("sans-serif", AXIS_FONT))
        .draw()
        .map_err(draw_err)?;
    draw_workspace_contents(&mut chart, ws, false)
}

/// The reach, lines, circles, arms and labels of a workspace panel, and its legend if asked.
fn draw_workspace_contents<'a, X, Y>(
    chart: &mut ChartContext<'a, SVGBackend<'a>, Cartesian2d<X, Y>>,
    ws: &Workspace,
    legend: bool,
) -> Result<()>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    draw_reach(chart, ws.reach)?;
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
    draw_arms(chart, &ws.arms)?;
    if legend && ws.lines.iter().any(|l| l.label.is_some()) {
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

/// The reach: a grey half-disc (`y >= 0`) of radius `reach`; nothing when it is 0.
fn draw_reach<'a, X, Y>(
    chart: &mut ChartContext<'a, SVGBackend<'a>, Cartesian2d<X, Y>>,
    reach: f64,
) -> Result<()>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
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
    Ok(())
}

/// Each arm's outline strokes and a dot at its base.
fn draw_arms<'a, X, Y>(
    chart: &mut ChartContext<'a, SVGBackend<'a>, Cartesian2d<X, Y>>,
    arms: &[Arm],
) -> Result<()>
where
    X: Ranged<ValueType = f64>,
    Y: Ranged<ValueType = f64>,
{
    for arm in arms {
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
    Ok(())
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
    // the plotting area is the panel minus its label areas, roughly
    let aspect =
        f64::from(px.0.saturating_sub(60).max(1)) / f64::from(px.1.saturating_sub(60).max(1));
    square_view([[x0, x1], [y0, y1]], pad, aspect)
}

/// The box `[[x0, x1], [y0, y1]]` padded by `pad` on every side and widened about its centre to
/// the aspect ratio `aspect` (width over height), so that metres are square.
fn square_view([[x0, x1], [y0, y1]]: [[f64; 2]; 2], pad: f64, aspect: f64) -> [[f64; 2]; 2] {
    let (mut w, mut h) = (x1 - x0 + 2.0 * pad, y1 - y0 + 2.0 * pad);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    if w / h < aspect {
        w = h * aspect;
    } else {
        h = w / aspect;
    }
    [[cx - w / 2.0, cx + w / 2.0], [cy - h / 2.0, cy + h / 2.0]]
}

/// The visible region showing `points` only (not the base at the origin): their bounding box
/// padded by `pad` metres, widened to the pixel aspect ratio `px` of a paper figure's panel (its
/// label areas taken off) so that metres are square.
pub fn fit_path_view(
    points: impl IntoIterator<Item = [f64; 2]>,
    pad: f64,
    px: (u32, u32),
) -> [[f64; 2]; 2] {
    let (mut x0, mut x1, mut y0, mut y1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for p in points
        .into_iter()
        .filter(|p| p[0].is_finite() && p[1].is_finite())
    {
        x0 = x0.min(p[0]);
        x1 = x1.max(p[0]);
        y0 = y0.min(p[1]);
        y1 = y1.max(p[1]);
    }
    if !(x0.is_finite() && y0.is_finite()) {
        (x0, x1, y0, y1) = (-0.5, 0.5, 0.0, 1.0);
    }
    let aspect =
        f64::from(px.0.saturating_sub(88).max(1)) / f64::from(px.1.saturating_sub(80).max(1));
    square_view([[x0, x1], [y0, y1]], pad, aspect)
}
