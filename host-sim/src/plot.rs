//! SVG pictures: workspace panels with trajectories (the paper's Figures 1 and 5) and line charts
//! with an optional ±std band (learning curves). Generic: they take points in metres, not datasets or
//! kinematics — the pusher's outline, reach and cylinder come from `eval::figure`.
//!
//! Two families: the single charts of a run ([`line_chart_svg`], [`workspace_bars_svg`], with the
//! legend inside the plot) and the figures of a sweep, made for a paper ([`panel_chart_svg`],
//! [`columns_svg`]): a title and a subtitle above, panels on one shared y range, integer ticks on
//! integer axes, axis labels outside the tick labels, light bands, and the key in a strip of its own
//! below the panels (never over a curve), dashed series dashed in it.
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
    draw_workspace_with(area, ws, false)
}

/// [`draw_workspace`] as in a run's figures (`paper = false`: the legend of the labelled lines
/// inside the panel), or for a paper's figure (no legend, the caller draws a key; ticks at round
/// values; axis labels well clear of the tick labels).
fn draw_workspace_with(area: &Area<'_>, ws: &Workspace, paper: bool) -> Result<()> {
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
    let reach = ws.reach;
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
    /// Optional half-widths of a band around the mean (same length), drawn translucent: a
    /// standard deviation or a confidence interval's half-width, as the caller says in its key.
    pub std: Option<Vec<f64>>,
    /// Dashed line.
    pub dashed: bool,
}

/// A line chart of several series with optional ±std bands, written atomically as SVG; the axes
/// span every value.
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
    line_chart_svg_in(path, title, x_label, y_label, series, size, None)
}

/// [`line_chart_svg`] on the y range `y_range` when given: the series are drawn at full precision
/// and cut at the plotting area's edges, so a few far values (an early spike) do not squash the
/// rest; [`focus_range`] gives such a range.
///
/// # Errors
/// As [`line_chart_svg`].
pub fn line_chart_svg_in(
    path: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    series: &[Series],
    size: (u32, u32),
    y_range: Option<(f64, f64)>,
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
    let (ylo, yhi) = y_range.unwrap_or((lo - pad, hi + pad));
    let mut svg = String::new();
    let mut overlay = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, size).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let mut chart = ChartBuilder::on(&root)
            .caption(title, ("sans-serif", 18))
            .margin(10)
            .x_label_area_size(36)
            .y_label_area_size(56)
            .build_cartesian_2d(xlo..(xhi + xpad), ylo..yhi)
            .map_err(draw_err)?;
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .draw()
            .map_err(draw_err)?;
        if y_range.is_some() {
            let frame = Frame::of(chart.plotting_area(), (xlo, xhi + xpad), (ylo, yhi));
            let refs: Vec<&Series> = series.iter().collect();
            overlay = frame.draw(0, &refs, 0.2);
            // the legend from empty series of the same style
            for s in series.iter().filter(|s| !s.label.is_empty()) {
                let col = color(s.color);
                chart
                    .draw_series(LineSeries::new(std::iter::empty::<(f64, f64)>(), col))
                    .map_err(draw_err)?
                    .label(s.label.clone())
                    .legend(move |(x, y)| {
                        PathElement::new(vec![(x, y), (x + 16, y)], col.stroke_width(2))
                    });
            }
        }
        for s in series.iter().filter(|_| y_range.is_none()) {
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
    insert_overlay(&mut svg, &overlay);
    crate::io::atomic::write(path, svg.as_bytes())
}

/// A y range that shows `series` from `from_x` on: the lowest and highest `mean ∓ band` of the
/// points with `from_x <= x <= to_x`, padded by 4 % of the span. Points before `from_x` (the start
/// of a learning curve, an early spike) may fall outside it and are cut at the edge.
pub fn focus_range(series: &[&Series], from_x: f64, to_x: f64) -> Option<(f64, f64)> {
    let mut lo = f64::INFINITY;
    let mut hi = f64::NEG_INFINITY;
    for s in series {
        for (i, (&x, &m)) in s.x.iter().zip(&s.mean).enumerate() {
            let d = s.std.as_ref().map_or(0.0, |d| d[i]);
            if (from_x..=to_x).contains(&x) && m.is_finite() && d.is_finite() {
                lo = lo.min(m - d);
                hi = hi.max(m + d);
            }
        }
    }
    (lo.is_finite() && hi >= lo).then(|| {
        let pad = ((hi - lo) * 0.04).max(1e-9);
        (lo - pad, hi + pad)
    })
}

