//! A workspace panel above a bar chart of a skill's parameters (a run's `workspace.svg`).
//!
//! **May use:** the crate root and [`crate::workspace`].

use crate::workspace::{Workspace, draw_workspace};
use crate::{Area, draw_err};
use anyhow::Result;
use plotters::prelude::*;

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

/// Columns of a workspace panel above a bar chart (the paper's Figure 5) as SVG; `panel_px` is the
/// size of one column.
///
/// # Errors
/// When drawing fails.
pub fn workspace_bars_svg(columns: &[(Workspace, Bars)], panel_px: (u32, u32)) -> Result<String> {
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
    Ok(svg)
}
