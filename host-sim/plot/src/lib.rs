//! SVG pictures: workspace panels with trajectories (the paper's Figures 1 and 5) and line charts
//! with an optional ±std band (learning curves). Generic: they take points in metres, not datasets or
//! kinematics — the pusher's outline, reach and cylinder come from the caller (`reprise_sim`'s
//! `eval::figure`).
//!
//! Two families: the single charts of a run ([`line_chart_svg`], [`workspace_bars_svg`], with the
//! legend inside the plot) and the figures of a sweep, made for a paper ([`panel_chart_svg`],
//! [`columns_svg`]): a title and a subtitle above, panels on one shared y range, integer ticks on
//! integer axes, axis labels outside the tick labels, light bands, and the key in a strip of its own
//! below the panels (never over a curve), dashed series dashed in it.
//!
//! Every picture is rendered to memory and returned as SVG text; the caller writes it (atomically,
//! with `reprise_files::io::atomic`), so a reader never sees half a picture. Only the SVG backend is
//! used: text is left to the viewer's fonts, so no font library is needed.
//!
//! A file per concept: [`workspace`] (panels of the table, their view), [`chart`] (series and the
//! line chart of a run), [`bars`] (a workspace over a bar chart), [`panels`] and [`columns`] (the
//! figures of a sweep), [`key`] (the key strip), and the helpers they share: `frame` (unrounded
//! curves over a chart), `title` (wrapped titles), [`ticks`](mod@ticks) (round tick values).
//!
//! **May use:** `plotters` (SVG backend only) and `anyhow`; nothing of Reprise — no files, no
//! simulation, no learner.

use anyhow::anyhow;
use plotters::coord::Shift;
use plotters::prelude::*;

pub mod bars;
pub mod chart;
pub mod columns;
mod frame;
pub mod key;
pub mod panels;
pub mod ticks;
mod title;
pub mod workspace;

pub use bars::{Bars, workspace_bars_svg};
pub use chart::{Series, focus_range, line_chart_svg, line_chart_svg_in};
pub use columns::{Columns, columns_svg};
pub use key::{KeyEntry, Mark};
pub use panels::{Panel, PanelChart, panel_chart_svg};
pub use ticks::ticks;
pub use workspace::{
    Arm, Polyline, Workspace, draw_workspace, fit_path_view, fit_view, workspace_svg,
};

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

/// A drawing area of the SVG backend.
pub type Area<'a> = DrawingArea<SVGBackend<'a>, Shift>;

/// Font sizes (px) of a paper figure.
const TITLE_FONT: u32 = 24;
const SUBTITLE_FONT: u32 = 17;
const PANEL_TITLE_FONT: u32 = 18;
const TICK_FONT: u32 = 15;
const AXIS_FONT: u32 = 17;
const KEY_FONT: u32 = 16;

fn color(c: Rgb) -> RGBColor {
    RGBColor(c[0], c[1], c[2])
}

fn draw_err<E: std::fmt::Debug>(e: E) -> anyhow::Error {
    anyhow!("drawing failed: {e:?}")
}

/// Width (px) of `text` in the SVG's sans-serif font of size `font`: plotters' own estimate (text
/// is left to the viewer's font), rounded up a little.
fn text_width(text: &str, font: u32) -> i32 {
    (f64::from(font) * 0.5 * text.chars().count() as f64).ceil() as i32
}