/// A chart's plotting area in SVG pixels and the data ranges it shows: it maps data to SVG
/// coordinates without rounding (plotters rounds every coordinate to a whole pixel, which draws a
/// smooth curve as a staircase), with plotters' own convention (`x` from the left pixel to the
/// right one, `y` from the bottom pixel up to the top one).
#[derive(Debug, Clone, Copy)]
struct Frame {
    /// Left and right pixel.
    px: (f64, f64),
    /// Bottom and top pixel.
    py: (f64, f64),
    /// The x range shown.
    x: (f64, f64),
    /// The y range shown.
    y: (f64, f64),
}

impl Frame {
    fn of<DB: DrawingBackend, CT: plotters::coord::CoordTranslate>(
        area: &DrawingArea<DB, CT>,
        x: (f64, f64),
        y: (f64, f64),
    ) -> Self {
        let (xr, yr) = area.get_pixel_range();
        Self {
            px: (f64::from(xr.start), f64::from(xr.end - 1)),
            py: (f64::from(yr.end - 1), f64::from(yr.start)),
            x,
            y,
        }
    }

    fn map(&self, x: f64, y: f64) -> (f64, f64) {
        (
            self.px.0 + (x - self.x.0) / (self.x.1 - self.x.0) * (self.px.1 - self.px.0),
            self.py.0 + (y - self.y.0) / (self.y.1 - self.y.0) * (self.py.1 - self.py.0),
        )
    }

    /// The points of `s` (mean, or mean + `sign` band) inside the x range, with one neighbour on
    /// each side so that the line reaches the edges, as SVG coordinates.
    fn points(&self, s: &Series, sign: f64) -> Vec<(f64, f64)> {
        let n = s.x.len();
        let inside: Vec<usize> = (0..n)
            .filter(|&i| s.x[i] >= self.x.0 && s.x[i] <= self.x.1)
            .collect();
        let (Some(&first), Some(&last)) = (inside.first(), inside.last()) else {
            return Vec::new();
        };
        (first.saturating_sub(1)..=(last + 1).min(n - 1))
            .map(|i| {
                let d = s.std.as_ref().map_or(0.0, |d| d[i]);
                self.map(s.x[i], s.mean[i] + sign * d)
            })
            .collect()
    }

    /// SVG for `series` in this frame, cut at its edges (clip path `reprise-plot-{id}`): every
    /// band (opacity `band_opacity`), then every line over them.
    fn draw(&self, id: usize, series: &[&Series], band_opacity: f64) -> String {
        let coords = |pts: &[(f64, f64)]| -> String {
            pts.iter()
                .map(|(x, y)| format!("{x:.2},{y:.2}"))
                .collect::<Vec<_>>()
                .join(" ")
        };
        let hex = |c: Rgb| format!("#{:02X}{:02X}{:02X}", c[0], c[1], c[2]);
        let (x0, x1) = (self.px.0.min(self.px.1), self.px.0.max(self.px.1));
        let (y0, y1) = (self.py.0.min(self.py.1), self.py.0.max(self.py.1));
        let mut out = format!(
            "<defs><clipPath id=\"reprise-plot-{id}\"><rect x=\"{x0}\" y=\"{y0}\" width=\"{}\" \
             height=\"{}\"/></clipPath></defs>\n<g clip-path=\"url(#reprise-plot-{id})\">\n",
            x1 - x0,
            y1 - y0
        );
        for s in series.iter().filter(|s| s.std.is_some()) {
            let mut band = self.points(s, 1.0);
            band.extend(self.points(s, -1.0).into_iter().rev());
            out += &format!(
                "<polygon points=\"{}\" fill=\"{}\" fill-opacity=\"{band_opacity}\" stroke=\"none\"/>\n",
                coords(&band),
                hex(s.color)
            );
        }
        for s in series {
            let dash = if s.dashed {
                " stroke-dasharray=\"6 4\""
            } else {
                ""
            };
            out += &format!(
                "<polyline points=\"{}\" fill=\"none\" stroke=\"{}\" stroke-width=\"2\" \
                 stroke-linejoin=\"round\"{dash}/>\n",
                coords(&self.points(s, 0.0)),
                hex(s.color)
            );
        }
        out + "</g>\n"
    }
}

/// Put `overlay` (SVG elements) at the end of the document `svg`, over everything drawn before.
fn insert_overlay(svg: &mut String, overlay: &str) {
    if let Some(at) = svg.rfind("</svg>") {
        svg.insert_str(at, overlay);
    }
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
    let (mut w, mut h) = (x1 - x0 + 2.0 * pad, y1 - y0 + 2.0 * pad);
    let (cx, cy) = ((x0 + x1) / 2.0, (y0 + y1) / 2.0);
    let aspect =
        f64::from(px.0.saturating_sub(88).max(1)) / f64::from(px.1.saturating_sub(80).max(1));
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

/// How an entry of a figure's key is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Mark {
    /// A line segment, solid or dashed (the series' own dash pattern), of a width in pixels.
    Line {
        /// Dashed.
        dashed: bool,
        /// Width (px).
        width: u32,
    },
    /// A filled square (a band or a bar), with an opacity.
    Swatch {
        /// Opacity in `[0, 1]`.
        opacity: f64,
    },
    /// A filled dot.
    Dot,
}

/// An entry of a figure's key, drawn in the key strip below the panels.
#[derive(Debug, Clone, PartialEq)]
pub struct KeyEntry {
    /// Text.
    pub label: String,
    /// Colour.
    pub color: Rgb,
    /// How it is drawn.
    pub mark: Mark,
}

impl KeyEntry {
    /// The key entry of a series: its line (dashed if it is).
    pub fn of(series: &Series) -> Self {
        Self {
            label: series.label.clone(),
            color: series.color,
            mark: Mark::Line {
                dashed: series.dashed,
                width: 2,
            },
        }
    }
}

/// One panel of a [`PanelChart`]: a title and its series (their labels go to the key, not here).
#[derive(Debug, Clone, PartialEq)]
pub struct Panel {
    /// Panel title.
    pub title: String,
    /// Series; `x` values are drawn at integer ticks when [`PanelChart::integer_x`].
    pub series: Vec<Series>,
}

/// A figure of line-chart panels sharing one y range.
#[derive(Debug, Clone, PartialEq)]
pub struct PanelChart {
    /// Figure title (first line).
    pub title: String,
    /// Second line: what is averaged, over how many runs.
    pub subtitle: String,
    /// x axis label.
    pub x_label: String,
    /// y axis label.
    pub y_label: String,
    /// The panels, row by row.
    pub panels: Vec<Panel>,
    /// Panels per row.
    pub columns: usize,
    /// Size of one panel (px).
    pub panel_px: (u32, u32),
    /// Opacity of the ±std bands.
    pub band_opacity: f64,
    /// Ticks of the x axis at integers only (iterations).
    pub integer_x: bool,
    /// The x range shown (`None`: every value); points outside it are cut at the edge.
    pub x_range: Option<(f64, f64)>,
    /// The y range shown (`None`: every value and band); points outside it are cut at the edge.
    pub y_range: Option<(f64, f64)>,
    /// The key, below the panels.
    pub key: Vec<KeyEntry>,
}

const TITLE_FONT: u32 = 24;
const SUBTITLE_FONT: u32 = 17;
const PANEL_TITLE_FONT: u32 = 18;
const TICK_FONT: u32 = 15;
const AXIS_FONT: u32 = 17;
const KEY_FONT: u32 = 16;
/// Width of a key entry's mark and the gap to its text (px).
const KEY_MARK: i32 = 30;
const KEY_ROW: i32 = 22;

/// Width (px) of `text` in the SVG's sans-serif font of size `font`: plotters' own estimate (text
/// is left to the viewer's font), rounded up a little.
fn text_width(text: &str, font: u32) -> i32 {
    (f64::from(font) * 0.5 * text.chars().count() as f64).ceil() as i32
}

/// The rows of key entries that fit in `width` px, as indices.
fn key_rows(key: &[KeyEntry], width: i32) -> Vec<Vec<usize>> {
    let mut rows: Vec<Vec<usize>> = Vec::new();
    let mut used = width;
    for (i, e) in key.iter().enumerate() {
        let w = KEY_MARK + text_width(&e.label, KEY_FONT) + 24;
        if used + w > width && rows.last().is_none_or(|r| !r.is_empty()) {
            rows.push(Vec::new());
            used = 0;
        }
        if let Some(r) = rows.last_mut() {
            r.push(i);
        }
        used += w;
    }
    rows
}

/// Height (px) of the key strip for `key` in a figure `width` px wide.
fn key_height(key: &[KeyEntry], width: u32) -> u32 {
    let rows = key_rows(key, width as i32 - 40).len() as u32;
    if rows == 0 {
        0
    } else {
        rows * KEY_ROW as u32 + 16
    }
}

/// Draw the key, each row centred, in `area` (the strip below the panels).
fn draw_key(area: &Area<'_>, key: &[KeyEntry]) -> Result<()> {
    let (w, _) = area.dim_in_pixel();
    let style = ("sans-serif", KEY_FONT).into_font().color(&BLACK).pos(
        plotters::style::text_anchor::Pos::new(
            plotters::style::text_anchor::HPos::Left,
            plotters::style::text_anchor::VPos::Center,
        ),
    );
    for (row, idx) in key_rows(key, w as i32 - 40).iter().enumerate() {
        let widths: Vec<i32> = idx
            .iter()
            .map(|&i| KEY_MARK + text_width(&key[i].label, KEY_FONT) + 24)
            .collect();
        let mut x = (w as i32 - widths.iter().sum::<i32>()) / 2;
        let y = 8 + KEY_ROW / 2 + row as i32 * KEY_ROW;
        for (&i, &wi) in idx.iter().zip(&widths) {
            let e = &key[i];
            let col = color(e.color);
            match e.mark {
                Mark::Line { dashed, width } => {
                    let style = col.stroke_width(width);
                    let segments: &[(i32, i32)] = if dashed {
                        &[(0, 6), (10, 16), (20, 24)]
                    } else {
                        &[(0, 24)]
                    };
                    for (a, b) in segments {
                        area.draw(&PathElement::new(vec![(x + a, y), (x + b, y)], style))
                            .map_err(draw_err)?;
                    }
                }
                Mark::Swatch { opacity } => {
                    area.draw(&Rectangle::new(
                        [(x + 4, y - 6), (x + 20, y + 6)],
                        col.mix(opacity).filled(),
                    ))
                    .map_err(draw_err)?;
                }
                Mark::Dot => {
                    area.draw(&Circle::new((x + 12, y), 4, col.filled()))
                        .map_err(draw_err)?;
                }
            }
            area.draw_text(&e.label, &style, (x + KEY_MARK, y))
                .map_err(draw_err)?;
            x += wi;
        }
    }
    Ok(())
}

/// `text` broken at spaces into lines of at most `width` px in the font of size `font`.
fn wrap(text: &str, width: u32, font: u32) -> Vec<String> {
    let mut lines: Vec<String> = Vec::new();
    for word in text.split(' ') {
        match lines.last_mut() {
            Some(l) if text_width(&format!("{l} {word}"), font) <= width as i32 => {
                l.push(' ');
                l.push_str(word);
            }
            _ => lines.push(word.to_string()),
        }
    }
    lines.retain(|l| !l.is_empty());
    lines
}

/// The title and subtitle lines of a figure `width` px wide.
fn title_lines(title: &str, subtitle: &str, width: u32) -> (Vec<String>, Vec<String>) {
    let room = width.saturating_sub(40);
    (
        wrap(title, room, TITLE_FONT),
        wrap(subtitle, room, SUBTITLE_FONT),
    )
}

/// Height (px) of the title and subtitle block of a figure `width` px wide.
fn header_height(title: &str, subtitle: &str, width: u32) -> u32 {
    let (t, s) = title_lines(title, subtitle, width);
    16 + t.len() as u32 * (TITLE_FONT + 8) + s.len() as u32 * (SUBTITLE_FONT + 8)
}

/// Draw the title and subtitle centred at the top of `area`, broken into lines that fit.
fn draw_titles(area: &Area<'_>, title: &str, subtitle: &str) -> Result<()> {
    let (w, _) = area.dim_in_pixel();
    let centred = |size: u32| {
        ("sans-serif", size)
            .into_font()
            .color(&BLACK)
            .pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Center,
                plotters::style::text_anchor::VPos::Top,
            ))
    };
    let (t, s) = title_lines(title, subtitle, w);
    let mut y = 10;
    for (lines, font) in [(t, TITLE_FONT), (s, SUBTITLE_FONT)] {
        for line in lines {
            area.draw_text(&line, &centred(font), (w as i32 / 2, y))
                .map_err(draw_err)?;
            y += font as i32 + 8;
        }
    }
    Ok(())
}

/// Tick positions for `[lo, hi]`: multiples of a step of 1, 2 or 5 times a power of ten, about
/// `count` of them; with `integer`, the step is at least 1. Returns the ticks and the decimals
/// needed to print them.
pub fn ticks(lo: f64, hi: f64, count: usize, integer: bool) -> (Vec<f64>, usize) {
    let span = (hi - lo).abs().max(1e-12);
    let raw = span / count.max(1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let mut step = [1.0, 2.0, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| *s >= raw)
        .unwrap_or(10.0 * mag);
    if integer {
        step = step.max(1.0).round();
    }
    let first = (lo / step).ceil() as i64;
    let last = (hi / step).floor() as i64;
    let ticks = (first..=last).map(|k| k as f64 * step).collect();
    let decimals = if step >= 1.0 {
        0
    } else {
        (-step.log10().floor()) as usize
    };
    (ticks, decimals)
}

/// A linear axis whose ticks are given (plotters' own choice can put ticks between integers).
#[derive(Debug, Clone)]
struct Ticked {
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
}

impl Ticked {
    fn new(lo: f64, hi: f64, ticks: &[f64]) -> Self {
        Self {
            lo,
            hi,
            ticks: ticks.to_vec(),
        }
    }
}

impl Ranged for Ticked {
    type FormatOption = plotters::coord::ranged1d::DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        plotters::coord::types::RangedCoordf64::from(self.lo..self.hi).map(value, limit)
    }

    fn key_points<H: plotters::coord::ranged1d::KeyPointHint>(&self, _hint: H) -> Vec<f64> {
        self.ticks.clone()
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// A tick's label with `decimals` decimals, never `-0.0`.
fn tick_label(v: f64, decimals: usize) -> String {
    let s = format!("{v:.decimals$}");
    if s.starts_with('-') && s[1..].chars().all(|c| c == '0' || c == '.') {
        s[1..].to_string()
    } else {
        s
    }
}

fn series_range(series: &[&Series]) -> Result<(f64, f64, f64, f64)> {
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
        return Ok((0.0, 1.0, 0.0, 1.0));
    }
    if xhi <= xlo {
        xhi = xlo + 1.0;
    }
    let pad = ((hi - lo) * 0.04).max(1e-9);
    Ok((lo - pad, hi + pad, xlo, xhi))
}

/// Render a [`PanelChart`] as SVG text.
///
/// # Errors
/// When a series has mismatched lengths or non-finite values, or drawing fails.
pub fn panel_chart_svg(chart: &PanelChart) -> Result<String> {
    let cols = chart.columns.max(1);
    let rows = chart.panels.len().div_ceil(cols).max(1);
    let width = chart.panel_px.0 * cols as u32;
    let all: Vec<&Series> = chart.panels.iter().flat_map(|p| &p.series).collect();
    let (lo, hi, xlo, xhi) = series_range(&all)?;
    let (lo, hi) = chart.y_range.unwrap_or((lo, hi));
    let (xlo, xhi) = chart.x_range.unwrap_or((xlo, xhi));
    let (yticks, ydec) = ticks(lo, hi, 10, false);
    let (xticks, xdec) = ticks(xlo, xhi, 8, chart.integer_x);
    let header = header_height(&chart.title, &chart.subtitle, width);
    let key_h = key_height(&chart.key, width);
    let height = header + chart.panel_px.1 * rows as u32 + key_h;
    let mut svg = String::new();
    let mut overlay = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, height)).into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (top, rest) = root.split_vertically(header);
        draw_titles(&top, &chart.title, &chart.subtitle)?;
        let (grid, key) = rest.split_vertically(chart.panel_px.1 * rows as u32);
        let y_fmt = move |v: &f64| tick_label(*v, ydec);
        let x_fmt = move |v: &f64| tick_label(*v, xdec);
        for (i, (panel, area)) in chart
            .panels
            .iter()
            .zip(grid.split_evenly((rows, cols)).iter())
            .enumerate()
        {
            let mut c = ChartBuilder::on(area)
                .caption(&panel.title, ("sans-serif", PANEL_TITLE_FONT))
                .margin_left(8)
                .margin_right(16)
                .margin_top(4)
                .margin_bottom(4)
                .x_label_area_size(48)
                .y_label_area_size(76)
                .build_cartesian_2d(Ticked::new(xlo, xhi, &xticks), Ticked::new(lo, hi, &yticks))
                .map_err(draw_err)?;
            c.configure_mesh()
                .light_line_style(WHITE.mix(0.0))
                .bold_line_style(RGBColor(225, 225, 225))
                .x_desc(chart.x_label.as_str())
                .y_desc(chart.y_label.as_str())
                .x_label_formatter(&x_fmt)
                .y_label_formatter(&y_fmt)
                .label_style(("sans-serif", TICK_FONT))
                .axis_desc_style(("sans-serif", AXIS_FONT))
                .draw()
                .map_err(draw_err)?;
            // bands, then the lines over every band, at full precision and cut at the edges
            let frame = Frame::of(c.plotting_area(), (xlo, xhi), (lo, hi));
            let refs: Vec<&Series> = panel.series.iter().collect();
            overlay += &frame.draw(i, &refs, chart.band_opacity);
        }
        draw_key(&key, &chart.key)?;
        root.present().map_err(draw_err)?;
    }
    insert_overlay(&mut svg, &overlay);
    Ok(svg)
}

/// Columns of a workspace panel above a bar chart (the sweep's Figure 5): a title and subtitle
/// above, the workspaces without a legend (their labelled lines go to `key`), bars on one shared
/// y range with a tick per parameter, and the key strip below. `panel_px` is one column's size.
#[derive(Debug, Clone, PartialEq)]
pub struct Columns {
    /// Figure title.
    pub title: String,
    /// Second line.
    pub subtitle: String,
    /// The columns.
    pub columns: Vec<(Workspace, Bars)>,
    /// x axis label of the bar charts.
    pub bars_x_label: String,
    /// y axis label of the bar charts.
    pub bars_y_label: String,
    /// Size of one column (px).
    pub panel_px: (u32, u32),
    /// The key.
    pub key: Vec<KeyEntry>,
}

/// Render [`Columns`] as SVG text.
///
/// # Errors
/// When drawing fails.
pub fn columns_svg(fig: &Columns) -> Result<String> {
    let cols = fig.columns.len().max(1);
    let width = fig.panel_px.0 * cols as u32;
    let header = header_height(&fig.title, &fig.subtitle, width);
    let key_h = key_height(&fig.key, width);
    let top_val = fig
        .columns
        .iter()
        .flat_map(|(_, b)| b.values.iter().chain(&b.marks))
        .copied()
        .filter(|v| v.is_finite())
        .fold(1e-6, f64::max)
        * 1.08;
    let (yticks, ydec) = ticks(0.0, top_val, 5, false);
    let mut svg = String::new();
    {
        let root = SVGBackend::with_string(&mut svg, (width, header + fig.panel_px.1 + key_h))
            .into_drawing_area();
        root.fill(&WHITE).map_err(draw_err)?;
        let (top, rest) = root.split_vertically(header);
        draw_titles(&top, &fig.title, &fig.subtitle)?;
        let (grid, key) = rest.split_vertically(fig.panel_px.1);
        let y_fmt = move |v: &f64| tick_label(*v, ydec);
        let x_fmt = |v: &f64| tick_label(*v, 0);
        for ((ws, bars), area) in fig.columns.iter().zip(grid.split_evenly((1, cols)).iter()) {
            let (upper, lower) = area.split_vertically(fig.panel_px.1 * 2 / 3);
            draw_workspace_with(&upper, ws, true)?;
            let n = bars.values.len().max(1);
            let mut c = ChartBuilder::on(&lower)
                .caption(&bars.title, ("sans-serif", PANEL_TITLE_FONT - 2))
                .margin_left(8)
                .margin_right(12)
                .margin_top(4)
                .margin_bottom(4)
                .x_label_area_size(44)
                .y_label_area_size(64)
                .build_cartesian_2d(
                    Ticked::new(
                        -0.5,
                        n as f64 - 0.5,
                        &(0..n).map(|i| i as f64).collect::<Vec<_>>(),
                    ),
                    Ticked::new(0.0, top_val, &yticks),
                )
                .map_err(draw_err)?;
            c.configure_mesh()
                .disable_x_mesh()
                .light_line_style(WHITE.mix(0.0))
                .bold_line_style(RGBColor(230, 230, 230))
                .x_desc(fig.bars_x_label.as_str())
                .y_desc(fig.bars_y_label.as_str())
                .x_label_formatter(&x_fmt)
                .y_label_formatter(&y_fmt)
                .label_style(("sans-serif", TICK_FONT - 1))
                .axis_desc_style(("sans-serif", AXIS_FONT - 1))
                .draw()
                .map_err(draw_err)?;
            c.draw_series(bars.values.iter().enumerate().map(|(i, v)| {
                Rectangle::new(
                    [(i as f64 - 0.35, 0.0), (i as f64 + 0.35, *v)],
                    RGBColor(240, 200, 60).filled(),
                )
            }))
            .map_err(draw_err)?;
            c.draw_series(
                bars.marks
                    .iter()
                    .enumerate()
                    .map(|(i, m)| Circle::new((i as f64, *m), 4, RED.filled())),
            )
            .map_err(draw_err)?;
        }
        draw_key(&key, &fig.key)?;
        root.present().map_err(draw_err)?;
    }
    Ok(svg)
}

#[cfg(test)]
mod tests {
    #![allow(clippy::unwrap_used)]
    use super::*;

    #[test]
    fn ticks_are_nice_and_integer_when_asked() {
        assert_eq!(tick_label(-0.0001, 2), "0.00");
        assert_eq!(tick_label(-0.5, 1), "-0.5");
        let (t, d) = ticks(0.0, 200.0, 8, true);
        assert_eq!(t, [0.0, 50.0, 100.0, 150.0, 200.0]);
        assert_eq!(d, 0);
        // a short integer axis never gets fractional ticks
        let (t, d) = ticks(0.0, 2.0, 8, true);
        assert_eq!(t, [0.0, 1.0, 2.0]);
        assert_eq!(d, 0);
        let (t, d) = ticks(-2.83, -0.21, 8, false);
        assert_eq!(d, 1);
        assert!(t.iter().all(|x| (-2.83..=-0.21).contains(x)));
        assert!(t.len() >= 4 && t.len() <= 10, "{t:?}");
    }

    #[test]
    fn a_runs_workspace_keeps_its_legend_and_a_papers_has_none() {
        let ws = Workspace {
            title: "w".into(),
            reach: 1.0,
            lines: vec![
                Polyline::new(vec![[0.0, 0.5], [0.1, 0.6]], [200, 0, 0]).labelled("inside"),
            ],
            ..Workspace::default()
        };
        let dir = tempfile::tempdir().unwrap();
        let p = dir.path().join("run.svg");
        workspace_bars_svg(&p, &[(ws.clone(), Bars::default())], (400, 600)).unwrap();
        assert!(std::fs::read_to_string(&p).unwrap().contains("inside"));
        let paper = columns_svg(&Columns {
            title: "t".into(),
            subtitle: String::new(),
            columns: vec![(ws, Bars::default())],
            bars_x_label: "parameter".into(),
            bars_y_label: "rad".into(),
            panel_px: (400, 600),
            key: vec![KeyEntry {
                label: "in the key".into(),
                color: [0, 0, 0],
                mark: Mark::Line {
                    dashed: true,
                    width: 2,
                },
            }],
        })
        .unwrap();
        assert!(!paper.contains("inside") && paper.contains("in the key"));
    }

    #[test]
    fn long_titles_wrap_at_spaces() {
        let t = "the library's covariance estimator x how the two covariances combine; mean reward";
        let lines = wrap(t, 300, SUBTITLE_FONT);
        assert!(lines.len() > 1);
        assert_eq!(lines.join(" "), t);
        assert!(lines.iter().all(|l| text_width(l, SUBTITLE_FONT) <= 300));
        assert!(header_height("T", t, 300) > header_height("T", "short", 300));
    }

    #[test]
    fn the_key_wraps_and_keeps_every_entry() {
        let e = |l: &str| KeyEntry {
            label: l.into(),
            color: [0, 0, 0],
            mark: Mark::Dot,
        };
        let key: Vec<KeyEntry> = (0..9).map(|i| e(&format!("setting number {i}"))).collect();
        let rows = key_rows(&key, 600);
        assert!(rows.len() > 1);
        assert_eq!(rows.iter().flatten().count(), 9);
        assert_eq!(key_height(&[], 600), 0);
    }

    #[test]
    fn a_panel_chart_has_its_key_below_the_panels() {
        let s = |label: &str, dashed| Series {
            label: label.into(),
            color: [10, 20, 30],
            x: vec![0.0, 1.0, 2.0],
            mean: vec![-1.0, -0.5, -0.4],
            std: Some(vec![0.1, 0.1, 0.1]),
            dashed,
        };
        let chart = PanelChart {
            title: "T".into(),
            subtitle: "S".into(),
            x_label: "iteration".into(),
            y_label: "reward".into(),
            panels: vec![
                Panel {
                    title: "k = 1".into(),
                    series: vec![s("partial", false), s("full", true)],
                },
                Panel {
                    title: "k = 2".into(),
                    series: vec![s("partial", false)],
                },
            ],
            columns: 2,
            panel_px: (300, 250),
            band_opacity: 0.12,
            integer_x: true,
            x_range: None,
            y_range: None,
            key: vec![
                KeyEntry::of(&s("partial", false)),
                KeyEntry::of(&s("full", true)),
            ],
        };
        let svg = panel_chart_svg(&chart).unwrap();
        assert!(svg.starts_with("<svg"));
        // the key's text lies below every panel (y > header + panel height)
        let y_of = |text: &str| -> f64 {
            let at = svg.find(&format!(">\n{text}\n</text>")).unwrap();
            let tag = &svg[svg[..at].rfind("<text").unwrap()..at];
            let y = tag.split("y=\"").nth(1).unwrap();
            y[..y.find('"').unwrap()].parse().unwrap()
        };
        assert!(y_of("full") > 250.0, "the key is not below the panels");
        // integer ticks only
        assert!(!svg.contains(">\n0.5\n<") && svg.contains(">\n1\n<"));
        let mut bad = chart.clone();
        bad.panels[0].series[0].mean[1] = f64::NAN;
        assert!(panel_chart_svg(&bad).is_err());
    }
}
